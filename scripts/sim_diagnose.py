#!/usr/bin/env python3
"""Why each simulated grasp of `make -C scripts sim` failed: one Markdown row per failed trial with
the trial's outcome, lift, slip and contacts, where the true centroid sits in the palm frame, the
true object's extent (its canonical box) along the hand's closing axis (x: fingers against thumb)
and along the palm normal, the open fingertips' height above the table, and a cause by these rules:

- start_penetrates_*: the start pose already penetrates (the open digits at the pregrasp lie over an
  object longer than the hand along x, or the palm is beyond the true centroid: a fit error);
- the object longer than 0.12 m along x (the true surface's width along the closing axis from the
  score's width check when it measured along it, else the box's extent): the digits close on its
  faces, not around it, and push it; then, from sq-grasp's closing_width_m and closing_span_m,
  whether the model was too (no feasible, reachable start within the span) or fitted it while the
  true shape did not (a fit error);
- the palm beyond the true centroid along the normal: the fit put the surface too deep;
- the digits' closing sweep met the table before 15 % of it (the grasp's closing_table_fraction);
- no hand contact with the object once the digits closed: they touch nothing (with the fit's IoU);
- else the digits closed on the object and it did not hold: with --eval and --robot the same trial
  is simulated again at half the object's mass; when that lifts, the grip's friction under the
  digits' efforts does not carry the object's weight; else the same grasp is simulated on the
  fitted model in place of the true object (same mass): when that lifts, the grasp holds the model
  but not the true shape, a fit error; the fit's IoU is given beside.

    scripts/sim_diagnose.py [--eval SQ_EVAL --robot ROBOT.yaml] OUT SOLVER OBJECT... > failures.md"""
import json
import os
import subprocess
import sys
import tempfile

from sim_report import load  # the same tolerant JSON reader (None when unreadable)

HAND_SPAN_M = 0.12  # palm (0.074 m) and the curled digits' reach: what the hand closes around along x
TIP_M = 0.1         # open fingertip along x from the palm (robot/icub.yaml table_points)
TABLE_FRACTION = 0.15  # sq-grasp --closing-table-fraction's default


def col(r, j):
    return [r[i][j] for i in range(3)]


def dot(a, b):
    return sum(x * y for x, y in zip(a, b))


def lifts(tool, robot, truth_path, grasp_path, mass_kg):
    """Whether sq-eval simulate lifts the object of `truth_path` of mass `mass_kg` with the grasp."""
    with tempfile.TemporaryDirectory() as tmp:
        path = os.path.join(tmp, "sim.json")
        run = subprocess.run([tool, "simulate", "-q", "--truth", truth_path, "--grasp", grasp_path, "--robot", robot,
                              "--mass", "%.6g" % mass_kg, "-o", path], capture_output=True)
        doc = load(path) if run.returncode == 0 else None
    return bool(doc and doc.get("simulation", {}).get("success"))


def lifts_model(tool, robot, folder, solver, truth, mass_kg):
    """Whether the grasp lifts the fitted superquadric put in place of the true object (same table)."""
    model = ((load(os.path.join(folder, "fit-%s.json" % solver)) or {}).get("superquadric"))
    if not model:
        return False
    keys = ("center", "epsilon", "quaternion_xyzw", "size", "rotation", "rpy")
    doc = dict(truth)
    doc["truth"] = {"kind": "superquadric", "name": truth["truth"].get("name", "model"),
                    "superquadric": {k: model[k] for k in keys if k in model}, "centroid": model["center"],
                    "box": {"center": model["center"], "rotation": model["rotation"], "size": model["size"]}}
    with tempfile.TemporaryDirectory() as tmp:
        path = os.path.join(tmp, "model_truth.json")
        with open(path, "w") as f:
            json.dump(doc, f)
        return lifts(tool, robot, path, os.path.join(folder, "grasp-%s.json" % solver), mass_kg)


def main():
    args = sys.argv[1:]
    tool = robot = None
    while len(args) >= 2 and args[0] in ("--eval", "--robot"):
        if args[0] == "--eval":
            tool = args[1]
        else:
            robot = args[1]
        args = args[2:]
    if len(args) < 3:
        sys.exit(__doc__)
    out, solver, objects = args[0], args[1], args[2:]
    print("| scene | hand | outcome | lift mm | slip mm | contacts closed | centroid in palm frame mm (x, y, normal) "
          "| extent along x / normal mm | fingertip above table mm | cause |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for obj in objects:
        folder = os.path.join(out, "scenes", obj)
        for t in sorted(os.listdir(folder)) if os.path.isdir(folder) else []:
            sim = (load(os.path.join(folder, t, "sim-%s.json" % solver)) or {}).get("simulation")
            grasp = load(os.path.join(folder, t, "grasp-%s.json" % solver))
            truth = load(os.path.join(folder, t, "truth.json"))
            score_doc = load(os.path.join(folder, t, "score-%s.json" % solver)) or {}
            score = score_doc.get("grasp") or {}
            fit_score = score_doc.get("fit") or {}
            if not sim or sim.get("success") or not grasp or not truth:
                continue
            scene = "%s/%s" % (obj, t)
            if grasp.get("best", -1) < 0:
                print("| %s | - | %s | | | | | | | no candidate |" % (scene, sim.get("outcome")))
                continue
            g = grasp["grasps"][grasp["best"]]
            r, p = g["rotation"], g["position"]
            sign = 1 if g.get("hand") == "right" else -1
            x, y, n = col(r, 0), [sign * v for v in col(r, 1)], [sign * v for v in col(r, 2)]
            c = truth["truth"]["centroid"]
            d = [c[i] - p[i] for i in range(3)]
            local = [dot(x, d), dot(y, d), dot(n, d)]
            box = truth["truth"]["box"]
            axes = [col(box["rotation"], j) for j in range(3)]
            extent = lambda u: 2 * sum(abs(dot(u, a)) * s for a, s in zip(axes, box["size"]))
            plane = truth["table"]["plane"]
            tip = dot(plane[:3], [p[i] + TIP_M * x[i] for i in range(3)]) + plane[3]
            ex, en = extent(x), extent(n)
            # The true surface's width along the closing axis: the score's, when it measured there.
            across = ex
            if g.get("closing_axis") and 0 <= (score.get("best") if score.get("best") is not None else -1) < len(score.get("candidates", [])):
                across = score["candidates"][score["best"]].get("width_m", ex)
            outcome = sim.get("outcome", "?")
            if outcome.startswith("start_penetrates"):
                cause = ("start pose penetrates: the palm is beyond the true centroid (fit error)" if local[2] < 0 else
                         "start pose penetrates: the open digits at the pregrasp lie over the object, %.0f mm along x"
                         % (1e3 * ex))
            elif across > HAND_SPAN_M:
                cause = "longer than the hand along its closing axis x (%.0f mm): the digits push it" % (1e3 * across)
                width, span = g.get("closing_width_m"), g.get("closing_span_m")
                if width is not None and span:
                    cause += ("; the model too (%.0f mm): no feasible, reachable start within the span" % (1e3 * width)
                              if width > span else "; the model is %.0f mm there (fit error)" % (1e3 * width))
            elif local[2] < 0:
                cause = "palm beyond the true centroid (fit error)"
            elif g.get("closing_table_fraction", 1.0) < TABLE_FRACTION:
                cause = ("the digits' closing sweep meets the table at %.0f %% of it (sq-grasp's closing_table_fraction; "
                         "on the chain's YcbBanana the table held such digits open)" % (100 * g["closing_table_fraction"]))
            elif sim.get("contacts_closed") == 0:
                cause = "the closed digits touch nothing (fit IoU %s)" % (
                    "%.2f" % fit_score["iou"] if fit_score.get("iou") is not None else "-")
            else:
                iou = " (fit IoU %.2f)" % fit_score["iou"] if fit_score.get("iou") is not None else ""
                cause = "closed on the object, did not hold" + iou
                mass, trial = sim.get("object_mass_kg"), os.path.join(folder, t)
                if tool and robot and mass:
                    if lifts(tool, robot, os.path.join(trial, "truth.json"),
                             os.path.join(trial, "grasp-%s.json" % solver), 0.5 * mass):
                        cause = ("closed on the object; lifts at half its mass (%.2f of %.2f kg): the grip's friction "
                                 "under the digits' efforts does not carry its weight%s" % (0.5 * mass, mass, iou))
                    elif lifts_model(tool, robot, trial, solver, truth, mass):
                        cause = ("closed on the object, did not hold; the same grasp lifts the fitted model in its "
                                 "place: it holds the model but not the true shape, a fit error" + iou)
            print("| %s | %s | %s | %.0f | %.0f | %s | %.0f, %.0f, %.0f | %.0f / %.0f | %.0f | %s |" % (
                scene, g.get("hand"), outcome, 1e3 * sim.get("lift_m", 0), 1e3 * sim.get("slip_m", 0),
                sim.get("contacts_closed", "-"), 1e3 * local[0], 1e3 * local[1], 1e3 * local[2], 1e3 * ex, 1e3 * en,
                1e3 * tip, cause))


if __name__ == "__main__":
    main()
