"""The walking envelope's corners, walked and checked (a measurement, not a speed benchmark).

For every stature × gravity × frame rate, the walk at the envelope's edges: the fastest cadence
GaitParams.check allows at double supports of 0.05, 0.2 and 0.45, and at the longest steps;
8 steps each, every check of the report. The README's envelope section quotes its result.

    python bench/envelope.py                       # the README's grid: 180 corners, ~10 min
    python bench/envelope.py --statures 1.75 --gravities 9.81 --fps 60
"""

from __future__ import annotations

import argparse
import json
import math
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
    longest = fs.MAX_GAIT_STEP * leg * 0.995
    c = _fastest(replace(base, step_length=longest), leg, lo, hi)
    out["longest steps, fastest"] = None if c is None else dict(step_length=longest, cadence=0.995 * c)
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--statures", default="1.4,1.75,2.2")
    ap.add_argument("--gravities", default="1.0,1.62,3.71,9.81,12")
    ap.add_argument("--fps", default="24,60,240")
    a = ap.parse_args()
    passed = failed = 0
    t0 = time.perf_counter()
    for H in (float(x) for x in a.statures.split(",")):
        for g in (float(x) for x in a.gravities.split(",")):
            for name, kw in corners(H, g).items():
                for fps in (float(x) for x in a.fps.split(",")):
                    head = f"{H:g} m, {g:g} m/s², {fps:g} fps, {name}"
                    if kw is None:
                        print(f"{head}: no such corner (the envelope has no walk there)")
                        continue
                    try:
                        report = humanoid.walk(steps=8, height=H, gravity=g, fps=fps, **kw).report()
                    except ValueError as exc:  # (a frame rate outside the envelope at this gravity)
                        print(f"{head}: refused ({exc})")
                        continue
                    bad = [f"{c.name} {c.value:.3g}" for c in report.checks if not c.passed]
                    bad += [f"{f.name} {f.value:.3g}" for f in report.figures if f.hard and f.passed is False]
                    passed, failed = passed + report.passed, failed + (not report.passed)
                    print(f"{head} {json.dumps({k: round(v, 3) for k, v in kw.items()})}: "
                          + ("passed" if report.passed else "FAILED " + ", ".join(bad)), flush=True)
    print(f"{passed} of {passed + failed} corners pass ({time.perf_counter() - t0:.0f} s)")


if __name__ == "__main__":
    main()
