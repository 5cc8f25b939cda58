#!/usr/bin/env python3
"""Issue 25's memory curve: `choreo live --stdin -o OUT.bvh` fed a song looped for MINUTES
(default 60) of music as fast as it takes it, its resident memory read from /proc every
5 minutes of music. A benchmark, not a test: it prints the curve and its growth.

    scripts/live_memory.py CHOREO_BINARY SONG [MINUTES]

Needs ffmpeg (to decode the song once to raw PCM) and Linux's /proc.
"""
import pathlib
import subprocess
import sys
import tempfile

RATE = 22050
STEP_MIN = 5


def rss_mb(pid):
    for line in pathlib.Path(f"/proc/{pid}/status").read_text().splitlines():
        if line.startswith("VmRSS:"):
            return int(line.split()[1]) / 1024
    raise RuntimeError("no VmRSS")


def main():
    choreo, song = sys.argv[1], sys.argv[2]
    minutes = int(sys.argv[3]) if len(sys.argv) > 3 else 60
    pcm = subprocess.run(
        ["ffmpeg", "-v", "error", "-i", song, "-f", "s16le", "-ac", "1", "-ar", str(RATE), "-"],
        check=True, capture_output=True).stdout
    with tempfile.TemporaryDirectory() as work:
        out = pathlib.Path(work) / "live.bvh"
        child = subprocess.Popen(
            [choreo, "live", "--stdin", "--rate", str(RATE), "-o", str(out), "-v"],
            stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
        step = STEP_MIN * 60 * RATE * 2  # bytes of s16 mono per step
        fed, curve, at = 0, [], 0
        while fed < minutes * 60 * RATE * 2:
            chunk = pcm[at:at + 65536]
            at = (at + len(chunk)) % len(pcm)
            chunk = chunk[: minutes * 60 * RATE * 2 - fed]
            child.stdin.write(chunk)
            before = fed
            fed += len(chunk)
            if fed // step > before // step:
                child.stdin.flush()
                curve.append((fed // (60 * RATE * 2), rss_mb(child.pid)))
        child.stdin.close()
        stderr = child.stderr.read()
        child.stdout.read()
        child.wait()
        if child.returncode != 0:
            sys.exit(f"choreo live failed: {stderr.decode()}")
        frames = out.read_text().count("\n")
    print(f"choreo live --stdin of {song} looped, {minutes} minutes of music:")
    print(f"  {'minute':>6} {'RSS MB':>8}")
    for minute, mb in curve:
        print(f"  {minute:>6} {mb:>8.1f}")
    first, last = curve[0][1], curve[-1][1]
    print(f"  from minute {curve[0][0]} to {curve[-1][0]}: {last - first:+.1f} MB "
          f"({100 * (last - first) / first:+.1f} %); the file has {frames} lines")
    print("  " + stderr.decode().strip().splitlines()[-1])


if __name__ == "__main__":
    main()
