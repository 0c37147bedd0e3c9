// The viewer in a real browser: Debian's headless Chromium (WebGL 2 on SwiftShader) through
// puppeteer-core opens the page the gateway serves in front of a real primesh-server (with a
// bearer token), shows the error of a call without the token, then uploads a generated box scan
// with the token entered once and waits for the job. Asserts the legend (six planes), a canvas
// that is not blank (pixel statistics of a screenshot), hover highlighting, the mesh.glb that
// three.js's GLTFLoader + DRACOLoader loaded (one mesh primitive per shape, triangle counts equal
// to mesh.drc's per-face primitive_id and to GetJobResult), and a download of mesh.drc that
// draco3d decodes. Then `?job=` opens that job in a new page, a dropped file that holds no points
// fails in words, and Cancel ends a running job. Screenshots go to $PRIMESH_TEST_ARTIFACTS
// (default build/test-artifacts/web).
// Exits 77 (ctest: skipped) where Chromium is not installed.
import assert from "node:assert/strict";
import { existsSync, mkdirSync, mkdtempSync, readdirSync, readFileSync, writeFileSync } from "node:fs";
import { tmpdir } from "node:os";
import { dirname, join } from "node:path";
import { after, before, test } from "node:test";
import { fileURLToPath } from "node:url";
import draco3d from "draco3d";
import { boxScan, startGateway, startServer } from "../../../deploy/gateway/test/processes.mjs";
import { findChromium, launch, pixelStats, waitForEnd } from "./browser.mjs";

const chromium = findChromium();
if (!chromium) {
  console.log("SKIPPED: the browser test needs Debian's chromium (scripts/setup installs it; " +
              "it could not be installed here)");
  process.exit(77);
}
const web = dirname(dirname(fileURLToPath(import.meta.url)));
const repo = join(web, "..", "..");
const dist = join(web, "dist");
const artifacts = process.env.PRIMESH_TEST_ARTIFACTS ?? join(repo, "build", "test-artifacts", "web");
const TOKEN = "browser-test-token";
let server, gateway, browser, page, work;

before(async () => {
  assert.ok(existsSync(join(dist, "viewer.js")), "no viewer bundle: run scripts/build first");
  mkdirSync(artifacts, { recursive: true });
  work = mkdtempSync(join(tmpdir(), "primesh-browser-"));
  // Every job is held RUNNING for a moment first, so that Cancel can be clicked while it runs.
  server = await startServer({ token: TOKEN, extraArgs: ["--test-job-delay-ms", "2000"] });
  gateway = await startGateway(server.address, { args: ["--static", dist], logFile: join(artifacts, "gateway.log") });
  browser = await launch(chromium);
  page = await browser.newPage();
  page.on("console", (m) => m.type() === "error" && console.log(`page: ${m.text()}`));
  page.on("pageerror", (e) => console.log(`page error: ${e.message}`));
  const cdp = await page.createCDPSession();
  await cdp.send("Browser.setDownloadBehavior", { behavior: "allow", downloadPath: work });
  await page.goto(gateway.url + "/", { waitUntil: "load" });
});

after(async () => {
  await browser?.close();
  await gateway?.stop();
  const code = await server?.stop();
  assert.equal(code, 0, "primesh-server should stop with exit 0 on SIGTERM");
});

async function chooseFile(name, bytes) {
  const path = join(work, name);
  writeFileSync(path, bytes);
  const input = await page.$("#file");
  await input.uploadFile(path);
}

test("without the token the error is shown in words", { timeout: 30_000 }, async () => {
  await chooseFile("box.xyz", boxScan());
  const end = await waitForEnd(page, 20_000);
  assert.equal(end.state, "error");
  const shown = await page.$eval("#error", (e) => (e.hidden ? "" : e.textContent));
  assert.match(shown, /Unauthenticated/);
  assert.match(shown, /bearer token/);
});

let viewer;
test("with the token entered once, a box scan becomes six shapes", { timeout: 120_000 }, async () => {
  await page.type("#token", TOKEN);
  await page.click("#token-form button");
  await page.reload({ waitUntil: "load" }); // the token outlives the page
  assert.equal(await page.$eval("#token-state", (e) => e.textContent), "token saved");
  await chooseFile("box.xyz", boxScan());
  viewer = await waitForEnd(page, 100_000);
  assert.equal(viewer.state, "done", viewer.error);
  assert.equal(await page.$eval("#job-state", (e) => e.textContent), "SUCCEEDED");
  assert.equal(await page.$eval("#upload-bar", (e) => e.style.width), "100%");
  const types = await page.$$eval("#legend li", (rows) => rows.map((r) => r.dataset.type));
  assert.deepEqual(types, ["plane", "plane", "plane", "plane", "plane", "plane"]);
  const params = await page.$eval("#legend li .params", (e) => e.textContent);
  assert.match(params, /normal \(.*\), d /);
});

test("the canvas shows the mesh, and hovering it highlights a shape", { timeout: 30_000 }, async () => {
  await new Promise((r) => setTimeout(r, 500)); // the frame after the last change
  const viewport = await page.$("#viewport");
  const shot = await viewport.screenshot({ path: join(artifacts, "viewer-box.png") });
  await page.screenshot({ path: join(artifacts, "viewer-box-page.png") });
  const stats = await pixelStats(page, shot);
  console.log(`canvas: ${stats.width}x${stats.height}, ${(100 * stats.foreground).toFixed(1)} % drawn, ${stats.colours} colours`);
  assert.ok(stats.foreground > 0.05, `the canvas is nearly blank: ${JSON.stringify(stats)}`);
  assert.ok(stats.colours > 64, `too few colours for a lit mesh: ${JSON.stringify(stats)}`);
  // The camera looks at the box's centre: the ray through the middle of the view hits a face.
  const box = await viewport.boundingBox();
  await page.mouse.move(box.x + box.width / 2, box.y + box.height / 2);
  await page.waitForSelector("#legend li.active", { timeout: 5000 });
  await new Promise((r) => setTimeout(r, 300));
  await viewport.screenshot({ path: join(artifacts, "viewer-box-hover.png") });
  // The point cloud under the mesh, loaded on demand from labels.ply.
  await page.mouse.move(box.x + 5, box.y + 5);
  await page.click("#show-points");
  await new Promise((r) => setTimeout(r, 1500));
  assert.equal(await page.$eval("#error", (e) => e.hidden), true, "no error while loading the points");
  await viewport.screenshot({ path: join(artifacts, "viewer-box-points.png") });
});

// Per shape id, the triangles of a Draco mesh whose faces carry the `primitive_id` attribute.
async function trianglesPerShape(drc) {
  const module = await draco3d.createDecoderModule({});
  const decoder = new module.Decoder();
  const mesh = new module.Mesh();
  const status = decoder.DecodeArrayToMesh(drc, drc.length, mesh);
  assert.ok(status.ok(), `mesh.drc does not decode: ${status.error_msg()}`);
  const id = decoder.GetAttributeIdByMetadataEntry(mesh, "name", "primitive_id");
  assert.ok(id >= 0, "mesh.drc has no primitive_id attribute");
  const attribute = decoder.GetAttribute(mesh, id);
  const values = new module.DracoUInt32Array();
  decoder.GetAttributeUInt32ForAllPoints(mesh, attribute, values);
  const face = new module.DracoInt32Array();
  const counts = new Map();
  for (let f = 0; f < mesh.num_faces(); f++) {
    decoder.GetFaceFromMesh(mesh, f, face);
    const shape = values.GetValue(face.GetValue(0));
    counts.set(shape, (counts.get(shape) ?? 0) + 1);
  }
  const faces = mesh.num_faces();
  for (const o of [values, face, attribute, mesh, decoder]) module.destroy(o);
  return { faces, counts };
}

async function download(kind, name) {
  await page.click(`#downloads button[data-kind="${kind}"]`);
  const file = join(work, name);
  const partial = () => readdirSync(work).some((f) => f.endsWith(".crdownload"));
  for (let i = 0; i < 100 && !(existsSync(file) && !partial()); i++) {
    await new Promise((r) => setTimeout(r, 100));
  }
  assert.ok(existsSync(file), `${name} was not downloaded`);
  return new Uint8Array(readFileSync(file));
}

test("a download of mesh.drc decodes, and mesh.glb matches it shape by shape", { timeout: 60_000 }, async () => {
  const { faces, counts } = await trianglesPerShape(await download("MESH_DRACO", "mesh.drc"));
  const report = JSON.parse(new TextDecoder().decode(await download("REPORT", "report.json")));
  // The summary, asked through the gateway like any client (Connect JSON).
  const answer = await fetch(`${gateway.url}/primesh.v1.Reconstruction/GetJobResult`, {
    method: "POST",
    headers: { "Content-Type": "application/json", Authorization: `Bearer ${TOKEN}` },
    body: JSON.stringify({ name: viewer.job }),
  });
  assert.equal(answer.status, 200);
  const summary = (await answer.json()).summary;
  assert.equal(faces, report.mesh.triangles);
  assert.equal(Number(summary.meshFaces), report.mesh.triangles, "GetJobResult's mesh_faces");
  assert.equal(Number(summary.meshVertices), report.mesh.vertices, "GetJobResult's mesh_vertices");
  // The viewer's mesh came from mesh.glb through GLTFLoader + DRACOLoader (draco3d's decoder).
  const glb = new Map(viewer.shapes.map((s) => [s.primitive, s.triangles]));
  assert.equal(viewer.shapes.length, glb.size, "one mesh primitive per shape");
  assert.equal(glb.size, counts.size);
  assert.equal(glb.size, report.mesh.regions - report.mesh.skipped_regions);
  for (const [shape, triangles] of counts) assert.equal(glb.get(shape), triangles, `shape ${shape}`);
  const total = viewer.shapes.reduce((sum, s) => sum + s.triangles, 0);
  assert.equal(total, report.mesh.triangles);
  console.log(`mesh.glb: ${glb.size} mesh primitives, ${total} triangles: as mesh.drc, report.json and GetJobResult`);
});

test("?job=jobs/ID (the URL scripts/demo prints) opens a finished job", { timeout: 60_000 }, async () => {
  const other = await browser.newPage();
  try {
    await other.goto(`${gateway.url}/?job=${encodeURIComponent(viewer.job)}`, { waitUntil: "load" });
    const end = await waitForEnd(other, 30_000);
    assert.equal(end.state, "done", end.error);
    assert.equal(await other.$$eval("#legend li", (rows) => rows.length), 6);
  } finally {
    await other.close();
  }
});

// A file dropped on the drop zone, as a user drags one from the desktop.
async function dropFile(name, text) {
  await page.evaluate((fileName, content) => {
    const data = new DataTransfer();
    data.items.add(new File([content], fileName));
    const zone = document.getElementById("drop");
    zone.dispatchEvent(new DragEvent("dragover", { dataTransfer: data, bubbles: true, cancelable: true }));
    zone.dispatchEvent(new DragEvent("drop", { dataTransfer: data, bubbles: true, cancelable: true }));
  }, name, text);
}

test("a dropped file that is no point cloud: the job's failure is shown in words", { timeout: 60_000 }, async () => {
  await dropFile("notes.xyz", "these are notes, not points\n");
  const end = await waitForEnd(page, 30_000);
  assert.equal(end.state, "failed", end.error);
  assert.equal(await page.$eval("#job-state", (e) => e.textContent), "FAILED");
  const shown = await page.$eval("#error", (e) => e.textContent);
  assert.match(shown, /failed: [A-Za-z]+: .+/);
  console.log(`shown: ${shown}`);
});

test("Cancel stops a running job, and the page says so", { timeout: 60_000 }, async () => {
  await chooseFile("box.xyz", boxScan()); // the same file: its upload is already complete
  await page.waitForFunction(() => document.getElementById("job-state").textContent === "RUNNING",
                             { timeout: 20_000, polling: 50 });
  await page.click("#cancel");
  const end = await waitForEnd(page, 30_000);
  assert.equal(end.state, "cancelled", end.error);
  assert.equal(await page.$eval("#job-state", (e) => e.textContent), "CANCELLED");
  assert.match(await page.$eval("#error", (e) => e.textContent), /cancelled/);
  await page.screenshot({ path: join(artifacts, "viewer-cancelled.png") });
});
