"""Compiled inner loops (numba) for the per-frame, per-joint work that numpy can only do in
many small passes: forward kinematics and points carried by joints.

Each kernel takes C-contiguous float64 arrays with the frames flattened into one leading axis
and writes into arrays it is given; the public, validated entry points are in
:mod:`humanoid.skeleton`. Compiled code is cached on disk (``cache=True``), so only the very
first call on a machine pays for the compilation.

Conventions as everywhere: quaternions (w, x, y, z), active rotations ``v' = q v q⁻¹``.
"""

from __future__ import annotations

import numba as nb
import numpy as np

__all__ = ["fk", "hulls", "points", "zmp_point_masses"]

_jit = nb.njit(cache=True, nogil=True, fastmath=False, boundscheck=False, error_model="numpy")


@_jit
def _rotate(w, x, y, z, vx, vy, vz):
    """``q v q⁻¹`` for a unit quaternion: ``t = 2 u × v``, ``v' = v + w t + u × t``."""
    tx = 2.0 * (y * vz - z * vy)
    ty = 2.0 * (z * vx - x * vz)
    tz = 2.0 * (x * vy - y * vx)
    return vx + w * tx + (y * tz - z * ty), vy + w * ty + (z * tx - x * tz), vz + w * tz + (x * ty - y * tx)


@_jit
def _fk(lr, root, parents, offsets, wr, wp):
    N, J = lr.shape[0], lr.shape[1]
    for f in range(N):
        for c in range(4):
            wr[f, 0, c] = lr[f, 0, c]
        for c in range(3):
            wp[f, 0, c] = root[f, c]
        for j in range(1, J):
            p = parents[j]
            aw, ax, ay, az = wr[f, p, 0], wr[f, p, 1], wr[f, p, 2], wr[f, p, 3]
            bw, bx, by, bz = lr[f, j, 0], lr[f, j, 1], lr[f, j, 2], lr[f, j, 3]
            wr[f, j, 0] = aw * bw - ax * bx - ay * by - az * bz
            wr[f, j, 1] = aw * bx + ax * bw + ay * bz - az * by
            wr[f, j, 2] = aw * by - ax * bz + ay * bw + az * bx
            wr[f, j, 3] = aw * bz + ax * by - ay * bx + az * bw
            rx, ry, rz = _rotate(aw, ax, ay, az, offsets[j, 0], offsets[j, 1], offsets[j, 2])
            wp[f, j, 0] = wp[f, p, 0] + rx
            wp[f, j, 1] = wp[f, p, 1] + ry
            wp[f, j, 2] = wp[f, p, 2] + rz


@_jit
def _points(wr, wp, joints, offsets, out):
    N, K = out.shape[0], out.shape[1]
    for f in range(N):
        for k in range(K):
            j = joints[k]
            rx, ry, rz = _rotate(wr[f, j, 0], wr[f, j, 1], wr[f, j, 2], wr[f, j, 3], offsets[k, 0], offsets[k, 1], offsets[k, 2])
            out[f, k, 0] = wp[f, j, 0] + rx
            out[f, k, 1] = wp[f, j, 1] + ry
            out[f, k, 2] = wp[f, j, 2] + rz


def _c(a) -> np.ndarray:
    return np.ascontiguousarray(a, dtype=np.float64)


def fk(local_rot: np.ndarray, root: np.ndarray, parents: np.ndarray, offsets: np.ndarray):
    """World rotations ``(N, J, 4)`` and positions ``(N, J, 3)`` from local rotations
    ``(N, J, 4)``, root positions ``(N, 3)``, parent indices ``(J,)`` (each before its
    children) and rest offsets from the parent ``(J, 3)``."""
    lr = _c(local_rot)
    N, J = lr.shape[0], lr.shape[1]
    wr = np.empty((N, J, 4))
    wp = np.empty((N, J, 3))
    _fk(lr, _c(root), np.ascontiguousarray(parents, dtype=np.int64), _c(offsets), wr, wp)
    return wr, wp


def points(world_rot: np.ndarray, world_pos: np.ndarray, joints: np.ndarray, offsets: np.ndarray) -> np.ndarray:
    """World positions ``(N, K, 3)`` of points given in joint frames: ``joints (K,)``, ``offsets (K, 3)``."""
    wr, wp = _c(world_rot), _c(world_pos)
    joints = np.ascontiguousarray(joints, dtype=np.int64)
    out = np.empty((wr.shape[0], joints.size, 3))
    _points(wr, wp, joints, _c(offsets), out)
    return out


@_jit
def _hulls(pts, active, tol, order, count):
    T, K = pts.shape[0], pts.shape[1]
    act = np.empty(K, dtype=np.bool_)
    nxt = np.empty(K, dtype=np.int64)
    vert = np.empty(K, dtype=np.bool_)
    for t in range(T):
        # near-duplicates of an earlier active point drop out
        for k in range(K):
            act[k] = active[t, k]
            if act[k]:
                for i in range(k):
                    if active[t, i]:
                        dx = pts[t, k, 0] - pts[t, i, 0]
                        dz = pts[t, k, 1] - pts[t, i, 1]
                        if np.sqrt(dx * dx + dz * dz) <= tol:
                            act[k] = False
                            break
        n_act = 0
        for k in range(K):
            if act[k]:
                n_act += 1
        # edge i → j is a hull edge when every other active point lies left of it, or on it
        for i in range(K):
            nxt[i] = 0
            vert[i] = False
            if not act[i]:
                continue
            for j in range(K):
                if j == i or not act[j]:
                    continue
                ex = pts[t, j, 0] - pts[t, i, 0]
                ez = pts[t, j, 1] - pts[t, i, 1]
                elen = np.sqrt(ex * ex + ez * ez)
                e2 = elen * elen if elen > 0 else 1.0
                tol_e = tol * elen
                ok = True
                for k in range(K):
                    if k == i or k == j or not act[k]:
                        continue
                    kx = pts[t, k, 0] - pts[t, i, 0]
                    kz = pts[t, k, 1] - pts[t, i, 1]
                    cr = ex * kz - ez * kx
                    if cr > tol_e:
                        continue
                    proj = (ex * kx + ez * kz) / e2
                    if abs(cr) <= tol_e and proj >= -1e-12 and proj <= 1.0 + 1e-12:
                        continue
                    ok = False
                    break
                if ok:
                    nxt[i] = j
                    vert[i] = True
                    break
            if n_act == 1:
                vert[i] = True
        c = 0
        start = -1
        for k in range(K):
            if vert[k]:
                c += 1
                if start < 0 or pts[t, k, 0] < pts[t, start, 0] or (
                    pts[t, k, 0] == pts[t, start, 0] and pts[t, k, 1] < pts[t, start, 1]
                ):
                    start = k
        count[t] = c
        cur = max(start, 0)
        for s in range(K):
            if s < c:
                order[t, s] = cur
                cur = nxt[cur]
            else:
                order[t, s] = -1


def hulls(pts: np.ndarray, active: np.ndarray, tol: float):
    """Convex hulls of small point sets per frame: ``pts (T, K, 2)``, ``active (T, K)``.

    Returns ``order (T, K)`` (vertex indices counter-clockwise from the smallest x then z,
    padded with -1) and ``count (T,)``. Edge ``i → j`` is a hull edge when every other
    active point lies more than ``tol`` left of it or on the segment; near-duplicates
    (within ``tol``) of an earlier active point drop out.
    """
    p = _c(pts)
    T, K = p.shape[0], p.shape[1]
    order = np.empty((T, K), dtype=np.int64)
    count = np.empty(T, dtype=np.int64)
    _hulls(p, np.ascontiguousarray(active, dtype=np.bool_), float(tol), order, count)
    return order, count


@_jit
def _zmp(t, seg, m, g, gh, w0, w1, out):
    T, J = seg.shape[0], seg.shape[1]
    n = w0.size
    acc = np.empty(3)
    for f in range(T):
        num_x = 0.0
        num_z = 0.0
        den = 0.0
        if 0 < f < T - 1:
            h1 = t[f] - t[f - 1]
            h2 = t[f + 1] - t[f]
            c = 2.0 / (h1 * h2 * (h1 + h2))
        for j in range(J):
            for d in range(3):
                if f == 0:
                    a = 0.0
                    for i in range(n):
                        a += w0[i] * seg[i, j, d]
                elif f == T - 1:
                    a = 0.0
                    for i in range(n):
                        a += w1[i] * seg[T - n + i, j, d]
                else:
                    a = c * (h1 * seg[f + 1, j, d] - (h1 + h2) * seg[f, j, d] + h2 * seg[f - 1, j, d])
                acc[d] = a
            w = m[j] * (g + acc[1])
            hgt = seg[f, j, 1] - gh[f]
            den += w
            num_x += w * seg[f, j, 0] - m[j] * hgt * acc[0]
            num_z += w * seg[f, j, 2] - m[j] * hgt * acc[2]
        out[f, 0] = num_x / den
        out[f, 1] = num_z / den


def zmp_point_masses(t, seg, m, g: float, ground_height, w_first, w_last) -> np.ndarray:
    """Point-mass ZMP ``(T, 2)`` (x, z) of masses ``m (J,)`` on paths ``seg (T, J, 3)`` at times
    ``t (T,)`` (T ≥ 3), accelerations by three-point second differences inside and the given
    one-sided stencils at the ends; the ground plane at ``ground_height (T,)``::

        p_x = Σ m_i ((g + ÿ_i) x_i − h_i ẍ_i) / Σ m_i (g + ÿ_i)
    """
    out = np.empty((seg.shape[0], 2))
    _zmp(_c(t), _c(seg), _c(m), float(g), _c(ground_height), _c(w_first), _c(w_last), out)
    return out
