"""Figures of the paper, each a function ``figX(run_dirs, out, ...)`` writing PNG + PDF
of the :class:`~matplotlib.figure.Figure` its module's ``figure(...)`` builds and returns
(the tests read the drawn data back from it). :mod:`.drawable` says which runs a figure
draws: a run that did not pinch is drawn on its time from the start, saying so.

Modules: :mod:`.fig6` (image sequence), :mod:`.fig7` (cross-sections at z = 0),
:mod:`.fig8` (area, neck radius and speed vs time, with an experimental overlay),
:mod:`.fit8` (the same against a fitted experiment, for ``python -m analysis fit``),
:mod:`.table1` (Martini-glass angles), :mod:`.sheet` (per-run summary sheet),
:mod:`.movie` (animated collapse, GIF and MP4); :mod:`.style` (the style sheet
``spb.mplstyle``) and :mod:`.render3d` are shared.
"""
