"""Independent reference for the beat alignment scores, written from Bailando's formula.

Bailando (CVPR 2022), utils/beat_align_score.py: kinematic beats are the local minima
(scipy.signal.argrelextrema with np.less) of the mean joint speed smoothed with a Gaussian of
sigma 5 frames at 60 fps; the score is the mean over music beats of exp(-d^2 / (2 sigma^2)),
d the distance to the nearest kinematic beat, sigma 3 frames at 60 fps (0.05 s). FACT
(google-research/mint tools/calculate_beat_scores.py) averages the same kernel over the
kinematic beats instead.

Usage: bas_reference.py INPUT.json OUTPUT.json
INPUT: {"fps": f, "positions": [frame][point][xyz], "music_beats": [s], "signals": [[...]]}
OUTPUT: speed, smoothed, kinematic_beats, bas_bailando, bas_fact, and gaussian_filter1d of
every extra signal with the same sigma.
"""
import json
import sys

import numpy as np
from scipy.ndimage import gaussian_filter1d
from scipy.signal import argrelextrema


def main(inp, out):
    with open(inp) as f:
        data = json.load(f)
    fps = float(data["fps"])
    pos = np.asarray(data["positions"], dtype=np.float64)
    music = np.asarray(data["music_beats"], dtype=np.float64)
    sigma = 5.0 * fps / 60.0
    speed = np.mean(np.linalg.norm(pos[1:] - pos[:-1], axis=2), axis=1) * fps
    smoothed = gaussian_filter1d(speed, sigma)
    beats = argrelextrema(smoothed, np.less)[0] / fps
    kernel = lambda d: np.exp(-(d ** 2) / (2 * 0.05 ** 2))
    bailando = float(np.mean([kernel(np.min(np.abs(beats - m))) for m in music]))
    fact = float(np.mean([kernel(np.min(np.abs(music - k))) for k in beats]))
    signals = [gaussian_filter1d(np.asarray(s, dtype=np.float64), sigma).tolist()
               for s in data.get("signals", [])]
    with open(out, "w") as f:
        json.dump({
            "speed": speed.tolist(),
            "smoothed": smoothed.tolist(),
            "kinematic_beats": beats.tolist(),
            "bas_bailando": bailando,
            "bas_fact": fact,
            "signals": signals,
        }, f)


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
