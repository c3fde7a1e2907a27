"""The walking envelope's corners, walked and checked (a measurement, not a speed benchmark).

For every stature × gravity × frame rate, the walk at the envelope's edges: the fastest cadence
GaitParams.check allows at double supports of 0.05, 0.2 and 0.45, and with the longest steps
at the default double support and at 0.45;
8 steps each, every check of the report. The README's envelope section quotes its result.

    python bench/envelope.py                       # the README's grid: 225 corners, ~1-5 min
    python bench/envelope.py --statures 1.75 --gravities 9.81 --fps 60
    python bench/envelope.py --random 400 --seed 3  # walks drawn at random inside the envelope
"""

from __future__ import annotations

import argparse
import json
import math
import random
import time
from dataclasses import replace

import humanoid
import rigs
from generators import footsteps as fs


def _fastest(params, leg: float, lo: float, hi: float) -> float | None:
    """The fastest cadence in [lo, hi] the envelope allows for these parameters (bisection)."""
    try:
        replace(params, cadence=lo).check(leg)
    except ValueError:
        return None
    for _ in range(50):
        mid = 0.5 * (lo + hi)
        try:
            replace(params, cadence=mid).check(leg)
            lo = mid
        except ValueError:
            hi = mid
    return lo


def corners(stature: float, gravity: float) -> dict:
    leg = rigs.load("default", height=stature).leg_length()
    base = fs.GaitParams.default_for(leg, gravity=gravity)
    scale = math.sqrt((gravity / 9.81) * (0.86 / leg))
    lo, hi = (c * scale for c in fs.CADENCE_RANGE)
    out = {}
    for d in (0.05, 0.2, 0.45):
        c = _fastest(replace(base, double_support=d), leg, lo, hi)
        out[f"double support {d:g}, fastest"] = None if c is None else dict(double_support=d, cadence=0.995 * c)
    for d in (base.double_support, 0.45):
        longest = fs.max_gait_step(d) * leg * 0.995
        c = _fastest(replace(base, double_support=d, step_length=longest), leg, lo, hi)
        out[f"longest steps at double support {d:g}, fastest"] = (
            None if c is None else dict(double_support=d, step_length=longest, cadence=0.995 * c))
    return out


_RATES = (24, 25, 30, 48, 50, 60, 90, 120, 144, 200, 240)


def drawn(rng: random.Random):
    """One walk drawn inside the envelope: ``(stature, gravity, fps, steps, gait keywords)``, or
    None where the draw falls outside it (the caller draws again)."""
    H, g = rng.uniform(1.4, 2.2), math.exp(rng.uniform(0.0, math.log(12.0)))
    fps = float(rng.choice(_RATES))
    if not 24 <= fps * math.sqrt(9.81 / g) <= 240:
        return None
    leg = rigs.load("default", height=H).leg_length()
    scale = math.sqrt((g / 9.81) * (0.86 / leg))
    p = replace(fs.GaitParams.default_for(leg, gravity=g), double_support=rng.uniform(0.05, 0.45),
                cadence=rng.uniform(*fs.CADENCE_RANGE) * scale, step_length=leg * rng.uniform(0.3, 1.0))
    try:
        p.check(leg)
    except ValueError:
        return None
    return H, g, fps, rng.randint(2, 10), dict(double_support=p.double_support, cadence=p.cadence, step_length=p.step_length)


def _walked(head: str, kw: dict, **walk) -> bool | None:
    try:
        report = humanoid.walk(**walk, **kw).report()
    except ValueError as exc:  # (a frame rate outside the envelope at this gravity)
        print(f"{head}: refused ({exc})")
        return None
    bad = [f"{c.name} {c.value:.3g}" for c in report.checks if not c.passed]
    bad += [f"{f.name} {f.value:.3g}" for f in report.figures if f.hard and f.passed is False]
    print(f"{head} {json.dumps({k: round(v, 3) for k, v in kw.items()})}: "
          + ("passed" if report.passed else "FAILED " + ", ".join(bad)), flush=True)
    return report.passed


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--statures", default="1.4,1.75,2.2")
    ap.add_argument("--gravities", default="1.0,1.62,3.71,9.81,12")
    ap.add_argument("--fps", default="24,60,240")
    ap.add_argument("--random", type=int, default=0, help="walks drawn at random inside the envelope instead")
    ap.add_argument("--seed", type=int, default=3)
    a = ap.parse_args()
    passed = failed = 0
    t0 = time.perf_counter()
    if a.random:
        rng = random.Random(a.seed)
        while passed + failed < a.random:
            d = drawn(rng)
            if d is not None:
                H, g, fps, steps, kw = d
                ok = _walked(f"{H:.3f} m, {g:.3f} m/s², {fps:g} fps, {steps} steps", kw, steps=steps, height=H, gravity=g, fps=fps)
                passed, failed = passed + bool(ok), failed + (ok is False)
        print(f"{passed} of {passed + failed} walks drawn inside the envelope pass ({time.perf_counter() - t0:.0f} s)")
        return
    for H in (float(x) for x in a.statures.split(",")):
        for g in (float(x) for x in a.gravities.split(",")):
            for name, kw in corners(H, g).items():
                for fps in (float(x) for x in a.fps.split(",")):
                    head = f"{H:g} m, {g:g} m/s², {fps:g} fps, {name}"
                    if kw is None:
                        print(f"{head}: no such corner (the envelope has no walk there)")
                        continue
                    ok = _walked(head, kw, steps=8, height=H, gravity=g, fps=fps)
                    if ok is not None:
                        passed, failed = passed + ok, failed + (not ok)
    print(f"{passed} of {passed + failed} corners pass ({time.perf_counter() - t0:.0f} s)")


if __name__ == "__main__":
    main()
