#!/usr/bin/python3
"""A seed sweep of bamddpg_torcs_experiment: S seeds of one configuration, each with a wall-time
budget, JOBS at a time (one worker thread each, on ports of their own), then a summary.

  scripts/seed_sweep.py --out out/sweep [--seeds 1-10] [--minutes 15] [--jobs 2] [-- EXTRA FLAGS]

Resumable: a seed whose result.json exists is not run again, a seed that was interrupted goes on
from its last checkpoint (bamddpg_torcs_experiment --resume; training is deterministic per seed),
and running the same command again continues the sweep (Ctrl-C or a kill of the sweep stops
its running seeds first). The extra flags go to every run unchanged; a sweep directory refuses to go on
with other flags or another budget. Writes OUT/seed_N/ (the tool's output and its log) and
OUT/summary.md, OUT/summary.json.
"""
import argparse
import csv
import json
import os
import re
import shutil
import signal
import statistics
import subprocess
import sys
import time

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
TRACKS = ["road/aalborg", "road/g-track-1", "road/g-track-2"]
TRACK_NAMES = {"road/aalborg": "Aalborg", "road/g-track-1": "CG1", "road/g-track-2": "CG2"}


def parse_seeds(text):
    seeds = []
    for part in text.split(","):
        if "-" in part:
            low, high = part.split("-", 1)
            seeds.extend(range(int(low), int(high) + 1))
        else:
            seeds.append(int(part))
    if not seeds or min(seeds) < 0:
        raise ValueError("--seeds wants numbers like 1-10 or 1,3,5")
    return seeds


def rows(table, track):
    return [r for r in (table or []) if r["track"] == track]


def aggregate(table, track):
    found = [r for r in rows(table, track) if r["policy"] == "aggregated"]
    return found[0] if found else None


def subpolicies(table, track):
    return [r for r in rows(table, track) if r["policy"] != "aggregated"]


def seed_summary(result):
    """The figures of one seed that the sweep's targets ask about."""
    chosen_name = "best" if result.get("best") else "last"
    chosen = result.get(chosen_name)
    last = result.get("last")
    first = result.get("first_lap")
    s = {
        "seed": result["seed"],
        "episodes": result["episodes"],
        "total_steps": result["total_steps"],
        "first_lap": first,
        "lap_checks": len(result["lap_checks"]),
        "lapping_checks": sum(1 for c in result["lap_checks"] if c["lapped"]),
        "chosen": chosen_name,
    }
    if last is not None:
        agg = aggregate(last, "road/aalborg")
        s["last_passes_aalborg"] = bool(agg and agg["pass"])
    if chosen is not None:
        for track in TRACKS:
            agg = aggregate(chosen, track)
            s["passes_" + TRACK_NAMES[track]] = bool(agg and agg["pass"])
        subs = subpolicies(chosen, "road/aalborg")
        agg = aggregate(chosen, "road/aalborg")
        s["subpolicies_passing_aalborg"] = sum(1 for r in subs if r["pass"])
        s["subpolicies"] = len(subs)
        s["aggregate_reward_aalborg"] = agg["total_reward"] if agg else None
        s["best_subpolicy_reward_aalborg"] = max((r["total_reward"] for r in subs), default=None)
        s["aggregate_beats_subpolicies"] = bool(
            agg and subs and agg["total_reward"] >= s["best_subpolicy_reward_aalborg"])
        s["all_members_learn"] = bool(
            subs and all(r["pass"] for r in subs) and agg and agg["total_reward"] >= s["best_subpolicy_reward_aalborg"])
    return s


def summarize(seeds, results, minutes, extra):
    per_seed = [seed_summary(results[s]) for s in seeds if s in results]
    n = len(per_seed)
    lap_times = [p["first_lap"]["wall_time"] for p in per_seed if p["first_lap"]]
    budgeted = sorted(lap_times + [float("inf")] * (n - len(lap_times)))

    def count(key):
        return sum(1 for p in per_seed if p.get(key))

    summary = {
        "seeds": seeds,
        "finished": n,
        "minutes": minutes,
        "flags": extra,
        "lapping_within_budget": len(lap_times),
        # a seed that never lapped counts as longer than the budget (null here, "none in budget" in
        # the Markdown) for the median and the worst
        "median_first_lap_s": finite(statistics.median(budgeted)) if n else None,
        "worst_first_lap_s": finite(max(budgeted)) if n else None,
        "last_passes_aalborg": count("last_passes_aalborg"),
        "chosen_passes_aalborg": count("passes_Aalborg"),
        "chosen_passes_cg1": count("passes_CG1"),
        "chosen_passes_cg2": count("passes_CG2"),
        "chosen_passes_cg1_and_cg2": sum(1 for p in per_seed if p.get("passes_CG1") and p.get("passes_CG2")),
        "aggregate_beats_subpolicies": count("aggregate_beats_subpolicies"),
        "all_members_learn": count("all_members_learn"),
        "per_seed": per_seed,
    }
    return summary


def finite(value):
    return None if value == float("inf") else value


def seconds(value):
    if value is None:
        return "none in budget"
    return "%.1f s (%.1f min)" % (value, value / 60.0)


def budget_text(minutes):
    return "%g minutes each" % minutes if minutes > 0 else "no wall-time budget (the flags bound them)"


def markdown(summary):
    n = summary["finished"]
    lines = [
        "# Seed sweep: %d of %d seeds finished, %s" % (n, len(summary["seeds"]), budget_text(summary["minutes"])),
        "",
        "Flags: `%s`" % (" ".join(summary["flags"]) or "(the defaults)"),
        "",
        "| target | seeds |",
        "| --- | ---: |",
        "| the aggregate laps Aalborg within the budget | %d of %d |" % (summary["lapping_within_budget"], n),
        "| median / worst time to the first lap | %s / %s |" % (seconds(summary["median_first_lap_s"]),
                                                            seconds(summary["worst_first_lap_s"])),
        "| the last ensemble's aggregate passes Aalborg (no drift) | %d of %d |" % (summary["last_passes_aalborg"], n),
        "| the chosen ensemble's aggregate passes CG1 / CG2 / both | %d / %d / %d of %d |" % (
            summary["chosen_passes_cg1"], summary["chosen_passes_cg2"], summary["chosen_passes_cg1_and_cg2"], n),
        "| the chosen aggregate's reward on Aalborg >= its best subpolicy's | %d of %d |" % (
            summary["aggregate_beats_subpolicies"], n),
        "| every subpolicy passes Aalborg and the aggregate's reward >= the best subpolicy's | %d of %d |" % (
            summary["all_members_learn"], n),
        "",
        "The chosen ensemble is the one the keep rule kept of the lapping checks (\"best\"), or the last one where",
        "none lapped (\"last\"). Rewards are eq. 14 totals",
        "on Aalborg over the evaluation's steps.",
        "",
        "| seed | episodes | first lap (episode, wall time) | lapping checks | chosen | Aalborg / CG1 / CG2 | last passes Aalborg | subpolicies passing Aalborg | aggregate / best subpolicy reward |",
        "| ---: | ---: | --- | ---: | --- | --- | --- | ---: | ---: |",
    ]
    yes = lambda v: "yes" if v else "no"
    for p in summary["per_seed"]:
        first = p["first_lap"]
        first_text = "after %d (%.1f s)" % (first["episode"], first["wall_time"]) if first else "none"
        passes = " / ".join(yes(p.get("passes_" + TRACK_NAMES[t])) for t in TRACKS)
        reward = "-"
        if p.get("aggregate_reward_aalborg") is not None:
            reward = "%.0f / %.0f" % (p["aggregate_reward_aalborg"], p["best_subpolicy_reward_aalborg"])
        lines.append("| %d | %d | %s | %d of %d | %s | %s | %s | %d of %d | %s |" % (
            p["seed"], p["episodes"], first_text, p["lapping_checks"], p["lap_checks"], p["chosen"], passes,
            yes(p.get("last_passes_aalborg")), p.get("subpolicies_passing_aalborg", 0), p.get("subpolicies", 0),
            reward))
    return "\n".join(lines) + "\n"


def seed_dirs(sweep):
    """(seed, directory) of every seed_N/ directory in a sweep, by seed."""
    found = []
    for name in os.listdir(sweep):
        m = re.fullmatch(r"seed_(\d+)", name)
        if m and os.path.isdir(os.path.join(sweep, name)):
            found.append((int(m.group(1)), os.path.join(sweep, name)))
    return sorted(found)


def run_settings(run_dir):
    """A run's settings.yaml as text values (its lines are `key: value  # ...`)."""
    values = {}
    with open(os.path.join(run_dir, "settings.yaml")) as f:
        for line in f:
            key, sep, value = line.partition(": ")
            if sep and not line.startswith("#"):
                values[key.strip()] = value.split("#")[0].strip()
    return values


def lap_check_rows(run_dir, step_limit=None):
    """The rows of a run's lap_checks.csv as dicts, in order; with step_limit, those within its
    first step_limit environment steps."""
    with open(os.path.join(run_dir, "lap_checks.csv"), newline="") as f:
        for r in csv.DictReader(f):
            if step_limit is not None and int(r["total_steps"]) > step_limit:
                return
            yield r


def load_results(out, seeds):
    """The result.json of every finished seed in OUT, by seed."""
    results = {}
    for seed in seeds:
        path = os.path.join(out, "seed_%d" % seed, "result.json")
        if os.path.exists(path):
            with open(path) as f:
                results[seed] = json.load(f)
    return results


def write_summary(out, seeds, results, minutes, extra):
    """OUT/summary.json and OUT/summary.md over `seeds`; returns the Markdown."""
    summary = summarize(seeds, results, minutes, extra)
    with open(os.path.join(out, "summary.json"), "w") as f:
        json.dump(summary, f, indent=1)
    text = markdown(summary)
    with open(os.path.join(out, "summary.md"), "w") as f:
        f.write(text)
    return text


def last_line(path):
    try:
        with open(path, "rb") as f:
            f.seek(0, os.SEEK_END)
            f.seek(max(0, f.tell() - 2000))
            text = f.read().decode("utf-8", "replace").strip().splitlines()
        return text[-1] if text else ""
    except OSError:
        return ""


def stop_on_signals():
    """Ctrl-C and a kill (SIGTERM) both stop the running seeds where the same command goes on from;
    also in the background, where the shell starts the sweep ignoring SIGINT, and a kill would
    otherwise leave its seeds training on without it."""
    def interrupt(signum, frame):
        raise KeyboardInterrupt
    signal.signal(signal.SIGINT, interrupt)
    signal.signal(signal.SIGTERM, interrupt)


def main():
    stop_on_signals()
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--out", required=True)
    parser.add_argument("--seeds", default="1-10")
    parser.add_argument("--minutes", type=float, default=15.0)
    parser.add_argument("--jobs", type=int, default=2)
    # Slot k races on base + 100 k (+1 spare, +10 lap checks): away from the tests' 31xx and 32xx.
    parser.add_argument("--base-port", type=int, default=3501)
    parser.add_argument("--tool", default=os.path.join(REPO, ".ws/devel/lib/bamddpg/bamddpg_torcs_experiment"))
    parser.add_argument("--driver-dir", default=os.path.join(REPO, ".ws/devel/lib/bamddpg/torcs_driver"))
    parser.add_argument("--progress-every", type=float, default=60.0, help="seconds between progress lines")
    parser.add_argument("extra", nargs=argparse.REMAINDER, help="-- then flags for every run")
    args = parser.parse_args()
    extra = [a for a in args.extra if a != "--"] if args.extra[:1] == ["--"] else args.extra
    seeds = parse_seeds(args.seeds)
    if args.jobs < 1:
        parser.error("--jobs must be >= 1")
    if not os.access(args.tool, os.X_OK):
        sys.exit("seed_sweep: %s is not built (bash scripts/build.sh)" % args.tool)
    for reserved in ("--seed", "--minutes", "--port", "--out", "--threads", "--race-script", "--driver-dir"):
        if reserved in extra:
            parser.error("%s is the sweep's to set" % reserved)

    os.makedirs(args.out, exist_ok=True)
    config_path = os.path.join(args.out, "sweep.json")
    config = {"minutes": args.minutes, "flags": extra}
    if os.path.exists(config_path):
        with open(config_path) as f:
            earlier = json.load(f)
        if earlier != config:
            sys.exit("seed_sweep: %s was a sweep of %s; give another --out" % (args.out, json.dumps(earlier)))
    else:
        with open(config_path, "w") as f:
            json.dump(config, f)

    results = load_results(args.out, seeds)
    todo = [seed for seed in seeds if seed not in results]
    print("seed_sweep: %d seeds, %d done, %d to run, %d at a time, %s"
          % (len(seeds), len(results), len(todo), args.jobs, budget_text(args.minutes)), flush=True)

    running = {}  # slot -> (seed, process, started)
    free_slots = list(range(args.jobs))
    last_progress = time.time()
    try:
        while todo or running:
            while todo and free_slots:
                slot = free_slots.pop(0)
                seed = todo.pop(0)
                seed_dir = os.path.join(args.out, "seed_%d" % seed)
                port = str(args.base_port + 100 * slot)
                if os.path.exists(os.path.join(seed_dir, "run.ckpt")):
                    # An interrupted run goes on from its last checkpoint (its budget counts the
                    # time before the interruption); on this slot's ports.
                    command = [args.tool, "--resume", seed_dir, "--port", port]
                    how = "resumed"
                else:
                    shutil.rmtree(seed_dir, ignore_errors=True)  # killed before its first checkpoint
                    os.makedirs(seed_dir)
                    command = [args.tool, "--race-script", os.path.join(REPO, "scripts/torcs_race.sh"),
                               "--driver-dir", args.driver_dir, "--seed", str(seed), "--minutes", str(args.minutes),
                               "--episodes", "1000000", "--threads", "1", "--port", port, "--out", seed_dir] + extra
                    how = "started"
                log = open(os.path.join(seed_dir, "log.txt"), "a")
                running[slot] = (seed, subprocess.Popen(command, stdout=log, stderr=subprocess.STDOUT), time.time())
                print("seed %d: %s on port %s" % (seed, how, port), flush=True)
            time.sleep(1.0)
            for slot, (seed, process, started) in list(running.items()):
                if process.poll() is None:
                    continue
                del running[slot]
                free_slots.append(slot)
                result_path = os.path.join(args.out, "seed_%d" % seed, "result.json")
                if process.returncode != 0 or not os.path.exists(result_path):
                    print("seed %d: FAILED (exit %d): %s" % (seed, process.returncode,
                                                           last_line(os.path.join(args.out, "seed_%d" % seed, "log.txt"))),
                          flush=True)
                    continue
                with open(result_path) as f:
                    results[seed] = json.load(f)
                p = seed_summary(results[seed])
                first = p["first_lap"]
                print("seed %d: done in %.0f s, %d episodes, first lap %s, chosen aggregate passes %s" % (
                    seed, time.time() - started, p["episodes"],
                    "after episode %d (%.1f s)" % (first["episode"], first["wall_time"]) if first else "none",
                    ", ".join(TRACK_NAMES[t] for t in TRACKS if p.get("passes_" + TRACK_NAMES[t])) or "nothing"),
                    flush=True)
            if running and time.time() - last_progress >= args.progress_every:
                last_progress = time.time()
                for slot, (seed, _, _) in sorted(running.items()):
                    print("seed %d: %s" % (seed, last_line(os.path.join(args.out, "seed_%d" % seed, "log.txt"))[:110]),
                          flush=True)
    except KeyboardInterrupt:
        for _, process, _ in running.values():
            process.terminate()
        for _, process, _ in running.values():
            process.wait()
        sys.exit("seed_sweep: interrupted; the same command continues the sweep")

    print(write_summary(args.out, seeds, results, args.minutes, extra))
    failed = [s for s in seeds if s not in results]
    if failed:
        sys.exit("seed_sweep: seeds %s failed; the same command runs them again" % failed)


if __name__ == "__main__":
    main()
