#!/usr/bin/env python3
"""Per-process cost of the tools, run as users run them: one process per call, repeated.

    scripts/startup_bench.py BUILD_DIR [--runs N] [--json OUT.json]

For each tool, `TOOL --version` N times: the median wall time and the median CPU time (user +
system of the child, which the machine's other load barely changes; wall time does). Then whole
calls on small inputs the script makes with the tools themselves (a 1,000-point sq-eval scene):
`sq-fit` and `sq-grasp` (both hands), each beside the `time_ms` it reports, so that the
difference is what the process costs beyond its work. Prints a table; --json writes the figures
for scripts/results.sh. Needs only the built tools and python3; builds nothing.
"""

import argparse
import json
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time

# What users start: each tool, and sq-eval's render, which runs its sibling sq-eval-report.
VERSION_CALLS = [("sq-fit", []), ("sq-grasp", []), ("sq-eval", []), ("sq-filter", []), ("stereo-cloud", []),
                 ("sq-eval", ["render"])]


def tool_path(build, name):
    for p in (os.path.join(build, "tools", name), os.path.join(build, "tools", name, name)):
        if os.path.isfile(p) and os.access(p, os.X_OK):
            return p
    raise SystemExit(f"startup_bench: {name} is not built under {build}/tools")


def timed(cmd):
    """Wall and CPU (user + sys) seconds of one child process; raises when it fails."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    done = subprocess.run(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if done.returncode != 0:
        raise SystemExit(f"startup_bench: {' '.join(cmd)} exited {done.returncode}: "
                         f"{done.stderr.decode(errors='replace').strip()}")
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return wall, cpu


def medians(cmd, runs, reported=None):
    """Median wall and CPU in ms over runs calls (one warm-up call first, not counted); with
    reported(), also the median of what the tool says its own work took."""
    timed(cmd)
    walls, cpus, works = [], [], []
    for _ in range(runs):
        wall, cpu = timed(cmd)
        walls.append(wall * 1e3)
        cpus.append(cpu * 1e3)
        if reported:
            works.append(reported())
    out = {"command": " ".join(cmd), "runs": runs, "wall_ms": statistics.median(walls),
           "cpu_ms": statistics.median(cpus)}
    if reported:
        out["reported_ms"] = statistics.median(works)
        out["overhead_ms"] = out["wall_ms"] - out["reported_ms"]
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("build")
    ap.add_argument("--runs", type=int, default=21)
    ap.add_argument("--json")
    args = ap.parse_args()
    if args.runs < 1:
        raise SystemExit("startup_bench: --runs must be at least 1")
    build = os.path.abspath(args.build)
    robot = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "robot", "icub.yaml")
    result = {"load_before": os.getloadavg(), "version": {}, "calls": {}}
    for name, sub in VERSION_CALLS:
        result["version"][" ".join([name] + sub)] = medians([tool_path(build, name)] + sub + ["--version"], args.runs)

    with tempfile.TemporaryDirectory() as tmp:
        cloud, truth, fit, grasp = (os.path.join(tmp, f) for f in ("cloud.pcd", "truth.json", "fit.json", "grasp.json"))
        subprocess.run([tool_path(build, "sq-eval"), "scene", "-q", "--object", "bottle", "--seed", "3",
                        "--max-points", "1000", "-o", cloud, "--truth", truth], check=True)

        def fit_ms():
            with open(fit) as f:
                return json.load(f)["fit"]["time_ms"]

        def grasp_ms():
            with open(grasp) as f:
                return sum(g["time_ms"] for g in json.load(f)["grasps"])

        result["calls"]["sq-fit"] = medians([tool_path(build, "sq-fit"), "-q", cloud, "-o", fit], args.runs, fit_ms)
        result["calls"]["sq-grasp"] = medians(
            [tool_path(build, "sq-grasp"), "-q", fit, "--robot", robot, "--hand", "both", "-o", grasp], args.runs,
            grasp_ms)
        result["calls"]["sq-eval score"] = medians(
            [tool_path(build, "sq-eval"), "score", "-q", "--truth", truth, "--fit", fit, "-o",
             os.path.join(tmp, "score.json")], args.runs)
    result["load_after"] = os.getloadavg()

    print(f"{'call':<40} {'wall ms':>8} {'cpu ms':>8} {'work ms':>8} {'beyond':>8}")
    for name, m in result["version"].items():
        print(f"{name + ' --version':<40} {m['wall_ms']:8.1f} {m['cpu_ms']:8.1f}")
    for name, m in result["calls"].items():
        work = f"{m['reported_ms']:8.1f} {m['overhead_ms']:8.1f}" if "reported_ms" in m else ""
        print(f"{name:<40} {m['wall_ms']:8.1f} {m['cpu_ms']:8.1f} {work}")
    print("load average before / after: %.2f / %.2f" % (result["load_before"][0], result["load_after"][0]))
    if args.json:
        with open(args.json, "w") as f:
            json.dump(result, f, indent=1)


if __name__ == "__main__":
    sys.exit(main())
