"""A sweep's draft twin, for smoke runs of a study (``make smoke``): the same plan on the
base scene's quick twin, each varied list cut to its first values.

Usage: ``python -m orchestrate.sweep.draft SWEEP.toml OUT.toml [--keep 2]``.

The twin's ``base`` is ``<base>_quick.toml`` beside the base scene when there is one
(the committed scenes' draft twins), else the base itself; every list under ``[vary]``
keeps its first ``keep`` values (in ``zip`` mode all lists alike, so the cases stay
paired); ``[set]`` is kept; the name gets ``_draft``. The twin is validated as any
sweep (:func:`orchestrate.sweep.plan.load_sweep`) before it is written.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import tomli_w

from orchestrate.scene import read_toml
from orchestrate.sweep.plan import load_sweep


def quick_twin(scene: Path) -> Path:
    """``<scene>_quick.toml`` beside ``scene`` if it exists, else ``scene``."""
    twin = scene.with_name(f"{scene.stem}_quick{scene.suffix}")
    return twin if twin.is_file() else scene


def draft(sweep_file: Path | str, out: Path | str, keep: int = 2) -> Path:
    """Write the draft twin of ``sweep_file`` to ``out`` (module docstring); returns ``out``."""
    if keep < 1:
        raise ValueError(f"keep must be at least 1, got {keep}")
    sweep_file, out = Path(sweep_file), Path(out)
    sweep = load_sweep(sweep_file)                 # the original must be valid first
    data = read_toml(sweep_file, "sweep")
    data["name"] = f"{sweep.name}_draft"
    data["base"] = str(quick_twin(sweep.base).resolve())
    data["vary"] = {k: list(v)[:keep] for k, v in data.get("vary", {}).items()}
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(f"# draft twin of {sweep_file} (python -m orchestrate.sweep.draft)\n"
                   + tomli_w.dumps(data), encoding="utf-8")
    load_sweep(out)
    return out


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="python -m orchestrate.sweep.draft",
                                description=__doc__.split("\n")[0])
    p.add_argument("sweep", type=Path)
    p.add_argument("out", type=Path)
    p.add_argument("--keep", type=int, default=2, help="values kept of each list (default 2)")
    args = p.parse_args(argv)
    try:
        print(draft(args.sweep, args.out, args.keep))
    except (OSError, ValueError) as err:
        print(f"error: {err}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
