// The gateway as a library: one port that speaks HTTP/1.1 (gRPC-Web, Connect, the viewer's files,
// /healthz) and cleartext HTTP/2 (gRPC, and the same again), forwarding primesh.v1.Reconstruction
// to the backend over gRPC.
import { readFileSync } from "node:fs";
import http from "node:http";
import http2 from "node:http2";
import net from "node:net";
import { connectNodeAdapter, createGrpcTransport } from "@connectrpc/connect-node";
import { Reconstruction } from "../gen/primesh/v1/reconstruction_service_pb.js";
import { corsHandler } from "./cors.mjs";
import { forwardingService } from "./forward.mjs";
import { healthz } from "./health.mjs";
import { staticFiles } from "./static_files.mjs";

/**
 * The backend transport: gRPC over HTTP/2 to `backend` ("HOST:PORT"); TLS when `caFile` is given
 * (the server's --tls-cert), cleartext otherwise.
 */
export function backendTransport(backend, { caFile } = {}) {
  return createGrpcTransport({
    baseUrl: `${caFile ? "https" : "http"}://${backend}`,
    nodeOptions: caFile ? { ca: readFileSync(caFile) } : {},
    idleConnectionTimeoutMs: 60_000,
    // Artifacts are Draco or binary PLY already: compressing them on loopback only costs CPU.
    acceptCompression: [],
  });
}

/**
 * A gateway not yet listening. Options: backend ("HOST:PORT", required), staticDir (the viewer;
 * null = none), corsOrigins (list; [] = no CORS), caFile, log (a function of one logfmt line).
 * Returns { server: net.Server, close(): Promise }.
 */
export function createGateway({ backend, staticDir = null, corsOrigins = [], caFile, log }) {
  const transport = backendTransport(backend, { caFile });
  const logLine = log ?? ((line) => process.stderr.write(line + "\n"));
  const rpc = connectNodeAdapter({
    acceptCompression: [], // see backendTransport: pass bytes through as they are
    // The server takes messages of up to 4 MiB (1 MiB chunks); a larger one is refused here,
    // before it is held in memory whole.
    readMaxBytes: 8 << 20,
    routes: (router) =>
      router.service(
        Reconstruction,
        forwardingService(Reconstruction, transport, {
          log: (method, code, ms) => logLine(`method=${method} code=${code} ms=${ms.toFixed(1)}`),
        }),
      ),
    fallback: (req, res) => files(req, res),
  });
  // A failure of /healthz or of a file must not end the gateway (an unhandled rejection would).
  const guarded = (serve) => (req, res) =>
    Promise.resolve(serve(req, res)).catch((e) => {
      logLine(`path=${JSON.stringify(req.url)} error=${JSON.stringify(String(e?.message ?? e))}`);
      if (res.headersSent) res.destroy();
      else res.writeHead(500).end();
    });
  const health = guarded(healthz(transport));
  const files = guarded(staticFiles(staticDir));
  const cors = corsHandler(corsOrigins);
  const handler = (req, res) => {
    if (cors(req, res)) return;
    const path = req.url.split("?")[0];
    if (path === "/healthz") return void health(req, res);
    rpc(req, res);
  };

  // Node's cleartext HTTP/2 server does not accept HTTP/1.1, so each connection goes to one of
  // two servers by its first bytes: HTTP/2 starts with the preface "PRI * HTTP/2.0".
  const h1 = http.createServer({ requestTimeout: 0 }, handler);
  const h2 = http2.createServer({}, handler);
  const sockets = new Set();
  // No Nagle: a small answer (a unary reply, a trailer) goes out at once, not after the ACK.
  const server = net.createServer({ noDelay: true }, (socket) => {
    sockets.add(socket);
    socket.on("close", () => sockets.delete(socket));
    socket.once("data", (first) => {
      socket.pause();
      socket.unshift(first);
      (first.subarray(0, 3).toString("latin1") === "PRI" ? h2 : h1).emit("connection", socket);
      process.nextTick(() => socket.resume());
    });
  });
  const close = () =>
    new Promise((resolve) => {
      server.close(() => resolve());
      h1.closeIdleConnections?.();
      // Streams still open (a WatchJob) would hold the port for ever: give them a moment.
      setTimeout(() => sockets.forEach((s) => s.destroy()), 2000).unref();
      if (sockets.size === 0) resolve();
    });
  return { server, close };
}
