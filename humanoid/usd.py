"""UsdSkel files: write a :class:`~humanoid.motion.Clip` that DCCs open as-is, read any UsdSkel file.

What :func:`write_usd` writes
-----------------------------
::

    /Humanoid                  SkelRoot (defaultPrim, kind component), SkelBindingAPI, skel:skeleton
    /Humanoid/Skeleton         Skeleton: joints, bindTransforms, restTransforms, skel:animationSource,
                               and the rig's masses, centres of mass, limits and sites (humanoid:*)
    /Humanoid/Skeleton/Animation   SkelAnimation: joints, translations, rotations, scales per frame
    /Humanoid/Body             Mesh skinned to the Skeleton (skin=True)
    /Humanoid/<extra>          unskinned meshes, curves, points (extras=...: an object, Debug/...)

* ``Skeleton.joints`` are the skeleton's joint paths (``humanoid_root/sacroiliac/l_hip``),
  parents before children. ``restTransforms`` (joint-local) and ``bindTransforms``
  (world space, from the rest transforms by forward kinematics) are authored for every joint.
* The animation holds every joint, every frame: ``translations`` (the root's from the clip,
  the other joints' rest translations), ``rotations`` (``quatf``) and ``scales`` (all 1;
  usd-core and Blender ignore an animation without them), time-sampled on integer time
  codes ``round(times * fps)`` with ``timeCodesPerSecond = framesPerSecond = fps``.
* Quaternions: ``Vt.QuatfArray.FromNumpy`` reads memory as ``(i, j, k, real)`` -- the layout
  of ``GfQuatf`` -- and ``numpy.asarray`` of a ``QuatfArray`` gives that order back, while
  ``Gf.Quatf(real, i, j, k)`` and the ``.usda`` text put the real part first. So humanoid's
  ``(w, x, y, z)`` goes out in :func:`humanoid.quat.to_xyzw` order (``_to_xyzw_float32``, tested
  equal to it) and comes back through :func:`humanoid.quat.from_xyzw`.
* Gf matrices act on row vectors (translation in the last row); humanoid's column-vector
  matrices are transposed in one place, :func:`_gf_matrices`.
* ``up_axis="Z"`` rotates the character by +90° about X (Y up → Z up, +Z forward → −Y):
  the root joint's rest and animated transforms, the bind transforms, the mesh and the extra
  geometry are converted, the other joints' local transforms are unchanged.
  ``meters_per_unit`` (1 by default; 0.01 for centimetres) scales every length written:
  translations, rest and bind transforms, mesh points, the rig's lengths.

Frames, not keys, by default
----------------------------
USD interpolates between time samples by itself: linearly for translations and by slerp
(shortest arc) for quaternions -- piecewise, with angular-velocity jumps at every sample --
not with humanoid's squad or Hermite curves. A file holding only the keys
(:func:`write_usd_keys`) therefore plays back a different motion between the keys; the
baked frames of :func:`write_usd` play back exactly what humanoid computed.

Reading
-------
:func:`read_usd` reads any UsdSkel file through usd-core's own evaluation objects
(``UsdSkel.Cache`` → ``SkeletonQuery`` → ``AnimQuery`` and its ``AnimMapper``) and converts
it to humanoid's conventions (metres, Y up); :func:`usd_info` summarises a file cheaply.

Examples
--------
>>> import os, tempfile
>>> import numpy as np
>>> from humanoid import quat
>>> from humanoid.motion import Clip
>>> from humanoid.skeleton import Skeleton
>>> skel = Skeleton(["hips", "knee"], [-1, 0], [[0.0, 0.9, 0.0], [0.0, -0.45, 0.0]])
>>> rot = np.broadcast_to(quat.from_axis_angle([1.0, 0.0, 0.0], 0.3), (3, 2, 4))
>>> clip = Clip(skel, np.arange(3) / 30.0, [[0.0, 0.9, 0.1 * k] for k in range(3)], rot, 30.0)
>>> path = os.path.join(tempfile.mkdtemp(), "walk.usda")
>>> _ = write_usd(path, clip, skin=False)
>>> back = read_usd(path)
>>> back.skeleton.names, back.num_frames, back.fps
(('hips', 'knee'), 3, 30.0)
>>> bool(np.allclose(back.world()[1], clip.world()[1], atol=1e-6))
True
>>> usd_info(path)["frames"]
3
"""

from __future__ import annotations

import contextlib
import json
import os
import re
import warnings
from pathlib import Path

import numpy as np

from . import __version__, compiled, quat
from .atomic import replacing
from .errors import FileFormatError
from .files import check_input
from .limits import (MAX_CLIP_SAMPLES, MAX_COORDINATE, MAX_DEPTH, MAX_DURATION, MAX_FPS, MAX_FRAME_TIME, MAX_JOINTS,
                     MAX_LAYERS, MAX_METRES_PER_UNIT, MAX_UNITS_PER_METRE, MAX_USD_BYTES, at_most, checked_gravity, shown)
from .motion import Clip, sample_at_keys
from .skeleton import Site, Skeleton

__all__ = ["write_usd", "write_usd_keys", "read_usd", "usd_info", "open_stage", "Y_TO_Z"]

_EXTENSIONS = (".usda", ".usdc")
#: The rotation (w, x, y, z) that turns humanoid's Y-up world into a Z-up stage: +90° about X
#: (Y up → Z up, +Z forward → −Y); written and read through it, nowhere else.
Y_TO_Z = np.array([np.sqrt(0.5), np.sqrt(0.5), 0.0, 0.0])
_RIG_VERSION = 1
_BLOCK = 512  # frames converted at a time while authoring time samples


def _pxr():
    from .atomic import held

    with held():  # (a signal during the first import would be swallowed by usd-core's module set-up: raised after it)
        from pxr import Gf, Sdf, Usd, UsdGeom, UsdSkel, Vt  # noqa: F401  (imported here: `import humanoid` stays cheap)

    return Sdf, Usd, UsdGeom, UsdSkel, Vt


# ---------------------------------------------------------------------- conversions
class _Frame:
    """From humanoid's world (metres, Y up) to the stage's (``meters_per_unit``, ``up_axis``)."""

    def __init__(self, up_axis: str, meters_per_unit: float):
        if up_axis not in ("Y", "Z"):
            raise ValueError(f"up_axis must be 'Y' or 'Z', got {up_axis!r}")
        mpu = float(meters_per_unit) if isinstance(meters_per_unit, (int, float, np.floating, np.integer)) else np.nan
        if not (np.isfinite(mpu) and mpu > 0):
            raise ValueError(f"meters_per_unit must be a positive number (1.0 for metres, 0.01 for centimetres), got {meters_per_unit!r}")
        self.up_axis = up_axis
        self.meters_per_unit = mpu
        self.scale = 1.0 / mpu
        self.rot = Y_TO_Z if up_axis == "Z" else None

    def rotations(self, q: np.ndarray) -> np.ndarray:
        """World (or root-local) rotations ``(..., 4)`` (w, x, y, z) in the stage's axes."""
        return q if self.rot is None else quat.mul(self.rot, q)

    def points(self, p: np.ndarray) -> np.ndarray:
        """World positions ``(..., 3)`` in the stage's axes and units."""
        p = np.asarray(p, dtype=np.float64)
        return self.scale * (p if self.rot is None else quat.rotate(self.rot, p))

    def lengths(self, v: np.ndarray) -> np.ndarray:
        """Vectors in a joint's frame (no rotation): only the unit changes."""
        return self.scale * np.asarray(v, dtype=np.float64)


def _gf_matrices(rot: np.ndarray, pos: np.ndarray) -> np.ndarray:
    """Row-vector (Gf) matrices ``(J, 4, 4)`` from rotations (w, x, y, z) and translations.

    The one place where humanoid's column-vector convention meets Gf's row vectors:
    ``x_parent = R x + t`` becomes ``[x 1] @ M`` with ``M[:3, :3] = R.T``, ``M[3, :3] = t``.
    """
    m = np.zeros(rot.shape[:-1] + (4, 4))
    m[..., :3, :3] = np.swapaxes(quat.to_matrix(rot), -1, -2)
    m[..., 3, :3] = pos
    m[..., 3, 3] = 1.0
    return m


def _to_xyzw_float32(q: np.ndarray, out: np.ndarray | None = None) -> np.ndarray:
    """``quat.to_xyzw(q).astype(np.float32)`` in one pass, without the float64 temporary.

    The writer's largest array operation (a clip of 18,000 frames holds 5 million
    components). The test suite checks that it equals :func:`humanoid.quat.to_xyzw`.
    """
    q = np.asarray(q)
    if out is None:
        out = np.empty(q.shape, dtype=np.float32)
    if not out.flags.c_contiguous:
        raise ValueError("_to_xyzw_float32: out must be C-contiguous")
    flat = q.reshape(-1, 4)
    compiled.pick("humanoid.kernels.fk", q.shape[0]).xyzw_float32(flat, out.reshape(-1, 4))  # (a view of out)
    return out


def _check_finite(name: str, a: np.ndarray) -> None:
    a = np.asarray(a)
    if a.size and not np.all(np.isfinite(a)):
        where = tuple(int(i) for i in np.argwhere(~np.isfinite(a))[0])
        raise ValueError(f"{name} is not finite at index {where}: refusing to write NaN or inf to a USD file")


def _check_path(path) -> tuple[Path, str]:
    if not isinstance(path, (str, os.PathLike)):
        raise TypeError(f"path must be a str or path-like, got {type(path).__name__}")
    target = Path(path)
    ext = target.suffix.lower()
    if ext not in _EXTENSIONS:
        raise ValueError(
            f"unsupported USD file extension {target.suffix or '(none)'!r} in {str(target)!r}: use .usda (text) or .usdc (binary)"
        )
    if not target.parent.is_dir():
        raise FileNotFoundError(f"directory {str(target.parent)!r} does not exist")
    return target, ext


def _time_codes(times: np.ndarray, fps: float) -> np.ndarray:
    """Integer time codes of frame times; warns if a frame is moved by rounding."""
    exact = np.asarray(times, dtype=np.float64) * fps
    codes = np.rint(exact)
    shift = np.abs(exact - codes)
    if shift.size and shift.max() > 1e-6:
        k = int(np.argmax(shift))
        warnings.warn(
            f"frame times are not on the {fps:g} fps grid (frame {k} is {shift[k]:.3g} frames off); "
            "they are rounded to integer time codes",
            stacklevel=3,
        )
    if codes.size > 1 and np.any(np.diff(codes) <= 0):
        k = int(np.flatnonzero(np.diff(codes) <= 0)[0]) + 1
        raise ValueError(f"frames {k - 1} and {k} fall on the same time code {codes[k]:g} at {fps:g} fps")
    return codes


# ---------------------------------------------------------------------- layer authoring
class _Author:
    """Thin helpers over Sdf specs: the fast path, no UsdStage involved."""

    def __init__(self):
        Sdf, _, _, _, Vt = _pxr()
        self.Sdf, self.Vt = Sdf, Vt
        self.T = Sdf.ValueTypeNames

    def prim(self, parent, name, type_name, api=(), kind=None):
        Sdf = self.Sdf
        spec = Sdf.PrimSpec(parent, name, Sdf.SpecifierDef, type_name)
        if api:
            spec.SetInfo("apiSchemas", Sdf.TokenListOp.Create(prependedItems=list(api)))
        if kind:
            spec.kind = kind
        return spec

    def attr(self, prim, name, type_name, value=None, *, uniform=False, custom=False, **info):
        Sdf = self.Sdf
        spec = Sdf.AttributeSpec(prim, name, type_name, Sdf.VariabilityUniform if uniform else Sdf.VariabilityVarying, custom)
        if value is not None:
            spec.default = value
        for k, v in info.items():
            spec.SetInfo(k, v)
        return spec

    def rel(self, prim, name, target):
        spec = self.Sdf.RelationshipSpec(prim, name, False)
        spec.targetPathList.explicitItems = [self.Sdf.Path(str(target))]
        return spec


def _stage_pose(skeleton: Skeleton, frame: _Frame):
    """Rest transforms (joint-local) and bind transforms (world) in the stage's axes and units."""
    rest_rot = np.array(skeleton.rest_rotation)
    rest_pos = frame.lengths(skeleton.rest_translation)
    rest_rot[0] = frame.rotations(skeleton.rest_rotation[0])
    rest_pos[0] = frame.points(skeleton.rest_translation[0])
    world_rot, world_pos = skeleton.rest_pose()
    return (rest_rot, rest_pos), (frame.rotations(world_rot), frame.points(world_pos))


def _prepare_layer(
    skeleton: Skeleton,
    codes: np.ndarray,
    root_translation: np.ndarray,
    local_rot: np.ndarray,
    fps: float,
    *,
    frame: _Frame,
    skin: bool,
    extras,
    root_name: str,
    rig_data: bool,
    gravity: float | None = None,
):
    """Validate and convert everything, then return the function that authors it into a layer.

    All the checks run before any file is touched.
    """
    Sdf, _, _, _, Vt = _pxr()
    au = _Author()
    T = au.T
    J = skeleton.num_joints
    F = codes.size

    # ---- arrays in the stage's conventions, validated before anything is authored
    local_rot = np.asarray(local_rot, dtype=np.float64)
    # One sum tells whether all 5 million components of a long clip are finite, without
    # allocating: unit quaternions cannot overflow it, NaN and inf propagate.
    if not np.isfinite(np.add.reduce(local_rot, axis=None)):
        _check_finite("rotations", local_rot)
    root_xyzw = _to_xyzw_float32(frame.rotations(local_rot[:, 0]))
    _check_finite("root rotations", root_xyzw)
    with np.errstate(over="ignore"):  # a length beyond float32 becomes inf, caught just below
        rest_lengths = frame.lengths(skeleton.rest_translation).astype(np.float32)
        root_points = frame.points(root_translation).astype(np.float32)
    _check_finite("rest translations", rest_lengths)
    _check_finite("root translations", root_points)
    (rest_rot, rest_pos), (bind_rot, bind_pos) = _stage_pose(skeleton, frame)
    rest_m = _gf_matrices(rest_rot, rest_pos)
    bind_m = _gf_matrices(bind_rot, bind_pos)
    _check_finite("restTransforms", rest_m)
    _check_finite("bindTransforms", bind_m)
    body = None
    if skin:
        from .skin import body_mesh

        body = body_mesh(skeleton)
        with np.errstate(over="ignore"):
            body_points = frame.points(body.points).astype(np.float32)
        _check_finite("mesh points", body_points)
    extra_items = _convert_extras(extras, frame, F) if extras else []

    # ---- the layer: authored into the (temporary) layer that _save_atomic creates
    def author(layer) -> None:
        joints = Vt.TokenArray(list(skeleton.joint_paths))
        with Sdf.ChangeBlock():
            layer.defaultPrim = root_name
            layer.timeCodesPerSecond = fps
            layer.framesPerSecond = fps
            layer.startTimeCode = float(codes[0])
            layer.endTimeCode = float(codes[-1])
            layer.pseudoRoot.SetInfo("upAxis", frame.up_axis)
            layer.pseudoRoot.SetInfo("metersPerUnit", frame.meters_per_unit)
            layer.documentation = f"Written by humanoid {__version__}: skeleton {skeleton.name!r}, {F} frames at {fps:g} fps"
            if gravity is not None:  # (what the motion was balanced under: humanoid check reads it back)
                layer.customLayerData = {GRAVITY_KEY: gravity}

            root_path = Sdf.Path.absoluteRootPath.AppendChild(root_name)
            skel_path = root_path.AppendChild("Skeleton")
            anim_path = skel_path.AppendChild("Animation")
            root = au.prim(layer.pseudoRoot, root_name, "SkelRoot", ["SkelBindingAPI"], kind="component")
            au.rel(root, "skel:skeleton", skel_path)

            sk = au.prim(root, "Skeleton", "Skeleton", ["SkelBindingAPI"])
            au.attr(sk, "joints", T.TokenArray, joints, uniform=True)
            au.attr(sk, "restTransforms", T.Matrix4dArray, Vt.Matrix4dArray.FromNumpy(rest_m), uniform=True)
            au.attr(sk, "bindTransforms", T.Matrix4dArray, Vt.Matrix4dArray.FromNumpy(bind_m), uniform=True)
            au.rel(sk, "skel:animationSource", anim_path)
            if rig_data:
                _author_rig_data(au, sk, skeleton, frame)

            an = au.prim(sk, "Animation", "SkelAnimation")
            au.attr(an, "joints", T.TokenArray, joints, uniform=True)
            p_rot = au.attr(an, "rotations", T.QuatfArray).path
            p_tr = au.attr(an, "translations", T.Float3Array).path
            p_sc = au.attr(an, "scales", T.Half3Array).path

            if body is not None:
                _author_body(au, root, skel_path, body, body_points)
            if extra_items:
                _author_extras(au, root, extra_items, codes, frame.scale)

            # ---- the time samples: one call per sample and attribute is all Sdf offers from
            # Python; the arrays go through Vt straight from numpy, without per-element work.
            # Frames are converted a block at a time into small reused buffers: converting a
            # whole long clip at once costs more in fresh memory than in arithmetic.
            set_sample = layer.SetTimeSample
            quats = Vt.QuatfArray.FromNumpy
            vecs = Vt.Vec3fArray.FromNumpy
            ones = Vt.Vec3hArray.FromNumpy(np.ones((J, 3), dtype=np.float16))
            block = min(_BLOCK, F)
            rot_buf = np.empty((block, J, 4), dtype=np.float32)
            trans_buf = np.empty((block, J, 3), dtype=np.float32)
            trans_buf[:] = rest_lengths
            code_list = codes.tolist()
            for s in range(0, F, block):
                n = min(block, F - s)
                _to_xyzw_float32(local_rot[s:s + n], out=rot_buf[:n])
                rot_buf[:n, 0] = root_xyzw[s:s + n]
                trans_buf[:n, 0] = root_points[s:s + n]
                for c, r, t in zip(code_list[s:s + n], rot_buf[:n], trans_buf[:n]):
                    set_sample(p_rot, c, quats(r))
                    set_sample(p_tr, c, vecs(t))
                    set_sample(p_sc, c, ones)

    return author


def _author_rig_data(au: _Author, sk, skeleton: Skeleton, frame: _Frame) -> None:
    """humanoid's rig facts as custom ``humanoid:*`` attributes, so that our files round-trip the rig."""
    T, Vt = au.T, au.Vt
    meta = {}
    for k, v in skeleton.meta.items():
        try:
            json.dumps(v)
            meta[k] = v
        except TypeError:
            meta[k] = str(v)
    lim = np.asarray(skeleton.limits)
    au.attr(sk, "humanoid:rigVersion", T.Int, _RIG_VERSION, uniform=True, custom=True)
    au.attr(sk, "humanoid:rigName", T.String, skeleton.name, uniform=True, custom=True)
    au.attr(sk, "humanoid:meta", T.String, json.dumps(meta, sort_keys=True), uniform=True, custom=True)
    au.attr(sk, "humanoid:segmentMass", T.DoubleArray, Vt.DoubleArray.FromNumpy(np.asarray(skeleton.mass)),
            uniform=True, custom=True, documentation="kg, the body segment each joint moves")
    au.attr(sk, "humanoid:segmentCom", T.Double3Array, Vt.Vec3dArray.FromNumpy(frame.lengths(skeleton.com)),
            uniform=True, custom=True, documentation="segment centres of mass in the joint frames, stage units")
    au.attr(sk, "humanoid:limitMin", T.Double3Array, Vt.Vec3dArray.FromNumpy(np.ascontiguousarray(lim[..., 0])),
            uniform=True, custom=True, documentation="radians, rotation-vector components in the joint frames")
    au.attr(sk, "humanoid:limitMax", T.Double3Array, Vt.Vec3dArray.FromNumpy(np.ascontiguousarray(lim[..., 1])),
            uniform=True, custom=True, documentation="radians, rotation-vector components in the joint frames")
    sites = skeleton.sites
    au.attr(sk, "humanoid:siteNames", T.StringArray, Vt.StringArray([s.name for s in sites]), uniform=True, custom=True)
    au.attr(sk, "humanoid:siteKinds", T.StringArray, Vt.StringArray([s.kind for s in sites]), uniform=True, custom=True)
    au.attr(sk, "humanoid:siteJoints", T.IntArray, Vt.IntArray([int(s.joint) for s in sites]), uniform=True, custom=True)
    offsets = frame.lengths(np.array([s.offset for s in sites]).reshape(-1, 3))
    au.attr(sk, "humanoid:siteOffsets", T.Double3Array, Vt.Vec3dArray.FromNumpy(offsets), uniform=True, custom=True,
            documentation="site positions in their joints' frames, stage units")


def _author_body(au: _Author, root, skel_path, body, points: np.ndarray) -> None:
    T, Vt = au.T, au.Vt
    k = body.num_influences
    mesh = au.prim(root, "Body", "Mesh", ["SkelBindingAPI"])
    au.attr(mesh, "points", T.Point3fArray, Vt.Vec3fArray.FromNumpy(points))
    au.attr(mesh, "faceVertexCounts", T.IntArray, Vt.IntArray.FromNumpy(body.face_vertex_counts))
    au.attr(mesh, "faceVertexIndices", T.IntArray, Vt.IntArray.FromNumpy(body.face_vertex_indices))
    au.attr(mesh, "extent", T.Float3Array, Vt.Vec3fArray.FromNumpy(np.stack((points.min(axis=0), points.max(axis=0)))))
    au.attr(mesh, "subdivisionScheme", T.Token, "none", uniform=True)
    au.attr(mesh, "primvars:displayColor", T.Color3fArray, Vt.Vec3fArray.FromNumpy(np.array([[0.8, 0.62, 0.5]], np.float32)),
            interpolation="constant")
    au.attr(mesh, "primvars:skel:jointIndices", T.IntArray,
            Vt.IntArray.FromNumpy(np.ascontiguousarray(body.joint_indices, dtype=np.int32).ravel()),
            interpolation="vertex", elementSize=k)
    au.attr(mesh, "primvars:skel:jointWeights", T.FloatArray,
            Vt.FloatArray.FromNumpy(np.ascontiguousarray(body.joint_weights, dtype=np.float32).ravel()),
            interpolation="vertex", elementSize=k)
    # The points are authored in the skeleton's space at rest: the geometry bind transform is identity.
    au.attr(mesh, "primvars:skel:geomBindTransform", T.Matrix4d, _identity_matrix())
    au.rel(mesh, "skel:skeleton", skel_path)


def _identity_matrix():
    from pxr import Gf

    return Gf.Matrix4d(1.0)


# ---------------------------------------------------------------------- extra geometry
def _convert_extras(extras, frame: _Frame, num_frames: int) -> list:
    """The extras' arrays in the stage's axes and units, checked before anything is authored:
    ``(extra, arrays)`` pairs, ``arrays`` a dict of what :func:`_author_extras` writes."""
    from .extras import Curves, Mesh, Points

    out, seen = [], set()
    for e in extras:
        if not isinstance(e, (Curves, Points, Mesh)):
            raise TypeError(f"extras must be humanoid.extras Curves, Points or Mesh, got {type(e).__name__}")
        if e.name in seen:
            raise ValueError(f"two extras are named {e.name!r}")
        seen.add(e.name)
        if isinstance(e, Curves):
            if e.per_frame and len(e.curves) != num_frames:
                raise ValueError(f"extra {e.name!r} has curves for {len(e.curves)} frames, the clip {num_frames}")
            sets = e.curves if e.per_frame else (e.curves,)
            arrays = {"sets": [[frame.points(p).astype(np.float32) for p in polys] for polys in sets]}
        elif isinstance(e, Points):
            arrays = {"points": frame.points(e.points).astype(np.float32)}
        else:
            arrays = {"points": frame.lengths(e.points).astype(np.float32)}
            if e.transforms is not None:
                m = e.transforms
                if m.ndim == 3 and m.shape[0] != num_frames:
                    raise ValueError(f"extra {e.name!r} has transforms for {m.shape[0]} frames, the clip {num_frames}")
                q = np.eye(3) if frame.rot is None else quat.to_matrix(frame.rot)
                staged = np.zeros(m.shape)
                staged[..., :3, :3] = q @ m[..., :3, :3]
                staged[..., :3, 3] = frame.scale * (m[..., :3, 3] @ q.T)
                staged[..., 3, 3] = 1.0
                arrays["transforms"] = np.swapaxes(staged, -1, -2)  # (Gf: row vectors)
            else:  # world points: the stage's axes too
                arrays["points"] = frame.points(e.points).astype(np.float32)
        for k, v in arrays.items():
            for a in (v if k == "sets" else [v]):
                for arr in (a if k == "sets" else [a]):
                    _check_finite(f"extra {e.name!r}", arr)
        out.append((e, arrays))
    return out


def _author_extras(au: _Author, root, items: list, codes: np.ndarray, scale: float) -> None:
    """Author the converted extras under the root; every prim path's first prim gets an empty
    ``skel:skeleton`` binding (the SkelRoot's is inherited down namespace), which keeps the
    extras out of the skeleton's skinning targets."""
    from .extras import Curves, Mesh

    T, Vt, Sdf = au.T, au.Vt, au.Sdf
    made: dict[str, object] = {}

    def parent_of(name: str):
        parts = name.split("/")
        spec = root
        for i, part in enumerate(parts[:-1]):
            key = "/".join(parts[: i + 1])
            if key not in made:
                made[key] = au.prim(spec, part, "Scope", ["SkelBindingAPI"] if i == 0 else ())
                if i == 0:
                    Sdf.RelationshipSpec(made[key], "skel:skeleton", False).targetPathList.ClearEditsAndMakeExplicit()
            spec = made[key]
        return spec, len(parts) == 1

    def color(spec, rgb):
        au.attr(spec, "primvars:displayColor", T.Color3fArray, Vt.Vec3fArray.FromNumpy(np.array([rgb], np.float32)),
                interpolation="constant")

    code_list = codes.tolist()
    for e, arrays in items:
        parent, top = parent_of(e.name)
        leaf = e.name.split("/")[-1]
        if isinstance(e, Curves):
            c = au.prim(parent, leaf, "BasisCurves", ["SkelBindingAPI"] if top else ())
            au.attr(c, "type", T.Token, "linear", uniform=True)
            au.attr(c, "wrap", T.Token, "periodic" if e.closed else "nonperiodic", uniform=True)
            au.attr(c, "widths", T.FloatArray, Vt.FloatArray([e.width * scale]), interpolation="constant")
            color(c, e.color)
            sets = arrays["sets"]
            if e.static:
                polys = sets[0]
                pts = np.concatenate(polys) if polys else np.zeros((0, 3), np.float32)
                au.attr(c, "curveVertexCounts", T.IntArray, Vt.IntArray([len(p) for p in polys]))
                au.attr(c, "points", T.Point3fArray, Vt.Vec3fArray.FromNumpy(pts))
                if len(pts):
                    au.attr(c, "extent", T.Float3Array, Vt.Vec3fArray.FromNumpy(np.stack((pts.min(0), pts.max(0)))))
            else:  # one set per frame: time-sampled with the animation
                p_pts = au.attr(c, "points", T.Point3fArray).path
                p_cnt = au.attr(c, "curveVertexCounts", T.IntArray).path
                layer = c.layer
                for code, polys in zip(code_list, sets):
                    pts = np.concatenate(polys) if polys else np.zeros((0, 3), np.float32)
                    layer.SetTimeSample(p_pts, code, Vt.Vec3fArray.FromNumpy(pts))
                    layer.SetTimeSample(p_cnt, code, Vt.IntArray([len(p) for p in polys]))
        elif isinstance(e, Mesh):
            m = au.prim(parent, leaf, "Mesh", ["SkelBindingAPI"] if top else ())
            pts = arrays["points"]
            au.attr(m, "points", T.Point3fArray, Vt.Vec3fArray.FromNumpy(pts))
            au.attr(m, "faceVertexCounts", T.IntArray, Vt.IntArray.FromNumpy(np.full(len(e.faces), 3, np.int32)))
            au.attr(m, "faceVertexIndices", T.IntArray, Vt.IntArray.FromNumpy(np.ascontiguousarray(e.faces.ravel())))
            au.attr(m, "extent", T.Float3Array, Vt.Vec3fArray.FromNumpy(np.stack((pts.min(0), pts.max(0)))))
            au.attr(m, "subdivisionScheme", T.Token, "none", uniform=True)
            color(m, e.color)
            if "transforms" in arrays:
                gf = arrays["transforms"]
                op = au.attr(m, "xformOp:transform", T.Matrix4d)
                au.attr(m, "xformOpOrder", T.TokenArray, Vt.TokenArray(["xformOp:transform"]), uniform=True)
                if gf.ndim == 2:
                    op.default = _matrix4d(gf)
                else:
                    for code, g in zip(code_list, gf):
                        m.layer.SetTimeSample(op.path, code, _matrix4d(g))
        else:
            p = au.prim(parent, leaf, "Points", ["SkelBindingAPI"] if top else ())
            pts = arrays["points"]
            au.attr(p, "points", T.Point3fArray, Vt.Vec3fArray.FromNumpy(pts))
            if len(pts):
                au.attr(p, "extent", T.Float3Array, Vt.Vec3fArray.FromNumpy(np.stack((pts.min(0), pts.max(0)))))
            au.attr(p, "widths", T.FloatArray, Vt.FloatArray([e.width * scale]), interpolation="constant")
            color(p, e.color)
        if top:  # (an extra right under the root: its own empty binding)
            spec = parent.nameChildren[leaf]
            Sdf.RelationshipSpec(spec, "skel:skeleton", False).targetPathList.ClearEditsAndMakeExplicit()


def _matrix4d(m: np.ndarray):
    from pxr import Gf

    return Gf.Matrix4d(*[float(x) for x in np.asarray(m).ravel()])


# ---------------------------------------------------------------------- saving
def _export(layer, path: str) -> None:
    """Save the layer, created at ``path`` (its format from the extension)."""
    if not layer.Save():
        raise OSError(f"usd-core could not write {path!r}")


def _save_atomic(author, target: Path, ext: str) -> None:
    """Author a new layer in a temporary file beside the target, then rename it over the target.

    A failure at any stage leaves no partial file and an existing target untouched. The
    layer is created at the temporary path (``Sdf.Layer.CreateNew``) rather than exported
    from an anonymous layer: saving a layer into the file it was made for skips a copy
    of all its data (about 30 % of the writing time for a long clip).
    """
    Sdf = _pxr()[0]
    layer = None
    try:
        with replacing(target, suffix=ext) as tmp:
            layer = Sdf.Layer.CreateNew(str(tmp))
            if layer is None:
                raise OSError(f"usd-core could not create {str(tmp)!r}")
            author(layer)
            _export(layer, str(tmp))
    finally:
        del layer  # out of usd-core's layer registry: the temporary name is gone


def _write(path, skeleton, codes, root_translation, local_rot, fps, *, up_axis, meters_per_unit, skin, extras,
           root_name, rig_data, gravity=None) -> Path:
    target, ext = _check_path(path)
    gravity = None if gravity is None else checked_gravity(gravity)
    frame = _Frame(up_axis, meters_per_unit)
    if not isinstance(root_name, str) or not root_name.isidentifier() or not root_name.isascii():
        raise ValueError(f"root_name must be a valid USD prim name (an ASCII identifier), got {root_name!r}")
    author = _prepare_layer(skeleton, codes, root_translation, local_rot, fps, frame=frame, skin=bool(skin), extras=tuple(extras or ()),
                            root_name=root_name, rig_data=bool(rig_data), gravity=gravity)
    _save_atomic(author, target, ext)
    return target


def write_usd(
    path,
    clip: Clip,
    *,
    up_axis: str = "Y",
    meters_per_unit: float = 1.0,
    skin: bool = True,
    extras=(),
    root_name: str = "Humanoid",
    rig_data: bool = True,
    gravity: float | None = None,
) -> Path:
    """Write ``clip`` as a UsdSkel file, every frame time-sampled.

    Parameters
    ----------
    path : str or path-like
        Ending in ``.usda`` (text) or ``.usdc`` (binary crate); any other extension raises
        ``ValueError``. Written atomically: to a temporary file in the same directory,
        then renamed over ``path``, so a failure leaves no partial file and an existing
        ``path`` untouched.
    clip : Clip
        Frame times must lie on the ``clip.fps`` grid (time codes ``round(times * fps)``;
        a frame off the grid is rounded, with a warning).
    up_axis : {"Y", "Z"}
        ``"Z"`` rotates the data by +90° about X (the character stands on the XY plane,
        facing −Y).
    meters_per_unit : float
        The stage's unit; lengths are divided by it (0.01: centimetres).
    skin : bool
        Include the skinned body mesh (:func:`humanoid.skin.body_mesh`) at ``/Humanoid/Body``.
    extras : sequence of Curves, Points or Mesh, optional
        Unskinned geometry under the root (:mod:`humanoid.extras`: an object, debug curves
        and points), each at its ``name``'s path, in humanoid's world (metres, Y up; converted
        like everything else); per-frame curves and transforms are time-sampled with the
        animation.
    root_name : str
        Name of the SkelRoot prim (the stage's defaultPrim).
    rig_data : bool
        Store the rig's segment masses, centres of mass, limits, sites and meta as
        ``humanoid:*`` attributes on the Skeleton, so that :func:`read_usd` gives the
        whole rig back.
    gravity : float, optional
        m/s²: the gravity the motion was made under, kept in the layer's ``customLayerData``
        (``humanoid:gravity``); :func:`read_usd` gives it back in ``skeleton.meta["gravity"]``,
        and ``humanoid check`` measures the balance under it.

    Returns
    -------
    pathlib.Path
        The file written.
    """
    if not isinstance(clip, Clip):
        raise TypeError(f"clip must be a humanoid.motion.Clip, got {type(clip).__name__}")
    codes = _time_codes(clip.times, clip.fps)
    # The clip validated its arrays; what is converted for the file is checked again before writing.
    return _write(path, clip.skeleton, codes, clip.root_translation, clip.local_rot, clip.fps, up_axis=up_axis,
                  meters_per_unit=meters_per_unit, skin=skin, extras=extras, root_name=root_name, rig_data=rig_data,
                  gravity=gravity)


def write_usd_keys(
    path,
    skeleton: Skeleton,
    rotation_keys,
    root_keys=None,
    *,
    fps: float,
    method: str = "squad",
    up_axis: str = "Y",
    meters_per_unit: float = 1.0,
    skin: bool = True,
    extras=(),
    root_name: str = "Humanoid",
    rig_data: bool = True,
    gravity: float | None = None,
) -> Path:
    """Write only the interpolation keys, each at its own time code ``key_time * fps``.

    The keys take the forms of :meth:`humanoid.motion.Clip.from_keys`:
    ``rotation_keys`` is ``(key_times (K,), key_rots (K, J, 4))`` shared by all joints
    or ``{joint name: (key_times (K_j,), key_rots (K_j, 4))}`` (w, x, y, z); ``root_keys``
    is ``(key_times (K,), positions (K, 3))`` in metres. A SkelAnimation sample holds
    every joint, so the samples are written at the union of all key times; at a time
    where a track has no key, its own curve (``method``: squad or slerp; the root's cubic
    Hermite) is sampled there, and outside its key range its end key is held, as
    :meth:`~humanoid.motion.Clip.from_keys` does. Time codes may be fractional.

    Why baked frames (:func:`write_usd`) are the default: USD interpolates between time
    samples itself, linearly for translations and by slerp for rotations, not with
    squad or Hermite curves. A key-only file is smaller and editable, but between the
    keys it plays back a different, only C⁰-continuous motion (angular velocity jumps at
    every key), and contact constraints that hold on the frames need not hold on it.

    The other parameters are those of :func:`write_usd`.
    """
    if not (isinstance(fps, (int, float, np.floating, np.integer)) and np.isfinite(fps) and fps > 0):
        raise ValueError(f"fps must be a positive finite number, got {fps!r}")
    fps = float(fps)
    times, root, local = sample_at_keys(skeleton, rotation_keys, root_keys, method=method)
    _check_finite("root key positions", root)
    codes = times * fps
    if codes.size > 1 and np.any(np.diff(codes) <= 0):
        raise ValueError("key times must be strictly increasing")
    return _write(path, skeleton, codes, root, local, fps, up_axis=up_axis, meters_per_unit=meters_per_unit, skin=skin,
                  extras=extras, root_name=root_name, rig_data=rig_data, gravity=gravity)


#: the layer's customLayerData key holding the gravity a motion was made under (m/s²)
GRAVITY_KEY = "humanoid:gravity"
# ====================================================================== reading
def _open_stage(path):
    """The composed stage of a USD file, checked first: the file and every layer it names
    (sublayers, references, payloads) are regular files within MAX_USD_BYTES together, and at
    most MAX_LAYERS of them; usd-core's errors become one line naming the file."""
    Sdf, Usd, _, _, _ = _pxr()
    from pxr import Tf

    p = Path(path)
    st = check_input(p, limit=MAX_USD_BYTES)  # (a directory, /dev/zero, a pipe: one line, before usd-core opens it)
    if st.st_size == 0:
        raise FileFormatError(f"{shown(str(p))}: is empty (0 bytes), not a USD file")
    # A layer already open in this process (someone holds a stage of it) would be
    # served from the registry as it was: re-read it if the file changed, unless it
    # has unsaved edits of its own.
    existing = Sdf.Layer.Find(os.path.abspath(p))
    if existing is not None and not existing.dirty:
        existing.Reload(force=True)
    try:
        layers = _layers(p, st.st_size)  # (held open until the stage is composed of them)
        stage = Usd.Stage.Open(str(p))
    except Tf.ErrorException as e:
        raise FileFormatError(f"{shown(str(p))}: not a readable USD file ({_tf_message(e)})") from None
    if stage is None:
        raise FileFormatError(f"{shown(str(p))}: not a readable USD file")
    del layers
    return stage


@contextlib.contextmanager
def open_stage(path):
    """The composed stage of a USD file, as :func:`read_usd` opens it (the file and the layers it
    names checked first), for the block: usd-core's warnings meanwhile come out as Python
    warnings when the block succeeds, none when it fails."""
    with _diagnostics(path):
        yield _open_stage(path)


def _layers(path: Path, size: int) -> list:
    """Open the file's layer and every layer it names, after checking each file (a reference to
    a pipe would block usd-core, to a device or a huge file take the machine). A layer that is
    not there is left to usd-core, which skips it with a warning."""
    Sdf = _pxr()[0]
    from pxr import Tf

    root = Sdf.Layer.FindOrOpen(str(path))
    if root is None:
        raise FileFormatError(f"{shown(str(path))}: not a readable USD file")
    seen = {os.path.realpath(path)}
    todo, opened, total = [root], [root], size
    while todo:
        layer = todo.pop()
        for asset in layer.GetCompositionAssetDependencies():
            if not asset or "[" in asset:  # (inside a .usdz package: checked with it)
                continue
            target = layer.ComputeAbsolutePath(asset)
            real = os.path.realpath(target)
            if real in seen or not os.path.lexists(target):
                continue
            seen.add(real)
            what = f"{shown(str(path))}: its layer"
            at_most(f"{shown(str(path))}: the number of layers it composes", len(seen), MAX_LAYERS)
            total += check_input(target, what, MAX_USD_BYTES).st_size
            if total > float(MAX_USD_BYTES):
                raise FileFormatError(f"{shown(str(path))}: its layers are {total} bytes together; the limit is "
                                      f"{int(MAX_USD_BYTES)} ({MAX_USD_BYTES.reason})")
            try:
                sub = Sdf.Layer.FindOrOpen(target)
            except Tf.ErrorException as e:
                raise FileFormatError(f"{what} {shown(target)}: not a readable USD file ({_tf_message(e)})") from None
            if sub is not None:
                todo.append(sub)
                opened.append(sub)
    return opened


_TF_ERROR = re.compile(r"Error in '[^']*' at line \d+ in file \S+ : '(.*?)'\s*(?=Error in '|\Z)", re.S)


def _tf_message(exc) -> str:
    """usd-core's error as a short clause: its first specific message, without C++ namespaces,
    source locations and the file's path."""
    text = str(exc)
    found = [m.strip() for m in _TF_ERROR.findall(text)] or [text.strip().splitlines()[-1] if text.strip() else "no detail"]
    specific = [m for m in found if not m.startswith("Failed to open layer")] or found
    msg = re.sub(r"pxrInternal_v\w+?__pxrReserved__::", "", specific[0])
    msg = re.sub(r"^\S*?:(\d+):(\d+): ", r"line \1, column \2: ", msg)
    msg = re.sub(r"^<[^>]*> is ", "", " ".join(msg.split()))
    return msg if len(msg) <= 200 else msg[:200] + "…"


@contextlib.contextmanager
def _diagnostics(path):
    """usd-core's warnings while reading, as Python warnings (one line each, naming the file)
    when the read succeeds, and none when it fails (its error is the one line); without this
    they go straight to the process's stderr."""
    from pxr import Tf

    trap = getattr(Tf, "DiagnosticTrap", None)
    if trap is None:  # (usd-core before 25.02)
        try:
            yield
        except UnicodeDecodeError as exc:
            raise FileFormatError(f"{shown(str(path))}: not a readable USD file (a name in it is not UTF-8: byte "
                                  f"{exc.object[exc.start:exc.start + 1]!r})") from None
        return
    with trap() as caught:
        try:
            yield
        except UnicodeDecodeError as exc:  # (a name usd-core read, not UTF-8, given to Python)
            caught.Clear()
            raise FileFormatError(f"{shown(str(path))}: not a readable USD file (a name in it is not UTF-8: byte "
                                  f"{exc.object[exc.start:exc.start + 1]!r})") from None
        except BaseException:
            caught.Clear()
            raise
        texts = [w.commentary for w in caught.GetWarnings()]
        caught.Clear()
    for t in texts:
        t = re.sub(r"\s*\(instantiating stage on stage @[^@]*@ <0x[0-9a-f]+>\)", "", str(t))
        warnings.warn(f"{shown(str(path))}: usd-core: {' '.join(t.split())}", stacklevel=3)


def _find_skeleton(stage, path: str, prim_path):
    """The Skeleton prim to read and the SkelRoot above it (None if there is none)."""
    _, Usd, _, UsdSkel, _ = _pxr()
    from pxr import Sdf

    if prim_path is not None:
        prim = stage.GetPrimAtPath(Sdf.Path(str(prim_path)))
        if not prim or not prim.IsValid():
            raise FileFormatError(f"{path}: no prim at {prim_path}")
        if prim.IsA(UsdSkel.Skeleton):
            root = _skel_root_above(prim)
            return prim, root
        if not prim.IsA(UsdSkel.Root):
            raise FileFormatError(f"{path}: {prim_path} is a {prim.GetTypeName() or 'typeless prim'}, not a SkelRoot or Skeleton")
        roots = [prim]
    else:
        roots = [p for p in stage.Traverse() if p.IsA(UsdSkel.Root)]
        if not roots:
            has_skel = any(p.IsA(UsdSkel.Skeleton) for p in stage.Traverse())
            hint = " (it has a Skeleton outside any SkelRoot; pass prim_path= to read it)" if has_skel else ""
            raise FileFormatError(f"{path}: no SkelRoot prim, so not a UsdSkel file{hint}")
    root = roots[0]
    bound = UsdSkel.BindingAPI(root).GetSkeletonRel().GetTargets() if root.HasAPI(UsdSkel.BindingAPI) else []
    for t in bound:
        target = stage.GetPrimAtPath(t)
        if target and target.IsA(UsdSkel.Skeleton):
            return target, root
    for p in Usd.PrimRange(root):
        if p.IsA(UsdSkel.Skeleton):
            return p, root
    raise FileFormatError(f"{path}: SkelRoot {root.GetPath()} holds no Skeleton")


def _check_joint_paths(joints: list[str], where: str) -> None:
    """Every joint token a relative path of identifiers, checked before usd-core builds the
    hierarchy from them (which would print a warning for each ill-formed one)."""
    for k, j in enumerate(joints):
        parts = j.split("/")
        if not j or any(not p or not (p[0].isalpha() or p[0] == "_") or not all(c.isalnum() or c == "_" for c in p)
                        or not p.isascii() for p in parts):
            raise FileFormatError(f"{where}: joint {k} {shown(j)!r} is not a joint path (identifiers joined by '/')")


def _skel_root_above(prim):
    _, _, _, UsdSkel, _ = _pxr()
    p = prim.GetParent()
    while p and not p.IsPseudoRoot():
        if p.IsA(UsdSkel.Root):
            return p
        p = p.GetParent()
    return None


def _skeleton_query(skel_prim, root_prim):
    _, Usd, _, UsdSkel, _ = _pxr()
    cache = UsdSkel.Cache()
    if root_prim is not None:
        cache.Populate(UsdSkel.Root(root_prim), Usd.TraverseInstanceProxies())
    return cache.GetSkelQuery(UsdSkel.Skeleton(skel_prim))


def _axes_of(stage, path: str) -> tuple[str, float]:
    """The stage's up axis and metersPerUnit (a positive number)."""
    _, _, UsdGeom, _, _ = _pxr()
    up = str(UsdGeom.GetStageUpAxis(stage))
    mpu = float(UsdGeom.GetStageMetersPerUnit(stage))
    if not (np.isfinite(mpu) and mpu > 0):
        raise FileFormatError(f"{shown(path)}: metersPerUnit is {shown(mpu)}; it must be a positive number of metres")
    at_most(f"{shown(path)}: metersPerUnit", mpu, MAX_METRES_PER_UNIT)
    at_most(f"{shown(path)}: 1 / metersPerUnit {shown(mpu)} (units per metre)", 1.0 / mpu, MAX_UNITS_PER_METRE)
    return up, mpu


def _decompose(matrices, what: str, path: str) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Translations, rotations (w, x, y, z) and scales of Gf matrices, via UsdSkel."""
    _, _, _, UsdSkel, _ = _pxr()
    try:
        t, r, s = UsdSkel.DecomposeTransforms(matrices)
    except Exception as e:  # a Tf error: a matrix with shear or zero scale
        raise FileFormatError(f"{path}: {what} cannot be decomposed into translation, rotation and scale ({e})") from None
    if len(t) != len(matrices):
        raise FileFormatError(f"{path}: {what} cannot be decomposed into translation, rotation and scale")
    return np.asarray(t, dtype=np.float64), quat.from_xyzw(np.asarray(r, dtype=np.float64)), np.asarray(s, dtype=np.float64)


def _joint_names(joints: list[str], path: str) -> tuple[str, ...]:
    from pxr import Tf

    names = []
    seen = {}
    for j in joints:
        n = j.rsplit("/", 1)[-1]
        if not (n.isidentifier() and n.isascii()):
            n = Tf.MakeValidIdentifier(n)
        names.append(n)
        seen.setdefault(n, []).append(j)
    dup = {n: ps for n, ps in seen.items() if len(ps) > 1}
    if dup:
        # Names must be unique in a humanoid Skeleton: spell out the whole path where they clash.
        warnings.warn(
            f"{path}: joint names {', '.join(sorted(dup))} occur more than once; those joints are named by their full path",
            stacklevel=4,
        )
        names = [Tf.MakeValidIdentifier(j.replace("/", "__")) if names[i] in dup else names[i] for i, j in enumerate(joints)]
    return tuple(names)


def _rig_data(skel_prim, num_joints: int, length_scale: float, path: str) -> dict:
    """Our own ``humanoid:*`` attributes, if the file has them (lengths to metres)."""
    def get(name):
        a = skel_prim.GetAttribute(f"humanoid:{name}")
        return a.Get() if a and a.HasAuthoredValue() else None

    if get("rigVersion") is None:
        return {}
    out = {}
    name = get("rigName")
    if name:
        out["name"] = str(name)
    meta = get("meta")
    if meta:
        try:
            out["meta"] = json.loads(meta)
        except ValueError:
            warnings.warn(f"{path}: humanoid:meta is not valid JSON; ignored", stacklevel=4)
    mass, com = get("segmentMass"), get("segmentCom")
    lo, hi = get("limitMin"), get("limitMax")
    for key, value, shape in (("mass", mass, (num_joints,)), ("com", com, (num_joints, 3)),
                              ("limit_min", lo, (num_joints, 3)), ("limit_max", hi, (num_joints, 3))):
        if value is None:
            continue
        arr = np.asarray(value, dtype=np.float64)
        if arr.shape != shape:
            warnings.warn(f"{path}: humanoid:{key} has shape {arr.shape}, expected {shape}; ignored", stacklevel=4)
            continue
        out[key] = arr
    if "com" in out:
        out["com"] = out["com"] * length_scale
    if "limit_min" in out and "limit_max" in out:
        out["limits"] = np.stack((out.pop("limit_min"), out.pop("limit_max")), axis=-1)
    names, kinds, joints, offsets = get("siteNames"), get("siteKinds"), get("siteJoints"), get("siteOffsets")
    if names is not None and joints is not None and offsets is not None:
        kinds = list(kinds) if kinds is not None else ["end"] * len(names)
        offsets = np.asarray(offsets, dtype=np.float64).reshape(-1, 3) * length_scale
        if not (len(names) == len(kinds) == len(joints) == len(offsets)):
            warnings.warn(f"{path}: humanoid:site* arrays differ in length; sites ignored", stacklevel=4)
        else:
            out["sites"] = tuple(Site(str(n), int(j), o, str(k)) for n, j, o, k in zip(names, joints, offsets, kinds))
    return out


def read_usd(path, *, prim_path: str | None = None) -> Clip:
    """Read the skeletal animation of a UsdSkel file as a :class:`~humanoid.motion.Clip`.

    Parameters
    ----------
    path : str or path-like
        Any USD file (``.usda``, ``.usdc``, ``.usd``, ``.usdz``) holding UsdSkel data.
    prim_path : str, optional
        A SkelRoot (its bound Skeleton, else its first) or a Skeleton prim; by default the
        first SkelRoot of the stage.

    Returns
    -------
    Clip
        Joints named by the last component of their paths (a clash of names is resolved
        with the full path, with a warning), parents from the paths (UsdSkel's Topology);
        rest rotations and translations from ``restTransforms`` (from ``bindTransforms``
        when the file has none). Frames at the animation's time samples (or, for a file
        without samples, one per time code from startTimeCode to endTimeCode), times =
        time code / timeCodesPerSecond, ``fps`` = timeCodesPerSecond. The animation's joint
        order is mapped onto the skeleton's (UsdSkel's AnimMapper); joints it does not
        animate, and channels it does not author, keep their rest transforms. Lengths are
        converted to metres (``metersPerUnit``; unauthored means centimetres, USD's
        fallback) and Z-up stages to Y up (−90° about X), and the Skeleton prim's own
        world transform (the SkelRoot's xformOps, at the first frame) is folded into the
        root joint. Our own files also give back the rig's masses, limits and sites.

    A humanoid Clip has no scales and moves only the root joint's translation, so
    scales other than 1 are dropped, and a non-root joint whose translation is animated
    keeps its first frame's (both with a warning saying which joints and by how much).
    usd-core itself ignores an animation that lacks one of translations, rotations and
    scales; this reader takes the authored channels, with a warning.

    Raises
    ------
    FileNotFoundError
        No file at ``path``.
    humanoid.errors.FileFormatError
        Not a USD file, or not usable UsdSkel: no SkelRoot, no Skeleton, no joints, an
        invalid joint topology or more than one root joint, missing rest and bind
        transforms, arrays of the wrong length, an animation none of whose joints are in
        the skeleton. The message names the file and what is missing.
    """
    with _diagnostics(path):
        stage = _open_stage(path)
        return _read(stage, str(path), prim_path)


def _read_gravity(stage, path: str) -> dict:
    """``{"gravity": g}`` when the root layer says what gravity the motion was made under."""
    g = stage.GetRootLayer().customLayerData.get(GRAVITY_KEY)
    if g is None:
        return {}
    try:
        return {"gravity": checked_gravity(g, f"{shown(path)}: customLayerData {GRAVITY_KEY}")}
    except ValueError as e:
        raise FileFormatError(str(e)) from None


def _read(stage, path: str, prim_path) -> Clip:
    _, Usd, UsdGeom, UsdSkel, Vt = _pxr()
    skel_prim, root_prim = _find_skeleton(stage, path, prim_path)
    skel = UsdSkel.Skeleton(skel_prim)
    where = f"{path}: Skeleton {skel_prim.GetPath()}"
    joints = skel.GetJointsAttr().Get()
    if not joints:
        raise FileFormatError(f"{where} has no joints")
    parents = _topology(joints, where)
    joints = [str(j) for j in joints]
    roots = [joints[j] for j in np.flatnonzero(parents < 0)]
    if len(roots) != 1:
        raise FileFormatError(f"{where} has {len(roots)} root joints ({', '.join(roots[:5])}); humanoid needs a single root")
    J = len(joints)
    names = _joint_names(joints, path)
    up, mpu = _axes_of(stage, path)
    tcps = _time_codes_per_second(stage, path)

    # ---- rest transforms: restTransforms, else local transforms derived from bindTransforms
    rest = skel.GetRestTransformsAttr().Get()
    bind = skel.GetBindTransformsAttr().Get()
    if rest is not None and len(rest) == J:
        _finite_matrices(rest, "restTransforms", names, where)
        rest_t, rest_r, rest_s = _decompose(rest, "restTransforms", path)
    elif bind is not None and len(bind) == J:
        _finite_matrices(bind, "bindTransforms", names, where)
        bind_np = np.asarray(bind, dtype=np.float64)  # row-vector matrices
        local = bind_np.copy()
        nonroot = parents >= 0
        det = np.linalg.det(bind_np[:, :3, :3])
        if np.any(np.abs(det) < 1e-12):
            j = int(np.flatnonzero(np.abs(det) < 1e-12)[0])
            raise FileFormatError(f"{where}: the bindTransforms of joint {names[j]!r} are singular (no rest transforms "
                                  "can be derived from them)")
        local[nonroot] = bind_np[nonroot] @ np.linalg.inv(bind_np[parents[nonroot]])
        rest_t, rest_r, rest_s = _decompose(Vt.Matrix4dArray.FromNumpy(local), "rest transforms derived from bindTransforms", path)
    else:
        have = [f"{n} has {len(v)}" for n, v in (("restTransforms", rest), ("bindTransforms", bind)) if v is not None]
        detail = f" ({'; '.join(have)} for {J} joints)" if have else ""
        raise FileFormatError(f"{where} has neither restTransforms nor bindTransforms for its {J} joints{detail}")

    # ---- the bound animation, through UsdSkel's own query objects
    query = _skeleton_query(skel_prim, root_prim)
    anim_query = _anim_query(stage, skel_prim, query, where)
    codes = _animation_codes(stage, anim_query, J, tcps, path)
    F = codes.size
    loc_t = np.broadcast_to(rest_t, (F, J, 3)).copy()
    loc_r = np.broadcast_to(rest_r, (F, J, 4)).copy()
    loc_s = np.broadcast_to(rest_s, (F, J, 3)).copy()
    if anim_query:
        _read_animation(anim_query, query, joints, codes, loc_t, loc_r, loc_s, path)

    # ---- the skeleton prim's own world transform, folded into the root
    xf_cache = UsdGeom.XformCache(Usd.TimeCode(float(codes[0])))
    world = np.asarray(xf_cache.GetLocalToWorldTransform(skel_prim), dtype=np.float64)
    if not np.all(np.isfinite(world)):
        raise FileFormatError(f"{where}: its world transform (the xformOps of the prims above it) is not finite")
    length_scale = 1.0
    w_rot = quat.IDENTITY
    w_pos = np.zeros(3)
    if not np.allclose(world, np.eye(4), atol=1e-12):
        wt, wr, ws = _decompose(Vt.Matrix4dArray([xf_cache.GetLocalToWorldTransform(skel_prim)]), "the Skeleton's world transform", path)
        if np.ptp(ws[0]) > 1e-6 * abs(ws[0]).max():
            warnings.warn(f"{where}: its world transform scales unevenly {ws[0].tolist()}; using the mean scale", stacklevel=3)
        length_scale = float(np.mean(ws[0]))
        w_rot, w_pos = wr[0], wt[0]

    # ---- to humanoid's world: metres, Y up
    to_y = quat.conj(Y_TO_Z) if up == "Z" else quat.IDENTITY
    g_rot = quat.mul(to_y, w_rot)
    metres = mpu * length_scale

    def world_root(t, r):
        pos = mpu * quat.rotate(to_y, length_scale * quat.rotate(w_rot, t) + w_pos)
        return pos, quat.mul(g_rot, r)

    with np.errstate(over="ignore", invalid="ignore"):
        root_pos, root_rot = world_root(loc_t[:, 0], loc_r[:, 0])
        rest_root_pos, rest_root_rot = world_root(rest_t[0], rest_r[0])
        _check_coordinates(where, f"{shown(path)}: animation {anim_query.GetPrim().GetPath()}", names, codes, root_pos,
                           np.vstack((rest_root_pos[None], rest_t[1:] * metres)), loc_t[:, 1:] * metres)

    # ---- what a Clip cannot hold
    _warn_scales(loc_s, rest_s, names, where)
    rest_translation = rest_t * metres
    rest_translation[0] = rest_root_pos
    if J > 1:
        anim_t = loc_t[:, 1:] * metres
        dev_rest = np.abs(anim_t[0] - rest_translation[1:]).max(axis=-1)
        moving = np.abs(anim_t - anim_t[:1]).max(axis=(0, 2))
        tol = 1e-6
        if np.any(moving > tol):
            j = int(np.argmax(moving))
            warnings.warn(
                f"{where}: the translations of {int(np.sum(moving > tol))} non-root joint(s) are animated (e.g. "
                f"{names[j + 1]!r} moves by up to {moving[j]:.3g} m); a humanoid Clip keeps them at the first frame's",
                stacklevel=3,
            )
        # The animation's translations are what usd-core poses the skeleton with.
        rest_translation[1:] = np.where((dev_rest > tol)[:, None], anim_t[0], rest_translation[1:])
    rest_rotation = np.array(rest_r)
    rest_rotation[0] = rest_root_rot

    rig = _rig_data(skel_prim, J, metres, path)
    try:
        skeleton = Skeleton(
            names=names,
            parents=parents,
            rest_translation=rest_translation,
            rest_rotation=quat.normalize(rest_rotation, "rest rotations"),
            mass=rig.get("mass"),
            com=rig.get("com"),
            limits=rig.get("limits"),
            sites=rig.get("sites", ()),
            name=rig.get("name", skel_prim.GetName()),
            meta={**rig.get("meta", {}), "usd_source": str(path), "usd_skeleton": str(skel_prim.GetPath()),
                  **_read_gravity(stage, path)},
        )
    except ValueError as e:
        raise FileFormatError(f"{where}: {e}") from None
    local_rot = quat.normalize(np.concatenate((root_rot[:, None], loc_r[:, 1:]), axis=1), "joint rotations")
    return Clip(skeleton, codes / tcps, root_pos, local_rot, tcps)


def _topology(joints, where: str) -> np.ndarray:
    """The parents of the joint tokens, checked: their number (before anything is built from
    them), their paths, UsdSkel's validation, the depth."""
    _, _, _, UsdSkel, _ = _pxr()
    at_most(f"{where}: the number of joints", len(joints), MAX_JOINTS)
    joints = [str(j) for j in joints]
    _check_joint_paths(joints, where)
    topo = UsdSkel.Topology(joints)
    ok, reason = topo.Validate()
    if not ok:
        raise FileFormatError(f"{where} has an invalid joint hierarchy: {reason}")
    parents = np.asarray(topo.GetParentIndices(), dtype=np.int64)
    depth = np.ones(len(joints), dtype=np.int64)
    for j, p in enumerate(parents.tolist()):  # (parents come first: Validate checks it)
        if p >= 0:
            depth[j] = depth[p] + 1
    deepest = int(np.argmax(depth))
    at_most(f"{where}: the depth of joint {shown(joints[deepest].rsplit('/', 1)[-1])!r}", int(depth[deepest]), MAX_DEPTH)
    return parents


def _finite_matrices(matrices, what: str, names, where: str) -> None:
    m = np.asarray(matrices, dtype=np.float64)
    bad = ~np.all(np.isfinite(m.reshape(len(m), -1)), axis=1)
    if np.any(bad):
        j = int(np.flatnonzero(bad)[0])
        raise FileFormatError(f"{where}: the {what} of joint {names[j]!r} are not finite")


def _time_codes_per_second(stage, path: str) -> float:
    """The stage's timeCodesPerSecond, within the frame rates read (MAX_FRAME_TIME, MAX_FPS)."""
    tcps = float(stage.GetTimeCodesPerSecond())
    if not (np.isfinite(tcps) and tcps > 0):
        raise FileFormatError(f"{shown(path)}: timeCodesPerSecond is {shown(tcps)}; it must be a positive number")
    at_most(f"{shown(path)}: timeCodesPerSecond", tcps, MAX_FPS)
    at_most(f"{shown(path)}: the time of one time code (1 / timeCodesPerSecond {shown(tcps)}, seconds)", 1.0 / tcps,
            MAX_FRAME_TIME)
    return tcps


def _anim_query(stage, skel_prim, query, where: str):
    """The Skeleton's bound animation; a Skeleton without one has no motion to read."""
    _, _, _, UsdSkel, _ = _pxr()
    anim_query = query.GetAnimQuery() if query else None
    if anim_query:
        return anim_query
    targets = UsdSkel.BindingAPI(skel_prim).GetAnimationSourceRel().GetTargets() if skel_prim.HasAPI(UsdSkel.BindingAPI) else []
    if targets:
        target = stage.GetPrimAtPath(targets[0])
        what = f"a {target.GetTypeName() or 'typeless prim'}" if target else "no prim"
        raise FileFormatError(f"{where} has no animation: its skel:animationSource <{targets[0]}> is {what}, not a SkelAnimation")
    raise FileFormatError(f"{where} has no animation (no SkelAnimation bound to {skel_prim.GetPath()} through "
                          "skel:animationSource): there is no motion to read")


def _animation_codes(stage, anim_query, num_joints: int, tcps: float, path: str) -> np.ndarray:
    """The time codes of the frames to read: the animation's time samples (one frame at the
    stage's start, or 0, for an animation without samples), checked before any frame is read:
    finite, frames × joints within MAX_CLIP_SAMPLES, times within MAX_DURATION."""
    where = f"{shown(path)}: animation {anim_query.GetPrim().GetPath()}"
    codes = np.asarray(list(anim_query.GetJointTransformTimeSamples()), dtype=np.float64)
    if codes.size == 0:
        start = float(stage.GetStartTimeCode()) if stage.HasAuthoredTimeCodeRange() else 0.0
        codes = np.array([start if np.isfinite(start) else 0.0])
    bad = ~np.isfinite(codes)
    if np.any(bad):
        raise FileFormatError(f"{where}: time code {codes[bad][0]} of its samples is not a number")
    at_most(f"{where}: {codes.size} frames × {num_joints} joints", codes.size * num_joints, MAX_CLIP_SAMPLES)
    times = codes / tcps
    at_most(f"{where}: the time of its first sample (time code {codes[0]:.6g}, seconds)", abs(times[0]), MAX_DURATION)
    at_most(f"{where}: its duration (time codes {codes[0]:.6g} to {codes[-1]:.6g}, seconds)", times[-1] - times[0],
            MAX_DURATION)
    same = np.flatnonzero(np.diff(times) <= 0)
    if same.size:
        k = int(same[0])
        raise FileFormatError(f"{where}: time codes {codes[k]:.17g} and {codes[k + 1]:.17g} are the same time in seconds")
    return codes


def _check_coordinates(where: str, anim: str, names, codes, root_pos, rest_pos, joint_t) -> None:
    """Every position read within MAX_COORDINATE metres, the joint and time code named: the root's
    translation ``(F, 3)``, the rest translations ``(J, 3)``, the other joints' animated ones
    ``(F, J - 1, 3)`` (a NaN counts as beyond)."""
    limit = float(MAX_COORDINATE)
    for label, a, first_joint in ((f"{anim}: the translation of joint", root_pos[:, None], 0),
                                  (f"{where}: the rest translation of joint", rest_pos[None], 0),
                                  (f"{anim}: the translation of joint", joint_t, 1)):
        size = np.max(np.abs(a), axis=-1) if a.size else np.zeros(a.shape[:2])
        bad = ~(size <= limit)
        if np.any(bad):
            f, j = (int(v) for v in np.argwhere(bad)[0])
            at = f" at time code {codes[f]:g}" if label.startswith(anim) else ""
            at_most(f"{label} {names[first_joint + j]!r}{at} (metres)", float(size[f, j]), MAX_COORDINATE)



def _read_animation(anim_query, query, joints, codes, loc_t, loc_r, loc_s, path) -> None:
    """Fill the animated joints' channels (in the skeleton's order) at every time code."""
    _, Usd, _, UsdSkel, Vt = _pxr()
    anim_prim = anim_query.GetPrim()
    where = f"{path}: animation {anim_prim.GetPath()}"
    anim_joints = [str(j) for j in anim_query.GetJointOrder()]
    if not anim_joints:
        return
    # AnimMapper: skeleton joint i takes animation joint index_map[i] (-1: not animated).
    index_map = np.asarray(query.GetMapper().Remap(Vt.IntArray(list(range(len(anim_joints)))), Vt.IntArray([-1] * len(joints))))
    known = set(joints)
    unknown = [j for j in anim_joints if j not in known]
    if len(unknown) == len(anim_joints):
        raise FileFormatError(
            f"{where}: none of its {len(anim_joints)} joints are in the skeleton (e.g. {unknown[0]!r}; "
            f"the skeleton has e.g. {joints[0]!r})"
        )
    if unknown:
        warnings.warn(f"{where}: joints not in the skeleton are ignored: {', '.join(unknown[:8])}", stacklevel=4)
    dst = np.flatnonzero(index_map >= 0)
    src = index_map[dst]
    anim = UsdSkel.Animation(anim_prim)
    if not anim:
        raise FileFormatError(f"{where} is a {anim_prim.GetTypeName()}, not a SkelAnimation")
    channels = (("translations", anim.GetTranslationsAttr(), 3, loc_t, None),
                ("rotations", anim.GetRotationsAttr(), 4, loc_r, quat.from_xyzw),
                ("scales", anim.GetScalesAttr(), 3, loc_s, None))
    missing = [name for name, attr, *_ in channels if not (attr and attr.HasValue())]
    if missing:
        warnings.warn(
            f"{where} authors no {' or '.join(missing)}: usd-core (and Blender) ignore such an animation; "
            "read with the rest transforms for the missing channels",
            stacklevel=4,
        )
    n = len(anim_joints)
    for name, attr, width, out, convert in channels:
        if name in missing:
            continue
        for k, c in enumerate(codes.tolist()):
            v = attr.Get(Usd.TimeCode(c))
            arr = np.asarray(v, dtype=np.float64) if v is not None else np.zeros((0, width))
            if arr.shape != (n, width):
                raise FileFormatError(f"{where}: {name} at time code {c:g} has {len(arr)} entries for {n} joints")
            bad = ~np.all(np.isfinite(arr), axis=-1)
            if name == "rotations":
                bad |= np.sum(arr * arr, axis=-1) < 1e-24
            if np.any(bad):
                j = int(np.flatnonzero(bad)[0])
                what = "not finite" if not np.all(np.isfinite(arr[j])) else "a zero quaternion (no rotation)"
                raise FileFormatError(f"{where}: {name} at time code {c:g}: joint {shown(anim_joints[j])!r} is {what}")
            if convert is not None:
                arr = convert(arr)
            out[k, dst] = arr[src]


def _warn_scales(loc_s, rest_s, names, where) -> None:
    dev = np.maximum(np.abs(loc_s - 1.0).max(axis=(0, 2)), np.abs(rest_s - 1.0).max(axis=-1))
    bad = np.flatnonzero(dev > 1e-3)  # half-precision scales hold 1 to about 5e-4
    if bad.size:
        j = int(bad[np.argmax(dev[bad])])
        warnings.warn(
            f"{where}: scales other than 1 on {bad.size} joint(s) (e.g. {names[j]!r}, off by {dev[j]:.3g}) are dropped: "
            "a humanoid Clip has no scale",
            stacklevel=3,
        )


def usd_info(path, *, prim_path: str | None = None) -> dict:
    """A summary of a UsdSkel file, without reading its frames.

    Returns
    -------
    dict
        ``path``, ``format`` (``"usda"``/``"usdc"``/...), ``skel_root``, ``skeleton``,
        ``animation`` (prim paths, None where absent), ``joints`` (count),
        ``joint_names``, ``root_joint``, ``animated_joints``, ``frames`` (the frames
        :func:`read_usd` reads: the animation's time samples, 1 for an animation without
        samples, 0 without an animation), ``fps`` (timeCodesPerSecond), ``start_time_code``,
        ``end_time_code`` (of those frames; None without an animation), ``duration``
        (seconds), ``up_axis``, ``meters_per_unit``, ``meshes`` (skinned mesh prims),
        ``humanoid_rig`` (whether the file carries humanoid's rig data), and without an
        animation a ``note`` saying so.

    Raises
    ------
    humanoid.errors.FileFormatError
        As :func:`read_usd` for what it reads: the file, the joints, metersPerUnit,
        timeCodesPerSecond and the time codes.
    """
    with _diagnostics(path):
        stage = _open_stage(path)
        return _info(stage, str(path), prim_path)


def _info(stage, path: str, prim_path) -> dict:
    _, Usd, UsdGeom, UsdSkel, _ = _pxr()
    skel_prim, root_prim = _find_skeleton(stage, path, prim_path)
    where = f"{shown(path)}: Skeleton {skel_prim.GetPath()}"
    joints = [str(j) for j in (UsdSkel.Skeleton(skel_prim).GetJointsAttr().Get() or [])]
    if joints:
        _topology(joints, where)
    up, mpu = _axes_of(stage, path)
    tcps = _time_codes_per_second(stage, path)
    query = _skeleton_query(skel_prim, root_prim)
    anim_query = (query.GetAnimQuery() if query else None) or None
    codes = _animation_codes(stage, anim_query, len(joints), tcps, path) if anim_query else None
    meshes = []
    if root_prim is not None:
        for p in Usd.PrimRange(root_prim):
            if p.IsA(UsdGeom.Mesh) and p.HasAPI(UsdSkel.BindingAPI):
                b = UsdSkel.BindingAPI(p)
                if b.GetJointIndicesAttr().HasAuthoredValue():
                    meshes.append(str(p.GetPath()))
    info = {
        "path": path,
        "format": Path(path).suffix.lower().lstrip("."),
        "skel_root": str(root_prim.GetPath()) if root_prim is not None else None,
        "skeleton": str(skel_prim.GetPath()),
        "animation": str(anim_query.GetPrim().GetPath()) if anim_query else None,
        "joints": len(joints),
        "joint_names": [j.rsplit("/", 1)[-1] for j in joints],
        "root_joint": joints[0].rsplit("/", 1)[-1] if joints else None,
        "animated_joints": len(anim_query.GetJointOrder()) if anim_query else 0,
        "frames": int(codes.size) if codes is not None else 0,
        "fps": tcps,
        "start_time_code": float(codes[0]) if codes is not None else None,
        "end_time_code": float(codes[-1]) if codes is not None else None,
        "duration": float(codes[-1] - codes[0]) / tcps if codes is not None else 0.0,
        "up_axis": up,
        "meters_per_unit": mpu,
        "meshes": meshes,
        "humanoid_rig": bool(skel_prim.GetAttribute("humanoid:rigVersion")),
    }
    if anim_query is None:
        info["note"] = (f"no animation: no SkelAnimation is bound to {skel_prim.GetPath()} (skel:animationSource), "
                        "so check, convert, preview and plot refuse the file")
    return info
