#!/usr/bin/env python
"""Benchmark humanoid.usd.write_usd against bare usd-core writing the same arrays.

    python bench/bench_usd.py [--frames 18000 --fps 60 --repeat 3 --keep DIR]

One seeded clip on the default rig (every joint swinging up to 40° about its own
random axis, the root walking), ``--frames`` frames at ``--fps``, written to
``.usdc``. Timed, best of ``--repeat`` runs (time.perf_counter; ours and bare interleaved), in one process:

* ours: ``write_usd(path, clip, skin=False)`` and ``write_usd(path, clip)`` (with the
  skinned body, built inside the timing), everything included: conversion of the
  clip's float64 (w, x, y, z) arrays, validation, the layer, the atomic save;
* bare: a minimal Sdf-level script given the arrays already in USD's layout
  (float32 (x, y, z, w) rotations, float32 translations, the Gf matrices, and for the
  skinned run the same mesh arrays): create the layer, prim specs for SkelRoot /
  Skeleton / SkelAnimation (and Mesh), attributes, one ``SetTimeSample`` per frame
  and attribute from numpy through ``Vt.*Array.FromNumpy`` inside an
  ``Sdf.ChangeBlock``, ``Save``.

Sdf's Python API has no bulk time-sample call (an attribute spec's ``timeSamples``
cannot be set as a whole from Python), so both sides pay one call per sample; the
goal is ours ≤ 1.3 × bare.
"""

from __future__ import annotations

import argparse
import gc
import os
import sys
import tempfile
import time

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
if ROOT not in sys.path:
    sys.path.insert(0, ROOT)

import rigs  # noqa: E402
from humanoid import quat, skin, usd  # noqa: E402
from humanoid.motion import Clip  # noqa: E402

GOAL = 1.3


def make_clip(frames: int, fps: float, seed: int = 0) -> Clip:
    skel = rigs.load("default")
    rng = np.random.default_rng(seed)
    J = skel.num_joints
    t = np.arange(frames) / fps
    axes = rng.normal(size=(J, 3))
    amp = np.radians(rng.uniform(5.0, 40.0, J))
    phase = rng.uniform(0.0, 2 * np.pi, J)
    local = quat.from_axis_angle(np.broadcast_to(axes, (frames, J, 3)), amp * np.sin(2 * np.pi * 0.9 * t[:, None] + phase))
    root = skel.rest_translation[0] + np.stack((0.03 * np.sin(2 * t), 0.02 * np.sin(6 * t), 1.3 * t), axis=1)
    return Clip(skel, t, root, local, fps)


def bare_arrays(clip: Clip, with_mesh: bool) -> dict:
    """The arrays of the file, already in USD's layout (prepared outside the timing)."""
    skel = clip.skeleton
    F, J = clip.local_rot.shape[:2]
    trans = np.empty((F, J, 3), np.float32)
    trans[:] = skel.rest_translation
    trans[:, 0] = clip.root_translation
    rest = np.swapaxes(skel.rest_local_matrices(), -1, -2).copy()
    bind = np.swapaxes(skel.bind_matrices(), -1, -2).copy()
    out = {
        "joints": list(skel.joint_paths),
        "codes": np.rint(clip.times * clip.fps).tolist(),
        "rot": quat.to_xyzw(clip.local_rot).astype(np.float32),
        "trans": trans,
        "rest": rest,
        "bind": bind,
        "fps": clip.fps,
    }
    if with_mesh:
        body = skin.body_mesh(skel)
        out["mesh"] = {
            "points": body.points.astype(np.float32),
            "counts": body.face_vertex_counts,
            "indices": body.face_vertex_indices,
            "jidx": body.joint_indices.astype(np.int32).ravel(),
            "jw": body.joint_weights.astype(np.float32).ravel(),
            "k": body.num_influences,
        }
    return out


def bare_write(path: str, a: dict) -> None:
    """Bare usd-core at the Sdf level: what a minimal hand-written exporter does."""
    from pxr import Gf, Sdf, Vt

    if os.path.exists(path):
        os.remove(path)
    layer = Sdf.Layer.CreateNew(path)
    T = Sdf.ValueTypeNames
    uniform = Sdf.VariabilityUniform
    with Sdf.ChangeBlock():
        layer.defaultPrim = "Root"
        layer.timeCodesPerSecond = layer.framesPerSecond = a["fps"]
        layer.startTimeCode, layer.endTimeCode = a["codes"][0], a["codes"][-1]
        layer.pseudoRoot.SetInfo("upAxis", "Y")
        layer.pseudoRoot.SetInfo("metersPerUnit", 1.0)
        api = Sdf.TokenListOp.Create(prependedItems=["SkelBindingAPI"])
        root = Sdf.PrimSpec(layer, "Root", Sdf.SpecifierDef, "SkelRoot")
        root.SetInfo("apiSchemas", api)
        Sdf.RelationshipSpec(root, "skel:skeleton").targetPathList.explicitItems = ["/Root/Skel"]
        sk = Sdf.PrimSpec(root, "Skel", Sdf.SpecifierDef, "Skeleton")
        sk.SetInfo("apiSchemas", api)
        joints = Vt.TokenArray(a["joints"])
        Sdf.AttributeSpec(sk, "joints", T.TokenArray, uniform).default = joints
        Sdf.AttributeSpec(sk, "restTransforms", T.Matrix4dArray, uniform).default = Vt.Matrix4dArray.FromNumpy(a["rest"])
        Sdf.AttributeSpec(sk, "bindTransforms", T.Matrix4dArray, uniform).default = Vt.Matrix4dArray.FromNumpy(a["bind"])
        Sdf.RelationshipSpec(sk, "skel:animationSource").targetPathList.explicitItems = ["/Root/Skel/Anim"]
        an = Sdf.PrimSpec(sk, "Anim", Sdf.SpecifierDef, "SkelAnimation")
        Sdf.AttributeSpec(an, "joints", T.TokenArray, uniform).default = joints
        p_r = Sdf.AttributeSpec(an, "rotations", T.QuatfArray).path
        p_t = Sdf.AttributeSpec(an, "translations", T.Float3Array).path
        p_s = Sdf.AttributeSpec(an, "scales", T.Half3Array).path
        if "mesh" in a:
            m = a["mesh"]
            me = Sdf.PrimSpec(root, "Body", Sdf.SpecifierDef, "Mesh")
            me.SetInfo("apiSchemas", api)
            Sdf.AttributeSpec(me, "points", T.Point3fArray).default = Vt.Vec3fArray.FromNumpy(m["points"])
            Sdf.AttributeSpec(me, "faceVertexCounts", T.IntArray).default = Vt.IntArray.FromNumpy(m["counts"])
            Sdf.AttributeSpec(me, "faceVertexIndices", T.IntArray).default = Vt.IntArray.FromNumpy(m["indices"])
            for name, typ, value in (("primvars:skel:jointIndices", T.IntArray, Vt.IntArray.FromNumpy(m["jidx"])),
                                     ("primvars:skel:jointWeights", T.FloatArray, Vt.FloatArray.FromNumpy(m["jw"]))):
                spec = Sdf.AttributeSpec(me, name, typ)
                spec.default = value
                spec.SetInfo("interpolation", "vertex")
                spec.SetInfo("elementSize", m["k"])
            Sdf.AttributeSpec(me, "primvars:skel:geomBindTransform", T.Matrix4d).default = Gf.Matrix4d(1.0)
            Sdf.RelationshipSpec(me, "skel:skeleton").targetPathList.explicitItems = ["/Root/Skel"]
        ones = Vt.Vec3hArray.FromNumpy(np.ones((len(a["joints"]), 3), np.float16))
        rot, trans = a["rot"], a["trans"]
        quats, vecs, set_sample = Vt.QuatfArray.FromNumpy, Vt.Vec3fArray.FromNumpy, layer.SetTimeSample
        for c, r, t in zip(a["codes"], rot, trans):
            set_sample(p_r, c, quats(r))
            set_sample(p_t, c, vecs(t))
            set_sample(p_s, c, ones)
    layer.Save()


def bare_write_schema(path: str, a: dict) -> None:
    """Bare usd-core through its UsdSkel schema API (the way its documentation writes an
    animation): a stage, SkelRoot / Skeleton / SkelAnimation, one ``Set(value, time)`` per
    frame and attribute. For comparison only: the goals are judged against the faster
    Sdf-level :func:`bare_write`."""
    from pxr import Sdf, Usd, UsdGeom, UsdSkel, Vt

    if os.path.exists(path):
        os.remove(path)
    stage = Usd.Stage.CreateNew(path)
    stage.SetTimeCodesPerSecond(a["fps"])
    stage.SetFramesPerSecond(a["fps"])
    stage.SetStartTimeCode(a["codes"][0])
    stage.SetEndTimeCode(a["codes"][-1])
    UsdGeom.SetStageUpAxis(stage, UsdGeom.Tokens.y)
    UsdGeom.SetStageMetersPerUnit(stage, 1.0)
    root = UsdSkel.Root.Define(stage, "/Root")
    stage.SetDefaultPrim(root.GetPrim())
    skel = UsdSkel.Skeleton.Define(stage, "/Root/Skel")
    joints = Vt.TokenArray(a["joints"])
    skel.CreateJointsAttr(joints)
    skel.CreateRestTransformsAttr(Vt.Matrix4dArray.FromNumpy(a["rest"]))
    skel.CreateBindTransformsAttr(Vt.Matrix4dArray.FromNumpy(a["bind"]))
    UsdSkel.BindingAPI.Apply(root.GetPrim()).CreateSkeletonRel().SetTargets([skel.GetPath()])
    anim = UsdSkel.Animation.Define(stage, "/Root/Skel/Anim")
    anim.CreateJointsAttr(joints)
    UsdSkel.BindingAPI.Apply(skel.GetPrim()).CreateAnimationSourceRel().SetTargets([anim.GetPath()])
    r_attr, t_attr, s_attr = anim.CreateRotationsAttr(), anim.CreateTranslationsAttr(), anim.CreateScalesAttr()
    ones = Vt.Vec3hArray.FromNumpy(np.ones((len(a["joints"]), 3), np.float16))
    quats, vecs = Vt.QuatfArray.FromNumpy, Vt.Vec3fArray.FromNumpy
    with Sdf.ChangeBlock():
        for c, r, t in zip(a["codes"], a["rot"], a["trans"]):
            r_attr.Set(quats(r), c)
            t_attr.Set(vecs(t), c)
            s_attr.Set(ones, c)
    stage.Save()


def best_of_interleaved(fns, repeat: int) -> list[float]:
    """Best time of each function, the runs interleaved (a, b, a, b, ...) so that load from
    other processes falls on both sides alike."""
    best = [np.inf] * len(fns)
    for _ in range(repeat):
        for i, fn in enumerate(fns):
            gc.collect()
            t0 = time.perf_counter()
            fn()
            best[i] = min(best[i], time.perf_counter() - t0)
    return best


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--frames", type=int, default=18000)
    ap.add_argument("--fps", type=float, default=60.0)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--keep", help="write the files into this directory and keep them")
    args = ap.parse_args(argv)

    if args.keep:
        os.makedirs(args.keep, exist_ok=True)
        return run(args, args.keep)
    with tempfile.TemporaryDirectory(prefix="bench_usd_") as work:
        return run(args, work)


def run(args, work: str) -> int:
    clip = make_clip(args.frames, args.fps)
    J = clip.skeleton.num_joints
    print(f"default rig, {J} joints x {args.frames} frames at {args.fps:g} fps -> .usdc, best of {args.repeat}")
    # warm-up: first use of pxr, trimesh and the plugin registry stay out of the timings
    usd.write_usd(os.path.join(work, "warmup.usdc"), clip[:2])
    bare_write(os.path.join(work, "warmup_bare.usdc"), bare_arrays(clip[:2], True))

    rows = []
    for with_mesh in (False, True):
        label = "skin on " if with_mesh else "skin off"
        ours_path = os.path.join(work, f"ours_{'skin' if with_mesh else 'noskin'}.usdc")
        bare_path = os.path.join(work, f"bare_{'skin' if with_mesh else 'noskin'}.usdc")
        arrays = bare_arrays(clip, with_mesh)
        t_ours, t_bare = best_of_interleaved(
            [lambda: usd.write_usd(ours_path, clip, skin=with_mesh), lambda: bare_write(bare_path, arrays)], args.repeat
        )
        ratio = t_ours / t_bare
        rows.append(ratio)
        size_o, size_b = os.path.getsize(ours_path), os.path.getsize(bare_path)
        print(f"{label}: ours {t_ours:.3f} s ({size_o / 1e6:.1f} MB), bare usd-core {t_bare:.3f} s ({size_b / 1e6:.1f} MB), "
              f"ratio ours/bare {ratio:.2f} (goal <= {GOAL})")
    # a sanity check that both files hold the same animation
    back = usd.read_usd(os.path.join(work, "ours_noskin.usdc"))
    from pxr import Usd, UsdSkel

    stage = Usd.Stage.Open(os.path.join(work, "bare_noskin.usdc"))
    anim = UsdSkel.Animation(stage.GetPrimAtPath("/Root/Skel/Anim"))
    k = args.frames // 2
    bare_q = quat.from_xyzw(np.asarray(anim.GetRotationsAttr().Get(k), dtype=np.float64))
    same = float(np.max(quat.angle_between(bare_q, back.local_rot[k])))
    del anim, stage
    print(f"check: frame {k} rotations of the two files agree to {same:.1e} rad")
    ok = all(r <= GOAL for r in rows)
    print("goal met" if ok else "goal NOT met")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
