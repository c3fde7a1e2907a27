"""Survey any clip: find the body by name, add what the measures need, measure, collect what to draw.

A file from elsewhere (another tool's UsdSkel, a BVH) has joints with names of its own,
no sole sites and no segment masses. :func:`annotate` finds the body's joints by their
H-Anim 2.0 names (or through a *name map* onto the file's names), derives sole sites and
segment masses from them, and :func:`survey` runs :func:`humanoid.checks.evaluate` and
gathers what a preview or a plot draws: contacts, footprints, the centre of mass, the
ZMP and the support polygons.

Roles
-----
A *role* is an H-Anim 2.0 joint name of the default rig that the measures need
(:data:`humanoid.hanim.ROLES`): ``humanoid_root``, ``sacroiliac`` (pelvis), ``l_hip``, ``l_knee``,
``l_talocrural`` (ankle), ``l_metatarsophalangeal`` (toe / ball joint),
``l_tarsal_interphalangeal`` (toe tip), ``vt1`` (the neck base, C7), ``skullbase`` (head),
``l_shoulder``, ``l_elbow``, ``l_radiocarpal`` (wrist), and the same with ``r_``. A role is
found under its own name, under the H-Anim 1.x and :data:`humanoid.hanim.GAIT_JOINTS`
spellings (``l_ankle``, ``l_wrist``, ``HumanoidRoot``, ``vc7``, ...) or through a name map.

A name map is a JSON object from roles (or those aliases: ``l_ankle``, ``l_toe``,
``l_toe_tip``, ``pelvis``, ``neck``, ``head``, ``l_wrist``) to the file's joint names,
e.g. ``{"l_hip": "LeftUpLeg", "l_knee": "LeftLeg", "l_talocrural": "LeftFoot",
"l_metatarsophalangeal": "LeftToeBase", ...}``; a value may also name a site (a BVH End
Site reads as ``<joint>_end``). The optional key ``"units"`` gives a BVH file's metres per
file unit (0.056444 for the CMU conversions). Unknown keys and unknown joint names raise.

Sole sites (for a skeleton without them)
----------------------------------------
Built per foot in the rest pose from the ankle joint A and the toe (ball) joint T, with the
stature H estimated from the legs (hip–knee plus knee–ankle = 0.491 H, Drillis & Contini,
REFERENCE §2) unless ``skeleton.meta["stature"]`` says it, and the foot of the default rig
(foot length L = 0.152 H, width 0.055 H; ``rigs/build_default.py``). The foot axis f is the
ground projection of A → T, the lateral axis up × f (away from the midline); "below" is
straight down at rest.

* heel: below and behind the ankle, at the ankle height 0.039 H below it and 0.22 L behind
  it along f; a medial and a lateral heel point 0.3 foot widths to either side (the heel
  pad). They ride on the ankle joint.
* balls: beside the toe joint, half a foot width to either side, 0.012 H below it (the ball
  joint's height above the sole). They ride on the toe joint.
* toe tip: at the toe end site, i.e. the toe-tip role when it names a site (e.g. a BVH
  End Site, ``LeftToeBase_end``), else the toe joint's own end site; when the toe-tip role
  is a joint (H-Anim's ``l_tarsal_interphalangeal``), 0.14 L beyond it along f and
  0.010 H below it; with neither, 0.27 L beyond the toe joint and 0.012 H below it. It
  rides on the joint it was placed from.

For a rig standing on flat feet at rest every point lies on the floor; for the default rig
this reproduces its own sole sites exactly. Points are placed by joint rather than on one
horizontal plane because a capture rig's rest foot need not be flat: the CMU conversions'
rest feet point their toes down, and a plane through them puts the balls 2–4 cm under the
floor of the capture.

Segment masses (for a skeleton without them)
--------------------------------------------
de Leva (1996) fractions of body mass and centres of mass (REFERENCE §3) on the joints
that move each segment: thigh on the hip (hip → knee), shank on the knee (knee → ankle),
foot on the ankle (heel → toe tip sites), upper arm on the shoulder (→ elbow), forearm on
the elbow (→ wrist), hand on the wrist (towards its child joints, else along the forearm,
over 0.0496 H: de Leva's wrist-to-third-metacarpale share, 0.459, of the hand length
0.108 H), head + neck on the head joint (vertex → C7; the vertex is the head joint's end
site, else 0.075 H above the head joint along the neck), and the trunk (C7 → mid hip-joint
centres) on the joint of the pelvis–neck chain nearest its centre of mass. The legs and the
trunk (pelvis, neck base, both hips) must be found for masses; missing arms put their mass
into the trunk and a missing head puts its mass above the neck base, each with a note.
Without the trunk the skeleton gets no masses and the balance checks are skipped
(:func:`humanoid.checks.evaluate` notes it).

Examples
--------
>>> import numpy as np
>>> from humanoid.skeleton import Skeleton
>>> rows = [dict(name="Hips", parent=None, translation=[0, 0.9, 0])]
>>> for s, x in (("Left", 0.09), ("Right", -0.09)):
...     rows += [dict(name=f"{s}UpLeg", parent="Hips", translation=[x, -0.05, 0]),
...              dict(name=f"{s}Leg", parent=f"{s}UpLeg", translation=[0, -0.43, 0]),
...              dict(name=f"{s}Foot", parent=f"{s}Leg", translation=[0, -0.35, 0]),
...              dict(name=f"{s}ToeBase", parent=f"{s}Foot", translation=[0, -0.05, 0.12])]
>>> skel = Skeleton.from_parent_names(rows)
>>> names = {f"{k}_{r}": f"{s}{n}" for k, s in (("l", "Left"), ("r", "Right"))
...          for r, n in (("hip", "UpLeg"), ("knee", "Leg"), ("talocrural", "Foot"),
...                       ("metatarsophalangeal", "ToeBase"))}
>>> ann = annotate(skel, names)
>>> sorted(ann.feet), len(ann.feet["left"]), round(ann.stature, 2)
(['left', 'right'], 6, 1.59)
>>> ann.has_masses   # no neck base: the trunk is not covered
False
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Mapping

import numpy as np

from . import anthropometry as A
from . import balance as B
from .checks import evaluate
from .files import read_json
from .contacts import CONTACT_HEIGHT_TOL, ContactSchedule, detect_contacts
from .gait import GaitAnalysis, gait_figures
from .geometry import SupportPolygons, runs, support_polygon
from .posed import PosedClip
from .report import Report
from . import hanim, quat
from .errors import HumanoidError, UnknownJointError
from .skeleton import Site, Skeleton

if TYPE_CHECKING:
    from .motion import Clip

__all__ = [
    "read_name_map",
    "find_roles",
    "sole_sites",
    "segment_masses",
    "Annotation",
    "annotate",
    "FootContact",
    "foot_contacts",
    "Survey",
    "survey",
]

_SIDES = ("l", "r")
_SPEED_TOL = 0.15  # m/s: a sole point slower than this (on Earth; × √(g/9.81) elsewhere) may be a contact
_ARM = hanim.ARM
_DC = A.DRILLIS_CONTINI
_DE_LEVA = A.DE_LEVA_SEGMENTS

# The foot of the default rig (humanoid.anthropometry.FOOT): heel behind the ankle, toe tip
# beyond the ball joint and beyond the toe (interphalangeal) joint, the ball and toe joints'
# heights above the sole, the heel pad and the ball's half widths (fractions of H where not
# foot lengths).
_ANKLE_HEIGHT = _DC["ankle_height"]
_FOOT_LENGTH = _DC["foot_length"]
_HEEL_BACK = A.FOOT["heel_behind_ankle"]  # foot lengths
_TIP_BEYOND_MTP = 1.0 - A.FOOT["metatarsophalangeal"][0]  # foot lengths
_TIP_BEYOND_IP = 1.0 - A.FOOT["tarsal_interphalangeal"][0]  # foot lengths
_BALL_HEIGHT = A.FOOT["metatarsophalangeal"][1]
_IP_HEIGHT = A.FOOT["tarsal_interphalangeal"][1]
_HEEL_HALF_WIDTH = A.FOOT["heel_half_width"] * _DC["foot_width"]
_BALL_HALF_WIDTH = A.FOOT["ball_half_width"] * _DC["foot_width"]
_HAND_LENGTH = A.HAND_TO_MCP3 * _DC["hand"]  # wrist joint centre to the third metacarpale
_HEAD_ABOVE = 0.075  # skull base to vertex: the default rig's skull base sits at 0.925 H
_HEAD_LENGTH = _DC["head"]  # vertex to chin, for a missing head


# ---------------------------------------------------------------------- reading
# ---------------------------------------------------------------------- name maps and roles
def read_name_map(path) -> tuple[dict[str, str], float | None]:
    """Read a name map file: ``({role: file joint name}, units or None)``.

    The JSON object maps roles (or their aliases) to joint or site names; an optional
    ``"units"`` entry is a BVH file's metres per file unit. Raises ``ValueError`` naming the
    offending key, ``FileNotFoundError`` for a missing file.
    """
    p = os.fspath(path)
    data = read_json(p, "name map")  # (a regular file, size and nesting capped)
    if not isinstance(data, dict):
        raise ValueError(f"{p}: a name map is a JSON object {{role: joint name}}, got {type(data).__name__}")
    data = dict(data)
    units = data.pop("units", None)
    if units is not None and (isinstance(units, bool) or not isinstance(units, (int, float)) or not units > 0):
        raise ValueError(f"{p}: 'units' must be a positive number of metres per file unit, got {units!r}")
    names = {}
    for k, v in data.items():
        if not isinstance(v, str):
            raise ValueError(f"{p}: the name for {k!r} must be a string, got {v!r}")
        names[str(k)] = v
    _check_keys(names, where=f"{p}: ")
    return names, None if units is None else float(units)


def _check_keys(names: Mapping[str, str], where: str = "") -> None:
    unknown = [k for k in names if hanim.canonical_role(k) is None]
    if unknown:
        raise ValueError(
            f"{where}unknown role(s) {', '.join(map(repr, unknown))} in the name map; roles are H-Anim names: "
            f"{', '.join(hanim.ROLES)} (aliases: {', '.join(hanim.ROLE_ALIASES)})"
        )
    seen: dict[str, str] = {}
    for k in names:
        c = hanim.canonical_role(k)
        if c in seen:
            raise ValueError(f"{where}the name map gives role {c!r} twice ({seen[c]!r} and {k!r})")
        seen[c] = k


def find_roles(skeleton: Skeleton, names: Mapping[str, str] | None = None) -> dict[str, str]:
    """The joint (or site) name of every role the skeleton has: ``{role: name}``.

    ``names`` (a name map) overrides the default look-up by H-Anim name; a name in it that
    is neither a joint nor a site of the skeleton raises :class:`UnknownJointError`, an
    unknown role ``ValueError``. Roles not found are left out.
    """
    names = dict(names or {})
    _check_keys(names)
    sites = {s.name for s in skeleton.sites}
    found: dict[str, str] = {}
    for key, value in names.items():
        role = hanim.canonical_role(key)
        if value not in skeleton and value not in sites:
            raise UnknownJointError(value, list(skeleton.names) + sorted(sites))
        if value not in skeleton and not role.endswith("tarsal_interphalangeal"):
            raise ValueError(f"name map: {key!r} must name a joint; {value!r} is a site (only the toe tips may be sites)")
        found[role] = value
    for role, candidates in hanim.ROLES.items():
        if role in found:
            continue
        for c in candidates:
            if c in skeleton or (c in sites and role.endswith("tarsal_interphalangeal")):
                found[role] = c
                break
    if "humanoid_root" not in found:
        found["humanoid_root"] = skeleton.names[0]
    if "sacroiliac" not in found:
        found["sacroiliac"] = found["humanoid_root"]
    return found


def _joint(skeleton: Skeleton, name: str | None) -> int | None:
    return skeleton.index(name) if name is not None and name in skeleton else None


def _require_feet(skeleton: Skeleton, roles: Mapping[str, str]) -> None:
    missing = [f"{s}_{n}" for s in _SIDES for n in ("hip", "knee", "talocrural", "metatarsophalangeal")
               if _joint(skeleton, roles.get(f"{s}_{n}")) is None]
    if missing:
        raise HumanoidError(
            f"cannot find the feet of skeleton {skeleton.name!r}: no joint for {', '.join(missing)} "
            f"(looked up by H-Anim name; pass a name map, e.g. {{\"l_talocrural\": \"LeftFoot\", ...}})"
        )


# ---------------------------------------------------------------------- sole sites
def _toe_tip(skeleton, roles, side, rot, pos, f, H) -> tuple[np.ndarray, int]:
    """World position at rest of a foot's toe tip on the sole, and the joint it rides on."""
    toe = skeleton.index(roles[f"{side}_metatarsophalangeal"])
    tip = roles.get(f"{side}_tarsal_interphalangeal")
    down = np.array([0.0, 1.0, 0.0])
    if tip is not None and tip not in skeleton:  # a site: the tip itself
        s = skeleton.site(tip)
        return skeleton.site_positions(rot, pos, [s])[0], s.joint
    if tip is not None:
        j = skeleton.index(tip)
        return pos[j] + _TIP_BEYOND_IP * _FOOT_LENGTH * H * f - _IP_HEIGHT * H * down, j
    ends = [s for s in skeleton.sites if s.joint == toe and s.kind == "end"]
    if ends:
        return skeleton.site_positions(rot, pos, ends[:1])[0], toe
    return pos[toe] + _TIP_BEYOND_MTP * _FOOT_LENGTH * H * f - _BALL_HEIGHT * H * down, toe


def sole_sites(skeleton: Skeleton, roles: Mapping[str, str], *, stature: float | None = None) -> tuple[Site, ...]:
    """Heel, medial and lateral heel, medial and lateral ball and toe-tip sites of both feet.

    Named ``l_heel``, ``l_heel_medial``, ``l_heel_lateral``, ``l_ball_medial``,
    ``l_ball_lateral``, ``l_toe_tip`` (and ``r_``), kind ``"sole"``; the construction is
    in the module docstring. ``roles`` as from :func:`find_roles`.
    """
    _require_feet(skeleton, roles)
    rot, pos = skeleton.rest_pose()
    H = skeleton.stature(roles=roles) if stature is None else float(stature)
    up = np.array([0.0, 1.0, 0.0])
    out = []
    for s in _SIDES:
        ankle = skeleton.index(roles[f"{s}_talocrural"])
        toe = skeleton.index(roles[f"{s}_metatarsophalangeal"])
        a, t = pos[ankle], pos[toe]
        f = (t - a) * [1.0, 0.0, 1.0]
        if np.linalg.norm(f) < 1e-6 * H:
            raise HumanoidError(f"the {s}_ foot of skeleton {skeleton.name!r} has no horizontal length at rest "
                                "(its toe joint is straight below the ankle)")
        f = f / np.linalg.norm(f)
        tip, tip_joint = _toe_tip(skeleton, roles, s, rot, pos, f, H)
        out_dir = np.cross(up, f) * (1.0 if s == "l" else -1.0)  # lateral: away from the midline
        heel = a - _HEEL_BACK * _FOOT_LENGTH * H * f - _ANKLE_HEIGHT * H * up
        ball = t - _BALL_HEIGHT * H * up
        points = [
            ("heel", ankle, heel),
            ("heel_medial", ankle, heel - _HEEL_HALF_WIDTH * H * out_dir),
            ("heel_lateral", ankle, heel + _HEEL_HALF_WIDTH * H * out_dir),
            ("ball_medial", toe, ball - _BALL_HALF_WIDTH * H * out_dir),
            ("ball_lateral", toe, ball + _BALL_HALF_WIDTH * H * out_dir),
            ("toe_tip", tip_joint, tip),
        ]
        for name, j, world in points:
            offset = quat.rotate(quat.conj(rot[j]), world - pos[j])
            out.append(Site(f"{s}_{name}", int(j), offset, "sole"))
    return tuple(out)


# ---------------------------------------------------------------------- segment masses
def segment_masses(
    skeleton: Skeleton,
    roles: Mapping[str, str],
    soles: tuple[Site, ...],
    *,
    body_mass: float = 70.0,
    sex: str = "male",
    stature: float | None = None,
) -> tuple[np.ndarray, np.ndarray, tuple[str, ...]]:
    """de Leva segment masses on the skeleton's joints: ``(mass (J,) kg, com (J, 3) m, notes)``.

    ``com`` is each joint's segment centre of mass in its own frame. The segments and the
    joints that carry them are listed in the module docstring. Raises
    :class:`~humanoid.errors.HumanoidError` when the trunk (pelvis, neck base, both hips) or
    a leg is not found.
    """
    if sex not in _DE_LEVA:
        raise ValueError(f"sex must be one of {', '.join(_DE_LEVA)}, got {sex!r}")
    if not (np.isfinite(body_mass) and body_mass > 0):
        raise ValueError(f"body_mass must be a positive number of kg, got {body_mass!r}")
    table = _DE_LEVA[sex]
    rot, pos = skeleton.rest_pose()
    H = skeleton.stature(roles=roles) if stature is None else float(stature)
    J = skeleton.num_joints
    j_of = {r: _joint(skeleton, n) for r, n in roles.items()}
    trunk_roles = ("sacroiliac", "vt1", "l_hip", "r_hip")
    missing = [r for r in trunk_roles if j_of.get(r) is None]
    if missing:
        raise HumanoidError(f"the trunk is not covered (no joint for {', '.join(missing)})")
    _require_feet(skeleton, roles)
    site_pos = {s.name: skeleton.site_positions(rot, pos, [s])[0] for s in soles}
    notes: list[str] = []
    mass = np.zeros(J)
    com_world = np.zeros((J, 3))  # mass-weighted sums, divided at the end

    def put(joint: int, m: float, at: np.ndarray) -> None:
        mass[joint] += m
        com_world[joint] += m * at

    def along(a, b, frac):
        return a + frac * (b - a)

    M = float(body_mass)
    p = lambda role: pos[j_of[role]]  # noqa: E731
    for s in _SIDES:
        m, c = table["thigh"]
        put(j_of[f"{s}_hip"], m * M, along(p(f"{s}_hip"), p(f"{s}_knee"), c))
        m, c = table["shank"]
        put(j_of[f"{s}_knee"], m * M, along(p(f"{s}_knee"), p(f"{s}_talocrural"), c))
        m, c = table["foot"]
        heel = site_pos.get(f"{s}_heel", p(f"{s}_talocrural"))
        tip = site_pos.get(f"{s}_toe_tip", p(f"{s}_metatarsophalangeal"))
        put(j_of[f"{s}_talocrural"], m * M, along(heel, tip, c))
    c7 = p("vt1")
    mid_hip = 0.5 * (p("l_hip") + p("r_hip"))
    trunk_m = table["trunk"][0] * M
    for s in _SIDES:
        arm = [j_of.get(f"{s}_{n}") for n in _ARM]
        if None in arm:
            lost = sum(table[k][0] for k in ("upper_arm", "forearm", "hand")) * M
            trunk_m += lost
            notes.append(f"no {s}_ arm ({', '.join(f'{s}_{n}' for n, j in zip(_ARM, arm) if j is None)}): "
                         "its mass is in the trunk")
            continue
        sh, el, wr = (pos[j] for j in arm)
        m, c = table["upper_arm"]
        put(arm[0], m * M, along(sh, el, c))
        m, c = table["forearm"]
        put(arm[1], m * M, along(el, wr, c))
        kids = skeleton.children(arm[2])
        d = (np.mean(pos[kids], axis=0) - wr) if kids else (wr - el)
        n = np.linalg.norm(d)
        d = d / n if n > 1e-9 else (wr - el) / max(np.linalg.norm(wr - el), 1e-9)
        m, c = table["hand"]
        put(arm[2], m * M, wr + c * _HAND_LENGTH * H * d)
    head_j = j_of.get("skullbase")
    m, c = table["head"]
    if head_j is not None:
        ends = [st for st in skeleton.sites if st.joint == head_j and st.kind == "end"]
        axis = pos[head_j] - c7
        axis = axis / max(np.linalg.norm(axis), 1e-9)
        vertex = skeleton.site_positions(rot, pos, ends[:1])[0] if ends else pos[head_j] + _HEAD_ABOVE * H * axis
        put(head_j, m * M, along(vertex, c7, c))
    else:
        axis = c7 - mid_hip
        axis = axis / max(np.linalg.norm(axis), 1e-9)
        put(j_of["vt1"], m * M, c7 + (1.0 - c) * _HEAD_LENGTH * H * axis)
        notes.append("no head joint (skullbase): the head's mass sits above the neck base")
    trunk_com = along(c7, mid_hip, table["trunk"][1])
    chain = skeleton.chain(j_of["vt1"])
    pelvis = j_of["sacroiliac"]
    if pelvis in chain:
        chain = chain[: chain.index(pelvis) + 1]
    carrier = min(chain, key=lambda j: float(np.linalg.norm(pos[j] - trunk_com)))
    put(carrier, trunk_m, trunk_com)
    has = mass > 0
    com = np.zeros((J, 3))
    com[has] = quat.rotate(quat.conj(rot[has]), com_world[has] / mass[has, None] - pos[has])
    return mass, com, tuple(notes)


# ---------------------------------------------------------------------- annotation
@dataclass(frozen=True, eq=False)
class Annotation:
    """A skeleton made measurable, and what was found on it.

    Attributes
    ----------
    skeleton : Skeleton
        The input skeleton with sole sites and segment masses added where it had none.
    roles : dict of str to str
        Role → the skeleton's joint (or site) name.
    joints : dict
        The ``joints=`` mapping for :func:`humanoid.gait.gait_figures`.
    feet : dict of str to tuple of str
        ``{"left": sole site names, "right": ...}``.
    hands : dict of str to str
        ``{"left": wrist joint, "right": ...}`` where found.
    stature : float
        Metres (``meta["stature"]`` or estimated from the legs).
    has_masses : bool
    derived : tuple of str
        What was added: ``"sole sites"``, ``"segment masses"``.
    notes : tuple of str
    """

    skeleton: Skeleton
    roles: dict
    joints: dict
    feet: dict
    hands: dict
    stature: float
    has_masses: bool
    derived: tuple[str, ...] = ()
    notes: tuple[str, ...] = ()


def _foot_of(skeleton: Skeleton, site: Site, roles: Mapping[str, str]) -> str | None:
    chain = set(skeleton.chain(site.joint))
    for s, side in (("l", "left"), ("r", "right")):
        hip = _joint(skeleton, roles.get(f"{s}_hip"))
        if hip is not None and hip in chain:
            return side
    return None


def annotate(
    skeleton: Skeleton,
    names: Mapping[str, str] | None = None,
    *,
    body_mass: float = 70.0,
    sex: str = "male",
) -> Annotation:
    """Find the body's roles and add sole sites and segment masses where the skeleton has none.

    Parameters
    ----------
    skeleton : Skeleton
    names : mapping, optional
        A name map ``{role: joint or site name}`` (see the module docstring).
    body_mass : float
        kg, for derived masses (the ZMP and the CoM do not depend on it).
    sex : {"male", "female"}
        The de Leva column for derived masses.

    Raises
    ------
    UnknownJointError
        A name in the map that the skeleton does not have.
    ValueError
        An unknown role in the map.
    HumanoidError
        The feet cannot be found (and the skeleton has no sole sites of its own).
    """
    roles = find_roles(skeleton, names)
    rot, pos = skeleton.rest_pose()
    derived, notes = [], []
    sites = tuple(skeleton.sites)
    soles = skeleton.sites_of("sole")
    if not soles:
        soles = sole_sites(skeleton, roles)
        taken = {s.name for s in sites}
        clash = [s.name for s in soles if s.name in taken]
        if clash:
            raise HumanoidError(f"skeleton {skeleton.name!r} already has sites named {', '.join(clash)}")
        sites = sites + soles
        derived.append("sole sites")
    stature = skeleton.stature(roles=roles)
    mass, com = skeleton.mass, skeleton.com
    if skeleton.total_mass <= 0:
        try:
            mass, com, mass_notes = segment_masses(skeleton, roles, soles, body_mass=body_mass, sex=sex, stature=stature)
        except HumanoidError as exc:
            notes.append(f"no segment masses derived: {exc}; the balance checks need them")
        else:
            derived.append("segment masses")
            notes.extend(mass_notes)
    meta = dict(skeleton.meta)
    meta.setdefault("stature", stature)
    annotated = Skeleton(
        names=skeleton.names,
        parents=skeleton.parents,
        rest_translation=skeleton.rest_translation,
        rest_rotation=skeleton.rest_rotation,
        mass=mass,
        com=com,
        limits=skeleton.limits,
        sites=sites,
        name=skeleton.name,
        meta=meta,
    )
    feet: dict[str, list[str]] = {}
    for s in annotated.sites_of("sole"):
        side = _foot_of(annotated, s, roles)
        if side is not None:
            feet.setdefault(side, []).append(s.name)
    joints = {}
    for key, role in (("l_hip", "l_hip"), ("r_hip", "r_hip"), ("l_knee", "l_knee"), ("r_knee", "r_knee"),
                      ("l_ankle", "l_talocrural"), ("r_ankle", "r_talocrural"), ("l_toe", "l_metatarsophalangeal"),
                      ("r_toe", "r_metatarsophalangeal"), ("pelvis", "sacroiliac"), ("neck", "vt1")):
        if role in roles:
            joints[key] = roles[role]
    site_names = {s.name for s in annotated.sites}
    for s in _SIDES:
        if f"{s}_toe_tip" in site_names:
            joints[f"{s}_toe_tip"] = f"{s}_toe_tip"
        elif f"{s}_tarsal_interphalangeal" in roles:
            joints[f"{s}_toe_tip"] = roles[f"{s}_tarsal_interphalangeal"]
    hands = {side: roles[f"{s}_radiocarpal"] for s, side in (("l", "left"), ("r", "right")) if f"{s}_radiocarpal" in roles}
    return Annotation(
        skeleton=annotated,
        roles=roles,
        joints=joints,
        feet={k: tuple(v) for k, v in feet.items()},
        hands=hands,
        stature=float(stature),
        has_masses=annotated.total_mass > 0,
        derived=tuple(derived),
        notes=tuple(notes),
    )


# ---------------------------------------------------------------------- footprints
@dataclass(frozen=True, eq=False)
class FootContact:
    """A foot planted on the ground: one contact run of one foot.

    Attributes
    ----------
    foot : str
        ``"left"``, ``"right"`` or the foot's name.
    start, end : int
        First and last frame of the contact (inclusive).
    outline : ndarray, shape (n, 3)
        The sole's outline (convex hull of the foot's sole sites, counter-clockwise in
        the (x, z) plane) at the frame of the run with most of the foot in contact, at
        the sole points' mean height there.
    """

    foot: str
    start: int
    end: int
    outline: np.ndarray


def foot_contacts(posed: PosedClip, schedule: ContactSchedule, feet: Mapping[str, tuple[str, ...]]) -> tuple[FootContact, ...]:
    """One :class:`FootContact` per contact run of each foot, in order of their start."""
    out = []
    for foot, members in feet.items():
        cols = [schedule.sites.index(m) for m in members if m in schedule.sites]
        if not cols:
            continue
        c = schedule.contact[:, cols]
        pts = posed.sites([schedule.sites[k] for k in cols])
        starts, ends = runs(c.any(axis=-1))
        for a, b in zip(starts, ends):
            counts = c[a : b + 1].sum(axis=-1)
            most = np.flatnonzero(counts == counts.max())
            f = int(a + most[most.size // 2])
            p = pts[f]
            hull = support_polygon(p[:, [0, 2]])
            y = float(p[:, 1].mean())
            out.append(FootContact(foot, int(a), int(b), np.column_stack((hull[:, 0], np.full(len(hull), y), hull[:, 1]))))
    out.sort(key=lambda fp: (fp.start, fp.foot))
    return tuple(out)


def _motion_only(clip: "Clip", names, exc: Exception) -> Survey:
    """A survey of a clip whose feet are unknown: the motion, nothing measured."""
    skel = clip.skeleton
    T = clip.num_frames
    roles = find_roles(skel, names)
    try:
        stature = skel.stature(roles=roles)
    except HumanoidError:  # (no height at all)
        stature = 1.0
    hands = {side: roles[f"{s}_radiocarpal"] for s, side in (("l", "left"), ("r", "right")) if f"{s}_radiocarpal" in roles}
    ann = Annotation(skeleton=skel, roles=roles, joints={}, feet={}, hands=hands, stature=stature,
                     has_masses=skel.total_mass > 0, notes=(str(exc),))
    note = f"not measured: {exc}"
    world_rot, world_pos = clip.world()
    return Survey(
        clip=clip,
        annotation=ann,
        schedule=ContactSchedule((), np.zeros((T, 0), bool)),
        report=Report(notes=(note,)),
        com=world_pos[:, 0],
        zmp=None,
        support=SupportPolygons(np.zeros((T, 0, 2)), np.zeros(T, np.int64)),
        footprints=(),
        gait=None,
        notes=(note,),
    )


def _floor_note(skeleton: Skeleton, clip: "Clip", window: float = 0.5) -> str | None:
    """A note when the feet's lowest points do not stay on a level floor at y = 0.

    The lowest sole point of every ``window`` seconds is where the floor is under a planted
    foot; a line fitted through them over the clip shows a sloping or offset floor (a capture
    whose floor was not levelled), which the flat-ground contact checks cannot follow.
    """
    t = clip.times
    if t[-1] - t[0] < 2 * window:
        return None
    soles = skeleton.sites_of("sole")
    h = skeleton.site_positions(*skeleton.fk(clip.local_rot, clip.root_translation), soles)[..., 1].min(axis=-1)
    edges = np.arange(t[0], t[-1] + 1e-9, window)
    # the frames of window [edges[w], edges[w + 1]), w by w (one pass: a long clip has many windows)
    w = np.searchsorted(edges, t, side="right") - 1
    inside = (w >= 0) & (w < edges.size - 1)
    used, first = np.unique(w[inside], return_index=True)  # (t is increasing: each window's frames are a run)
    centres = 0.5 * (edges[used] + edges[used + 1])
    lows = np.minimum.reduceat(h[inside], first)
    slope, offset = np.polyfit(centres - centres[0], lows, 1)
    rise = slope * (centres[-1] - centres[0])
    if abs(rise) > 0.02 or abs(np.median(lows)) > 0.01:
        return (f"the feet's lowest points run from {lows[0] * 100:+.1f} cm to {lows[-1] * 100:+.1f} cm over the clip "
                f"(a fitted rise of {rise * 100:+.1f} cm, every {window:g} s): the floor of this motion is not level at "
                "y = 0, and the flat-ground contact checks cannot follow it")
    return None


# ---------------------------------------------------------------------- the survey
@dataclass(frozen=True, eq=False)
class Survey:
    """A clip measured: the report and what a preview or a plot of it draws.

    Attributes
    ----------
    clip : Clip
        The clip on the annotated skeleton.
    annotation : Annotation
    schedule : ContactSchedule
        Contacts detected from the motion (see :func:`survey`).
    report : Report
        :func:`humanoid.checks.evaluate` with that schedule, plus notes on what was derived.
    com : ndarray, shape (T, 3)
        The centre of mass (the pelvis joint without segment masses).
    zmp : ndarray, shape (T, 2) or None
        The multi-body ZMP ``(x, z)`` on the support height; None without masses.
    support : SupportPolygons
    footprints : tuple of FootContact
    gait : GaitAnalysis or None
        Angles and events; None when the clip has no two-footed gait.
    """

    clip: "Clip"
    annotation: Annotation
    schedule: ContactSchedule
    report: Report
    com: np.ndarray
    zmp: np.ndarray | None
    support: SupportPolygons
    footprints: tuple[FootContact, ...]
    gait: GaitAnalysis | None = None
    notes: tuple[str, ...] = field(default=())

    def zmp_drawable(self) -> np.ndarray:
        """Frames ``(T,)`` whose ZMP is worth drawing: finite, within 0.3 statures of the CoM's ground
        point, and not jumping faster than 6 statures per second from the frame before.

        Raw motion capture differentiated twice gives a ZMP that jumps by metres from frame to
        frame; a line through it hides everything else. Drawing only (the report uses every frame).
        """
        if self.zmp is None:
            return np.zeros(self.clip.num_frames, bool)
        H = self.annotation.stature
        z = self.zmp
        ok = np.all(np.isfinite(z), axis=-1)
        ok &= np.linalg.norm(np.where(ok[:, None], z, 0.0) - self.com[:, [0, 2]], axis=-1) < 0.3 * H
        if len(z) > 1:
            step = np.linalg.norm(np.diff(np.where(ok[:, None], z, 0.0), axis=0), axis=-1)
            fast = step > 6.0 * H * np.diff(self.clip.times)
            ok[1:] &= ~fast
            ok[:-1] &= ~fast
        return ok

    def summary(self) -> list[str]:
        """What was read and found, a line each: the clip, the feet and hands, stature and masses."""
        clip, ann = self.clip, self.annotation
        skel = clip.skeleton
        src = skel.meta.get("usd_source") or skel.meta.get("source") or skel.name
        lines = [f"{src}: {skel.num_joints} joints, {clip.num_frames} frames at {clip.fps:g} fps ({clip.duration:.2f} s)"]
        feet = []
        for side, s in (("left", "l"), ("right", "r")):
            joints = [ann.roles.get(f"{s}_{n}") for n in ("talocrural", "metatarsophalangeal")]
            n = len(ann.feet.get(side, ()))
            feet.append(f"{side} {' + '.join(j for j in joints if j)} ({n} sole sites)")
        hands = ", ".join(f"{side} {j}" for side, j in ann.hands.items()) or "none found"
        lines.append(f"feet: {'; '.join(feet)}; hands: {hands}")
        soles = "derived" if "sole sites" in ann.derived else "from the file"
        if "segment masses" in ann.derived:
            masses = f"derived (de Leva), {skel.total_mass:.1f} kg"
        elif ann.has_masses:
            masses = f"from the file, {skel.total_mass:.1f} kg"
        else:
            masses = "none (balance checks skipped)"
        lines.append(f"stature {ann.stature:.2f} m; sole sites {soles}; segment masses {masses}; "
                     f"{len(self.footprints)} footprints")
        return lines

    def to_dict(self) -> dict:
        """JSON-ready: the clip, the roles found, what was derived, and the report."""
        clip, ann = self.clip, self.annotation
        skel = clip.skeleton
        return {
            "source": skel.meta.get("usd_source") or skel.meta.get("source") or skel.name,
            "joints": skel.num_joints,
            "frames": clip.num_frames,
            "fps": clip.fps,
            "duration_s": clip.duration,
            "roles": dict(ann.roles),
            "feet": {k: list(v) for k, v in ann.feet.items()},
            "hands": dict(ann.hands),
            "stature_m": ann.stature,
            "derived": list(ann.derived),
            "footprints": [{"foot": f.foot, "start": f.start, "end": f.end} for f in self.footprints],
            **self.report.to_dict(),
        }


def survey(
    clip: "Clip",
    names: Mapping[str, str] | None = None,
    *,
    body_mass: float = 70.0,
    sex: str = "male",
    height_tol: float = CONTACT_HEIGHT_TOL,
    g: float = B.G,
    strict: bool = True,
) -> Survey:
    """Annotate the clip's skeleton, detect its contacts and measure it.

    Contacts come from :func:`humanoid.contacts.detect_contacts` with the height tolerance
    of the contact check itself (2 mm by default): a sole point is on the ground when it is
    within what the report accepts as on the ground, and moves slower than 0.15 m/s (× √(g/9.81)); runs
    shorter than 3 frames are dropped. (With the detector's default 10 mm, a heel rising
    slowly from a planted foot counts as in contact up to 10 mm high and fails the 2 mm
    height check of a flawless walk.)

    Parameters
    ----------
    clip : Clip
    names : mapping, optional
        A name map (see the module docstring).
    body_mass, sex
        For derived segment masses.
    height_tol : float
        Metres, for the contact detection.
    g : float
        m/s²: the balance is measured under it, and the contacts' speed limit is scaled by
        √(g/9.81) (dynamic similarity: a walk under weaker gravity is slower throughout).
    strict : bool
        When the feet cannot be found (and the skeleton has no sole sites), raise
        :class:`~humanoid.errors.HumanoidError` (True), or return a survey of the motion alone
        (False, for drawing it): no contacts, footprints, ZMP or gait, the root joint for the
        centre of mass, and a note in the report. A name map naming a joint the skeleton does
        not have raises either way.
    """
    from .motion import Clip

    try:
        ann = annotate(clip.skeleton, names, body_mass=body_mass, sex=sex)
    except UnknownJointError:
        raise
    except HumanoidError as exc:
        if strict:
            raise
        return _motion_only(clip, names, exc)
    skel = ann.skeleton
    c = Clip(skel, clip.times, clip.root_translation, clip.local_rot, clip.fps)
    posed = PosedClip(skel, c)
    # (a foot's speeds scale with √g by dynamic similarity: on the Moon a heel rising off a planted foot
    # stays under Earth's 0.15 m/s for 2.5 times as long and would count as a contact that drifts)
    speed_tol = _SPEED_TOL * float(np.sqrt(g / B.G))
    detected = detect_contacts(posed, height_tol=height_tol, speed_tol=speed_tol)
    feet = {k: v for k, v in ann.feet.items() if k in ("left", "right")}
    if set(feet) == {"left", "right"}:
        schedule = ContactSchedule(detected.sites, detected.contact, feet=feet)
    else:
        schedule = detected
    notes = []
    if ann.derived:
        notes.append(f"derived for this skeleton: {' and '.join(ann.derived)} (stature {ann.stature:.2f} m estimated "
                     "from the legs; see humanoid.survey)")
    notes.extend(ann.notes)
    notes.append(f"contacts detected from the motion: a sole point within {height_tol * 1e3:g} mm of the ground, "
                 f"moving slower than {speed_tol:.3g} m/s, for at least 3 frames"
                 + ("" if g == B.G else f" (0.15 m/s × √(g / 9.81), g = {g:g} m/s²)"))
    floor = _floor_note(skel, c)
    if floor:
        notes.append(floor)
    report = Report(notes=tuple(notes)) + evaluate(posed, schedule=schedule, g=g, joints=ann.joints, roles=ann.roles)
    if ann.has_masses:
        com = posed.com
    else:
        com = posed.world_pos[:, skel.index(ann.roles["sacroiliac"])]
    pos = posed.sites(schedule.sites)
    support = B.support_polygons(posed, schedule)
    zmp = None
    if ann.has_masses:
        n = schedule.contact.sum(axis=-1)
        mean_h = np.where(schedule.contact, pos[..., 1], 0.0).sum(axis=-1) / np.maximum(n, 1)
        zmp = B.zmp_multibody(posed, g=g, ground_height=np.where(n > 0, mean_h, 0.0))
    try:
        gait = gait_figures(posed, schedule, joints=ann.joints)
    except (HumanoidError, ValueError):
        gait = None
    return Survey(
        clip=c,
        annotation=ann,
        schedule=schedule,
        report=report,
        com=com,
        zmp=zmp,
        support=support,
        footprints=foot_contacts(posed, schedule, schedule.feet or ann.feet),
        gait=gait,
        notes=tuple(notes),
    )
