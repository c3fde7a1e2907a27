"""Rendered previews of a clip: the skinned body on a ground grid, with its footprints and balance.

:func:`render` draws frames of a :class:`~humanoid.survey.Survey` with pyvista (VTK)
*off screen* and writes a PNG (one frame), an animated GIF (Pillow) or an MP4
(``imageio-ffmpeg``, whose wheel ships the ffmpeg binary). Drawn:

* the body: a skinned mesh posed by linear blend skinning with the clip's world
  transforms (:class:`SkinnedBody`: the file's own skinned mesh, :func:`file_body`, or
  :func:`humanoid.skin.body_mesh` of the skeleton, :func:`generated_body`), or a skeleton
  of tubes and spheres (:func:`skeleton_geometry`);
* a ground grid (0.5 m squares, a 1 m line darker) under the whole walk;
* overlays: every footprint (the sole's outline at each planted contact), blue for the
  left foot and orange for the right; the centre of mass's ground track (purple) and the
  ZMP path (green), each with a dot at the frame; the frame's support polygon (yellow);
* rigid objects (:class:`SceneObject`): a file's unskinned meshes (:func:`file_objects`:
  the object of a grasp), in their displayColor, posed by their transforms at each frame;
* the frame number and time.

The camera follows the character: it looks at a point at 0.45 of the stature above the
smoothed ground track of the root joint, at 2.8 statures, with a 30° vertical field of
view, so the body fills about two thirds of the picture's height. Where it stands is the
view (:data:`VIEWS`, :func:`camera_track`), an azimuth from the walking direction towards
the character's left and an elevation above the horizon:

* ``"follow"`` (the default): from the front left, 55° from the walking direction, 20° up;
* ``"side"``: from the character's left, 5° up, for judging the gait (it walks to the
  picture's left);
* ``"front"``: from straight ahead, 10° up;
* ``"top"``: from above (89°, from just behind, at 2.4 statures), the walking direction
  pointing up in the picture and the character's left on the picture's left.

Both angles can be given instead of the view's.

No display is needed. Where no X server is reachable (``DISPLAY`` unset, Linux), VTK is
told to open an EGL window (``VTK_DEFAULT_OPENGL_WINDOW=vtkEGLRenderWindow``): the VTK
wheels from 9.4 on render off screen through EGL, with Mesa's software renderer
(llvmpipe) when there is no GPU; that needs only the system's ``libEGL`` and Mesa's EGL
driver (Debian: ``libegl1``, ``libegl-mesa0``, ``libgl1-mesa-dri``).

Linear blend skinning
---------------------
Each vertex ``v`` has influences ``(j_k, w_k)`` and, per influence, its position ``o_k`` in
joint ``j_k``'s frame at bind time; posed at a frame with world rotations ``R`` and
positions ``p`` (:meth:`humanoid.skeleton.Skeleton.fk`)::

    x_v = Σ_k w_k (R[j_k] o_k + p[j_k])

For a mesh from a UsdSkel file, ``o_k = s · (B[j_k]⁻¹ G x)`` with the file's bind
transforms ``B``, its ``geomBindTransform`` ``G`` and the stage-to-metres scale ``s``;
:func:`humanoid.usd.read_usd` converts the stage's axes into the root joint, so the joints'
own frames, and with them ``o_k``, are the file's.
"""

from __future__ import annotations

import os
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Callable, Sequence

import numpy as np

from . import hanim, quat
from .errors import FileFormatError
from .geometry import runs
from .limits import MAX_COORDINATE, MAX_FPS, MAX_IMAGE_SIDE, MAX_PREVIEW_FRAMES, at_most, shown

if TYPE_CHECKING:
    from .motion import Clip
    from .skeleton import Skeleton
    from .survey import Survey

__all__ = [
    "SkinnedBody",
    "generated_body",
    "file_body",
    "SceneObject",
    "file_objects",
    "skeleton_geometry",
    "body_for",
    "BODIES",
    "camera_track",
    "VIEWS",
    "frames_for",
    "render",
    "check_output",
    "COLORS",
    "FORMATS",
]

#: Output formats by file extension.
FORMATS = (".png", ".gif", ".mp4")

#: Colours (RGB in [0, 1]) of what is drawn.
COLORS = {
    "background": (0.97, 0.97, 0.96),
    "ground": (0.91, 0.91, 0.89),
    "grid": (0.78, 0.78, 0.76),
    "grid_major": (0.62, 0.62, 0.60),
    "skin": (0.80, 0.76, 0.71),
    "bone": (0.78, 0.76, 0.72),
    "joint": (0.45, 0.45, 0.48),
    "left": (0.16, 0.42, 0.85),
    "right": (0.95, 0.52, 0.10),
    "com": (0.55, 0.15, 0.70),
    "zmp": (0.10, 0.65, 0.25),
    "support": (0.98, 0.84, 0.10),
    "text": (0.20, 0.20, 0.22),
    "object": (0.52, 0.58, 0.66),  # a file's object without a displayColor
}

_AZIMUTH = np.radians(55.0)
_ELEVATION = np.radians(20.0)
_DISTANCE = 2.8  # statures
_VIEW_ANGLE = 30.0  # degrees, vertical
_AIM = 0.45  # of the stature above the ground
_GRID_LINES = 1000  # ground squares along the longer side, at most
_FOLLOW_WINDOW = 1.0  # s, moving average of the root's ground track and of the heading


@dataclass(frozen=True)
class _View:
    """A camera view: azimuth from the walking direction towards the character's left and
    elevation above the horizon (radians), distance from the focal point (statures)."""

    azimuth: float
    elevation: float
    distance: float = _DISTANCE


_VIEWS = {
    "follow": _View(_AZIMUTH, _ELEVATION),
    # Square on to the plane the legs swing in, so they stand apart wherever they are apart
    # along the walk (only passing each other at mid-stance do they overlap), and nearly
    # level, the eye at about chest height: joint angles and step length read true (5°
    # foreshortens them by 0.4 %) and a foot's contact with the ground is seen edge on.
    # Not quite level: at 0° the ground is a line, at 5° a strip showing the footprints.
    "side": _View(np.radians(90.0), np.radians(5.0)),
    # Low, so the step width and the footprints show on the ground ahead of the body.
    "front": _View(0.0, np.radians(10.0)),
    # From just behind the vertical, so the picture's up (the camera's, see _camera) is
    # the walking direction; nearer than the others: from above the body is small.
    "top": _View(np.radians(180.0), np.radians(89.0), 2.4),
}

#: The camera views of :func:`render` and :func:`camera_track`.
VIEWS = tuple(_VIEWS)


# ---------------------------------------------------------------------- skinned bodies
@dataclass(frozen=True, eq=False)
class SkinnedBody:
    """A triangle mesh with linear-blend-skinning influences, ready to pose.

    Attributes
    ----------
    faces : ndarray of int, shape (F, 3)
    joints : ndarray of int, shape (V, K)
        Skeleton joint index of each influence.
    weights : ndarray, shape (V, K)
        Influence weights (rows sum to 1).
    offsets : ndarray, shape (V, K, 3)
        The vertex in each influencing joint's frame at bind time, metres.
    source : str
        Where the mesh came from.
    """

    faces: np.ndarray
    joints: np.ndarray
    weights: np.ndarray
    offsets: np.ndarray
    source: str = ""

    @classmethod
    def from_bind(cls, points, faces, joints, weights, bind_rot, bind_pos, source: str = "") -> "SkinnedBody":
        """From rest points ``(V, 3)`` and the joints' world bind rotations ``(J, 4)`` (w, x, y, z), positions ``(J, 3)``."""
        points = np.asarray(points, dtype=np.float64)
        joints = np.asarray(joints, dtype=np.int64)
        weights = np.asarray(weights, dtype=np.float64)
        bind_rot = np.asarray(bind_rot, dtype=np.float64)
        bind_pos = np.asarray(bind_pos, dtype=np.float64)
        offsets = quat.rotate(quat.conj(bind_rot[joints]), points[:, None, :] - bind_pos[joints])
        return cls(np.asarray(faces, dtype=np.int64), joints, _normalised(weights), offsets, source)

    @property
    def num_points(self) -> int:
        return int(self.joints.shape[0])

    def pose(self, world_rot, world_pos) -> np.ndarray:
        """Vertex positions ``(..., V, 3)`` for joint world rotations ``(..., J, 4)`` and positions ``(..., J, 3)``."""
        world_rot = np.asarray(world_rot, dtype=np.float64)
        world_pos = np.asarray(world_pos, dtype=np.float64)
        m = quat.to_matrix(world_rot)  # (..., J, 3, 3)
        rm = m[..., self.joints, :, :]  # (..., V, K, 3, 3)
        x = np.einsum("...vkij,vkj->...vki", rm, self.offsets) + world_pos[..., self.joints, :]
        return np.einsum("...vki,vk->...vi", x, self.weights)


def _normalised(w: np.ndarray) -> np.ndarray:
    w = np.clip(w, 0.0, None)
    s = w.sum(axis=-1, keepdims=True)
    if np.any(s <= 0):
        raise ValueError("a vertex has no positive skinning weight")
    return w / s


def generated_body(skeleton: "Skeleton") -> SkinnedBody:
    """The body of :func:`humanoid.skin.body_mesh`, bound at the skeleton's rest pose."""
    from .skin import body_mesh

    body = body_mesh(skeleton)
    rot, pos = skeleton.rest_pose()
    return SkinnedBody.from_bind(body.points, body.faces, body.joint_indices, body.joint_weights, rot, pos,
                                 source="generated (humanoid.skin.body_mesh)")


def _mesh_points(points, scale: float, what: str) -> np.ndarray:
    """A mesh's points, checked: finite, and within MAX_COORDINATE metres (at ``scale`` metres per unit)."""
    pts = np.asarray(points, dtype=np.float64)
    with np.errstate(over="ignore", invalid="ignore"):
        size = float(np.max(np.abs(pts))) * scale if pts.size else 0.0
    if not np.all(np.isfinite(pts)):
        raise FileFormatError(f"{what}: its points are not finite")
    at_most(f"{what}: its farthest point (metres)", size, MAX_COORDINATE)
    return pts


def _triangles(counts: np.ndarray, indices: np.ndarray, num_points: int | None = None, what: str = "mesh") -> np.ndarray:
    """Fan-triangulate polygons given as face vertex counts and indices (checked against each
    other and, given ``num_points``, against the points: a bad index would reach VTK)."""
    counts = np.asarray(counts, dtype=np.int64)
    indices = np.asarray(indices, dtype=np.int64)
    if counts.size and counts.min() < 0 or int(counts.sum()) != indices.size:
        raise FileFormatError(f"{what}: its faceVertexCounts add up to {int(counts.sum())} for "
                              f"{indices.size} faceVertexIndices")
    if num_points is not None and indices.size and (indices.min() < 0 or indices.max() >= num_points):
        bad = int(indices[(indices < 0) | (indices >= num_points)][0])
        raise FileFormatError(f"{what}: faceVertexIndices has {bad}, for {num_points} points")
    if counts.size and np.all(counts == 3):
        return indices.reshape(-1, 3)
    starts = np.concatenate(([0], np.cumsum(counts)[:-1]))
    tris = []
    for n in np.unique(counts):
        if n < 3:
            continue
        first = starts[counts == n]
        for k in range(1, n - 1):
            tris.append(np.stack((indices[first], indices[first + k], indices[first + k + 1]), axis=-1))
    return np.concatenate(tris) if tris else np.zeros((0, 3), np.int64)


def file_body(path, clip: "Clip") -> SkinnedBody | None:
    """The skinned meshes bound to the clip's Skeleton in a UsdSkel file, merged; None if it has none.

    ``clip`` is the file's clip as :func:`humanoid.usd.read_usd` gives it (its skeleton's
    ``meta["usd_skeleton"]`` names the Skeleton prim; joints in the file's order).
    """
    from .usd import open_stage

    with open_stage(path) as stage:
        return _file_body(stage, path, clip)


def _file_body(stage, path, clip: "Clip") -> SkinnedBody | None:
    from pxr import UsdGeom

    skel_path = clip.skeleton.meta.get("usd_skeleton")
    meshes = [(skel, sq) for skel, sq in _skinning_targets(stage)
              if (skel_path is None or str(skel.GetPrim().GetPath()) == skel_path) and sq.GetPrim().IsA(UsdGeom.Mesh)]
    if not meshes:
        return None
    skel = meshes[0][0]
    joints = [str(j) for j in skel.GetJointsAttr().Get()]
    if len(joints) != clip.skeleton.num_joints:
        return None
    bind = skel.GetBindTransformsAttr().Get()
    if bind is None or len(bind) != len(joints):
        return None
    bind = np.asarray(bind, dtype=np.float64)  # row-vector matrices
    file = shown(os.fspath(path))
    det = np.linalg.det(bind[:, :3, :3]) if np.all(np.isfinite(bind)) else np.zeros(len(bind))
    if np.any(~(np.abs(det) > 1e-12)):
        j = int(np.flatnonzero(~(np.abs(det) > 1e-12))[0])
        raise FileFormatError(f"{file}: Skeleton {skel.GetPrim().GetPath()}: the bindTransforms of joint "
                              f"{shown(joints[j].rsplit('/', 1)[-1])!r} are not finite or singular; its mesh cannot be posed")
    bind_inv = np.linalg.inv(bind)
    scale = _stage_scale(stage, skel.GetPrim(), clip)
    where = {j: k for k, j in enumerate(joints)}
    faces, idx, wts, offs = [], [], [], []
    base = 0
    for _, sq in meshes:
        mesh = UsdGeom.Mesh(sq.GetPrim())
        pts = mesh.GetPointsAttr().Get()
        counts = mesh.GetFaceVertexCountsAttr().Get()
        fvi = mesh.GetFaceVertexIndicesAttr().Get()
        if pts is None or counts is None or fvi is None or len(pts) == 0:
            continue
        what = f"{file}: mesh {sq.GetPrim().GetPath()}"
        pts = _mesh_points(pts, scale, what)
        infl = sq.ComputeVaryingJointInfluences(len(pts))
        if not infl:
            continue
        k = sq.GetNumInfluencesPerComponent()
        ji = np.asarray(infl[0], dtype=np.int64).reshape(len(pts), k)
        jw = np.asarray(infl[1], dtype=np.float64).reshape(len(pts), k)
        if not np.all(np.isfinite(jw)):
            raise FileFormatError(f"{what}: its joint weights are not finite")
        order = sq.GetJointOrder()
        if order:
            remap = np.array([where.get(str(j), -1) for j in order], dtype=np.int64)
            ji = remap[np.clip(ji, 0, len(remap) - 1)]
            jw = np.where(ji >= 0, jw, 0.0)
            ji = np.maximum(ji, 0)
        g = np.asarray(sq.GetGeomBindTransform(), dtype=np.float64)
        hom = np.column_stack((pts, np.ones(len(pts)))) @ g  # into the skeleton's space (row vectors)
        local = np.einsum("vi,vkij->vkj", hom, bind_inv[ji])[..., :3] * scale
        faces.append(_triangles(counts, fvi, len(pts), what) + base)
        idx.append(ji)
        wts.append(jw)
        offs.append(local)
        base += len(pts)
    if not faces:
        return None
    K = max(a.shape[1] for a in idx)

    def pad(a, fill):  # to K influences per vertex
        return np.concatenate((a, np.full(a.shape[:1] + (K - a.shape[1],) + a.shape[2:], fill)), axis=1)

    try:
        weights = _normalised(np.concatenate([pad(a, 0.0) for a in wts]))
    except ValueError as e:
        raise FileFormatError(f"{file}: the meshes bound to Skeleton {skel.GetPrim().GetPath()}: {e}") from None
    return SkinnedBody(
        np.concatenate(faces),
        np.concatenate([pad(a, 0) for a in idx]),
        weights,
        np.concatenate([pad(a, 0.0) for a in offs]),
        source=f"file ({', '.join(str(sq.GetPrim().GetPath()) for _, sq in meshes)})",
    )


def _stage_scale(stage, skel_prim, clip: "Clip") -> float:
    """Metres per unit of the Skeleton's space: metersPerUnit times the Skeleton prim's world scale."""
    from pxr import Usd, UsdGeom

    mpu = float(UsdGeom.GetStageMetersPerUnit(stage))
    code = float(clip.times[0] * clip.fps)
    world = np.asarray(UsdGeom.XformCache(Usd.TimeCode(code)).GetLocalToWorldTransform(skel_prim), dtype=np.float64)
    return mpu * float(np.mean(np.linalg.norm(world[:3, :3], axis=1)))


def _skinning_targets(stage):
    """``(UsdSkel.Skeleton, UsdSkel.SkinningQuery)`` of every prim skinned in the stage, by usd-core's own bindings."""
    from pxr import Usd, UsdSkel

    cache = UsdSkel.Cache()
    for prim in stage.Traverse():
        if not prim.IsA(UsdSkel.Root):
            continue
        root = UsdSkel.Root(prim)
        cache.Populate(root, Usd.PrimDefaultPredicate)
        for binding in cache.ComputeSkelBindings(root, Usd.PrimDefaultPredicate):
            for sq in binding.GetSkinningTargets():
                yield binding.GetSkeleton(), sq


# ---------------------------------------------------------------------- rigid objects
@dataclass(frozen=True, eq=False)
class SceneObject:
    """A rigid triangle mesh posed at every clip frame (an object the character handles, a prop).

    Attributes
    ----------
    name : str
        Where it came from (a file's prim path).
    points : ndarray, shape (N, 3)
        Vertices in the object's own frame, metres.
    faces : ndarray of int, shape (F, 3)
    color : tuple of float, shape (3,)
        RGB in [0, 1].
    transforms : ndarray, shape (T, 4, 4)
        Per clip frame, from the object's frame to humanoid's world (metres, Y up), acting
        on column vectors ``(x, y, z, 1)``.
    """

    name: str
    points: np.ndarray
    faces: np.ndarray
    color: tuple
    transforms: np.ndarray

    def __post_init__(self):
        points = np.asarray(self.points, dtype=np.float64)
        faces = np.asarray(self.faces, dtype=np.int64)
        transforms = np.asarray(self.transforms, dtype=np.float64)
        if points.ndim != 2 or points.shape[1] != 3 or faces.ndim != 2 or faces.shape[1] != 3:
            raise ValueError(f"object {self.name!r}: points must be (N, 3) and faces (F, 3), "
                             f"got {points.shape} and {faces.shape}")
        if faces.size and (faces.min() < 0 or faces.max() >= len(points)):
            raise ValueError(f"object {self.name!r}: a face indexes a point it does not have")
        if transforms.ndim != 3 or transforms.shape[1:] != (4, 4):
            raise ValueError(f"object {self.name!r}: transforms must be (T, 4, 4), got {transforms.shape}")
        object.__setattr__(self, "points", points)
        object.__setattr__(self, "faces", faces)
        object.__setattr__(self, "transforms", transforms)
        object.__setattr__(self, "color", tuple(float(c) for c in self.color))

    def world_points(self, frame: int) -> np.ndarray:
        """The vertices ``(N, 3)`` in humanoid's world at a clip frame."""
        m = self.transforms[frame]
        return self.points @ m[:3, :3].T + m[:3, 3]


def file_objects(path, clip: "Clip") -> list[SceneObject]:
    """The file's unskinned meshes (a grasped object, props), posed at the clip's frames; [] for a BVH file.

    Every ``UsdGeom.Mesh`` that no Skeleton skins (usd-core's skel bindings decide) is
    read, with its points at the clip's first frame, triangulated, in its displayColor
    (the mean of its values; a neutral blue-grey without one). Its transform at each
    clip frame is its local-to-world transform (``UsdGeom.XformCache``) at that frame's
    time code, ``time × timeCodesPerSecond``, so an object moved by time-sampled xformOps
    moves; it is converted to humanoid's world as :func:`humanoid.usd.read_usd` converts
    the skeleton: lengths times ``metersPerUnit``, a Z-up stage turned Y up (-90° about X).

    Parameters
    ----------
    path : str or path-like
        The file ``clip`` was read from.
    clip : Clip
        As :func:`humanoid.usd.read_usd` gives it (its times are the file's).

    Returns
    -------
    list of SceneObject
    """
    if os.fspath(path).lower().endswith(".bvh"):
        return []
    from .usd import open_stage

    with open_stage(path) as stage:
        return _file_objects(stage, path, clip)


def _file_objects(stage, path, clip: "Clip") -> list[SceneObject]:
    from pxr import Usd, UsdGeom

    skinned = {sq.GetPrim().GetPath() for _, sq in _skinning_targets(stage)}
    codes = [Usd.TimeCode(float(c)) for c in np.asarray(clip.times) * stage.GetTimeCodesPerSecond()]
    meshes = [p for p in stage.Traverse() if p.IsA(UsdGeom.Mesh) and p.GetPath() not in skinned]
    objects = (_scene_object(stage, UsdGeom.Mesh(p), codes, shown(os.fspath(path))) for p in meshes)
    return [o for o in objects if o is not None]


def _scene_object(stage, mesh, codes, file: str = "") -> SceneObject | None:
    """A mesh as a :class:`SceneObject` posed at the time codes, with its points at the first; None without triangles."""
    from pxr import UsdGeom

    pts = mesh.GetPointsAttr().Get(codes[0])
    counts = mesh.GetFaceVertexCountsAttr().Get(codes[0])
    fvi = mesh.GetFaceVertexIndicesAttr().Get(codes[0])
    if pts is None or counts is None or fvi is None or len(pts) == 0:
        return None
    what = f"{file}: mesh {mesh.GetPath()}".lstrip(": ")
    mpu = float(UsdGeom.GetStageMetersPerUnit(stage))
    pts = _mesh_points(pts, mpu, what)
    faces = _triangles(counts, fvi, len(pts), what)
    if not len(faces):
        return None
    cache = UsdGeom.XformCache()
    world = np.empty((len(codes), 4, 4))
    for f, code in enumerate(codes):
        cache.SetTime(code)
        world[f] = np.asarray(cache.GetLocalToWorldTransform(mesh.GetPrim()), dtype=np.float64).T  # Gf: row vectors
    with np.errstate(over="ignore", invalid="ignore"):
        reach = float(np.max(np.abs(world[:, :3, 3]))) * mpu
    if not np.all(np.isfinite(world)):
        raise FileFormatError(f"{what}: its transform (its xformOps, or its parents') is not finite")
    at_most(f"{what}: its translation (metres)", reach, MAX_COORDINATE)
    to_y = _stage_rotation(stage)
    # The points are given in metres, so the stage's unit goes into the translation only.
    xf = np.zeros_like(world)
    xf[:, :3, :3] = to_y @ world[:, :3, :3]
    xf[:, :3, 3] = mpu * world[:, :3, 3] @ to_y.T
    xf[:, 3, 3] = 1.0
    return SceneObject(str(mesh.GetPath()), mpu * np.asarray(pts, dtype=np.float64), faces,
                       _display_color(mesh, codes[0]), xf)


def _stage_rotation(stage) -> np.ndarray:
    """The rotation ``(3, 3)`` from the stage's axes to humanoid's Y up: :func:`humanoid.usd.read_usd`'s."""
    from pxr import UsdGeom

    from .usd import Y_TO_Z  # the one rotation humanoid.usd writes and reads Z-up stages with

    if str(UsdGeom.GetStageUpAxis(stage)) == "Z":
        return quat.to_matrix(quat.conj(Y_TO_Z))
    return np.eye(3)


def _display_color(mesh, code) -> tuple[float, float, float]:
    primvar = mesh.GetDisplayColorPrimvar()
    values = primvar.ComputeFlattened(code) if primvar and primvar.HasValue() else None
    if values is None or len(values) == 0:
        return COLORS["object"]
    return tuple(float(c) for c in np.clip(np.asarray(values, dtype=np.float64).reshape(-1, 3).mean(axis=0), 0.0, 1.0))



#: What :func:`body_for` can draw.
BODIES = ("auto", "file", "generated", "skeleton")


def body_for(path, clip: "Clip", kind: str = "auto") -> SkinnedBody | None:
    """The body to draw for a clip read from ``path``; None draws the skeleton as tubes and spheres.

    ``kind``: ``"file"`` the file's skinned mesh (a UsdSkel file's; raises ``ValueError``
    when it has none), ``"generated"`` :func:`generated_body`, ``"skeleton"`` None, and
    ``"auto"`` the file's mesh if it has one, else the generated body when the skeleton has
    the H-Anim joints of :func:`humanoid.skin.body_mesh`'s anatomical body, else None.
    """
    if kind not in BODIES:
        raise ValueError(f"body must be one of {', '.join(BODIES)}, got {kind!r}")
    if kind == "skeleton":
        return None
    if kind == "generated":
        return generated_body(clip.skeleton)
    usd = not os.fspath(path).lower().endswith(".bvh")
    mesh = file_body(path, clip) if usd else None
    if kind == "file":
        if mesh is None:
            raise ValueError(f"{os.fspath(path)}: no skinned mesh bound to the skeleton; "
                             "use the generated body or the skeleton")
        return mesh
    if mesh is not None:
        return mesh
    if all(n in clip.skeleton for n in hanim.LOA1):  # humanoid.skin.body_mesh's anatomical body
        return generated_body(clip.skeleton)
    return None


# ---------------------------------------------------------------------- the skeleton as tubes
def skeleton_geometry(skeleton: "Skeleton", world_rot, world_pos) -> tuple[np.ndarray, np.ndarray]:
    """Bone segments ``(B, 2, 3)`` (parent → child, and joint → end site) and joint centres ``(J, 3)`` of one frame."""
    world_rot = np.asarray(world_rot)
    world_pos = np.asarray(world_pos)
    segs = [(world_pos[p], world_pos[j]) for j, p in enumerate(skeleton.parents) if p >= 0
            and np.linalg.norm(skeleton.rest_translation[j]) > 1e-6]
    ends = [s for s in skeleton.sites if s.kind in ("end", "fingertip") and not skeleton.children(s.joint)]
    if ends:
        tips = skeleton.site_positions(world_rot, world_pos, ends)
        segs += [(world_pos[s.joint], tip) for s, tip in zip(ends, tips)]
    return np.array(segs, dtype=np.float64).reshape(-1, 2, 3), world_pos


# ---------------------------------------------------------------------- camera
def _moving_average(x: np.ndarray, t: np.ndarray, window: float) -> np.ndarray:
    """Centred moving average over ``window`` seconds, the window narrowed symmetrically at the ends (no lag)."""
    if x.shape[0] < 2:
        return np.array(x, dtype=np.float64)
    half = np.minimum.reduce([np.full(t.shape, window / 2), t - t[0], t[-1] - t])
    c = np.concatenate((np.zeros((1,) + x.shape[1:]), np.cumsum(x, axis=0)))
    eps = 1e-9 * max(1.0, float(np.abs(t).max()))
    lo = np.searchsorted(t, t - half - eps, side="left")
    hi = np.searchsorted(t, t + half + eps, side="right")
    return (c[hi] - c[lo]) / (hi - lo).reshape((-1,) + (1,) * (x.ndim - 1))


def camera_track(survey: "Survey", view: str = "follow", azimuth: float | None = None,
                 elevation: float | None = None) -> tuple[np.ndarray, np.ndarray, float]:
    """Where the camera looks and from where, per frame: ``(focal (T, 3), position (T, 3), view angle °)``.

    The focal point is the root joint's ground track averaged over 1 s, at 0.45 of the
    stature; the walking direction is the CoM's displacement over 1 s (the hips' facing
    when slower than 0.1 m/s), averaged over 1 s as an angle. The camera stands at the
    view's azimuth and elevation from the focal point, 2.8 statures away (the top view
    2.4).

    Parameters
    ----------
    survey : Survey
    view : {"follow", "side", "front", "top"}
        ``"follow"``: from the character's front left, 55° from its walking direction, 20°
        up; ``"side"``: from its left (90°), 5° up; ``"front"``: from straight ahead, 10°
        up; ``"top"``: from above (89° up, from behind: the walking direction points up
        in the picture).
    azimuth, elevation : float, optional
        Radians, overriding the view's: the azimuth from the walking direction towards the
        character's left (π/2 its left side, -π/2 its right, π behind), the elevation
        above the horizon, within ±π/2.

    Raises
    ------
    ValueError
        An unknown view, a non-finite angle or an elevation beyond ±π/2.
    """
    focal, eye, _ = _camera(survey, view, azimuth, elevation)
    return focal, eye, _VIEW_ANGLE


def _view_of(view: str, azimuth: float | None, elevation: float | None) -> _View:
    """The named view with its angles overridden where given."""
    if view not in _VIEWS:
        raise ValueError(f"view must be one of {', '.join(VIEWS)}, got {view!r}")
    v = _VIEWS[view]
    az = v.azimuth if azimuth is None else _finite_angle(azimuth, "azimuth")
    el = v.elevation if elevation is None else _finite_angle(elevation, "elevation")
    if abs(el) > np.pi / 2:  # past the vertical the picture would stand on its head
        raise ValueError(f"elevation must be within ±π/2 (±90°), got {el!r} rad")
    return _View(az, el, v.distance)


def _finite_angle(value, name: str) -> float:
    try:
        a = float(value)
    except (TypeError, ValueError):
        a = np.nan
    if not np.isfinite(a):
        raise ValueError(f"{name} must be a finite angle in radians, got {value!r}")
    return a


def _camera(survey: "Survey", view: str, azimuth: float | None, elevation: float | None):
    """Focal points ``(T, 3)``, camera positions ``(T, 3)`` and the camera's up vectors ``(T, 3)``."""
    v = _view_of(view, azimuth, elevation)
    focal, fwd, left = _walking_frame(survey)
    up = np.array([0.0, 1.0, 0.0])
    across = np.sin(v.azimuth) * left + np.cos(v.azimuth) * fwd  # horizontal, towards the camera
    look = np.cos(v.elevation) * across + np.sin(v.elevation) * up
    # The picture's up: world up seen by the camera, i.e. the unit vector at right angles
    # to the line of sight in its vertical plane; unlike world up it stays defined looking
    # straight down, where it points away from the camera's side (from behind: ahead).
    view_up = np.cos(v.elevation) * up - np.sin(v.elevation) * across
    return focal, focal + v.distance * survey.annotation.stature * look, view_up


def _walking_frame(survey: "Survey") -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The focal points ``(T, 3)`` and the walking direction and the character's left ``(T, 3)``, horizontal."""
    clip = survey.clip
    t = clip.times
    H = survey.annotation.stature
    _, world_pos = clip.world()
    root = world_pos[:, 0]
    ground = _moving_average(root[:, [0, 2]], t, _FOLLOW_WINDOW)
    com = survey.com[:, [0, 2]]
    lo = np.searchsorted(t, t - _FOLLOW_WINDOW / 2, side="left")
    hi = np.searchsorted(t, t + _FOLLOW_WINDOW / 2, side="right") - 1
    disp = com[hi] - com[lo]
    speed = np.linalg.norm(disp, axis=-1) / np.maximum(t[hi] - t[lo], 1e-9)
    facing = _facing(survey, world_pos)
    heading = np.where(speed > 0.1, np.arctan2(disp[:, 0], disp[:, 1]), np.arctan2(facing[:, 0], facing[:, 1]))
    heading = np.unwrap(heading)
    heading = _moving_average(heading, t, _FOLLOW_WINDOW)
    fwd = np.stack((np.sin(heading), np.zeros_like(heading), np.cos(heading)), axis=-1)
    left = np.stack((np.cos(heading), np.zeros_like(heading), -np.sin(heading)), axis=-1)
    focal = np.column_stack((ground[:, 0], np.full(len(t), _AIM * H), ground[:, 1]))
    return focal, fwd, left


def _facing(survey: "Survey", world_pos: np.ndarray) -> np.ndarray:
    skel = survey.clip.skeleton
    roles = survey.annotation.roles
    if "l_hip" in roles and "r_hip" in roles and roles["l_hip"] in skel and roles["r_hip"] in skel:
        lr = world_pos[:, skel.index(roles["l_hip"])] - world_pos[:, skel.index(roles["r_hip"])]
        f = np.stack((-lr[:, 2], lr[:, 0]), axis=-1)  # (left - right) × up, on the ground
        n = np.linalg.norm(f, axis=-1, keepdims=True)
        return np.where(n > 1e-9, f / np.where(n > 0, n, 1.0), [0.0, 1.0])
    return np.tile([0.0, 1.0], (world_pos.shape[0], 1))


# ---------------------------------------------------------------------- frames
def frames_for(clip: "Clip", fps: float) -> np.ndarray:
    """Clip frames for an output at ``fps``: the nearest frame to every ``1 / fps`` from the first."""
    if not (np.isfinite(fps) and fps > 0):
        raise ValueError(f"fps must be a positive number, got {fps!r}")
    t = clip.times
    # (counted before the frames are: a high fps or a long clip must not allocate them)
    count = np.floor((t[-1] - t[0]) * fps + 1e-9) + 1
    at_most(f"the frames of {t[-1] - t[0]:.6g} s at {fps:.6g} fps", count, MAX_PREVIEW_FRAMES)
    n = int(count)
    want = t[0] + np.arange(n) / fps
    k = np.clip(np.searchsorted(t, want), 1, len(t) - 1) if len(t) > 1 else np.zeros(n, np.int64)
    if len(t) > 1:
        k = np.where(np.abs(t[k - 1] - want) <= np.abs(t[k] - want), k - 1, k)
    return k.astype(np.int64)


# ---------------------------------------------------------------------- rendering
def _offscreen_setup() -> None:
    """Make VTK render without a display: EGL when no X server is named (Linux)."""
    if sys.platform.startswith("linux") and not os.environ.get("DISPLAY") and not os.environ.get("WAYLAND_DISPLAY"):
        os.environ.setdefault("VTK_DEFAULT_OPENGL_WINDOW", "vtkEGLRenderWindow")


def _vertex_normals(points: np.ndarray, faces: np.ndarray) -> np.ndarray:
    a, b, c = points[faces[:, 0]], points[faces[:, 1]], points[faces[:, 2]]
    fn = np.cross(b - a, c - a)
    n = np.zeros_like(points)
    for k in range(3):
        for axis in range(3):
            n[:, axis] += np.bincount(faces[:, k], weights=fn[:, axis], minlength=len(points))
    length = np.linalg.norm(n, axis=-1, keepdims=True)
    return n / np.where(length > 0, length, 1.0)


def _polygon_faces(n: int) -> np.ndarray:
    return np.concatenate(([n], np.arange(n)))


def _triangle_cells(faces: np.ndarray) -> np.ndarray:
    """VTK's cell array ``(4 F,)`` of triangles ``(F, 3)``: a count, then the indices, per face."""
    return np.column_stack((np.full(len(faces), 3), faces)).ravel()


class _Scene:
    """One off-screen plotter with every actor; :meth:`draw` poses it at a frame and grabs the picture."""

    def __init__(self, survey: "Survey", body: SkinnedBody | None, size, *, overlays: bool, ground: bool,
                 view: str = "follow", azimuth: float | None = None, elevation: float | None = None,
                 objects: Sequence[SceneObject] = ()):
        import pyvista as pv

        self.pv = pv
        self.survey = survey
        self.body = body
        self.overlays = overlays
        clip = survey.clip
        self.world_rot, self.world_pos = clip.world()
        self.focal, self.eye, self.view_up = _camera(survey, view, azimuth, elevation)
        H = survey.annotation.stature
        self.H = H
        pl = pv.Plotter(off_screen=True, window_size=[int(size[0]), int(size[1])], lighting="light kit")
        pl.set_background(COLORS["background"])
        self.plotter = pl
        pl.camera.view_angle = _VIEW_ANGLE
        pl.camera.clipping_range = (0.05 * H, 40.0 * H)
        if ground:
            self._add_ground()
        if overlays:
            self._add_overlays()
        self._add_objects(objects)
        if body is not None:
            pts = body.pose(self.world_rot[0], self.world_pos[0])
            self.mesh = pv.PolyData(pts, _triangle_cells(body.faces))
            self.mesh.point_data["Normals"] = _vertex_normals(pts, body.faces)
            self.mesh.point_data.active_normals_name = "Normals"
            # The normals are computed here at every frame (pyvista's smooth_shading would shade a copy).
            self.mesh_actor = pl.add_mesh(self.mesh, color=COLORS["skin"], specular=0.15, specular_power=12,
                                          diffuse=0.85, ambient=0.12, name="body")
            self.mesh_actor.prop.interpolation = "gouraud"
            self.mesh_actor.mapper.SetScalarVisibility(False)
        else:
            self.mesh = None
            skel = clip.skeleton
            shortest = np.full(skel.num_joints, np.inf)
            lengths = skel.bone_lengths
            for j, p in enumerate(skel.parents):
                if p >= 0 and lengths[j] > 1e-6:
                    shortest[j] = min(shortest[j], lengths[j])
                    shortest[p] = min(shortest[p], lengths[j])
            self._ball_radius = np.clip(0.4 * shortest, 0.006 * H, 0.017 * H)
            head = survey.annotation.roles.get("skullbase")
            tops = [st for st in skel.sites if head in skel and st.joint == skel.index(head) and st.kind == "end"]
            self._head = (skel.index(head), tops[0]) if tops else None
            self.head = pv.Sphere(radius=1.0, theta_resolution=24, phi_resolution=16)
            self._head_rest = np.array(self.head.points)
            self.bones = pv.PolyData()
            self.joints = pv.PolyData()
            self._pose_skeleton(0)
            pl.add_mesh(self.bones, color=COLORS["bone"], smooth_shading=True, specular=0.2, name="bones")
            pl.add_mesh(self.joints, color=COLORS["joint"], smooth_shading=True, specular=0.3, name="joints")
            if self._head is not None:
                pl.add_mesh(self.head, color=COLORS["bone"], smooth_shading=True, specular=0.2, name="head")
        self.text = pl.add_text("", position="upper_left", font_size=max(6, int(size[1]) // 60),
                                color=COLORS["text"], name="label")
        if overlays and min(size) >= 200:
            legend = [["left foot", COLORS["left"]], ["right foot", COLORS["right"]]] if survey.footprints else []
            legend.append(["CoM" if survey.annotation.has_masses else "pelvis", COLORS["com"]])
            if survey.zmp is not None:
                legend.append(["ZMP", COLORS["zmp"]])
            if survey.schedule.sites:
                legend.append(["support", COLORS["support"]])
            pl.add_legend(legend, bcolor=(1.0, 1.0, 1.0), border=False, size=(0.16, 0.03 * len(legend)),
                          loc="upper right", face="rectangle", background_opacity=0.7)
        pl.enable_anti_aliasing("msaa", multi_samples=4)

    # -- static geometry
    def _extent(self) -> tuple[float, float, float, float]:
        pts = [self.world_pos[:, 0, [0, 2]]]
        pts += [fp.outline[:, [0, 2]] for fp in self.survey.footprints]
        xz = np.concatenate(pts)
        m = 1.2 * self.H
        return xz[:, 0].min() - m, xz[:, 0].max() + m, xz[:, 1].min() - m, xz[:, 1].max() + m

    def _add_ground(self) -> None:
        pv = self.pv
        x0, x1, z0, z1 = self._extent()
        # 0.5 m squares, a line every 1 m darker; over a ground wider than _GRID_LINES squares
        # (500 m) the squares grow tenfold until it is not (the lines are drawn one by one)
        step = 0.5
        while max(x1 - x0, z1 - z0) / step > _GRID_LINES:
            step *= 10.0
        major_step = 2.0 * step
        x0, z0 = np.floor(x0 / step) * step, np.floor(z0 / step) * step
        x1, z1 = np.ceil(x1 / step) * step, np.ceil(z1 / step) * step
        y = -0.002 * self.H
        plane = pv.PolyData(np.array([[x0, y, z0], [x1, y, z0], [x1, y, z1], [x0, y, z1]]), _polygon_faces(4))
        self.plotter.add_mesh(plane, color=COLORS["ground"], lighting=False, name="ground")
        minor, major = [], []
        for x in np.arange(x0, x1 + 1e-9 * step, step):
            k = x / major_step
            (major if abs(k - round(k)) < 1e-6 else minor).append([[x, 0.0, z0], [x, 0.0, z1]])
        for z in np.arange(z0, z1 + 1e-9 * step, step):
            k = z / major_step
            (major if abs(k - round(k)) < 1e-6 else minor).append([[x0, 0.0, z], [x1, 0.0, z]])
        for name, segs, color, width in (("grid", minor, COLORS["grid"], 1.0),
                                         ("grid_major", major, COLORS["grid_major"], 1.5)):
            if segs:
                self.plotter.add_mesh(_lines(pv, np.array(segs)), color=color, line_width=width, lighting=False, name=name)

    def _add_overlays(self) -> None:
        pv = self.pv
        s = self.survey
        lift = 0.001 * self.H
        for k, fp in enumerate(s.footprints):
            pts = fp.outline + [0.0, lift, 0.0]
            color = COLORS["left"] if fp.foot == "left" else COLORS["right"] if fp.foot == "right" else COLORS["joint"]
            poly = pv.PolyData(pts, _polygon_faces(len(pts)))
            self.plotter.add_mesh(poly, color=color, opacity=0.7, lighting=False, name=f"footprint_{k}")
            ring = np.vstack((pts, pts[:1])) + [0.0, lift, 0.0]
            self.plotter.add_mesh(pv.lines_from_points(ring), color=color, line_width=2.0, lighting=False,
                                  name=f"footprint_edge_{k}")
        y = 3 * lift
        com = np.column_stack((s.com[:, 0], np.full(len(s.com), y), s.com[:, 2]))
        self.plotter.add_mesh(pv.lines_from_points(com), color=COLORS["com"], line_width=2.0, lighting=False,
                              name="com_path")
        self.com_dot = pv.PolyData(pv.Disc(inner=0.0, outer=0.018 * self.H, c_res=24, normal=(0, 1, 0)))
        self._dot_rest_com = np.array(self.com_dot.points)
        self.plotter.add_mesh(self.com_dot, color=COLORS["com"], lighting=False, name="com_dot")
        self.zmp_dot = None
        if s.zmp is not None:
            near = s.zmp_drawable()  # raw capture: the ZMP's noise would scribble over the scene
            zmp = np.column_stack((s.zmp[:, 0], np.full(len(s.zmp), 2 * y), s.zmp[:, 1]))
            for a, b in zip(*runs(near)):
                if b > a:
                    self.plotter.add_mesh(pv.lines_from_points(zmp[a : b + 1]), color=COLORS["zmp"], line_width=2.0,
                                          lighting=False, name=f"zmp_path_{a}")
            self.zmp_ok = near
            self.zmp_dot = pv.PolyData(pv.Disc(inner=0.0, outer=0.014 * self.H, c_res=24, normal=(0, 1, 0)))
            self._dot_rest_zmp = np.array(self.zmp_dot.points)
            self.zmp_dot_actor = self.plotter.add_mesh(self.zmp_dot, color=COLORS["zmp"], lighting=False, name="zmp_dot")
        # placeholders, replaced at every frame (pyvista will not add an empty mesh)
        tri = np.array([[0.0, 0.0, 0.0], [1e-3, 0.0, 0.0], [0.0, 0.0, 1e-3]])
        self.support = pv.PolyData(tri, _polygon_faces(3))
        self.support_edge = pv.lines_from_points(tri)
        self.support_actor = self.plotter.add_mesh(self.support, color=COLORS["support"], opacity=0.6, lighting=False,
                                                   name="support")
        self.support_edge_actor = self.plotter.add_mesh(self.support_edge, color=(0.75, 0.6, 0.0), line_width=2.5,
                                                        lighting=False, name="support_edge")

    def _add_objects(self, objects: Sequence[SceneObject]) -> None:
        self.objects = []
        for k, obj in enumerate(objects):
            poly = self.pv.PolyData(obj.world_points(0), _triangle_cells(obj.faces))
            # flat shading: VTK lights each face by its own normal, so a box keeps its edges
            self.plotter.add_mesh(poly, color=obj.color, specular=0.2, diffuse=0.85, ambient=0.15, name=f"object_{k}")
            self.objects.append((obj, poly))

    # -- per frame
    def _pose_skeleton(self, f: int) -> None:
        pv = self.pv
        segs, joints = skeleton_geometry(self.survey.clip.skeleton, self.world_rot[f], self.world_pos[f])
        r = 0.011 * self.H
        tubes = _lines(pv, segs).tube(radius=r, n_sides=14, capping=True) if len(segs) else pv.PolyData()
        # joints a bone's length apart (spine, fingers) get smaller balls than the limbs' joints
        balls = pv.PolyData(joints)
        balls["radius"] = self._ball_radius
        balls = balls.glyph(geom=pv.Sphere(radius=1.0, theta_resolution=14, phi_resolution=10), scale="radius",
                            orient=False)
        self.bones.copy_from(tubes)
        self.joints.copy_from(balls)
        if self._head is not None:  # the skull: a ball from the head joint to the top of the head
            j, top = self._head
            a = self.world_pos[f, j]
            b = self.survey.clip.skeleton.site_positions(self.world_rot[f], self.world_pos[f], [top])[0]
            self.head.points[:] = self._head_rest * (0.5 * np.linalg.norm(b - a)) + 0.5 * (a + b)
            self.head.Modified()

    def draw(self, f: int) -> np.ndarray:
        s = self.survey
        if self.mesh is not None:
            pts = self.body.pose(self.world_rot[f], self.world_pos[f])
            self.mesh.points[:] = pts
            self.mesh.point_data["Normals"] = _vertex_normals(pts, self.body.faces)
            self.mesh.point_data.active_normals_name = "Normals"
            self.mesh.Modified()
        else:
            self._pose_skeleton(f)
        for obj, poly in self.objects:
            poly.points[:] = obj.world_points(f)
            poly.Modified()
        if self.overlays:
            lift = 0.004 * self.H
            c = s.com[f]
            self.com_dot.points[:] = self._dot_rest_com + [c[0], lift, c[2]]
            self.com_dot.Modified()
            if self.zmp_dot is not None:
                self.zmp_dot_actor.SetVisibility(bool(self.zmp_ok[f]))
                if self.zmp_ok[f]:
                    z = s.zmp[f]
                    self.zmp_dot.points[:] = self._dot_rest_zmp + [z[0], 1.5 * lift, z[1]]
                    self.zmp_dot.Modified()
            poly = s.support[f]
            if len(poly) >= 3:
                y = np.full(len(poly), 0.002 * self.H)
                pts = np.column_stack((poly[:, 0], y, poly[:, 1]))
                self.support.copy_from(self.pv.PolyData(pts, _polygon_faces(len(pts))))
                ring = np.vstack((pts, pts[:1])) + [0.0, 0.0005 * self.H, 0.0]
                self.support_edge.copy_from(self.pv.lines_from_points(ring))
            visible = len(poly) >= 3
            self.support_actor.SetVisibility(visible)
            self.support_edge_actor.SetVisibility(visible)
        cam = self.plotter.camera
        cam.focal_point = tuple(self.focal[f])
        cam.position = tuple(self.eye[f])
        cam.up = tuple(self.view_up[f])
        cam.clipping_range = (0.05 * self.H, 40.0 * self.H)
        t = s.clip.times[f]  # the file's frame number (a clip cut from it keeps its times)
        self.text.SetText(2, f"frame {int(round(t * s.clip.fps))}   t = {t:.2f} s")  # 2: the upper left corner
        self.plotter.render()
        return np.asarray(self.plotter.screenshot(return_img=True))

    def close(self) -> None:
        self.plotter.close()


def _lines(pv, segs: np.ndarray):
    segs = np.asarray(segs, dtype=np.float64).reshape(-1, 2, 3)
    n = len(segs)
    cells = np.column_stack((np.full(n, 2), 2 * np.arange(n), 2 * np.arange(n) + 1)).ravel()
    return pv.PolyData(segs.reshape(-1, 3), lines=cells)


# ---------------------------------------------------------------------- writing
def check_output(out) -> tuple[Path, str]:
    """The output path and its extension; ``ValueError`` for an unknown extension, ``FileNotFoundError`` for no directory."""
    path = Path(os.fspath(out))
    ext = path.suffix.lower()
    if ext not in FORMATS:
        raise ValueError(f"output {str(path)!r}: the extension must be one of {', '.join(FORMATS)}")
    if not path.parent.is_dir():
        raise FileNotFoundError(f"output {str(path)!r}: no directory {str(path.parent)!r}")
    return path, ext


def plan(clip: "Clip", out, *, frames: Sequence[int] | None = None, size=(640, 480), fps: float | None = None):
    """What :func:`render` would render, checked before any work (a caller may call it before
    surveying the clip): ``(path, extension, (width, height), fps, frames)``. The output's
    extension and folder, the size (16 to MAX_IMAGE_SIDE pixels a side), the frame rate
    (positive, at most MAX_FPS), the frames (in the clip, at most MAX_PREVIEW_FRAMES: counted
    before they are listed); for a ``.png`` the first of ``frames``, by default the middle one."""
    path, ext = check_output(out)
    w, h = (int(v) for v in size)
    side = int(MAX_IMAGE_SIDE)
    if w < 16 or h < 16 or w > side or h > side:
        raise ValueError(f"size must be between 16 and {side} pixels each way, got {shown(w)}x{shown(h)} "
                         f"({MAX_IMAGE_SIDE.reason})")
    T = clip.num_frames
    fps = 25.0 if fps is None else float(fps)
    if not (np.isfinite(fps) and fps > 0):
        raise ValueError(f"fps must be a positive number, got {fps!r}")
    at_most("fps", fps, MAX_FPS)
    if frames is None:
        frames = [T // 2] if ext == ".png" else frames_for(clip, fps)
    at_most("the frames to render", len(frames), MAX_PREVIEW_FRAMES)
    frames = [int(f) for f in frames]
    if not frames:
        raise ValueError("no frames to render")
    for f in frames:
        if not 0 <= f < T:
            raise ValueError(f"frame {f} is out of range: the clip has frames 0..{T - 1}")
    if ext == ".png":
        frames = frames[:1]
    return path, ext, (w, h), fps, frames


def _mp4_writer(path: Path, size, fps: float):
    try:
        import imageio_ffmpeg
    except ImportError:
        raise ValueError("writing .mp4 needs the imageio-ffmpeg package (pip install imageio-ffmpeg: its wheel "
                         "ships ffmpeg); write a .gif instead") from None
    if size[0] % 2 or size[1] % 2:
        raise ValueError(f"an .mp4 (H.264, yuv420p) needs an even width and height, got {size[0]}x{size[1]}")
    writer = imageio_ffmpeg.write_frames(str(path), (int(size[0]), int(size[1])), fps=float(fps), codec="libx264",
                                         pix_fmt_out="yuv420p", macro_block_size=1, quality=7,
                                         output_params=["-movflags", "+faststart"])
    writer.send(None)
    return writer


def render(
    survey: "Survey",
    out,
    *,
    frames: Sequence[int] | None = None,
    size: tuple[int, int] = (640, 480),
    fps: float | None = None,
    body: SkinnedBody | None = None,
    overlays: bool = True,
    ground: bool = True,
    view: str = "follow",
    azimuth: float | None = None,
    elevation: float | None = None,
    objects: Sequence[SceneObject] = (),
    progress: Callable[[int, int], None] | None = None,
) -> Path:
    """Render frames of a surveyed clip off screen and write them to ``out``.

    Parameters
    ----------
    survey : Survey
        From :func:`humanoid.survey.survey` (the clip, its footprints, CoM, ZMP, support polygons).
    out : str or path-like
        ``.png`` (the first of ``frames``), ``.gif`` or ``.mp4``. Written to a temporary file
        beside it and renamed over it.
    frames : sequence of int, optional
        Clip frame indices, in order; for a ``.png`` the middle frame by default, else the
        frames of ``fps`` (:func:`frames_for`).
    size : (int, int)
        Width and height in pixels.
    fps : float, optional
        Frame rate of a GIF or MP4 (default 25; a GIF's frame time is rounded to 10 ms).
    body : SkinnedBody, optional
        The mesh to pose; the skeleton as tubes and spheres when None.
    overlays : bool
        Footprints, CoM and ZMP paths, support polygon.
    ground : bool
        The ground plane and grid.
    view : {"follow", "side", "front", "top"}
        The camera's view (:func:`camera_track`): from the character's front left, its left
        side, ahead or above, following it.
    azimuth, elevation : float, optional
        Radians, overriding the view's (:func:`camera_track`).
    objects : sequence of SceneObject
        Rigid meshes to draw too, posed at each frame (:func:`file_objects`: a file's
        grasped object); each with a transform for every clip frame.
    progress : callable, optional
        Called as ``progress(done, total)`` after each frame.

    Returns
    -------
    pathlib.Path
    """
    path, ext, (w, h), fps, frames = plan(survey.clip, out, frames=frames, size=size, fps=fps)
    _view_of(view, azimuth, elevation)  # a bad view fails before anything is rendered
    T = survey.clip.num_frames
    objects = list(objects)
    for obj in objects:
        if len(obj.transforms) != T:
            raise ValueError(f"object {obj.name!r} has {len(obj.transforms)} transforms for the clip's {T} frames")
    tmp = path.with_name(f".{path.name}.tmp{ext}")
    writer = _mp4_writer(tmp, (w, h), fps) if ext == ".mp4" else None
    _offscreen_setup()
    scene = None
    images = []
    try:
        scene = _Scene(survey, body, (w, h), overlays=overlays, ground=ground, view=view, azimuth=azimuth,
                       elevation=elevation, objects=objects)
        for k, f in enumerate(frames):
            img = scene.draw(f)
            if img.shape[:2] != (h, w):
                raise RuntimeError(f"VTK rendered {img.shape[1]}x{img.shape[0]} pixels instead of {w}x{h}")
            if writer is not None:
                writer.send(np.ascontiguousarray(img[..., :3]))
            else:
                images.append(img[..., :3].copy())
            if progress is not None:
                progress(k + 1, len(frames))
        if writer is not None:
            writer.close()
            writer = None
        else:
            _save_images(tmp, ext, images, fps)
        os.replace(tmp, path)
    finally:
        if scene is not None:
            scene.close()
        if writer is not None:
            writer.close()
        if tmp.exists():
            tmp.unlink()
    return path


def _save_images(tmp: Path, ext: str, images: list, fps: float) -> None:
    from PIL import Image

    pics = [Image.fromarray(np.asarray(im, dtype=np.uint8)) for im in images]
    if ext == ".png":
        pics[0].save(tmp, format="PNG")
        return
    # One adaptive palette for the whole animation keeps colours from flickering between frames.
    palette = pics[len(pics) // 2].quantize(colors=255, method=Image.Quantize.MEDIANCUT)
    frames = [p.quantize(palette=palette, dither=Image.Dither.NONE) for p in pics]
    duration = max(20, int(round(100.0 / fps)) * 10)  # GIF frame times are in 10 ms steps, ≥ 20 ms in browsers
    frames[0].save(tmp, format="GIF", save_all=True, append_images=frames[1:], duration=duration, loop=0,
                   optimize=False, disposal=1)
