"""The walk's dynamics filter (generators/walk/dynamics_filter.py), on maps whose fixed point is
known, and on the walk it once stalled on."""

from __future__ import annotations

import numpy as np
import pytest

import humanoid
from generators.walk.dynamics_filter import run_filter


def _linear(A, b):
    """A pass of the fixed-point problem ``x = A x + b``: its 'departure' is the residual, its
    correction ``x − (A x + b)`` (a full step lands on ``A x + b``)."""
    A, b = np.asarray(A, float), np.asarray(b, float)

    def build(x):
        r = x - (A @ x.ravel() + b).reshape(x.shape)
        return (r, x.copy())

    return build, (lambda err: err)


@pytest.mark.parametrize("eig", [-0.5, 0.9, -1.3, 1.2, 1.6])
def test_the_passes_find_the_fixed_point_where_the_relaxed_ones_cannot(eig):
    """Maps whose plain iteration converges (−0.5, 0.9), oscillates (−1.3: the full step
    diverges) or runs away (1.2, 1.6: no relaxed step converges, the departure grows from the
    start): the fixed point is found to the tolerance, and the kept pass is the best measured."""
    rng = np.random.default_rng(7)
    n = 12
    Q, _ = np.linalg.qr(rng.normal(size=(n, n)))
    A = Q @ np.diag(np.r_[eig, rng.uniform(-0.4, 0.4, n - 1)]) @ Q.T
    b = rng.normal(size=n)
    fixed = np.linalg.solve(np.eye(n) - A, b)
    build, correction = _linear(A, b)
    x0 = np.zeros((n // 2, 2))
    info = {}
    score, x, built = run_filter(build, correction, x0, build(x0), passes=6, max_passes=40, tolerance=5e-3,
                                 diagnostics=info)
    scores = [v for k, v in info.items() if k.startswith("zmp_error_pass_")]
    assert score == min(scores)
    assert score <= 5e-3  # (from a departure of 2: under a quarter of a per cent)
    np.testing.assert_allclose(x.ravel(), fixed, atol=0.02)
    np.testing.assert_array_equal(built[1], x)  # (the pass kept is the pass built on the path returned)


@pytest.mark.parametrize("kw", [dict(steps=4), dict(steps=8), dict(path="arc:90,2"), dict(steps=6, fps=240),
                                dict(steps=6, gravity=1.62)], ids=str)
def test_the_accelerated_passes_run_only_for_walks_the_relaxed_ones_leave_above_the_tolerance(kw):
    """Under the tolerance after the relaxed passes: exactly those passes, none accelerated;
    above it: accelerated passes follow."""
    r = humanoid.walk(**kw)
    scores = [v for k, v in r.info.items() if k.startswith("zmp_error_pass_")]
    if min(scores[:6]) <= 0.015:
        assert len(scores) == 6 and r.info["dynamics_accelerated_passes"] == 0
    else:
        assert len(scores) > 6 and r.info["dynamics_accelerated_passes"] >= 1


def test_the_walk_the_relaxed_passes_stalled_on_is_taken_under_the_tolerance():
    """101 fps, double support 0.3: the relaxed passes' departure once stuck at 78-95 mm, the step
    halved to 1e-5 (with the scripted heel rise; with the heel fitted to the body the relaxed
    passes reach it, and the accelerated ones are held by the synthetic departure above): the
    best pass is under the 15 mm tolerance and the ZMP inside the support polygon."""
    r = humanoid.walk(path="straight:3", double_support=0.296875, cadence=104.045, fps=101)
    scores = [v for k, v in r.info.items() if k.startswith("zmp_error_pass_")]
    assert min(scores) <= 0.015
    rep = r.report()
    assert rep.passed, rep.failures
