"""Skeleton (a) of crates/retarget/tests/data/README.md as a BVH file: the shared freebvh.bvh
hierarchy (Mixamo), thighs x1.25 (Leg offsets), shins x1.1 (Foot offsets), spine x1.15,
forearms and hands x0.9, arms lowered 40 degrees about Z (everything below each Arm)."""
import math, sys
src, dst = sys.argv[1], sys.argv[2]
lines = open(src).read().split("\n")
names = []; parents = []; stack = []; offset_line = {}; end_line = {}
pending = None
for i, line in enumerate(lines):
    t = line.split()
    if not t: continue
    if t[0] in ("ROOT", "JOINT"):
        pending = ("joint", t[1])
    elif t[0] == "End":
        pending = ("end", None)
    elif t[0] == "{":
        if pending[0] == "joint":
            names.append(pending[1]); parents.append(stack[-1] if stack else None)
            stack.append(len(names) - 1)
        else:
            stack.append(("end", stack[-1]))
    elif t[0] == "}":
        stack.pop()
    elif t[0] == "OFFSET":
        top = stack[-1]
        if isinstance(top, tuple): end_line[top[1]] = i
        else: offset_line[top] = i
    elif t[0] == "MOTION":
        break
def get(i): return [float(v) for v in lines[i].split()[1:4]]
def put(i, v):
    indent = lines[i][: len(lines[i]) - len(lines[i].lstrip())]
    lines[i] = indent + "OFFSET " + " ".join(f"{x:.6f}" for x in v)
idx = {n: k for k, n in enumerate(names)}
def scale(name, f): put(offset_line[idx[name]], [x * f for x in get(offset_line[idx[name]])])
for side in ("Left", "Right"):
    scale(f"mixamorig:{side}Leg", 1.25); scale(f"mixamorig:{side}Foot", 1.1)
    scale(f"mixamorig:{side}ForeArm", 0.9); scale(f"mixamorig:{side}Hand", 0.9)
for n in ("mixamorig:Spine1", "mixamorig:Spine2", "mixamorig:Neck"): scale(n, 1.15)
def below(j):
    out = []
    for k in range(len(names)):
        p = parents[k]
        while p is not None:
            if p == j: out.append(k); break
            p = parents[p]
    return out
def rotz(v, deg):
    a = math.radians(deg); c, s = math.cos(a), math.sin(a)
    return [c * v[0] - s * v[1], s * v[0] + c * v[1], v[2]]
for side, angle in (("Left", -40.0), ("Right", 40.0)):
    for k in below(idx[f"mixamorig:{side}Arm"]):
        put(offset_line[k], rotz(get(offset_line[k]), angle))
        if k in end_line: put(end_line[k], rotz(get(end_line[k]), angle))
open(dst, "w").write("\n".join(lines))
