"""Tests for humanoid.interp against independent oracles and defining conditions.

Oracles: scipy (Slerp, CubicHermiteSpline), numpy-quaternion (squad), a slow
reference squad built here from quat.exp/log, the formulas of REFERENCE §6
evaluated here, and finite differences. Rotations are compared as rotations
(q ≡ −q) through quat.angle_between unless a test pins the sign on purpose.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from scipy.interpolate import CubicHermiteSpline
from scipy.spatial.transform import Rotation, Slerp

from humanoid import interp, quat
from humanoid.kernels import interp as kinterp

# ---------------------------------------------------------------------------
# helpers (independent of interp)
# ---------------------------------------------------------------------------


def unit(rng, shape=()):
    """Random unit quaternions of leading shape ``shape``."""
    shape = (shape,) if np.isscalar(shape) else tuple(shape)
    q = rng.normal(size=shape + (4,))
    return q / np.linalg.norm(q, axis=-1, keepdims=True)


def walk(rng, n_keys, n_joints, step):
    """Smooth random-walk keys (K, J, 4) with arbitrary signs: q_k = q_{k-1} exp(δ_k)."""
    q = np.empty((n_keys, n_joints, 4))
    q[0] = unit(rng, n_joints)
    rel = quat.from_rotvec(rng.normal(scale=step, size=(n_keys, n_joints, 3)))
    for k in range(1, n_keys):  # data generation only
        q[k] = quat.mul(q[k - 1], rel[k])
    q /= np.linalg.norm(q, axis=-1, keepdims=True)
    return q * np.where(rng.random((n_keys, n_joints, 1)) < 0.5, -1.0, 1.0)


def ragged_times(rng, n_keys, lo=0.2, hi=1.5, t0=0.0):
    return t0 + np.concatenate(([0.0], np.cumsum(rng.uniform(lo, hi, n_keys - 1))))


def max_angle(a, b):
    return float(np.max(quat.angle_between(a, b)))


def ref_slerp_noflip(a, b, u):
    """a·exp(u·log(a⁻¹b)): the geodesic from a to b as quaternions (no sign flip)."""
    return quat.mul(a, quat.exp(np.asarray(u)[..., None] * quat.log(quat.mul(quat.conj(a), b))))


def ref_squad(key_times, q, s_out, s_in, t):
    """Slow Shoemake squad from quat primitives: q, s_out, s_in (K, J, 4) continuous keys, t (T,)."""
    seg = np.clip(np.searchsorted(key_times, t, side="right") - 1, 0, len(key_times) - 2)
    u = ((t - key_times[seg]) / (key_times[seg + 1] - key_times[seg]))[:, None]
    a = ref_slerp_noflip(q[seg], q[seg + 1], u)
    b = ref_slerp_noflip(s_out[seg], s_in[seg + 1], u)
    return ref_slerp_noflip(a, b, 2 * u * (1 - u))


def shoemake_uniform_inner(q):
    """REFERENCE §6 uniform inner points s_i = q_i exp(−(log(q_i⁻¹q_{i+1}) + log(q_i⁻¹q_{i−1}))/4), ends s = q."""
    s = q.copy()
    inv = quat.conj(q[1:-1])
    s[1:-1] = quat.mul(q[1:-1], quat.exp(-(quat.log(quat.mul(inv, q[2:])) + quat.log(quat.mul(inv, q[:-2]))) / 4))
    return s


def body_rate_jump(curve, key_times, h):
    """max over interior keys of |ω_right − ω_left|, body angular velocities by one-sided differences.

    ω_left ≈ 2 log(q(t_i − h)⁻¹ q(t_i)) / h,  ω_right ≈ 2 log(q(t_i)⁻¹ q(t_i + h)) / h.
    For a C¹ curve the mismatch is O(h); a velocity jump keeps it O(1).
    """
    ti = key_times[1:-1]
    ql, q0, qr = curve(ti - h), curve(ti), curve(ti + h)
    w_left = quat.to_rotvec(quat.mul(quat.conj(ql), q0)) / h
    w_right = quat.to_rotvec(quat.mul(quat.conj(q0), qr)) / h
    return float(np.max(np.linalg.norm(w_right - w_left, axis=-1)))


@pytest.fixture
def rng():
    return np.random.default_rng(20240601)


# ---------------------------------------------------------------------------
# slerp
# ---------------------------------------------------------------------------


def test_slerp_matches_scipy(rng):
    q0, q1 = unit(rng, 60), unit(rng, 60)
    u = rng.uniform(0, 1, (60, 7))
    ours = interp.slerp(q0[:, None], q1[:, None], u)
    assert ours.shape == (60, 7, 4)
    for i in range(60):  # scipy interpolates one pair of keys per Slerp object
        ref = Slerp([0.0, 1.0], Rotation.from_quat(np.stack((q0[i], q1[i])), scalar_first=True))(u[i])
        assert max_angle(ours[i], ref.as_quat(scalar_first=True)) < 1e-12


def test_slerp_shortest_arc_constant_speed_and_ends(rng):
    q0, q1 = unit(rng, 50), unit(rng, 50)
    u = rng.uniform(0, 1, 50)
    out = interp.slerp(q0, q1, u)
    assert max_angle(out, interp.slerp(q0, -q1, u)) < 1e-12  # q1 ≡ −q1
    total = quat.angle_between(q0, q1)  # shortest rotation angle in [0, π]
    assert np.allclose(quat.angle_between(q0, out), u * total, atol=1e-12)
    assert np.allclose(quat.angle_between(out, q1), (1 - u) * total, atol=1e-12)
    assert np.allclose(np.linalg.norm(out, axis=-1), 1.0, atol=1e-15)
    assert max_angle(interp.slerp(q0, q1, 0.0), q0) < 1e-15
    assert max_angle(interp.slerp(q0, q1, 1.0), q1) < 1e-12


@pytest.mark.parametrize("eps", [0.0, 1e-15, 1e-9, 1e-6])
def test_slerp_near_identical(rng, eps):
    q0 = unit(rng, 20)
    axis = rng.normal(size=(20, 3))
    q1 = quat.mul(q0, quat.from_axis_angle(axis, eps))
    u = np.linspace(0, 1, 20)
    out = interp.slerp(q0, q1, u)
    assert np.all(np.isfinite(out))
    assert np.allclose(np.linalg.norm(out, axis=-1), 1.0, atol=1e-15)
    # the result lies on the tiny arc, at fraction u (relative accuracy 1e-6 of the angle, floor 1e-15)
    assert np.allclose(quat.angle_between(q0, out), u * eps, rtol=1e-6, atol=1e-15)


# ---------------------------------------------------------------------------
# slerp_track
# ---------------------------------------------------------------------------


def test_slerp_track_matches_scipy_per_joint(rng):
    n_keys, n_joints = 12, 4
    kt = ragged_times(rng, n_keys, 0.1, 2.0)
    keys = unit(rng, (n_keys, n_joints))  # unrelated random keys: large steps
    t = np.sort(np.concatenate((rng.uniform(kt[0], kt[-1], 300), kt)))
    ours = interp.slerp_track(kt, keys, t)
    assert ours.shape == (t.size, n_joints, 4) and ours.flags.c_contiguous
    for j in range(n_joints):
        ref = Slerp(kt, Rotation.from_quat(keys[:, j], scalar_first=True))(t).as_quat(scalar_first=True)
        assert max_angle(ours[:, j], ref) < 1e-12


# ---------------------------------------------------------------------------
# Hermite position paths
# ---------------------------------------------------------------------------


def test_hermite_given_tangents_matches_scipy(rng):
    kt = ragged_times(rng, 9, 0.1, 2.0)
    p = rng.normal(size=(9, 3))
    m = rng.normal(size=(9, 3))
    t = np.concatenate((rng.uniform(kt[0], kt[-1], 200), kt))
    ref = CubicHermiteSpline(kt, p, m, axis=0)
    for nu in (0, 1, 2):
        ours = interp.hermite(kt, p, t, tangents=m, nu=nu)
        scale = np.max(np.abs(ref(t, nu)))
        np.testing.assert_allclose(ours, ref(t, nu), rtol=0, atol=1e-12 * scale)
    # (m_out, m_in) pair with different tangents: each segment its own two-point CubicHermiteSpline
    m_in = rng.normal(size=(9, 3))
    ours = interp.hermite(kt, p, t, tangents=(m, m_in), nu=1)
    seg = np.clip(np.searchsorted(kt, t, side="right") - 1, 0, 7)
    for i in range(8):
        sel = seg == i
        one = CubicHermiteSpline(kt[i : i + 2], p[i : i + 2], np.stack((m[i], m_in[i + 1])), axis=0)
        np.testing.assert_allclose(ours[sel], one(t[sel], 1), atol=1e-10)


def test_catmull_rom_formula_keys_and_quadratic_exactness(rng):
    kt = ragged_times(rng, 8, 0.1, 2.0)
    p = rng.normal(size=(8, 2))
    m_out, m_in = interp.hermite_tangents(kt, p)
    dm, dp = (kt[1:-1] - kt[:-2])[:, None], (kt[2:] - kt[1:-1])[:, None]
    ref = (dp * (p[1:-1] - p[:-2]) / dm + dm * (p[2:] - p[1:-1]) / dp) / (dm + dp)  # REFERENCE §6
    np.testing.assert_allclose(m_out[1:-1], ref, rtol=1e-13)
    np.testing.assert_array_equal(m_out, m_in)
    np.testing.assert_allclose(interp.hermite(kt, p, kt), p, atol=1e-14)
    # defining property of the three-point rule: the slope of the parabola through the keys
    a, b, c = rng.normal(size=(3, 2))
    quad = a + b * kt[:, None] + c * kt[:, None] ** 2
    m_q, _ = interp.hermite_tangents(kt, quad)
    np.testing.assert_allclose(m_q[1:-1], b + 2 * c * kt[1:-1, None], rtol=1e-12, atol=1e-12)


def test_chord_tangents(rng):
    kt = ragged_times(rng, 7)
    p = rng.normal(size=(7, 3))
    m_out, m_in = interp.hermite_tangents(kt, p, method="chord")
    np.testing.assert_allclose(m_out[1:-1], (p[2:] - p[:-2]) / (kt[2:] - kt[:-2])[:, None], rtol=1e-13)
    np.testing.assert_array_equal(m_out, m_in)


@pytest.mark.parametrize(
    "options",
    [
        {},
        {"method": "chord"},
        {"method": "kochanek-bartels", "tension": 0.3, "bias": -0.4},
        {"start_velocity": np.zeros(3), "end_velocity": [1.0, 2.0, 3.0]},
    ],
)
def test_hermite_c1_at_interior_knots(rng, options):
    kt = ragged_times(rng, 10, 0.1, 2.0)
    p = rng.normal(size=(10, 3))
    ti = kt[1:-1]
    pos = lambda t: interp.hermite(kt, p, t, **options)  # noqa: E731
    acc = np.max(np.abs(interp.hermite(kt, p, np.linspace(kt[0], kt[-1], 2001), nu=2, **options)))
    for h in (1e-4, 1e-5):
        v_left = (pos(ti) - pos(ti - h)) / h
        v_right = (pos(ti + h) - pos(ti)) / h
        # C¹: the one-sided difference quotients differ by at most ~ |p''| h (+ round-off)
        assert np.max(np.abs(v_right - v_left)) < 1.1 * acc * h + 1e-7
    # analytic velocity: left limit (just before the knot) equals the value at the knot (right side)
    eps = 1e-9
    v_l = interp.hermite(kt, p, ti - eps, nu=1, **options)
    v_r = interp.hermite(kt, p, ti, nu=1, **options)
    assert np.max(np.abs(v_r - v_l)) < 2 * acc * eps + 1e-9


def test_hermite_start_stop_at_rest(rng):
    kt = ragged_times(rng, 6)
    p = rng.normal(size=(6, 3))
    zero = np.zeros(3)
    v = interp.hermite(kt, p, [kt[0], kt[-1]], nu=1, start_velocity=zero, end_velocity=zero)
    assert np.max(np.abs(v)) < 1e-12
    h = 1e-6  # and by finite differences of the positions: displacement O(h²) at rest
    pos = interp.hermite(kt, p, [kt[0], kt[0] + h, kt[-1] - h, kt[-1]], start_velocity=zero, end_velocity=zero)
    assert np.max(np.abs(pos[1] - pos[0])) < 1e-9 and np.max(np.abs(pos[3] - pos[2])) < 1e-9


@pytest.mark.parametrize("method", ["catmull-rom", "chord", "kochanek-bartels"])
@pytest.mark.parametrize("n_keys", [2, 3, 7])
def test_natural_end_condition(rng, method, n_keys):
    kt = ragged_times(rng, n_keys)
    p = rng.normal(size=(n_keys, 2))
    acc = interp.hermite(kt, p, [kt[0], kt[-1]], nu=2, method=method, continuity=0.4)
    scale = np.max(np.abs(interp.hermite(kt, p, np.linspace(kt[0], kt[-1], 501), nu=2, method=method, continuity=0.4)))
    assert np.max(np.abs(acc)) < 1e-10 * (1 + scale)
    # second derivative by central differences of the velocity just inside the ends
    h = 1e-5
    v = interp.hermite(kt, p, [kt[0], kt[0] + h, kt[-1] - h, kt[-1]], nu=1, method=method, continuity=0.4)
    assert np.max(np.abs(v[1] - v[0])) / h < 1e-3 * (1 + scale)
    assert np.max(np.abs(v[3] - v[2])) / h < 1e-3 * (1 + scale)


def test_natural_two_keys_is_the_line(rng):
    p = rng.normal(size=(2, 3))
    t = np.linspace(1.0, 3.0, 11)
    np.testing.assert_allclose(interp.hermite([1.0, 3.0], p, t), p[0] + (t[:, None] - 1.0) / 2.0 * (p[1] - p[0]), atol=1e-14)


def test_kochanek_bartels_zero_is_catmull_rom(rng):
    kt = ragged_times(rng, 9)
    p = rng.normal(size=(9, 3))
    t = rng.uniform(kt[0], kt[-1], 100)
    kb = interp.hermite_tangents(kt, p, method="kochanek-bartels")
    cr = interp.hermite_tangents(kt, p)
    np.testing.assert_allclose(kb[0], cr[0], rtol=1e-14, atol=1e-14)
    np.testing.assert_allclose(kb[1], cr[1], rtol=1e-14, atol=1e-14)
    np.testing.assert_allclose(interp.hermite(kt, p, t, method="kochanek-bartels"), interp.hermite(kt, p, t), atol=1e-14)


def test_kochanek_bartels_uniform_matches_classic_formula(rng):
    dt = 0.4
    kt = np.arange(7) * dt
    p = rng.normal(size=(7, 3))
    tt, cc, bb = 0.2, -0.3, 0.5
    m_out, m_in = interp.hermite_tangents(kt, p, method="kochanek-bartels", tension=tt, continuity=cc, bias=bb)
    back, fwd = p[1:-1] - p[:-2], p[2:] - p[1:-1]
    # classic KB (per key step): source tangent at p_i, destination tangent at p_i; per second: / Δ
    src = (1 - tt) * (1 + bb) * (1 + cc) / 2 * back + (1 - tt) * (1 - bb) * (1 - cc) / 2 * fwd
    dst = (1 - tt) * (1 + bb) * (1 - cc) / 2 * back + (1 - tt) * (1 - bb) * (1 + cc) / 2 * fwd
    np.testing.assert_allclose(m_out[1:-1], src / dt, rtol=1e-13)
    np.testing.assert_allclose(m_in[1:-1], dst / dt, rtol=1e-13)


@pytest.mark.parametrize("continuity, sign", [(-0.5, 1.0), (0.5, -1.0)])
def test_kochanek_bartels_continuity_velocity_jump(continuity, sign):
    # an L-shaped corner, evenly timed: incoming secant +x, outgoing secant +y
    kt = np.array([0.0, 1.0, 2.0])
    p = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0]])
    v_left = interp.hermite(kt, p, 1.0 - 1e-9, nu=1, method="kochanek-bartels", continuity=continuity)
    v_right = interp.hermite(kt, p, 1.0, nu=1, method="kochanek-bartels", continuity=continuity)
    jump = v_right - v_left
    secant_change = np.array([-1.0, 1.0])  # v₊ − v₋
    # c < 0 sharpens the corner (velocity jumps towards the outgoing secant), c > 0 the reverse
    assert sign * np.dot(jump, secant_change) > 0.4
    np.testing.assert_allclose(jump, -continuity * secant_change, atol=1e-8)  # 2c(w₋v₋ − w₊v₊), w = ½


def test_hermite_path_dataclass(rng):
    kt = ragged_times(rng, 6)
    p = rng.normal(size=(6, 3))
    path = interp.HermitePath.from_keys(kt, p, method="chord", start_velocity=np.zeros(3))
    t = rng.uniform(kt[0], kt[-1], 50)
    for nu in (0, 1, 2):
        np.testing.assert_allclose(path(t, nu=nu), interp.hermite(kt, p, t, method="chord", start_velocity=np.zeros(3), nu=nu))
    np.testing.assert_allclose(path([kt[0] - 1.0, kt[-1] + 1.0], clamp=True), p[[0, -1]], atol=1e-14)
    with pytest.raises(dataclasses.FrozenInstanceError):
        path.times = kt
    with pytest.raises(ValueError):
        path.points[0, 0] = 1.0  # read-only copy
    with pytest.raises(ValueError, match=r"m_in must have the points shape \(6, 3\)"):
        interp.HermitePath(kt, p, path.m_out, path.m_in[:, :2])
    with pytest.raises(ValueError, match=r"times must be strictly increasing; times\[2\]"):
        interp.HermitePath(kt[[0, 1, 1, 3, 4, 5]], p, path.m_out, path.m_in)


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), n_keys=st.integers(2, 8), dim=st.integers(1, 4))
def test_hermite_property_keys_and_c1(seed, n_keys, dim):
    rng = np.random.default_rng(seed)
    kt = ragged_times(rng, n_keys, 0.01, 3.0)
    p = rng.normal(size=(n_keys, dim)) * rng.uniform(0.1, 10.0)
    np.testing.assert_allclose(interp.hermite(kt, p, kt), p, atol=1e-12 * (1 + np.abs(p).max()))
    if n_keys > 2:
        acc = np.max(np.abs(interp.hermite(kt, p, np.linspace(kt[0], kt[-1], 4001), nu=2)))
        eps = 1e-9
        jump = interp.hermite(kt, p, kt[1:-1], nu=1) - interp.hermite(kt, p, kt[1:-1] - eps, nu=1)
        assert np.max(np.abs(jump)) < 2 * acc * eps + 1e-8 * (1 + np.abs(p).max())


# ---------------------------------------------------------------------------
# squad
# ---------------------------------------------------------------------------


def test_squad_passes_through_every_key_and_signs(rng):
    kt = ragged_times(rng, 15, 0.05, 2.0)
    keys = walk(rng, 15, 6, 0.4)
    out = interp.squad(kt, keys, kt)
    assert max_angle(out, keys) < 1e-12
    # documented sign: the keys made hemisphere-continuous (quat.make_continuous) along time
    np.testing.assert_allclose(out, quat.make_continuous(keys, axis=0), atol=1e-14)
    dense = interp.squad(kt, keys, np.linspace(kt[0], kt[-1], 3000))
    assert np.allclose(np.linalg.norm(dense, axis=-1), 1.0, atol=1e-14)
    assert np.min(np.sum(dense[1:] * dense[:-1], axis=-1)) > 0.9  # continuous sign along time


def _nonuniform_c1_data(rng, extreme=False):
    if extreme:  # ratios up to 100:1 and big steps: the tangent limiter is active at some keys
        kt = np.concatenate(([0.0], np.cumsum(np.tile([0.02, 2.0, 0.05, 1.5, 0.3], 3))))
        return kt, walk(rng, kt.size, 3, 0.8)
    # interval ratios up to ~10:1 next to each other, moderate angular speeds
    kt = np.concatenate(([0.0], np.cumsum(np.tile([0.15, 1.2, 0.4, 0.1, 0.9], 3))))
    return kt, walk(rng, kt.size, 3, 0.35)


def max_angular_acceleration(curve, key_times, n=20001):
    """max |dω/dt| (body frame) from dense second differences, an independent scale for the O(h) bound."""
    t = np.linspace(key_times[0], key_times[-1], n)
    q = curve(t)
    dt = t[1] - t[0]
    w = quat.to_rotvec(quat.mul(quat.conj(q[:-1]), q[1:])) / dt
    return float(np.max(np.linalg.norm(np.diff(w, axis=0), axis=-1)) / dt)


@pytest.mark.parametrize("extreme", [False, True])
def test_squad_angular_velocity_continuous_on_nonuniform_keys(rng, extreme):
    kt, keys = _nonuniform_c1_data(rng, extreme)
    curve = lambda t: interp.squad(kt, keys, t)  # noqa: E731
    if extreme:  # make sure the limiter really acts here: some inner point sits at its π/4 bound
        s_out, s_in = interp.squad_inner_points(kt, keys)
        assert np.isclose(max_angle(s_out, quat.make_continuous(keys, axis=0)), np.pi / 2)
    acc = max_angular_acceleration(curve, kt)
    e1, e2, e3 = (body_rate_jump(curve, kt, h) for h in (1e-3, 1e-4, 1e-5))
    # C¹: the one-sided rates differ by ~ (α⁺+α⁻)/2 · h <= max|α| h (1.5 for the dense estimate of α);
    # and the mismatch shrinks ~10× per decade of h (0.2 leaves room for curvature terms)
    assert e2 < 1.5 * acc * 1e-4 and e3 < 1.5 * acc * 1e-5, (e2, e3, acc)
    assert e2 < 0.2 * e1 and e3 < 0.2 * e2, (e1, e2, e3)


def test_uniform_shoemake_fails_the_same_check(rng):
    """The check above can fail: the uncorrected (uniform) Shoemake inner points jump on these keys."""
    kt, keys = _nonuniform_c1_data(rng)
    q = quat.make_continuous(keys, axis=0)
    s = shoemake_uniform_inner(q)
    curve = lambda t: ref_squad(kt, q, s, s, t)  # noqa: E731
    e1, e2, e3 = (body_rate_jump(curve, kt, h) for h in (1e-3, 1e-4, 1e-5))
    assert e3 > 0.5 * e2 > 0.5, (e1, e2, e3)  # an O(1) jump (rad/s) that does not shrink with h
    # far outside the C¹ bound that the corrected squad meets on the same keys
    acc = max_angular_acceleration(lambda t: interp.squad(kt, keys, t), kt)
    assert e3 > 100 * 1.5 * acc * 1e-5, (e3, acc)
    # ...while on evenly spaced keys the same uniform formula passes (so the check itself is fair)
    ku = np.arange(kt.size) * 0.5
    curve_u = lambda t: ref_squad(ku, q, s, s, t)  # noqa: E731
    assert body_rate_jump(curve_u, ku, 1e-5) < 0.2 * body_rate_jump(curve_u, ku, 1e-4) < 1e-2


def test_squad_evaluator_matches_slow_reference(rng):
    kt = ragged_times(rng, 12, 0.1, 2.0)
    keys = walk(rng, 12, 5, 0.5)
    s_out, s_in = interp.squad_inner_points(kt, keys)
    t = np.concatenate((rng.uniform(kt[0], kt[-1], 500), kt))
    ref = ref_squad(kt, quat.make_continuous(keys, axis=0), s_out, s_in, t)
    assert max_angle(interp.squad(kt, keys, t), ref) < 1e-12


def test_inner_point_end_conditions(rng):
    kt = ragged_times(rng, 6)
    keys = quat.make_continuous(walk(rng, 6, 2, 0.3), axis=0)
    s_out, s_in = interp.squad_inner_points(kt, keys)
    assert max_angle(s_out[0], keys[0]) < 1e-15 and max_angle(s_in[-1], keys[-1]) < 1e-15
    # two keys: squad is slerp
    t = np.linspace(kt[0], kt[1], 50)
    assert max_angle(interp.squad(kt[:2], keys[:2], t), interp.slerp_track(kt[:2], keys[:2], t)) < 1e-13


def test_squad_equals_numpy_quaternion_on_uniform_keys(rng):
    quaternion = pytest.importorskip("quaternion")
    keys = quat.make_continuous(walk(rng, 20, 4, 0.4), axis=0)
    kt = 0.25 + 0.5 * np.arange(20)
    t = np.linspace(kt[0], kt[-1], 1500)
    ref = quaternion.as_float_array(quaternion.squad(quaternion.as_quat_array(keys), kt, t))
    # equal intervals: both are Shoemake's uniform squad
    assert max_angle(interp.squad(kt, keys, t), ref) < 1e-12


def test_squad_vs_numpy_quaternion_on_nonuniform_keys(rng):
    """numpy-quaternion's squad corrects for non-uniform times with the tangent (L₋/Δ₋ + L₊/Δ₊)/2.

    Ours uses the three-point rule [Δ₊ L₋/Δ₋ + Δ₋ L₊/Δ₊]/(Δ₋+Δ₊) (REFERENCE §6, exact
    for angles quadratic in time), so the curves differ between keys; both pass
    through the keys. With numpy-quaternion's rule plugged into our machinery
    (private _squad_rule) the two implementations must agree everywhere.
    """
    quaternion = pytest.importorskip("quaternion")
    kt = ragged_times(rng, 20, 0.1, 1.5)
    keys = quat.make_continuous(walk(rng, 20, 4, 0.4), axis=0)
    r_in = quaternion.as_quat_array(keys)
    t = np.linspace(kt[0], kt[-1], 1500)
    ref = quaternion.as_float_array(quaternion.squad(r_in, kt, t))
    at_keys = quaternion.as_float_array(quaternion.squad(r_in, kt, kt))
    assert max_angle(interp.squad(kt, keys, kt), at_keys) < 1e-12
    assert max_angle(interp._squad_rule(kt, keys, t, "mean"), ref) < 1e-12
    assert max_angle(interp.squad(kt, keys, t), ref) > 1e-4  # the rules really differ here


def test_squad_constant_speed_great_circle_is_slerp(rng):
    kt = ragged_times(rng, 9, 0.05, 2.0)
    q0 = unit(rng)
    axis = rng.normal(size=3)
    omega = 1.3  # rad/s
    keys = quat.mul(q0, quat.from_axis_angle(axis, omega * kt))
    t = rng.uniform(kt[0], kt[-1], 400)
    exact = quat.mul(q0, quat.from_axis_angle(axis, omega * t))
    assert max_angle(interp.squad(kt, keys, t), exact) < 1e-12
    assert max_angle(interp.squad(kt, keys, t), interp.slerp_track(kt, keys, t)) < 1e-12


def test_squad_about_one_axis_is_cubic_hermite_of_the_angle(rng):
    """About a fixed axis squad is a cubic Hermite curve in the angle.

    Its tangents are the three-point rule of REFERENCE §6 at interior keys and
    the end secants at the ends (s_out[0] = q_0, s_in[K-1] = q_{K-1}); scipy's
    CubicHermiteSpline is the oracle.
    """
    kt = ragged_times(rng, 10, 0.3, 1.2)
    angle = np.cumsum(rng.uniform(-1.0, 1.0, 10))  # steps below π: the shortest arcs are the steps
    axis = rng.normal(size=3)
    q0 = unit(rng)
    keys = quat.mul(q0, quat.from_axis_angle(axis, angle))
    # precondition: the tangent limiter is inactive (every inner point well within π/4, i.e. a turn < π/2)
    for s in interp.squad_inner_points(kt, keys):
        assert max_angle(s, keys) < 0.9 * np.pi / 2
    dm, dp = kt[1:-1] - kt[:-2], kt[2:] - kt[1:-1]
    sec = np.diff(angle) / np.diff(kt)
    slope = np.concatenate(([sec[0]], (dp * sec[:-1] + dm * sec[1:]) / (dm + dp), [sec[-1]]))
    t = np.linspace(kt[0], kt[-1], 2000)
    ref = quat.mul(q0, quat.from_axis_angle(axis, CubicHermiteSpline(kt, angle, slope)(t)))
    assert max_angle(interp.squad(kt, keys, t), ref) < 1e-12
    # hence exact on the interior segments for an angle quadratic in time
    a, b, c = rng.normal(size=3) * [1.0, 0.3, 0.05]  # |θ'| <= ~1 rad/s: key steps well below π
    quad = quat.mul(q0, quat.from_axis_angle(axis, a + b * kt + c * kt**2))
    for s in interp.squad_inner_points(kt, quad):
        assert max_angle(s, quad) < 0.9 * np.pi / 2
    inner = t[(t >= kt[1]) & (t <= kt[-2])]
    exact = quat.mul(q0, quat.from_axis_angle(axis, a + b * inner + c * inner**2))
    assert max_angle(interp.squad(kt, quad, inner), exact) < 1e-12


def test_squad_batch_equals_per_joint_loop(rng):
    kt = ragged_times(rng, 11)
    keys = walk(rng, 11, 6, 0.5)
    t = rng.uniform(kt[0], kt[-1], 333)
    batch = interp.squad(kt, keys, t)
    for j in range(6):
        np.testing.assert_allclose(batch[:, j], interp.squad(kt, keys[:, j], t), atol=1e-15)
    nested = interp.squad(kt, keys.reshape(11, 2, 3, 4), t)
    assert nested.shape == (333, 2, 3, 4)
    np.testing.assert_allclose(nested.reshape(333, 6, 4), batch, atol=1e-15)
    one = interp.squad(kt, keys, t[5])  # a scalar time drops the time axis
    assert one.shape == (6, 4)
    np.testing.assert_allclose(one, batch[5], atol=1e-15)


def test_squad_many_frames_crosses_evaluation_blocks(rng):
    kt = ragged_times(rng, 40)
    keys = walk(rng, 40, 7, 0.4)
    t = np.linspace(kt[0], kt[-1], 9000)  # 63,000 samples: several evaluation blocks, ragged last block
    s_out, s_in = interp.squad_inner_points(kt, keys)
    ref = ref_squad(kt, quat.make_continuous(keys, axis=0), s_out, s_in, t)
    assert max_angle(interp.squad(kt, keys, t), ref) < 1e-12
    ref_sl = ref_squad(kt, *(3 * [quat.make_continuous(keys, axis=0)]), t)
    assert max_angle(interp.slerp_track(kt, keys, t), ref_sl) < 1e-12


def test_half_turns_back_and_forth_stay_on_their_axis():
    """Keys 180° apart going back and forth: squad's inner quadrangle spans a full turn (|M| = π).

    Identity and a half turn about n have dot product exactly 0, so no rounding
    decides the path: it goes 0 → π → 0 → π about n. The interior tangents vanish
    (the limiter forces them to 0 for any timing), the ends use the secants, and
    squad must be that cubic in the angle about n -- not wander off the axis.
    """
    n = np.array([1.0, 2.0, -2.0]) / 3.0
    keys = np.array([[1.0, 0, 0, 0], [0.0, *n], [1.0, 0, 0, 0], [0.0, *n]])
    kt = np.array([0.0, 2.465732, 2.59960766, 2.89731918])  # a short segment between long ones
    d = np.diff(kt)
    angle = CubicHermiteSpline(kt, [0.0, np.pi, 0.0, np.pi], [np.pi / d[0], 0.0, 0.0, np.pi / d[2]])
    t = np.linspace(kt[0], kt[-1], 3001)
    assert max_angle(interp.squad(kt, keys, t), quat.from_axis_angle(n, angle(t))) < 1e-12


@pytest.mark.parametrize("method", ["squad", "slerp"])
def test_ragged_tracks_equal_per_track_calls(rng, method):
    single = interp.squad if method == "squad" else interp.slerp_track
    tracks = []
    for j in range(5):
        n_keys = int(rng.integers(2, 12))
        kt = ragged_times(rng, n_keys, 0.05, 1.5, t0=rng.uniform(-1.0, 1.0))
        tracks.append((kt, walk(rng, n_keys, 1, 0.5)[:, 0]))
    # queries hitting every key time of every track exactly, plus random times, outside some ranges
    lo = min(kt[0] for kt, _ in tracks) - 0.5
    hi = max(kt[-1] for kt, _ in tracks) + 0.5
    all_keys = np.concatenate([kt for kt, _ in tracks])
    near = np.concatenate((np.nextafter(all_keys, -np.inf), np.nextafter(all_keys, np.inf)))  # one ulp off
    t = np.concatenate((all_keys, near, rng.uniform(lo, hi, 300)))
    out = interp.sample_rotation_tracks(tracks, t, method=method, clamp=True)
    assert out.shape == (t.size, 5, 4)
    for j, (kt, kr) in enumerate(tracks):
        # The same kernel on the same segment values: bitwise equal. That pins the segment choice
        # even one ulp from a key, where the offset search of the ragged path could be off by one.
        np.testing.assert_array_equal(out[:, j], single(kt, kr, t, clamp=True))
    # without clamp: times inside every range
    lo_in = max(kt[0] for kt, _ in tracks)
    hi_in = min(kt[-1] for kt, _ in tracks)
    if lo_in < hi_in:
        t_in = np.linspace(lo_in, hi_in, 50)
        out = interp.sample_rotation_tracks(tracks, t_in, method=method)
        for j, (kt, kr) in enumerate(tracks):
            np.testing.assert_allclose(out[:, j], single(kt, kr, t_in), atol=1e-14)


def test_clamp_holds_end_keys(rng):
    kt = ragged_times(rng, 5)
    keys = walk(rng, 5, 2, 0.4)
    out = interp.squad(kt, keys, [kt[0] - 3.0, kt[-1] + 1.0], clamp=True)
    cont = quat.make_continuous(keys, axis=0)
    np.testing.assert_allclose(out, cont[[0, -1]], atol=1e-14)
    np.testing.assert_allclose(interp.slerp_track(kt, keys, [kt[-1] + 1.0], clamp=True)[0], cont[-1], atol=1e-14)


# ---------------------------------------------------------------------------
# degenerate keys (hypothesis): no NaN, unit, through the keys, continuous
# ---------------------------------------------------------------------------

PATTERNS = ["identical", "near", "flip", "half_turn_pair", "half_turns", "repeated_flips", "mixed", "random"]


def degenerate_keys(rng, pattern, n_keys):
    base = unit(rng)
    axis = rng.normal(size=(n_keys, 3))
    half = quat.from_axis_angle(axis, np.pi)  # 180° about random axes
    if pattern == "identical":
        keys = np.tile(base, (n_keys, 1))
    elif pattern == "near":  # 1e-9 apart
        keys = quat.mul(base, quat.from_axis_angle(axis, 1e-9))
    elif pattern == "flip":  # q, −q, q, ...
        keys = base * np.where(np.arange(n_keys) % 2, -1.0, 1.0)[:, None]
    elif pattern == "half_turn_pair":  # q, q·180°(n), q, ...: keys 180° apart
        keys = np.where((np.arange(n_keys) % 2)[:, None] == 1, quat.mul(base, half[0]), base)
    elif pattern == "half_turns":  # each key 180° from the previous about a new axis
        keys = np.empty((n_keys, 4))
        keys[0] = base
        for k in range(1, n_keys):
            keys[k] = quat.mul(keys[k - 1], half[k])
    elif pattern == "repeated_flips":  # random signs plus tiny noise
        keys = quat.mul(base, quat.from_axis_angle(axis, 1e-7 * rng.random(n_keys)))
        keys *= np.where(rng.random((n_keys, 1)) < 0.5, -1.0, 1.0)
    elif pattern == "random":  # unrelated keys: big steps, arbitrary signs
        keys = unit(rng, n_keys)
    else:
        choice = rng.integers(0, 4, n_keys)
        keys = np.stack((base, -base, quat.mul(base, half[0]), quat.mul(base, quat.from_axis_angle(axis[0], 1e-9))))[choice]
    return keys


@settings(max_examples=120, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(seed=st.integers(0, 2**32 - 1), pattern=st.sampled_from(PATTERNS), n_keys=st.integers(2, 6))
def test_degenerate_keys_finite_unit_continuous(seed, pattern, n_keys):
    rng = np.random.default_rng(seed)
    keys = degenerate_keys(rng, pattern, n_keys)
    kt = ragged_times(rng, n_keys, 0.05, 3.0)  # interval ratios up to 60
    n_per = 500
    u = np.linspace(0.0, 1.0, n_per, endpoint=False)
    t = np.append((kt[:-1, None] + u * np.diff(kt)[:, None]).ravel(), kt[-1])
    for fn in (interp.squad, interp.slerp_track):
        out = fn(kt, keys, t)
        assert np.all(np.isfinite(out))
        assert np.allclose(np.linalg.norm(out, axis=-1), 1.0, atol=1e-12)
        assert max_angle(out[::n_per], keys) < 1e-9  # through the keys
        # continuity: squad turns by at most ~20 rad per unit of the segment parameter u
        # (|L| ≤ π/2, inner points within π/4; the bound is generous), i.e. 20/500 rad per sample
        step = quat.angle_between(out[1:], out[:-1])
        assert np.max(step) < 25.0 / n_per, (pattern, float(np.max(step)))
        if pattern == "identical":
            assert max_angle(out, keys[:1]) < 1e-15
        elif pattern == "near":  # no blow-up: at most the overshoot a cubic allows, ~ interval ratio × spread
            ratio = np.max(np.diff(kt)) / np.min(np.diff(kt))
            assert max_angle(out, keys[:1]) < 2e-9 * (1 + 2 * ratio)


@settings(max_examples=120, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(seed=st.integers(0, 2**32 - 1), pattern=st.sampled_from(PATTERNS + ["wide"]), n_keys=st.integers(2, 9))
def test_compiled_squad_table_equals_the_numpy_one(seed, pattern, n_keys):
    # the sampler's per-segment table comes from one compiled pass per joint; the numpy
    # formulas (kept for the other tangent rules) are its definition, limiter and the
    # half-turn fallback axis included
    rng = np.random.default_rng(seed)
    if pattern == "wide":  # big steps on ragged times: the tangent limiter acts
        keys = quat.from_rotvec(rng.normal(size=(n_keys, 3, 3)) * 1.5)
    else:
        keys = np.stack([degenerate_keys(rng, pattern, n_keys) for _ in range(3)], 1)
    kt = ragged_times(rng, n_keys, 0.05, 3.0)
    c = interp._normalised(keys, (3,), "keys")
    got = kinterp.squad_table(kt, c, interp._INNER_LIMIT)
    want = interp._squad_table_np(kt, c)
    assert got.shape == want.shape == (18, n_keys - 1, 3)
    # rows: θ/2 of the two geodesics, their bases, base·(0, n). The axis n = v/|v| of a quotient
    # near −1 (θ near π, |v| = sin θ) turns the rounding of v (a few ulp: np.tan and libm's tan
    # differ by one on 0.5 % of arguments) into ~ε/sin θ of n, as any two correct implementations
    # would (a quotient 1.1e-9 from −1 gave 4.3e-8); elsewhere the two agree to 1e-12
    tol = np.full(want.shape, 1e-12)
    for k in range(2):
        tol[10 + 4 * k : 14 + 4 * k] += 4.0 * np.finfo(float).eps / np.maximum(np.abs(np.sin(2.0 * want[k])), 1e-300)
    assert np.all(np.abs(got - want) <= tol), float(np.max(np.abs(got - want) - tol))


@settings(max_examples=80, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), kind=st.sampled_from(["same", "minus", "near", "half_turn", "minus_half_turn"]))
def test_slerp_degenerate_pairs(seed, kind):
    rng = np.random.default_rng(seed)
    q0 = unit(rng)
    axis = rng.normal(size=3)
    q1 = {
        "same": q0,
        "minus": -q0,
        "near": quat.mul(q0, quat.from_axis_angle(axis, 1e-9)),
        "half_turn": quat.mul(q0, quat.from_axis_angle(axis, np.pi)),
        "minus_half_turn": -quat.mul(q0, quat.from_axis_angle(axis, np.pi)),
    }[kind]
    u = np.linspace(0.0, 1.0, 1001)
    out = interp.slerp(q0, q1, u)
    assert np.all(np.isfinite(out))
    assert np.allclose(np.linalg.norm(out, axis=-1), 1.0, atol=1e-14)
    assert max_angle(out[0], q0) < 1e-15 and max_angle(out[-1], q1) < 1e-9
    assert np.max(quat.angle_between(out[1:], out[:-1])) < 1.01 * np.pi / 1000 + 1e-12  # ≤ π over [0, 1]


# ---------------------------------------------------------------------------
# validation errors
# ---------------------------------------------------------------------------


def _keys(n=4):
    return quat.from_axis_angle([0.0, 0.0, 1.0], np.linspace(0.0, 1.0, n))


@pytest.mark.parametrize("fn", [interp.squad, interp.slerp_track])
def test_rotation_errors(fn):
    kt = np.array([0.0, 1.0, 2.0, 3.0])
    keys = _keys()
    with pytest.raises(ValueError, match=r"key_times must be strictly increasing; key_times\[2\] = 1\.0 is not greater than key_times\[1\] = 1\.0"):
        fn([0.0, 1.0, 1.0, 3.0], keys, [0.5])
    with pytest.raises(ValueError, match=r"key_times must be strictly increasing; key_times\[3\] = 2\.5"):
        fn([0.0, 1.0, 3.0, 2.5], keys, [0.5])
    with pytest.raises(ValueError, match=r"key_times must be finite; key_times\[1\] is nan"):
        fn([0.0, np.nan, 2.0, 3.0], keys, [0.5])
    with pytest.raises(ValueError, match=r"key_times must be 1-D, got shape \(2, 2\)"):
        fn(kt.reshape(2, 2), keys, [0.5])
    with pytest.raises(ValueError, match=r"key_times must contain at least 2 keys, got 1"):
        fn([0.0], keys[:1], [0.0])
    bad = keys.copy()
    bad[2, 1] = np.nan
    with pytest.raises(ValueError, match=r"key_rots must be finite; key_rots\[2, 1\] is nan"):
        fn(kt, bad, [0.5])
    with pytest.raises(ValueError, match=r"key_rots must have shape \(K, \.\.\., 4\) with K = 4 keys matching key_times, got shape \(3, 4\)"):
        fn(kt, keys[:3], [0.5])
    with pytest.raises(ValueError, match=r"key_rots must have shape \(K, \.\.\., 4\) .* got shape \(4, 3\)"):
        fn(kt, keys[:, :3], [0.5])
    with pytest.raises(ValueError, match=r"key_rots: zero quaternion at index \[1\]"):
        fn(kt, np.where(np.arange(4)[:, None] == 1, 0.0, keys), [0.5])
    with pytest.raises(ValueError, match=r"t\[1\] = 3\.5 lies outside the key range \[0\.0, 3\.0\]; pass clamp=True"):
        fn(kt, keys, [0.5, 3.5, -1.0])
    with pytest.raises(ValueError, match=r"t\[0\] = -0\.1 lies outside"):
        fn(kt, keys, [-0.1])
    with pytest.raises(ValueError, match=r"t must be finite; t\[1\] is nan"):
        fn(kt, keys, [0.5, np.nan])
    with pytest.raises(ValueError, match=r"t must be a scalar or a 1-D array of times, got shape \(1, 2\)"):
        fn(kt, keys, [[0.5, 1.0]])
    assert fn(kt, keys, [3.5, -1.0], clamp=True).shape == (2, 4)


def test_hermite_errors():
    kt = [0.0, 1.0, 2.0]
    p = np.zeros((3, 2))
    with pytest.raises(ValueError, match=r"key_times must be strictly increasing; key_times\[1\]"):
        interp.hermite([0.0, 0.0, 2.0], p, [0.5])
    with pytest.raises(ValueError, match=r"key_points must be finite; key_points\[1, 0\] is inf"):
        interp.hermite(kt, np.where(np.array([[0, 0], [1, 0], [0, 0]]) == 1, np.inf, p), [0.5])
    with pytest.raises(ValueError, match=r"key_points must have shape \(K, \.\.\.\) with K = 3 keys"):
        interp.hermite(kt, p[:2], [0.5])
    with pytest.raises(ValueError, match=r"t\[0\] = 2\.5 lies outside the key range \[0\.0, 2\.0\]"):
        interp.hermite(kt, p, [2.5])
    np.testing.assert_allclose(interp.hermite(kt, p + 1.0, [2.5], clamp=True), [[1.0, 1.0]])
    with pytest.raises(ValueError, match=r"nu must be 0, 1 or 2, got 3"):
        interp.hermite(kt, p, [0.5], nu=3)
    with pytest.raises(ValueError, match=r"tangents must have the key_points shape \(3, 2\), got shape \(3, 3\)"):
        interp.hermite(kt, p, [0.5], tangents=np.zeros((3, 3)))
    with pytest.raises(ValueError, match=r"m_in must have the key_points shape"):
        interp.hermite(kt, p, [0.5], tangents=(np.zeros((3, 2)), np.zeros((2, 2))))
    with pytest.raises(ValueError, match=r"tangents must be one \(K, \.\.\., D\) array or a \(m_out, m_in\) pair"):
        interp.hermite(kt, p, [0.5], tangents=(np.zeros((3, 2)),) * 3)
    with pytest.raises(ValueError, match=r"method must be one of .*got 'cubic'"):
        interp.hermite_tangents(kt, p, method="cubic")
    with pytest.raises(ValueError, match=r"start_velocity must broadcast to the key point shape \(2,\)"):
        interp.hermite_tangents(kt, p, start_velocity=np.zeros(3))
    with pytest.raises(ValueError, match=r"tension must be finite"):
        interp.hermite_tangents(kt, p, method="kochanek-bartels", tension=np.nan)


def test_slerp_and_ragged_errors():
    with pytest.raises(ValueError, match=r"q0 must have shape \(\.\.\., 4\)"):
        interp.slerp(np.zeros(3), _keys(1)[0], 0.5)
    with pytest.raises(ValueError, match=r"q1: zero quaternion"):
        interp.slerp(_keys(1)[0], np.zeros(4), 0.5)
    with pytest.raises(ValueError, match=r"u must be finite"):
        interp.slerp(_keys(1)[0], _keys(1)[0], np.nan)
    good = ([0.0, 1.0], _keys(2))
    with pytest.raises(ValueError, match=r"method must be 'squad' or 'slerp', got 'linear'"):
        interp.sample_rotation_tracks([good], [0.5], method="linear")
    with pytest.raises(ValueError, match=r"tracks\[1\] must be a \(key_times, key_rots\) pair"):
        interp.sample_rotation_tracks([good, 3], [0.5])
    with pytest.raises(ValueError, match=r"tracks\[1\] key_times must be strictly increasing; tracks\[1\] key_times\[1\]"):
        interp.sample_rotation_tracks([good, ([0.0, 0.0], _keys(2))], [0.5])
    with pytest.raises(ValueError, match=r"tracks\[0\] key_rots must have shape \(K, 4\), got shape \(2, 1, 4\)"):
        interp.sample_rotation_tracks([([0.0, 1.0], _keys(2)[:, None])], [0.5])
    with pytest.raises(ValueError, match=r"t\[0\] = 1\.5 lies outside the key range of tracks\[1\] \[0\.0, 1\.0\]"):
        interp.sample_rotation_tracks([([0.0, 2.0], _keys(2)), good], [1.5])
    with pytest.raises(ValueError, match=r"tracks must contain at least one"):
        interp.sample_rotation_tracks([], [0.5])


def test_squad_tracks_that_hold_one_rotation_alongside_moving_ones():
    """Held tracks come back as their (normalised) key on every frame; the moving ones as squad gives them alone."""
    rng = np.random.default_rng(12)
    kt = np.cumsum(rng.uniform(0.1, 0.5, 7))
    moving = quat.normalize(rng.normal(size=(7, 2, 4)))
    held = np.broadcast_to(quat.normalize(rng.normal(size=4)), (7, 4))
    keys = np.stack((moving[:, 0], held, moving[:, 1]), axis=1)
    t = np.linspace(kt[0], kt[-1], 50)
    out = interp.squad(kt, keys, t)
    np.testing.assert_array_equal(out[:, 1], np.broadcast_to(out[0, 1], (50, 4)))  # exactly held
    np.testing.assert_allclose(out[0, 1], held[0], rtol=0, atol=1e-15)
    np.testing.assert_allclose(out[:, [0, 2]], interp.squad(kt, moving, t), rtol=0, atol=1e-15)
