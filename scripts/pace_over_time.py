#!/usr/bin/python3
"""Race pace against training: a seed sweep's lap checks (every --check-every episodes the
aggregate drives one lap of the training track without noise), each seed's fastest lap so far
over the fastest TORCS robot's first lap of that track, against environment steps and wall time.
No drive is repeated: the checks' lap times are their steps x action_repeat x 0.02 s.

  scripts/pace_over_time.py SWEEP_DIR [--robots out/robot_laps] [--track road/aalborg]
                            [--every 250000] [--out SWEEP_DIR/pace_over_time.png]

Prints a Markdown table (median over the finished seeds, best and worst seed; `x` for a seed
without a lap yet counts as the slowest) and writes the plot. Wall times follow the machine's
load; steps do not.
"""
import argparse
import csv
import json
import os
import statistics
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import plot_runs  # noqa: E402  (matplotlib, headless)
import seed_sweep  # noqa: E402  (a sweep's seed directories, a run's settings.yaml)

TICK_S = 0.02


def fastest_robot(robots_dir, track):
    with open(os.path.join(robots_dir, "robot_laps.json")) as f:
        laps = [r["first_lap"] for r in json.load(f) if r["track"] == track and r.get("first_lap")]
    if not laps:
        raise SystemExit("pace_over_time: no robot lapped %s in %s" % (track, robots_dir))
    return min(laps)


def lap_checks(run_dir):
    """(total steps, wall s, lap s or None) of each check, in order."""
    step_s = int(seed_sweep.run_settings(run_dir)["action_repeat"]) * TICK_S
    with open(os.path.join(run_dir, "lap_checks.csv"), newline="") as f:
        return [(int(r["total_steps"]), float(r["wall_time"]), int(r["steps"]) * step_s if r["passed"] == "1" else None)
                for r in csv.DictReader(f)]


def best_so_far(checks, steps):
    laps = [lap for at, _, lap in checks if at <= steps and lap is not None]
    return min(laps) if laps else None


def cell(values, robot):
    """median (best-worst) pace; a seed without a lap is the worst."""
    known = sorted(v / robot for v in values if v is not None)
    missing = len(values) - len(known)
    if not known:
        return "x (0 of %d lapped)" % len(values)
    median = statistics.median(known + [float("inf")] * missing)
    text = "x" if median == float("inf") else "%.2f" % median
    return "%s (%.2f-%s)%s" % (text, known[0], "x" if missing else "%.2f" % known[-1],
                               " (%d of %d lapped)" % (len(known), len(values)) if missing else "")


def plot(seeds, robot, grid, path, track):
    fig, ax = plot_runs.plt.subplots(figsize=(8, 4.5))
    medians = []
    for seed, checks in seeds:
        points = [(at, best_so_far(checks, at)) for at, _, _ in checks]
        points = [(at / 1e6, lap / robot) for at, lap in points if lap is not None]
        ax.step([x for x, _ in points], [y for _, y in points], where="post", color="tab:blue", alpha=0.3,
                linewidth=1)
    for at in grid:
        laps = [best_so_far(c, at) for _, c in seeds]
        known = [lap / robot for lap in laps if lap is not None]
        if len(known) * 2 > len(laps):  # the median is known once most seeds lapped
            medians.append((at / 1e6, statistics.median(known + [float("inf")] * (len(laps) - len(known)))))
    ax.plot([m[0] for m in medians], [m[1] for m in medians], color="tab:red", linewidth=2, label="median seed")
    ax.axhline(1.10, color="black", linestyle="--", linewidth=1, label="1.10 target")
    ax.set_xlabel("environment steps (millions)")
    ax.set_ylabel("fastest lap check so far / fastest robot's first lap")
    ax.set_title("%s: pace against training, %d seeds (thin: each seed)" % (track, len(seeds)), fontsize=10)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plot_runs.plt.close(fig)


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("sweep")
    parser.add_argument("--robots", default=os.path.join(os.path.dirname(HERE), "out", "robot_laps"))
    parser.add_argument("--track", default="road/aalborg")
    parser.add_argument("--every", type=int, default=250000, help="environment steps between the table's rows")
    parser.add_argument("--out", default="")
    args = parser.parse_args()
    robot = fastest_robot(args.robots, args.track)
    seeds = [(seed, lap_checks(d)) for seed, d in seed_sweep.seed_dirs(args.sweep)
             if os.path.exists(os.path.join(d, "result.json"))]  # finished runs only, as pace_sweep.py
    if not seeds:
        raise SystemExit("pace_over_time: no finished run under %s" % args.sweep)
    last = max(max((at for at, _, _ in c), default=0) for _, c in seeds)
    grid = list(range(args.every, last + 1, args.every))
    print("%s, %d seeds; pace = fastest lap check so far over the fastest robot's first lap (%.2f s)\n"
          % (args.track, len(seeds), robot))
    print("| M steps | minutes (median seed) | pace: median (best-worst) |\n| ---: | ---: | --- |")
    for at in grid:
        walls = [max((w for s, w, _ in c if s <= at), default=None) for _, c in seeds]
        walls = [w for w in walls if w is not None]
        print("| %.2f | %s | %s |" % (at / 1e6, "%.1f" % (statistics.median(walls) / 60) if walls else "-",
                                     cell([best_so_far(c, at) for _, c in seeds], robot)))
    out = args.out or os.path.join(args.sweep, "pace_over_time.png")
    fine = list(range(args.every // 10, last + 1, args.every // 10))
    plot(seeds, robot, fine, out, args.track)
    print("\nplot: %s" % out)


if __name__ == "__main__":
    main()
