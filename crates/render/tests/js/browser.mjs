// The headless Chromium both browser scripts drive: the system's (Debian's) build, with the
// flags this closed network needs (no background fetches, no QUIC, no first-run pages).
import { chromium } from "playwright-core";
import { existsSync } from "node:fs";

export function launchChromium(extraArgs = []) {
  const executable = process.env.CHROMIUM ??
    (existsSync("/usr/lib/chromium/chromium") ? "/usr/lib/chromium/chromium" : "/usr/bin/chromium");
  return chromium.launch({
    executablePath: executable,
    headless: true,
    args: [
      "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
      "--disable-background-networking", "--disable-component-update", "--disable-sync",
      ...extraArgs,
    ],
  });
}
