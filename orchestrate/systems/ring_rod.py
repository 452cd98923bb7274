"""A film between a ring and a rod (``geometry.kind = "ring_rod"``): its SPB climbs the rod.

The film spans the ring (radius ``R``, plane ``z = h``) and meets a rod of radius ``rho``
along its axis (or off it by ``rod.offset``) along an SPB that starts at height
``rod.spb_height``. With ``[friction]`` the SPB climbs by the friction law ``v = v0
cos(Psi)^(1/n)`` along its in-wall normal on the rod (:mod:`orchestrate.physics.wall`);
the start is the film relaxed with its SPB held (no stretch); the run ends when the film
settles on the flat annulus (``cos Psi -> 0``) or at ``stop.t_max``; for a coaxial rod
the exact climb (:func:`orchestrate.physics.ring_rod.climb`) is written beside the run
as ``reference.csv``. Without ``[friction]`` the film is relaxed once with its SPB held
(the static system). Lengths in ``R``, times in ``R/v0``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from analysis.kernel import runformat as fmt
from orchestrate.evolver.render import render_scene
from orchestrate.physics import measure
from orchestrate.physics.ring_rod import climb, ring_rod_mesh
from orchestrate.run.attempt import Attempt, Event, EventKind
from orchestrate.evolver.session import Session
from orchestrate.run.film import Film
from orchestrate.run.rundir import CsvLog, RunDir, update_meta
from orchestrate.run.start import (adopt_datafile, blame_hand_edited, read_geometry,
                                   write_film_datafile)
from orchestrate.run.state import LoopState, SystemState
from orchestrate.run.system import System
from orchestrate.systems import register


class RingRodFilm(System):
    """The film from the SPB on the rod to the ring, starting on the coaxial catenoid."""

    kind = "ring_rod"
    #: ``zring`` is the ring's height h here
    datafile_parameters = {"thick": "plate.thickness", "zring": "geometry.ring_height",
                           "ringr": ""}

    def initial_datafile(self) -> str:
        sc, g, r = self.scene, self.scene.geometry, self.scene.rod
        mesh = ring_rod_mesh(r.radius, g.ring_height, r.spb_height, r.offset, sc.domain,
                             sc.mesh.edge)
        return render_scene(sc, mesh, zring=g.ring_height,
                            start=f"the coaxial catenoid from the SPB at z = {r.spb_height} on "
                                  f"the rod to the ring at z = {g.ring_height}, edge "
                                  f"{sc.mesh.edge} R" + (f", shifted to the rod at x = "
                                                        f"{r.offset}" if r.offset else ""))


@dataclass
class ClimbState(SystemState):
    prev_s: float = math.nan  # the SPB's mean height at the step before (R)
    s_last: float = math.nan  # the last one measured


@register
class Climb(RingRodFilm):
    """The SPB climbing the rod (module docstring)."""

    dynamic = True
    State = ClimbState
    timeseries_columns = fmt.ROD_TIMESERIES_COLUMNS
    spb_columns = fmt.ROD_SPB_COLUMNS

    def after_step(self, film: Film, state: LoopState, row: dict) -> list[Event]:
        """Settled (every ``|cos Psi|`` below ``stop.settled_cos_psi``), ``t_max``,
        ``max_steps``."""
        if max(abs(row["cos_psi_min"]), abs(row["cos_psi_max"])) < self.scene.stop.settled_cos_psi:
            return [Event(EventKind.SETTLED, ending="ok", status="ok")]
        limit = self.stop(state, row)
        return [limit] if limit is not None else []

    def recorded(self, state: LoopState, row: dict) -> None:
        state.system.prev_s = row["s_mean"]
        if math.isfinite(row["s_mean"]):
            state.system.s_last = row["s_mean"]

    def row(self, film: Film, state: LoopState, attempt: Attempt | None) -> dict:
        """The SPB's heights on the rod (:data:`analysis.kernel.runformat.ROD_TIMESERIES_COLUMNS`)."""
        s, cs = state, state.system
        heights = measure.spb_heights(film.mesh, film.chains)
        speed = (heights[2] - cs.prev_s) / (s.tau - s.prev_tau) \
            if math.isfinite(cs.prev_s) and s.tau > s.prev_tau else math.nan
        cmin, cmax = measure.cos_psi_range(film.contacts, film.mesh)
        return {"s_min": heights[0], "s_max": heights[1], "s_mean": heights[2],
                "speed": speed, "cos_psi_min": cmin, "cos_psi_max": cmax,
                "area_norm": film.area_norm()}

    def contour_rows(self, film: Film, state: LoopState) -> list[dict]:
        """The SPB in lab coordinates with ``cos Psi`` at every vertex."""
        s, unit = state, self.scene.time_unit
        return [{"step": s.step, "t": s.tau * unit, "chain": c, "x": float(x), "y": float(y),
                 "z": float(z), "cos_psi": float(cp)}
                for c, ca in enumerate(film.contacts)
                for (x, y, z), cp in zip(film.mesh.points[ca.chain.vertices], ca.cos_psi)]

    def progress(self, state: LoopState, row: dict) -> tuple[float, float]:
        return row["s_mean"], self.scene.stop.t_max - state.tau

    def summary(self, state: LoopState) -> dict:
        sc = self.scene
        return {"pinched": False, "t_pinch": None, "stretch": sc.stretch.factor,
                "cuts_after_pinch": 0, "cut_area_norm": 0.0, "neck_radius": None,
                "s_end": state.system.s_last, "thickness": None, "half_separation": None,
                "ring_height": sc.geometry.ring_height}

    def finish(self, rd: RunDir, state: LoopState) -> None:
        """The exact climb at the run's own times, into ``reference.csv`` (coaxial rod)."""
        if self.scene.rod.offset == 0:
            write_reference(self.scene, rd)


@register
class HeldRingRod(RingRodFilm):
    """The ring-and-rod film relaxed once with its SPB held at ``rod.spb_height``."""

    dynamic = False

    def solve(self, rd: RunDir) -> dict:
        sc = self.scene
        path = rd.file(fmt.FILM)
        text = write_film_datafile(self, path)
        with blame_hand_edited(sc, path):
            session = Session(path, sc.domain.labels, rd.file(fmt.EVOLVER_LOG),
                              timeout=sc.relax.timeout, factorisation=sc.relax.factorisation,
                              wall=sc.wall)
        try:
            keys = self.datafile_parameters
            self.scene, record = adopt_datafile(sc, read_geometry(session.surface, keys), text,
                                                f"{path} (rendered from the scene)", keys)
            session.surface.fix_plate(True)
            film = Film(self.scene, session)
            stats = film.relax(force_check=True, min_sweeps=2)
            heights = measure.spb_heights(film.mesh, film.chains)
            cmin, cmax = measure.cos_psi_range(film.contacts, film.mesh)
            ok = stats.residual <= sc.relax.tolerance
            report = {"format_version": fmt.FORMAT_VERSION, "scene": sc.name,
                      "kind": self.kind, "ending": "ok" if ok else "failed",
                      "status": "ok" if ok else f"not converged: residual "
                      f"{stats.residual:.3g} > {sc.relax.tolerance:g}",
                      "area_norm": film.area_norm(), "s_mean": heights[2],
                      "cos_psi_min": cmin, "cos_psi_max": cmax,
                      "vertices": len(film.mesh.points), "relax_residual": stats.residual,
                      "evolver_cpu_s": session.evolver.cpu_seconds()}
        finally:
            session.close()
        update_meta(rd, datafile=record)
        rd.write_json(fmt.SUMMARY, report)
        return report


def write_reference(scene, rd: RunDir) -> None:
    """The exact climb at the run's own times, into ``reference.csv``."""
    import pandas as pd

    times = pd.read_csv(rd.file(fmt.TIMESERIES))["t"].to_numpy() / scene.time_unit
    law = scene.friction.law  # v(cos Psi) in v0: the run's own law, whatever its form
    ref = climb(scene.rod.radius, scene.geometry.ring_height, scene.rod.spb_height,
                None, t_max=max(float(times.max()), 1e-9) * 1.001, t_eval=np.asarray(times),
                speed=lambda c: float(law.speed(np.array([c]))[0]))
    out = CsvLog(rd.file(fmt.REFERENCE), fmt.names(fmt.REFERENCE_COLUMNS), flush_every=10 ** 9)
    for t, s, c, a in zip(ref.t, ref.s, ref.cos_psi, ref.area_norm):
        out.write({"t": float(t) * scene.time_unit, "s": float(s), "cos_psi": float(c),
                   "area_norm": float(a)})
    out.close()
