// Generates the ECMAScript code of primesh.v1 (and the health service) into gen/ with Debian's
// protoc and protoc-gen-es from node_modules. gen/ is build output, not committed, so the code
// always matches proto/primesh/v1.
//   node scripts/generate.mjs [OUT_DIR] [--target js|ts]   (defaults: gen, js)
import { execFileSync } from "node:child_process";
import { mkdirSync, rmSync } from "node:fs";
import { dirname, join, resolve } from "node:path";
import { fileURLToPath } from "node:url";

const here = dirname(dirname(fileURLToPath(import.meta.url)));
const args = process.argv.slice(2);
const targetAt = args.indexOf("--target");
const target = targetAt >= 0 ? args.splice(targetAt, 2)[1] : "js";
const out = resolve(args[0] ?? join(here, "gen"));
const repoProto = join(here, "..", "..", "proto");
const plugin = join(here, "node_modules", ".bin", "protoc-gen-es");

rmSync(out, { recursive: true, force: true });
mkdirSync(out, { recursive: true });
execFileSync(
  "protoc",
  [
    `-I${repoProto}`,
    `-I${join(here, "proto")}`,
    `--plugin=protoc-gen-es=${plugin}`,
    `--es_out=${out}`,
    `--es_opt=target=${target},import_extension=js`,
    "google/rpc/status.proto",
    "primesh/v1/resources.proto",
    "primesh/v1/reconstruction_service.proto",
    "grpc/health/v1/health.proto",
  ],
  { stdio: "inherit" },
);
