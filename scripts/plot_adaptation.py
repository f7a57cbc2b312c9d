#!/usr/bin/python3
"""Online adaptation's convergence (docs/estimation.md, "Adaptation"): for each run folder given,
the mobility and drag gains the estimator handed the controllers (log.csv mobility_gain,
drag_gain) and the droplet's position error, as a 2 s moving rms, against time.

    scripts/plot_adaptation.py --out docs/benchmarks/adaptation-convergence.png \
        'matched=runs/.../nmpc-seed1' 'k x1.4, k_d x0.6 (mobility x2.33)=runs/.../nmpc-seed1' ...

Each argument is LABEL=RUN_DIR (or a RUN_DIR, labelled by its path)."""

import argparse
import csv
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

WINDOW_S = 2.0


def read_run(folder):
    path = os.path.join(folder, "log.csv")
    try:
        with open(path, newline="") as f:
            rows = list(csv.DictReader(f))
    except OSError as e:
        sys.exit(f"{path}: {e.strerror}")
    for column in ("t_s", "mobility_gain", "drag_gain", "droplet_x_mm", "ref_x_mm"):
        if rows and column not in rows[0]:
            sys.exit(f"{path}: no column '{column}' (a log.csv written before online adaptation?)")
    t, mobility, drag, error = [], [], [], []
    for r in rows:
        if not r["droplet_x_mm"]:
            continue
        t.append(float(r["t_s"]))
        mobility.append(float(r["mobility_gain"]))
        drag.append(float(r["drag_gain"]))
        error.append(math.hypot(float(r["droplet_x_mm"]) - float(r["ref_x_mm"]),
                                float(r["droplet_y_mm"]) - float(r["ref_y_mm"])))
    if not t:
        sys.exit(f"{path}: no rows with the droplet")
    return t, mobility, drag, error


def moving_rms(t, values):
    out, total, start = [], 0.0, 0
    for i, v in enumerate(values):
        total += v * v
        while t[i] - t[start] > WINDOW_S:
            total -= values[start] ** 2
            start += 1
        out.append(math.sqrt(max(total, 0.0) / (i - start + 1)))
    return out


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("runs", nargs="+", help="LABEL=RUN_DIR or RUN_DIR")
    parser.add_argument("--out", required=True, help="the PNG to write")
    args = parser.parse_args()
    fig, (gains, errors) = plt.subplots(2, 1, figsize=(9, 7), sharex=True)
    for i, spec in enumerate(args.runs):
        label, _, folder = spec.rpartition("=") if "=" in spec else (spec, "", spec)
        t, mobility, drag, error = read_run(folder)
        colour = f"C{i}"
        gains.plot(t, mobility, color=colour, label=f"{label}: mobility")
        gains.plot(t, drag, color=colour, linestyle="--", label=f"{label}: drag")
        errors.plot(t, moving_rms(t, error), color=colour, label=label)
    gains.set_yscale("log")
    gains.set_ylabel("gain handed to the NMPC")
    gains.legend(fontsize=7, ncol=2)
    gains.grid(True, which="both", alpha=0.3)
    errors.set_ylabel(f"position error, {WINDOW_S:g} s moving rms [mm]")
    errors.set_xlabel("t [s]")
    errors.set_yscale("log")
    errors.legend(fontsize=7)
    errors.grid(True, which="both", alpha=0.3)
    fig.tight_layout()
    fig.savefig(args.out, dpi=110)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
