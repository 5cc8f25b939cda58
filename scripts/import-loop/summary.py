"""The default generator's row (``choreography``) of each ``eval-{orig,imported}-seedN.txt``
in FOLDER: speed, spread, BAS and FID per seed, the means over seeds and imported / orig."""
import sys
from pathlib import Path

folder, seeds = Path(sys.argv[1]), int(sys.argv[2])
COLUMNS = {"speed": 1, "spread": 2, "BAS": 3, "FID_k": 11, "FID_g": 12}


def row(path: Path) -> dict[str, float]:
    for line in path.read_text().splitlines():
        fields = line.split()
        if fields and fields[0] == "choreography":
            return {name: float(fields[i]) for name, i in COLUMNS.items()}
    raise SystemExit(f"{path}: no choreography row")


means = {}
for data in ("orig", "imported"):
    rows = [row(folder / f"eval-{data}-seed{s}.txt") for s in range(seeds)]
    for s, r in enumerate(rows):
        print(f"{data:<9} seed {s}  " + "  ".join(f"{k} {v:7.3f}" for k, v in r.items()))
    means[data] = {k: sum(r[k] for r in rows) / len(rows) for k in COLUMNS}
for data, m in means.items():
    print(f"{data:<9} mean    " + "  ".join(f"{k} {v:7.3f}" for k, v in m.items()))
print("imported / orig  " + "  ".join(f"{k} {means['imported'][k] / means['orig'][k]:.3f}" for k in COLUMNS))
