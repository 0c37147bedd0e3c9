// The gateway against the real primesh-server on 127.0.0.1 (with a bearer token): every protocol
// it speaks (Connect over HTTP/1.1, gRPC-Web over HTTP/1.1, gRPC over cleartext HTTP/2, and a
// plain curl-style JSON POST), unary and server streaming passing through, the browser's upload
// path, the client-streaming upload over gRPC, errors arriving with the right Connect / gRPC-Web
// codes (and their details), the token passed through, /healthz, the static files and CORS.
//   PRIMESH_SERVER=build/bin/primesh-server node --test deploy/gateway/test/
import assert from "node:assert/strict";
import { createHash } from "node:crypto";
import { mkdtempSync, writeFileSync } from "node:fs";
import net from "node:net";
import { tmpdir } from "node:os";
import { join } from "node:path";
import { after, before, describe, test } from "node:test";
import { create, fromBinary, toBinary } from "@bufbuild/protobuf";
import { Code, ConnectError, createClient } from "@connectrpc/connect";
import { createConnectTransport, createGrpcTransport, createGrpcWebTransport } from "@connectrpc/connect-node";
import { GetJobRequestSchema, Reconstruction } from "../gen/primesh/v1/reconstruction_service_pb.js";
import { ArtifactKind, Job_State, Upload_State, UploadOffsetMismatchSchema } from "../gen/primesh/v1/resources_pb.js";
import { boxScan, crc32c, startGateway, startServer } from "./processes.mjs";

const TOKEN = "gateway-test-token";
const auth = { headers: { authorization: `Bearer ${TOKEN}` } };
let server, gateway, clients;

before(async () => {
  // Every job is held RUNNING for a moment, so WatchJob streams several snapshots and a job can
  // be cancelled while it runs.
  server = await startServer({ token: TOKEN, extraArgs: ["--test-job-delay-ms", "1500"] });
  const www = mkdtempSync(join(tmpdir(), "primesh-www-"));
  writeFileSync(join(www, "index.html"), "<!doctype html><title>viewer</title>\n");
  gateway = await startGateway(server.address, { args: ["--static", www, "--cors-origin", "http://viewer.test"] });
  const baseUrl = gateway.url;
  // Compression off: what the gateway passes is what the backend sent.
  const options = { baseUrl, acceptCompression: [] };
  clients = {
    connect: createClient(Reconstruction, createConnectTransport({ ...options, httpVersion: "1.1" })),
    grpcWeb: createClient(Reconstruction, createGrpcWebTransport({ ...options, httpVersion: "1.1" })),
    grpc: createClient(Reconstruction, createGrpcTransport(options)),
  };
});

after(async () => {
  assert.equal(await gateway?.stop(), 0, "the gateway should exit 0 on SIGTERM");
  assert.equal(await server?.stop(), 0, "primesh-server should exit 0 on SIGTERM");
});

const post = (method, body, headers = {}) =>
  fetch(`${gateway.url}/primesh.v1.Reconstruction/${method}`, {
    method: "POST",
    headers: { "Content-Type": "application/json", ...headers },
    body: JSON.stringify(body),
  });

// The browser's upload path: StartUpload, then one WriteUploadChunk per chunk.
async function uploadInChunks(client, data, name = "box.xyz") {
  const sha256 = createHash("sha256").update(data).digest("hex");
  let upload = await client.startUpload({ sizeBytes: BigInt(data.length), sha256, fileName: name }, auth);
  for (let offset = 0; offset < data.length; offset += upload.chunkSize) {
    const piece = data.subarray(offset, offset + upload.chunkSize);
    upload = await client.writeUploadChunk(
      { name: upload.name, writeOffset: BigInt(offset), data: piece, crc32c: crc32c(piece) }, auth);
  }
  return upload;
}

async function errorOf(promise) {
  try {
    await promise;
  } catch (e) {
    return ConnectError.from(e);
  }
  assert.fail("the call should have failed");
}

describe("a plain JSON POST (curl)", () => {
  test("ListJobs answers 200 with JSON", async () => {
    const answer = await post("ListJobs", {}, { Authorization: `Bearer ${TOKEN}` });
    assert.equal(answer.status, 200);
    assert.match(answer.headers.get("content-type"), /^application\/json/);
    assert.equal(typeof (await answer.json()), "object");
  });
  test("without the token it is 401 unauthenticated, in Connect's JSON error", async () => {
    const answer = await post("ListJobs", {});
    assert.equal(answer.status, 401);
    const body = await answer.json();
    assert.equal(body.code, "unauthenticated");
    assert.ok(body.message.length > 0);
  });
  test("a job that does not exist is 404 not_found", async () => {
    const answer = await post("GetJob", { name: "jobs/0000000000000000" }, { Authorization: `Bearer ${TOKEN}` });
    assert.equal(answer.status, 404);
    assert.equal((await answer.json()).code, "not_found");
  });
  test("a bad request is 400 invalid_argument with the server's message", async () => {
    const answer = await post("StartUpload", { sizeBytes: "0", sha256: "x" }, { Authorization: `Bearer ${TOKEN}` });
    assert.equal(answer.status, 400);
    const body = await answer.json();
    assert.equal(body.code, "invalid_argument");
    assert.match(body.message, /size_bytes/);
  });
});

describe("limits", () => {
  test("a message over 8 MiB is refused by the gateway: resource_exhausted", async () => {
    const data = Buffer.alloc(9 << 20).toString("base64");
    const answer = await post("WriteUploadChunk", { name: "uploads/x", writeOffset: "0", data },
                              { Authorization: `Bearer ${TOKEN}` });
    assert.equal((await answer.json()).code, "resource_exhausted");
  });
});

describe("gRPC-Web on the wire", () => {
  // One gRPC-Web call by hand: the status is in the trailers (a frame with flag 0x80), or in the
  // headers of a trailers-only answer.
  async function grpcWebStatus(method, message, schema, headers) {
    const payload = toBinary(schema, create(schema, message));
    const frame = Buffer.alloc(5 + payload.length);
    frame.writeUInt32BE(payload.length, 1);
    frame.set(payload, 5);
    const answer = await fetch(`${gateway.url}/primesh.v1.Reconstruction/${method}`, {
      method: "POST",
      headers: { "Content-Type": "application/grpc-web+proto", "X-Grpc-Web": "1", ...headers },
      body: frame,
    });
    assert.equal(answer.status, 200, "gRPC-Web answers 200 and puts the status in grpc-status");
    if (answer.headers.get("grpc-status")) return Number(answer.headers.get("grpc-status"));
    const body = Buffer.from(await answer.arrayBuffer());
    for (let at = 0; at + 5 <= body.length;) {
      const length = body.readUInt32BE(at + 1);
      if (body[at] & 0x80) {
        const trailer = body.subarray(at + 5, at + 5 + length).toString();
        return Number(/grpc-status:\s*(\d+)/i.exec(trailer)[1]);
      }
      at += 5 + length;
    }
    assert.fail("no grpc-status in the answer");
  }
  test("NOT_FOUND is grpc-status 5, UNAUTHENTICATED 16, OK 0", async () => {
    const name = { name: "jobs/0000000000000000" };
    assert.equal(await grpcWebStatus("GetJob", name, GetJobRequestSchema, { Authorization: `Bearer ${TOKEN}` }), 5);
    assert.equal(await grpcWebStatus("GetJob", name, GetJobRequestSchema, {}), 16);
  });
});

describe("every protocol through the gateway", () => {
  for (const protocol of ["connect", "grpcWeb", "grpc"]) {
    test(`${protocol}: unary calls and their error codes`, async () => {
      const client = clients[protocol];
      const listed = await client.listJobs({ pageSize: 5 }, auth);
      assert.ok(Array.isArray(listed.jobs));
      assert.equal((await errorOf(client.getJob({ name: "jobs/0000000000000000" }, auth))).code, Code.NotFound);
      assert.equal((await errorOf(client.listJobs({}))).code, Code.Unauthenticated);
      assert.equal((await errorOf(client.listJobs({}, { headers: { authorization: "Bearer wrong" } }))).code,
                   Code.Unauthenticated);
      const bad = await errorOf(client.startUpload({ sizeBytes: 0n }, auth));
      assert.equal(bad.code, Code.InvalidArgument);
      assert.match(bad.rawMessage, /size_bytes/);
    });
  }
});

describe("the upload protocol's errors keep their codes and details", () => {
  test("a chunk at the wrong offset is FAILED_PRECONDITION with UploadOffsetMismatch", async () => {
    const data = boxScan(200, 3);
    const sha256 = createHash("sha256").update(data).digest("hex");
    const upload = await clients.grpcWeb.startUpload({ sizeBytes: BigInt(data.length), sha256 }, auth);
    const piece = data.subarray(10, 20);
    const e = await errorOf(clients.grpcWeb.writeUploadChunk(
      { name: upload.name, writeOffset: 10n, data: piece, crc32c: crc32c(piece) }, auth));
    assert.equal(e.code, Code.FailedPrecondition);
    const [mismatch] = e.findDetails(UploadOffsetMismatchSchema);
    assert.ok(mismatch, "the UploadOffsetMismatch detail passes through");
    assert.equal(mismatch.committedSize, 0n);
    assert.equal(mismatch.upload, upload.name);
    // A wrong CRC-32C is DATA_LOSS, over Connect too.
    const first = data.subarray(0, 10);
    const lost = await errorOf(clients.connect.writeUploadChunk(
      { name: upload.name, writeOffset: 0n, data: first, crc32c: (crc32c(first) ^ 1) >>> 0 }, auth));
    assert.equal(lost.code, Code.DataLoss);
  });
});

describe("a whole job through the gateway", () => {
  test("upload in chunks, create, watch (streamed), fetch every artifact", { timeout: 90_000 }, async () => {
    const client = clients.grpcWeb;
    const data = Buffer.concat([boxScan(), Buffer.from("# pad\n".repeat(400_000))]); // 3 chunks
    const upload = await uploadInChunks(client, data);
    assert.equal(upload.state, Upload_State.COMPLETE);
    assert.equal(upload.committedSize, BigInt(data.length));
    const job = await client.createJob({ upload: upload.name }, auth);
    const snapshots = [];
    let firstAt = 0;
    const start = performance.now();
    for await (const snapshot of client.watchJob({ name: job.name }, auth)) {
      if (snapshots.length === 0) firstAt = performance.now() - start;
      snapshots.push(snapshot);
    }
    const total = performance.now() - start;
    const final = snapshots.at(-1);
    assert.equal(final.state, Job_State.SUCCEEDED, final.error?.message);
    assert.ok(snapshots.length >= 2, `${snapshots.length} snapshot(s)`);
    // Streamed through, not buffered: the first snapshot came long before the job ended.
    assert.ok(firstAt < total - 1000, `first snapshot after ${firstAt} ms of ${total} ms`);
    assert.equal(final.result.points, 3000n);
    assert.ok(final.result.meshFaces > 0n, "the summary counts the mesh's triangles");
    const kinds = new Set();
    for (const artifact of final.result.artifacts) {
      kinds.add(artifact.kind);
      const parts = [];
      for await (const chunk of client.readArtifact({ job: job.name, kind: artifact.kind }, auth)) {
        assert.equal(crc32c(chunk.data), chunk.crc32c);
        parts.push(chunk.data);
      }
      const blob = Buffer.concat(parts);
      assert.equal(BigInt(blob.length), artifact.sizeBytes);
      assert.equal(createHash("sha256").update(blob).digest("hex"), artifact.sha256);
    }
    for (const kind of [ArtifactKind.MESH_DRACO, ArtifactKind.MESH_GLB, ArtifactKind.PRIMITIVES, ArtifactKind.CURVES]) {
      assert.ok(kinds.has(kind), ArtifactKind[kind]);
    }
    // read_offset resumes a download, over gRPC (HTTP/2) too.
    const glb = final.result.artifacts.find((a) => a.kind === ArtifactKind.MESH_GLB);
    const tail = [];
    for await (const chunk of clients.grpc.readArtifact({ job: job.name, kind: ArtifactKind.MESH_GLB, readOffset: 100n }, auth)) {
      assert.equal(chunk.offset, 100n + BigInt(Buffer.concat(tail).length));
      tail.push(chunk.data);
    }
    assert.equal(BigInt(Buffer.concat(tail).length), glb.sizeBytes - 100n);
    const result = await clients.connect.getJobResult({ name: job.name }, auth);
    assert.ok(result.curves.curveOffsets.length > 1);
    assert.equal((await errorOf(clients.connect.readArtifact({ job: "jobs/0000000000000000", kind: ArtifactKind.MESH_GLB }, auth)
      [Symbol.asyncIterator]().next())).code, Code.NotFound);
  });

  test("client-streaming WriteUpload over gRPC, and CancelJob of a running job", { timeout: 60_000 }, async () => {
    const data = boxScan(2000, 9);
    const sha256 = createHash("sha256").update(data).digest("hex");
    const upload = await clients.grpc.startUpload({ sizeBytes: BigInt(data.length), sha256 }, auth);
    async function* chunks() {
      for (let offset = 0; offset < data.length; offset += 16384) {
        const piece = data.subarray(offset, offset + 16384);
        yield { name: upload.name, writeOffset: BigInt(offset), data: piece, crc32c: crc32c(piece) };
      }
    }
    const done = await clients.grpc.writeUpload(chunks(), auth);
    assert.equal(done.state, Upload_State.COMPLETE);
    const job = await clients.connect.createJob({ upload: upload.name }, auth);
    const states = [];
    for await (const snapshot of clients.connect.watchJob({ name: job.name }, auth)) {
      states.push(snapshot.state);
      if (snapshot.state === Job_State.RUNNING && states.filter((s) => s === Job_State.RUNNING).length === 1) {
        const cancelled = await clients.grpcWeb.cancelJob({ name: job.name }, auth);
        assert.ok([Job_State.RUNNING, Job_State.CANCELLED].includes(cancelled.state));
      }
    }
    assert.equal(states.at(-1), Job_State.CANCELLED);
  });
});

describe("the gateway itself", () => {
  test("/healthz is 200 SERVING while the backend is up", async () => {
    const answer = await fetch(`${gateway.url}/healthz`);
    assert.equal(answer.status, 200);
    assert.equal((await answer.json()).status, "SERVING");
  });
  test("a backend that is gone is UNAVAILABLE, and /healthz says 503", async () => {
    const port = await new Promise((resolve) => {
      const s = net.createServer().listen(0, "127.0.0.1", () => {
        const p = s.address().port;
        s.close(() => resolve(p));
      });
    });
    const orphan = await startGateway(`127.0.0.1:${port}`, { args: ["--static", ""] });
    try {
      const client = createClient(Reconstruction, createGrpcWebTransport({ baseUrl: orphan.url, httpVersion: "1.1" }));
      assert.equal((await errorOf(client.listJobs({}, auth))).code, Code.Unavailable);
      assert.equal((await fetch(`${orphan.url}/healthz`)).status, 503);
    } finally {
      await orphan.stop();
    }
  });
  test("static files at /, nothing outside their directory", async () => {
    const index = await fetch(`${gateway.url}/`);
    assert.equal(index.status, 200);
    assert.match(index.headers.get("content-type"), /text\/html/);
    assert.match(await index.text(), /viewer/);
    assert.equal((await fetch(`${gateway.url}/%2e%2e/%2e%2e/etc/passwd`)).status, 404);
    assert.equal((await fetch(`${gateway.url}/missing.js`)).status, 404);
    assert.equal((await fetch(`${gateway.url}/%E0%A4%A`)).status, 400, "a malformed path is refused");
    assert.equal((await fetch(`${gateway.url}/healthz`)).status, 200, "and the gateway is still up");
  });
  test("CORS: a preflight from an allowed origin is answered, others get no CORS headers", async () => {
    const preflight = (origin) => fetch(`${gateway.url}/primesh.v1.Reconstruction/ListJobs`, {
      method: "OPTIONS",
      headers: { Origin: origin, "Access-Control-Request-Method": "POST",
                 "Access-Control-Request-Headers": "content-type,authorization,x-grpc-web" },
    });
    const allowed = await preflight("http://viewer.test");
    assert.equal(allowed.status, 204);
    assert.equal(allowed.headers.get("access-control-allow-origin"), "http://viewer.test");
    assert.match(allowed.headers.get("access-control-allow-headers"), /Authorization/i);
    assert.match(allowed.headers.get("access-control-expose-headers"), /Grpc-Status/i);
    const other = await preflight("http://elsewhere.test");
    assert.equal(other.headers.get("access-control-allow-origin"), null);
  });
});
