"""Small copies of figures for the README's gallery (``analysis/gallery/``).

A PNG is scaled down (Lanczos) to at most ``width`` pixels wide, keeping its aspect;
a narrower one is copied as it is. Takes well under a second per figure.

    python -m analysis.figures.thumbnail runs/figures/fig6.png analysis/gallery/fig6.png \
        [--width 1100]
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from PIL import Image

from analysis.kernel.runformat import make_output_dir

#: Largest width of a gallery image, pixels (the README shows them at page width).
WIDTH = 1100


def thumbnail(src: Path | str, dst: Path | str, width: int = WIDTH) -> Path:
    """Write ``src`` scaled to at most ``width`` pixels wide as the PNG ``dst``."""
    src, dst = Path(src), Path(dst)
    if width < 1:
        raise ValueError(f"width must be a positive number of pixels, got {width}")
    try:
        img = Image.open(src)
        img.load()
    except (OSError, Image.UnidentifiedImageError) as err:
        raise ValueError(f"{src}: cannot read the image: {err}") from None
    if img.width > width:
        img = img.resize((width, round(img.height * width / img.width)), Image.LANCZOS)
    make_output_dir(dst.parent)  # a new folder is marked: make clean may remove it
    img.save(dst, optimize=True)
    return dst


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="python -m analysis.figures.thumbnail",
                                description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("src", type=Path)
    p.add_argument("dst", type=Path)
    p.add_argument("--width", type=int, default=WIDTH)
    a = p.parse_args(argv)
    try:
        print(thumbnail(a.src, a.dst, a.width))
    except ValueError as err:
        print(f"error: {err}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
