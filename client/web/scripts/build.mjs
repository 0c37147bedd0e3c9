// Builds the viewer into dist/ (build output, not committed): generates the primesh.v1 TypeScript
// code with protoc + protoc-gen-es into src/gen/, bundles src/main.ts with esbuild, and copies the
// page, its style and the draco3d decoder (served locally: the page loads nothing from elsewhere).
//   node scripts/build.mjs [--dev]   (--dev: no minification, inline source map)
import { execFileSync } from "node:child_process";
import { copyFileSync, mkdirSync, rmSync } from "node:fs";
import { dirname, join } from "node:path";
import { fileURLToPath } from "node:url";
import * as esbuild from "esbuild";

const here = dirname(dirname(fileURLToPath(import.meta.url)));
const dev = process.argv.includes("--dev");
const gen = join(here, "src", "gen");
const dist = join(here, "dist");

rmSync(gen, { recursive: true, force: true });
mkdirSync(gen, { recursive: true });
execFileSync("protoc", [
  `-I${join(here, "..", "..", "proto")}`,
  `--plugin=protoc-gen-es=${join(here, "node_modules", ".bin", "protoc-gen-es")}`,
  `--es_out=${gen}`,
  "--es_opt=target=ts,import_extension=js",
  "google/rpc/status.proto",
  "primesh/v1/resources.proto",
  "primesh/v1/reconstruction_service.proto",
], { stdio: "inherit" });

rmSync(dist, { recursive: true, force: true });
mkdirSync(join(dist, "draco"), { recursive: true });
await esbuild.build({
  entryPoints: [join(here, "src", "main.ts")],
  bundle: true,
  format: "esm",
  target: "es2022",
  minify: !dev,
  sourcemap: dev ? "inline" : "linked",
  outfile: join(dist, "viewer.js"),
  logLevel: "warning",
});
copyFileSync(join(here, "static", "index.html"), join(dist, "index.html"));
copyFileSync(join(here, "static", "style.css"), join(dist, "style.css"));
// DRACOLoader runs the decoder in a Web Worker from `draco_wasm_wrapper.js` + `draco_decoder.wasm`;
// draco3d's Emscripten module is that wrapper (it detects a worker and takes wasmBinary).
const draco = join(here, "node_modules", "draco3d");
copyFileSync(join(draco, "draco_decoder_nodejs.js"), join(dist, "draco", "draco_wasm_wrapper.js"));
copyFileSync(join(draco, "draco_decoder.wasm"), join(dist, "draco", "draco_decoder.wasm"));
console.log(`viewer: ${dist}`);
