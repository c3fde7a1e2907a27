"""Foot contacts: the contact schedule, contacts read off a motion, the checks of planted feet.

A *foot* is a group of sole sites (``Site.kind == "sole"``). Sites are grouped by the leg they
hang from: the child of the sole sites' lowest common ancestor (the pelvis) on each site's
chain, e.g. ``l_hip`` or ``LHipJoint``; a group is called ``"left"`` / ``"right"`` when that
joint's name says so (:func:`humanoid.hanim.side_of`), else by the joint's name. A foot's
*heel* is its site whose name contains ``heel``, else the site on the joint nearest the root.
:class:`ContactSchedule` may name its feet explicitly instead.

Everything measures the clip the user gets (:class:`~humanoid.posed.PosedClip`), never a
plan: a generator passes the contact schedule it planned, a file from elsewhere gets one from
:func:`detect_contacts`, and the same checks run on both.
"""

from __future__ import annotations

from dataclasses import dataclass
from types import MappingProxyType
from typing import Mapping, Sequence

import numpy as np

from . import compiled, hanim
from .errors import HumanoidError
from .geometry import convex_overlap, runs, support_polygon
from .ground import Ground, heights_above
from .posed import PosedClip
from .report import Check, Figure, Report, frame_list, rounded
from .skeleton import Site, Skeleton

__all__ = [
    "CONTACT_HEIGHT_TOL",
    "DRIFT_TOL",
    "PENETRATION_TOL",
    "FEET_OVERLAP_TOL",
    "MissingSitesError",
    "ContactSchedule",
    "group_feet",
    "heel_of",
    "sole_sites",
    "check_schedule",
    "detect_contacts",
    "contact_checks",
    "GaitEvents",
    "gait_events",
]

#: A sole point in contact must be within this of the ground under it (m).
CONTACT_HEIGHT_TOL = 0.002
#: Horizontal drift of a sole point during one contact run, at most (m).
DRIFT_TOL = 0.002
#: No joint or site may be further below the ground than this (m).
PENETRATION_TOL = 0.002
#: How far one foot may pass into the other, at most (m): the sole outlines' own rounding.
FEET_OVERLAP_TOL = 0.001
_FEET_APART = 0.01  # m: outlines' bounding boxes further apart than this are not tested (they cannot overlap)
_FEET_CHUNK = 1 << 15  # frames at a time: the overlap test's tables stay small on any clip

# The field's foot-skating measure (REFERENCE §7): a foot point below 5 cm that moves
# more than 2.5 cm between frames. It is usually quoted for 20 fps data (HumanML3D),
# where 2.5 cm per frame is 0.5 m/s; the speed form applies 0.5 m/s at any frame rate.
_SKATE_HEIGHT = 0.05
_SKATE_STEP = 0.025
_SKATE_SPEED = 0.5


class MissingSitesError(HumanoidError):
    """The skeleton lacks the sole sites (``Site.kind == "sole"``) a contact measure needs."""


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



def group_feet(skeleton: Skeleton, sites: Sequence[str], explicit=None) -> dict[str, list[int]]:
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
    sides = {leg: hanim.side_of(leg) for leg in groups}
    labels = list(sides.values())
    use_sides = None not in labels and len(set(labels)) == len(labels)
    return {(sides[leg] if use_sides else leg): idx for leg, idx in groups.items()}


def heel_of(skeleton: Skeleton, sites: Sequence[str], members: Sequence[int]) -> int:
    """The index (into ``sites``) of a foot's heel among its ``members`` (see the module docstring)."""
    heels = [k for k in members if "heel" in sites[k].lower()]
    if heels:  # "l_heel" before "l_heel_medial"
        return min(heels, key=lambda k: (len(sites[k]), k))
    depth = [len(skeleton.chain(skeleton.site(sites[k]).joint)) for k in members]
    return members[int(np.argmin(depth))]



def _debounce(mask: np.ndarray, min_frames: int) -> np.ndarray:
    """Fill gaps shorter than ``min_frames`` between contacts, then drop contacts shorter than it."""
    out = np.array(mask, dtype=bool)
    if min_frames <= 1:
        return out
    T = out.size
    gs, ge = runs(~out)
    for s, e in zip(gs, ge):  # gaps: a loop over runs
        if s > 0 and e < T - 1 and e - s + 1 < min_frames:
            out[s : e + 1] = True
    rs, re_ = runs(out)
    for s, e in zip(rs, re_):
        if e - s + 1 < min_frames:
            out[s : e + 1] = False
    return out


def sole_sites(skeleton: Skeleton) -> tuple[Site, ...]:
    """The skeleton's sole sites; :class:`MissingSitesError` if it has none."""
    soles = skeleton.sites_of("sole")
    if not soles:
        raise MissingSitesError(
            f"skeleton {skeleton.name!r} has no sole sites (Site kind 'sole'); contact measures need the foot's "
            "ground-contact points, e.g. heel, balls and toe tip on each foot"
        )
    return soles


def check_schedule(posed: PosedClip, schedule: ContactSchedule) -> None:
    """Raise unless ``schedule`` covers the posed clip's frames with sites of its skeleton."""
    skeleton, T = posed.skeleton, posed.num_frames
    if schedule.num_frames != T:
        raise ValueError(f"the contact schedule has {schedule.num_frames} frames, the clip {T}")
    known = {s.name for s in skeleton.sites}
    for s in schedule.sites:
        if s not in known:
            raise KeyError(f"schedule site {s!r} is not a site of skeleton {skeleton.name!r}; sites: {', '.join(sorted(known))}")


def detect_contacts(
    posed: PosedClip,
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
    posed : PosedClip
        Of a skeleton with sole sites (``Site.kind == "sole"``).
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
    soles = sole_sites(posed.skeleton)
    t = posed.times
    pos = posed.sites(soles)  # (T, S, 3)
    h = heights_above(ground, pos)
    if t.size > 1:
        vel = np.gradient(pos[..., [0, 2]], t, axis=0)
        speed = np.linalg.norm(vel, axis=-1)
    else:
        speed = np.zeros(h.shape)
    raw = (h <= height_tol) & (speed < speed_tol)
    contact = np.stack([_debounce(raw[:, k], int(min_frames)) for k in range(len(soles))], axis=-1)
    return ContactSchedule(tuple(s.name for s in soles), contact)



def contact_checks(posed: PosedClip, schedule: ContactSchedule | None = None, ground: Ground | None = None) -> Report:
    """Feet on the ground where they should be, planted, and nothing under the floor.

    Checks, per foot (``<foot>`` is ``left``, ``right`` or the leg's name):

    * ``contact.height.<foot>``: the largest ``|height above the ground under it|``
      of the foot's sole sites over their contact frames, ≤ 2 mm;
    * ``contact.drift.<foot>``: foot skating: for every contact run of every sole
      site, the largest horizontal distance from where the run started, ≤ 2 mm;

    and for the body:

    * ``ground.penetration``: depth below the ground of the lowest joint or site
      over all frames, ≤ 2 mm;
    * ``feet.overlap`` (two feet): how far one foot passes into the other on any
      frame, ≤ 1 mm (:func:`_feet_apart`).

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
    posed : PosedClip
    schedule : ContactSchedule, optional
        Which sites should be in contact; :func:`detect_contacts` if omitted.
    ground : Ground, optional
        Flat at 0 by default.
    """
    ground = Ground() if ground is None else ground
    schedule = detect_contacts(posed, ground) if schedule is None else schedule
    check_schedule(posed, schedule)
    skeleton, t = posed.skeleton, posed.times
    T = t.size
    world_pos = posed.world_pos
    sites = schedule.sites
    pos = posed.sites(sites)  # (T, S, 3)
    c = schedule.contact
    by_foot = group_feet(skeleton, sites, schedule.feet)
    checks: list[Check] = []

    # (a) contact height and (b) drift within each contact run (from the run's first frame), per foot
    habs, drift = compiled.pick("humanoid.kernels.gait", T).contact_runs(pos, heights_above(ground, pos), c)
    for foot, members in by_foot.items():
        m = np.array(members)
        if not c[:, m].any():
            checks.append(Check.of(f"contact.height.{foot}", None, CONTACT_HEIGHT_TOL * 1e3, "mm", detail="never in contact"))
            checks.append(Check.of(f"contact.drift.{foot}", None, DRIFT_TOL * 1e3, "mm", detail="never in contact"))
            continue
        for label, arr, tol in (("height", habs, CONTACT_HEIGHT_TOL), ("drift", drift, DRIFT_TOL)):
            sub = arr[:, m]
            f, k = np.unravel_index(int(np.argmax(sub)), sub.shape)
            worst = float(sub[f, k])
            bad_frames = np.flatnonzero(np.any(sub > tol, axis=-1))
            what = "above/below the ground" if label == "height" else "from where its contact began"
            detail = f"worst: {foot} foot, {sites[m[k]]} at frame {f} ({rounded(worst * 1e3):.2f} mm {what})"
            if bad_frames.size:
                detail += f"; over {tol * 1e3:g} mm in {bad_frames.size} frames ({frame_list(bad_frames)})"
            checks.append(Check.of(f"contact.{label}.{foot}", worst * 1e3, tol * 1e3, "mm", detail=detail))

    # (c) nothing below the ground: every joint and every site (the lowest of each set)
    names = list(skeleton.names) + [s.name for s in skeleton.sites]
    lowest = None
    for first, pts in ((0, world_pos), (skeleton.num_joints, posed.site_positions if skeleton.sites else None)):
        if pts is None:
            continue
        h_ = heights_above(ground, pts)
        f_, k_ = np.unravel_index(int(np.argmin(h_)), h_.shape)
        if lowest is None or h_[f_, k_] < lowest[0]:
            lowest = (float(h_[f_, k_]), f_, first + k_)
    low, f, k = lowest
    depth = max(0.0, -low)
    checks.append(
        Check.of(
            "ground.penetration",
            depth * 1e3,
            PENETRATION_TOL * 1e3,
            "mm",
            detail=f"lowest point: {names[k]} at frame {f}, {rounded(low * 1e3):.2f} mm above the ground",
        )
    )

    # (d) the feet never pass through each other
    if len(by_foot) == 2:
        checks.append(_feet_apart(posed, pos, sites, by_foot, ground))

    # The field's foot-skating measure, on the foot joints (those carrying the sole sites), as
    # the field computes it on skeleton joints: sole sites sit on the floor, so every low swing
    # frame of theirs would count and the figure would not compare with "real capture ≈ 0.05".
    figures = []
    if T > 1:
        foot_joints = sorted({skeleton.site(n).joint for n in sites})
        fj = world_pos[:, foot_joints]
        fh = heights_above(ground, fj)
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



def _feet_apart(posed: PosedClip, pos_all: np.ndarray, sites: Sequence[str], by_foot: Mapping[str, list[int]], ground: Ground) -> Check:
    """``feet.overlap``: on every frame, how far one foot is inside the other (m → mm).

    A foot is the upright prism over the outline of its sole sites (their convex hull seen from
    above, its vertex order taken once from the rest pose, so that a toe that bends keeps the
    outline's order) from its lowest sole site up to its highest foot joint (the ankle).
    Two feet whose height spans meet overlap by the separating-axis depth of their outlines
    (:func:`~humanoid.geometry.convex_overlap`): a swing foot that passes through the planted
    one, or two footprints on top of each other, is caught on the frame it happens, and a
    swing foot that passes above the other's ankle is not. Frames whose outlines' bounding boxes
    are a centimetre apart or more (most: the feet a step apart) are 0 without the test."""
    skeleton = posed.skeleton
    (a, ma), (b, mb) = by_foot.items()
    rest = skeleton.site_positions(*skeleton.rest_pose(), [sites[k] for k in (*ma, *mb)])[:, [0, 2]]

    def outline(members, points):  # the members on the rest outline, in its order
        hull = support_polygon(points)
        return [members[int(np.argmin(np.linalg.norm(points - v, axis=-1)))] for v in hull]

    oa, ob = outline(ma, rest[: len(ma)]), outline(mb, rest[len(ma):])
    if len(oa) < 3 or len(ob) < 3:
        return Check.of("feet.overlap", None, FEET_OVERLAP_TOL * 1e3, "mm",
                        detail="a foot's sole sites make no outline (fewer than three off a line)")
    joints = {side: sorted({skeleton.site(sites[k]).joint for k in m}) for side, m in by_foot.items()}
    T = posed.times.size
    depth = np.zeros(T)
    for lo in range(0, T, _FEET_CHUNK):
        hi = min(T, lo + _FEET_CHUNK)
        pos = pos_all[lo:hi]
        span = {}
        for side, m in by_foot.items():
            h_sites = heights_above(ground, pos[:, m])
            h_joints = heights_above(ground, posed.world_pos[lo:hi][:, joints[side]])
            span[side] = (h_sites.min(-1), np.maximum(h_sites.max(-1), h_joints.max(-1)))
        meet = (span[a][0] <= span[b][1]) & (span[b][0] <= span[a][1])
        # outlines whose bounding boxes are more than _FEET_APART apart along x or z cannot overlap
        # (the separating-axis depth is negative there, reported 0): only the other frames are tested
        xa, xb = pos[:, oa][..., [0, 2]], pos[:, ob][..., [0, 2]]
        meet &= np.all((xa.min(1) <= xb.max(1) + _FEET_APART) & (xb.min(1) <= xa.max(1) + _FEET_APART), axis=-1)
        if meet.any():
            f = np.flatnonzero(meet)
            depth[lo + f] = convex_overlap(pos[f][:, oa][..., [0, 2]], pos[f][:, ob][..., [0, 2]])
    f = int(np.argmax(depth))
    bad = np.flatnonzero(depth > FEET_OVERLAP_TOL)
    detail = f"worst: frame {f}, the {a} and {b} feet {rounded(depth[f] * 1e3):.1f} mm into each other"
    if bad.size:
        detail += f"; over {FEET_OVERLAP_TOL * 1e3:g} mm in {bad.size} frames ({frame_list(bad)})"
    return Check.of("feet.overlap", float(depth[f]) * 1e3, FEET_OVERLAP_TOL * 1e3, "mm", detail=detail)


@dataclass(frozen=True)
class GaitEvents:
    """Gait events per foot, from a schedule (frames)."""

    feet: dict  # foot -> dict(runs=(starts, ends), hs=array, heel=int, members=list)
    T: int


def gait_events(skeleton: Skeleton, schedule: "ContactSchedule") -> GaitEvents:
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
    for foot, members in group_feet(skeleton, sites, schedule.feet).items():
        heel = heel_of(skeleton, sites, members)
        fs, fe = runs(np.any(c[:, members], axis=-1))
        hs_starts, _ = runs(c[:, heel])
        hs_starts = hs_starts[hs_starts > 0]
        if hs_starts.size and fs.size:
            run_of = np.searchsorted(fs, hs_starts, side="right") - 1
            _, first = np.unique(run_of, return_index=True)
            hs = hs_starts[first]
        else:
            hs = hs_starts
        feet[foot] = dict(runs=(fs, fe), hs=hs, heel=heel, members=list(members))
    return GaitEvents(feet, T)


