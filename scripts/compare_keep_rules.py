#!/usr/bin/python3
"""Which lap check's ensemble should a run keep? Replays the keep rules on a finished seed sweep
that kept every check's actors (bamddpg_torcs_experiment --keep-checks, and --keep-rule
most_members so that each check also knows how many subpolicies lapped alone), evaluates each
rule's pick as the sweep evaluates its chosen ensemble (Tables 4-6: every policy, 5000 steps, on
Aalborg, CG1 and CG2), and prints per rule how many seeds reach the issue's targets.

  scripts/compare_keep_rules.py SWEEP_DIR [--jobs 2] [--base-port 3801] [--tool FILE] [--driver-dir DIR]

A pick already evaluated (the run's best or last, or an earlier call's table) is not driven again.
Writes SWEEP_DIR/keep_rules.md and keep_rules.json.
"""
import argparse
import csv
import json
import os
import subprocess
import sys
import threading

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import seed_sweep  # noqa: E402  (the sweep's own summary of one table)

RULES = ["fastest", "latest", "most_members", "end of run"]


def read_checks(seed_dir):
    with open(os.path.join(seed_dir, "lap_checks.csv")) as f:
        rows = list(csv.DictReader(f))
    return [{"episode": int(r["episode"]), "passed": r["passed"] == "1", "steps": float(r["steps"]),
             "members_passed": int(r.get("members_passed") or 0)} for r in rows]


def pick(rule, checks, episodes):
    """The episode of the check the rule keeps (None: no check passed)."""
    if rule == "end of run":
        return episodes
    best = None
    for c in checks:
        if not c["passed"]:
            continue
        if best is None or (rule == "fastest" and c["steps"] < best["steps"]) or rule == "latest" or (
                rule == "most_members" and c["members_passed"] >= best["members_passed"]):
            best = c
    return best["episode"] if best else None


def table_for(seed_dir, result, episode):
    """The drives of the ensemble after `episode` when they exist already, else None."""
    if episode == result["episodes"] and result.get("last"):
        return result["last"]
    if episode == result.get("best_check") and result.get("best"):
        return result["best"]
    path = os.path.join(seed_dir, "checks", "actors_%d" % episode, "table4.json")
    if os.path.exists(path):
        with open(path) as f:
            return json.load(f)
    return None


def evaluate(tool, driver_dir, seed_dir, episode, port):
    ckpt = os.path.join(seed_dir, "checks", "actors_%d.ckpt" % episode)
    log = os.path.join(seed_dir, "checks", "actors_%d.log" % episode)
    with open(log, "w") as out:
        subprocess.run([tool, "--race-script", os.path.join(HERE, "torcs_race.sh"), "--driver-dir", driver_dir,
                        "--port", str(port), "--evaluate", ckpt], stdout=out, stderr=subprocess.STDOUT, check=True)


def summary_of(table):
    """The issue's per-seed targets for one evaluated ensemble, as the sweep computes them."""
    s = seed_sweep.seed_summary({"seed": 0, "episodes": 0, "total_steps": 0, "first_lap": None,
                                 "lap_checks": [], "best": table, "last": table})
    return {"aalborg": s.get("passes_Aalborg", False), "cg1": s.get("passes_CG1", False),
            "cg2": s.get("passes_CG2", False), "beats": s.get("aggregate_beats_subpolicies", False),
            "all_members": s.get("all_members_learn", False)}


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("sweep")
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--base-port", type=int, default=3801)
    parser.add_argument("--tool", default=os.path.join(os.path.dirname(HERE), ".ws/devel/lib/bamddpg/bamddpg_torcs_experiment"))
    parser.add_argument("--driver-dir", default=os.path.join(os.path.dirname(HERE), ".ws/devel/lib/bamddpg/torcs_driver"))
    args = parser.parse_args()

    dirs = dict(seed_sweep.seed_dirs(args.sweep))
    picks, missing = {}, []
    for seed, seed_dir in dirs.items():
        result_path = os.path.join(seed_dir, "result.json")
        if not os.path.exists(result_path):
            continue
        with open(result_path) as f:
            result = json.load(f)
        checks = read_checks(seed_dir)
        for rule in RULES:
            episode = pick(rule, checks, result["episodes"])
            picks[(seed, rule)] = episode
            if episode is not None and table_for(seed_dir, result, episode) is None and (seed, episode) not in missing:
                missing.append((seed, episode))

    print("compare_keep_rules: %d picks to drive" % len(missing), flush=True)
    lock = threading.Lock()

    def worker(slot):
        while True:
            with lock:
                if not missing:
                    return
                seed, episode = missing.pop(0)
            print("  seed %d: driving the check after %d episodes" % (seed, episode), flush=True)
            evaluate(args.tool, args.driver_dir, dirs[seed], episode, args.base_port + 100 * slot)

    threads = [threading.Thread(target=worker, args=(k,)) for k in range(args.jobs)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()

    rows = {}
    for (seed, rule), episode in picks.items():
        seed_dir = dirs[seed]
        with open(os.path.join(seed_dir, "result.json")) as f:
            result = json.load(f)
        table = table_for(seed_dir, result, episode) if episode is not None else None
        rows[(seed, rule)] = dict(episode=episode, **(summary_of(table) if table else {}))
    n = len({seed for seed, _ in rows})
    lines = ["# Keep rules replayed on %s (%d seeds)" % (args.sweep, n), "",
             "| rule | passes Aalborg | CG1 | CG2 | CG1 and CG2 | aggregate >= best subpolicy | every subpolicy passes and aggregate >= best |",
             "| --- | ---: | ---: | ---: | ---: | ---: | ---: |"]
    totals = {}
    for rule in RULES:
        mine = [rows[k] for k in rows if k[1] == rule]
        count = lambda key: sum(1 for r in mine if r.get(key))
        totals[rule] = {key: count(key) for key in ("aalborg", "cg1", "cg2", "beats", "all_members")}
        totals[rule]["cg1_and_cg2"] = sum(1 for r in mine if r.get("cg1") and r.get("cg2"))
        t = totals[rule]
        lines.append("| %s | %d | %d | %d | %d | %d | %d |" % (rule, t["aalborg"], t["cg1"], t["cg2"], t["cg1_and_cg2"],
                                                           t["beats"], t["all_members"]))
    lines += ["", "Picks (episode of the kept check) per seed:", "",
              "| seed | " + " | ".join(RULES) + " |", "| ---: |" + " ---: |" * len(RULES)]
    for seed in sorted({s for s, _ in rows}):
        lines.append("| %d | %s |" % (seed, " | ".join(str(rows[(seed, r)]["episode"]) for r in RULES)))
    text = "\n".join(lines) + "\n"
    with open(os.path.join(args.sweep, "keep_rules.md"), "w") as f:
        f.write(text)
    with open(os.path.join(args.sweep, "keep_rules.json"), "w") as f:
        json.dump({"totals": totals, "per_seed": {"%d %s" % k: v for k, v in rows.items()}}, f, indent=1)
    print(text)


if __name__ == "__main__":
    main()
