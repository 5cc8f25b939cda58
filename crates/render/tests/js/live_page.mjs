// Opens `choreo live --serve`'s page in headless Chromium while the music plays, and reports
// what it saw as JSON on stdout; tests/cli_live_page.rs (at the repository's root) judges it.
//
//   node live_page.mjs URL SECONDS OUT_DIR
//
// Watches the page for SECONDS, then writes OUT_DIR/live.png (the canvas). Meanwhile a second
// page watches too and leaves early, and a third socket sends garbage, so that the faults of a
// client are seen while the first page dances.
import { launchChromium } from "./browser.mjs";
import { join } from "node:path";

const [url, seconds, out_dir] = process.argv.slice(2);
const browser = await launchChromium();
const report = { errors: [] };
try {
  const page = await browser.newPage();
  page.on("console", (message) => {
    if (message.type() === "error") report.errors.push(message.text());
  });
  page.on("pageerror", (error) => report.errors.push(String(error)));
  await page.goto(url, { waitUntil: "load" });
  // The counting starts with the first frame: frames before the page opened were not sent.
  await page.waitForFunction(() => window.choreoLive && window.choreoLive.frames > 0,
    null, { timeout: 15000 });
  const start = await page.evaluate(() => ({ ...window.choreoLive }));
  const startTime = Date.now();

  // A second watcher that goes away, and a client that sends garbage, while the first watches.
  const second = await browser.newPage();
  await second.goto(url, { waitUntil: "load" });
  await second.waitForFunction(() => window.choreoLive && window.choreoLive.frames > 0,
    null, { timeout: 15000 });
  report.secondFrames = await second.evaluate(() => window.choreoLive.frames);
  await second.close();
  report.garbage = await page.evaluate(async (socketUrl) => {
    const socket = new WebSocket(socketUrl);
    socket.binaryType = "arraybuffer";
    let received = 0;
    socket.onmessage = () => { received += 1; };
    await new Promise((done) => { socket.onopen = done; setTimeout(done, 3000); });
    socket.send("{not json");
    socket.send(new Uint8Array([0, 255, 7]));
    await new Promise((done) => setTimeout(done, 1000));
    const open = socket.readyState === WebSocket.OPEN;
    socket.close();
    return { received, openAfterGarbage: open };
  }, url.replace(/^http/, "ws") + "frames");

  await page.waitForTimeout(Math.max(0, Number(seconds) * 1000 - (Date.now() - startTime)));
  const end = await page.evaluate(() => ({ ...window.choreoLive }));
  report.seconds = (Date.now() - startTime) / 1000;
  report.frames = end.frames - start.frames;
  report.longestGapMs = end.longestGapMs;
  report.ended = end.ended;
  report.counter = await page.locator(".choreo-frame").textContent();
  await page.locator(".choreo-canvas").screenshot({ path: join(out_dir, "live.png") });
} finally {
  await browser.close();
}
console.log(JSON.stringify(report));
