// The gateway's added cost (not a test: the machine's load shows in the figures), against the
// real primesh-server on 127.0.0.1:
//   1. unary latency, median and p90 of N calls of ListJobs and GetJob: directly (gRPC) and
//      through the gateway (gRPC over HTTP/2, gRPC-Web and Connect JSON over HTTP/1.1);
//   2. a 100 MiB upload: WriteUpload (client streaming) directly and through the gateway over
//      gRPC, and WriteUploadChunk (the browser's path) through the gateway over gRPC-Web;
//   3. 100 MiB of ReadArtifact (a job's largest artifact, read repeatedly), directly and through
//      the gateway.
//   node deploy/gateway/bench/figures.mjs [N] [unary]   (scripts/gateway-figures runs it;
//   `unary` stops after 1.)
import { createHash } from "node:crypto";
import { readFileSync } from "node:fs";
import { createClient } from "@connectrpc/connect";
import { createConnectTransport, createGrpcTransport, createGrpcWebTransport } from "@connectrpc/connect-node";
import { Reconstruction } from "../gen/primesh/v1/reconstruction_service_pb.js";
import { Job_State } from "../gen/primesh/v1/resources_pb.js";
import { boxScan, crc32c, startGateway, startServer } from "../test/processes.mjs";

const N = Number(process.argv[2] ?? 300);
const MiB = 1 << 20;
const server = await startServer({ extraArgs: ["--max-upload-mib", "512"] });
const gateway = await startGateway(server.address, { args: ["--static", ""] });
const plain = { acceptCompression: [] };
const clients = {
  "direct gRPC": createClient(Reconstruction, createGrpcTransport({ ...plain, baseUrl: `http://${server.address}` })),
  "gateway gRPC (h2c)": createClient(Reconstruction, createGrpcTransport({ ...plain, baseUrl: gateway.url })),
  "gateway gRPC-Web (HTTP/1.1)": createClient(Reconstruction, createGrpcWebTransport({ ...plain, baseUrl: gateway.url, httpVersion: "1.1" })),
  "gateway Connect JSON (HTTP/1.1)": createClient(Reconstruction, createConnectTransport({ ...plain, baseUrl: gateway.url, httpVersion: "1.1" })),
};
const direct = clients["direct gRPC"];

function quantile(sorted, q) {
  return sorted[Math.min(sorted.length - 1, Math.floor(q * sorted.length))];
}

// CPU seconds (user + system) the gateway process has used: what a call costs it, whatever the
// machine's load does to the wall time.
function gatewayCpuSeconds() {
  const fields = readFileSync(`/proc/${gateway.pid}/stat`, "utf8").split(") ")[1].split(" ");
  return (Number(fields[11]) + Number(fields[12])) / 100; // utime, stime in clock ticks (USER_HZ)
}

async function timed(call, n) {
  for (let i = 0; i < 20; i++) await call(); // warm connections and JITs
  const ms = [];
  for (let i = 0; i < n; i++) {
    const t = performance.now();
    await call();
    ms.push(performance.now() - t);
  }
  return ms.sort((a, b) => a - b);
}

// A finished job (a 100 000-point box: labels.ply is 3.7 MB, read in 1 MiB chunks), so that GetJob
// returns a job with a result and ReadArtifact streams several chunks per call.
async function finishedJob() {
  const data = boxScan(100_000, 2);
  const sha256 = createHash("sha256").update(data).digest("hex");
  const upload = await direct.startUpload({ sizeBytes: BigInt(data.length), sha256, fileName: "box.xyz" });
  await direct.writeUpload((async function* () {
    for (let at = 0; at < data.length; at += upload.chunkSize) {
      const piece = data.subarray(at, at + upload.chunkSize);
      yield { name: upload.name, writeOffset: BigInt(at), data: piece, crc32c: crc32c(piece) };
    }
  })());
  const job = await direct.createJob({ upload: upload.name });
  let last;
  for await (const snapshot of direct.watchJob({ name: job.name })) last = snapshot;
  if (last.state !== Job_State.SUCCEEDED) throw new Error(`${job.name}: ${last.error?.message}`);
  return last;
}

const job = await finishedJob();
console.log(`primesh-server ${server.address}, gateway ${gateway.address}; N = ${N} calls each, one at a time`);
for (const [label, call] of [
  ["ListJobs", (c) => c.listJobs({ pageSize: 10 })],
  ["GetJob", (c) => c.getJob({ name: job.name })],
]) {
  let base;
  for (const [name, client] of Object.entries(clients)) {
    const cpu = gatewayCpuSeconds();
    const ms = await timed(() => call(client), N);
    const cpuMs = ((gatewayCpuSeconds() - cpu) * 1000) / (N + 20);
    const median = quantile(ms, 0.5);
    base ??= median;
    const added = name === "direct gRPC" ? "" : `, adds ${(median - base).toFixed(3)} ms; gateway CPU ${cpuMs.toFixed(2)} ms/call`;
    console.log(`${label.padEnd(8)} ${name.padEnd(32)} median ${median.toFixed(3)} ms, p90 ${quantile(ms, 0.9).toFixed(3)} ms${added}`);
  }
}

if (process.argv[3] === "unary") {
  await gateway.stop();
  await server.stop();
  process.exit(0);
}

// 100 MiB: a box scan padded with comment lines (the server checks crc32c and sha256, fsyncs
// every chunk; the job itself is not run).
const big = Buffer.alloc(100 * MiB, "#".charCodeAt(0));
const scan = boxScan(2000, 1);
scan.copy(big);
for (let at = scan.length + 1023; at < big.length; at += 1024) big[at] = 0x0a;
const sha256 = createHash("sha256").update(big).digest("hex");
const chunkSize = MiB;
const crcs = [];
for (let at = 0; at < big.length; at += chunkSize) crcs.push(crc32c(big.subarray(at, at + chunkSize)));

async function streamed(client) {
  const upload = await client.startUpload({ sizeBytes: BigInt(big.length), sha256 });
  const t = performance.now();
  const done = await client.writeUpload((async function* () {
    for (let at = 0, i = 0; at < big.length; at += chunkSize, i++) {
      yield { name: upload.name, writeOffset: BigInt(at), data: big.subarray(at, at + chunkSize), crc32c: crcs[i] };
    }
  })());
  if (done.committedSize !== BigInt(big.length)) throw new Error("upload incomplete");
  return performance.now() - t;
}

async function chunked(client) {
  const upload = await client.startUpload({ sizeBytes: BigInt(big.length), sha256 });
  const t = performance.now();
  for (let at = 0, i = 0; at < big.length; at += chunkSize, i++) {
    await client.writeUploadChunk({ name: upload.name, writeOffset: BigInt(at), data: big.subarray(at, at + chunkSize), crc32c: crcs[i] });
  }
  return performance.now() - t;
}

const report = (what, ms, base) =>
  console.log(`${what.padEnd(58)} ${(ms / 1000).toFixed(2)} s = ${(100 / (ms / 1000)).toFixed(0)} MiB/s` +
              (base ? `, adds ${((ms - base) / 1000).toFixed(2)} s (${((100 * (ms - base)) / base).toFixed(0)} %)` : ""));
const upDirect = await streamed(direct);
report("upload 100 MiB: WriteUpload direct gRPC", upDirect);
report("upload 100 MiB: WriteUpload gateway gRPC (h2c)", await streamed(clients["gateway gRPC (h2c)"]), upDirect);
const chunkDirect = await chunked(direct);
report("upload 100 MiB: WriteUploadChunk direct gRPC", chunkDirect);
report("upload 100 MiB: WriteUploadChunk gateway gRPC (h2c)", await chunked(clients["gateway gRPC (h2c)"]), chunkDirect);
report("upload 100 MiB: WriteUploadChunk gateway gRPC-Web (browser path)", await chunked(clients["gateway gRPC-Web (HTTP/1.1)"]), chunkDirect);

// ReadArtifact: the job's largest artifact, read repeatedly up to 100 MiB in all.
const largest = job.result.artifacts.reduce((a, b) => (a.sizeBytes > b.sizeBytes ? a : b));
const rounds = Math.max(1, Math.round((100 * MiB) / Number(largest.sizeBytes)));
async function download(client) {
  const t = performance.now();
  let bytes = 0;
  for (let r = 0; r < rounds; r++) {
    for await (const chunk of client.readArtifact({ job: job.name, kind: largest.kind })) bytes += chunk.data.length;
  }
  return { ms: performance.now() - t, bytes };
}
const readDirect = await download(direct);
for (const [name, client] of Object.entries(clients)) {
  if (name.includes("JSON")) continue; // base64 in JSON: not a download path
  const { ms, bytes } = name === "direct gRPC" ? readDirect : await download(client);
  const mib = bytes / MiB;
  console.log(`${`ReadArtifact ${largest.fileName} x${rounds} (${mib.toFixed(0)} MiB): ${name}`.padEnd(58)} ` +
              `${(ms / 1000).toFixed(2)} s = ${(mib / (ms / 1000)).toFixed(0)} MiB/s` +
              (name === "direct gRPC" ? "" : `, adds ${((ms - readDirect.ms) / 1000).toFixed(2)} s`));
}
await gateway.stop();
await server.stop();
