// Opens a report.html from file:// in headless Debian Chromium (WebGL through
// SwiftShader), as a double-click opens it, and checks what a person would see:
// the splat viewer draws a picture (pixel variance), the picture changes after a
// drag, a camera button jumps to a photo, and the page logs no errors.
//   node report_browser_check.js REPORT_HTML SCREENSHOT_PNG
// Prints one JSON line of findings; exits 1 when a check fails.
"use strict";
const path = require("path");
const fs = require("fs");
const os = require("os");

const [reportPath, screenshotPath] = process.argv.slice(2);
if (!reportPath || !screenshotPath) {
  console.error("usage: node report_browser_check.js REPORT_HTML SCREENSHOT_PNG");
  process.exit(2);
}
const modules = process.env.SALIENTGS_VIEWER_NODE_MODULES;
const { chromium } = require(modules ? path.join(modules, "playwright-core") : "playwright-core");

// Mean and variance of the canvas' grey levels, and a 64x48 thumbnail of them, read in the page.
async function canvasStats(page) {
  return page.evaluate(() => {
    const src = document.querySelector("#splat-viewer canvas");
    const c = document.createElement("canvas");
    c.width = src.width;
    c.height = src.height;
    const ctx = c.getContext("2d");
    ctx.drawImage(src, 0, 0);
    const px = ctx.getImageData(0, 0, c.width, c.height).data;
    let s = 0, s2 = 0;
    const thumb = new Array(64 * 48).fill(0), counts = new Array(64 * 48).fill(0);
    for (let y = 0; y < c.height; ++y) {
      for (let x = 0; x < c.width; ++x) {
        const i = 4 * (y * c.width + x);
        const g = (px[i] + px[i + 1] + px[i + 2]) / 3;
        s += g;
        s2 += g * g;
        const t = Math.floor((y * 48) / c.height) * 64 + Math.floor((x * 64) / c.width);
        thumb[t] += g;
        counts[t] += 1;
      }
    }
    const n = c.width * c.height, mean = s / n;
    return { width: c.width, height: c.height, mean, variance: s2 / n - mean * mean,
             thumb: thumb.map((v, i) => v / Math.max(1, counts[i])) };
  });
}

// Grey-level variance above which the canvas shows something (a blank one has 0).
const kMinVariance = 20;

function meanAbsDiff(a, b) {
  let d = 0;
  for (let i = 0; i < a.length; ++i) d += Math.abs(a[i] - b[i]);
  return d / a.length;
}

async function main() {
  const profile = fs.mkdtempSync(path.join(os.tmpdir(), "salientgs-chromium-"));
  const started = Date.now();
  const context = await chromium.launchPersistentContext(profile, {
    executablePath: process.env.CHROMIUM || "/usr/bin/chromium",
    headless: true,
    // As root, with no GPU: WebGL runs on SwiftShader; a fresh profile (the user data dir); nothing from the network.
    args: ["--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run", "--disable-background-networking",
           "--disable-component-update", "--disable-sync", "--use-angle=swiftshader", "--enable-unsafe-swiftshader"],
    viewport: { width: 1280, height: 900 },
  });
  const findings = { errors: [], phases: {} };
  let last = Date.now();
  const phase = (name) => { findings.phases[name] = (Date.now() - last) / 1000; last = Date.now(); };
  let ok = false;
  try {
    const page = context.pages()[0] || (await context.newPage());
    page.on("console", (m) => { if (m.type() === "error") findings.errors.push(m.text()); });
    page.on("pageerror", (e) => findings.errors.push(String(e)));
    page.on("requestfailed", (r) => findings.errors.push(`failed to load ${r.url()}`));
    phase("launch");
    await page.goto("file://" + path.resolve(reportPath), { waitUntil: "load" });
    phase("load");
    // The viewer marks its canvas once Spark has decoded the splats.
    await page.waitForSelector("#splat-viewer canvas[data-splats]", { timeout: 30000 });
    // Spark sorts in a worker: the picture lands a few frames later.
    let before = await canvasStats(page);
    for (let i = 0; i < 40 && before.variance <= kMinVariance; ++i) {
      await page.waitForTimeout(250);
      before = await canvasStats(page);
    }
    phase("splats");
    findings.canvas = { width: before.width, height: before.height, mean: before.mean, variance: before.variance };
    await page.locator("#viewer").scrollIntoViewIfNeeded();
    await page.screenshot({ path: screenshotPath, fullPage: false });

    // A drag across the canvas orbits the view.
    const box = await page.locator("#splat-viewer canvas").boundingBox();
    await page.mouse.move(box.x + box.width / 2, box.y + box.height / 2);
    await page.mouse.down();
    await page.mouse.move(box.x + box.width / 2 + 150, box.y + box.height / 2 + 30, { steps: 5 });
    await page.mouse.up();
    await page.waitForTimeout(1000);
    const after = await canvasStats(page);
    findings.drag_change = meanAbsDiff(before.thumb, after.thumb);
    phase("drag");

    // The last camera button jumps there and shows its photo.
    const buttons = page.locator("#camera-buttons button");
    findings.camera_buttons = await buttons.count();
    if (findings.camera_buttons > 0) {
      await buttons.last().click();
      await page.waitForTimeout(1000);
      findings.photo_loaded = await page.evaluate(() => {
        const img = document.getElementById("viewer-photo");
        return !!img && img.complete && img.naturalWidth > 0;
      });
      findings.jump_change = meanAbsDiff(after.thumb, (await canvasStats(page)).thumb);
    }
    findings.sections = await page.evaluate(() =>
      Array.from(document.querySelectorAll("section[id]")).map((s) => s.id));
    ok = before.variance > kMinVariance && findings.drag_change > 1 && findings.errors.length === 0 &&
         findings.camera_buttons > 0 && findings.photo_loaded && findings.jump_change > 1;
  } catch (e) {
    findings.errors.push(String(e));
  } finally {
    await context.close();
    fs.rmSync(profile, { recursive: true, force: true });
  }
  findings.seconds = (Date.now() - started) / 1000;
  findings.ok = ok;
  console.log(JSON.stringify(findings));
  process.exit(ok ? 0 : 1);
}

main();
