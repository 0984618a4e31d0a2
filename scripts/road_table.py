#!/usr/bin/python3
"""A policy on every road track, against TORCS's own robots in the same car: each subpolicy and
the aggregate drive `--laps` laps of each track without noise (bamddpg_torcs_experiment
--evaluate --eval-laps), and each drive's lap times are set beside the fastest robot's.

  scripts/road_table.py --checkpoint FILE [--settings config/racing.yaml] [--tracks road]
                        [--laps 2] [--robots out/robot_laps] [--trained TRACKS] --out DIR

Per track a drive may take `--limit` times the fastest robot's time for those laps (5000-step
drives could not finish spring). Pace: our first lap over the fastest robot's first lap, and our
best lap over the fastest best lap (docs/racing.md). The robots' laps come from DIR given by
--robots (scripts/robot_laps.py; raced there for the tracks it lacks). Each track's drives go to
DIR/TRACK/ and are not driven again on a rerun: an interrupted table goes on where it stopped.
Writes DIR/road_table.{md,json} and DIR/road_table.png (lap times beside the robots'), where the
tracks the policy trained on (--trained, by default the settings file's `track`) are marked.
"""
import argparse
import json
import math
import os
import statistics
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(HERE)
sys.path.insert(0, HERE)
import robot_laps  # noqa: E402
import track_turns  # noqa: E402

STEP_SECONDS = 0.08  # action_repeat 4 x 0.02 s (config/torcs_policy.yaml)


def devel_lib():
    workspace = os.environ.get("BAMDDPG_WS", os.path.join(REPO, ".ws"))
    return os.path.join(workspace, "devel", "lib", "bamddpg")


def robot_reference(robots_dir, tracks):
    path = os.path.join(robots_dir, "robot_laps.json")
    rows = json.load(open(path)) if os.path.exists(path) else []
    missing = [t for t in tracks if t not in {r["track"] for r in rows}]
    if missing:
        print("road_table: racing TORCS's robots on %d tracks first" % len(missing), flush=True)
        subprocess.run([sys.executable, os.path.join(HERE, "robot_laps.py"), "--tracks", ",".join(missing),
                        "--out", robots_dir], check=False)
        rows = json.load(open(path)) if os.path.exists(path) else []
    best = robot_laps.best_per_track(rows)
    absent = [t for t in tracks if t not in best or best[t]["first_lap"] is None]
    if absent:
        raise SystemExit("road_table: no robot finished a lap of %s" % ", ".join(absent))
    return best


def drive_track(args, track, reference, port):
    out = os.path.join(args.out, track.replace("/", "_"))
    table = os.path.join(out, os.path.splitext(os.path.basename(args.checkpoint))[0], "table4.json")
    if os.path.exists(table):
        return json.load(open(table)), False
    steps = int(math.ceil(args.limit * args.laps * reference["first_lap"] / STEP_SECONDS))
    lib = devel_lib()
    command = [os.path.join(lib, "bamddpg_torcs_experiment"), "--race-script", os.path.join(HERE, "torcs_race.sh"),
               "--driver-dir", os.path.join(lib, "torcs_driver"), "--evaluate", args.checkpoint, "--out", out,
               "--port", str(port), "--eval-tracks", track, "--eval-laps", str(args.laps), "--eval-steps", str(steps)]
    if args.settings:
        command += ["--settings", args.settings]
    os.makedirs(out, exist_ok=True)
    with open(os.path.join(out, "evaluate.log"), "w") as log:
        done = subprocess.run(command, stdout=log, stderr=subprocess.STDOUT)
    if done.returncode != 0 or not os.path.exists(table):
        raise SystemExit("road_table: the drives on %s failed; see %s" % (track, os.path.join(out, "evaluate.log")))
    return json.load(open(table)), True


def ratio(ours, theirs):
    return ours / theirs if ours and theirs else None


def rows_for(track, drives, reference):
    rows = []
    for d in drives:
        first = d["first_lap_time"] if d["laps"] >= 1 else None
        best = d["best_lap_time"] if d["laps"] >= 1 else None
        rows.append({"track": track, "policy": d["policy"], "pass": d["pass"], "laps": d["laps"],
                     "ended": d["ended"], "ended_at": d.get("end_distance"), "first_lap": first, "best_lap": best,
                     "robot_first_lap": reference["first_lap"], "robot": reference["first_robot"],
                     "robot_best_lap": reference["best_lap"],
                     "pace_first": ratio(first, reference["first_lap"]),
                     "pace_best": ratio(best, reference["best_lap"])})
    return rows


def where_it_ended(track, distance):
    """' at D m: the segment there' from the track's XML, '' for a table driven before the tables
    held the distance."""
    if distance is None:
        return ""
    path = os.path.join(track_turns.TRACK_DIR, track, track.split("/")[-1] + ".xml")
    return " at " + (track_turns.where(path, distance) if os.path.exists(path) else "%.0f m" % distance)


def cell(value, digits=2):
    return "-" if value is None else "%.*f" % (digits, value)


def summary(rows, policy):
    mine = [r for r in rows if r["policy"] == policy]
    paces = [r["pace_first"] for r in mine if r["pace_first"] is not None]
    passed = sum(1 for r in mine if r["pass"])
    return {"policy": policy, "tracks": len(mine), "passed": passed,
            "median_pace": statistics.median(paces) if paces else None,
            "worst_pace": max(paces) if paces else None}


def trained_tracks(settings_file):
    """The `track` of a settings file (one track or a list), [] where it names none."""
    if not settings_file:
        return []
    import yaml
    with open(settings_file) as f:
        track = (yaml.safe_load(f) or {}).get("track")
    if track is None:
        return []
    return [t.strip() for t in (track if isinstance(track, list) else str(track).split(","))]


def markdown(rows, laps, checkpoint, trained):
    lines = ["Drives of %d laps without noise, %s; pace = our lap / the fastest robot's (same car, "
             "first lap from the grid, and best lap)." % (laps, os.path.basename(checkpoint)),
             "Trained on: %s." % (", ".join(trained) if trained else "not given (--trained)"), "",
             "| track | policy | pass | laps | first lap (s) | best lap (s) | robot first (s) | pace first | "
             "pace best | ended | ended at (m) |",
             "| --- | --- | --- | ---: | ---: | ---: | ---: | ---: | ---: | --- | ---: |"]
    for r in rows:
        lines.append("| %s | %s | %s | %d | %s | %s | %s (%s) | %s | %s | %s | %s |" % (
            r["track"], r["policy"], "yes" if r["pass"] else "no", r["laps"], cell(r["first_lap"]),
            cell(r["best_lap"]), cell(r["robot_first_lap"]), r["robot"], cell(r["pace_first"]),
            cell(r["pace_best"]), r["ended"], cell(r.get("ended_at"), 0)))
    lines += ["", "| policy | tracks passed | median pace (first lap) | worst pace |", "| --- | ---: | ---: | ---: |"]
    for policy in dict.fromkeys(r["policy"] for r in rows):
        s = summary(rows, policy)
        lines.append("| %s | %d of %d | %s | %s |" % (policy, s["passed"], s["tracks"], cell(s["median_pace"]),
                                                     cell(s["worst_pace"])))
    return "\n".join(lines) + "\n"


def plot(rows, path, title, trained):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    aggregate = [r for r in rows if r["policy"] == "aggregated"]
    if not aggregate:
        return
    names = [r["track"].split("/")[-1] + (" *" if r["track"] in trained else "") for r in aggregate]
    fig, ax = plt.subplots(figsize=(max(6, 0.55 * len(names) + 2), 4.5))
    x = range(len(names))
    ax.bar([i - 0.2 for i in x], [r["robot_first_lap"] for r in aggregate], 0.4, label="fastest TORCS robot",
           color="#888888")
    ax.bar([i + 0.2 for i in x], [r["first_lap"] or 0 for r in aggregate], 0.4, label="our aggregate",
           color="#1f77b4")
    for i, r in enumerate(aggregate):
        label = "x" if r["first_lap"] is None else "%.2f" % r["pace_first"]
        top = r["first_lap"] or r["robot_first_lap"]
        ax.text(i + 0.2, top, label, ha="center", va="bottom", fontsize=7)
    ax.set_xticks(list(x))
    ax.set_xticklabels(names, rotation=60, ha="right", fontsize=8)
    ax.set_ylabel("first lap from the grid (s)")
    ax.set_title(title + ("; * a training track" if trained else ""), fontsize=9)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--checkpoint", required=True)
    parser.add_argument("--settings", default="", help="the settings the policy was trained with (its gearbox)")
    parser.add_argument("--tracks", default="road")
    parser.add_argument("--laps", type=int, default=2)
    parser.add_argument("--limit", type=float, default=3.0, help="time limit, x the fastest robot's time")
    parser.add_argument("--robots", default=os.path.join(REPO, "out", "robot_laps"))
    parser.add_argument("--port", type=int, default=3401)
    parser.add_argument("--trained", default=None,
                        help="comma-separated tracks the policy trained on (default: the settings file's track)")
    parser.add_argument("--out", required=True)
    args = parser.parse_args()
    if args.laps < 1 or args.limit <= 1.0:
        parser.error("--laps must be >= 1 and --limit > 1")
    args.checkpoint = os.path.abspath(args.checkpoint)
    if args.settings:
        args.settings = os.path.abspath(args.settings)
    trained = trained_tracks(args.settings) if args.trained is None else [
        t.strip() for t in args.trained.split(",") if t.strip()]
    tracks = robot_laps.expand_tracks(args.tracks)
    reference = robot_reference(args.robots, tracks)
    os.makedirs(args.out, exist_ok=True)
    rows, start = [], time.time()
    for k, track in enumerate(tracks):
        drives, new = drive_track(args, track, reference[track], args.port)
        these = rows_for(track, drives, reference[track])
        rows += these
        agg = these[-1]
        outcome = "passes" if agg["pass"] else "fails (%s%s)" % (agg["ended"], where_it_ended(track, agg["ended_at"]))
        print("[%d/%d %.0fs] %-20s aggregate %s, first lap %s s (pace %s)%s" % (
            k + 1, len(tracks), time.time() - start, track, outcome, cell(agg["first_lap"]),
            cell(agg["pace_first"]), "" if new else " (driven before)"), flush=True)
    with open(os.path.join(args.out, "road_table.json"), "w") as f:
        json.dump({"checkpoint": args.checkpoint, "settings": args.settings, "laps": args.laps, "trained": trained,
                   "rows": rows,
                   "summary": [summary(rows, p) for p in dict.fromkeys(r["policy"] for r in rows)]}, f, indent=1)
    table = markdown(rows, args.laps, args.checkpoint, trained)
    with open(os.path.join(args.out, "road_table.md"), "w") as f:
        f.write(table)
    plot(rows, os.path.join(args.out, "road_table.png"),
         "%s: first lap beside the fastest robot's (labels: pace)" % os.path.basename(args.checkpoint), trained)
    print(table.split("\n\n")[-1])
    print("road_table: road_table.{md,json,png} in %s" % args.out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
