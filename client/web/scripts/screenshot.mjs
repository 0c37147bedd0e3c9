// A screenshot of the viewer on a real scan, for the docs: primesh-server and the gateway on
// 127.0.0.1, the scan uploaded through the page in headless Chromium, the page captured once the
// job is done.
//   node scripts/screenshot.mjs SCAN OUT.png [--points]   ($PRIMESH_SERVER, default build/bin)
import { writeFileSync } from "node:fs";
import { basename, dirname, join, resolve } from "node:path";
import { fileURLToPath } from "node:url";
import { startGateway, startServer } from "../../../deploy/gateway/test/processes.mjs";
import { findChromium, launch, waitForEnd } from "../test/browser.mjs";

const [scan, out] = process.argv.slice(2).filter((a) => !a.startsWith("--"));
if (!scan || !out) {
  console.error("usage: node scripts/screenshot.mjs SCAN OUT.png [--points]");
  process.exit(2);
}
const chromium = findChromium();
if (!chromium) throw new Error("no chromium (apt-get install chromium)");
const dist = join(dirname(dirname(fileURLToPath(import.meta.url))), "dist");
const server = await startServer({ extraArgs: ["--threads-per-job", "2"] });
const gateway = await startGateway(server.address, { args: ["--static", dist] });
const browser = await launch(chromium, { width: 1400, height: 860 });
try {
  const page = await browser.newPage();
  await page.goto(`${gateway.url}/`, { waitUntil: "load" });
  const input = await page.$("#file");
  await input.uploadFile(resolve(scan));
  const end = await waitForEnd(page, 15 * 60_000);
  if (end.state !== "done") throw new Error(`${basename(scan)}: ${end.state}: ${end.error}`);
  if (process.argv.includes("--points")) {
    await page.click("#show-points");
    await new Promise((r) => setTimeout(r, 2000));
  }
  await new Promise((r) => setTimeout(r, 1000));
  writeFileSync(out, await page.screenshot({ type: "png" }));
  console.log(`${out}: ${end.job}, ${end.shapes.length} meshed shapes`);
} finally {
  await browser.close();
  await gateway.stop();
  await server.stop();
}
