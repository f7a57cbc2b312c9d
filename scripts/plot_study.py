#!/usr/bin/python3
"""Plots of a `ferro study` directory (docs/benchmarks.md).

usage: plot_study.py STUDY_DIR

Reads STUDY_DIR/results.csv and each run's log.csv and writes STUDY_DIR/plots/:
  <scenario>-path.png      path against the reference, first seed of each controller
  <scenario>-error.png     error over time (droplet to its reference; for transport the ball
                           to the path), first seed of each controller
  <scenario>-currents.png  the five coil currents over time with the +-limit, one panel per controller
  <scenario>-solve.png     solve-time histogram of each controller over all seeds
  study-errors.png         rms error of every scenario and controller that has one (not the
                           manipulation tasks), mean and spread over seeds

For a sweep (STUDY_DIR/study.json names varied keys) it writes instead, per scenario and key:
  <scenario>-vs-<key>.png  each controller's success rate and main error (droplet rms for a
                           track, ball rms for a transport, objects done for a manipulation;
                           the axis rms beside it for a track) against the key's value, the other
                           keys and the seeds pooled: the degradation curves
"""

import csv
import json
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

COLOURS = {"nmpc": "tab:blue", "pid": "tab:orange"}
LABELS = {"nmpc": "NMPC", "pid": "PID"}


def number(text):
    try:
        return float(text)
    except (TypeError, ValueError):
        return math.nan


def read_results(study_dir):
    path = os.path.join(study_dir, "results.csv")
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def read_log(path):
    """The log's numeric columns as arrays (empty cells are NaN)."""
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    if not rows:
        return None
    columns = {}
    for key in rows[0]:
        if key in ("status", "stop"):
            columns[key] = [r[key] for r in rows]
        else:
            columns[key] = np.array([number(r[key]) for r in rows])
    return columns


def has_log(study_dir, row):
    return row["outcome"] in ("completed", "stopped") and os.path.isfile(
        os.path.join(study_dir, row["run_dir"], "log.csv"))


def colour(controller):
    return COLOURS.get(controller, None)


def label(controller):
    return LABELS.get(controller, controller)


def distance_to_polyline(points, line):
    """Distance of each point (N x 2) to the polyline through `line` (M x 2)."""
    a, b = line[:-1], line[1:]
    ab = b - a
    length2 = np.maximum((ab ** 2).sum(axis=1), 1e-18)
    best = np.full(len(points), np.inf)
    for start in range(0, len(a), 512):
        sa, sab, sl = a[start:start + 512], ab[start:start + 512], length2[start:start + 512]
        ap = points[:, None, :] - sa[None, :, :]
        t = np.clip((ap * sab[None, :, :]).sum(axis=2) / sl[None, :], 0.0, 1.0)
        nearest = sa[None, :, :] + t[:, :, None] * sab[None, :, :]
        best = np.minimum(best, np.sqrt(((points[:, None, :] - nearest) ** 2).sum(axis=2)).min(axis=1))
    return best


def error_series(log, transport):
    if transport:
        ball = np.column_stack([log["ball_x_mm"], log["ball_y_mm"]])
        reference = np.column_stack([log["ref_x_mm"], log["ref_y_mm"]])
        reference = reference[np.isfinite(reference).all(axis=1)]
        ok = np.isfinite(ball).all(axis=1)
        error = np.full(len(ball), np.nan)
        if len(reference) >= 2 and ok.any():
            error[ok] = distance_to_polyline(ball[ok], reference)
        return error
    return np.hypot(log["droplet_x_mm"] - log["ref_x_mm"], log["droplet_y_mm"] - log["ref_y_mm"])


def finish_axes(ax):
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)


def save(fig, out_path):
    fig.tight_layout()
    fig.savefig(out_path, dpi=110)
    plt.close(fig)


def plot_path(scenario, first, out_path, transport):
    fig, ax = plt.subplots(figsize=(5.5, 5))
    reference_drawn = False
    for controller, log in first.items():
        if not reference_drawn:
            ax.plot(log["ref_x_mm"], log["ref_y_mm"], "k--", lw=1, label="reference")
            reference_drawn = True
        if transport:
            ax.plot(log["ball_x_mm"], log["ball_y_mm"], color=colour(controller), lw=1.5,
                    label=f"ball ({label(controller)})")
            ax.plot(log["droplet_x_mm"], log["droplet_y_mm"], color=colour(controller), lw=0.6, alpha=0.5,
                    label=f"droplet ({label(controller)})")
        else:
            ax.plot(log["droplet_x_mm"], log["droplet_y_mm"], color=colour(controller), lw=1,
                    label=label(controller))
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("x [mm]")
    ax.set_ylabel("y [mm]")
    ax.set_title(f"{scenario}: path")
    finish_axes(ax)
    save(fig, out_path)


def plot_error(scenario, first, out_path, transport):
    fig, ax = plt.subplots(figsize=(7, 3.5))
    for controller, log in first.items():
        ax.plot(log["t_s"], error_series(log, transport), color=colour(controller), lw=0.8, label=label(controller))
    ax.set_xlabel("t [s]")
    ax.set_ylabel(("ball to path" if transport else "droplet to reference") + " [mm]")
    ax.set_title(f"{scenario}: error")
    ax.set_ylim(bottom=0)
    finish_axes(ax)
    save(fig, out_path)


def plot_currents(scenario, first, limits, out_path):
    fig, axes = plt.subplots(len(first), 1, figsize=(7, 2.6 * len(first)), sharex=True, squeeze=False)
    for ax, (controller, log) in zip(axes[:, 0], first.items()):
        for i in range(1, 6):
            ax.plot(log["t_s"], log[f"i{i}_a"], lw=0.7, label=f"coil {i}")
        limit = limits[controller]
        if math.isfinite(limit):
            for sign in (1, -1):
                ax.axhline(sign * limit, color="red", ls="--", lw=0.8)
            ax.set_ylim(-1.1 * limit, 1.1 * limit)
        ax.set_ylabel(f"{label(controller)} current [A]")
        ax.grid(True, alpha=0.3)
    axes[0, 0].set_title(f"{scenario}: coil currents (dashed: the limit)")
    axes[0, 0].legend(fontsize=7, ncol=5, loc="upper right")
    axes[-1, 0].set_xlabel("t [s]")
    save(fig, out_path)


def plot_solve(scenario, solve_ms, out_path):
    fig, ax = plt.subplots(figsize=(6, 3.5))
    everything = np.concatenate([v for v in solve_ms.values() if len(v)]) if solve_ms else np.array([])
    everything = everything[np.isfinite(everything) & (everything > 0)]
    if len(everything):
        bins = np.logspace(math.log10(everything.min()), math.log10(everything.max() * 1.01), 50)
        for controller, values in solve_ms.items():
            values = values[np.isfinite(values) & (values > 0)]
            ax.hist(values, bins=bins, alpha=0.6, color=colour(controller), label=f"{label(controller)} ({len(values)})")
        ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("solve time [ms]")
    ax.set_ylabel("cycles")
    ax.set_title(f"{scenario}: controller step time, all seeds")
    finish_axes(ax)
    save(fig, out_path)


def plot_summary(results, scenarios, controllers, out_path):
    """Draws the scenarios that have an rms error (tracking, transport); a manipulation task has
    none (the report's manipulation table has its numbers). Returns whether it drew any."""
    def has_error(scenario):
        rows = [r for r in results if r["scenario"] == scenario]
        return any(math.isfinite(number(r["ball_rms_mm"])) or math.isfinite(number(r["droplet_rms_mm"])) for r in rows)
    scenarios = [s for s in scenarios if has_error(s)]
    if not scenarios:
        return False
    fig, ax = plt.subplots(figsize=(max(6, 0.9 * len(scenarios) + 2), 4.5))
    width = 0.8 / max(1, len(controllers))
    for j, controller in enumerate(controllers):
        means, spreads = [], []
        for scenario in scenarios:
            rows = [r for r in results if r["scenario"] == scenario and r["controller"] == controller]
            key = "ball_rms_mm" if rows and rows[0]["task"] == "transport" else "droplet_rms_mm"
            values = np.array([number(r[key]) for r in rows])
            values = values[np.isfinite(values)]
            means.append(values.mean() if len(values) else math.nan)
            spreads.append(values.std(ddof=1) if len(values) > 1 else 0.0)
        x = np.arange(len(scenarios)) + (j - (len(controllers) - 1) / 2) * width
        ax.bar(x, means, width, yerr=spreads, capsize=2, color=colour(controller), label=label(controller))
    ax.set_xticks(np.arange(len(scenarios)))
    ax.set_xticklabels(scenarios, rotation=40, ha="right", fontsize=8)
    # Errors span 0.01 mm to centimetres: only a log scale shows both.
    ax.set_yscale("log")
    ax.set_ylabel("rms error [mm] (ball for transport)")
    ax.set_title("NMPC vs PID: rms error, mean and spread over seeds")
    ax.grid(True, axis="y", alpha=0.3)
    ax.legend()
    save(fig, out_path)
    return True


def succeeded(row):
    if row["outcome"] != "completed":
        return False
    return row["task"] == "track" or row["completed"] == "1"


MAIN_METRIC = {"track": ("droplet_rms_mm", "droplet rms error [mm]"),
               "transport": ("ball_rms_mm", "ball rms error [mm]")}


def plot_degradation(scenario, rows, key, values, controllers, out_path):
    """Success rate and main error against one varied key's value, per controller."""
    task = rows[0]["task"]
    metric, metric_label = MAIN_METRIC.get(task, ("objects_done", "objects done"))
    panels = 3 if task == "track" else 2
    fig, axes = plt.subplots(1, panels, figsize=(4.2 * panels, 3.6))
    numeric = all(not math.isnan(number(v)) for v in values)
    x = [number(v) for v in values] if numeric else list(range(len(values)))
    for controller in controllers:
        rate, mean, spread, axis = [], [], [], []
        for v in values:
            cell = [r for r in rows if r["controller"] == controller and r[key] == v]
            rate.append(sum(succeeded(r) for r in cell) / len(cell) if cell else math.nan)
            m = np.array([number(r[metric]) for r in cell])
            m = m[~np.isnan(m)]
            mean.append(m.mean() if len(m) else math.nan)
            spread.append(m.std(ddof=1) if len(m) > 1 else 0.0)
            a = np.array([number(r["angle_rms_deg"]) for r in cell])
            a = a[~np.isnan(a)]
            axis.append(a.mean() if len(a) else math.nan)
        style = dict(color=colour(controller), label=label(controller), marker="o")
        axes[0].plot(x, rate, **style)
        axes[1].errorbar(x, mean, yerr=spread, capsize=3, **style)
        if task == "track":
            axes[2].plot(x, axis, **style)
    axes[0].set_ylabel("success rate")
    axes[0].set_ylim(-0.05, 1.05)
    axes[1].set_ylabel(metric_label + " (mean, sd)")
    if task == "track":
        axes[2].set_ylabel("axis rms error [deg]")
    for ax in axes:
        ax.set_xlabel(key)
        if not numeric:
            ax.set_xticks(x)
            ax.set_xticklabels(values, rotation=30, ha="right", fontsize=8)
        ax.grid(True, alpha=0.3)
    axes[0].legend()
    fig.suptitle(f"{scenario}: against {key}", fontsize=10)
    save(fig, out_path)


def read_vary(study_dir):
    path = os.path.join(study_dir, "study.json")
    if not os.path.isfile(path):
        return []
    with open(path) as f:
        return json.load(f).get("vary", [])


def main(argv):
    if len(argv) != 2:
        print(__doc__, file=sys.stderr)
        return 2
    study_dir = argv[1]
    try:
        results = read_results(study_dir)
    except OSError as e:
        print(f"plot_study.py: {e}", file=sys.stderr)
        return 2
    plots = os.path.join(study_dir, "plots")
    os.makedirs(plots, exist_ok=True)
    scenarios = list(dict.fromkeys(r["scenario"] for r in results))
    controllers = list(dict.fromkeys(r["controller"] for r in results))
    written = 0
    vary = read_vary(study_dir)
    if vary:
        for scenario in scenarios:
            rows = [r for r in results if r["scenario"] == scenario]
            for k in vary:
                name = k["key"].replace(".", "_")
                plot_degradation(scenario, rows, k["key"], k["values"], controllers,
                                 os.path.join(plots, f"{scenario}-vs-{name}.png"))
                written += 1
        print(f"plot_study.py: wrote {written} plots to {plots}")
        return 0
    for scenario in scenarios:
        rows = [r for r in results if r["scenario"] == scenario]
        transport = rows[0]["task"] == "transport"
        first, limits, solve_ms = {}, {}, {}
        for controller in controllers:
            runs = sorted((r for r in rows if r["controller"] == controller and has_log(study_dir, r)),
                          key=lambda r: int(r["seed"]))
            if not runs:
                continue
            logs = [read_log(os.path.join(study_dir, r["run_dir"], "log.csv")) for r in runs]
            logs = [log for log in logs if log is not None]
            if not logs:
                continue
            first[controller] = logs[0]
            limits[controller] = number(runs[0]["current_limit_a"])
            solve_ms[controller] = np.concatenate([log["solve_ms"] for log in logs])
        if not first:
            continue
        base = os.path.join(plots, scenario)
        plot_path(scenario, first, base + "-path.png", transport)
        plot_error(scenario, first, base + "-error.png", transport)
        plot_currents(scenario, first, limits, base + "-currents.png")
        plot_solve(scenario, solve_ms, base + "-solve.png")
        written += 4
    if scenarios and plot_summary(results, scenarios, controllers, os.path.join(plots, "study-errors.png")):
        written += 1
    print(f"plot_study.py: wrote {written} plots to {plots}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
