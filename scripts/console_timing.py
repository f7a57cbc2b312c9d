#!/usr/bin/env python3
"""The rig loop's timing with 0, 1 and 3 browsers on the console (docs/console.md).

`ferro rig` on the DSP emulator, its camera a video the simulated rig recorded, the NMPC in
the loop on the wall clock, the console served; each of N headless chromium pages shows the
live image, the plots and the event stream for the whole run. Prints, per N, the cycle time's
p50/p99/max, the deadline misses, the frames too old, the link's late and missing replies, the
loop's scheduling (summary.json's provenance.loop_scheduling) and the load average before and
after the run.

The emulator stands in for the DSP, a processor of its own on the real rig: it runs under
SCHED_FIFO (`chrt`, --emulator-priority) so that the browsers starve it no more than they could
starve the DSP; 0 runs it at normal priority.

The browsers start at --browser-nice (0 by default): the serial link's bytes pass through the
kernel's tty work, which runs under the normal policy and competes with them (docs/console.md).

usage: console_timing.py FERRO SCENARIO WORK_DIR [--duration-s S] [--browsers 0,1,3]
                         [--emulator-priority P] [--browser-nice N] [--rig-arg ARG ...]
                         [--emulator-arg ARG ...]
"""

import argparse
import json
import os
import re
import shutil
import socket
import subprocess
import tempfile
import time
import urllib.request


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def shortened(scenario, duration_s, path):
    with open(scenario) as f:
        text = f.read()
    text, n = re.subn(r"^duration_s:.*$", f"duration_s: {duration_s}", text, flags=re.M)
    if n != 1:
        raise SystemExit(f"{scenario}: no duration_s line to shorten")
    with open(path, "w") as f:
        f.write(text)
    return path


def wait_until_up(url, timeout_s, rig):
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        if rig.poll() is not None:
            raise SystemExit(f"ferro rig ended before its console answered:\n{rig.stdout.read()}")
        try:
            urllib.request.urlopen(url, timeout=1).read()
            return
        except OSError:
            time.sleep(0.1)
    raise SystemExit(f"{url} did not answer")


def run(ferro, scenario, video, work, browsers, rig_args, emulator_args, emulator_priority, browser_nice):
    out = os.path.join(work, f"rig-{browsers}")
    shutil.rmtree(out, ignore_errors=True)
    chrt = ["chrt", "--fifo", str(emulator_priority)] if emulator_priority > 0 else []
    emulator = subprocess.Popen(chrt + [ferro, "dsp-emulator"] + emulator_args, stdout=subprocess.PIPE, text=True)
    port_path = emulator.stdout.readline().strip()
    port = free_port()
    rig = subprocess.Popen([ferro, "rig", scenario, "--camera", video, "--port", port_path, "--controller", "nmpc",
                            "--console", f"127.0.0.1:{port}", "--out", out, "--yes"] + rig_args,
                           stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    pages = []
    try:
        wait_until_up(f"http://127.0.0.1:{port}/api/state", 30, rig)
        for i in range(browsers):
            profile = tempfile.mkdtemp(prefix="ferro-timing-")
            pages.append((subprocess.Popen(
                ["nice", "-n", str(browser_nice), "chromium", "--headless=new", "--no-sandbox", "--disable-gpu", "--no-first-run", "--disable-dev-shm-usage",
                 f"--user-data-dir={profile}", "--window-size=1400,1000", f"http://127.0.0.1:{port}/"],
                stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL), profile))
        output = rig.communicate(timeout=600)[0]
    finally:
        for browser, profile in pages:
            browser.kill()
            browser.wait()
            shutil.rmtree(profile, ignore_errors=True)
        emulator.terminate()
        emulator.wait()
    with open(os.path.join(out, "summary.json")) as f:
        summary = json.load(f)
    return summary, output


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("ferro")
    parser.add_argument("scenario")
    parser.add_argument("work")
    parser.add_argument("--duration-s", type=float, default=30.0)
    parser.add_argument("--browsers", default="0,1,3")
    parser.add_argument("--rig-arg", action="append", default=[], help="passed on to ferro rig")
    parser.add_argument("--emulator-arg", action="append", default=[], help="passed on to ferro dsp-emulator")
    parser.add_argument("--emulator-priority", type=int, default=49, help="SCHED_FIFO priority of the emulator")
    parser.add_argument("--browser-nice", type=int, default=0, help="nice value the browsers start at")
    a = parser.parse_args()
    os.makedirs(a.work, exist_ok=True)
    scenario = shortened(a.scenario, a.duration_s, os.path.join(a.work, "scenario.yaml"))
    video = os.path.join(a.work, "camera.mkv")
    subprocess.run([a.ferro, "sim", scenario, "--controller", "pid", "--video", video, "--out",
                    os.path.join(a.work, "recording")], check=True, stdout=subprocess.DEVNULL)
    print(f"{'browsers':>8} {'cycles':>7} {'cycle p50':>9} {'p99':>6} {'max':>6} {'solve p99':>9} "
          f"{'missed':>6} {'too old':>7} {'late/missing replies':>20} {'stop':>12}  scheduling, load before → after")
    for n in [int(x) for x in a.browsers.split(",")]:
        load_before = os.getloadavg()[0]
        s, output = run(a.ferro, scenario, video, a.work, n, a.rig_arg, a.emulator_arg, a.emulator_priority,
                                a.browser_nice)
        load_after = os.getloadavg()[0]
        c, link = s["cycle_ms"], s["link"]
        replies = f"{link['late_replies']}/{link['missing_replies']}"
        scheduling = s["provenance"].get("loop_scheduling", "?")
        print(f"{n:>8} {s['cycles']:>7} {c['p50']:>9.2f} {c['p99']:>6.2f} {c['max']:>6.2f} "
              f"{s['solve_ms']['p99']:>9.2f} {s['deadline_misses']:>6} {s['late_frames']:>7} {replies:>20} "
              f"{s['stop']:>12}  {scheduling}, {load_before:.2f} → {load_after:.2f}", flush=True)


if __name__ == "__main__":
    main()
