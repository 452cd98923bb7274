"""Figures of the paper, each a function ``figX(run_dirs, out, ...)`` writing PNG + PDF.

Modules: :mod:`.fig6` (image sequence), :mod:`.fig7` (cross-sections at z = 0),
:mod:`.fig8` (area, neck radius and speed vs time, with an experimental overlay),
:mod:`.table1` (Martini-glass angles), :mod:`.sheet` (per-run summary sheet),
:mod:`.movie` (animated collapse); :mod:`.style` and :mod:`.render3d` are shared.
"""
