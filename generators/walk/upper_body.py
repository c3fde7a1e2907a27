"""The walk's upper body at its keys: pelvis, spine, arms, fingers and head from the style signals.

Everything but the legs follows from the style signals alone, not from where the pelvis is,
so the walking generator poses it once, at the key frames, in one pass over them
(:func:`generators.walk.kernels.upper_body_pose`, or its numpy twin for short clips):

* the root turned to the walking heading and rolled into turns, the pelvis rotated and
  tilted with the stride (given, from :func:`generators.walk.kernels.pelvis_frames`);
* the spine's twist joints turning the thorax (``R_y``, the twist shared between them) against
  the pelvis with its own amplitude and phase (below), and its lean joints leaning forward
  with speed and pitching a little twice per stride (``R_x`` before their own rotation);
* each arm swinging opposite to its leg: the shoulder flexed by ``arm_swing · s`` against the
  same-side leg and abducted, the elbow bent by ``elbow_flexion`` plus its share of the swing
  (never straighter than 0; more in the forward swing), every finger joint curled by
  ``finger_curl``;
* the head stabilised, not frozen: facing the heading, keeping ``head_follow`` of the trunk's
  own rotation (the neck takes up the rest), and nodding a little twice per stride.

Joints not named keep the rig's rest rotation. Quaternions (w, x, y, z), active rotations.

The style signals (:func:`upper_body_signals`)
----------------------------------------------
The gait phase ``φ`` advances by π from each heel strike to the next (0 at a left one), through
the footprints' times, smoothed (so that a step's change of duration bends it, C∞, instead of
kinking it); ``env`` is the stride signal's envelope (its step amplitudes, eased in and out at the
start and the end). The walking speed ``v`` (the planned CoM's, smoothed over about a stride) is
compared by dynamic similarity with the reference body's: ``v̂ = v √(L_ref g_E / (L g))``, ``L``
the leg (thigh + shank), ``L_ref`` the 1.75 m body's (0.859 m), so a taller or a Moon walker is
judged at its own Froude number.

* **Arms** grow with speed: the stride signal times ``(v̂ / 1.3 m/s)^arm_swing_speed_exponent``
  (clipped to 0.3–1.4). Shoulder flexion 35–50° peak to peak at 1.3 m/s (CMU 07_01 at 1.36 m/s: 46°;
  REFERENCE.md §4: 25–45°, growing with speed).
* **Thorax** rotation (transverse, in the world): ``thorax_rotation · env · cos(φ + π − ψ)``,
  the pelvis's rotation being ``−pelvis_rotation · s`` with ``s = env · cos φ``: the thorax lags the
  pelvis by the relative phase ``ψ = thorax_phase + thorax_phase_per_speed · (v̂ − 1.3 m/s)``,
  kept within 20–155° (never a mirror: at 180° the thorax would be the pelvis negated, a correlation of
  −1, the walk issue 14 measured). In people the thorax and the pelvis rotate nearly in phase at slow
  speeds and shift towards anti-phase as the speed grows (van Emmerik & Wagenaar 1996, "Effects of
  walking velocity on relative phase dynamics in the trunk in human walking", J. Biomech. 29;
  Lamoth, Beek & Meijer 2002, "Pelvis–thorax coordination in the transverse plane during gait",
  Gait Posture 16: the relative Fourier phase at the thorax's main frequency; Bruijn et al. 2008,
  Gait Posture 27: the pelvis comes in phase with the thigh while the thorax keeps counter-rotating),
  the thorax turning about 7–10° peak to peak and the pelvis 8–10°. The defaults (``WalkOptions``): 145° at 1.3 m/s
  (CMU 07_01 at 1.36 m/s measures 149° by :mod:`humanoid.cycle_events`, its thorax 0.7 of its pelvis),
  falling by 90° per m/s towards slower walks; the thorax turning ±4.25° against the pelvis's ±4°.
* **Trunk pitch**: ``trunk_pitch_swing · ê · cos(2φ − trunk_pitch_phase)`` added to the lean (``ê`` the
  envelope as a share of its steady value, its 90th percentile: short steps, as on stairs, pitch as much),
  twice per stride (Thorstensson et al. 1984, "Trunk movements in human locomotion", Acta Physiol.
  Scand. 121: the trunk's sagittal oscillation is biphasic, a few degrees; CMU 07_01: 2.6° peak to peak).
* **Head**: ``head_follow`` of the trunk's rotation in the heading's frame (yaw, roll and pitch;
  the neck counters the rest), and a nod ``head_nod · ê · cos(2φ − head_nod_phase)`` (nose down
  positive), twice per stride and lagging the trunk's rise and fall: the head pitches to keep the
  gaze on a point ahead as it moves up and down (Pozzo, Berthoz & Lefort 1990, "Head stabilization
  during various locomotor tasks in humans", Exp. Brain Res. 82: head pitch held within a few
  degrees, stabilised with respect to the gaze; Hirasaki et al. 1999, "Effects of walking velocity
  on vertical head and body movements during locomotion", Exp. Brain Res. 127: the head's pitch
  compensates its vertical translation, most at 1.2–1.8 m/s). The defaults keep the head within
  about ±1.5° of level and of the travel direction.
"""

from __future__ import annotations

import numpy as np

from humanoid import compiled
from humanoid.balance import G as _G_EARTH  # (m/s²: the gravity the reference body's speed is for)

__all__ = ["upper_body_keys", "upper_body_signals", "REF_LEG", "REF_SPEED"]

#: m: the reference (1.75 m) body's leg, thigh + shank: hip minus ankle height, (0.530 − 0.039) H
#: (Drillis & Contini, REFERENCE.md §2).
REF_LEG = (0.530 - 0.039) * 1.75
#: m/s: the speed the upper body's style values are for (on the reference body, on Earth).
REF_SPEED = 1.3


def upper_body_signals(t, heel_strikes, env, speed, leg: float, g: float, ts: float, fps: float, opts, smooth) -> dict:
    """The upper body's own style signals (the module notes), ``(T,)`` each.

    ``heel_strikes``: ``(time, side)`` of the footfalls whose strides drive the stride signal
    (``side`` ``"left"`` or ``"right"``), in time order; ``env`` ``(T,)`` the stride signal's
    envelope (its step amplitudes, eased in and out); ``speed`` ``(T,)`` m/s along the heading;
    ``leg`` m; ``g`` m/s²; ``ts`` the walk's time scale (√(g_E / g)); ``fps``; ``opts`` the walk's
    style (:class:`generators.walk.generate.WalkOptions`); ``smooth(y, sigma_frames)`` the walk's
    Gaussian smoothing along the frames, ends held.

    Returns ``phase`` (φ, radians), ``env``, ``steady`` (ê), ``speed_eq`` (v̂, m/s), ``arm`` (the arms' gain),
    ``thorax`` (the thorax's signal, in units of ``thorax_rotation``), ``pitch`` (radians, added to
    the lean) and ``nod`` (radians)."""
    t = np.asarray(t, dtype=np.float64)
    env = np.asarray(env, dtype=np.float64)
    # the gait phase: π per step, even multiples at the left heel strikes
    times, m = [], []
    for time, side in heel_strikes:
        k = 0 if side == "left" else 1
        if m:
            k = m[-1] + 1 if (m[-1] + k) % 2 else m[-1] + 2
        if times and time <= times[-1] + 1e-9:
            continue
        times.append(float(time))
        m.append(k)
    if len(times) >= 2:
        tk, pk = np.array(times), np.pi * np.array(m, dtype=np.float64)
        rate0, rate1 = (pk[1] - pk[0]) / (tk[1] - tk[0]), (pk[-1] - pk[-2]) / (tk[-1] - tk[-2])
        phase = np.interp(t, tk, pk)
        phase = np.where(t < tk[0], pk[0] + rate0 * (t - tk[0]), phase)
        phase = np.where(t > tk[-1], pk[-1] + rate1 * (t - tk[-1]), phase)
        # (a linear phase is unchanged by a symmetric blur: only the changes of rate are rounded;
        # the ends extrapolated so that the blur does not bend them)
        r = int(4 * 0.15 * ts * fps) + 1
        dt = 1.0 / fps
        pad_l = phase[0] + rate0 * dt * np.arange(-r, 0)
        pad_r = phase[-1] + rate1 * dt * np.arange(1, r + 1)
        phase = smooth(np.concatenate((pad_l, phase, pad_r)), 0.15 * ts * fps)[r:r + t.size]
    else:
        phase = np.zeros_like(t)
    scale = np.sqrt(REF_LEG * _G_EARTH / (float(leg) * float(g)))
    speed_eq = smooth(np.asarray(speed, dtype=np.float64), 0.4 * ts * fps) * scale
    ratio = np.clip(speed_eq / REF_SPEED, 0.3, 1.4)
    arm = ratio ** float(opts.arm_swing_speed_exponent)
    psi = np.clip(opts.thorax_phase + opts.thorax_phase_per_speed * (speed_eq - REF_SPEED), np.radians(20.0), np.radians(155.0))
    thorax = env * np.cos(phase + np.pi - psi)
    # (the trunk's pitch and the head's nods do not shrink with short steps, as on stairs: the
    # envelope as a share of its steady value)
    steady = np.clip(env / max(float(np.percentile(env, 90)), 1e-6), 0.0, 1.0)
    pitch = opts.trunk_pitch_swing * steady * np.cos(2 * phase - opts.trunk_pitch_phase)
    nod = opts.head_nod * steady * np.cos(2 * phase - opts.head_nod_phase)
    return dict(phase=phase, env=env, steady=steady, speed_eq=speed_eq, arm=arm, thorax=thorax, pitch=pitch, nod=nod)


def upper_body_keys(rest_rotation, q_root, q_sacro, s, lean, heading, joints: dict, style: dict, *,
                    thorax=None, nod=None, frames: int | None = None) -> np.ndarray:
    """Local rotations ``(F, J, 4)`` of the upper body at ``F`` keys (the module notes).

    ``rest_rotation (J, 4)``; per key: the root's and pelvis's rotations ``(F, 4)``, the arms'
    stride signal ``s``, the forward ``lean`` (radians, shared out among the lean joints) and the
    ``heading``, ``(F,)`` each; ``thorax`` the thorax's signal and ``nod`` the head's nod (radians),
    ``(F,)`` (``s`` and none by default). ``joints``: ``sacro``, ``head`` (ints), ``twist``,
    ``lean``, ``neck_chain`` (the joints between root and neck whose rotation is not the
    identity, root side first), ``shoulder``, ``elbow`` ((left, right)) and ``fingers``
    ((left list, right list)). ``style``: ``thorax_rotation``, ``arm_swing``, ``arm_abduction``,
    ``elbow_flexion``, ``elbow_swing``, ``finger_curl`` (radians), ``head_follow`` (a share, 0 by
    default). ``frames``: the size of the work the keys are for, which picks the kernels' tier
    (:func:`humanoid.compiled.pick`; the number of keys by default)."""
    F = np.shape(s)[0]
    left, right = list(joints["fingers"][0]), list(joints["fingers"][1])
    thorax = s if thorax is None else thorax
    nod = np.zeros(F) if nod is None else nod
    # (one walk, one tier: ``frames`` is the clip's frame count, for the keys of a whole clip)
    return compiled.pick("generators.walk.kernels", F if frames is None else frames).upper_body_pose(
        rest_rotation, q_root, q_sacro, int(joints["sacro"]), s, thorax, lean, heading, nod, joints["twist"],
        float(style["thorax_rotation"]), joints["lean"], joints["shoulder"], joints["elbow"], left + right,
        [0] * len(left) + [1] * len(right), float(style["arm_swing"]), float(style["arm_abduction"]),
        float(style["elbow_flexion"]), float(style["elbow_swing"]), float(style["finger_curl"]), joints["neck_chain"],
        int(joints["head"]), float(style.get("head_follow", 0.0)))
