// Opens a choreo HTML player in headless Chromium as a person would and reports what it saw,
// as JSON on stdout; crates/render/tests/html_player.rs judges it.
//
//   node player.mjs PAGE.html OUT_DIR
//
// Writes OUT_DIR/start.png (the canvas as the page opens) and OUT_DIR/later.png (after moving
// the time slider to 60 % of the dance), then presses Play for a moment.
import { launchChromium } from "./browser.mjs";
import { join, resolve } from "node:path";
import { pathToFileURL } from "node:url";

const [page_path, out_dir] = process.argv.slice(2);
const browser = await launchChromium(["--autoplay-policy=no-user-gesture-required"]);
const report = { errors: [], requests: [] };
try {
  const page = await browser.newPage();
  page.on("console", (message) => {
    if (message.type() === "error") report.errors.push(message.text());
  });
  page.on("pageerror", (error) => report.errors.push(String(error)));
  // The page must not fetch anything: everything it needs is inside it.
  page.on("request", (request) => {
    if (!request.url().startsWith("file:") && !request.url().startsWith("data:")) {
      report.requests.push(request.url());
    }
  });
  await page.goto(pathToFileURL(resolve(page_path)).href, { waitUntil: "load" });

  const canvas = page.locator(".choreo-canvas");
  const slider = page.locator(".choreo-time");
  await canvas.screenshot({ path: join(out_dir, "start.png") });
  report.startCounter = await page.locator(".choreo-frame").textContent();

  const last = Number(await slider.getAttribute("max"));
  report.lastFrame = last;
  await slider.fill(String(Math.round(last * 0.6)));
  report.laterCounter = await page.locator(".choreo-frame").textContent();
  await canvas.screenshot({ path: join(out_dir, "later.png") });

  report.audio = await page.evaluate(async () => {
    const audio = document.querySelector("audio");
    if (!audio) return null;
    if (audio.readyState < 1) {
      await new Promise((done) => {
        audio.addEventListener("loadedmetadata", done, { once: true });
        audio.addEventListener("error", done, { once: true });
        setTimeout(done, 5000);
      });
    }
    return {
      duration: audio.duration,
      error: audio.error ? audio.error.code : null,
      canPlay: audio.canPlayType(audio.src.slice(5, audio.src.indexOf(";"))),
    };
  });

  // Play from the start for half a second: the frame counter must move on.
  await slider.fill("0");
  await page.locator(".choreo-play").click();
  await page.waitForTimeout(700);
  report.playingSlider = Number(await slider.inputValue());
  report.audioTimeWhilePlaying = await page.evaluate(() => {
    const audio = document.querySelector("audio");
    return audio ? audio.currentTime : null;
  });
  report.buttonWhilePlaying = await page.locator(".choreo-play").textContent();
} finally {
  await browser.close();
}
console.log(JSON.stringify(report));
