#!/usr/bin/env node
// primesh-gateway: gRPC-Web, Connect and gRPC in front of primesh-server, and the viewer at `/`.
//   node src/main.mjs --backend HOST:PORT [--listen HOST:PORT] [--static DIR]
//                     [--cors-origin ORIGIN[,ORIGIN…]|*] [--backend-ca CA.pem]
// The first stdout line is `listening on HOST:PORT` (the bound port when --listen asks for 0).
import { dirname, join, resolve } from "node:path";
import { fileURLToPath } from "node:url";
import { parseArgs } from "node:util";
import { createGateway } from "./gateway.mjs";

const usage = `usage: primesh-gateway --backend HOST:PORT [--listen HOST:PORT] [--static DIR]
                       [--cors-origin ORIGINS|*] [--backend-ca CA.pem]
  --backend      primesh-server's gRPC address (required)
  --listen       where to serve (default 127.0.0.1:8080; port 0 = any free port)
  --static       the viewer's files, served at / (default client/web/dist; "" = none)
  --cors-origin  origins allowed to call from a browser, comma separated, or * (default: none;
                 also PRIMESH_GATEWAY_CORS_ORIGINS)
  --backend-ca   CA certificate to reach a backend that serves TLS`;

function splitHostPort(value, flag) {
  const match = /^\[?([^\]]*)\]?:(\d+)$/.exec(value ?? "");
  if (!match) throw new Error(`${flag}: expected HOST:PORT, got "${value}"`);
  return { host: match[1], port: Number(match[2]) };
}

function main() {
  let values;
  try {
    ({ values } = parseArgs({
      options: {
        backend: { type: "string" },
        listen: { type: "string", default: "127.0.0.1:8080" },
        static: { type: "string" },
        "cors-origin": { type: "string", default: process.env.PRIMESH_GATEWAY_CORS_ORIGINS ?? "" },
        "backend-ca": { type: "string" },
        help: { type: "boolean", short: "h" },
      },
    }));
    if (values.help) {
      console.log(usage);
      return;
    }
    if (!values.backend) throw new Error("--backend is required");
    splitHostPort(values.backend, "--backend");
  } catch (e) {
    console.error(`primesh-gateway: ${e.message}\n${usage}`);
    process.exit(2);
  }
  const { host, port } = splitHostPort(values.listen, "--listen");
  const repo = join(dirname(fileURLToPath(import.meta.url)), "..", "..", "..");
  const staticDir = values.static ?? join(repo, "client", "web", "dist");
  const gateway = createGateway({
    backend: values.backend,
    staticDir: staticDir === "" ? null : resolve(staticDir),
    corsOrigins: values["cors-origin"].split(",").map((s) => s.trim()).filter(Boolean),
    caFile: values["backend-ca"],
  });
  gateway.server.on("error", (e) => {
    console.error(`primesh-gateway: --listen ${values.listen}: ${e.message}`);
    process.exit(1);
  });
  gateway.server.listen(port, host, () => {
    const address = gateway.server.address();
    const shown = address.family === "IPv6" ? `[${address.address}]` : address.address;
    console.log(`listening on ${shown}:${address.port}`);
    console.error(`gateway=up backend=${values.backend} static=${staticDir || "none"}`);
  });
  for (const signal of ["SIGTERM", "SIGINT"]) {
    process.on(signal, () => gateway.close().then(() => process.exit(0)));
  }
}

main();
