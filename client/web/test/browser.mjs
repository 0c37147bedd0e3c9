// Drives the viewer in Debian's headless Chromium through puppeteer-core (which downloads no
// browser): shared by the browser test and scripts/screenshot.mjs.
import { existsSync } from "node:fs";
import puppeteer from "puppeteer-core";

/** The system Chromium ($CHROMIUM, else Debian's), or null when it is not installed. */
export function findChromium() {
  for (const path of [process.env.CHROMIUM, "/usr/bin/chromium", "/usr/bin/chromium-browser"]) {
    if (path && existsSync(path)) return path;
  }
  return null;
}

/** A headless Chromium with WebGL 2 on SwiftShader (no GPU here). */
export function launch(executablePath, { width = 1280, height = 800 } = {}) {
  return puppeteer.launch({
    executablePath,
    headless: true,
    defaultViewport: { width, height },
    args: [
      "--enable-unsafe-swiftshader", "--use-angle=swiftshader", "--ignore-gpu-blocklist",
      // Root in a container has no user namespaces for Chromium's sandbox.
      ...(process.getuid?.() === 0 ? ["--no-sandbox"] : []),
    ],
  });
}

/** Resolves with the viewer's final state (done / failed / cancelled / error) once it has one. */
export async function waitForEnd(page, timeoutMs) {
  await page.waitForFunction(
    () => ["done", "failed", "cancelled", "error"].includes(document.body.dataset.state),
    { timeout: timeoutMs, polling: 200 },
  );
  return page.evaluate(() => ({ ...window.primeshViewer }));
}

/**
 * Pixel statistics of a PNG screenshot (decoded by the page itself, so no image library is
 * needed): the fraction of pixels that differ from `background` and the count of distinct colours.
 */
export function pixelStats(page, png, background = [0xf4, 0xf5, 0xf7]) {
  return page.evaluate(async (b64, bg) => {
    const image = new Image();
    image.src = `data:image/png;base64,${b64}`;
    await image.decode();
    const canvas = Object.assign(document.createElement("canvas"), { width: image.width, height: image.height });
    const context = canvas.getContext("2d");
    context.drawImage(image, 0, 0);
    const { data } = context.getImageData(0, 0, image.width, image.height);
    let differing = 0;
    const colours = new Set();
    for (let i = 0; i < data.length; i += 4) {
      const d = Math.abs(data[i] - bg[0]) + Math.abs(data[i + 1] - bg[1]) + Math.abs(data[i + 2] - bg[2]);
      if (d > 24) differing++;
      colours.add((data[i] << 16) | (data[i + 1] << 8) | data[i + 2]);
    }
    return { width: image.width, height: image.height, foreground: differing / (data.length / 4), colours: colours.size };
  }, Buffer.from(png).toString("base64"), background);
}
