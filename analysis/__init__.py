"""Analysis of run directories: measures, the paper's figures, Table 1.

Data flow is one way: ``runs/<scene>/`` (written by ``orchestrate``) -> ``analysis``;
this package never imports ``orchestrate``. Units throughout: lengths in ``R``, times
in ``R/v0`` (column ``tau`` = t - t_p), speeds in ``v0``, angles in degrees.

Modules:
    load       :func:`load_run` -> :class:`Run` (summary, scene, timeseries, spb, snapshots)
    snapshot   read an Evolver datafile (mesh, constraints per vertex)
    geometry   the whole hemicatenoid from the stored quarter; its SPB; the z = 0 section
    contour    SPB contours frame by frame; arc length; "near the ring"
    metrics    r_n, neck speed (local-polynomial derivative), ring angle, axisymmetric area
    martini    the Martini-glass angle theta* (local minimum of a line fit's std) and its
               error bar, per contour window
    experiment read a measured collapse (SI or mm columns, # R/gamma/eta metadata)
    overlay    experimental neck radius (and area), rescaled for Fig 8
    fit        fit v0, the time shift and n to an experiment; fit_report writes it
    vtk_export every snapshot as .vtu plus a .pvd series, for ParaView
    units      reference constants (a_c, A_c, R/v0 of the experiments)
    figures    fig6, fig7, fig8, fit8, table1, sheet, movie, thumbnail (the gallery);
               style (spb.mplstyle)

Command line: ``python -m analysis --help``.
"""

__all__ = ["Run", "RunError", "load_run"]


def __getattr__(name: str):
    """``Run``, ``RunError``, ``load_run`` from :mod:`analysis.load`, imported on first use:
    the orchestrator imports ``analysis.kernel.runformat`` on every command, and pandas (which
    ``analysis.load`` needs) would cost it seconds."""
    if name in __all__:
        from analysis import load

        return getattr(load, name)
    raise AttributeError(f"module 'analysis' has no attribute {name!r}")
