"""Every kernel of the walk (generators.walk.kernels) against its numpy twin
(generators.walk.kernels_numpy): the same functions and signatures, the same results on
random inputs, at the kernels' edges and on the very arguments real walks pass them; then
whole walks on either tier, and the numpy tier's walk without numba."""

from __future__ import annotations

import copy
import inspect
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import humanoid
from generators.walk import kernels as ck
from generators.walk import kernels_numpy as nk
from generators.walk.com_plan import preview_gains
from humanoid import compiled, quat
from test_kernels import swing_leg

ROOT = Path(__file__).resolve().parents[1]
STAIRS = ROOT / "generators" / "examples" / "stairs_example.json"
TOL = dict(rtol=1e-12, atol=1e-12)  # float64 rounding (numpy's own transcendental functions)
WALKS = {
    "straight": lambda: humanoid.walk(steps=6),
    "arc": lambda: humanoid.walk("arc:90,2"),
    "stairs": lambda: humanoid.walk(footprints=str(STAIRS)),
    "moon": lambda: humanoid.walk(steps=6, gravity=1.62),
}


def _same(a, b, **tol):
    """Tuples element by element; bool and int arrays equal; floats with the same NaN and
    infinities and otherwise within ``tol`` (``TOL`` by default)."""
    if isinstance(a, tuple):
        assert isinstance(b, tuple) and len(a) == len(b)
        for x, y in zip(a, b):
            _same(x, y, **tol)
        return
    a, b = np.asarray(a), np.asarray(b)
    assert a.shape == b.shape and a.dtype == b.dtype
    if a.dtype.kind != "f":
        np.testing.assert_array_equal(a, b)
        return
    np.testing.assert_array_equal(np.isnan(a), np.isnan(b))
    np.testing.assert_array_equal(np.where(np.isinf(a), a, 0.0), np.where(np.isinf(b), b, 0.0))
    fin = np.isfinite(a)
    np.testing.assert_allclose(a[fin], b[fin], **(tol or TOL))


def _both(name, *args, **kw):
    """The kernel and its twin on (copies of) the same arguments: their results."""
    a1, a2 = copy.deepcopy(args), copy.deepcopy(args)
    return getattr(ck, name)(*a1, **kw), getattr(nk, name)(*a2, **kw), a1, a2


def test_the_twins_have_the_same_functions_and_signatures():
    assert ck.__all__ == nk.__all__ and len(ck.__all__) == 12
    for name in ck.__all__:
        assert callable(getattr(ck, name)) and callable(getattr(nk, name)), name
        assert inspect.signature(getattr(ck, name)).parameters.keys() == inspect.signature(getattr(nk, name)).parameters.keys(), name
        defaults = [(p.name, p.default) for p in inspect.signature(getattr(ck, name)).parameters.values()]
        assert defaults == [(p.name, p.default) for p in inspect.signature(getattr(nk, name)).parameters.values()], name
    assert ck.gaussian_weights is nk.gaussian_weights  # (plain numpy: one definition)


def test_the_walk_picks_its_kernels_by_size_and_environment(monkeypatch):
    monkeypatch.setenv("HUMANOID_KERNELS", "auto")
    assert compiled.pick("generators.walk.kernels", 400) is nk
    assert compiled.pick("generators.walk.kernels", compiled.COMPILED_FRAMES) is ck
    monkeypatch.setenv("HUMANOID_KERNELS", "numpy")
    assert compiled.pick("generators.walk.kernels", 10**6) is nk


# ---------------------------------------------------------------------- what real walks pass them


@pytest.fixture(scope="module")
def recorded():
    """Every call a walk makes to its kernels, by name: ``[(args, kwargs), ...]`` (copies, taken
    before the call), from the walks of ``WALKS`` on the compiled tier."""
    calls: dict = {}
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv("HUMANOID_KERNELS", "compiled")
        for name in ck.__all__:
            def rec(*a, _fn=getattr(ck, name), _name=name, **kw):
                calls.setdefault(_name, []).append((copy.deepcopy(a), copy.deepcopy(kw)))
                return _fn(*a, **kw)
            mp.setattr(ck, name, rec)
        for make in WALKS.values():
            make()
    return calls


def _real_calls(recorded, name):
    """The recorded calls of a kernel; for those the walk does inline, the arguments of the
    calls that do them: clamp_feet the feet, hips and clamps of the leg passes on level
    ground, parabolic_opening the envelopes and parabolas of the pelvis curves."""
    if name == "clamp_feet":
        return [((a[1] + quat.rotate(a[0], a[2]), a[3], a[4], a[5], a[6], *kw["clamp"]), {})
                for a, kw in recorded["leg_chain"] if kw.get("clamp") is not None]
    if name == "parabolic_opening":
        return [((a[0], a[1], a[3], a[2]), {}) for a, _ in recorded["pelvis_curve"]]
    return recorded.get(name, [])


@pytest.mark.parametrize("name", ck.__all__)
def test_the_twins_agree_on_what_real_walks_pass_them(recorded, name):
    calls = _real_calls(recorded, name)
    assert calls, f"no walk calls {name}"
    for args, kw in calls:
        got, want, a1, a2 = _both(name, *args, **kw)
        _same(got, want)
        if name == "leg_chain":  # (its segment centres go into the array it is given)
            _same(a1[13], a2[13])


def test_real_walks_reach_the_kernels_edges(recorded):
    """The recorded calls cover the cases: legs with and without the ankle clamp (level
    ground, stairs), swing measures on flat and uneven ground, stairs in the foot tracks."""
    clamps = {kw.get("clamp") is None for _, kw in recorded["leg_chain"]}
    assert clamps == {True, False}
    assert {np.ndim(args[13]) == 0 for args, _ in recorded["swing_measures"]} == {True, False}
    rises = [np.ptp(args[1][:, 1]) for args, _ in recorded["foot_track"]]
    assert max(rises) > 0.1 and min(rises) == 0.0


def test_foot_tracks_agree_at_every_phase_with_other_bump_powers(recorded):
    """Dense times over every track (before the first stance, every phase, after the last),
    the walk's bump exponents and others; one stance alone (no swing)."""
    for args, kw in recorded["foot_track"]:
        t = np.linspace(args[3][0] - 0.5, args[4][-1] + 0.5, 3001)
        for powers in (args[12], ((2, 6), (4, 4)), ((0, 1), (1, 0))):
            for extra in (kw, {}):  # (the walk's fitted heel rises and the swing's lowest pitch, and the defaults)
                got, want, _, _ = _both("foot_track", t, *args[1:12], powers, *args[13:], **extra)
                _same(got, want, rtol=0, atol=1e-15)
                assert np.any(got[5]) and not np.all(got[5])
    # (the walks' swings come to rest at their lowest pitch: the compiled and numpy knots agree there)
    assert any(np.min(_both("foot_track", np.linspace(a[3][0], a[4][-1], 3001), *a[1:], **kw)[0][1]) <= kw["lowest_pitch"] + 1e-6
               for a, kw in recorded["foot_track"] if kw.get("lowest_pitch", -np.inf) > -np.inf)
    one = [a[:1] for a in recorded["foot_track"][0][0][1:10]]
    got, want, _, _ = _both("foot_track", np.linspace(-1, 3, 50), *one, np.zeros((0, 2)), *recorded["foot_track"][0][0][11:])
    _same(got, want)
    assert not np.any(got[5]) and np.isnan(got[4]).all()


# ---------------------------------------------------------------------- legs


def _leg(rng, T, *, stretch=True):
    """A swing leg (test_kernels.swing_leg) and, with ``stretch``, ankles past the leg's
    reach, at its full stretch, and closer than its bones allow."""
    pelvis_rot, pelvis_pos, hip_off, hip, ankle, foot = swing_leg(rng, T)
    if stretch:
        d = ankle - hip
        d /= np.linalg.norm(d, axis=-1, keepdims=True)
        ankle[0::7] = hip[0::7] + d[0::7] * 0.90  # past the reach (0.85)
        ankle[1::7] = hip[1::7] + d[1::7] * 0.85 * 0.9995  # at full stretch
        ankle[2::7] = hip[2::7] + d[2::7] * 0.005  # closer than |a − b|
    return pelvis_rot, pelvis_pos, hip_off, hip, ankle, foot


@pytest.mark.parametrize("seed", range(3))
def test_legs_agree_at_full_stretch_and_with_the_ankle_clamp_on_and_off(seed):
    rng = np.random.default_rng(seed)
    T, n = 350, 5
    pelvis_rot, pelvis_pos, hip_off, hip, ankle, foot = _leg(rng, T)
    toe = quat.normalize(rng.normal(size=(T, 4)) * [5, 1, 1, 1])
    slots = np.array([-1, 0, 1, 2, 3])  # hip, knee, ankle, a foot joint, the toes
    offsets = np.vstack((hip_off, [0, -0.43, 0], [0, -0.42, 0], [0, -0.03, 0.05], [0, -0.02, 0.1]))
    rest = quat.normalize(rng.normal(size=(n, 4)))
    com = rng.normal(size=(n, 3)) * 0.1
    weight = np.where(np.arange(T) % 3 == 0, 0.0, rng.uniform(0.2, 1.0, T))
    lo, soft = np.radians(-30.0), np.radians(2.0)
    out = {}
    for clamp in (None, (weight, lo, soft)):
        seg = np.full((T, n + 2, 3), np.nan)
        got, want, a1, a2 = _both("leg_chain", pelvis_rot, pelvis_pos, hip_off, 0.43, 0.42, ankle, foot, toe, slots, offsets,
                                  rest, com, [0, 1, 2, 4], seg, 1, clamp=clamp, centres=[4, 0, 2])
        _same(got, want)
        _same(a1[13], a2[13])
        assert np.isnan(a2[13][:, [0, 4, 5, 6]]).all()  # only its own columns written
        out[clamp is None] = got
    assert np.max(quat.angle_between(out[True][:, 2], out[False][:, 2])) > 0.05  # the clamp pitches some feet
    # clamp_feet: the same feet pitched, those it leaves alone bit for bit on both tiers
    got, want, _, _ = _both("clamp_feet", hip, 0.43, 0.42, ankle, foot, weight, lo, soft)
    _same(got, want)
    np.testing.assert_array_equal(want[weight == 0], foot[weight == 0])


def test_swing_measures_agree_on_flat_and_uneven_ground_with_empty_swings_and_windows():
    rng = np.random.default_rng(31)
    n, S, H = 240, 6, 4
    hip = rng.normal(size=(n, 3)) * 0.05 + [0, 0.95, 0]
    ankle = hip + rng.normal(size=(n, 3)) * [0.2, 0.05, 0.25] - [0, 0.72, 0]
    ankle[::11] = hip[::11] - [0, 0.9, 0]  # (out of reach: the knee straight)
    foot = quat.normalize(rng.normal(size=(n, 4)) * [6, 1, 0.3, 0.3])
    toe = quat.normalize(rng.normal(size=(n, 4)) * [6, 1, 0.1, 0.1])
    shift = rng.uniform(-0.02, 0.05, (H, n))
    weight = np.where(rng.uniform(size=n) < 0.3, 0.0, rng.uniform(0, 1, n))
    swing = np.sort(rng.integers(0, S - 2, n))  # the last two swings have no frames
    windows = rng.uniform(size=(n, 3)) < 0.5
    windows[swing == 1, 0] = False  # a swing with no frame in the early window
    windows[swing == 2] = False  # ... and one in none
    mtp = np.array([0.0, -0.05, 0.14])
    heel_pts = rng.normal(size=(3, 3)) * 0.03 + [0, -0.07, -0.05]
    fore_pts = rng.normal(size=(4, 3)) * 0.03 + [0, -0.02, 0.04]
    args = (hip, 0.43, 0.42, ankle, shift, foot, toe, weight, np.radians(-30), np.radians(2), mtp, heel_pts, fore_pts)
    uneven = (rng.normal(size=n) * 0.01, rng.normal(size=n) * 0.01)
    for ground in (0.01, uneven):
        for need in ((True, True, True, True), (False, False, True, True), (True, True, False, False), (False, True, False, False)):
            got, want, _, _ = _both("swing_measures", *args, ground, swing, S, windows, need=need)
            _same(got, want)
            assert np.isnan(want[..., [not x for x in need]]).all()
        full, _, _, _ = _both("swing_measures", *args, ground, swing, S, windows)
        assert np.all(full[:, S - 2:, 0] == 0.0) and np.isinf(full[:, S - 2:, 1:]).all()  # no frames
        assert np.isinf(full[:, 1, 1]).all() and np.isfinite(full[:, 1, 2]).all()  # none in a window
        assert np.isinf(full[:, 2, 1:]).all() and np.all(full[:, 2, 0] > 0)
    nothing = np.zeros((n, 3), dtype=bool)
    got, want, _, _ = _both("swing_measures", *args, 0.01, swing, S, nothing)
    _same(got, want)


@pytest.mark.parametrize("kernels", [ck, nk], ids=["compiled", "numpy"])
def test_interp_columns_are_numpy_interp_per_column_on_both_tiers(kernels):
    rng = np.random.default_rng(41)
    fp = np.linspace(-0.1, 0.3, 9)
    for kind in ("sorted", "unsorted", "ties", "inf"):
        xp = rng.normal(size=(9, 6))
        if kind != "unsorted":
            xp = np.sort(xp, axis=0)
        if kind == "ties":
            xp[3:5] = xp[3]
        if kind == "inf":
            xp[-2:] = np.inf
        for x in (-5.0, 0.0, float(xp[4, 2]), 0.3, 5.0):
            want = np.array([np.interp(x, xp[:, k], fp) for k in range(6)])
            np.testing.assert_array_equal(kernels.interp_columns(x, xp, fp), want)
    assert kernels.interp_columns(0.0, np.zeros((9, 0)), fp).shape == (0,)


# ---------------------------------------------------------------------- pelvis


def test_pelvis_frames_and_the_reach_envelope_agree():
    rng = np.random.default_rng(53)
    T = 200
    angles = [rng.normal(size=T) * 2 for _ in range(4)]
    got, want, _, _ = _both("pelvis_frames", *angles, np.array([0.0, 0.1, 0.01]), np.array([[0.09, -0.07, 0.0], [-0.09, -0.07, 0.0]]))
    _same(got, want, rtol=0, atol=1e-15)
    root_xz = rng.normal(size=(T, 2)) * 0.1
    hips, ankles = rng.normal(size=(2, T, 3)) * 0.1, rng.normal(size=(2, T, 3)) * [0.5, 0.02, 0.5]  # some out of reach
    got, want, _, _ = _both("reach_envelope", root_xz, hips, ankles, np.array([0.84, 0.80]), 0.002)
    np.testing.assert_array_equal(got, want)  # (square roots only: the same bits)


@pytest.mark.parametrize("n, half, c, c_up", [(3000, 120, 4e-4, 3.5e-4), (400, 2, 4e-4, 4e-4), (400, 9, 1e-3, 2e-4),
                                              (500, 60, 1e-2, 1e-2), (1, 4, 1e-3, 1e-3), (2, 1, 1.0, 1.0), (50, 0, 1e-3, 1e-3)])
def test_parabolic_openings_agree_whether_the_window_binds_or_not(n, half, c, c_up):
    """A window wider than any parabola reaches (the kernel's envelope sweep) and narrow ones
    (its windowed loop); the twin is the windowed definition throughout."""
    rng = np.random.default_rng(n + half)
    y = np.cumsum(rng.normal(size=n)) * 0.01
    binds = c_up * half * half < np.ptp(y)
    got, want, _, _ = _both("parabolic_opening", y, c, half, c_up)
    if binds:
        np.testing.assert_array_equal(got, want)
    else:
        np.testing.assert_allclose(got, want, rtol=0, atol=1e-15)
    assert nk.parabolic_opening(np.zeros(0), c, half).shape == (0,)


@pytest.mark.parametrize("size", [6, 7, 1])
def test_pelvis_curves_agree_with_their_pushes(size):
    rng = np.random.default_rng(5)
    t = np.arange(2000)
    env = 0.95 - 0.04 * np.abs(np.sin(t / 23.0)) + 0.002 * rng.normal(size=t.size)
    for half in (30, 400):  # the opening's window binding, and not
        got, want, _, _ = _both("pelvis_curve", env, 4e-4, 3.5e-4, half, size / 3.0, size, gain=1.5, tol=1e-5, rounds=10)
        np.testing.assert_allclose(got, want, rtol=0, atol=1e-15)
        assert np.all(want <= env)
    for sigma in (0.5, 2.0, 7.3):
        np.testing.assert_array_equal(ck.gaussian_weights(sigma), nk.gaussian_weights(sigma))


# ---------------------------------------------------------------------- upper body, servo


def test_upper_body_poses_agree():
    rng = np.random.default_rng(61)
    F, J = 40, 24
    rest = quat.normalize(rng.normal(size=(J, 4)))
    q_root, q_sacro = (quat.normalize(rng.normal(size=(F, 4)) * [5, 0.2, 1, 0.2]) for _ in range(2))
    s, lean, heading = rng.uniform(-1.2, 1.2, F), rng.uniform(0, 0.1, F), rng.uniform(-3, 3, F)
    thorax, nod = rng.uniform(-1.2, 1.2, F), rng.uniform(-0.05, 0.05, F)
    for twist, leans, follow in (([3, 4], [4, 5, 5], 0.2), ([], [], 0.0), ([3], [4], 1.0)):  # (a joint leaned twice; none at all)
        got, want, _, _ = _both("upper_body_pose", rest, q_root, q_sacro, 1, s, thorax, lean, heading, nod, twist, 0.05, leans,
                                [10, 11], [12, 13], [14, 15, 16, 17, 18], [0, 0, 1, 1, 1], 0.26, 0.1, 0.35, 0.2, 0.26,
                                [1, 2, 3, 4, 5], 6, follow)
        # (the head's share of the trunk's turn goes through atan2 and sin, numpy's and libm's)
        _same(got, want, rtol=0, atol=1e-15 if follow == 0.0 else 1e-14)


@pytest.mark.parametrize("dt, g", [(0.01, 9.81), (1 / 60, 1.62)])
def test_preview_servos_agree(dt, g):
    """The step-by-step recursion against its prefix sum by doubling, on steps of the
    reference, from rest and from a moving start; and on the shortest runs."""
    A, B, C, G_i, G_x, G_p = preview_gains(dt, 0.8, g, 1.6)
    rng = np.random.default_rng(7)
    n = 1700
    p_ref = np.repeat(rng.normal(size=(n // 50, 2)) * 0.1, 50, axis=0)
    padded = np.concatenate((p_ref, np.repeat(p_ref[-1:], G_p.size + 1, axis=0)))  # the previewed feed-forward
    ff = np.stack([np.correlate(padded[1:n + G_p.size, d], G_p, mode="valid")[:n] for d in range(2)], -1)
    for x0 in (np.zeros((3, 2)), rng.normal(size=(3, 2)) * 0.05):
        got, want, _, _ = _both("preview_servo", A, B[:, 0], C[0], G_i, G_x, p_ref, ff, x0)
        _same(got, want, rtol=1e-9, atol=1e-11)
    for m in (0, 1, 2, 3):
        got, want, _, _ = _both("preview_servo", A, B[:, 0], C[0], G_i, G_x, p_ref[:m], ff[:m], x0)
        _same(got, want, rtol=1e-12, atol=1e-13)


def test_the_twins_refuse_the_same_arguments():
    seg = np.empty((3, 2, 3))
    q, p = np.tile([1.0, 0, 0, 0], (3, 1)), np.zeros((3, 3))
    bad = {
        "leg_chain": ((q, p, np.zeros(3), 0.4, 0.4, p, q, q, [0, 0], np.zeros((2, 3)), q[:2], np.zeros((2, 3)), [0, 1, 1, 1], seg, 0), {}),
        "swing_measures": ((p, 0.4, 0.4, p, np.zeros((1, 3)), q, q, np.zeros(3), 0.0, 1.0, np.zeros(3), np.zeros((1, 3)),
                            np.zeros((1, 3)), 0.0, [0, 1, 2], 2, np.ones((3, 3), bool)), {}),
        "interp_columns": ((0.0, np.zeros((3, 2)), np.zeros(2)), {}),
        "reach_envelope": ((np.zeros((3, 2)), np.zeros((2, 3, 3)), np.zeros((2, 4, 3)), np.ones(2), 0.0), {}),
        "foot_track": ((np.zeros(3), np.zeros((0, 3)), *[np.zeros(0)] * 8, np.zeros((0, 2)), np.ones(2), ((3, 7), (5, 4)),
                        np.zeros(3), np.zeros(3), np.zeros(3), 0.3, 1.0, 0.02), {}),
        "pelvis_curve": ((np.zeros(10), 1e-3, 1e-3, 3, 1.0, 0), {}),
        "parabolic_opening": ((np.zeros(10), 1e-3, -1), {}),
    }
    for name, (args, kw) in bad.items():
        with pytest.raises(ValueError) as a:
            getattr(ck, name)(*copy.deepcopy(args), **kw)
        with pytest.raises(ValueError) as b:
            getattr(nk, name)(*copy.deepcopy(args), **kw)
        assert str(a.value) == str(b.value), name
    one = (np.zeros(3), np.zeros((1, 3)), *[np.zeros(1)] * 8, np.zeros((0, 2)), np.ones(2))
    for powers in (((3, 7),), ((3, -1), (5, 4)), ((3.5, 7), (5, 4))):
        for k in (ck, nk):
            with pytest.raises(ValueError, match="powers"):
                k.foot_track(*one, powers, np.zeros(3), np.zeros(3), np.zeros(3), 0.3, 1.0, 0.02)


# ---------------------------------------------------------------------- whole walks


@pytest.mark.parametrize("kind", list(WALKS))
def test_a_walk_is_the_same_walk_on_either_tier(monkeypatch, kind):
    monkeypatch.setenv("HUMANOID_KERNELS", "numpy")
    a = WALKS[kind]()
    monkeypatch.setenv("HUMANOID_KERNELS", "compiled")
    b = WALKS[kind]()
    assert a.clip.num_frames == b.clip.num_frames
    np.testing.assert_allclose(a.clip.root_translation, b.clip.root_translation, rtol=0, atol=1e-9)
    assert float(np.max(quat.angle_between(a.clip.local_rot, b.clip.local_rot))) < 1e-9
    ra, rb = a.report(), b.report()
    assert ra.passed == rb.passed and len(ra.checks) == len(rb.checks)
    for ca, cb in zip(ra.checks, rb.checks):
        assert ca.name == cb.name and ca.passed == cb.passed, ca.name
        # (relative: the Moon's ZMP leaves the soles by kilometres, a figure that amplifies rounding)
        assert ca.value is None or ca.value == pytest.approx(cb.value, rel=1e-7, abs=1e-9), ca.name


def test_a_short_walk_runs_without_numba(tmp_path):
    """On the numpy tier nothing on the walk's path imports numba: its modules, a walk, its
    report and its file."""
    code = ("import sys, humanoid, generators.walk.generate, generators.walk.tracks, generators.walk.upper_body, "
            "generators.walk.com_plan, generators.walk.kernels_numpy; r = humanoid.walk(steps=10); r.report(); "
            f"r.write({str(tmp_path / 'x.usda')!r}); print('numba' in sys.modules)")
    env = dict(os.environ, HUMANOID_KERNELS="numpy")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT, env=env, check=True)
    assert out.stdout.strip() == "False", out.stderr
    assert (tmp_path / "x.usda").stat().st_size > 0
