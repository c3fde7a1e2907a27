"""Balance and gait measures against independent oracles and defining conditions.

Geometry against scipy's ConvexHull and hand-computed distances; the ZMP against closed-form
trajectories (a point mass on a sinusoid, the LIPM's cosh solution, mirror symmetry, statics);
contacts on feet planted, sliding, hovering and sinking by known amounts; gait figures on a
synthetic walk whose cadence, step length and width, stance, double support, clearance and
CoM excursions are fixed by construction, and on prescribed joint-angle sinusoids; and the CMU
walk against the figures SOURCES.md measured with an independent script.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
from scipy.spatial import ConvexHull

from humanoid import balance as B
from humanoid import quat
from humanoid.balance import (
    Check,
    ContactSchedule,
    Figure,
    Ground,
    Patch,
    Report,
    capture_point,
    capture_points,
    balance_checks,
    contact_checks,
    detect_contacts,
    evaluate,
    gait_figures,
    polygon_signed_distance,
    support_polygon,
    support_polygons,
    zmp_cart_table,
    zmp_multibody,
)
from humanoid.motion import Clip
from humanoid.skeleton import Site, Skeleton

G = 9.81
X = np.array([1.0, 0.0, 0.0])
Z = np.array([0.0, 0.0, 1.0])
CMU = Path("/work/shared/mocap/cmu_07_01.bvh")


# ---------------------------------------------------------------------------- helpers


def _rx(angle):
    return quat.from_axis_angle(X, angle)


def _point_mass_clip(times, path, mass=2.0) -> Clip:
    skel = Skeleton(["m"], np.array([-1]), [[0.0, 0.0, 0.0]], mass=[mass], name="point")
    T = len(times)
    return Clip(skel, times, path, np.broadcast_to(quat.IDENTITY, (T, 1, 4)), 100.0)


# A small biped: pelvis root, trunk to the neck, legs with ankle and ball joints; soles at y = 0.
HIP_X, THIGH, SHANK, ANKLE_H, PELVIS_DROP = 0.06, 0.40, 0.40, 0.06, 0.05
PELVIS_Y = PELVIS_DROP + THIGH + SHANK + ANKLE_H  # 0.91 at rest


def _biped(root_mass=50.0, root_com=(0.0, 0.05, 0.0), leg_mass=0.0, extra=()) -> Skeleton:
    rows = [
        dict(name="humanoid_root", parent=None, translation=[0, PELVIS_Y, 0], mass=root_mass, com=list(root_com)),
        dict(name="vl5", parent="humanoid_root", translation=[0, 0.15, 0]),
        dict(name="vt1", parent="vl5", translation=[0, 0.35, 0]),
    ]
    sites = []
    for s, sign in (("l", 1.0), ("r", -1.0)):
        rows += [
            dict(name=f"{s}_hip", parent="humanoid_root", translation=[sign * HIP_X, -PELVIS_DROP, 0], mass=leg_mass),
            dict(name=f"{s}_knee", parent=f"{s}_hip", translation=[0, -THIGH, 0], mass=leg_mass),
            dict(name=f"{s}_talocrural", parent=f"{s}_knee", translation=[0, -SHANK, 0]),
            dict(name=f"{s}_metatarsophalangeal", parent=f"{s}_talocrural", translation=[0, -0.04, 0.14]),
        ]
        sites += [
            (f"{s}_heel", f"{s}_talocrural", [0, -ANKLE_H, -0.05], "sole"),
            (f"{s}_ball_medial", f"{s}_metatarsophalangeal", [-sign * 0.03, -0.02, 0], "sole"),
            (f"{s}_ball_lateral", f"{s}_metatarsophalangeal", [sign * 0.03, -0.02, 0], "sole"),
            (f"{s}_toe_tip", f"{s}_metatarsophalangeal", [0, -0.02, 0.06], "sole"),
        ]
    rows += list(extra)
    return Skeleton.from_parent_names(rows, sites=sites, name="biped")


SOLES = tuple(f"{s}_{p}" for s in "lr" for p in ("heel", "ball_medial", "ball_lateral", "toe_tip"))


def _standing(skel, frames=20, fps=30.0, root=None, local=None) -> Clip:
    root = np.broadcast_to(skel.rest_translation[0], (frames, 3)) if root is None else root
    local = np.broadcast_to(quat.IDENTITY, (frames, skel.num_joints, 4)) if local is None else local
    return Clip(skel, np.arange(frames) / fps, root, local, fps)


def _all_contact(frames) -> ContactSchedule:
    return ContactSchedule(SOLES, np.ones((frames, len(SOLES)), bool))


# ---------------------------------------------------------------------------- the synthetic walk

FPS, CYCLE, STANCE, STEP = 100, 100, 60, 0.5  # frames per s, per cycle, of stance; step length (m)
SPEED = 2 * STEP / (CYCLE / FPS)  # 1 m/s
CLEAR, BOB, SWAY = 0.04, 0.02, 0.02  # swing height of the sole, CoM bob and sway amplitudes (m)
Y0 = 0.84  # mean pelvis height


def _walk(cycles=3):
    """Two-link IK walk: feet planted exactly in stance, flat, min-jerk swing; pelvis bobs and sways.

    Left heel strikes at frames 0, 100, 200, 300 (heel at z = 0.25 + k m), right at 50, 150, 250
    (z = 0.75 + k m); stance 60 frames (0.6 s) of a 1 s cycle; the sole rises CLEAR·16τ²(1−τ)²
    in swing. Only the pelvis has mass, so the CoM is the pelvis plus a fixed offset.
    """
    skel = _biped(root_mass=60.0, root_com=(0.0, 0.05, 0.0))
    n = np.arange(cycles * CYCLE + 1)
    t = n / FPS
    root = np.stack((SWAY * np.sin(2 * np.pi * t), Y0 - BOB * np.cos(4 * np.pi * t), SPEED * t), axis=-1)
    local = np.tile(quat.IDENTITY, (n.size, skel.num_joints, 1))
    knee_flex, hip_pitch, hip_roll, shank_tilt = {}, {}, {}, {}
    contact = {}
    for s, sign, n0, z0 in (("l", 1.0, 0, STEP / 2), ("r", -1.0, CYCLE // 2, 1.5 * STEP)):
        k, ph = np.divmod(n - n0, CYCLE)
        stance = ph <= STANCE
        tau = np.where(stance, 0.0, (ph - STANCE) / (CYCLE - STANCE))
        s_tau = 10 * tau**3 - 15 * tau**4 + 6 * tau**5
        heel_z = z0 + k * 2 * STEP + np.where(stance, 0.0, 2 * STEP * s_tau)
        lift = CLEAR * 16 * tau**2 * (1 - tau) ** 2
        ankle = np.stack((np.full(n.size, sign * HIP_X), ANKLE_H + lift, heel_z + 0.05), axis=-1)
        hip = root + np.array([sign * HIP_X, -PELVIS_DROP, 0.0])
        d = ankle - hip
        roll = np.arctan2(d[:, 0], -d[:, 1])  # tilt the leg plane onto the ankle (rotation about +Z)
        dy = -np.hypot(d[:, 0], d[:, 1])
        r = np.hypot(dy, d[:, 2])
        kappa = np.arccos(np.clip((r**2 - THIGH**2 - SHANK**2) / (2 * THIGH * SHANK), -1, 1))
        phi = np.arctan2(d[:, 2], -dy) + np.arctan2(SHANK * np.sin(kappa), THIGH + SHANK * np.cos(kappa))
        q_hip = quat.mul(quat.from_axis_angle(Z, roll), _rx(-phi))
        q_knee = _rx(kappa)
        local[:, skel.index(f"{s}_hip")] = q_hip
        local[:, skel.index(f"{s}_knee")] = q_knee
        local[:, skel.index(f"{s}_talocrural")] = quat.conj(quat.mul(q_hip, q_knee))  # foot flat
        knee_flex[s], hip_pitch[s], hip_roll[s], shank_tilt[s] = kappa, phi, roll, phi - kappa
        for p in ("heel", "ball_medial", "ball_lateral", "toe_tip"):
            contact[f"{s}_{p}"] = stance
    clip = Clip(skel, t, root, local, float(FPS))
    schedule = ContactSchedule.from_dict({name: contact[name] for name in SOLES})
    return skel, clip, schedule, dict(knee=knee_flex, phi=hip_pitch, roll=hip_roll, tilt=shank_tilt)


@pytest.fixture(scope="module")
def walk():
    return _walk()


# ---------------------------------------------------------------------------- geometry


def test_support_polygon_matches_scipy_convex_hull():
    rng = np.random.default_rng(0)
    for n in (3, 4, 7, 20, 100):
        pts = rng.normal(size=(n, 2))
        ours = support_polygon(pts)
        hull = ConvexHull(pts)
        assert {tuple(p) for p in ours} == {tuple(p) for p in pts[hull.vertices]}
        # counter-clockwise (positive shoelace area) and the same area as scipy's
        x, z = ours[:, 0], ours[:, 1]
        area = 0.5 * np.sum(x * np.roll(z, -1) - np.roll(x, -1) * z)
        assert area == pytest.approx(hull.volume, rel=1e-12)
        # starts at the smallest x
        assert ours[0, 0] == pts[:, 0].min()


def test_support_polygon_takes_positions_and_drops_collinear_and_duplicates():
    pos = np.array([[0, 5, 0], [1, 5, 0], [2, 0, 0], [2, 1, 2], [0, 3, 2], [0, 0, 1], [2, 0, 0]], float)
    poly = support_polygon(pos)  # (x, y, z): y ignored; (1, 0) and (0, 1) lie on edges
    np.testing.assert_array_equal(poly, [[0, 0], [2, 0], [2, 2], [0, 2]])


def test_support_polygon_degenerate_inputs_never_raise():
    assert support_polygon(np.zeros((0, 2))).shape == (0, 2)
    np.testing.assert_array_equal(support_polygon([[1.0, 2.0]]), [[1.0, 2.0]])
    np.testing.assert_array_equal(support_polygon([[1.0, 2.0], [1.0, 2.0], [1.0, 2.0]]), [[1.0, 2.0]])
    np.testing.assert_array_equal(support_polygon([[3.0, 3.0], [1.0, 1.0]]), [[1.0, 1.0], [3.0, 3.0]])
    line = [[0.0, 0.0], [1.0, 1.0], [3.0, 3.0], [2.0, 2.0], [1.0, 1.0]]  # scipy's Qhull raises here
    np.testing.assert_array_equal(support_polygon(line), [[0.0, 0.0], [3.0, 3.0]])
    with pytest.raises(ValueError, match=r"shape \(\.\.\., 2\)"):
        support_polygon([[1.0, 2.0, 3.0, 4.0]])


def test_signed_distance_unit_square_exact():
    sq = np.array([[0, 0], [1, 0], [1, 1], [0, 1]], float)
    p = np.array([[0.5, 0.5], [0.25, 0.5], [0.9, 0.2], [2.0, 0.5], [2.0, 2.0], [1.0, 0.5], [-0.5, -0.5]])
    want = [-0.5, -0.25, -0.1, 1.0, math.sqrt(2), 0.0, math.sqrt(0.5)]
    np.testing.assert_allclose(polygon_signed_distance(p, sq), want, atol=1e-15)
    # either orientation, and with a closing vertex
    np.testing.assert_allclose(polygon_signed_distance(p, sq[::-1]), want, atol=1e-15)
    np.testing.assert_allclose(polygon_signed_distance(p, np.vstack((sq, sq[:1]))), want, atol=1e-15)


def test_signed_distance_triangle_exact_and_vectorised():
    tri = [[0.0, 0.0], [4.0, 0.0], [0.0, 3.0]]  # hypotenuse 3x + 4z = 12
    p = np.array([[2.0, 1.0], [1.0, 1.0], [0.0, -2.0], [4.0, 3.0], [8.0, 0.0]])
    want = [-0.4, -1.0, 2.0, (24 - 12) / 5, 4.0]
    np.testing.assert_allclose(polygon_signed_distance(p, tri), want, atol=1e-15)
    grid = np.random.default_rng(1).uniform(-2, 6, size=(5, 7, 2))
    batch = polygon_signed_distance(grid, tri)
    assert batch.shape == (5, 7)
    loop = np.array([[float(polygon_signed_distance(q, tri)) for q in row] for row in grid])
    np.testing.assert_array_equal(batch, loop)


def test_signed_distance_point_and_segment_polygons():
    assert float(polygon_signed_distance([3.0, 4.0], [[0.0, 0.0]])) == 5.0
    seg = [[0.0, 0.0], [2.0, 0.0]]
    np.testing.assert_allclose(polygon_signed_distance([[1.0, 0.5], [3.0, 0.0], [1.0, 0.0]], seg), [0.5, 1.0, 0.0])
    with pytest.raises(ValueError, match="no vertices"):
        polygon_signed_distance([0.0, 0.0], np.zeros((0, 2)))


def test_per_frame_support_polygons_equal_the_single_polygon_functions():
    """Eight sole points moving at random, random contact sets: batch hull and distance = frame by frame."""
    rng = np.random.default_rng(2)
    K, T = 8, 200
    rows = [dict(name="root", parent=None, translation=[0, 0, 0], mass=1.0)]
    rows += [dict(name=f"j{k}", parent="root", translation=list(rng.uniform(-0.2, 0.2, 3) * [1, 0, 1])) for k in range(K)]
    sites = [(f"s{k}", f"j{k}", [0.1, 0.0, 0.0], "sole") for k in range(K)]
    skel = Skeleton.from_parent_names(rows, sites=sites)
    local = np.tile(quat.IDENTITY, (T, K + 1, 1))
    local[:, 1:] = quat.from_axis_angle([0.0, 1.0, 0.0], rng.uniform(0, 2 * np.pi, (T, K)))
    local[::7, 2] = local[::7, 1]  # some coincident points
    clip = Clip(skel, np.arange(T) / 30.0, np.zeros((T, 3)), local, 30.0)
    contact = rng.random((T, K)) < 0.5
    contact[::11] = False
    sched = ContactSchedule(tuple(f"s{k}" for k in range(K)), contact)
    polys = support_polygons(skel, clip, sched)
    pos = skel.site_positions(*clip.world(), [f"s{k}" for k in range(K)])
    q = rng.uniform(-0.4, 0.4, (T, 2))
    d = polys.signed_distance(q)
    for f in range(T):
        pts = pos[f, contact[f]]
        if not contact[f].any():
            assert polys.count[f] == 0 and np.isnan(d[f])
            continue
        want = support_polygon(pts)
        np.testing.assert_allclose(polys[f], want, atol=1e-12)
        assert d[f] == pytest.approx(float(polygon_signed_distance(q[f], want)), abs=1e-12)


# ---------------------------------------------------------------------------- ground


def test_ground_flat_and_patches():
    assert np.all(Ground().height(np.zeros((4, 3))) == 0.0)
    np.testing.assert_array_equal(Ground.flat(0.3).height([[1.0, 2.0], [5.0, 5.0]]), [0.3, 0.3])
    low = Patch([0.0, 0.0], [1.0, 1.0], 0.1)
    high = Patch([0.5, 0.0], [0.2, 0.2], 0.3)  # on top of the low one
    turned = Patch([5.0, 0.0], [1.0, 0.1], 0.5, yaw=np.pi / 2)  # long along world z after the turn
    g = Ground(patches=[low, high, turned], default=None)
    xz = np.array([[0.0, 0.0], [0.5, 0.1], [5.0, 0.9], [5.9, 0.0], [3.0, 0.0], [-3.0, 0.0]])
    # inside low; inside both (highest wins); inside turned; outside turned (its width is along x now),
    # nearest is turned; nearest is low
    np.testing.assert_array_equal(g.height(xz), [0.1, 0.3, 0.5, 0.5, 0.5, 0.1])
    g0 = Ground(patches=[low], default=0.0)
    np.testing.assert_array_equal(g0.height([[0.0, 0.0], [3.0, 0.0]]), [0.1, 0.0])
    assert g0.height(np.zeros((2, 3, 3))).shape == (2, 3)
    with pytest.raises(ValueError, match="default height"):
        Ground(default=None)
    with pytest.raises(ValueError, match="half_size"):
        Patch([0.0, 0.0], [0.0, 1.0], 0.0)


# ---------------------------------------------------------------------------- ZMP


def test_zmp_point_mass_sinusoid_constant_height():
    A, w, h = 0.1, 2 * np.pi, 0.9
    t = np.arange(401) / 200.0
    x = A * np.sin(w * t)
    clip = _point_mass_clip(t, np.stack((x, np.full_like(t, h), 0.3 * t), -1))
    p = zmp_multibody(clip.skeleton, clip, g=G)
    want = A * np.sin(w * t) * (1 + h * w**2 / G)
    dt = t[1] - t[0]
    bound = A * w**4 * dt**2 / 12 * h / G  # central differences: ẍ off by A ω⁴ dt² / 12 (3.0e-5 m here)
    np.testing.assert_allclose(p[1:-1, 0], want[1:-1], atol=1.05 * bound)
    np.testing.assert_allclose(p[[0, -1], 0], want[[0, -1]], atol=11 * bound)  # 4-point one-sided: 11/12 dt² x''''
    np.testing.assert_allclose(p[:, 1], 0.3 * t, atol=1e-9)  # uniform motion along z: no inertial term
    # the cart-table form with the exact acceleration gives the same point
    acc = np.stack((-A * w**2 * np.sin(w * t), 0 * t, 0 * t), -1)
    np.testing.assert_allclose(zmp_cart_table(clip.root_translation, acc, G, h)[1:-1], p[1:-1], atol=1.05 * bound)


def test_zmp_point_mass_with_vertical_motion_matches_the_formula():
    t = np.arange(601) / 300.0
    x, xdd = 0.2 * np.sin(3 * t), -1.8 * np.sin(3 * t)
    y, ydd = 0.9 + 0.05 * np.sin(5 * t), -1.25 * np.sin(5 * t)
    clip = _point_mass_clip(t, np.stack((x, y, 0 * t), -1))
    p = zmp_multibody(clip.skeleton, clip, g=G, ground_height=0.1)
    want = ((G + ydd) * x - (y - 0.1) * xdd) / (G + ydd)
    np.testing.assert_allclose(p[1:-1, 0], want[1:-1], atol=2e-5)
    np.testing.assert_allclose(p[:, 0], want, atol=2e-4)


def test_zmp_exact_for_quadratic_paths_on_non_uniform_times():
    rng = np.random.default_rng(4)
    t = np.cumsum(rng.uniform(0.005, 0.02, 120))
    a, d = 0.7, -0.4  # x = a t², y = 1 + d t²: constant accelerations 2a, 2d
    clip = _point_mass_clip(t, np.stack((a * t**2 - 0.1 * t, 1.0 + d * t**2, 0.2 + 0 * t), -1))
    p = zmp_multibody(clip.skeleton, clip, g=G)
    x, y = a * t**2 - 0.1 * t, 1.0 + d * t**2
    np.testing.assert_allclose(p[:, 0], ((G + 2 * d) * x - y * 2 * a) / (G + 2 * d), atol=1e-9)
    np.testing.assert_allclose(p[:, 1], 0.2, atol=1e-12)


def test_zmp_on_stairs_uses_the_support_height():
    """A foot on a 30 cm tread: h in the ZMP is measured from the tread, not from y = 0."""
    skel = _biped(root_mass=60.0, root_com=(0.0, 0.05, 0.0))
    t = np.arange(201) / 100.0
    root = np.stack((0.03 * np.sin(3 * t), np.full(t.size, PELVIS_Y + 0.3), 0 * t), -1)
    clip = Clip(skel, t, root, np.tile(quat.IDENTITY, (t.size, skel.num_joints, 1)), 100.0)
    tread = Ground(patches=[Patch([0.0, 0.05], [0.5, 0.5], 0.3)], default=0.0)
    sched = _all_contact(t.size)
    x, xdd = 0.03 * np.sin(3 * t), -0.27 * np.sin(3 * t)
    want = x - (PELVIS_Y + 0.05) / G * xdd  # CoM height above the tread
    p = zmp_multibody(skel, clip, ground_height=0.3)
    bound = 0.03 * 3**4 * 0.01**2 / 12 * (PELVIS_Y + 0.05) / G  # central differences, 2e-6 m
    np.testing.assert_allclose(p[1:-1, 0], want[1:-1], atol=1.05 * bound)
    assert np.max(np.abs(zmp_multibody(skel, clip)[1:-1, 0] - want[1:-1])) > 0.005  # from y = 0: 8 mm off
    rep = balance_checks(skel, clip, sched, tread)
    assert rep.check("zmp.inside_fraction").value == 100.0  # the ZMP swings ±4 cm between the feet
    assert contact_checks(skel, clip, sched, tread).check("contact.height.left").value == pytest.approx(0.0, abs=1e-9)


def test_zmp_static_pose_is_the_com_projection():
    skel = _biped(root_mass=40.0, root_com=(0.03, 0.1, 0.04), leg_mass=5.0)
    rng = np.random.default_rng(5)
    pose = quat.normalize(quat.IDENTITY + 0.2 * rng.normal(size=(skel.num_joints, 4)))
    clip = _standing(skel, frames=10, local=np.broadcast_to(pose, (10, skel.num_joints, 4)))
    com = B.com_trajectory(skel, clip)
    np.testing.assert_allclose(zmp_multibody(skel, clip), com[:, [0, 2]], atol=1e-12)


def test_zmp_mirror_symmetric_masses_stay_in_the_middle():
    rows = [
        dict(name="root", parent=None, translation=[0, 1, 0], mass=10.0),
        dict(name="a", parent="root", translation=[0.3, 0, 0], mass=3.0, com=[0.25, 0.05, 0.1]),
        dict(name="b", parent="root", translation=[-0.3, 0, 0], mass=3.0, com=[-0.25, 0.05, 0.1]),
    ]
    skel = Skeleton.from_parent_names(rows)
    t = np.arange(300) / 100.0
    theta = 1.2 * np.sin(2.5 * t) + 0.3 * t  # arms flap up and down, mirror images about x = 0
    local = np.tile(quat.IDENTITY, (t.size, 3, 1))
    local[:, 1] = quat.from_axis_angle(Z, theta)
    local[:, 2] = quat.from_axis_angle(Z, -theta)
    root = np.stack((0 * t, 1.0 + 0.1 * np.sin(4 * t), 0.5 * t**2), -1)
    clip = Clip(skel, t, root, local, 100.0)
    p = zmp_multibody(skel, clip)
    np.testing.assert_allclose(p[:, 0], 0.0, atol=1e-12)
    assert np.ptp(p[:, 1]) > 0.1  # the other axis does move


def test_zmp_recovers_the_constant_zmp_of_the_lipm_solution():
    zc, p = 0.85, np.array([0.12, -0.05])
    w = math.sqrt(G / zc)
    t = np.arange(301) / 500.0
    c0 = np.array([0.0, 0.1])
    xz = p + (c0 - p) * np.cosh(w * t)[:, None]
    clip = _point_mass_clip(t, np.stack((xz[:, 0], np.full(t.size, zc), xz[:, 1]), -1))
    np.testing.assert_allclose(zmp_multibody(clip.skeleton, clip), np.broadcast_to(p, (t.size, 2)), atol=1e-4)


def test_zmp_needs_masses():
    skel = Skeleton(["m"], np.array([-1]), [[0.0, 0.0, 0.0]])
    with pytest.raises(B.HumanoidError, match="no segment masses"):
        zmp_multibody(skel, _standing(skel, 5))


# ---------------------------------------------------------------------------- capture point, statics


def test_capture_point_formula_on_a_known_state():
    c, v = np.array([0.1, 0.9, 0.2]), np.array([0.3, 0.05, 1.2])
    w = math.sqrt(G / 0.9)
    np.testing.assert_allclose(capture_point(c, v), [0.1 + 0.3 / w, 0.2 + 1.2 / w], rtol=1e-15)
    np.testing.assert_allclose(capture_point(c, v, g=1.62, height=0.8), c[[0, 2]] + v[[0, 2]] / math.sqrt(1.62 / 0.8))
    with pytest.raises(ValueError, match="positive"):
        capture_point(c, v, height=0.0)


def test_capture_points_at_heel_strikes_of_a_uniformly_moving_body():
    skel = _biped()
    T, v = 40, np.array([0.0, 0.0, 1.1])
    t = np.arange(T) / 40.0
    root = skel.rest_translation[0] + t[:, None] * v
    clip = _standing(skel, T, fps=40.0, root=root)
    contact = np.ones((T, 8), bool)
    contact[10:20, :4] = False  # the left foot lifts, its heel strikes again at frame 20
    sched = ContactSchedule(SOLES, contact)
    cp = capture_points(skel, clip, sched)
    assert list(cp.frames) == [20] and cp.feet == ("left",)
    com = B.com_trajectory(skel, clip)[20]
    np.testing.assert_allclose(cp.xi[0], com[[0, 2]] + v[[0, 2]] / math.sqrt(G / com[1]), atol=1e-12)
    soles = skel.site_positions(*clip.world(), SOLES)[20]
    assert cp.signed_distance[0] == pytest.approx(float(polygon_signed_distance(cp.xi[0], support_polygon(soles))))


def test_standing_check_com_inside_and_outside():
    inside = _biped(root_com=(0.0, 0.05, 0.04))
    clip = _standing(inside, 30)
    rep = balance_checks(inside, clip, _all_contact(30))
    # the rest soles by hand: heels (±0.06, -0.05), balls (±0.03, 0.14) and (±0.09, 0.14), toe tips (±0.06, 0.20)
    soles = [[sx * x, z] for sx in (1, -1) for x, z in ((0.06, -0.05), (0.03, 0.14), (0.09, 0.14), (0.06, 0.20))]
    want = float(polygon_signed_distance([0.0, 0.04], support_polygon(soles)))
    assert want < -0.07  # nearest edge: heel → outer ball, 7.3 cm away
    assert rep.check("standing.com_inside").passed
    assert rep.check("standing.com_inside").value == pytest.approx(want * 1e3)
    assert rep.check("zmp.inside_fraction").value == 100.0 and rep.check("zmp.max_outside").value == 0.0
    outside = _biped(root_com=(0.0, 0.05, 0.30))  # CoM 10 cm ahead of the toe tips' edge
    rep = balance_checks(outside, _standing(outside, 30), _all_contact(30))
    c = rep.check("standing.com_inside")
    assert not c.passed and c.value == pytest.approx((0.30 - 0.20) * 1e3)
    assert not rep.check("zmp.inside_fraction").passed and not rep.check("zmp.max_outside").passed
    # flight frames are left out and reported
    contact = np.ones((30, 8), bool)
    contact[10:15] = False
    rep = balance_checks(inside, clip, ContactSchedule(SOLES, contact))
    assert rep.check("zmp.inside_fraction").passed and "5 frames without contact" in rep.check("zmp.inside_fraction").detail


# ---------------------------------------------------------------------------- contacts


def test_planted_feet_pass_every_contact_check():
    skel = _biped()
    rep = contact_checks(skel, _standing(skel, 30), _all_contact(30))
    assert rep.passed, rep.to_table()
    assert {c.name for c in rep.checks} == {
        "contact.height.left", "contact.drift.left", "contact.height.right", "contact.drift.right", "ground.penetration"
    }
    assert all(c.value == pytest.approx(0.0, abs=1e-9) for c in rep.checks)
    assert rep.figure("foot_skating_ratio").value == 0.0


def test_sliding_foot_fails_the_drift_check_and_names_the_foot():
    skel = _biped()
    T = 30
    local = np.tile(quat.IDENTITY, (T, skel.num_joints, 1))
    leg = THIGH + SHANK  # hip to ankle
    slide = np.linspace(0.0, 0.003, T)  # the left sole slides 3 mm sideways during its stance
    local[:, skel.index("l_hip")] = quat.from_axis_angle(Z, np.arcsin(slide / leg))
    local[:, skel.index("l_talocrural")] = quat.from_axis_angle(Z, -np.arcsin(slide / leg))  # sole stays flat
    rep = contact_checks(skel, _standing(skel, T, local=local), _all_contact(T))
    left, right = rep.check("contact.drift.left"), rep.check("contact.drift.right")
    assert not left.passed and left.value == pytest.approx(3.0, abs=1e-6)
    assert "left foot" in left.detail and "l_" in left.detail
    assert right.passed and right.value == 0.0
    assert rep.failures == ("contact.drift.left",)


def test_hovering_foot_fails_the_height_check():
    skel = _biped()
    root = np.broadcast_to(skel.rest_translation[0] + [0, 0.003, 0], (20, 3))
    rep = contact_checks(skel, _standing(skel, 20, root=root), _all_contact(20))
    for foot in ("left", "right"):
        c = rep.check(f"contact.height.{foot}")
        assert not c.passed and c.value == pytest.approx(3.0, abs=1e-9)
    assert rep.check("contact.drift.left").passed and rep.check("ground.penetration").passed


def test_joint_under_the_ground_fails():
    probe = dict(name="l_radiocarpal", parent="humanoid_root", translation=[0.3, -PELVIS_Y - 0.005, 0.0])
    skel = _biped(extra=[probe])
    rep = contact_checks(skel, _standing(skel, 10), _all_contact(10))
    c = rep.check("ground.penetration")
    assert not c.passed and c.value == pytest.approx(5.0, abs=1e-9) and "l_radiocarpal" in c.detail
    # on a 1 cm platform under the feet only, the soles are inside it, not in contact height
    plat = Ground(patches=[Patch([0.0, 0.0], [0.2, 0.2], 0.01)], default=0.0)
    rep = contact_checks(_biped(), _standing(_biped(), 10), _all_contact(10), plat)
    assert rep.check("contact.height.left").value == pytest.approx(10.0)
    assert rep.check("ground.penetration").value == pytest.approx(10.0)


def test_field_skating_ratio_counts_frame_pairs_as_stated():
    skel = _biped()
    T = 21
    root = np.tile(skel.rest_translation[0], (T, 1))
    root[5:10, 2] += 0.03 * np.arange(1, 6)  # five steps of 3 cm while on the floor, then stands
    root[10:, 2] = root[9, 2]
    rep = contact_checks(skel, _standing(skel, T, fps=30.0, root=root), _all_contact(T))
    assert rep.figure("foot_skating_ratio").value == pytest.approx(5 / 20)
    # 3 cm at 30 fps is 0.9 m/s, above 0.5 m/s: the speed form counts the same pairs
    assert rep.figure("foot_skating_ratio_speed").value == pytest.approx(5 / 20)
    assert not rep.check("contact.drift.left").passed


def test_detect_contacts_thresholds_and_debouncing():
    skel = Skeleton.from_parent_names(
        [dict(name="root", parent=None, translation=[0, 0, 0])], sites=[("s", "root", [0, 0, 0], "sole")]
    )
    T = 40
    y = np.full(T, 0.05)
    y[0:12] = 0.0  # on the floor
    y[12] = 0.02  # one frame up: a glitch, filled
    y[13:25] = 0.005  # within 1 cm: still contact
    y[30:32] = 0.0  # a two-frame touch: dropped
    y[36:] = 0.0  # on the floor again until the end
    clip = Clip(skel, np.arange(T) / 30.0, np.stack((0 * y, y, 0 * y), -1), np.tile(quat.IDENTITY, (T, 1, 1)), 30.0)
    c = detect_contacts(skel, clip)["s"]
    want = np.zeros(T, bool)
    want[0:25] = True
    want[36:] = True
    np.testing.assert_array_equal(c, want)
    # moving fast on the floor is no contact
    z = np.where(np.arange(T) >= 20, 0.01 * (np.arange(T) - 20), 0.0)  # 0.3 m/s from frame 20
    clip = Clip(skel, np.arange(T) / 30.0, np.stack((0 * z, 0 * z, z), -1), np.tile(quat.IDENTITY, (T, 1, 1)), 30.0)
    c = detect_contacts(skel, clip)["s"]
    assert c[:20].all() and not c[21:].any()


def test_detect_contacts_recovers_the_planned_schedule_of_the_walk(walk):
    skel, clip, planned, _ = walk
    found = detect_contacts(skel, clip)
    assert found.sites == SOLES
    for k in range(len(SOLES)):
        ps, pe = B._runs(planned.contact[:, k])
        keep = pe - ps + 1 >= 3  # the plan's one-frame contact at the clip's last frame is too short to detect
        ps, pe = ps[keep], pe[keep]
        fs, fe = B._runs(found.contact[:, k])
        assert ps.size == fs.size
        assert np.all(np.abs(fs - ps) <= 2) and np.all(np.abs(fe - pe) <= 2)
    # and the detected contacts of a planted walk still pass (the edge frames add < 2 mm)
    assert contact_checks(skel, clip, found).passed


def test_schedule_validation():
    with pytest.raises(ValueError, match=r"shape \(T, 2\)"):
        ContactSchedule(("a", "b"), np.zeros((5, 3), bool))
    with pytest.raises(ValueError, match="unique"):
        ContactSchedule(("a", "a"), np.zeros((5, 2), bool))
    with pytest.raises(ValueError, match="not in the schedule"):
        ContactSchedule(("a",), np.zeros((5, 1), bool), feet={"left": ("b",)})
    skel = _biped()
    with pytest.raises(ValueError, match="has 5 frames, the clip 10"):
        contact_checks(skel, _standing(skel, 10), _all_contact(5))
    bare = Skeleton(["m"], np.array([-1]), [[0.0, 1.0, 0.0]], mass=[1.0])
    with pytest.raises(B.MissingSitesError, match="no sole sites"):
        detect_contacts(bare, _standing(bare, 5))


def test_feet_are_grouped_by_leg_and_named_by_side():
    skel = _biped()
    feet = B._feet(skel, SOLES)
    assert feet == {"left": [0, 1, 2, 3], "right": [4, 5, 6, 7]}
    assert B._heel_index(skel, SOLES, feet["left"]) == 0
    # legs whose names say no side are named by their joint
    rows = [dict(name="root", parent=None, translation=[0, 1, 0], mass=1.0)]
    rows += [dict(name=f"leg{k}", parent="root", translation=[0.1 * k, -1, 0]) for k in (1, 2)]
    odd = Skeleton.from_parent_names(rows, sites=[(f"p{k}", f"leg{k}", [0, 0, 0], "sole") for k in (1, 2)])
    assert B._feet(odd, ("p1", "p2")) == {"leg1": [0], "leg2": [1]}
    # a schedule may name its feet; the checks then use those names
    sched = ContactSchedule(SOLES, np.ones((10, 8), bool), feet={"A": SOLES[:4], "B": SOLES[4:]})
    rep = contact_checks(skel, _standing(skel, 10), sched)
    assert {c.name for c in rep.checks} >= {"contact.drift.A", "contact.height.B"}


# ---------------------------------------------------------------------------- gait figures


def test_gait_figures_of_the_synthetic_walk_are_exact(walk):
    skel, clip, sched, truth = walk
    ga = gait_figures(skel, clip, sched)
    np.testing.assert_array_equal(ga.heel_strikes["left"], [100, 200, 300])  # frame 0 is no strike
    np.testing.assert_array_equal(ga.heel_strikes["right"], [50, 150, 250])
    np.testing.assert_array_equal(ga.toe_offs["left"], [60, 160, 260])
    np.testing.assert_array_equal(ga.toe_offs["right"], [10, 110, 210])
    f = {fig.name: fig for fig in ga.figures}
    assert f["cadence"].value == pytest.approx(120.0)
    assert f["step_length"].value == pytest.approx(STEP, abs=1e-9)
    np.testing.assert_allclose(f["step_length"].samples, STEP, atol=1e-9)
    assert f["step_width"].value == pytest.approx(2 * HIP_X * 100, abs=1e-7)
    assert f["speed"].value == pytest.approx(SPEED, abs=1e-9)
    assert f["stance_fraction"].value == pytest.approx(60.0)
    assert f["double_support_fraction"].value == pytest.approx(20.0)
    assert f["com_vertical_excursion"].value == pytest.approx(2 * BOB * 100, abs=1e-9)
    assert f["com_lateral_excursion"].value == pytest.approx(2 * SWAY * 100, abs=1e-9)
    # the sole rises 16τ²(1−τ)² CLEAR: its minimum over 25–75 % of the swing is at τ = 0.25
    assert f["min_toe_clearance"].value == pytest.approx(CLEAR * 16 * 0.25**2 * 0.75**2 * 100, abs=1e-9)
    assert len(f["min_toe_clearance"].samples) == 6
    assert ga.report.check("swing.ground_clearance").passed
    # the knee angle is the IK's knee flexion; the peak in swing is the max over the swing frames
    np.testing.assert_allclose(ga.angles["l_knee"], truth["knee"]["l"], atol=1e-7)
    swings = [(60, 100), (160, 200), (260, 300), (10, 50), (110, 150), (210, 250)]
    peaks = [truth["knee"]["l" if a % 100 == 60 else "r"][a : b + 1].max() for a, b in swings]
    assert f["knee_peak_swing"].value == pytest.approx(np.degrees(np.mean(peaks)), abs=1e-5)
    # hip: the thigh's sagittal angle against the upright trunk; ankle: the shank's forward tilt over the flat foot
    mid = slice(60, 240)  # where the 1 s direction window is whole
    for s in "lr":
        phi, roll, tilt = truth["phi"][s], truth["roll"][s], truth["tilt"][s]
        np.testing.assert_allclose(ga.angles[f"{s}_hip"][mid], np.arctan2(np.sin(phi), np.cos(phi) * np.cos(roll))[mid], atol=1e-9)
        np.testing.assert_allclose(ga.angles[f"{s}_ankle"][mid], np.arctan2(-np.sin(tilt), np.cos(tilt) * np.cos(roll))[mid], atol=1e-9)
    np.testing.assert_allclose(ga.direction[mid], np.broadcast_to([0.0, 1.0], (180, 2)), atol=1e-12)


def test_prescribed_joint_sinusoids_give_the_prescribed_ranges_and_peaks():
    """Legs swinging in the air on prescribed angles; the schedule places the events."""
    skel = _biped()
    fps, T = 100, 301
    t = np.arange(T) / fps
    local = np.tile(quat.IDENTITY, (T, skel.num_joints, 1))
    lean = np.radians(10.0)
    local[:, 0] = _rx(lean)  # the whole body pitched forward 10°: angles are relative to the trunk
    contact = np.zeros((T, 8), bool)
    want = {}
    for s, shift in (("l", 0.0), ("r", 0.5)):
        ph = 2 * np.pi * (t - shift)
        hip = np.radians(20.0) * np.cos(ph) + np.radians(5.0)  # 25° flexion at heel strike, range 40°
        knee = np.radians(35.0) - np.radians(30.0) * np.cos(ph)  # 5° at heel strike, 65° at mid cycle
        ankle = np.radians(10.0) * np.sin(ph)  # range 20°
        local[:, skel.index(f"{s}_hip")] = _rx(-hip)
        local[:, skel.index(f"{s}_knee")] = _rx(knee)
        local[:, skel.index(f"{s}_talocrural")] = _rx(-ankle)
        n = np.round((t - shift) * fps).astype(int) % fps
        contact[:, (0 if s == "l" else 4) : (4 if s == "l" else 8)] = (n <= 30)[:, None]  # heel strike at phase 0
        want[s] = (hip, knee, ankle)
    root = np.stack((0 * t, np.full(T, 1.2), 1.0 * t), -1)  # moving along +Z: the sagittal plane is y–z
    clip = Clip(skel, t, root, local, float(fps))
    ga = gait_figures(skel, clip, ContactSchedule(SOLES, contact))
    for s in "lr":
        hip, knee, ankle = want[s]
        np.testing.assert_allclose(ga.angles[f"{s}_knee"], knee, atol=1e-12)
        np.testing.assert_allclose(ga.angles[f"{s}_hip"], hip, atol=1e-9)
        np.testing.assert_allclose(ga.angles[f"{s}_ankle"], ankle, atol=1e-9)
    f = {fig.name: fig for fig in ga.figures}
    assert f["knee_peak_swing"].value == pytest.approx(65.0)
    assert f["knee_peak_swing"].passed and f["knee_peak_swing"].hard
    assert f["knee_at_heel_strike"].value == pytest.approx(5.0)
    assert f["hip_at_heel_strike"].value == pytest.approx(25.0)
    assert f["hip_range"].value == pytest.approx(40.0)
    assert f["hip_peak_extension"].value == pytest.approx(15.0)
    assert f["ankle_range"].value == pytest.approx(20.0)
    assert f["cadence"].value == pytest.approx(120.0)


def test_gait_figures_accept_other_joint_names():
    rename = {
        "humanoid_root": "Hips", "vt1": "Neck", "l_hip": "LeftUpLeg", "l_knee": "LeftLeg", "l_talocrural": "LeftFoot",
        "l_metatarsophalangeal": "LeftToeBase", "r_hip": "RightUpLeg", "r_knee": "RightLeg",
        "r_talocrural": "RightFoot", "r_metatarsophalangeal": "RightToeBase",
    }
    skel, clip, sched, _ = _walk(cycles=2)
    other = Skeleton(
        tuple(rename.get(n, n) for n in skel.names), skel.parents, skel.rest_translation, mass=skel.mass,
        com=skel.com, sites=skel.sites, name="cmu_like",
    )
    moved = Clip(other, clip.times, clip.root_translation, clip.local_rot, clip.fps)
    a = gait_figures(skel, clip, sched)
    b = gait_figures(other, moved, sched, joints=B.CMU_JOINTS)
    for fa, fb in zip(a.figures, b.figures):
        assert fa.name == fb.name and fa.value == pytest.approx(fb.value, abs=1e-9)
    with pytest.raises(B.UnknownJointError, match="l_hip"):
        gait_figures(other, moved, sched)
    with pytest.raises(ValueError, match="unknown joints keys"):
        gait_figures(skel, clip, sched, joints={"l_elbow": "x"})


def test_scuffing_swing_fails_the_clearance_checks(walk):
    skel, clip, sched, _ = walk
    root = np.array(clip.root_translation)
    low = slice(170, 190)  # mid-swing of the left foot (160–200): lower the body 4.5 cm
    root[low, 1] -= 0.045
    bad = Clip(skel, clip.times, root, clip.local_rot, clip.fps)
    ga = gait_figures(skel, bad, sched)
    assert not ga.report.check("swing.ground_clearance").passed
    assert not ga.figure("min_toe_clearance").passed
    assert not ga.report.passed


# ---------------------------------------------------------------------------- report


def test_report_table_json_and_pass_rules(walk):
    skel, clip, sched, _ = walk
    rep = evaluate(skel, clip, schedule=sched)
    for name in ("contact.height.left", "contact.drift.right", "ground.penetration", "swing.ground_clearance"):
        assert rep.check(name).passed, rep.to_table()
    names = {f.name for f in rep.figures}
    assert {"cadence", "knee_peak_swing", "min_toe_clearance", "foot_skating_ratio", "capture_point_distance"} <= names
    data = json.loads(rep.to_json())
    assert data["passed"] == rep.passed and len(data["checks"]) == len(rep.checks)
    table = rep.to_table()
    assert "cadence" in table and "120.00" in table and ("PASSED" in table or "FAILED" in table)
    # NaN and inf never reach JSON
    odd = Report((Check("x", float("nan"), 1.0, "mm", True),), (Figure("y", float("inf"), "cm", samples=(np.nan, 1.0)),))
    assert json.loads(odd.to_json()) == json.loads(json.dumps(odd.to_dict()))
    assert odd.to_dict()["checks"][0]["value"] is None and odd.to_dict()["figures"][0]["samples"] == [None, 1.0]
    # informative bands never fail a report, hard ones do
    info = Report(figures=(Figure("cadence", 200.0, "steps/min", band=(90.0, 125.0), hard=False, passed=False),))
    hard = Report(figures=(Figure("knee_peak_swing", 40.0, "deg", band=(55.0, 70.0), hard=True, passed=False),))
    assert info.passed and not hard.passed and hard.failures == ("knee_peak_swing",)
    with pytest.raises(KeyError, match="no check"):
        rep.check("nope")


def test_evaluate_detects_contacts_when_no_schedule_is_given(walk):
    skel, clip, sched, _ = walk
    planned = evaluate(skel, clip, schedule=sched)
    found = evaluate(skel, clip)
    assert any("detected" in n for n in found.notes)
    assert found.figure("cadence").value == pytest.approx(planned.figure("cadence").value, rel=1e-3)
    assert found.check("contact.drift.left").passed


def test_normal_gait_table_is_complete():
    keys = [n.key for n in B.NORMAL_GAIT]
    assert len(keys) == len(set(keys))
    hard = {n.key for n in B.NORMAL_GAIT if n.hard}
    assert hard == {"knee_peak_swing", "min_toe_clearance"}
    assert B._NORMS["knee_peak_swing"].band == (55.0, 70.0) and B._NORMS["min_toe_clearance"].band == (1.0, None)
    assert all(n.source for n in B.NORMAL_GAIT)


def test_balance_module_stays_in_the_core():
    src = Path(B.__file__).read_text(encoding="utf-8")
    assert "import generators" not in src and "from generators" not in src
    assert "import rigs" not in src and "from rigs" not in src


# ---------------------------------------------------------------------------- the default rig, if it loads


def test_default_rig_standing_passes_contacts_and_statics():
    rigs = pytest.importorskip("rigs")
    try:
        skel = rigs.load("default")
    except (FileNotFoundError, OSError) as exc:
        pytest.skip(f"the default rig does not load yet: {exc}")
    clip = Clip.rest(skel, frames=10, fps=30.0)
    rep = evaluate(skel, clip)
    for name in ("contact.height.left", "contact.drift.left", "ground.penetration", "standing.com_inside", "zmp.inside_fraction"):
        assert rep.check(name).passed, rep.to_table()


# ---------------------------------------------------------------------------- CMU 07_01 against SOURCES.md


def _zeni_schedule(skel, clip):
    """Contacts from the coordinate method of Zeni et al. (2008), independent of this module.

    Heel strike = ankle furthest ahead of the pelvis, toe off = toe tip furthest behind it
    (peaks more than 20 cm from the pelvis, at least 40 frames apart); a foot is on the
    ground from each heel strike to the next toe off.
    """
    from scipy.signal import find_peaks

    world_rot, world_pos = clip.world()
    pel = world_pos[:, skel.index("Hips"), :][:, [0, 2]]
    d = pel[-1] - pel[0]
    d = d / np.linalg.norm(d)
    T = clip.num_frames
    names, cols, strikes = [], [], {}
    for s, foot, toe in (("l", "LeftFoot", "LeftToeBase"), ("r", "RightFoot", "RightToeBase")):
        ank = (world_pos[:, skel.index(foot), :][:, [0, 2]] - pel) @ d
        tip = (skel.site_positions(world_rot, world_pos, [f"{toe}_end"])[:, 0, [0, 2]] - pel) @ d
        hs, _ = find_peaks(ank, distance=40, height=0.2)
        to, _ = find_peaks(-tip, distance=40, height=0.2)
        c = np.zeros(T, bool)
        for h in hs:
            nxt = to[to > h]
            c[h : (nxt[0] + 1 if nxt.size else T)] = True
        if to.size and (not hs.size or to[0] < hs[0]):
            c[: to[0] + 1] = True
        strikes[s] = hs
        for p in ("heel", "ball", "toe_tip"):
            names.append(f"{s}_{p}")
            cols.append(c)
    return ContactSchedule(tuple(names), np.stack(cols, -1)), strikes


def test_cmu_walk_against_the_independently_measured_figures():
    bvh = pytest.importorskip("humanoid.bvh")
    if not CMU.exists():
        pytest.skip(f"{CMU} is not available")
    clip = bvh.read_bvh(CMU, units=0.0254 / 0.45)[1:]  # CMU unit = 1/0.45 in; frame 0 is the added T-pose
    sk = clip.skeleton
    sites = list(sk.sites)
    for s, foot, toe in (("l", "LeftFoot", "LeftToeBase"), ("r", "RightFoot", "RightToeBase")):
        sites += [
            Site(f"{s}_heel", sk.index(foot), [0.0, 0.0, 0.0], "sole"),
            Site(f"{s}_ball", sk.index(toe), [0.0, 0.0, 0.0], "sole"),
            Site(f"{s}_toe_tip", sk.index(toe), sk.site(f"{toe}_end").offset, "sole"),
        ]
    skel = Skeleton(sk.names, sk.parents, sk.rest_translation, sites=tuple(sites), name="cmu_07_01", meta=sk.meta)
    sched, strikes = _zeni_schedule(sk, clip)
    # the independent events agree with SOURCES.md's (left 54, 185, 312; right 120, 249) to a frame
    np.testing.assert_allclose(strikes["l"], [54, 185, 312], atol=1)
    np.testing.assert_array_equal(strikes["r"], [120, 249])
    ga = gait_figures(skel, clip, sched, joints=B.CMU_JOINTS)
    f = {fig.name: fig for fig in ga.figures}
    assert f["cadence"].value == pytest.approx(111.6, rel=0.01)
    assert f["knee_peak_swing"].value == pytest.approx(70.1, abs=1.9)  # SOURCES: 70.1° ± 1.9° over cycles
    assert f["step_length"].value == pytest.approx(0.74, abs=0.02)
    assert f["stance_fraction"].value == pytest.approx(66.0, abs=1.5)
    assert f["hip_range"].value == pytest.approx(69.0, abs=1.5)
    assert f["knee_at_heel_strike"].value == pytest.approx(19.7, abs=2.0)
    assert f["knee_peak_loading"].value == pytest.approx(33.6, abs=2.0)
    # no segment masses in a BVH: the pelvis stands in for the CoM (SOURCES measured the pelvis too)
    assert f["com_vertical_excursion"].value == pytest.approx(4.7, abs=0.3)
    assert f["com_lateral_excursion"].value == pytest.approx(4.1, abs=0.3)
    assert f["speed"].value == pytest.approx(1.36, abs=0.04)
