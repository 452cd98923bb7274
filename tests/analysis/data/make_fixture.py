"""Make the trimmed sample run ``tests/analysis/data/sample_run/`` from a full run.

    .venv/bin/python tests/analysis/data/make_fixture.py /tmp/sample_runs/hemicatenoid_n23_s5_proto

Keeps ``summary.json`` and ``scene.toml`` as they are; of ``timeseries.csv`` every
20th step plus every step with |t - t_p| <= 0.05 R/v0; of ``spb.csv`` every 200th
step plus every 10th step with -0.05 <= t - t_p <= 0.3 R/v0 (the Martini window);
of the snapshots the six nearest to the Fig 6 times (R/v0 = 76.9 ms). Rows are
copied verbatim, so the fixture has the run directory's exact format. Takes 2 s.
"""

from __future__ import annotations

import shutil
import sys
from pathlib import Path

import pandas as pd

TIMES_MS = (-51.0, -16.0, -6.0, 0.0, 10.0, 35.0)
MS_PER_UNIT = 76.9


def main(src: Path, dst: Path) -> None:
    dst.mkdir(parents=True, exist_ok=True)
    for name in ("summary.json", "scene.toml"):
        shutil.copy(src / name, dst / name)
    lines = (src / "timeseries.csv").read_text().splitlines()
    ts = pd.read_csv(src / "timeseries.csv")
    keep = (ts["step"] % 20 == 0) | (ts["t_minus_tp"].abs() <= 0.05)
    (dst / "timeseries.csv").write_text(
        "\n".join([lines[0]] + [lines[i + 1] for i in keep.to_numpy().nonzero()[0]]) + "\n")
    lines = (src / "spb.csv").read_text().splitlines()
    spb = pd.read_csv(src / "spb.csv")
    window = spb["t_minus_tp"].between(-0.05, 0.3) & (spb["step"] % 10 == 0)
    keep = (spb["step"] % 200 == 0) | window
    (dst / "spb.csv").write_text(
        "\n".join([lines[0]] + [lines[i + 1] for i in keep.to_numpy().nonzero()[0]]) + "\n")
    snaps = pd.read_csv(src / "snapshots.csv")
    rows = sorted({int((snaps["t_minus_tp"] - t / MS_PER_UNIT).abs().idxmin()) for t in TIMES_MS})
    lines = (src / "snapshots.csv").read_text().splitlines()
    (dst / "snapshots.csv").write_text("\n".join([lines[0]] + [lines[i + 1] for i in rows]) + "\n")
    (dst / "snapshots").mkdir(exist_ok=True)
    for f in snaps.loc[rows, "file"]:
        shutil.copy(src / f, dst / f)


if __name__ == "__main__":
    main(Path(sys.argv[1]), Path(__file__).resolve().parent / "sample_run")
