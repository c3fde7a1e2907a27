"""Support polygons and signed distances against scipy's ConvexHull and hand-computed distances; the ground."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from scipy.spatial import ConvexHull

from humanoid import quat
from humanoid.balance import support_polygons
from humanoid.contacts import ContactSchedule
from humanoid.geometry import polygon_signed_distance, support_polygon
from humanoid.ground import Ground, Patch
from humanoid.motion import Clip
from humanoid.posed import PosedClip
from humanoid.skeleton import Skeleton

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
    polys = support_polygons(PosedClip(skel, clip), sched)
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


# ---------------------------------------------------------------------- convex overlap
@settings(max_examples=200, deadline=None)
@given(st.data())
def test_convex_overlap_is_the_shortest_separating_push(data):
    """By definition, against an independent intersection test (edges crossing, or a vertex
    inside the other polygon): two random convex polygons overlap by d > 0 exactly when no
    push shorter than d in any of 360 directions separates them and a push a little longer
    than d in some direction does; d = 0 when they do not overlap."""
    from humanoid.geometry import convex_overlap, support_polygon

    def poly():
        pts = np.array(data.draw(st.lists(st.tuples(st.floats(-1, 1), st.floats(-1, 1)), min_size=3, max_size=8)))
        hull = support_polygon(pts)
        assume(hull.shape[0] >= 3 and abs(_area(hull)) > 1e-2)
        return hull

    a, b = poly(), poly()
    b = b + np.array(data.draw(st.tuples(st.floats(-2, 2), st.floats(-2, 2))))
    d = float(convex_overlap(a, b))
    angles = np.linspace(0, 2 * np.pi, 360, endpoint=False)
    dirs = np.stack([np.cos(angles), np.sin(angles)], -1)
    if d == 0:
        assert not _intersect(a, b, shrink=1e-6)
        assert _common_area(a, b) < 1e-9
    else:
        # (both oracles: the crossing test misses interiors that meet along collinear edges, which
        # float pushes of these round coordinates make; the clipped area does not)
        assert all(_intersect(a, b + u * d * 0.99) or _common_area(a, b + u * d * 0.99) > 1e-12 for u in dirs)
        assert any(not _intersect(a, b + u * (d * 1.01 + 1e-6)) for u in dirs)


def _common_area(a, b) -> float:
    """The area both counter-clockwise convex polygons cover (Sutherland–Hodgman: ``b`` clipped by each edge of ``a``)."""
    out = [np.asarray(p, float) for p in b]
    for i in range(len(a)):
        p, q = a[i], a[(i + 1) % len(a)]
        pts, out = out, []
        for j in range(len(pts)):
            r, s = pts[j], pts[(j + 1) % len(pts)]
            cr, cs = _cross(p, q, r), _cross(p, q, s)
            if cr >= 0:
                out.append(r)
            if (cr >= 0) != (cs >= 0):
                out.append(r + (s - r) * (cr / (cr - cs)))
        if len(out) < 3:
            return 0.0
    return abs(_area(np.array(out)))


def _area(p):
    x, z = p[:, 0], p[:, 1]
    return 0.5 * float(np.sum(x * np.roll(z, -1) - np.roll(x, -1) * z))


def _cross(o, a, b):
    return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])


def _inside(p, poly, shrink=0.0):
    """p strictly inside the counter-clockwise convex polygon (by more than ``shrink``)."""
    n = len(poly)
    for i in range(n):
        a, b = poly[i], poly[(i + 1) % n]
        if _cross(a, b, p) / max(np.hypot(*(b - a)), 1e-300) <= shrink:
            return False
    return True


def _intersect(a, b, shrink=0.0):
    """The interiors of two counter-clockwise convex polygons meet: a vertex of one inside the
    other, or two edges crossing properly."""
    if any(_inside(p, b, shrink) for p in a) or any(_inside(p, a, shrink) for p in b):
        return True
    for i in range(len(a)):
        p, q = a[i], a[(i + 1) % len(a)]
        for j in range(len(b)):
            r, s = b[j], b[(j + 1) % len(b)]
            d1, d2, d3, d4 = _cross(r, s, p), _cross(r, s, q), _cross(p, q, r), _cross(p, q, s)
            if d1 * d2 < -shrink and d3 * d4 < -shrink:
                return True
    return False


def test_convex_overlap_ignores_repeated_vertices_and_broadcasts():
    from humanoid.geometry import convex_overlap

    sq = np.array([[0, 0], [1, 0], [1, 0], [1, 1], [0, 1]], dtype=float)  # a repeated vertex
    shifts = np.array([[0.5, 0.0], [0.9, 0.9], [2.0, 0.0]])
    got = convex_overlap(sq, sq[None] + shifts[:, None])
    assert np.allclose(got, [0.5, 0.1, 0.0])
