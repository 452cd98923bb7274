"""The integrators on a fake SPB system with an exact solution (no Evolver, milliseconds).

The fake system stands for the quasi-static film: its state is the SPB positions X
(k x 3), its velocity field V(X) is evaluated "on the relaxed film" by a formula. With
V = -lam (X - X_eq) every vertex relaxes exponentially, X(t) = X_eq + (X0 - X_eq) e^(-lam t),
and with V = -|X|^2 X (a nonlinear field) the exact solution is X0 / sqrt(1 + 2 |X0|^2 t).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from orchestrate.run.integrators import Memory, make_integrator


class FakeSpb:
    """An SpbSystem whose velocity is ``field(X)``; counts the relaxations."""

    def __init__(self, x0: np.ndarray, field, stiffness: float = 0.0, edge: float = 1.0):
        self.x = np.array(x0, float)
        self.field = field
        self._stiffness = stiffness
        self.edge = edge
        self.relaxations = 0

    def spb_state(self):
        return self.x.copy(), self.field(self.x), np.full(len(self.x), self.edge)

    def move_spb(self, targets: np.ndarray, elapsed=None) -> None:
        self.x = np.array(targets, float)
        self.relaxations += 1

    def stiffness(self) -> float:
        return self._stiffness


X0 = np.array([[1.0, 0.0, 0.5], [0.3, 0.0, -0.2]])
X_EQ = np.array([[0.2, 0.0, 0.1], [0.0, 0.0, 0.0]])
LAM = 2.0


def linear(x):
    return -LAM * (x - X_EQ)


def exact_linear(t):
    return X_EQ + (X0 - X_EQ) * math.exp(-LAM * t)


def nonlinear(x):
    return -np.sum(x ** 2, axis=1)[:, None] * x


def exact_nonlinear(t):
    return X0 / np.sqrt(1 + 2 * np.sum(X0 ** 2, axis=1) * t)[:, None]


def integrate(name: str, field, t_end: float, dt: float, **kw):
    system = FakeSpb(X0, field, stiffness=kw.pop("stiffness", 0.0))
    integ = make_integrator(name, dt, kw.pop("dt_min", 1e-9), kw.pop("dt_max", 1.0),
                            kw.pop("tolerance", 1e-5), kw.pop("max_move", 1.0))
    t, step, steps, memory = 0.0, dt, 0, None
    while t < t_end - 1e-12:
        r = integ.step(system, min(step, t_end - t), memory)
        t += r.dt
        step, memory = r.dt_next, r.memory  # the loop carries the memory (LoopState)
        steps += 1
    return system, steps


@pytest.mark.parametrize("field,exact", [(linear, exact_linear), (nonlinear, exact_nonlinear)])
@pytest.mark.parametrize("name,order", [("euler", 1), ("heun", 2)])
def test_order_of_convergence(name, order, field, exact):
    errors = []
    for dt in (0.02, 0.01, 0.005):
        system, _ = integrate(name, field, 1.0, dt)
        errors.append(np.abs(system.x - exact(1.0)).max())
    rates = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    # halving dt divides the error by 2^order, to within the O(dt) correction of the
    # leading term at these dt (measured rates within 0.05 of the order)
    assert rates == pytest.approx([order, order], abs=0.1), (errors, rates)


def test_fixed_step_integrators_return_their_step_and_count_relaxations():
    for name, relaxations in (("euler", 1), ("heun", 2)):
        system = FakeSpb(X0, linear)
        r = make_integrator(name, 0.01, 1e-9, 1.0, 1e-5, 1.0).step(system, 0.004)
        assert r.dt == 0.004 and r.dt_next == 0.01  # the next step is the scene's dt
        assert r.evaluations == relaxations == system.relaxations


def test_adaptive_meets_its_tolerance_per_step():
    tol = 1e-6
    system, steps = integrate("adaptive", nonlinear, 1.0, 0.1, tolerance=tol)
    err = np.abs(system.x - exact_nonlinear(1.0)).max()
    # the local error per step is controlled, so the global error is at most about
    # steps * tol (it is far below: the local errors of a contracting flow decay)
    assert err < steps * tol, (err, steps)
    coarse, coarse_steps = integrate("adaptive", nonlinear, 1.0, 0.1, tolerance=1e-3)
    assert coarse_steps < steps  # a looser tolerance takes fewer steps


def test_adaptive_rejects_a_step_too_large_and_shrinks_it():
    system = FakeSpb(X0, nonlinear)
    integ = make_integrator("adaptive", 0.5, 1e-9, 1.0, 1e-6, 1.0)
    r = integ.step(system, 0.5)
    assert r.rejected >= 1 and r.dt < 0.5 and r.error <= 1e-6


def test_adaptive_keeps_below_the_stability_bound_and_the_move_limit():
    lam = 100.0
    system = FakeSpb(X0, lambda x: -lam * (x - X_EQ), stiffness=lam)
    integ = make_integrator("adaptive", 1.0, 1e-9, 1.0, 1.0, 1.0)
    r = integ.step(system, 1.0)
    assert r.dt <= 1.8 / lam * (1 + 1e-12)  # dt * lambda <= 1.8 < 2 (explicit stability)
    system = FakeSpb(X0, linear)
    system.edge = 1e-3
    integ = make_integrator("adaptive", 1.0, 1e-9, 1.0, 1.0, 0.1)
    x, v, _ = system.spb_state()
    r = integ.step(system, 1.0)
    # no vertex moved more than max_move (0.1) edge lengths at its initial speed
    assert r.dt <= 0.1 * 1e-3 / np.linalg.norm(v, axis=1).max() * (1 + 1e-12)


def test_ab2_is_second_order_at_fixed_steps():
    # dt_max = dt and a tolerance it never meets fix the step: an Euler start, then
    # Adams-Bashforth steps of equal length
    for field, exact in ((linear, exact_linear), (nonlinear, exact_nonlinear)):
        errors = []
        for dt in (0.02, 0.01, 0.005):
            system, _ = integrate("ab2", field, 1.0, dt, dt_max=dt, tolerance=1e9)
            errors.append(np.abs(system.x - exact(1.0)).max())
        rates = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
        assert rates == pytest.approx([2, 2], abs=0.15), (errors, rates)


def test_ab2_relaxes_once_per_step_and_estimates_its_local_error():
    # Milne's device: from the start X_n (exact) and an exact previous velocity, the
    # estimate err = |D| (2h/3 + k)/(h + k) is the local error of the step to leading
    # order (checked against the exact solution, at a ratio r = h/k = 1.5)
    k, h = 0.02, 0.03
    x_prev = exact_nonlinear(0.5 - k)
    system = FakeSpb(exact_nonlinear(0.5), nonlinear)
    integ = make_integrator("ab2", h, 1e-9, 1.0, 1e9, 1.0)
    memory = Memory(system.x.copy(), nonlinear(x_prev), nonlinear(system.x), k)
    r = integ.step(system, h, memory)
    assert r.evaluations == 1 == system.relaxations and r.dt == h
    actual = np.abs(system.x - exact_nonlinear(0.5 + h)).max()
    assert r.error == pytest.approx(actual, rel=0.15), (r.error, actual)


def test_ab2_meets_its_tolerance_and_takes_fewer_relaxations_than_adaptive():
    tol = 1e-6
    system, steps = integrate("ab2", nonlinear, 1.0, 0.1, tolerance=tol)
    err = np.abs(system.x - exact_nonlinear(1.0)).max()
    assert err < steps * tol, (err, steps)
    heun, _ = integrate("adaptive", nonlinear, 1.0, 0.1, tolerance=tol)
    assert system.relaxations < heun.relaxations


def test_ab2_keeps_below_its_stability_bound():
    # Adams-Bashforth at equal steps is stable for dt lambda < 1 (Heun and Euler: 2)
    lam = 100.0
    system = FakeSpb(X0, lambda x: -lam * (x - X_EQ), stiffness=lam)
    integ = make_integrator("ab2", 1.0, 1e-9, 1.0, 1.0, 1.0)
    first = integ.step(system, 1.0)  # an Euler step: no previous velocity yet
    assert first.dt <= 1.8 / lam * (1 + 1e-12)
    dt, memory = first.dt_next, first.memory
    for _ in range(200):  # the saw-tooth root at dt lambda = 0.9 is -0.87 per step
        r = integ.step(system, dt, memory)
        dt, memory = r.dt_next, r.memory
        assert r.dt * lam < 2 / (1 + r.dt / first.dt) or r.dt * lam < 1
        first = r
    assert r.dt * lam == pytest.approx(0.9, rel=1e-6)  # settles at 90% of the bound
    assert np.abs(system.x - X_EQ).max() < 1e-6  # and converges: no growing saw-tooth


def test_ab2_history_follows_vertices_by_position():
    integ = make_integrator("ab2", 0.01, 1e-9, 1.0, 1e-5, 1.0)
    where = np.array([[0.0, 0, 0], [1.0, 0, 0], [2.0, 0, 0]])
    memory = Memory(where, np.array([[1.0, 0, 0], [3.0, 0, 0], [5.0, 0, 0]]),
                    np.array([[2.0, 0, 0], [4.0, 0, 0], [6.0, 0, 0]]), 0.01)
    edge = np.ones(4)
    x = np.array([[0.0, 0, 0], [0.5, 0, 0], [1.0, 0, 0], [2.0, 0, 0]])
    now = np.array([[2.0, 0, 0], [5.0, 0, 0], [4.0, 0, 0], [6.5, 0, 0]])
    got = integ._previous(memory, x, now, edge)
    # vertices that did not move keep their own; one added midway gets the mean; and
    # each is shifted by the jump between the velocity now and at the last step's end
    # (0 for the first and third: no remesh there; 2 for the new one, 0.5 for the last)
    assert np.allclose(got[:, 0], [1.0, 2.0 + 2.0, 3.0, 5.0 + 0.5]) and got[0, 0] == 1.0
    assert integ._previous(memory, np.array([[9.0, 0, 0]]), now[:1], edge[:1]) is None
    assert integ._previous(None, x, now, edge) is None  # no memory: an Euler step


def test_memory_round_trips_through_json_exactly():
    """The checkpoint keeps ab2's memory (LoopState.to_json): every bit of it."""
    import json

    rng = np.random.default_rng(1)
    m = Memory(rng.normal(size=(5, 3)), rng.normal(size=(5, 3)), rng.normal(size=(5, 3)),
               0.1 / 3)
    back = Memory.from_json(json.loads(json.dumps(m.to_json())))
    assert all(np.array_equal(getattr(m, k), getattr(back, k)) for k in ("where", "prev", "last"))
    assert back.dt_prev == m.dt_prev and Memory.from_json(None) is None
