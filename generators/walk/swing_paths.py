"""Where a swing foot passes the planted one: swings follow the turn and keep clear of the other foot.

A swing's quintic path (:mod:`generators.walk.tracks`) runs along the chord from toe off to
heel strike. On a straight walk that passes the planted foot a step width away; on a turn the
chord cuts the corner, towards the planted inner foot, and on a tight turn (``arc:720,1``, a
closed Hermite loop) it runs through it. People swing the foot along the turn and around the
standing foot. So each swing ``k`` gets a sideways bow ``lateral[k] · side_bump(τ)``
(:func:`generators.walk.tracks.side_bump`: zero value, slope and curvature at both ends, so the
stances' velocities and the path's smoothness are kept), chosen in two parts:

* *following the turn*: the bow of the cubic Hermite path with tangents of the chord's length
  along the two footprints' headings, whose middle is ``c (d₀ − d₁) / 8`` off the chord — the
  sagitta ``(c/2) tan(Δh/4)`` of the circular arc through both ends, to second order in the
  turn Δh (zero on a straight walk);
* *keeping clear*: if the swinging sole's outline (the foot flat at its pose, which covers the
  pitched foot's shadow) would still come within :data:`CLEARANCE` of the planted sole's outline
  (the other foot's stance during the swing), the bow grows away from the planted foot, by
  bisection, to the least that clears it at every sampled phase.

The per-frame check that holds the result is ``feet.overlap`` (:mod:`humanoid.contacts`).
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from humanoid.geometry import convex_overlap

from .tracks import FootTrack, foot_yaw, place_outline, side_bump

__all__ = ["CLEARANCE", "bow_swings"]

#: m: the least horizontal gap kept between the swinging and the planted sole outlines
CLEARANCE = 0.01
_PHASES = np.linspace(0.05, 0.95, 19)  # where a swing is tested
_MAX_BOW = 0.5  # m: the most a swing is bowed to keep clear (then it goes as close as it can)
_ROUNDS = 14  # bisection steps: 0.5 m / 2¹⁴ = 0.03 mm


def _grown(outline: np.ndarray, by: float) -> np.ndarray:
    """A convex outline moved outwards from its centroid by ``by`` at every vertex."""
    centre = outline.mean(axis=-2, keepdims=True)
    d = outline - centre
    return outline + by * d / np.linalg.norm(d, axis=-1, keepdims=True)


def _turn_bow(p0: np.ndarray, p1: np.ndarray, h0: float, h1: float) -> np.ndarray:
    """The sideways part of ``c (d₀ − d₁) / 8``: the middle of the turn-following Hermite path off the chord."""
    chord = p1 - p0
    c = float(np.hypot(*chord))
    if c < 1e-9:
        return np.zeros(2)
    d0, d1 = np.array([np.sin(h0), np.cos(h0)]), np.array([np.sin(h1), np.cos(h1)])
    n = np.array([-chord[1], chord[0]]) / c
    return n * float(n @ (c * (d0 - d1) / 8.0))


def bow_swings(tracks: dict[str, FootTrack]) -> dict[str, FootTrack]:
    """The two feet's tracks with every swing bowed to follow the turn and to keep clear of the
    planted foot (module docstring)."""
    out = {}
    for side, track in tracks.items():
        other = tracks["right" if side == "left" else "left"]
        n_sw = len(track.stances) - 1
        if n_sw <= 0:
            out[side] = track
            continue
        bare = replace(track, lateral=None)
        st = track.stances
        t_sw = np.array([[a.t_off + u * (b.t_on - a.t_off) for u in _PHASES] for a, b in zip(st[:-1], st[1:])])
        pose = bare.evaluate(t_sw.ravel())
        ankle = pose.ankle_pos.reshape(n_sw, _PHASES.size, 3)
        heading = foot_yaw(pose.foot_rot).reshape(n_sw, _PHASES.size)
        off = track.model.ankle_off
        # the flat foot's anchor under its ankle (the ankle offset turned with the heading)
        c, s = np.cos(heading), np.sin(heading)
        anchor = np.stack((ankle[..., 0] - (off[0] * c + off[2] * s), ankle[..., 2] - (off[2] * c - off[0] * s)), -1)
        swing_outline = place_outline(track.model.outline, anchor, heading)  # (n_sw, P, K, 2)
        bump = side_bump(_PHASES)[None, :, None, None]
        lateral = np.zeros((n_sw, 2))
        for k, (a, b) in enumerate(zip(st[:-1], st[1:])):
            base = _turn_bow(a.anchor[[0, 2]], b.anchor[[0, 2]], a.heading, b.heading)
            planted = [o for o in other.stances if o.t_on < b.t_on and o.t_off > a.t_off]
            if not planted:
                lateral[k] = base
                continue
            walls = np.stack([_grown(place_outline(other.model.outline, o.anchor[[0, 2]], np.array(o.heading)), CLEARANCE)
                              for o in planted])  # (W, K, 2)

            def hits(bow: np.ndarray) -> bool:
                moved = swing_outline[k] + bow[None, None, :] * bump[0]
                return bool(np.any(convex_overlap(moved[:, None], walls[None]) > 0.0))

            if not hits(base):
                lateral[k] = base
                continue
            chord = b.anchor[[0, 2]] - a.anchor[[0, 2]]
            n = np.array([-chord[1], chord[0]]) / max(float(np.hypot(*chord)), 1e-9)
            centre = np.mean([o.anchor[[0, 2]] for o in planted], axis=0)
            away = -n if float(n @ (centre - 0.5 * (a.anchor + b.anchor)[[0, 2]])) > 0 else n
            lo, hi = 0.0, _MAX_BOW
            if hits(base + hi * away):
                lateral[k] = base + hi * away
                continue
            for _ in range(_ROUNDS):
                mid = 0.5 * (lo + hi)
                lo, hi = (mid, hi) if hits(base + mid * away) else (lo, mid)
            lateral[k] = base + hi * away
        out[side] = replace(track, lateral=lateral)
    return out
