#!/usr/bin/env python3
"""The physics judge's table for `make -C scripts sim`: per object, the share of trials whose best
grasp lifted in `sq-eval simulate`, beside the share that passed `sq-eval score`'s geometric
checks, and every trial where the two disagree.

    scripts/sim_report.py OUT SOLVER OBJECT... > OUT/sim.md

Reads OUT/scenes/OBJECT/TRIAL/{sim,score}-SOLVER.json."""
import json
import os
import sys


def load(path):
    try:
        with open(path) as f:
            return json.load(f)
    except (OSError, ValueError):
        return None


def main():
    if len(sys.argv) < 4:
        sys.exit(__doc__)
    out, solver, objects = sys.argv[1], sys.argv[2], sys.argv[3:]
    rows, disagree = [], []
    for obj in objects:
        folder = os.path.join(out, "scenes", obj)
        trials = sorted(os.listdir(folder)) if os.path.isdir(folder) else []
        lifted = passed = n = 0
        for t in trials:
            sim = load(os.path.join(folder, t, "sim-%s.json" % solver))
            score = load(os.path.join(folder, t, "score-%s.json" % solver))
            if sim is None:
                continue
            n += 1
            s = sim.get("simulation", {})
            ok = bool(s.get("success"))
            geo = bool(score and score.get("grasp", {}).get("passed"))
            lifted += ok
            passed += geo
            if ok != geo:
                disagree.append((obj, t, ok, geo, s.get("outcome", "?"), s.get("lift_m"), s.get("slip_m")))
        rows.append((obj, n, lifted, passed))
    print("# Simulated grasp and lift (sq-eval simulate), solver %s\n" % solver)
    print("| object | trials | lifted | geometric checks passed |")
    print("|---|---|---|---|")
    total_n = total_l = total_p = 0
    for obj, n, l, p in rows:
        pct = lambda k: "%d (%.0f %%)" % (k, 100.0 * k / n) if n else "-"
        print("| %s | %d | %s | %s |" % (obj, n, pct(l), pct(p)))
        total_n, total_l, total_p = total_n + n, total_l + l, total_p + p
    if total_n:
        print("| all | %d | %d (%.0f %%) | %d (%.0f %%) |" % (total_n, total_l, 100.0 * total_l / total_n, total_p,
                                                         100.0 * total_p / total_n))
    print("\n## Where the simulation and the geometric checks disagree\n")
    print("| object | trial | lifted | checks passed | outcome | lift [m] | slip [m] |")
    print("|---|---|---|---|---|---|---|")
    fmt = lambda v: "%.4f" % v if isinstance(v, (int, float)) else "-"
    for obj, t, ok, geo, outcome, lift, slip in disagree:
        print("| %s | %s | %s | %s | %s | %s | %s |" % (obj, t, "yes" if ok else "no", "yes" if geo else "no", outcome,
                                                        fmt(lift), fmt(slip)))


if __name__ == "__main__":
    main()
