"""Where a swing foot passes the planted one: swings follow the turn and keep clear of the other foot.

A swing's quintic path (:mod:`generators.walk.tracks`) runs along the chord from toe off to
heel strike. On a straight walk that passes the planted foot a step width away; on a turn the
chord cuts the corner, towards the planted inner foot, and on a tight turn (``arc:720,1``, a
closed Hermite loop) it runs through it. People swing the foot along the turn and around the
standing foot. So each swing ``k`` gets a sideways bow ``lateral[k] · side_bump(τ)``
(:func:`generators.walk.tracks.side_bump`: zero value, slope and curvature at both ends, so the
stances' velocities and the path's smoothness are kept), chosen in two parts:

* *following the turn* (:func:`turn_bows`, before the legs are solved): the bow of the cubic
  Hermite path with tangents of the chord's length along the two footprints' headings, whose
  middle is ``c (d₀ − d₁) / 8`` off the chord — the sagitta ``(c/2) tan(Δh/4)`` of the circular
  arc through both ends, to second order in the turn Δh (zero on a straight walk);
* *keeping clear* (:func:`clear_swings`, once the legs are solved on the pelvis's path): if
  the swinging sole's outline would still come within :data:`CLEARANCE` of the planted sole's
  outline (the other foot's stance during the swing), the bow grows away from the planted
  foot, on the swinging foot's own side of it (a left foot passes a planted right foot on its
  left), by bisection, to the least that clears it on every frame of the swing that a bow
  can clear: by the full clearance from a quarter into the swing to a quarter before its end,
  by less nearer toe off and heel strike (as the bow's own shape: none at the ends), where the
  footprints, not the bow, set the gap (feet side by side on short steps were bowed out by up
  to 0.48 m to keep a centimetre there).

  The swinging outline is the one the clip will have: the sole sites of the legs solved on
  the pelvis's path, where the leg solve pitches the swing foot down at the ankle's limit
  (under a backward-leaning shank a foot held to its track would overbend the ankle; on short
  fast swings the sites move up to 12 cm off the track). Swings whose track outline (the
  foot pitched as its track pitches it: :func:`generators.walk.tracks.sole_shadow`) stays
  :data:`NEAR` or more from the planted foot (most: every swing of a straight walk) are left
  as they are without that measurement.

The per-frame check that holds the result is ``feet.overlap`` (:mod:`humanoid.contacts`).
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from humanoid.geometry import convex_overlap

from .tracks import FootTrack, place_outline, side_bump, sole_shadow

__all__ = ["CLEARANCE", "NEAR", "clear_swings", "turn_bows"]

#: m: the least horizontal gap kept between the swinging and the planted sole outlines
CLEARANCE = 0.01
#: m: swings whose track outline stays this far from the planted foot are not measured further
#: (the solved foot lies within 5 mm of its track's outline across its heading, and up to 2.8 cm
#: along it: the leg solve's ankle clamp pitches a steady swing's hanging foot further down, which
#: moves its outline along the foot only)
NEAR = 0.03
_PHASES = np.linspace(0.05, 0.95, 19)  # where a swing's track is tested for nearness
_QUARTER = float(side_bump(0.25))  # the bow's shape a quarter into the swing
_MAX_BOW = 0.5  # m: the most a swing is bowed to keep clear (then it goes as close as it can)
_ROUNDS = 14  # bisection steps: 0.5 m / 2¹⁴ = 0.03 mm


def _grown(outline: np.ndarray, by) -> np.ndarray:
    """Convex outlines ``(..., K, 2)`` moved outwards from their centroids by ``by`` at every vertex."""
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


def turn_bows(tracks: dict[str, FootTrack]) -> dict[str, FootTrack]:
    """The two feet's tracks with every swing bowed to follow the turn (module docstring)."""
    out = {}
    for side, track in tracks.items():
        st = track.stances
        if len(st) < 2:
            out[side] = track
            continue
        lateral = np.array([_turn_bow(a.anchor[[0, 2]], b.anchor[[0, 2]], a.heading, b.heading)
                            for a, b in zip(st[:-1], st[1:])])
        out[side] = replace(track, lateral=lateral)
    return out


def _away(side: str, a, b, planted) -> np.ndarray:
    """The unit normal of the swing's chord towards the swinging foot's own side of the planted foot."""
    chord = b.anchor[[0, 2]] - a.anchor[[0, 2]]
    n = np.array([-chord[1], chord[0]]) / max(float(np.hypot(*chord)), 1e-9)
    h = float(np.mean([o.heading for o in planted]))
    own = np.array([np.cos(h), -np.sin(h)]) * (1.0 if side == "left" else -1.0)  # (left of heading h)
    return n if float(n @ own) > 0 else -n


def clear_swings(tracks: dict[str, FootTrack], poses, t: np.ndarray, solved) -> dict[str, FootTrack]:
    """The tracks (turn bows given) with every swing that comes near the planted foot bowed
    further to keep :data:`CLEARANCE` from it (module docstring). ``poses``: each track at the
    frame times ``t``; ``solved(side, frames)`` gives the swinging foot's outline ``(F, K, 2)``
    (``FootModel.outline_names``, in order) at frames of ``t`` as the legs solved on the
    pelvis's path place it."""
    out = {}
    for side, track in tracks.items():
        other = tracks["right" if side == "left" else "left"]
        st = track.stances
        if len(st) < 2:
            out[side] = track
            continue
        lateral = track.lateral.copy()
        t_off, t_on = np.array([a.t_off for a in st[:-1]]), np.array([b.t_on for b in st[1:]])
        t_sw = t_off[:, None] + _PHASES[None, :] * (t_on - t_off)[:, None]
        near_outline = sole_shadow(track.model, track.evaluate(t_sw.ravel())).reshape(len(st) - 1, _PHASES.size, -1, 2)
        # every planted outline once, and the bounding boxes that spare most swings the exact test
        o_on, o_off = np.array([o.t_on for o in other.stances]), np.array([o.t_off for o in other.stances])
        all_walls = place_outline(other.model.outline, np.array([o.anchor[[0, 2]] for o in other.stances]),
                                  np.array([o.heading for o in other.stances]))  # (S, K, 2)
        w_lo, w_hi = all_walls.min(axis=1), all_walls.max(axis=1)  # (S, 2)
        s_lo, s_hi = near_outline.min(axis=(1, 2)), near_outline.max(axis=(1, 2))  # (n_sw, 2)
        during = [np.flatnonzero((o_on < b.t_on) & (o_off > a.t_off)) for a, b in zip(st[:-1], st[1:])]
        boxed = [k for k, idx in enumerate(during) if idx.size and not np.all(np.any(
            (s_lo[k] > w_hi[idx] + NEAR) | (w_lo[idx] > s_hi[k] + NEAR), axis=-1))]  # (boxes within NEAR)
        near = set()
        if boxed:  # the exact test, all those swings at once (planted stances padded by repeating the first)
            width = max(during[k].size for k in boxed)
            idx = np.array([np.r_[during[k], np.repeat(during[k][:1], width - during[k].size)] for k in boxed])
            depth = convex_overlap(near_outline[boxed][:, :, None], _grown(all_walls[idx], NEAR)[:, None])
            near = {k for k, d in zip(boxed, depth) if np.any(d > 0.0)}
        pose = poses[side]
        for k, (a, b) in enumerate(zip(st[:-1], st[1:])):
            if k not in near:
                continue  # (well clear: the track's outline is enough to know)
            planted = [other.stances[i] for i in during[k]]
            walls = all_walls[during[k]]
            frames = np.flatnonzero(pose.in_swing & (t > a.t_off) & (t < b.t_on))
            if frames.size == 0:
                continue
            here = solved(side, frames)  # (F, K, 2), with the bow it has now
            bump = side_bump(pose.swing_phase[frames])[:, None, None]
            # (the full clearance from a quarter into the swing to a quarter before its end, less
            # towards toe off and heel strike, where the footprints set the gap: none at the ends)
            grown = _grown(walls[None], CLEARANCE * np.minimum(1.0, bump[:, :, :, None] / _QUARTER))  # (F, W, K, 2)
            base = lateral[k].copy()

            def depth(bow: np.ndarray, here=here, bump=bump, grown=grown, base=base) -> np.ndarray:
                return convex_overlap((here + (bow - base)[None, None, :] * bump)[:, None], grown)

            away = _away(side, a, b, planted)
            clearable = depth(base + _MAX_BOW * away) <= 0.0  # (what the largest bow cannot clear, no bow will)
            if not np.any(depth(base)[clearable] > 0.0):
                continue
            lo, hi = 0.0, _MAX_BOW
            for _ in range(_ROUNDS):
                mid = 0.5 * (lo + hi)
                lo, hi = (mid, hi) if np.any(depth(base + mid * away)[clearable] > 0.0) else (lo, mid)
            lateral[k] = base + hi * away
        out[side] = track if np.array_equal(lateral, track.lateral) else replace(track, lateral=lateral)
    return out
