"""Measuring a walk: foot contacts, balance (ZMP, capture point) and gait figures.

Everything here measures the clip the user gets (joint and site positions by
forward kinematics of the sampled frames), never a plan: a walking generator
passes the contact schedule it planned, a file from elsewhere gets one from
:func:`detect_contacts`, and the same checks run on both. :func:`evaluate` runs
them all and returns a :class:`Report` (a readable table, or NaN-free JSON).

Conventions
-----------
* Y up; the ground plane is x–z. A ground-plane point is ``(x, z)``; functions
  taking points accept ``(..., 2)`` ``(x, z)`` or ``(..., 3)`` ``(x, y, z)``
  arrays (the last axis decides).
* Metres, seconds, radians in the API; the :class:`Report` holds values in the
  unit it names (mm, cm, %, degrees, steps/min), for people to read.
* Polygons are returned counter-clockwise in the ``(x, z)`` coordinate plane
  (positive shoelace area with x first), which is clockwise seen from above.
* Signed distances to a polygon are negative inside, positive outside.
* Quaternions are ``(w, x, y, z)`` (see :mod:`humanoid.quat`).

Sections
--------
* geometry: :func:`support_polygon`, :func:`polygon_signed_distance`;
* ground: :class:`Ground` (flat, or horizontal :class:`Patch` rectangles);
* contacts: :class:`ContactSchedule`, :func:`detect_contacts`, :func:`contact_checks`;
* balance: :func:`com_trajectory`, :func:`zmp_multibody`, :func:`zmp_cart_table`,
  :func:`support_polygons`, :func:`capture_point`, :func:`capture_points`,
  :func:`balance_checks`;
* gait: :func:`gait_figures` with the normal bands of :data:`NORMAL_GAIT`;
* report: :class:`Check`, :class:`Figure`, :class:`Report`, :func:`evaluate`.

Feet
----
A *foot* is a group of sole sites (``Site.kind == "sole"``). Sites are grouped
by the leg they hang from: the child of the sole sites' lowest common ancestor
(the pelvis) on each site's chain, e.g. ``l_hip`` or ``LHipJoint``; a group is
called ``"left"`` / ``"right"`` when that joint's name says so (``l_…``,
``left…``, ``L`` + capital), else by the joint's name. A foot's *heel* is its
site whose name contains ``heel``, else the site on the joint nearest the root.
:class:`ContactSchedule` may name its feet explicitly instead.

Examples
--------
>>> import numpy as np
>>> square = support_polygon([[0, 0], [1, 0], [1, 1], [0, 1], [0.5, 0.5]])
>>> square
array([[0., 0.],
       [1., 0.],
       [1., 1.],
       [0., 1.]])
>>> polygon_signed_distance([[0.5, 0.5], [2.0, 0.5]], square)
array([-0.5,  1. ])
"""

from __future__ import annotations

import json
import math
from types import MappingProxyType
from dataclasses import dataclass
from typing import TYPE_CHECKING, Mapping, Sequence

import numpy as np

from . import kernels
from .errors import HumanoidError, UnknownJointError
from .skeleton import Site, Skeleton

if TYPE_CHECKING:  # the clip is only duck-typed here (times, root_translation, local_rot)
    from .motion import Clip

__all__ = [
    # geometry
    "support_polygon",
    "polygon_signed_distance",
    # ground
    "Patch",
    "Ground",
    # contacts
    "ContactSchedule",
    "detect_contacts",
    "contact_checks",
    # balance
    "com_trajectory",
    "zmp_multibody",
    "zmp_of_points",
    "zmp_cart_table",
    "SupportPolygons",
    "support_polygons",
    "capture_point",
    "CapturePoints",
    "capture_points",
    "balance_checks",
    # gait
    "GaitNorm",
    "NORMAL_GAIT",
    "DEFAULT_JOINTS",
    "CMU_JOINTS",
    "GaitAnalysis",
    "gait_figures",
    # report
    "Check",
    "Figure",
    "Report",
    "evaluate",
    "MissingSitesError",
    # limits
    "CONTACT_HEIGHT_TOL",
    "DRIFT_TOL",
    "PENETRATION_TOL",
    "ZMP_TOL",
    "ZMP_MIN_FRACTION",
    "ZMP_MAX_OUTSIDE",
    "STANDING_SPEED",
]

G = 9.81

#: A sole point in contact must be within this of the ground under it (m).
CONTACT_HEIGHT_TOL = 0.002
#: Horizontal drift of a sole point during one contact run, at most (m).
DRIFT_TOL = 0.002
#: No joint or site may be further below the ground than this (m).
PENETRATION_TOL = 0.002
#: A ZMP within this distance outside the support polygon counts as inside (m).
ZMP_TOL = 0.001
#: Fraction of frames with contact whose ZMP must be inside the support polygon.
ZMP_MIN_FRACTION = 0.98
#: The worst ZMP distance outside the support polygon, at most (m).
ZMP_MAX_OUTSIDE = 0.01
#: Standing: both feet fully in contact and the CoM's horizontal speed below this (m/s).
STANDING_SPEED = 0.05

# The field's foot-skating measure (REFERENCE §7): a foot point below 5 cm that moves
# more than 2.5 cm between frames. It is usually quoted for 20 fps data (HumanML3D),
# where 2.5 cm per frame is 0.5 m/s; the speed form applies 0.5 m/s at any frame rate.
_SKATE_HEIGHT = 0.05
_SKATE_STEP = 0.025
_SKATE_SPEED = 0.5

# A point within this distance (m) of a line or another point is on it (hull geometry).
_GEOM_TOL = 1e-9
# Sagittal plane: the walking direction is the CoM displacement over this window (s),
# about one stride, which cancels the lateral sway; below _WALK_SPEED the pelvis facing.
_DIRECTION_WINDOW = 1.0
_WALK_SPEED = 0.1


class MissingSitesError(HumanoidError):
    """The skeleton lacks the sole sites (``Site.kind == "sole"``) a contact measure needs."""


# ============================================================================ geometry


def _xz(points, name: str = "points") -> np.ndarray:
    a = np.asarray(points, dtype=np.float64)
    if a.ndim == 0 or a.shape[-1] not in (2, 3):
        raise ValueError(f"{name} must have shape (..., 2) (x, z) or (..., 3) (x, y, z), got shape {a.shape}")
    if a.shape[-1] == 3:
        a = a[..., [0, 2]]
    if not _finite(a):
        raise ValueError(f"{name} contains non-finite values")
    return a


def _finite(*arrays) -> bool:
    """Whether every value is finite: a finite sum says so at once (the element-wise test only
    when it is not: NaN, ±inf, or an overflow of huge values)."""
    with np.errstate(over="ignore", invalid="ignore"):
        if np.isfinite(sum(np.add.reduce(a, axis=None) for a in arrays)):
            return True
    return all(np.all(np.isfinite(a)) for a in arrays)


def _cross2(a, b) -> np.ndarray:
    return a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]


def support_polygon(points) -> np.ndarray:
    """Convex hull of ground-plane points, vertices in counter-clockwise order.

    Parameters
    ----------
    points : array_like, shape (N, 2) or (N, 3)
        ``(x, z)`` points, or ``(x, y, z)`` positions (projected onto the ground).

    Returns
    -------
    ndarray, shape (M, 2)
        The hull's vertices ``(x, z)``, counter-clockwise in the ``(x, z)`` plane,
        starting from the smallest x (then z). Duplicates and points on an edge
        (within 1 nm) are dropped. Degenerate sets stay degenerate: no points
        give ``(0, 2)``, one distinct point ``(1, 2)``, collinear points the
        segment's two end points ``(2, 2)``.

    Examples
    --------
    >>> support_polygon([[0, 0], [2, 0], [1, 0], [0, 0]])   # collinear: a segment
    array([[0., 0.],
           [2., 0.]])
    """
    pts = _xz(points).reshape(-1, 2)
    if pts.shape[0] == 0:
        return np.zeros((0, 2))
    pts = np.unique(pts, axis=0)  # sorted by x, then z
    # near-duplicates (within _GEOM_TOL) of a kept point drop out, as in the per-frame kernel
    hi = np.searchsorted(pts[:, 0], pts[:, 0] + _GEOM_TOL, side="right")
    keep = np.ones(pts.shape[0], bool)
    for i in np.flatnonzero(hi - np.arange(pts.shape[0]) > 1):  # only points with a neighbour that close in x
        if keep[i]:
            j = np.arange(i + 1, hi[i])
            keep[j[np.linalg.norm(pts[j] - pts[i], axis=-1) <= _GEOM_TOL]] = False
    pts = pts[keep]
    if pts.shape[0] == 1:
        return pts

    # Andrew's monotone chain; a turn counts as left only when the point is more than
    # _GEOM_TOL away from the line, so collinear and near-duplicate points drop out.
    def chain(seq):
        out: list[np.ndarray] = []
        for p in seq:
            while len(out) >= 2:
                e = out[-1] - out[-2]
                if _cross2(e, p - out[-2]) > _GEOM_TOL * np.hypot(*e):
                    break
                out.pop()
            out.append(p)
        return out

    lower = chain(pts)
    upper = chain(pts[::-1])
    hull = np.array(lower[:-1] + upper[:-1])
    if hull.shape[0] == 2 and np.hypot(*(hull[1] - hull[0])) <= _GEOM_TOL:
        return hull[:1]
    return hull


def _segment_distance(p, a, b) -> np.ndarray:
    """Distance from points ``p`` to segments ``[a, b]`` (broadcast; zero-length segments allowed)."""
    ab = b - a
    ap = p - a
    den = np.sum(ab * ab, axis=-1)
    u = np.clip(np.sum(ap * ab, axis=-1) / np.where(den > 0, den, 1.0), 0.0, 1.0)
    d = ap - u[..., None] * ab
    return np.sqrt(np.sum(d * d, axis=-1))


def polygon_signed_distance(p, polygon) -> np.ndarray:
    """Signed distance from points to a polygon's boundary: negative inside, positive outside.

    Parameters
    ----------
    p : array_like, shape (..., 2) or (..., 3)
        Query points ``(x, z)`` (or positions ``(x, y, z)``).
    polygon : array_like, shape (M, 2) or (M, 3)
        The polygon's vertices in order (either orientation; a closing vertex equal
        to the first is allowed). Any simple polygon works (inside by the even–odd
        rule); :func:`support_polygon` gives convex ones. One vertex is a point, two
        a segment: then the result is the (non-negative) distance to it.

    Returns
    -------
    ndarray, shape (...)

    Examples
    --------
    >>> tri = [[0.0, 0.0], [4.0, 0.0], [0.0, 3.0]]
    >>> polygon_signed_distance([[2.0, 1.0], [0.0, -2.0]], tri)
    array([-0.4,  2. ])
    >>> float(polygon_signed_distance([3.0, 4.0], [[0.0, 0.0]]))   # a point
    5.0
    """
    q = _xz(p, "p")
    poly = _xz(polygon, "polygon").reshape(-1, 2)
    if poly.shape[0] == 0:
        raise ValueError("polygon has no vertices")
    if poly.shape[0] > 1 and np.all(poly[0] == poly[-1]):
        poly = poly[:-1]
    a = poly
    b = np.roll(poly, -1, axis=0)
    qe = q[..., None, :]  # (..., 1, 2) against (M, 2) edges
    d = np.min(_segment_distance(qe, a, b), axis=-1)
    if poly.shape[0] < 3:
        return d
    az, bz = a[:, 1], b[:, 1]
    pz, px = qe[..., 1], qe[..., 0]
    straddle = (az > pz) != (bz > pz)
    dz = np.where(bz != az, bz - az, 1.0)
    x_cross = a[:, 0] + (pz - az) * (b[:, 0] - a[:, 0]) / dz
    inside = np.sum(straddle & (px < x_cross), axis=-1) % 2 == 1
    return np.where(inside, -d, d)


def _signed_distance_batch(p: np.ndarray, verts: np.ndarray, count: np.ndarray) -> np.ndarray:
    """Signed distance of ``p (T, 2)`` to per-frame convex CCW polygons ``verts (T, K, 2)`` (NaN-padded).

    NaN where a frame has no vertex.
    """
    T, K, _ = verts.shape
    if K == 0:
        return np.full(T, np.nan)
    return kernels.polygon_distances(p, verts, count)


# ============================================================================ ground


@dataclass(frozen=True, eq=False)
class Patch:
    """A horizontal rectangle of ground: a footprint, a stair tread, a platform.

    Parameters
    ----------
    center : array_like, shape (2,)
        ``(x, z)`` of the rectangle's centre, metres.
    half_size : array_like, shape (2,)
        Half its extent along its own x and z axes, metres (> 0).
    height : float
        Its height (y), metres.
    yaw : float
        Rotation of the rectangle's axes about +Y, radians (positive turns +Z towards +X).
    """

    center: np.ndarray
    half_size: np.ndarray
    height: float
    yaw: float = 0.0

    def __post_init__(self):
        c = np.asarray(self.center, dtype=np.float64)
        h = np.asarray(self.half_size, dtype=np.float64)
        if c.shape != (2,) or not np.all(np.isfinite(c)):
            raise ValueError(f"Patch center must be 2 finite numbers (x, z), got {self.center!r}")
        if h.shape != (2,) or not np.all(np.isfinite(h)) or np.any(h <= 0):
            raise ValueError(f"Patch half_size must be 2 positive numbers, got {self.half_size!r}")
        if not (np.isfinite(self.height) and np.isfinite(self.yaw)):
            raise ValueError("Patch height and yaw must be finite")
        c.setflags(write=False)
        h.setflags(write=False)
        object.__setattr__(self, "center", c)
        object.__setattr__(self, "half_size", h)
        object.__setattr__(self, "height", float(self.height))
        object.__setattr__(self, "yaw", float(self.yaw))

    def _local(self, xz: np.ndarray) -> np.ndarray:
        d = xz - self.center
        c, s = math.cos(self.yaw), math.sin(self.yaw)
        # the rectangle's axes in (x, z): u = (cos, -sin), w = (sin, cos)
        return np.stack((d[..., 0] * c - d[..., 1] * s, d[..., 0] * s + d[..., 1] * c), axis=-1)

    def distance(self, xz) -> np.ndarray:
        """Ground-plane distance from points to the rectangle (0 inside), ``(...)``."""
        loc = np.abs(self._local(_xz(xz, "xz"))) - self.half_size
        return np.linalg.norm(np.maximum(loc, 0.0), axis=-1)

    def contains(self, xz) -> np.ndarray:
        """Whether points lie on the rectangle (edges included), ``(...)`` bool."""
        return np.all(np.abs(self._local(_xz(xz, "xz"))) <= self.half_size, axis=-1)


@dataclass(frozen=True, eq=False)
class Ground:
    """Horizontal ground: flat, or patches (stairs, platforms, footprints) at given heights.

    Parameters
    ----------
    default : float or None
        Height of the ground where no patch is; ``None`` (only with patches) means
        the height of the nearest patch.
    patches : sequence of Patch
        Where patches overlap, the highest one holds.

    Examples
    --------
    >>> Ground().height([[0.3, 7.0]])
    array([0.])
    >>> step = Ground(patches=[Patch([0.0, 1.0], [0.5, 0.15], 0.18)], default=0.0)
    >>> step.height([[0.0, 1.0], [0.0, 2.0]])
    array([0.18, 0.  ])
    """

    default: float | None = 0.0
    patches: tuple[Patch, ...] = ()

    def __post_init__(self):
        patches = tuple(self.patches)
        for p in patches:
            if not isinstance(p, Patch):
                raise TypeError(f"Ground patches must be Patch objects, got {type(p).__name__}")
        if self.default is None and not patches:
            raise ValueError("Ground needs a default height when it has no patches")
        if self.default is not None and not np.isfinite(self.default):
            raise ValueError(f"Ground default height must be finite, got {self.default}")
        object.__setattr__(self, "patches", patches)
        object.__setattr__(self, "default", None if self.default is None else float(self.default))

    @classmethod
    def flat(cls, height: float = 0.0) -> "Ground":
        """Flat ground at ``height``."""
        return cls(default=height)

    @property
    def is_flat(self) -> bool:
        return not self.patches

    def height(self, xz) -> np.ndarray:
        """Ground height under points ``(..., 2)`` ``(x, z)`` or ``(..., 3)`` positions, shape
        ``(...)`` (on flat ground a read-only view of the one height)."""
        if not self.patches:  # flat: only the points' shape and finiteness matter (no copy of them)
            a = np.asarray(xz, dtype=np.float64)
            if a.ndim == 0 or a.shape[-1] not in (2, 3) or not _finite(a[..., 0], a[..., -1]):
                _xz(a, "xz")  # raises, naming the shape or the non-finite values
            return np.broadcast_to(np.float64(self.default), a.shape[:-1])
        pts = _xz(xz, "xz")
        shape = pts.shape[:-1]
        best = np.full(shape, -np.inf)
        nearest_d = np.full(shape, np.inf)
        nearest_h = np.zeros(shape)
        for p in self.patches:  # a loop over patches, vectorised over points
            d = p.distance(pts)
            best = np.where(d <= 0.0, np.maximum(best, p.height), best)
            closer = d < nearest_d
            nearest_h = np.where(closer, p.height, nearest_h)
            nearest_d = np.where(closer, d, nearest_d)
        fallback = nearest_h if self.default is None else np.full(shape, self.default)
        return np.where(np.isfinite(best), best, fallback)


def _above(ground: Ground, pts: np.ndarray) -> np.ndarray:
    """Heights ``(...)`` of posed points ``(..., 3)`` above the ground under them (on flat
    ground one subtraction: the points come from a validated clip, finite)."""
    if ground.is_flat:
        return pts[..., 1] - ground.default
    return pts[..., 1] - ground.height(pts)


# ============================================================================ contacts


@dataclass(frozen=True, eq=False)
class ContactSchedule:
    """Which sole sites are (or should be) on the ground, frame by frame.

    Parameters
    ----------
    sites : sequence of str, length S
        Sole site names of the skeleton.
    contact : array_like of bool, shape (T, S)
        ``contact[t, s]``: site ``s`` is in contact at frame ``t``.
    feet : mapping of str to sequence of str, optional
        Foot name → its sites (e.g. ``{"left": ("l_heel", ...), ...}``); by default
        the sites are grouped by leg as described in the module docstring.
    """

    sites: tuple[str, ...]
    contact: np.ndarray
    feet: Mapping[str, tuple[str, ...]] | None = None

    def __post_init__(self):
        sites = tuple(str(s) for s in self.sites)
        if len(set(sites)) != len(sites):
            raise ValueError(f"ContactSchedule sites must be unique, got {sites}")
        c = np.asarray(self.contact)
        if c.ndim != 2 or c.shape[1] != len(sites):
            raise ValueError(f"contact must have shape (T, {len(sites)}) for sites {sites}, got shape {c.shape}")
        if c.dtype != np.bool_:
            if not np.all((c == 0) | (c == 1)):
                raise ValueError("contact must be boolean (or 0/1)")
            c = c.astype(bool)
        c = np.array(c, dtype=bool)
        c.setflags(write=False)
        feet = None
        if self.feet is not None:
            feet = {}
            seen: set[str] = set()
            for name, members in dict(self.feet).items():
                members = (members,) if isinstance(members, str) else tuple(members)
                for m in members:
                    if m not in sites:
                        raise ValueError(f"foot {name!r}: site {m!r} is not in the schedule's sites {sites}")
                    if m in seen:
                        raise ValueError(f"site {m!r} belongs to two feet")
                    seen.add(m)
                feet[str(name)] = members
        object.__setattr__(self, "sites", sites)
        object.__setattr__(self, "contact", c)
        object.__setattr__(self, "feet", None if feet is None else MappingProxyType(feet))

    @classmethod
    def from_dict(cls, contact: Mapping[str, Sequence[bool]], feet=None) -> "ContactSchedule":
        """From ``{site name: (T,) bool}``."""
        names = tuple(contact)
        if not names:
            raise ValueError("from_dict needs at least one site")
        cols = [np.asarray(contact[n]) for n in names]
        T = cols[0].shape
        for n, c in zip(names, cols):
            if c.shape != T or c.ndim != 1:
                raise ValueError(f"site {n!r}: contact must have shape {T}, got {c.shape}")
        return cls(names, np.stack(cols, axis=-1), feet)

    @property
    def num_frames(self) -> int:
        return int(self.contact.shape[0])

    def __getitem__(self, site: str) -> np.ndarray:
        try:
            return self.contact[:, self.sites.index(site)]
        except ValueError:
            raise KeyError(f"site {site!r} is not in the schedule; sites: {', '.join(self.sites)}") from None


def _side_of(name: str) -> str | None:
    low = name.lower()
    if low.startswith(("l_", "left")) or (len(name) > 1 and name[0] == "L" and name[1].isupper()):
        return "left"
    if low.startswith(("r_", "right")) or (len(name) > 1 and name[0] == "R" and name[1].isupper()):
        return "right"
    return None


def _feet(skeleton: Skeleton, sites: Sequence[str], explicit=None) -> dict[str, list[int]]:
    """Foot name → indices into ``sites``, grouped by leg (see the module docstring)."""
    if explicit is not None:
        return {f: [list(sites).index(s) for s in members] for f, members in explicit.items()}
    site_objs = [skeleton.site(s) for s in sites]
    chains = [skeleton.chain(s.joint)[::-1] for s in site_objs]  # root first
    common = 0
    while all(len(c) > common + 1 for c in chains) and len({c[common + 1] for c in chains}) == 1:
        common += 1
    groups: dict[str, list[int]] = {}
    if any(len(c) == common + 1 for c in chains):  # a site on the common ancestor: one foot
        groups[skeleton.names[chains[0][common]]] = list(range(len(sites)))
    else:
        for k, c in enumerate(chains):
            groups.setdefault(skeleton.names[c[common + 1]], []).append(k)
    sides = {leg: _side_of(leg) for leg in groups}
    labels = list(sides.values())
    use_sides = None not in labels and len(set(labels)) == len(labels)
    return {(sides[leg] if use_sides else leg): idx for leg, idx in groups.items()}


def _heel_index(skeleton: Skeleton, sites: Sequence[str], members: Sequence[int]) -> int:
    heels = [k for k in members if "heel" in sites[k].lower()]
    if heels:  # "l_heel" before "l_heel_medial"
        return min(heels, key=lambda k: (len(sites[k]), k))
    depth = [len(skeleton.chain(skeleton.site(sites[k]).joint)) for k in members]
    return members[int(np.argmin(depth))]


def _runs(mask: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Start and end (inclusive) frames of the True runs of a (T,) mask."""
    m = np.concatenate(([0], np.asarray(mask, dtype=np.int8), [0]))
    d = np.diff(m)
    return np.flatnonzero(d == 1), np.flatnonzero(d == -1) - 1


def _debounce(mask: np.ndarray, min_frames: int) -> np.ndarray:
    """Fill gaps shorter than ``min_frames`` between contacts, then drop contacts shorter than it."""
    out = np.array(mask, dtype=bool)
    if min_frames <= 1:
        return out
    T = out.size
    gs, ge = _runs(~out)
    for s, e in zip(gs, ge):  # gaps: a loop over runs
        if s > 0 and e < T - 1 and e - s + 1 < min_frames:
            out[s : e + 1] = True
    rs, re_ = _runs(out)
    for s, e in zip(rs, re_):
        if e - s + 1 < min_frames:
            out[s : e + 1] = False
    return out


class _Posed:
    """A clip posed on a skeleton: world transforms, and lazily the segment centres of mass,
    the whole-body CoM, site positions and support polygons, each computed once.
    :func:`evaluate` shares one across all its checks (see :func:`_posed`)."""

    def __init__(self, skeleton: Skeleton, clip):
        self.skeleton, self.clip = skeleton, clip
        self.world = tuple(_read_only(a) for a in _world_fk(skeleton, clip))
        self._cache: dict = {}

    def _get(self, key, make):
        if key not in self._cache:
            self._cache[key] = _read_only(make())  # shared between checks: nobody may write
        return self._cache[key]

    @property
    def com(self) -> np.ndarray:
        return self._get("com", lambda: self.skeleton.mass_centre(self.weighing[0], self._weighing_joints))

    @property
    def weighing(self) -> tuple[np.ndarray, np.ndarray]:
        """The centres ``(T, Jm, 3)`` and masses ``(Jm,)`` of the segments that have mass (a
        rig's massless joints, fingers and toes, add nothing to the CoM or the ZMP)."""
        joints = self._weighing_joints
        seg = self._get("seg", lambda: self.skeleton.to_world(*self.world, joints, self.skeleton.com[joints]))
        return seg, self.skeleton.mass[joints]

    @property
    def _weighing_joints(self) -> np.ndarray:
        return np.flatnonzero(np.asarray(self.skeleton.mass) > 0)

    def sites(self, sites) -> np.ndarray:
        names = tuple(x if isinstance(x, str) else x.name for x in sites)
        return self._get(("sites", names), lambda: self.skeleton.site_positions(*self.world, sites))

    def polygons(self, schedule: "ContactSchedule") -> "SupportPolygons":
        key = ("polygons", id(schedule))
        hit = self._cache.get(key)
        if hit is None or hit[0] is not schedule:
            hit = self._cache[key] = (schedule, _polygons_from(self.sites(schedule.sites)[..., [0, 2]], schedule.contact))
        return hit[1]


def _read_only(a: np.ndarray) -> np.ndarray:
    a.setflags(write=False)
    return a


_SHARED: dict = {}  # id(clip) -> _Posed, while evaluate() runs on that clip


def _posed(skeleton: Skeleton, clip) -> _Posed:
    hit = _SHARED.get(id(clip))
    if hit is not None and hit.clip is clip and hit.skeleton is skeleton:
        return hit
    return _Posed(skeleton, clip)


def _world(skeleton: Skeleton, clip) -> tuple[np.ndarray, np.ndarray]:
    return _posed(skeleton, clip).world


def _world_fk(skeleton: Skeleton, clip) -> tuple[np.ndarray, np.ndarray]:
    rot = np.asarray(clip.local_rot)
    if rot.ndim != 3 or rot.shape[1] != skeleton.num_joints:
        raise ValueError(
            f"clip has local rotations of shape {rot.shape}, skeleton {skeleton.name!r} has {skeleton.num_joints} joints"
        )
    other = getattr(clip, "skeleton", None)
    if other is not None and other is not skeleton and tuple(other.names) != tuple(skeleton.names):
        raise ValueError(f"clip is for skeleton {other.name!r}, whose joints differ from {skeleton.name!r}")
    return skeleton.fk(rot, np.asarray(clip.root_translation))


def _times(clip) -> np.ndarray:
    t = np.asarray(clip.times, dtype=np.float64)
    if t.ndim != 1 or t.size == 0 or (t.size > 1 and np.any(np.diff(t) <= 0)):
        raise ValueError("clip.times must be a non-empty, strictly increasing (T,) array")
    return t


def _sole_sites(skeleton: Skeleton) -> tuple[Site, ...]:
    soles = skeleton.sites_of("sole")
    if not soles:
        raise MissingSitesError(
            f"skeleton {skeleton.name!r} has no sole sites (Site kind 'sole'); contact measures need the foot's "
            "ground-contact points, e.g. heel, balls and toe tip on each foot"
        )
    return soles


def _check_schedule(skeleton: Skeleton, schedule: ContactSchedule, T: int) -> None:
    if schedule.num_frames != T:
        raise ValueError(f"the contact schedule has {schedule.num_frames} frames, the clip {T}")
    known = {s.name for s in skeleton.sites}
    for s in schedule.sites:
        if s not in known:
            raise KeyError(f"schedule site {s!r} is not a site of skeleton {skeleton.name!r}; sites: {', '.join(sorted(known))}")


def detect_contacts(
    skeleton: Skeleton,
    clip: "Clip",
    ground: Ground | None = None,
    *,
    height_tol: float = 0.01,
    speed_tol: float = 0.15,
    min_frames: int = 3,
) -> ContactSchedule:
    """A contact schedule read off the motion, for clips that come without one.

    A sole site is in contact at a frame when it is within ``height_tol`` of the
    ground under it (or below it) and its horizontal speed (central differences
    over the clip's times, one-sided at the ends) is below ``speed_tol``. Each
    site's track is then debounced: gaps shorter than ``min_frames`` between two
    contacts are filled (a one-frame glitch must not split a stance into two
    steps), then contact runs shorter than ``min_frames`` are dropped (a foot
    brushing the floor in swing is not a step).

    Parameters
    ----------
    skeleton : Skeleton
        With sole sites (``Site.kind == "sole"``).
    clip : Clip
    ground : Ground, optional
        Flat ground at 0 by default.
    height_tol : float
        Metres above the ground.
    speed_tol : float
        Horizontal speed, m/s.
    min_frames : int
        Shortest contact run and longest gap filled, in frames.

    Returns
    -------
    ContactSchedule
        Over all sole sites, in skeleton order.

    Notes
    -----
    The edges of a detected run admit a point moving at up to ``speed_tol``
    within ``height_tol`` of the floor, so a slow lift-off adds up to about
    ``speed_tol / fps`` per edge frame to the drift that :func:`contact_checks`
    measures; at 30 fps a crisp lift-off stays well inside its 2 mm.
    """
    ground = Ground() if ground is None else ground
    soles = _sole_sites(skeleton)
    t = _times(clip)
    pos = _posed(skeleton, clip).sites(soles)  # (T, S, 3)
    h = _above(ground, pos)
    if t.size > 1:
        vel = np.gradient(pos[..., [0, 2]], t, axis=0)
        speed = np.linalg.norm(vel, axis=-1)
    else:
        speed = np.zeros(h.shape)
    raw = (h <= height_tol) & (speed < speed_tol)
    contact = np.stack([_debounce(raw[:, k], int(min_frames)) for k in range(len(soles))], axis=-1)
    return ContactSchedule(tuple(s.name for s in soles), contact)


# ============================================================================ report types


@dataclass(frozen=True)
class Check:
    """One pass/fail measurement.

    Parameters
    ----------
    name : str
        Dotted name, e.g. ``"contact.drift.left"``.
    value : float or None
        The measured value in ``unit`` (None when there was nothing to measure).
    limit : float or None
        The limit the value is compared with by ``op``.
    unit : str
    passed : bool
    detail : str
        Where the worst case is (site, frame, ...).
    op : {"<=", ">=", "<", ">"}
        How ``value`` must relate to ``limit`` to pass.
    """

    name: str
    value: float | None
    limit: float | None
    unit: str
    passed: bool
    detail: str = ""
    op: str = "<="

    def __post_init__(self):
        if self.op not in _OPS:
            raise ValueError(f"Check op must be one of {sorted(_OPS)}, got {self.op!r}")
        object.__setattr__(self, "value", _num(self.value))
        object.__setattr__(self, "limit", _num(self.limit))
        object.__setattr__(self, "passed", bool(self.passed))

    def to_dict(self) -> dict:
        return {k: getattr(self, k) for k in ("name", "value", "op", "limit", "unit", "passed", "detail")}


_OPS = {"<=": np.less_equal, ">=": np.greater_equal, "<": np.less, ">": np.greater}


def _num(v) -> float | None:
    if v is None:
        return None
    v = float(v)
    return v if math.isfinite(v) else None


def _nums(values) -> tuple[float | None, ...]:
    """:func:`_num` of each value (in one array pass: figures carry thousands of samples)."""
    if isinstance(values, (np.ndarray, tuple, list)):
        try:  # (None becomes NaN, and then None again)
            a = np.asarray(values, dtype=np.float64).ravel()
        except (TypeError, ValueError):
            a = None
        if a is not None and a.size == len(values):
            out = a.tolist()
            for i in np.flatnonzero(~np.isfinite(a)).tolist():
                out[i] = None
            return tuple(out)
    return tuple(_num(v) for v in values)


def _check(name, value, limit, unit, op="<=", detail="", *, empty_passes=True) -> Check:
    v = _num(value)
    passed = empty_passes if v is None else bool(_OPS[op](v, limit))
    return Check(name, v, limit, unit, passed, detail, op)


@dataclass(frozen=True)
class Figure:
    """A measured quantity beside its normal band.

    Parameters
    ----------
    name : str
    value : float or None
        In ``unit``; None when the clip does not have what it needs (e.g. no
        complete gait cycle).
    unit : str
    normal : str
        The normal value or band as published (:data:`NORMAL_GAIT`).
    band : tuple of (float or None, float or None), optional
        The numeric band ``(low, high)`` the value is judged against (None: open).
    hard : bool
        Whether a value outside ``band`` fails the :class:`Report`; otherwise
        the band is informative.
    passed : bool or None
        Inside ``band``; None without a band or a value.
    detail : str
    samples : tuple of float
        The per-cycle / per-event values the figure summarises.
    source : str
    """

    name: str
    value: float | None
    unit: str
    normal: str = ""
    band: tuple[float | None, float | None] | None = None
    hard: bool = False
    passed: bool | None = None
    detail: str = ""
    samples: tuple[float | None, ...] = ()
    source: str = ""

    def __post_init__(self):
        object.__setattr__(self, "value", _num(self.value))
        object.__setattr__(self, "samples", _nums(self.samples))
        if self.band is not None:
            lo, hi = self.band
            object.__setattr__(self, "band", (_num(lo), _num(hi)))
        if self.passed is not None:
            object.__setattr__(self, "passed", bool(self.passed))

    def to_dict(self) -> dict:
        d = {k: getattr(self, k) for k in ("name", "value", "unit", "normal", "hard", "passed", "detail", "source")}
        d["band"] = None if self.band is None else list(self.band)
        d["samples"] = list(self.samples)
        return d


def _in_band(v, band) -> bool | None:
    if v is None or band is None:
        return None
    lo, hi = band
    return (lo is None or v >= lo - 1e-9) and (hi is None or v <= hi + 1e-9)


@dataclass(frozen=True)
class Report:
    """Checks and figures of one clip.

    ``passed`` is True when every check passed and no *hard* figure is outside
    its band (informative figures never fail a report).
    """

    checks: tuple[Check, ...] = ()
    figures: tuple[Figure, ...] = ()
    notes: tuple[str, ...] = ()

    def __post_init__(self):
        object.__setattr__(self, "checks", tuple(self.checks))
        object.__setattr__(self, "figures", tuple(self.figures))
        object.__setattr__(self, "notes", tuple(self.notes))

    @property
    def passed(self) -> bool:
        return all(c.passed for c in self.checks) and all(f.passed is not False for f in self.figures if f.hard)

    @property
    def failures(self) -> tuple[str, ...]:
        """Names of the failed checks and hard figures."""
        return tuple(c.name for c in self.checks if not c.passed) + tuple(
            f.name for f in self.figures if f.hard and f.passed is False
        )

    def check(self, name: str) -> Check:
        for c in self.checks:
            if c.name == name:
                return c
        raise KeyError(f"no check {name!r}; checks: {', '.join(c.name for c in self.checks)}")

    def figure(self, name: str) -> Figure:
        for f in self.figures:
            if f.name == name:
                return f
        raise KeyError(f"no figure {name!r}; figures: {', '.join(f.name for f in self.figures)}")

    def __add__(self, other: "Report") -> "Report":
        if not isinstance(other, Report):
            return NotImplemented
        return Report(self.checks + other.checks, self.figures + other.figures, self.notes + other.notes)

    def to_dict(self) -> dict:
        """Plain JSON-ready data; non-finite numbers become None."""
        return _clean(
            {
                "passed": self.passed,
                "failures": list(self.failures),
                "checks": [c.to_dict() for c in self.checks],
                "figures": [f.to_dict() for f in self.figures],
                "notes": list(self.notes),
            }
        )

    def to_json(self, indent: int | None = 2) -> str:
        return json.dumps(self.to_dict(), indent=indent, allow_nan=False, ensure_ascii=False)

    def to_table(self) -> str:
        """A fixed-width table: checks (value, limit, pass/FAIL), then figures beside their bands."""
        lines = []
        w = max([len(c.name) for c in self.checks] + [len(f.name) for f in self.figures] + [10])
        if self.checks:
            lines.append(f"{'check':<{w}}  {'value':>10}  {'limit':>12}  {'unit':<9}  result")
            lines.append("-" * (w + 46))
            for c in self.checks:
                lim = "" if c.limit is None else f"{c.op} {_fmt(c.limit)}"
                res = "pass" if c.passed else "FAIL"
                lines.append(f"{c.name:<{w}}  {_fmt(c.value):>10}  {lim:>12}  {c.unit:<9}  {res}")
                if c.detail:
                    lines.append(f"{'':<{w}}    {c.detail}")
        if self.figures:
            if lines:
                lines.append("")
            nw = max([len(f.normal) for f in self.figures] + [6])
            lines.append(f"{'figure':<{w}}  {'value':>10}  {'unit':<9}  {'normal':<{nw}}  result")
            lines.append("-" * (w + nw + 36))
            for f in self.figures:
                if f.passed is None:
                    res = "-"
                elif f.hard:
                    res = "pass" if f.passed else "FAIL"
                else:
                    res = "in band" if f.passed else "outside (informative)"
                lines.append(f"{f.name:<{w}}  {_fmt(f.value):>10}  {f.unit:<9}  {f.normal:<{nw}}  {res}")
        if self.notes:
            lines.append("")
            lines.extend(f"note: {n}" for n in self.notes)
        lines.append("")
        lines.append("PASSED" if self.passed else f"FAILED: {', '.join(self.failures)}")
        return "\n".join(lines)


def _fmt(v) -> str:
    if v is None:
        return "n/a"
    a = abs(v)
    if a < 1e-9:  # rounding noise of an exact zero
        return "0.00"
    if a < 0.01 or a >= 1e5:
        return f"{v:.3g}"
    return f"{v:.2f}"


def _r(v: float, digits: int = 2) -> float:
    """Rounded for a message, without a negative zero."""
    return round(float(v), digits) + 0.0


def _clean(obj):
    if isinstance(obj, dict):
        return {str(k): _clean(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_clean(v) for v in obj]
    if isinstance(obj, (bool, np.bool_)):
        return bool(obj)
    if isinstance(obj, (int, np.integer)):
        return int(obj)
    if isinstance(obj, (float, np.floating)):
        return _num(obj)
    if isinstance(obj, np.ndarray):
        return _clean(obj.tolist())
    return obj


# ============================================================================ contact checks


def _frame_list(frames: np.ndarray, limit: int = 4) -> str:
    frames = [int(f) for f in frames]
    s = ", ".join(str(f) for f in frames[:limit])
    return s + (", …" if len(frames) > limit else "")


def contact_checks(
    skeleton: Skeleton, clip: "Clip", schedule: ContactSchedule | None = None, ground: Ground | None = None
) -> Report:
    """Feet on the ground where they should be, planted, and nothing under the floor.

    Checks, per foot (``<foot>`` is ``left``, ``right`` or the leg's name):

    * ``contact.height.<foot>``: the largest ``|height above the ground under it|``
      of the foot's sole sites over their contact frames, ≤ 2 mm;
    * ``contact.drift.<foot>``: foot skating: for every contact run of every sole
      site, the largest horizontal distance from where the run started, ≤ 2 mm;

    and for the body:

    * ``ground.penetration``: depth below the ground of the lowest joint or site
      over all frames, ≤ 2 mm.

    Figures (informative): ``foot_skating_ratio``, the field's measure as stated
    in REFERENCE §7 at the clip's own frame rate: the fraction of frame pairs in
    which a foot joint (a joint carrying sole sites: ankle, ball, toe) below 5 cm
    at both frames moves more than 2.5 cm horizontally (real capture ≈ 0.05).
    It is taken on joints, as the field takes it, not on the sole sites, which
    are on the floor and would count every low swing frame. It also counts a
    low, fast swing foot, so planted feet need not give 0.
    ``foot_skating_ratio_speed`` is the same with the step threshold at 0.5 m/s
    (2.5 cm per frame at 20 fps, the rate the measure is usually quoted for),
    comparable across frame rates.

    Parameters
    ----------
    skeleton : Skeleton
    clip : Clip
    schedule : ContactSchedule, optional
        Which sites should be in contact; :func:`detect_contacts` if omitted.
    ground : Ground, optional
        Flat at 0 by default.
    """
    ground = Ground() if ground is None else ground
    schedule = detect_contacts(skeleton, clip, ground) if schedule is None else schedule
    t = _times(clip)
    T = t.size
    _check_schedule(skeleton, schedule, T)
    posed = _posed(skeleton, clip)
    world_rot, world_pos = posed.world
    sites = schedule.sites
    pos = posed.sites(sites)  # (T, S, 3)
    c = schedule.contact
    feet = _feet(skeleton, sites, schedule.feet)
    checks: list[Check] = []

    # (a) contact height and (b) drift within each contact run (from the run's first frame), per foot
    habs, drift = kernels.contact_runs(pos, _above(ground, pos), c)
    for foot, members in feet.items():
        m = np.array(members)
        if not c[:, m].any():
            checks.append(_check(f"contact.height.{foot}", None, CONTACT_HEIGHT_TOL * 1e3, "mm", detail="never in contact"))
            checks.append(_check(f"contact.drift.{foot}", None, DRIFT_TOL * 1e3, "mm", detail="never in contact"))
            continue
        for label, arr, tol in (("height", habs, CONTACT_HEIGHT_TOL), ("drift", drift, DRIFT_TOL)):
            sub = arr[:, m]
            f, k = np.unravel_index(int(np.argmax(sub)), sub.shape)
            worst = float(sub[f, k])
            bad_frames = np.flatnonzero(np.any(sub > tol, axis=-1))
            what = "above/below the ground" if label == "height" else "from where its contact began"
            detail = f"worst: {foot} foot, {sites[m[k]]} at frame {f} ({_r(worst * 1e3):.2f} mm {what})"
            if bad_frames.size:
                detail += f"; over {tol * 1e3:g} mm in {bad_frames.size} frames ({_frame_list(bad_frames)})"
            checks.append(_check(f"contact.{label}.{foot}", worst * 1e3, tol * 1e3, "mm", detail=detail))

    # (c) nothing below the ground: every joint and every site (the lowest of each set)
    names = list(skeleton.names) + [s.name for s in skeleton.sites]
    lowest = None
    for first, pts in ((0, world_pos), (skeleton.num_joints, posed.sites(skeleton.sites) if skeleton.sites else None)):
        if pts is None:
            continue
        h_ = _above(ground, pts)
        f_, k_ = np.unravel_index(int(np.argmin(h_)), h_.shape)
        if lowest is None or h_[f_, k_] < lowest[0]:
            lowest = (float(h_[f_, k_]), f_, first + k_)
    low, f, k = lowest
    depth = max(0.0, -low)
    checks.append(
        _check(
            "ground.penetration",
            depth * 1e3,
            PENETRATION_TOL * 1e3,
            "mm",
            detail=f"lowest point: {names[k]} at frame {f}, {_r(low * 1e3):.2f} mm above the ground",
        )
    )

    # The field's foot-skating measure, on the foot joints (those carrying the sole sites), as
    # the field computes it on skeleton joints: sole sites sit on the floor, so every low swing
    # frame of theirs would count and the figure would not compare with "real capture ≈ 0.05".
    figures = []
    if T > 1:
        foot_joints = sorted({skeleton.site(n).joint for n in sites})
        fj = world_pos[:, foot_joints]
        fh = _above(ground, fj)
        low = (fh[:-1] < _SKATE_HEIGHT) & (fh[1:] < _SKATE_HEIGHT)
        step = np.linalg.norm(np.diff(fj[..., [0, 2]], axis=0), axis=-1)
        dt = np.diff(t)[:, None]
        per_frame = np.any(low & (step > _SKATE_STEP), axis=-1)
        per_speed = np.any(low & (step > _SKATE_SPEED * dt), axis=-1)
        fps = 1.0 / float(np.median(np.diff(t)))
        figures.append(
            Figure(
                "foot_skating_ratio",
                float(per_frame.mean()),
                "fraction",
                "≈0.05 real capture; 0 reachable",
                detail=f"{int(per_frame.sum())} of {T - 1} frame pairs at {fps:.4g} fps: a foot joint "
                f"({', '.join(skeleton.names[j] for j in foot_joints)}) below 5 cm moving > 2.5 cm",
                source="REFERENCE.md §7",
            )
        )
        figures.append(
            Figure(
                "foot_skating_ratio_speed",
                float(per_speed.mean()),
                "fraction",
                "as above, at 0.5 m/s",
                detail=f"{int(per_speed.sum())} of {T - 1} frame pairs; threshold 0.5 m/s × frame time (2.5 cm at 20 fps)",
                source="REFERENCE.md §7, rescaled to the clip's frame rate",
            )
        )
    return Report(tuple(checks), tuple(figures))


# ============================================================================ balance


def com_trajectory(skeleton: Skeleton, clip: "Clip") -> np.ndarray:
    """Whole-body centre of mass per frame, ``(T, 3)``, from the segment masses."""
    return _posed(skeleton, clip).com


def _end_stencils(t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Weights of the one-sided second-derivative stencils at the first and last frames
    (over the first / last four frames, three with only three), exact for cubics. Inside,
    the kernels take three-point central differences on the non-uniform times (second order
    on uniform ones, exact for quadratics on any grid)."""
    T = t.size
    n = 4 if T >= 4 else 3
    out = []
    for end, idx in ((0, np.arange(n)), (T - 1, np.arange(T - n, T))):
        vander = np.vander(t[idx] - t[end], n, increasing=True).T  # rows: powers 0..n-1
        rhs = np.zeros(n)
        rhs[2] = 2.0
        out.append(np.linalg.solve(vander, rhs))
    return out[0], out[1]


def _velocity(t: np.ndarray, f: np.ndarray) -> np.ndarray:
    if t.size < 2:
        return np.zeros_like(f)
    return np.gradient(f, t, axis=0, edge_order=2 if t.size >= 3 else 1)


def zmp_multibody(skeleton: Skeleton, clip: "Clip", *, g: float = G, ground_height=0.0) -> np.ndarray:
    """Zero-moment point of the multi-body motion, ``(T, 2)`` ``(x, z)``.

    The point-mass formula of REFERENCE §5 over every segment's centre of mass
    (segment rotational inertia neglected)::

        p_x = Σ m_i ((g + ÿ_i) x_i − h_i ẍ_i) / Σ m_i (g + ÿ_i),   h_i = y_i − ground_height

    and likewise for z. Accelerations are second-order finite differences over
    the clip's times (non-uniform allowed; one-sided at the ends).

    Parameters
    ----------
    skeleton : Skeleton
        With segment masses.
    clip : Clip
    g : float
        Gravity, m/s².
    ground_height : float or array_like, shape (T,)
        Height of the horizontal plane the ZMP lies on, per frame if it changes
        (on stairs :func:`evaluate` passes the mean height of the sole points in
        contact at each frame). The plane does not accelerate, so ``ÿ_i`` is the
        segment's own acceleration.

    Returns
    -------
    ndarray, shape (T, 2)
    """
    t = _times(clip)
    if skeleton.total_mass <= 0:
        raise HumanoidError(f"skeleton {skeleton.name!r} has no segment masses; cannot compute a ZMP")
    seg, m = _posed(skeleton, clip).weighing  # (T, Jm, 3), the segments with mass
    return zmp_of_points(t, seg, m, g=g, ground_height=ground_height)


def zmp_of_points(t, seg, m, *, g: float = G, ground_height=0.0) -> np.ndarray:
    """The point-mass ZMP of :func:`zmp_multibody` from the masses' paths: times ``(T,)``,
    positions ``seg (T, J, 3)``, masses ``m (J,)``; ``(T, 2)`` ``(x, z)``."""
    t = np.asarray(t, dtype=np.float64)
    gh = np.broadcast_to(np.asarray(ground_height, dtype=np.float64), (t.size,))
    if t.size < 3:  # no accelerations to measure: the static ZMP, under the centre of mass
        w = np.broadcast_to(np.asarray(m, dtype=np.float64) * g, seg.shape[:-1])
        with np.errstate(divide="ignore", invalid="ignore"):
            return np.einsum("tj,tjk->tk", w, seg[..., [0, 2]]) / w.sum(-1)[:, None]
    # per frame and mass: second differences (three-point inside, _end_stencils at the ends), summed as above (compiled)
    sums = kernels.zmp_sums(t, seg, m, float(g), gh, *_end_stencils(t))
    with np.errstate(divide="ignore", invalid="ignore"):
        return sums[:, :2] / sums[:, 2:3]


def zmp_cart_table(com, com_acc, g: float = G, height=None) -> np.ndarray:
    """Cart-table ZMP ``p = c − (h / g) c̈`` on the ground plane, ``(..., 2)`` ``(x, z)``.

    Parameters
    ----------
    com : array_like, shape (..., 3)
        Centre of mass.
    com_acc : array_like, shape (..., 3)
        Its acceleration.
    g : float
    height : float or array_like, shape (...), optional
        CoM height above the ground; ``com[..., 1]`` (ground at 0) by default.

    Examples
    --------
    >>> zmp_cart_table([0.1, 0.9, 0.0], [1.0, 0.0, 0.0], g=9.0)
    array([0., 0.])
    """
    c = np.asarray(com, dtype=np.float64)
    a = np.asarray(com_acc, dtype=np.float64)
    if c.shape[-1:] != (3,) or a.shape[-1:] != (3,):
        raise ValueError(f"com and com_acc must have shape (..., 3), got {c.shape} and {a.shape}")
    h = c[..., 1] if height is None else np.asarray(height, dtype=np.float64)
    return c[..., [0, 2]] - (h / g)[..., None] * a[..., [0, 2]]


@dataclass(frozen=True, eq=False)
class SupportPolygons:
    """Per-frame support polygons (convex hulls of the sole points in contact).

    Parameters
    ----------
    vertices : ndarray, shape (T, K, 2)
        ``(x, z)`` vertices of frame ``t`` in ``vertices[t, :count[t]]``,
        counter-clockwise in the ``(x, z)`` plane; NaN padding after them.
    count : ndarray of int, shape (T,)
        0 (no contact), 1 (a point), 2 (a segment) or more.
    """

    vertices: np.ndarray
    count: np.ndarray

    def __len__(self) -> int:
        return int(self.count.size)

    def __getitem__(self, frame: int) -> np.ndarray:
        """The polygon of one frame, ``(count[frame], 2)``."""
        return self.vertices[frame, : self.count[frame]]

    def signed_distance(self, points) -> np.ndarray:
        """Signed distance of one point per frame (``(T, 2)`` or ``(T, 3)``) to that frame's polygon, ``(T,)``.

        Negative inside, NaN at frames without contact.
        """
        p = _xz(points)
        if p.shape != (len(self), 2):
            raise ValueError(f"points must be one per frame, shape ({len(self)}, 2 or 3), got {np.shape(points)}")
        return _signed_distance_batch(p, self.vertices, self.count)




def _polygons_from(xz: np.ndarray, contact: np.ndarray) -> SupportPolygons:
    verts, count = kernels.hull_vertices(xz, contact, _GEOM_TOL)  # (compiled hulls, their vertices gathered)
    verts.setflags(write=False)
    count.setflags(write=False)
    return SupportPolygons(verts, count)


def support_polygons(skeleton: Skeleton, clip: "Clip", schedule: ContactSchedule) -> SupportPolygons:
    """Support polygon of every frame: the convex hull of the schedule's sole points in contact.

    Positions come from the clip (what the user gets), contacts from the schedule.
    """
    T = _times(clip).size
    _check_schedule(skeleton, schedule, T)
    return _posed(skeleton, clip).polygons(schedule)


def capture_point(com, com_vel, *, g: float = G, height=None) -> np.ndarray:
    """Extrapolated centre of mass (Hof 2005) ``ξ = c + ċ / ω``, ``ω = √(g / l)``, ``(..., 2)`` ``(x, z)``.

    Parameters
    ----------
    com, com_vel : array_like, shape (..., 3)
        Centre of mass and its velocity.
    g : float
    height : float or array_like, shape (...), optional
        ``l``, the CoM height above the ground; ``com[..., 1]`` by default.

    Examples
    --------
    >>> capture_point([0.0, 1.0, 0.0], [0.0, 0.0, 1.0], g=9.0)   # ω = 3 /s
    array([0.        , 0.33333333])
    """
    c = np.asarray(com, dtype=np.float64)
    v = np.asarray(com_vel, dtype=np.float64)
    if c.shape[-1:] != (3,) or v.shape[-1:] != (3,):
        raise ValueError(f"com and com_vel must have shape (..., 3), got {c.shape} and {v.shape}")
    l = c[..., 1] if height is None else np.asarray(height, dtype=np.float64)
    if np.any(l <= 0):
        raise ValueError("the CoM height above the ground must be positive")
    omega = np.sqrt(g / l)
    return c[..., [0, 2]] + v[..., [0, 2]] / omega[..., None]


@dataclass(frozen=True, eq=False)
class CapturePoints:
    """The extrapolated CoM at each heel strike.

    Attributes
    ----------
    frames : ndarray of int, shape (N,)
    times : ndarray, shape (N,)
    feet : tuple of str, length N
        Whose heel struck.
    xi : ndarray, shape (N, 2)
        ``ξ`` ``(x, z)``, metres.
    signed_distance : ndarray, shape (N,)
        From ``ξ`` to the support polygon at that frame, metres, negative inside.
        Hof's margin of stability is its negative (positive when ξ is inside).
    """

    frames: np.ndarray
    times: np.ndarray
    feet: tuple[str, ...]
    xi: np.ndarray
    signed_distance: np.ndarray


def _support_height(pos_y: np.ndarray, contact: np.ndarray, fallback: np.ndarray) -> np.ndarray:
    """Mean height of the sole points in contact per frame; ``fallback`` where none is."""
    n = contact.sum(axis=-1)
    mean = np.where(contact, pos_y, 0.0).sum(axis=-1) / np.maximum(n, 1)
    return np.where(n > 0, mean, fallback)


@dataclass(frozen=True)
class _Events:
    """Gait events per foot, from a schedule (frames)."""

    feet: dict  # foot -> dict(runs=(starts, ends), hs=array, heel=int, members=list)
    T: int


def _events(skeleton: Skeleton, schedule: ContactSchedule) -> _Events:
    """Heel strikes, foot-contact runs and toe-offs per foot.

    Heel strike: the first frame of a heel contact run, at most one per contact run
    of the whole foot (the first), never frame 0 (the clip starting mid-stance).
    Toe off: the last frame of a foot's contact run (the last sole point to
    leave), never the clip's last frame. Events are at frames: the foot is on
    the ground over ``[t(first), t(last)]`` of each run.
    """
    sites = schedule.sites
    c = schedule.contact
    T = c.shape[0]
    feet = {}
    for foot, members in _feet(skeleton, sites, schedule.feet).items():
        heel = _heel_index(skeleton, sites, members)
        fs, fe = _runs(np.any(c[:, members], axis=-1))
        hs_starts, _ = _runs(c[:, heel])
        hs_starts = hs_starts[hs_starts > 0]
        if hs_starts.size and fs.size:
            run_of = np.searchsorted(fs, hs_starts, side="right") - 1
            _, first = np.unique(run_of, return_index=True)
            hs = hs_starts[first]
        else:
            hs = hs_starts
        feet[foot] = dict(runs=(fs, fe), hs=hs, heel=heel, members=list(members))
    return _Events(feet, T)


def capture_points(
    skeleton: Skeleton,
    clip: "Clip",
    schedule: ContactSchedule | None = None,
    ground: Ground | None = None,
    *,
    g: float = G,
) -> CapturePoints:
    """The extrapolated CoM ``ξ`` and its signed distance to the support polygon at each heel strike.

    Heel strikes are the starts of heel contact runs (see :func:`gait_figures`);
    ``l`` in ``ω = √(g / l)`` is the CoM height above the support height (the
    mean height of the sole points in contact); the velocity is a second-order
    finite difference over the clip's times.
    """
    ground = Ground() if ground is None else ground
    schedule = detect_contacts(skeleton, clip, ground) if schedule is None else schedule
    t = _times(clip)
    _check_schedule(skeleton, schedule, t.size)
    posed = _posed(skeleton, clip)
    com = posed.com
    vel = _velocity(t, com)
    pos = posed.sites(schedule.sites)
    support = posed.polygons(schedule)
    sh = _support_height(pos[..., 1], schedule.contact, ground.height(com))
    ev = _events(skeleton, schedule)
    pairs = sorted((int(f), foot) for foot, d in ev.feet.items() for f in d["hs"])
    frames = np.array([p[0] for p in pairs], dtype=np.int64)
    xi = capture_point(com[frames], vel[frames], g=g, height=com[frames, 1] - sh[frames]) if frames.size else np.zeros((0, 2))
    if frames.size:
        d = _signed_distance_batch(xi, support.vertices[frames], support.count[frames])
    else:
        d = np.zeros(0)
    return CapturePoints(frames, t[frames], tuple(p[1] for p in pairs), xi, d)


def balance_checks(
    skeleton: Skeleton,
    clip: "Clip",
    schedule: ContactSchedule | None = None,
    ground: Ground | None = None,
    *,
    g: float = G,
) -> Report:
    """Dynamic and static balance of the clip.

    Checks:

    * ``zmp.inside_fraction``: of the frames with at least one sole point in
      contact, the share whose multi-body ZMP (:func:`zmp_multibody`, on the
      plane at the support height: the mean height of the sole points in
      contact at that frame, which is the floor on flat ground and the tread on
      stairs; the ground under the CoM at frames without contact) is inside the
      support polygon or within 1 mm of it, ≥ 98 %; frames without contact
      (flight) are left out and counted;
    * ``zmp.max_outside``: the ZMP's largest distance outside the support
      polygon over those frames, ≤ 10 mm;
    * ``standing.com_inside``: at standing frames (every sole point of every foot
      in contact and the CoM's horizontal speed below 0.05 m/s) the CoM's ground
      projection inside the support polygon (within 1 mm): the largest signed
      distance, ≤ 1 mm; passes with no value when nothing stands.

    Figure (informative): ``capture_point_distance``, the signed distance of the
    extrapolated CoM to the support polygon at each heel strike (cm, negative
    inside; Hof's margin of stability is its negative), the minimum over strikes.
    """
    ground = Ground() if ground is None else ground
    schedule = detect_contacts(skeleton, clip, ground) if schedule is None else schedule
    t = _times(clip)
    T = t.size
    _check_schedule(skeleton, schedule, T)
    posed = _posed(skeleton, clip)
    com = posed.com
    pos = posed.sites(schedule.sites)
    c = schedule.contact
    support = posed.polygons(schedule)
    sh = _support_height(pos[..., 1], c, ground.height(com))
    zmp = zmp_multibody(skeleton, clip, g=g, ground_height=sh)
    d = support.signed_distance(zmp)
    has = support.count > 0
    n_flight = int(T - has.sum())
    checks = []
    flight = f"; {n_flight} frames without contact left out" if n_flight else ""
    if has.any():
        dd = d[has]
        frac = float(np.mean(dd <= ZMP_TOL))
        frames = np.flatnonzero(has)
        out_frames = frames[dd > ZMP_TOL]
        detail = f"{int(has.sum()) - out_frames.size} of {int(has.sum())} frames inside (±{ZMP_TOL * 1e3:g} mm){flight}"
        if out_frames.size:
            detail += f"; outside at frames {_frame_list(out_frames, 6)}"
        checks.append(_check("zmp.inside_fraction", frac * 100, ZMP_MIN_FRACTION * 100, "%", ">=", detail))
        k = int(np.argmax(dd))
        worst = max(0.0, float(dd[k]))
        checks.append(
            _check(
                "zmp.max_outside",
                worst * 1e3,
                ZMP_MAX_OUTSIDE * 1e3,
                "mm",
                detail=f"worst frame {frames[k]}: ZMP ({_r(zmp[frames[k], 0], 3):.3f}, {_r(zmp[frames[k], 1], 3):.3f}) m, "
                f"{_r(abs(dd[k]) * 1e3, 1):.1f} mm {'outside' if dd[k] > 0 else 'inside'} the support polygon "
                f"({support.count[frames[k]]} vertices)",
            )
        )
    else:
        checks.append(Check("zmp.inside_fraction", None, ZMP_MIN_FRACTION * 100, "%", False, "no frame has a contact", ">="))
        checks.append(Check("zmp.max_outside", None, ZMP_MAX_OUTSIDE * 1e3, "mm", False, "no frame has a contact"))

    speed = np.linalg.norm(_velocity(t, com[:, [0, 2]]), axis=-1)
    standing = np.all(c, axis=-1) & (speed < STANDING_SPEED)
    if standing.any():
        ds = support.signed_distance(com)[standing]
        k = int(np.argmax(ds))
        f = int(np.flatnonzero(standing)[k])
        checks.append(
            _check(
                "standing.com_inside",
                float(ds[k]) * 1e3,
                ZMP_TOL * 1e3,
                "mm",
                detail=f"{int(standing.sum())} standing frames; worst at frame {f} (negative: inside)",
            )
        )
    else:
        checks.append(_check("standing.com_inside", None, ZMP_TOL * 1e3, "mm", detail="no standing frames"))

    cp = capture_points(skeleton, clip, schedule, ground, g=g)
    figs = []
    if cp.frames.size:
        k = int(np.argmin(cp.signed_distance))
        xi_txt = "; ".join(
            f"{foot} f{fr}: ξ=({x:.3f}, {z:.3f}) d={dist * 100:.1f}"
            for foot, fr, (x, z), dist in zip(cp.feet, cp.frames, cp.xi, cp.signed_distance)
        )
        figs.append(
            Figure(
                "capture_point_distance",
                float(cp.signed_distance[k]) * 100,
                "cm",
                "negative: inside (Hof 2005)",
                detail=f"min over {cp.frames.size} heel strikes (frame {cp.frames[k]}); {xi_txt}",
                samples=tuple(cp.signed_distance * 100),
                source="REFERENCE.md §5 (Hof 2005)",
            )
        )
    notes = (f"{n_flight} frames without any contact were left out of the ZMP checks",) if n_flight else ()
    return Report(tuple(checks), tuple(figs), notes)


# ============================================================================ gait


@dataclass(frozen=True)
class GaitNorm:
    """A normal-gait figure: what it is, its published value, the band it is judged by."""

    key: str
    quantity: str
    unit: str
    normal: str
    band: tuple[float | None, float | None] | None
    hard: bool
    source: str


_REF4 = "REFERENCE.md §4 (normal adult walking at comfortable speed)"
_HARD = "the walking generator's hard limit (brief), on REFERENCE.md §4"

#: The bands figures are shown against. ``hard`` bands fail a :class:`Report`; the
#: others are informative (a real subject's brisk walk may sit outside them).
NORMAL_GAIT: tuple[GaitNorm, ...] = (
    GaitNorm("cadence", "cadence", "steps/min", "≈117 (90–125)", (90.0, 125.0), False, _REF4),
    GaitNorm("step_length", "step length", "m", "≈0.41 H (0.79 m men, 0.66 m women)", None, False, _REF4),
    GaitNorm("step_length_per_stature", "step length / stature", "H", "≈0.41", None, False, _REF4),
    GaitNorm("step_width", "step width (heel centres)", "cm", "7–10", (7.0, 10.0), False, _REF4),
    GaitNorm("speed", "walking speed", "m/s", "1.2–1.4", (1.2, 1.4), False, _REF4),
    GaitNorm("stance_fraction", "stance, share of the gait cycle", "%", "60", None, False, _REF4),
    GaitNorm("double_support_fraction", "double support, share of the cycle", "%", "≈20 (two ≈10 % periods)", None, False, _REF4),
    GaitNorm("knee_at_heel_strike", "knee flexion at heel strike", "deg", "≈0–5", (0.0, 5.0), False, _REF4),
    GaitNorm("knee_peak_loading", "knee flexion peak, first half of stance", "deg", "15–20", (15.0, 20.0), False, _REF4),
    GaitNorm("knee_at_toe_off", "knee flexion at toe off", "deg", "≈40", None, False, _REF4),
    GaitNorm("knee_peak_swing", "knee flexion peak in swing", "deg", "60–70 (hard: 55–70)", (55.0, 70.0), True, _HARD),
    GaitNorm("hip_at_heel_strike", "hip flexion at heel strike", "deg", "20–30", (20.0, 30.0), False, _REF4),
    GaitNorm("hip_peak_extension", "hip extension peak", "deg", "≈10 (at ≈50 %)", None, False, _REF4),
    GaitNorm("hip_range", "hip sagittal range per cycle", "deg", "40–45", (40.0, 45.0), False, _REF4),
    GaitNorm("ankle_range", "ankle sagittal range per cycle", "deg", "≈30", None, False, _REF4),
    GaitNorm("ankle_peak_dorsiflexion", "ankle dorsiflexion peak in stance", "deg", "5–10", (5.0, 10.0), False, _REF4),
    GaitNorm("ankle_plantarflexion_at_toe_off", "ankle plantarflexion at toe off", "deg", "20–25", (20.0, 25.0), False, _REF4),
    GaitNorm("toe_peak_dorsiflexion", "toe (MTP) dorsiflexion peak, push-off", "deg", "55–65", (55.0, 65.0), False, _REF4),
    GaitNorm("com_vertical_excursion", "vertical CoM excursion per stride", "cm", "≈4.6", None, False, _REF4),
    GaitNorm("com_lateral_excursion", "lateral CoM excursion per stride", "cm", "≈3–5", (3.0, 5.0), False, _REF4),
    GaitNorm("min_toe_clearance", "minimum toe clearance, mid swing", "cm", "1.1–1.9 (hard: ≥ 1)", (1.0, None), True, _HARD),
)
_NORMS = {n.key: n for n in NORMAL_GAIT}

#: Joint (or site) names gait_figures looks for, H-Anim 2.0; a tuple lists candidates in order.
DEFAULT_JOINTS: dict[str, str | tuple[str, ...]] = {
    "l_hip": "l_hip",
    "r_hip": "r_hip",
    "l_knee": "l_knee",
    "r_knee": "r_knee",
    "l_ankle": ("l_talocrural", "l_ankle"),
    "r_ankle": ("r_talocrural", "r_ankle"),
    "l_toe": ("l_metatarsophalangeal", "l_tarsometatarsal"),
    "r_toe": ("r_metatarsophalangeal", "r_tarsometatarsal"),
    "l_toe_tip": ("l_toe_tip", "l_tarsal_interphalangeal"),
    "r_toe_tip": ("r_toe_tip", "r_tarsal_interphalangeal"),
    "pelvis": ("sacroiliac", "humanoid_root", "HumanoidRoot"),
    "neck": ("vt1", "vc7", "vc4", "skullbase"),
}

#: The CMU / MotionBuilder-style names of the cgspeed BVH conversion; pass as ``joints=``.
CMU_JOINTS: dict[str, str | tuple[str, ...]] = {
    "l_hip": "LeftUpLeg",
    "r_hip": "RightUpLeg",
    "l_knee": "LeftLeg",
    "r_knee": "RightLeg",
    "l_ankle": "LeftFoot",
    "r_ankle": "RightFoot",
    "l_toe": "LeftToeBase",
    "r_toe": "RightToeBase",
    "l_toe_tip": ("LeftToeBase_end", "l_toe_tip"),
    "r_toe_tip": ("RightToeBase_end", "r_toe_tip"),
    "pelvis": "Hips",
    "neck": "Neck",
}

_REQUIRED_KEYS = ("l_hip", "r_hip", "l_knee", "r_knee", "l_ankle", "r_ankle", "l_toe", "r_toe")


@dataclass(frozen=True, eq=False)
class GaitAnalysis:
    """What :func:`gait_figures` measured.

    Attributes
    ----------
    angles : dict of str to ndarray, shape (T,)
        Radians over time: ``l_hip``, ``l_knee``, ``l_ankle`` (and ``l_toe`` when
        a toe tip is known), same with ``r_``; definitions in :func:`gait_figures`.
    direction : ndarray, shape (T, 2)
        The unit walking direction ``(x, z)`` whose sagittal plane the angles use.
    heel_strikes : dict of str to ndarray of int
        Frames, per foot.
    toe_offs : dict of str to ndarray of int
        Frames, per foot.
    figures : tuple of Figure
    checks : tuple of Check
    """

    angles: dict
    direction: np.ndarray
    heel_strikes: dict
    toe_offs: dict
    figures: tuple[Figure, ...]
    checks: tuple[Check, ...]

    @property
    def report(self) -> Report:
        return Report(self.checks, self.figures)

    def figure(self, name: str) -> Figure:
        return self.report.figure(name)


def _resolve(skeleton: Skeleton, key: str, spec) -> tuple[str, int | Site] | None:
    cands = (spec,) if isinstance(spec, str) else tuple(spec or ())
    site_names = {s.name: s for s in skeleton.sites}
    for name in cands:
        if name in skeleton:
            return name, skeleton.index(name)
        if name in site_names:
            return name, site_names[name]
    return None


def _point(skeleton, world_rot, world_pos, ref) -> np.ndarray:
    if isinstance(ref, Site):
        return skeleton.site_positions(world_rot, world_pos, [ref])[..., 0, :]
    return world_pos[..., ref, :]


def _facing(l_hip, r_hip) -> np.ndarray:
    """Horizontal forward direction ``left × up`` from the hip joints, ``(..., 2)``; +Z if undefined."""
    lr = l_hip - r_hip
    f = np.stack((-lr[..., 2], lr[..., 0]), axis=-1)  # (l - r) × ŷ in (x, z)
    n = np.linalg.norm(f, axis=-1, keepdims=True)
    return np.where(n > 1e-9, f / np.where(n > 0, n, 1.0), np.array([0.0, 1.0]))


def _sag(v, d) -> np.ndarray:
    """Sagittal coordinates (along the walking direction, up) of vectors ``v (..., 3)``."""
    return np.stack((v[..., 0] * d[..., 0] + v[..., 2] * d[..., 1], v[..., 1]), axis=-1)


def _from_down(v2) -> np.ndarray:
    return np.arctan2(v2[..., 0], -v2[..., 1])


def _angle2(u2, v2) -> np.ndarray:
    """Signed angle from ``u`` to ``v`` in the sagittal plane (forward, up), counter-clockwise positive."""
    return np.arctan2(_cross2(u2, v2), np.sum(u2 * v2, axis=-1))


def _wrap(a):
    return (a + np.pi) % (2 * np.pi) - np.pi


def _chord_detrend(y: np.ndarray, t: np.ndarray) -> np.ndarray:
    """Remove the straight line joining the first and last samples.

    A stride starts and ends at the same phase, so this removes drift (stairs, a
    diagonal line of progression) without biasing a periodic excursion, which a
    least-squares line over one period would.
    """
    if t.size < 2:
        return y - y[0]
    u = (t - t[0]) / (t[-1] - t[0])
    return y - (y[0] + u * (y[-1] - y[0]))


def _windows(t: np.ndarray, lo, hi) -> tuple[np.ndarray, np.ndarray]:
    """Frame ranges ``[start, stop)`` of ``lo <= t <= hi`` (to a nanosecond-scale tolerance),
    for many windows at once; ``t`` is increasing."""
    lo, hi = np.asarray(lo, dtype=np.float64), np.asarray(hi, dtype=np.float64)
    eps = 1e-9 * np.maximum(1.0, np.abs(hi))
    return np.searchsorted(t, lo - eps, side="left"), np.searchsorted(t, hi + eps, side="right")


def _reduce_ranges(op, v: np.ndarray, start, stop) -> np.ndarray:
    """``op.reduce(v[start[i]:stop[i]])`` for every ``i`` (ranges non-empty; they may overlap)."""
    start = np.asarray(start, dtype=np.int64)
    if start.size == 0:
        return np.zeros(0)
    idx = np.empty(2 * start.size, dtype=np.int64)
    idx[0::2], idx[1::2] = start, stop
    return op.reduceat(np.append(v, v[-1:]), idx)[0::2]


def _chord_ptp(y: np.ndarray, t: np.ndarray, a, b, across=None) -> np.ndarray:
    """Peak-to-peak of ``y`` over each frame range ``[a_i, b_i]`` after :func:`_chord_detrend`.

    With ``across (n, 2)``, ``y (T, 2)`` is (x, z) and the signal is its component across
    the unit direction ``across[i]`` (``x d_z − z d_x``).
    """
    lengths = b - a + 1
    owner = np.repeat(np.arange(a.size), lengths)
    idx = np.arange(lengths.sum()) - np.repeat(np.cumsum(lengths) - lengths, lengths) + a[owner]
    if across is None:
        v = y[idx]
    else:
        v = y[idx, 0] * across[owner, 1] - y[idx, 1] * across[owner, 0]
    v0, v1 = v[np.cumsum(lengths) - lengths], v[np.cumsum(lengths) - 1]
    u = (t[idx] - t[a][owner]) / (t[b] - t[a])[owner]
    det = v - (v0[owner] + u * (v1 - v0)[owner])
    starts = np.cumsum(lengths) - lengths
    return np.maximum.reduceat(det, starts) - np.minimum.reduceat(det, starts)


def _mean(v) -> float | None:
    v = [x for x in v if x is not None and math.isfinite(x)]
    return float(np.mean(v)) if v else None


def gait_figures(
    skeleton: Skeleton,
    clip: "Clip",
    schedule: ContactSchedule | None = None,
    ground: Ground | None = None,
    *,
    joints: Mapping[str, str | Sequence[str]] | None = None,
) -> GaitAnalysis:
    """Gait events, joint angles and the figures of normal walking (REFERENCE §4).

    Events (from the schedule): heel strike = first frame of a heel's contact
    run (one per contact of the foot, never frame 0); toe off = last frame of a
    foot's contact run (the last sole point to leave, never the last frame); a
    gait cycle runs from a heel strike to the same foot's next; a swing from a
    toe off to the foot's next first contact.

    Angles, per frame, in the sagittal plane of the walking direction (the CoM's
    displacement over a 1 s window, about a stride, so the sway cancels; the
    hips' facing direction when that is slower than 0.1 m/s):

    * knee flexion: 180° − the hip–knee–ankle angle (3-D, unsigned);
    * hip flexion: signed angle of the thigh (hip → knee) against the trunk axis
      (pelvis → neck; vertical without them), flexion (thigh forward) positive;
    * ankle: signed angle between the shank (ankle → knee) and the foot (ankle →
      toe/ball) minus its value in the rest pose, dorsiflexion positive;
    * toe (MTP): the foot-to-toe (ball → toe tip) angle minus rest, dorsiflexion
      positive, when a toe tip joint or site is known.

    Figures (each beside its band in :data:`NORMAL_GAIT`; means over cycles,
    steps or swings, per-item values in ``Figure.samples``): cadence (60 / mean
    step time), step length (successive opposite heel strikes' heel sites,
    along the step's direction of the CoM) and width (across it), speed (CoM
    chord per step over step time), stance and double-support shares of the
    cycle, knee at heel strike / loading peak (first half of stance) / at toe off
    / peak in swing, hip at heel strike / peak extension / range, ankle range /
    dorsiflexion peak in stance / plantarflexion at toe off, toe dorsiflexion
    peak in the second half of stance, vertical and lateral CoM excursion per
    cycle (peak-to-peak after removing the chord line, lateral across the
    cycle's direction), and minimum toe clearance: per swing, the lowest height
    above the ground of the foot's non-heel sole points (balls, toe tip) in the
    middle of the swing (25–75 % of its time); the figure is the smallest over
    swings (hard: ≥ 1 cm). Knee peak swing flexion (55–70°, mean over swings) and
    toe clearance are the hard bands; the others are informative.

    Check ``swing.ground_clearance``: no sole point of a swinging foot at or
    below the ground (height ≤ 0) outside the first and last 10 % of the swing.

    The CoM comes from the segment masses, or is the pelvis joint when the
    skeleton has none (said in the figures' detail).

    Parameters
    ----------
    skeleton : Skeleton
    clip : Clip
    schedule : ContactSchedule, optional
        :func:`detect_contacts` if omitted.
    ground : Ground, optional
    joints : mapping, optional
        Overrides of :data:`DEFAULT_JOINTS` (keys ``l_hip``, ``l_knee``,
        ``l_ankle``, ``l_toe``, ``l_toe_tip``, the ``r_`` ones, ``pelvis``,
        ``neck``), joint or site names; e.g. :data:`CMU_JOINTS`.
    """
    ground = Ground() if ground is None else ground
    schedule = detect_contacts(skeleton, clip, ground) if schedule is None else schedule
    t = _times(clip)
    T = t.size
    _check_schedule(skeleton, schedule, T)
    spec = dict(DEFAULT_JOINTS)
    if joints is not None:
        unknown = set(joints) - set(DEFAULT_JOINTS)
        if unknown:
            raise ValueError(f"unknown joints keys {sorted(unknown)}; valid keys: {', '.join(DEFAULT_JOINTS)}")
        spec.update(joints)
    ref = {}
    for key, val in spec.items():
        r = _resolve(skeleton, key, val)
        if r is None and key in _REQUIRED_KEYS:
            cands = (val,) if isinstance(val, str) else tuple(val)
            raise UnknownJointError(cands[0], list(skeleton.names) + [s.name for s in skeleton.sites])
        ref[key] = r
    posed = _posed(skeleton, clip)
    world_rot, world_pos = posed.world
    P = {k: _point(skeleton, world_rot, world_pos, r[1]) for k, r in ref.items() if r is not None}
    rest_rot, rest_pos = skeleton.rest_pose()
    R = {k: _point(skeleton, rest_rot, rest_pos, r[1]) for k, r in ref.items() if r is not None}
    notes = []
    if skeleton.total_mass > 0:
        com = posed.com
        com_name = "CoM"
    else:
        com = P["pelvis"] if "pelvis" in P else world_pos[:, 0]
        com_name = "pelvis (no segment masses)"
        notes.append("no segment masses: the pelvis stands in for the CoM")

    # walking direction per frame
    eps = 1e-9 * max(1.0, float(np.abs(t).max()))  # frame times k / fps must not fall out by rounding
    lo = np.searchsorted(t, t - _DIRECTION_WINDOW / 2 - eps, side="left")
    hi = np.searchsorted(t, t + _DIRECTION_WINDOW / 2 + eps, side="right") - 1
    disp = com[hi][:, [0, 2]] - com[lo][:, [0, 2]]
    dur = np.maximum(t[hi] - t[lo], 1e-12)
    dn = np.linalg.norm(disp, axis=-1)
    facing = _facing(P["l_hip"], P["r_hip"])
    moving = (dn / dur > _WALK_SPEED)[:, None]
    direction = np.where(moving, disp / np.where(dn > 0, dn, 1.0)[:, None], facing)
    rest_dir = _facing(R["l_hip"], R["r_hip"])

    up = np.array([0.0, 1.0, 0.0])
    if "pelvis" in P and "neck" in P:
        trunk_down = P["pelvis"] - P["neck"]
    else:
        trunk_down = np.broadcast_to(-up, (T, 3))
    trunk_angle = _from_down(_sag(trunk_down, direction))
    angles = {}
    for s in ("l", "r"):
        # knee: 180° − the hip–knee–ankle angle; hip: the thigh against the trunk; ankle and toe:
        # the foot-to-shank and foot-to-toe angles against their rest values (all sagittal
        # but the knee's), per frame in one compiled pass
        rest_theta = _angle2(_sag(R[f"{s}_toe"] - R[f"{s}_ankle"], rest_dir), _sag(R[f"{s}_knee"] - R[f"{s}_ankle"], rest_dir))
        tip = P.get(f"{s}_toe_tip")
        rest_phi = 0.0 if tip is None else _angle2(_sag(R[f"{s}_toe"] - R[f"{s}_ankle"], rest_dir), _sag(R[f"{s}_toe_tip"] - R[f"{s}_toe"], rest_dir))
        a = kernels.sagittal_leg_angles(P[f"{s}_hip"], P[f"{s}_knee"], P[f"{s}_ankle"], P[f"{s}_toe"], tip, direction,
                                        trunk_angle, float(rest_theta), float(rest_phi))
        angles[f"{s}_knee"], angles[f"{s}_hip"], angles[f"{s}_ankle"] = a[:, 0].copy(), a[:, 1].copy(), a[:, 2].copy()
        if tip is not None:
            angles[f"{s}_toe"] = a[:, 3].copy()

    # events, and which foot is which leg
    ev = _events(skeleton, schedule)
    sites = schedule.sites
    side_of_foot = {}
    for foot, d in ev.feet.items():
        chain = set(skeleton.chain(skeleton.site(sites[d["members"][0]]).joint))
        for s in ("l", "r"):
            r = ref[f"{s}_knee"][1]
            if isinstance(r, int) and r in chain:
                side_of_foot[foot] = s
        if foot not in side_of_foot and foot in ("left", "right"):
            side_of_foot[foot] = foot[0]
    if sorted(side_of_foot.values()) != ["l", "r"] or len(ev.feet) != 2:
        raise HumanoidError(
            f"gait figures need two feet, one per leg; found feet {sorted(ev.feet)} matched to legs {side_of_foot}"
        )

    pos = posed.sites(sites)
    h = _above(ground, pos)
    deg = 180.0 / np.pi
    samples: dict[str, list] = {k: [] for k in _NORMS}
    details: dict[str, str] = {}
    swing_min: list[tuple[float, str, int]] = []  # the lowest swings' lowest points
    n_swings = 0
    hs_all, to_all = {}, {}
    for foot, d in ev.feet.items():
        s = side_of_foot[foot]
        knee, hip, ank = angles[f"{s}_knee"] * deg, angles[f"{s}_hip"] * deg, angles[f"{s}_ankle"] * deg
        toe_ang = angles.get(f"{s}_toe")
        fs, fe = d["runs"]
        hs = d["hs"]
        to = fe[fe < T - 1]
        hs_all[foot], to_all[foot] = hs, to
        # intervals with both feet on the ground: this foot's contact runs against the other's
        os_, oe = ev.feet[[o for o in ev.feet if o != foot][0]]["runs"]
        lo_b, hi_b = np.maximum.outer(t[fs], t[os_]), np.minimum.outer(t[fe], t[oe])
        both = (lo_b[hi_b > lo_b], hi_b[hi_b > lo_b])
        samples["knee_at_heel_strike"] += knee[hs].tolist()
        samples["hip_at_heel_strike"] += hip[hs].tolist()
        samples["knee_at_toe_off"] += knee[to].tolist()
        samples["ankle_plantarflexion_at_toe_off"] += (-ank[to]).tolist()
        # stances beginning at a heel strike (and ending before the clip does)
        e = fe[np.searchsorted(fs, hs, side="right") - 1]
        f0, e = hs[e < T - 1], e[e < T - 1]
        mid_t = t[f0] + 0.5 * (t[e] - t[f0])
        samples["knee_peak_loading"] += _reduce_ranges(np.maximum, knee, *_windows(t, t[f0], mid_t)).tolist()
        samples["ankle_peak_dorsiflexion"] += _reduce_ranges(np.maximum, ank, f0, e + 1).tolist()
        if toe_ang is not None:
            samples["toe_peak_dorsiflexion"] += (_reduce_ranges(np.maximum, toe_ang, *_windows(t, mid_t, t[e])) * deg).tolist()
        # gait cycles of this foot: heel strike to heel strike
        a, b = hs[:-1], hs[1:]
        e = fe[np.searchsorted(fs, a, side="right") - 1]
        dur_c = t[b] - t[a]
        samples["stance_fraction"] += (100.0 * (t[e] - t[a]) / dur_c)[e < b].tolist()
        lo_h, hi_h = _reduce_ranges(np.minimum, hip, a, b + 1), _reduce_ranges(np.maximum, hip, a, b + 1)
        samples["hip_range"] += (hi_h - lo_h).tolist()
        samples["hip_peak_extension"] += (-lo_h).tolist()
        samples["ankle_range"] += (_reduce_ranges(np.maximum, ank, a, b + 1) - _reduce_ranges(np.minimum, ank, a, b + 1)).tolist()
        samples["com_vertical_excursion"] += (_chord_ptp(com[:, 1], t, a, b) * 100).tolist()
        dirc = com[b][:, [0, 2]] - com[a][:, [0, 2]]
        n_dir = np.sqrt(np.sum(dirc * dirc, axis=-1))
        moved = n_dir > 1e-6
        if moved.any():
            d_u = dirc[moved] / n_dir[moved, None]
            samples["com_lateral_excursion"] += (_chord_ptp(com[:, [0, 2]], t, a[moved], b[moved], across=d_u) * 100).tolist()
        # double support: both feet on the ground, as closed time intervals [first, last]
        ds = np.maximum(np.minimum(both[1], t[b][:, None]) - np.maximum(both[0], t[a][:, None]), 0.0).sum(axis=-1)
        samples["double_support_fraction"] += (100.0 * ds / dur_c).tolist()
        # swings: from each toe off to the next first contact of this foot
        members = d["members"]
        non_heel = [m for m in members if "heel" not in sites[m].lower() and m != d["heel"]] or members
        a, b = fe[:-1], fs[1:]
        S = t[b] - t[a]
        lo, hi = _windows(t, t[a] + 0.25 * S, t[a] + 0.75 * S)
        for i in np.flatnonzero(lo >= hi):  # a swing shorter than a frame: its nearest frame
            lo[i] = int(np.argmin(np.abs(t - (t[a[i]] + 0.5 * S[i]))))
            hi[i] = lo[i] + 1
        samples["min_toe_clearance"] += (_reduce_ranges(np.minimum, h[:, non_heel].min(axis=-1), lo, hi) * 100).tolist()
        samples["knee_peak_swing"] += _reduce_ranges(np.maximum, knee, a, b + 1).tolist()
        lo, hi = _windows(t, t[a] + 0.1 * S, t[b] - 0.1 * S)
        inner = lo < hi
        if inner.any():
            lowest = _reduce_ranges(np.minimum, h[:, members].min(axis=-1), lo[inner], hi[inner])
            n_swings += int(inner.sum())
            for i in np.flatnonzero(lowest == lowest.min()):  # where (and which point) for the report
                lo_i, hi_i = lo[inner][i], hi[inner][i]
                hm = h[lo_i:hi_i][:, members]
                f, m = np.unravel_index(int(np.argmin(hm)), hm.shape)
                swing_min.append((float(hm[f, m]), sites[members[m]], int(lo_i + f)))

    # steps: successive heel strikes of opposite feet. The line of progression of a step
    # a → b is the stride of foot a that spans it (a's heel at this strike and at its
    # next), else b's stride that ends with it, else the smoothed walking direction: a
    # CoM-based direction per step would tilt with the lateral sway.
    strikes = sorted((int(f), foot) for foot, hs in hs_all.items() for f in hs)
    heel_xz = {foot: pos[:, ev.feet[foot]["heel"]][:, [0, 2]] for foot in ev.feet}
    pairs = [(f0, a, f1, b) for (f0, a), (f1, b) in zip(strikes[:-1], strikes[1:]) if a != b]
    step_t, step_len, step_wid, step_chord = [], [], [], []
    if pairs:  # (all steps at once)
        f0, f1 = np.array([p[0] for p in pairs]), np.array([p[2] for p in pairs])
        first, second = np.array([p[1] for p in pairs]), np.array([p[3] for p in pairs])
        mid = direction[(f0 + f1) // 2]
        ha, hb, line = np.empty((f0.size, 2)), np.empty((f0.size, 2)), mid.copy()
        for foot in ev.feet:
            ha[first == foot] = heel_xz[foot][f0[first == foot]]
            hb[second == foot] = heel_xz[foot][f1[second == foot]]
        for foot in ev.feet:  # else b's stride that ends with the step (a's, below, wins)
            hs = hs_all[foot]
            prv = np.searchsorted(hs, f0, side="left") - 1
            use = (second == foot) & (prv >= 0)
            line[use] = hb[use] - heel_xz[foot][hs[prv[use]]]
        for foot in ev.feet:  # a's stride that spans the step
            hs = hs_all[foot]
            nxt = np.searchsorted(hs, f1, side="right")
            use = (first == foot) & (nxt < hs.size)
            line[use] = heel_xz[foot][hs[nxt[use]]] - ha[use]
        nl = np.sqrt(np.sum(line * line, axis=-1))
        ok = nl > 1e-9
        dirs = np.where(ok[:, None], line / np.where(ok, nl, 1.0)[:, None], mid)
        dh = hb - ha
        chord = com[f1][:, [0, 2]] - com[f0][:, [0, 2]]
        step_t = (t[f1] - t[f0]).tolist()
        step_len = np.sum(dh * dirs, axis=-1).tolist()
        step_wid = (np.abs(_cross2(dirs, dh)) * 100).tolist()
        step_chord = np.sqrt(np.sum(chord * chord, axis=-1)).tolist()
    if step_t:
        samples["cadence"] = [60.0 / x for x in step_t]
        samples["step_length"] = step_len
        samples["step_width"] = step_wid
        samples["speed"] = [c_ / dt_ for c_, dt_ in zip(step_chord, step_t)]
    stature = skeleton.meta.get("stature") if isinstance(skeleton.meta, Mapping) else None
    if stature is None:
        # hip height is 0.530 H (Drillis & Contini, REFERENCE §2), measured above the lowest sole site at rest
        rest_soles = skeleton.site_positions(rest_rot, rest_pos, sites)
        hip_h = 0.5 * (R["l_hip"][1] + R["r_hip"][1]) - rest_soles[:, 1].min()
        stature = hip_h / 0.530 if hip_h > 0 else None
        est = "estimated from the rest hip height (0.530 H)"
    else:
        est = "skeleton.meta['stature']"
    if stature and step_len:
        samples["step_length_per_stature"] = [x / float(stature) for x in step_len]
        details["step_length_per_stature"] = f"stature {float(stature):.3f} m, {est}"

    figures = []
    for norm in NORMAL_GAIT:
        vals = samples[norm.key]
        if norm.key == "min_toe_clearance":
            value = min(vals) if vals else None
            det = f"smallest of {len(vals)} swings" + (f" (mean {np.mean(vals):.2f} cm)" if vals else "")
        elif norm.key == "cadence":
            value = 60.0 / float(np.mean(step_t)) if step_t else None
            det = f"{len(step_t)} steps, mean step time {np.mean(step_t):.3f} s" if step_t else "no complete step"
        elif norm.key == "speed":
            value = float(np.sum(step_chord) / np.sum(step_t)) if step_t else None
            det = f"{com_name} over {len(step_t)} steps" if step_t else "no complete step"
        else:
            value = _mean(vals)
            det = f"mean of {len(vals)}" if vals else "not measurable in this clip"
        if norm.key in ("com_vertical_excursion", "com_lateral_excursion"):
            det += f"; {com_name}"
        if norm.key in details:
            det += f"; {details[norm.key]}"
        if norm.key == "toe_peak_dorsiflexion" and not vals:
            det = "no toe tip known (joints 'l_toe_tip'/'r_toe_tip')"
        figures.append(
            Figure(
                norm.key,
                value,
                norm.unit,
                norm.normal,
                band=norm.band,
                hard=norm.hard,
                passed=_in_band(_num(value), norm.band),
                detail=det,
                samples=tuple(vals),
                source=norm.source,
            )
        )

    if swing_min:
        v, sname, f = min(swing_min)
        chk = _check(
            "swing.ground_clearance",
            v * 1e3,
            0.0,
            "mm",
            ">",
            f"lowest sole point of a swinging foot between 10 % and 90 % of its swing: {sname} at frame {f} "
            f"({n_swings} swings)",
        )
    else:
        chk = _check("swing.ground_clearance", None, 0.0, "mm", ">", "no complete swing")
    return GaitAnalysis(
        angles=angles,
        direction=direction,
        heel_strikes=hs_all,
        toe_offs=to_all,
        figures=tuple(figures),
        checks=(chk,),
    )


# ============================================================================ everything


def evaluate(
    skeleton: Skeleton,
    clip: "Clip",
    *,
    schedule: ContactSchedule | None = None,
    ground: Ground | None = None,
    g: float = G,
    joints: Mapping[str, str | Sequence[str]] | None = None,
) -> Report:
    """Every check and figure of this module on one clip.

    Parameters
    ----------
    skeleton : Skeleton
        The skeleton to pose (it may carry more sites than ``clip.skeleton``,
        e.g. sole sites added for a file from elsewhere; the joints must match).
    clip : Clip
    schedule : ContactSchedule, optional
        The planned contacts; :func:`detect_contacts` (documented defaults) if omitted.
    ground : Ground, optional
        Flat at 0 by default.
    g : float
        Gravity, m/s².
    joints : mapping, optional
        Joint names for :func:`gait_figures`.

    Returns
    -------
    Report
        :func:`contact_checks`, :func:`balance_checks` (skipped, with a note,
        when the skeleton has no segment masses) and :func:`gait_figures`
        (skipped, with a note, when the clip has no two-footed gait to measure).
    """
    ground = Ground() if ground is None else ground
    _SHARED[id(clip)] = _Posed(skeleton, clip)  # one posing for all the checks below
    try:
        return _evaluate(skeleton, clip, schedule, ground, g, joints)
    finally:
        _SHARED.pop(id(clip), None)


def _evaluate(skeleton, clip, schedule, ground, g, joints) -> Report:
    notes = []
    if schedule is None:
        schedule = detect_contacts(skeleton, clip, ground)
        notes.append("contacts detected from the motion (height ≤ 10 mm, horizontal speed < 0.15 m/s, runs ≥ 3 frames)")
    report = Report(notes=tuple(notes)) + contact_checks(skeleton, clip, schedule, ground)
    if skeleton.total_mass > 0:
        report = report + balance_checks(skeleton, clip, schedule, ground, g=g)
    else:
        report = report + Report(notes=("no segment masses: the balance checks (ZMP, CoM, capture point) were skipped",))
    try:
        gait = gait_figures(skeleton, clip, schedule, ground, joints=joints)
    except HumanoidError as exc:  # e.g. not two feet, or joints the rig does not have
        report = report + Report(notes=(f"gait figures skipped: {exc}",))
    else:
        report = report + gait.report
    return report
