#!/usr/bin/python3
"""Race pace against training: a seed sweep's lap checks (every --check-every episodes the
aggregate drives one lap of each training track without noise), each seed's fastest check so far
over the fastest TORCS robots' first laps of the same tracks, against environment steps and wall
time. No drive is repeated: a check's time is its steps x action_repeat x 0.02 s (of several
tracks: the sum of its laps, against the sum of each track's fastest robot lap).

  scripts/pace_over_time.py SWEEP_DIR [--robots out/robot_laps] [--track TRACK[,TRACK...]]
                            [--every 250000] [--out SWEEP_DIR/pace_over_time.png]

--track defaults to the training tracks of the sweep's first run (its settings.yaml).

Prints a Markdown table (median over the finished seeds, best and worst seed; `x` for a seed
without a lap yet counts as the slowest) and writes the plot. Wall times follow the machine's
load; steps do not.
"""
import argparse
import json
import os
import statistics
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import plot_runs  # noqa: E402  (matplotlib, headless)
import road_table  # noqa: E402  (a settings file's training tracks)
import seed_sweep  # noqa: E402  (a sweep's seed directories, a run's settings.yaml)

TICK_S = 0.02


def fastest_robot(robots_dir, tracks):
    """The sum over `tracks` of each one's fastest robot first lap (s)."""
    with open(os.path.join(robots_dir, "robot_laps.json")) as f:
        rows = json.load(f)
    total = 0.0
    for track in tracks:
        laps = [r["first_lap"] for r in rows if r["track"] == track and r.get("first_lap")]
        if not laps:
            raise SystemExit("pace_over_time: no robot lapped %s in %s" % (track, robots_dir))
        total += min(laps)
    return total


def lap_checks(run_dir):
    """(total steps, wall s, lap s or None) of each check, in order."""
    step_s = int(seed_sweep.run_settings(run_dir)["action_repeat"]) * TICK_S
    return [(int(r["total_steps"]), float(r["wall_time"]), int(r["steps"]) * step_s if r["passed"] == "1" else None)
            for r in seed_sweep.lap_check_rows(run_dir)]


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


def plot(seeds, robot, grid, path, title):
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
    ax.set_ylabel("fastest lap check so far / fastest robots' first laps")
    ax.set_title(title, fontsize=10)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plot_runs.plt.close(fig)


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("sweep")
    parser.add_argument("--robots", default=os.path.join(os.path.dirname(HERE), "out", "robot_laps"))
    parser.add_argument("--track", default="", help="the checks' tracks, comma-separated (default: the runs')")
    parser.add_argument("--every", type=int, default=250000, help="environment steps between the table's rows")
    parser.add_argument("--out", default="")
    args = parser.parse_args()
    finished = [(seed, d) for seed, d in seed_sweep.seed_dirs(args.sweep)
                if os.path.exists(os.path.join(d, "result.json"))]  # as pace_sweep.py
    if not finished:
        raise SystemExit("pace_over_time: no finished run under %s" % args.sweep)
    tracks = ([t.strip() for t in args.track.split(",")] if args.track
              else road_table.trained_tracks(os.path.join(finished[0][1], "settings.yaml")))
    robot = fastest_robot(args.robots, tracks)
    seeds = [(seed, lap_checks(d)) for seed, d in finished]
    title = "%s: pace against training, %d seeds (thin: each seed)" % (
        tracks[0] if len(tracks) == 1 else "%d tracks' laps summed" % len(tracks), len(seeds))
    if len(tracks) > 1:
        title += "\n" + ", ".join(t.split("/")[-1] for t in tracks)
    last = max(max((at for at, _, _ in c), default=0) for _, c in seeds)
    grid = list(range(args.every, last + 1, args.every))
    print("%s, %d seeds; pace = fastest lap check so far over the fastest robots' first laps (%.2f s)\n"
          % (", ".join(tracks), len(seeds), robot))
    print("| M steps | minutes (median seed) | pace: median (best-worst) |\n| ---: | ---: | --- |")
    for at in grid:
        walls = [max((w for s, w, _ in c if s <= at), default=None) for _, c in seeds]
        walls = [w for w in walls if w is not None]
        print("| %.2f | %s | %s |" % (at / 1e6, "%.1f" % (statistics.median(walls) / 60) if walls else "-",
                                     cell([best_so_far(c, at) for _, c in seeds], robot)))
    out = args.out or os.path.join(args.sweep, "pace_over_time.png")
    fine = list(range(args.every // 10, last + 1, args.every // 10))
    plot(seeds, robot, fine, out, title)
    print("\nplot: %s" % out)


if __name__ == "__main__":
    main()
