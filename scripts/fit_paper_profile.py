#!/usr/bin/env python3
"""Measures the paper's PID on a plant profile against the paper's own figures (docs/plant.md,
"Fitted to the paper").

For each set of plant knobs it runs `ferro sim --controller pid` on the paper's three 0.2 rad/s
circles and its two ball transports over several seeds, and prints what the paper reports on its
rig: the per-axis max error of the droplet (summary.json droplet_error_mm.axis_max), the largest
coil current (max and the 95th percentile of each cycle's largest), the mean total power, and the
ball's largest distance to its path; each is the mean over the seeds, with their range (the
largest current is the largest over the seeds; the 95th percentiles of each cycle's largest
current and of each cycle's total power are means over the seeds). The knobs are scenario `plant` keys
(docs/plant.md), given as KEY=VALUE, and rig_drag_n_s_per_m, the droplet drag k_d of the rig
that plant and controllers share; several values KEY=V1,V2 make a grid.

    scripts/fit_paper_profile.py --profile paper                       # the profile as it is
    scripts/fit_paper_profile.py --profile paper pinning_static_force_n=2e-6,3e-6 rig_drag_n_s_per_m=4e-4,6e-4

The paper's bands (IV.B, IV.D, V): per-axis max 0.45-0.75 mm without deformation, 0.7-1.1 mm
with it; max |I| <= 1.6 A and 20-40 W on those circles; ball within 0.4-0.8 mm (line) and
0.7-1.2 mm (circle).
"""

import argparse
import csv
import itertools
import json
import os
import pathlib
import subprocess
import sys
import tempfile
from concurrent.futures import ThreadPoolExecutor

ROOT = pathlib.Path(__file__).resolve().parent.parent
CIRCLES = ["paper-circle-w02-none", "paper-circle-w02-radial", "paper-circle-w02-tangential"]
TRANSPORTS = ["paper-transport-line", "paper-transport-circle"]
BANDS = {
    "paper-circle-w02-none": (0.45, 0.75),
    "paper-circle-w02-radial": (0.7, 1.1),
    "paper-circle-w02-tangential": (0.7, 1.1),
    "paper-transport-line": (0.4, 0.8),
    "paper-transport-circle": (0.7, 1.2),
}


def rig_with_drag(drag, directory):
    """The paper rig with another droplet drag: plant and controllers then share it (the paper
    profile's identified drag applies to the built-in rig only)."""
    lines = (ROOT / "config" / "rig-paper.yaml").read_text().splitlines()
    section = ""
    for i, line in enumerate(lines):
        if line and not line.startswith(" "):
            section = line.split(":")[0]
        if section == "droplet" and line.strip().startswith("drag_n_s_per_m:"):
            lines[i] = "  drag_n_s_per_m: %s" % drag
    path = pathlib.Path(directory) / "rig.yaml"
    path.write_text("\n".join(lines) + "\n")
    return path


def scenario_with(name, knobs, directory):
    """The shipped scenario with the knobs added to (or replacing those in) its plant section;
    the pseudo-knob rig_drag_n_s_per_m puts the rig's k_d in a copy of the paper rig."""
    knobs = dict(knobs)
    rig_drag = knobs.pop("rig_drag_n_s_per_m", None)
    text = (ROOT / "scenarios" / (name + ".yaml")).read_text()
    lines = text.splitlines()
    for i, line in enumerate(lines):
        if rig_drag is not None and line.startswith("rig:"):
            lines[i] = "rig: " + str(rig_with_drag(rig_drag, directory))
        if line.startswith("plant:"):
            inner = line[len("plant:"):].strip()
            assert inner.startswith("{") and inner.endswith("}"), name + ": expected a flow-style plant section"
            entries = [e.strip() for e in inner[1:-1].split(",") if e.strip()]
            kept = [e for e in entries if e.split(":")[0].strip() not in knobs]
            lines[i] = "plant: {" + ", ".join(kept + ["%s: %s" % kv for kv in knobs.items()]) + "}"
    path = pathlib.Path(directory) / (name + ".yaml")
    path.write_text("\n".join(lines) + "\n")
    return path


def run(ferro, scenario, seed, out, profile, camera):
    command = [ferro, "sim", str(scenario), "--controller", "pid", "--seed", str(seed), "--out", str(out)]
    if profile:
        command += ["--profile", profile]
    if not camera:
        command.append("--no-camera")
    done = subprocess.run(command, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    summary_file = pathlib.Path(out) / "summary.json"
    if not summary_file.exists():
        raise RuntimeError(" ".join(command) + " failed: " + done.stdout[-400:])
    summary = json.loads(summary_file.read_text())
    # Each cycle's largest coil current: how often the paper's "within 1.5 A" holds.
    # Each cycle's total power: the paper's "around 30 W" at those currents.
    peaks = []
    powers = []
    with open(pathlib.Path(out) / "log.csv") as log:
        for row in csv.DictReader(log):
            peaks.append(max(abs(float(row["i%d_a" % k])) for k in range(1, 6)))
            powers.append(float(row["power_w"]))
    peaks.sort()
    powers.sort()
    return {
        "axis_max_mm": summary["droplet_error_mm"]["axis_max"],
        "rms_mm": summary["droplet_error_mm"]["rms"],
        "max_current_a": summary["max_abs_current_a"],
        "p95_current_a": peaks[int(0.95 * (len(peaks) - 1))],
        "power_w": summary["mean_power_w"],
        "p95_power_w": powers[int(0.95 * (len(powers) - 1))],
        "ball_max_mm": summary["ball_error_mm"]["max"],
        "ball_rms_mm": summary["ball_error_mm"]["rms"],
        "completed": summary["completed"],
        "stop": summary["stop"],
    }


def mean(values):
    values = [v for v in values if v is not None]
    return sum(values) / len(values) if values else float("nan")


def measure(ferro, knobs, seeds, profile, camera, jobs, scenarios):
    with tempfile.TemporaryDirectory() as directory:
        tasks = []
        for name in scenarios:
            scenario = scenario_with(name, knobs, directory)
            for seed in range(1, seeds + 1):
                tasks.append((name, scenario, seed, pathlib.Path(directory) / ("%s-%d" % (name, seed))))
        with ThreadPoolExecutor(max_workers=jobs) as pool:
            results = list(pool.map(lambda t: (t[0], run(ferro, t[1], t[2], t[3], profile, camera)), tasks))
    table = {}
    for name, result in results:
        table.setdefault(name, []).append(result)
    return table


def report(knobs, table):
    print("knobs: " + (", ".join("%s=%s" % kv for kv in knobs.items()) or "(the profile's)"))
    print("  %-28s %9s %9s %9s %8s %8s %8s %8s  %s" % ("scenario", "measure", "mean", "min-max", "max|I|A", "p95|I|A",
                                                           "power W", "p95 P W", "band"))
    for name, runs in table.items():
        transport = "transport" in name
        key = "ball_max_mm" if transport else "axis_max_mm"
        values = [r[key] for r in runs if r[key] is not None]
        lo, hi = BANDS[name]
        measured = mean(values)
        inside = "in" if lo <= measured <= hi else "OUT"
        spread = "%.2f-%.2f" % (min(values), max(values)) if values else "n/a"
        done = "" if not transport else " delivered %d/%d" % (sum(1 for r in runs if r["completed"]), len(runs))
        print("  %-28s %9s %9.3f %9s %8.2f %8.2f %8.1f %8.1f  %.2f-%.2f %s%s" % (
            name, "ball max" if transport else "axis max", measured, spread, max(r["max_current_a"] for r in runs),
            mean([r["p95_current_a"] for r in runs]), mean([r["power_w"] for r in runs]),
            mean([r["p95_power_w"] for r in runs]), lo, hi, inside, done))
    sys.stdout.flush()


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("knobs", nargs="*", help="plant keys KEY=VALUE or KEY=V1,V2,... (a grid)")
    parser.add_argument("--ferro", default=str(ROOT / "build" / "app" / "ferro"))
    parser.add_argument("--profile", default="paper", help="the profile the knobs change (ferro sim --profile)")
    parser.add_argument("--seeds", type=int, default=5)
    parser.add_argument("--jobs", type=int, default=os.cpu_count() or 1)
    parser.add_argument("--no-camera", action="store_true", help="observe the plant's state (faster, coarse search)")
    parser.add_argument("--only", default="", help="comma-separated scenarios (default: all five)")
    args = parser.parse_args()
    grid = []
    for item in args.knobs:
        key, _, values = item.partition("=")
        if not values:
            parser.error("expected KEY=VALUE, got " + item)
        grid.append([(key, v) for v in values.split(",")])
    scenarios = args.only.split(",") if args.only else CIRCLES + TRANSPORTS
    for combination in itertools.product(*grid) if grid else [()]:
        knobs = dict(combination)
        report(knobs, measure(args.ferro, knobs, args.seeds, args.profile, not args.no_camera, args.jobs, scenarios))


if __name__ == "__main__":
    main()
