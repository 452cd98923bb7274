"""The step engine's attempts, on a fake film (no Evolver): a remedy restarts from the
snapshot, so a step is taken once whatever the remedies; the verdicts are values."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

from orchestrate.physics.health import Health
from orchestrate.run.attempt import Outcome, Plan
from orchestrate.run.engine import Engine, verdict
from orchestrate.run.film import RelaxStats
from orchestrate.run.integrators import make_integrator
from orchestrate.run.state import LoopState
from orchestrate.scene import scene_from_dict

SCENE = scene_from_dict({"plate": {"thickness": 0.008}, "symmetry": {"mirrors": ["x", "z"]},
                         "friction": {"exponent": "2/3"}}, "engine.toml")
V = np.array([[1.0, 0.0, 0.0], [0.5, 0.0, 0.0]])  # the SPB velocities (v0), constant


class FakeFilm:
    """An SPB of two vertices moving at constant velocity; its relaxation leaves a
    residual above the tolerance ``bad_relaxations`` times unless the plan forces a
    convergence check, and a facet check fails ``bad_facets`` times."""

    scale, law, carried, clamped = 1.0, True, 0, 0
    gas_body, gas, clock = None, (0.0, 0.0), 0.0  # no drive: no gas body

    def __init__(self, bad_relaxations: int = 0, bad_facets: int = 0):
        self.x = np.zeros((2, 3))
        self.bad_relaxations, self.bad_facets = bad_relaxations, bad_facets
        self.relax_plan = (1, False)
        self.relax_stats = RelaxStats(1, 0.0)
        self.moves = 0

    def spb_state(self):
        return self.x.copy(), V.copy(), np.ones(2)

    def move_spb(self, targets, elapsed=None):
        self.x = np.array(targets, float)
        self.moves += 1
        sweeps, forced = self.relax_plan
        residual = 0.0
        if self.bad_relaxations and not forced:
            self.bad_relaxations -= 1
            residual = 1e-3
        self.relax_stats = RelaxStats(sweeps, residual)

    def stiffness(self):
        return 0.0

    def dissipation_rate(self):
        return 0.0

    def area_norm(self):
        return 1.0

    def health(self, full=True):
        h = Health()
        if self.bad_facets:
            self.bad_facets -= 1
            h.fail("min_angle", "a sliver")
        return h

    def snapshot(self):
        return self.x.copy()

    def restore(self, snap):
        self.x = snap.copy()


def engine(film: FakeFilm, integrator: str = "euler") -> Engine:
    e = Engine.__new__(Engine)
    e.system = SimpleNamespace(scene=SCENE, on_failure=lambda *a: None)
    e.state = LoopState(area_prev=1.0)
    e.film = film
    e.integrator = make_integrator(integrator, 0.01, 1e-9, 1.0, 1e-5, 1.0)
    e.hooks = ()
    e.remesh = lambda: None
    return e


def test_re_relax_restarts_from_the_snapshot_instead_of_stepping_again():
    """A step whose relaxation missed its tolerance is redone from where it started with
    more sweeps and a forced check: the SPB moves v dt once (before, the remedy relaxed
    the stepped film and a geometric failure after it took a second step on top)."""
    film = FakeFilm(bad_relaxations=1)
    attempt, remedies = engine(film).attempt_step(Plan(0.01))
    assert remedies == 1 and attempt.verdict.outcome is Outcome.ACCEPTED
    assert attempt.result.dt == pytest.approx(0.01)
    assert np.allclose(film.x, 0.01 * V, rtol=0, atol=1e-15)  # one step, not two
    assert attempt.plan.min_sweeps == 4 and attempt.plan.force_check


def test_re_relax_then_a_geometric_failure_still_steps_once():
    """The issue's case: the relaxation misses its tolerance (re-relax), then a facet
    check fails on the retry and its remedy (remesh) runs: every retry starts from the
    snapshot, so the SPB has moved v dt for the dt returned."""
    film = FakeFilm(bad_relaxations=1)
    real = film.health
    judged = []

    def facets_fail_on_the_retry(full=True):
        judged.append(1)
        h = real(full)
        if len(judged) == 2:
            h.fail("min_angle", "a sliver")
        return h

    film.health = facets_fail_on_the_retry
    attempt, remedies = engine(film).attempt_step(Plan(0.01))
    assert attempt.verdict.outcome is Outcome.ACCEPTED and remedies == 2
    assert film.moves == 3  # three attempts, each one move from the snapshot
    assert np.allclose(film.x, attempt.result.dt * V, rtol=0, atol=1e-15)


def test_smaller_step_remedy_takes_two_halves_from_the_snapshot():
    film = FakeFilm()
    e = engine(film)
    real = film.health
    calls = []

    def first_fails(full=True):
        calls.append(full)
        h = real(full)
        if len(calls) == 1:
            h.fail("area_increase", "grew")
        return h

    film.health = first_fails
    attempt, remedies = e.attempt_step(Plan(0.01))
    assert remedies == 1 and attempt.plan.substeps == 2
    assert attempt.result.dt == pytest.approx(0.01)
    assert np.allclose(film.x, 0.01 * V, rtol=0, atol=1e-15)
    assert calls[1] is True  # a remedied attempt runs the full checks


def test_no_remedy_left_fails_naming_the_check_and_commits_nothing():
    film = FakeFilm(bad_facets=10)
    e = engine(film, "ab2")
    attempt, remedies = e.attempt_step(Plan(0.01))
    assert attempt.verdict.outcome is Outcome.FAILED and attempt.verdict.check == "min_angle"
    assert remedies == SCENE.health.max_remedies
    assert e.state.memory is None  # a failed attempt leaves the integrator's memory alone


def test_an_accepted_ab2_step_commits_its_memory():
    e = engine(FakeFilm(), "ab2")
    attempt, _ = e.attempt_step(Plan(0.01))
    assert attempt.verdict.outcome is Outcome.ACCEPTED
    assert e.state.memory is not None and e.state.memory.dt_prev == attempt.result.dt


def test_verdicts_follow_the_policy_table():
    ok = Health()
    assert verdict(ok).outcome is Outcome.ACCEPTED
    h = Health()
    h.fail("relaxation", "residual")
    assert (verdict(h).outcome, verdict(h).remedy) == (Outcome.REMEDY, "re_relax")
    h = Health()
    h.fail("plate_contact", "a new contact line")
    v = verdict(h)
    assert v.outcome is Outcome.FAILED and v.check == "plate_contact"
