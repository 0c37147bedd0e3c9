// The real processes the web tests run: primesh-server and the gateway on 127.0.0.1 port 0 with a
// temporary data dir, each read from its first stdout line `listening on HOST:PORT`. Shared by the
// gateway's tests and the viewer's browser test (client/web/test/).
import { spawn } from "node:child_process";
import { mkdtempSync, openSync, rmSync, writeFileSync } from "node:fs";
import { tmpdir } from "node:os";
import { dirname, join } from "node:path";
import { createInterface } from "node:readline";
import { fileURLToPath } from "node:url";

const gatewayMain = join(dirname(dirname(fileURLToPath(import.meta.url))), "src", "main.mjs");

// Children still running when this process exits (a test that crashed) are killed with it.
const children = new Set();
process.once("exit", () => children.forEach((child) => child.kill("SIGKILL")));

// Starts `command` and resolves with { process, address } once it prints `listening on`.
function startListening(command, args, logFile, what) {
  const child = spawn(command, args, { stdio: ["ignore", "pipe", openSync(logFile, "a")] });
  children.add(child);
  child.once("exit", () => children.delete(child));
  return new Promise((resolve, reject) => {
    const timer = setTimeout(() => reject(new Error(`${what} did not start in 20 s (${logFile})`)), 20_000);
    child.once("error", (e) => reject(new Error(`${what}: ${e.message}`)));
    child.once("exit", (code) => reject(new Error(`${what} exited with ${code} (${logFile})`)));
    createInterface({ input: child.stdout }).once("line", (line) => {
      clearTimeout(timer);
      if (!line.startsWith("listening on ")) reject(new Error(`${what}: ${line}`));
      else resolve({ process: child, address: line.slice("listening on ".length) });
    });
  });
}

// Sends SIGTERM and waits (SIGKILL after 10 s); resolves with the exit code.
export function stop(child) {
  if (child.exitCode !== null) return Promise.resolve(child.exitCode);
  return new Promise((resolve) => {
    const kill = setTimeout(() => child.kill("SIGKILL"), 10_000);
    child.removeAllListeners("exit");
    child.once("exit", (code) => {
      clearTimeout(kill);
      resolve(code);
    });
    child.kill("SIGTERM");
  });
}

/**
 * primesh-server (path in $PRIMESH_SERVER, default build/bin/primesh-server of this repo) with a
 * temporary data dir; `token` turns on --auth-token-file. Returns { address, dir, stop() }.
 */
export async function startServer({ token, extraArgs = [] } = {}) {
  const dir = mkdtempSync(join(tmpdir(), "primesh-web-"));
  const server = process.env.PRIMESH_SERVER ??
    join(dirname(gatewayMain), "..", "..", "..", "build", "bin", "primesh-server");
  // One thread per job unless told otherwise: the tests share two cores with the rest of ctest.
  const threads = extraArgs.includes("--threads-per-job") ? [] : ["--threads-per-job", "1"];
  const args = ["--listen", "127.0.0.1:0", "--data-dir", join(dir, "data"), ...threads, ...extraArgs];
  if (token) {
    writeFileSync(join(dir, "token"), token);
    args.push("--auth-token-file", join(dir, "token"));
  }
  const { process: child, address } = await startListening(server, args, join(dir, "server.log"), "primesh-server");
  return {
    address,
    dir,
    async stop() {
      const code = await stop(child);
      rmSync(dir, { recursive: true, force: true });
      return code;
    },
  };
}

/** The gateway (src/main.mjs) in front of `backend`. Returns { address, url, stop() }. */
export async function startGateway(backend, { args = [], logFile } = {}) {
  const log = logFile ?? join(mkdtempSync(join(tmpdir(), "primesh-gateway-")), "gateway.log");
  const { process: child, address } = await startListening(
    process.execPath, [gatewayMain, "--backend", backend, "--listen", "127.0.0.1:0", ...args], log, "gateway");
  return { address, url: `http://${address}`, log, pid: child.pid, stop: () => stop(child) };
}

/** A box scan (six planes, 1 × 0.8 × 0.6 m) as XYZ text, seeded: the Python client test's. */
export function boxScan(points = 3000, seed = 5) {
  let state = seed >>> 0;
  const random = () => {
    // xorshift32: deterministic and enough for sampling a box.
    state ^= state << 13; state >>>= 0;
    state ^= state >>> 17;
    state ^= state << 5; state >>>= 0;
    return state / 0x100000000;
  };
  const size = [1.0, 0.8, 0.6];
  const lines = [];
  for (let i = 0; i < points; i++) {
    const p = size.map((s) => random() * s);
    const axis = Math.floor(random() * 3);
    p[axis] = size[axis] * Math.floor(random() * 2);
    lines.push(p.map((v) => v.toFixed(6)).join(" "));
  }
  return Buffer.from(lines.join("\n") + "\n");
}

/** CRC-32C (Castagnoli), the upload protocol's per-chunk checksum. */
export function crc32c(data) {
  let crc = 0xffffffff;
  for (const byte of data) {
    crc ^= byte;
    for (let k = 0; k < 8; k++) crc = crc & 1 ? (crc >>> 1) ^ 0x82f63b78 : crc >>> 1;
  }
  return (crc ^ 0xffffffff) >>> 0;
}
