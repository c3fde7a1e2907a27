"""The centroidal moment pivot (CMP) against the multi-body ZMP: how far angular momentum about the
centre of mass moves the centre of pressure (Herr & Popovic 2008).

* CMP: where the line of the ground-reaction force through the CoM meets the ground, i.e. the
  cart-table ZMP of the whole-body CoM ``c``:
  ``x_cmp = x_c − (y_c − y_ground) ẍ_c / (ÿ_c + g)``, likewise for z.
* ZMP: the multi-body point-mass ZMP of :func:`humanoid.balance.zmp_of_points` over every
  segment's centre of mass (the segments' orbital angular momentum about the CoM is in it; their
  spin about their own centres, rotational inertia, is neglected as in the balance checks).

Their horizontal distance is the rate of angular momentum about the CoM over the vertical force.
Both come from the segment paths low-passed at 6 Hz (4th-order Butterworth, forward and back:
zero phase, as biomechanics filters before differentiating twice), then the same second
differences, so neither has noise the other has not.

Examples
--------
Two masses at 1.5 m and 0.5 m swinging against each other: the CoM stands still, so the CMP does,
while the ZMP moves by their angular momentum, ``a ω² sin ωt / (2 g)``:

>>> import numpy as np
>>> t = np.arange(400) / 100.0
>>> x = 0.1 * np.sin(2 * np.pi * t)
>>> seg = np.zeros((400, 2, 3)); seg[:, 0, 1], seg[:, 1, 1] = 1.5, 0.5
>>> seg[:, 0, 0], seg[:, 1, 0] = x, -x
>>> round(float(separation(t, seg, [1.0, 1.0])[125]), 3), round(0.1 * (2 * np.pi) ** 2 / (2 * 9.81), 3)
(0.201, 0.201)
>>> bool(np.allclose(cmp_of(t, seg, [1.0, 1.0]), 0.0, atol=1e-9))
True
"""

from __future__ import annotations

import numpy as np

from .balance import G, zmp_of_points

__all__ = ["CUTOFF", "low_pass", "cmp_of", "separation"]

#: The low-pass cutoff of the segment paths, Hz.
CUTOFF = 6.0


def low_pass(t, x, cutoff: float = CUTOFF) -> np.ndarray:
    """``x (T, ...)`` low-passed along time: 4th-order Butterworth at ``cutoff`` Hz, zero phase
    (``scipy.signal.filtfilt``). The clip's frame rate is its median frame interval; unchanged
    (a copy) when the Nyquist frequency is not above the cutoff or the clip is too short to filter."""
    from scipy.signal import butter, filtfilt

    t = np.asarray(t, dtype=np.float64)
    x = np.asarray(x, dtype=np.float64)
    if t.size < 2:
        return x.copy()
    fs = 1.0 / float(np.median(np.diff(t)))
    b, a = butter(4, cutoff / (fs / 2.0)) if cutoff < fs / 2.0 else (None, None)
    if b is None or t.size <= 3 * max(len(a), len(b)):
        return x.copy()
    return filtfilt(b, a, x, axis=0)


def cmp_of(t, seg, m, *, g: float = G, ground_height=0.0, cutoff: float | None = CUTOFF) -> np.ndarray:
    """The CMP ``(T, 2)`` ``(x, z)`` of segment centres ``seg (T, J, 3)`` with masses ``m (J,)``."""
    seg = np.asarray(seg, dtype=np.float64)
    m = np.asarray(m, dtype=np.float64)
    if cutoff is not None:
        seg = low_pass(t, seg, cutoff)
    com = np.einsum("j,tjk->tk", m, seg) / m.sum()
    return zmp_of_points(t, com[:, None, :], m.sum()[None], g=g, ground_height=ground_height)


def separation(t, seg, m, *, g: float = G, ground_height=0.0, cutoff: float | None = CUTOFF) -> np.ndarray:
    """Horizontal CMP–ZMP distance per frame ``(T,)``, metres (module docstring)."""
    seg = np.asarray(seg, dtype=np.float64)
    if cutoff is not None:
        seg = low_pass(t, seg, cutoff)
    zmp = zmp_of_points(t, seg, m, g=g, ground_height=ground_height)
    cmp = cmp_of(t, seg, m, g=g, ground_height=ground_height, cutoff=None)
    return np.linalg.norm(zmp - cmp, axis=-1)
