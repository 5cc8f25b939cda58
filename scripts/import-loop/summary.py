"""The default generator's row (``choreography``) of each ``eval-NAME-seedN.txt`` in FOLDER
for seeds 0..SEEDS-1 and NAMEs (default orig imported): speed, spread, BAS and FID per seed,
the means over seeds and each NAME's over the first's.

    python3 summary.py FOLDER SEEDS [NAME ...]
"""
import re
import sys
from pathlib import Path

folder, seeds = Path(sys.argv[1]), int(sys.argv[2])
# The table's header names its columns, split by two or more spaces ("speed ×GT"); the
# default's row name is one word, so its fields line up with them.
COLUMNS = {"speed": "speed ×GT", "spread": "spread ×GT", "BAS": "BAS own", "FID_k": "FID_k",
           "FID_g": "FID_g"}


def row(path: Path) -> dict[str, float]:
    header = None
    for line in path.read_text().splitlines():
        fields = line.split()
        if fields[:1] == ["row"]:
            header = re.split(r"\s{2,}", line.strip())
        # The default's row: "choreography" and a number (its controls say "(random)" ...).
        elif header and len(fields) > 1 and fields[0] == "choreography" and fields[1][0].isdigit():
            return {name: float(fields[header.index(title)]) for name, title in COLUMNS.items()}
    raise SystemExit(f"{path}: no header or no choreography row")


means = {}
datasets = sys.argv[3:] or ["orig", "imported"]
for data in datasets:
    rows = [row(folder / f"eval-{data}-seed{s}.txt") for s in range(seeds)]
    for s, r in enumerate(rows):
        print(f"{data:<9} seed {s}  " + "  ".join(f"{k} {v:7.3f}" for k, v in r.items()))
    means[data] = {k: sum(r[k] for r in rows) / len(rows) for k in COLUMNS}
for data, m in means.items():
    print(f"{data:<9} mean    " + "  ".join(f"{k} {v:7.3f}" for k, v in m.items()))
for data in datasets[1:]:
    ratios = "  ".join(f"{k} {means[data][k] / means[datasets[0]][k]:.3f}" for k in COLUMNS)
    print(f"{data} / {datasets[0]}  {ratios}")
