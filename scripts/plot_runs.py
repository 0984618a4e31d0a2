#!/usr/bin/python3
"""Learning curves of training runs as a PNG: the episode return against episodes and against
wall time, as a moving average. One run: a line per member (each member's own episodes), their
mean and +-1 std band. Several runs (or a seed sweep's directory, whose seed_N/ are the runs):
the mean over the runs and a +-1 std band. Lap checks (lap_checks.csv) that lapped are marked.

  scripts/plot_runs.py RUN_DIR [RUN_DIR ...] --out curves.png [--window 25]
  scripts/plot_runs.py out/sweep_td3 --out sweep.png
  scripts/plot_runs.py --compare DDPG=SWEEP_A BAMDDPG=SWEEP_B --out fig8.png [--by-member]

--compare draws one mean +- std band per labelled group of runs (a sweep directory or run
directories joined by commas), to set configurations side by side (the paper's Fig. 8); with
--by-member each member of each group gets its own band (Fig. 5: the subpolicies against DDPG).

Reads RUN_DIR/learning_curve.csv (columns episode, member, return, wall_time at least).
"""
import argparse
import csv
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")  # files only: no display needed
import matplotlib.pyplot as plt  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import seed_sweep  # noqa: E402  (a sweep's seed directories)


def read_curve(run_dir):
    path = os.path.join(run_dir, "learning_curve.csv")
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    if not rows:
        raise ValueError("%s has no episodes" % path)
    for needed in ("episode", "member", "return", "wall_time"):
        if needed not in rows[0]:
            raise ValueError("%s has no column '%s'" % (path, needed))
    episodes = []
    for r in rows:
        try:
            episodes.append((int(r["episode"]), int(r["member"]), float(r["return"]), float(r["wall_time"])))
        except (TypeError, ValueError):
            continue  # a line cut off by a kill
    return episodes


def read_checks(run_dir):
    path = os.path.join(run_dir, "lap_checks.csv")
    if not os.path.exists(path):
        return []
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    lapped = "passed" if rows and "passed" in rows[0] else "lap_completed"
    return [(int(r["episode"]), float(r["wall_time"])) for r in rows if r.get(lapped) == "1"]


def moving_average(values, window):
    out, total = [], 0.0
    for i, v in enumerate(values):
        total += v
        if i >= window:
            total -= values[i - window]
        out.append(total / min(i + 1, window))
    return out


def mean_std(series):
    """Mean and std over the series, index by index, as long as the shortest one."""
    n = min(len(s) for s in series)
    means, stds = [], []
    for i in range(n):
        column = [s[i] for s in series]
        m = sum(column) / len(column)
        means.append(m)
        stds.append(math.sqrt(sum((c - m) ** 2 for c in column) / len(column)))
    return means, stds


def band(ax, x, means, stds, label, color):
    ax.plot(x, means, color=color, label=label, linewidth=1.8)
    ax.fill_between(x, [m - s for m, s in zip(means, stds)], [m + s for m, s in zip(means, stds)],
                    color=color, alpha=0.2, linewidth=0)


def expand(dirs):
    runs = []
    for d in dirs:
        seeds = [seed_dir for _, seed_dir in seed_sweep.seed_dirs(d)]
        if seeds and not os.path.exists(os.path.join(d, "learning_curve.csv")):
            runs.extend(s for s in seeds if os.path.exists(os.path.join(s, "learning_curve.csv")))
        else:
            runs.append(d)
    if not runs:
        raise ValueError("no learning_curve.csv in %s" % ", ".join(dirs))
    return runs


def finish(fig, by_episode, by_time, window, title, out):
    """Axis labels, legend and title; writes the PNG."""
    by_episode.set_xlabel("episode")
    by_time.set_xlabel("wall time (min)")
    for ax in (by_episode, by_time):
        ax.set_ylabel("episode return (moving average of %d)" % window)
        ax.grid(alpha=0.3)
    by_episode.legend(loc="best", fontsize=8)  # not over the curves, which rise from the lower left
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    plt.close(fig)
    return out


def plot(run_dirs, out, window):
    runs = expand(run_dirs)
    fig, (by_episode, by_time) = plt.subplots(1, 2, figsize=(13, 4.8))
    if len(runs) == 1:
        episodes = read_curve(runs[0])
        members = sorted({m for _, m, _, _ in episodes})
        per_member = []
        for m in members:
            mine = [e for e in episodes if e[1] == m]
            smooth = moving_average([e[2] for e in mine], window)
            per_member.append(smooth)
            by_episode.plot([e[0] for e in mine], smooth, linewidth=0.8, alpha=0.7, label="member %d" % (m + 1))
            by_time.plot([e[3] / 60.0 for e in mine], smooth, linewidth=0.8, alpha=0.7)
        means, stds = mean_std(per_member)
        # The k-th episode of every member: episodes k*N .. k*N+N-1 when they take turns.
        x_episode = [episodes[min(i * len(members), len(episodes) - 1)][0] for i in range(len(means))]
        x_time = [episodes[min(i * len(members), len(episodes) - 1)][3] / 60.0 for i in range(len(means))]
        band(by_episode, x_episode, means, stds, "mean +- std over members", "black")
        band(by_time, x_time, means, stds, "mean +- std over members", "black")
        title = "%s: %d episodes" % (runs[0], len(episodes))
        checks = read_checks(runs[0])
    else:
        curves = [read_curve(r) for r in runs]
        x, means, stds, tx, tm, ts = group_bands(curves, window)
        band(by_episode, x, means, stds, "mean +- std over %d runs" % len(runs), "tab:blue")
        band(by_time, tx, tm, ts, "mean +- std over %d runs" % len(runs), "tab:blue")
        title = "%d runs: %s" % (len(runs), ", ".join(os.path.basename(r) for r in runs))
        checks = [c for r in runs for c in read_checks(r)]
    if checks:
        low = by_episode.get_ylim()[0]
        by_episode.scatter([c[0] for c in checks], [low] * len(checks), marker="|", color="tab:green", s=80,
                           label="lap check lapped")
        by_time.scatter([c[1] / 60.0 for c in checks], [low] * len(checks), marker="|", color="tab:green", s=80)
    return finish(fig, by_episode, by_time, window, title, out)


def group_bands(curves, window):
    """Mean and std over runs of the moving-average return, by episode and at each minute."""
    smooth = [moving_average([e[2] for e in c], window) for c in curves]
    means, stds = mean_std(smooth)
    x_episode = [curves[0][i][0] for i in range(len(means))]
    # Each run has its own clock: the mean at 100 common moments up to the shortest run's end.
    end = min(c[-1][3] for c in curves)
    moments = [end * t / 100.0 for t in range(101)]
    at_minute = []
    for c, sm in zip(curves, smooth):
        row, i = [], 0
        for t in moments:
            while i + 1 < len(c) and c[i + 1][3] <= t:
                i += 1
            row.append(sm[i])
        at_minute.append(row)
    tm, ts = mean_std(at_minute)
    return x_episode, means, stds, [t / 60.0 for t in moments], tm, ts


def plot_groups(groups, out, window, by_member):
    fig, (by_episode, by_time) = plt.subplots(1, 2, figsize=(13, 4.8))
    colors = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    k = 0
    for label, dirs in groups:
        runs = expand(dirs)
        curves = [read_curve(r) for r in runs]
        parts = [(label, curves)]
        if by_member:
            members = sorted({e[1] for c in curves for e in c})
            parts = [("%s subpolicy %d" % (label, m + 1) if len(members) > 1 else label,
                      [[e for e in c if e[1] == m] for c in curves]) for m in members]
        for name, part in parts:
            x, means, stds, tx, tm, ts = group_bands(part, window)
            color = colors[k % len(colors)]
            k += 1
            band(by_episode, x, means, stds, "%s (%d runs)" % (name, len(runs)), color)
            band(by_time, tx, tm, ts, name, color)
    return finish(fig, by_episode, by_time, window,
                  "mean +- std over runs: " + ", ".join(label for label, _ in groups), out)


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("runs", nargs="*", help="run directories, or a seed sweep's directory")
    parser.add_argument("--compare", nargs="+", metavar="LABEL=DIR[,DIR]", help="labelled groups of runs")
    parser.add_argument("--by-member", action="store_true", help="with --compare: a band per member")
    parser.add_argument("--out", required=True, help="the PNG to write")
    parser.add_argument("--window", type=int, default=25, help="episodes in the moving average")
    args = parser.parse_args()
    if args.window < 1:
        sys.exit("plot_runs: --window must be >= 1")
    if bool(args.runs) == bool(args.compare):
        sys.exit("plot_runs: give run directories or --compare groups (one of the two)")
    try:
        if args.compare:
            groups = []
            for g in args.compare:
                if "=" not in g:
                    sys.exit("plot_runs: --compare wants LABEL=DIR, not '%s'" % g)
                label, dirs = g.split("=", 1)
                groups.append((label, dirs.split(",")))
            print(plot_groups(groups, args.out, args.window, args.by_member))
        else:
            print(plot(args.runs, args.out, args.window))
    except (OSError, ValueError) as e:
        sys.exit("plot_runs: %s" % e)


if __name__ == "__main__":
    main()
