"""A Python port of AIST++'s motion features (google/aistplusplus_api,
aist_plusplus/features/kinetic.py, manual.py and utils.py), loop for loop, for testing the
Rust implementation. Y is up. Two parameters that upstream fixes are inputs here: the frame
time of kinetic.py (upstream 1/60) and of the velocity relations of utils.py (upstream 1/120),
and the body sizes are in the positions' units (upstream: SMPL metres).

Usage: aist_features_reference.py INPUT.json OUTPUT.json
INPUT: {"frame_time": s, "positions": [frame][point][xyz],
        "smpl": [frame][18][xyz] (the mapped SMPL joints, order below), "scale": 100}
OUTPUT: {"kinetic": [...], "geometric": [...]}
"""
import json
import sys

import numpy as np

SMPL = ["root", "lhip", "rhip", "belly", "lknee", "rknee", "lankle", "rankle", "chest",
        "ltoes", "rtoes", "neck", "lshoulder", "rshoulder", "lelbow", "relbow", "lwrist",
        "rwrist"]


# ---- kinetic.py / utils.py ------------------------------------------------------------
def avg_velocity(pos, i, j, window, dt, part):
    total, count = np.zeros(3), 0
    for s in range(-window, window + 1):
        if i + s - 1 < 0 or i + s >= len(pos):
            continue
        total += pos[i + s][j] - pos[i + s - 1][j]
        count += 1
    v = total[[0, 2]] if part == "h" else total[[1]]
    return np.linalg.norm(v / (count * dt))


def avg_acceleration(pos, i, j, window, dt):
    total, count = np.zeros(3), 0
    for s in range(-window, window + 1):
        if i + s - 1 < 0 or i + s + 1 >= len(pos):
            continue
        v2 = (pos[i + s + 1][j] - pos[i + s][j]) / dt
        v1 = (pos[i + s][j] - pos[i + s - 1][j]) / dt
        total += (v2 - v1) / dt
        count += 1
    return np.linalg.norm(total / count)


def kinetic(pos, dt, window=2):
    out = []
    T = len(pos)
    for j in range(pos.shape[1]):
        h = sum(avg_velocity(pos, i, j, window, dt, "h") ** 2 for i in range(1, T)) / (T - 1.0)
        v = sum(avg_velocity(pos, i, j, window, dt, "v") ** 2 for i in range(1, T)) / (T - 1.0)
        e = sum(avg_acceleration(pos, i, j, window, dt) for i in range(1, T)) / (T - 1.0)
        out += [h, v, e]
    return out


# ---- manual.py / utils.py -------------------------------------------------------------
def plane(a, b, c, p, th):
    cross = np.cross(c - a, b - a)
    return np.dot(cross, p - a) / np.linalg.norm(cross) > th


def nplane(n1, n2, a, p, th):
    normal = n2 - n1
    return np.dot(normal, p - a) / np.linalg.norm(normal) > th


def angle(j1, j2, k1, k2, lo, hi):
    j, k = j2 - j1, k2 - k1
    deg = np.degrees(np.arccos(np.dot(j, k) / (np.linalg.norm(j) * np.linalg.norm(k))))
    return bool(lo < deg < hi)


def geometric(smpl, all_points, dt, scale):
    hl = np.linalg.norm(np.array([1.99113488e-01, 2.36807942e-01, -1.80702247e-02])
                        - np.array([4.54445392e-01, 2.21158922e-01, -4.10167128e-02])) * scale
    sw = np.linalg.norm(np.array([1.99113488e-01, 2.36807942e-01, -1.80702247e-02])
                        - np.array([-1.91692337e-01, 2.36928746e-01, -1.23055102e-02])) * scale
    hw = np.linalg.norm(np.array([5.64076714e-02, -3.23069185e-01, 1.09197125e-02])
                        - np.array([-6.24834076e-02, -3.31302464e-01, 1.50412619e-02])) * scale
    rows = []
    with np.errstate(invalid="ignore", divide="ignore"):
        for f in range(1, len(smpl)):
            y_min = np.min(all_points[f][:, 1])

            def c(name):
                if name == "zero":
                    return np.zeros(3)
                if name == "y_unit":
                    return np.array([0.0, 1.0, 0.0])
                if name == "minus_y_unit":
                    return np.array([0.0, -1.0, 0.0])
                if name == "y_min":
                    return np.array([0.0, y_min, 0.0])
                return smpl[f][SMPL.index(name)]

            def p(name):
                return smpl[f - 1][SMPL.index(name)]

            def move(j1, j2, j3, j4, th):  # j3 moves, j4 unused, as upstream
                vel = (c(j3) - c(j1)) - (p(j3) - p(j1))
                d = c(j2) - c(j1)
                return np.dot(vel, d) / np.linalg.norm(d) / dt > th

            def nmove(j1, j2, j3, j4, th):
                vel = (c(j4) - c(j1)) - (p(j4) - p(j1))
                d = np.cross(c(j3) - c(j1), c(j2) - c(j1))
                return np.dot(vel, d) / np.linalg.norm(d) / dt > th

            def fast(j, th):
                return np.linalg.norm(c(j) - p(j)) / dt > th

            P = lambda a, b, cc, pp, th: plane(c(a), c(b), c(cc), c(pp), th)
            N = lambda a, b, cc, pp, th: nplane(c(a), c(b), c(cc), c(pp), th)
            A = lambda a, b, cc, pp, r: angle(c(a), c(b), c(cc), c(pp), r[0], r[1])
            rows.append([
                nmove("neck", "rhip", "lhip", "rwrist", 1.8 * hl),
                nmove("neck", "lhip", "rhip", "lwrist", 1.8 * hl),
                N("chest", "neck", "neck", "rwrist", 0.2 * hl),
                N("chest", "neck", "neck", "lwrist", 0.2 * hl),
                move("belly", "chest", "chest", "rwrist", 1.8 * hl),
                move("belly", "chest", "chest", "lwrist", 1.8 * hl),
                A("relbow", "rshoulder", "relbow", "rwrist", [0, 110]),
                A("lelbow", "lshoulder", "lelbow", "lwrist", [0, 110]),
                N("lshoulder", "rshoulder", "lwrist", "rwrist", 2.5 * sw),
                move("lwrist", "rwrist", "rwrist", "lwrist", 1.4 * hl),
                move("rwrist", "root", "lwrist", "root", 1.4 * hl),
                move("lwrist", "root", "rwrist", "root", 1.4 * hl),
                fast("rwrist", 2.5 * hl),
                fast("lwrist", 2.5 * hl),
                P("root", "lhip", "ltoes", "rankle", 0.38 * hl),
                P("root", "rhip", "rtoes", "lankle", 0.38 * hl),
                N("zero", "y_unit", "y_min", "rankle", 1.2 * hl),
                N("zero", "y_unit", "y_min", "lankle", 1.2 * hl),
                N("lhip", "rhip", "lankle", "rankle", 2.1 * hw),
                A("rknee", "rhip", "rknee", "rankle", [0, 110]),
                A("lknee", "lhip", "lknee", "lankle", [0, 110]),
                fast("rankle", 2.5 * hl),
                fast("lankle", 2.5 * hl),
                A("neck", "root", "rshoulder", "relbow", [25, 180]),
                A("neck", "root", "lshoulder", "lelbow", [25, 180]),
                A("neck", "root", "rhip", "rknee", [50, 180]),
                A("neck", "root", "lhip", "lknee", [50, 180]),
                P("rankle", "neck", "lankle", "root", 0.5 * hl),
                A("neck", "root", "zero", "y_unit", [70, 110]),
                N("zero", "minus_y_unit", "y_min", "rwrist", -1.2 * hl),
                N("zero", "minus_y_unit", "y_min", "lwrist", -1.2 * hl),
                fast("root", 2.3 * hl),
            ])
    return np.asarray(rows, dtype=np.float64).mean(axis=0).tolist()


def main(inp, out):
    with open(inp) as f:
        data = json.load(f)
    pos = np.asarray(data["positions"], dtype=np.float64)
    smpl = np.asarray(data["smpl"], dtype=np.float64)
    dt = float(data["frame_time"])
    with open(out, "w") as f:
        json.dump({"kinetic": kinetic(pos, dt),
                   "geometric": geometric(smpl, pos, dt, float(data["scale"]))}, f)


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
