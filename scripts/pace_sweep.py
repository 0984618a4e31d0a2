#!/usr/bin/python3
"""A seed sweep's race pace: every seed's kept ensemble (or another checkpoint of each run) on a
list of road tracks against TORCS's own robots (scripts/road_table.py), then the figures the
race pace targets ask for, per seed and over the seeds (median and worst).

  scripts/pace_sweep.py SWEEP_DIR [--checkpoint best_actors.ckpt|actors.ckpt|fastest|fastest:STEPS] [--settings FILE|run]
                        [--tracks road] [--laps 2] [--robots out/robot_laps] [--out DIR]

SWEEP_DIR holds seed_N/ run directories (scripts/seed_sweep.py). Each seed's table goes to
OUT/seed_N/ (default OUT: SWEEP_DIR/pace_CHECKPOINT), driven once: a rerun goes on where it
stopped. Writes OUT/pace_sweep.md and OUT/pace_sweep.json. A finished run that kept no ensemble
(no lap check passed, or with keep_partial none lapped a track; with fastest:STEPS, none within
those steps) drives no track and counts as the worst seed; a run still going is left out. With
fastest:STEPS the training columns (the first check passed, the wall time) are those of the
checks within STEPS. Where the aggregate did not lap Aalborg, CG1 or CG2 its cell says where on
the track the drive ended (`x (492 m)`: m from the start line; scripts/track_turns.py --at names
the segment).
"""
import argparse
import json
import math
import os
import statistics
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import road_table  # noqa: E402  (a settings file's training tracks)
import seed_sweep  # noqa: E402  (a sweep's seed directories)
PAPER = ["road/aalborg", "road/g-track-1", "road/g-track-2"]


def keeps_partial(run_dir):
    """Whether the run kept partial lap checks (keep_partial in its settings.yaml)."""
    path = os.path.join(run_dir, "settings.yaml")
    if not os.path.exists(path):
        return False
    for line in open(path):
        key, _, value = line.partition(":")
        if key.strip() == "keep_partial":
            return value.split("#")[0].strip() == "true"
    return False


def fastest_check(run_dir, step_limit=None):
    """The actors of the lapping lap check with the fastest lap (of equals the earliest, as
    replacesBest in training_run.cpp): what the `fastest` keep rule would have kept, or would have
    kept had the run ended after step_limit environment steps; needs the run's checks/
    (--keep-checks). A keep_partial run with no lapping check: the check lapping the most tracks
    (of equals the latest)."""
    best, partial = None, None
    for r in seed_sweep.lap_check_rows(run_dir, step_limit):
        if r.get("passed") == "1":
            if best is None or int(r["steps"]) < int(best["steps"]):
                best = r
        elif int(r.get("environments_passed") or 0) > 0 and (
                partial is None or int(r["environments_passed"]) >= int(partial["environments_passed"])):
            partial = r
    if best is None and keeps_partial(run_dir):
        best = partial
    if best is None:
        return None
    path = os.path.join(run_dir, "checks", "actors_%s.ckpt" % best["episode"])
    return path if os.path.exists(path) else None


def step_limit_of(name):
    """The STEPS of `fastest:STEPS`, else None (the whole run)."""
    return int(float(name.split(":", 1)[1])) if name.startswith("fastest:") else None


def training_of(run_dir, step_limit):
    """Whether a lap check passed, the wall time of the first that did and the training's wall time
    (s): of the whole run, or of its checks within the first step_limit environment steps."""
    if step_limit is None:
        result = json.load(open(os.path.join(run_dir, "result.json")))
        first = result.get("first_lap") or {}
        return bool(first), first.get("wall_time"), result.get("wall_time")
    first, wall = None, None
    for r in seed_sweep.lap_check_rows(run_dir, step_limit):
        wall = float(r["wall_time"])
        if first is None and r.get("passed") == "1":
            first = wall
    return first is not None, first, wall


def checkpoint_of(run_dir, name):
    if name == "fastest":
        return fastest_check(run_dir)
    if name.startswith("fastest:"):
        return fastest_check(run_dir, step_limit_of(name))
    return os.path.join(run_dir, name)


def row(rows, track, policy):
    for r in rows:
        if r["track"] == track and r["policy"] == policy:
            return r
    return None


def seed_figures(seed, run_dir, table, step_limit):
    rows = table["rows"]
    agg = {t: row(rows, t, "aggregated") for t in PAPER}
    policies = list(dict.fromkeys(r["policy"] for r in rows))
    subs = [p for p in policies if p != "aggregated"]
    aal = agg["road/aalborg"]
    sub_laps = [row(rows, "road/aalborg", p) for p in subs]
    beats = aal is not None and aal["first_lap"] is not None and all(
        s is None or s["first_lap"] is None or aal["first_lap"] < s["first_lap"] for s in sub_laps)
    summaries = {s["policy"]: s for s in table["summary"]}
    summary = summaries["aggregated"]
    sub_passed = [summaries[p]["passed"] for p in subs]
    return dict(run_figures(seed, run_dir, step_limit), pace={t: (agg[t] or {}).get("pace_first") for t in PAPER},
                ended_at={t: (agg[t] or {}).get("ended_at") for t in PAPER}, driven={t: agg[t] is not None for t in PAPER},
                passed=summary["passed"], tracks=summary["tracks"], median_pace=summary["median_pace"],
                worst_pace=summary["worst_pace"], beats_every_subpolicy_on_aalborg=beats,
                subpolicies_passed=sub_passed,
                passes_more_than_every_subpolicy=all(summary["passed"] > n for n in sub_passed), kept=True)


def run_figures(seed, run_dir, step_limit):
    """A seed's figures of its training; alone, those of a run that kept no ensemble (no lap check
    passed within its steps), which drives no track."""
    passed_check, first_pass, wall = training_of(run_dir, step_limit)
    return {"seed": seed, "pace": {t: None for t in PAPER}, "passed": 0, "tracks": 0, "median_pace": None,
            "worst_pace": None, "beats_every_subpolicy_on_aalborg": False, "subpolicies_passed": [],
            "passes_more_than_every_subpolicy": False,
            "training_tracks": road_table.trained_tracks(os.path.join(run_dir, "settings.yaml")),
            "check_passed_in_training": passed_check, "first_pass_wall_s": first_pass, "training_wall_s": wall,
            "kept": False}


def cell(v, digits=2):
    if v is None:
        return "-"
    return "x" if math.isinf(v) else "%.*f" % (digits, v)


def paper_cell(figures, track):
    """A seed's pace on one of the paper's tracks; `x` where it did not lap, with where the drive
    ended when its table says (tables driven before they held it do not); `-` where it was not driven."""
    if figures["pace"][track]:
        return cell(figures["pace"][track])
    if not figures.get("driven", {}).get(track, True):
        return "-"
    ended_at = figures.get("ended_at", {}).get(track)
    return "x" if ended_at is None else "x (%.0f m)" % ended_at


def spread(values):
    known = [v for v in values if v is not None]
    missing = len(values) - len(known)
    if not known:
        return "x / x" if values else "-"
    worst = "x" if missing else cell(max(known))  # a seed that did not lap is the worst
    return "%s / %s" % (cell(statistics.median(known + [float("inf")] * missing)), worst)


def markdown(figures, checkpoint, laps):
    tracks = sorted({", ".join(t.split("/")[-1] for t in f["training_tracks"]) for f in figures})
    lines = ["%d seeds, each run's `%s`, %d laps per track without noise; pace = our first lap over the "
             "fastest TORCS robot's, `x` where the aggregate did not complete a lap. Trained on: %s; a lap "
             "check passes when the aggregate laps each of them." % (len(figures), checkpoint, laps, "; ".join(tracks)),
             "", "| seed | Aalborg | CG1 | CG2 | road tracks passed | median pace (passed tracks) | worst pace | "
             "aggregate faster than every subpolicy on Aalborg | subpolicies pass | first lap check passed in "
             "training (s) | training (s) |",
             "| ---: | ---: | ---: | ---: | ---: | ---: | ---: | --- | --- | ---: | ---: |"]
    for f in figures:
        lines.append("| %d | %s | %s | %s | %d of %d | %s | %s | %s | %s | %s | %s |" % (
            f["seed"], *[paper_cell(f, t) for t in PAPER], f["passed"], f["tracks"],
            cell(f["median_pace"]), cell(f["worst_pace"]), "yes" if f["beats_every_subpolicy_on_aalborg"] else "no",
            " / ".join(str(n) for n in f["subpolicies_passed"]) if f["kept"] else "nothing kept",
            cell(f["first_pass_wall_s"], 0) if f["check_passed_in_training"] else "no", cell(f["training_wall_s"], 0)))
    lines += ["", "| over the seeds | median / worst |", "| --- | ---: |"]
    for t, name in zip(PAPER, ["Aalborg", "CG1", "CG2"]):
        if any(f.get("driven", {}).get(t, True) for f in figures):
            lines.append("| %s pace | %s |" % (name, spread([f["pace"][t] for f in figures])))
    passed = sorted(f["passed"] for f in figures)
    lines.append("| road tracks passed | %s / %d |" % (cell(statistics.median(passed), 1), passed[0]))
    lines.append("| median pace over the road tracks | %s |" % spread([f["median_pace"] for f in figures]))
    lines.append("| aggregate faster than every subpolicy on Aalborg | %d of %d seeds |" % (
        sum(f["beats_every_subpolicy_on_aalborg"] for f in figures), len(figures)))
    lines.append("| aggregate passes more road tracks than every subpolicy | %d of %d seeds |" % (
        sum(f["passes_more_than_every_subpolicy"] for f in figures), len(figures)))
    lines.append("| a lap check passed in training | %d of %d seeds |" % (
        sum(f["check_passed_in_training"] for f in figures), len(figures)))
    return "\n".join(lines) + "\n"


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("sweep")
    parser.add_argument("--checkpoint", default="best_actors.ckpt",
                        help="a file of each run directory, `fastest`: the fastest lapping lap check's actors, or "
                             "`fastest:STEPS`: the fastest among the checks of the first STEPS environment steps")
    parser.add_argument("--settings", default="",
                        help="the settings the policies act with (their gearbox); `run`: each seed's own settings.yaml")
    parser.add_argument("--tracks", default="road")
    parser.add_argument("--laps", type=int, default=2)
    parser.add_argument("--robots", default=os.path.join(os.path.dirname(HERE), "out", "robot_laps"))
    parser.add_argument("--port", type=int, default=3451)
    parser.add_argument("--out", default="")
    args = parser.parse_args()
    out = args.out or os.path.join(args.sweep, "pace_" + os.path.splitext(args.checkpoint)[0].replace(":", "_"))
    os.makedirs(out, exist_ok=True)
    figures, kept_nothing = [], []
    step_limit = step_limit_of(args.checkpoint)
    for seed, run_dir in seed_sweep.seed_dirs(args.sweep):
        if not os.path.exists(os.path.join(run_dir, "result.json")):
            print("pace_sweep: seed %d has not finished; left out" % seed, flush=True)
            continue
        checkpoint = checkpoint_of(run_dir, args.checkpoint)
        if not checkpoint or not os.path.exists(checkpoint):
            print("pace_sweep: seed %d kept no ensemble (%s): it passes no track" % (seed, args.checkpoint), flush=True)
            kept_nothing.append((seed, run_dir))
            continue
        seed_out = os.path.join(out, "seed_%d" % seed)
        command = [sys.executable, os.path.join(HERE, "road_table.py"), "--checkpoint", checkpoint, "--tracks",
                   args.tracks, "--laps", str(args.laps), "--robots", args.robots, "--port", str(args.port),
                   "--out", seed_out]
        if args.settings:
            command += ["--settings", os.path.join(run_dir, "settings.yaml") if args.settings == "run" else args.settings]
        print("pace_sweep: seed %d" % seed, flush=True)
        if subprocess.run(command, stdout=subprocess.DEVNULL).returncode != 0:
            raise SystemExit("pace_sweep: road_table.py failed for seed %d (%s)" % (seed, seed_out))
        figures.append(seed_figures(seed, run_dir, json.load(open(os.path.join(seed_out, "road_table.json"))),
                                    step_limit))
    if not figures:
        raise SystemExit("pace_sweep: no finished seed with a kept ensemble in %s" % args.sweep)
    figures += [dict(run_figures(seed, d, step_limit), tracks=figures[0]["tracks"]) for seed, d in kept_nothing]
    figures.sort(key=lambda f: f["seed"])
    with open(os.path.join(out, "pace_sweep.json"), "w") as f:
        json.dump(figures, f, indent=1)
    table = markdown(figures, args.checkpoint, args.laps)
    with open(os.path.join(out, "pace_sweep.md"), "w") as f:
        f.write(table)
    print(table)
    return 0


if __name__ == "__main__":
    sys.exit(main())
