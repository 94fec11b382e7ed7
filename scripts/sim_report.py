#!/usr/bin/env python3
"""The physics judge's input for `sq-eval aggregate` (`make -C scripts sim`): each scene's score file
with its simulation block, one JSON line per scene, as `sq-eval batch --simulate` writes them.

    scripts/sim_report.py OUT SOLVER OBJECT... > OUT/sim.jsonl

Reads OUT/scenes/OBJECT/TRIAL/{score,sim}-SOLVER.json; a scene without both is left out."""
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
    for obj in objects:
        folder = os.path.join(out, "scenes", obj)
        for t in sorted(os.listdir(folder)) if os.path.isdir(folder) else []:
            score = load(os.path.join(folder, t, "score-%s.json" % solver))
            sim = load(os.path.join(folder, t, "sim-%s.json" % solver))
            if score is None or sim is None:
                continue
            score["simulation"] = sim.get("simulation", {})
            print(json.dumps(score, sort_keys=True))


if __name__ == "__main__":
    main()
