#!/usr/bin/python3
"""The paper's experiments with our tools, as one resumable command.

  scripts/paper_experiments.py --out out/paper [--budget 4] [--seeds 3] [--arm-seeds 10]
                               [--parts arm,fig8,table5,ratio] [--jobs 2]

- arm:    Fig. 5 (learning curves of BAMDDPG's three subpolicies against DDPG) and Table 1 over
          --arm-seeds seeds (our 100 evaluation episodes and the paper's 20), with the members
          taking turns in one environment and with one environment per member (section 4.1.2).
          The arm runs have no budget: 500 episodes (one environment per member: 167 rounds of 3).
- fig8:   TORCS, plain DDPG (1 member, m/n = 1) against BAMDDPG N = 3 with one race (members take
          turns) and with three (member k drives race k), same settings otherwise.
- table5: TORCS, N = 1, 3, 5, 10, 15, 20, 30, and N = 30 with a buffer grown with N (1 000 000).
- ratio:  TORCS, m/n in {0.1, 0.25, 0.5, 1.0} for N = 3.

Every TORCS run is a seed of a seed sweep (scripts/seed_sweep.py: --budget minutes of wall time,
then the Tables 4-6 drives of the kept and the last ensemble), so a finished run is skipped, an
interrupted one resumes from its checkpoint, and the command can be continued in several sittings.
JOBS runs at a time (one worker thread each). Writes OUT/results.md with every table and the
paper's figures beside ours, and the plots as OUT/*.png.
"""
import argparse
import json
import os
import statistics
import subprocess
import sys
import threading
import time

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(HERE)
sys.path.insert(0, HERE)
import seed_sweep  # noqa: E402

# The members take turns on one race, the latest passing check kept (the defaults until the
# default became three races with the most_members rule): how docs/results.md was measured, and
# the only set-up for ensembles of other sizes than three.
ONE_RACE = ["--envs", "1", "--keep-rule", "latest"]
TORCS = {  # configuration name: flags on the defaults
    "ddpg": ONE_RACE + ["--members", "1", "--subsample-ratio", "1"],
    "bamddpg": ONE_RACE,
    "bamddpg_3_races": ["--envs", "3", "--keep-rule", "latest"],
    "n5": ONE_RACE + ["--members", "5"],
    "n10": ONE_RACE + ["--members", "10"],
    "n15": ONE_RACE + ["--members", "15"],
    "n20": ONE_RACE + ["--members", "20"],
    "n30": ONE_RACE + ["--members", "30"],
    "n30_replay_1m": ONE_RACE + ["--members", "30", "--replay", "1000000"],
    "ratio_0.1": ONE_RACE + ["--subsample-ratio", "0.1"],
    "ratio_0.25": ONE_RACE + ["--subsample-ratio", "0.25"],
    "ratio_1": ONE_RACE + ["--subsample-ratio", "1"],
}
PARTS = {
    "fig8": ["ddpg", "bamddpg", "bamddpg_3_races"],
    "table5": ["ddpg", "bamddpg", "n5", "n10", "n15", "n20", "n30", "n30_replay_1m"],
    "ratio": ["ratio_0.1", "ratio_0.25", "bamddpg", "ratio_1"],
}
TABLE5_N = {"ddpg": "1 (DDPG)", "bamddpg": "3", "n5": "5", "n10": "10", "n15": "15", "n20": "20", "n30": "30",
            "n30_replay_1m": "30, buffer 1 000 000"}
RATIO = {"ratio_0.1": "0.1", "ratio_0.25": "0.25", "bamddpg": "0.5", "ratio_1": "1.0"}
ARM = {  # configuration name: flags
    "arm_ddpg": ["--members", "1", "--subsample-ratio", "1", "--episodes", "500"],
    "arm_bamddpg": ["--members", "3", "--episodes", "500"],
    "arm_bamddpg_3_envs": ["--members", "3", "--envs", "3", "--episodes", "167"],
}
PAPER_TABLE1 = [("subpolicy 1", 720.69), ("subpolicy 2", 538.28), ("subpolicy 3", 463.98), ("aggregated", 829.17)]
PAPER_TABLE5 = {"3": (22.84, 5000, 331086.10, "yes / yes / yes"), "5": (24.40, 5000, 360804.43, "yes / yes / yes"),
                "10": (24.16, 5000, 303678.65, "yes / yes / yes"), "15": (22.09, 771, 47121.87, "yes / no / yes"),
                "20": (20.49, 567, 34343.05, "yes / no / yes"), "30": (21.74, 1541, 97146.37, "yes / no / yes")}
TRACKS = seed_sweep.TRACKS


def log(text):
    print(time.strftime("%H:%M:%S ") + text, flush=True)


def run_jobs(jobs, slots):
    """Runs the (name, function(slot)) jobs, `slots` at a time."""
    lock = threading.Lock()
    pending = list(jobs)
    failures = []

    def worker(slot):
        while True:
            with lock:
                if not pending:
                    return
                name, job = pending.pop(0)
            log("start %s (slot %d)" % (name, slot))
            try:
                job(slot)
                log("done  %s" % name)
            except (subprocess.CalledProcessError, OSError) as e:
                log("FAILED %s: %s" % (name, e))
                with lock:
                    failures.append(name)

    threads = [threading.Thread(target=worker, args=(k,)) for k in range(slots)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    return failures


def arm_job(args, name, seed):
    def job(slot):
        out = os.path.join(args.out, "arm", name, "seed_%d" % seed)
        if os.path.exists(os.path.join(out, "table1.json")):
            return
        tool = os.path.join(args.ws, "devel/lib/bamddpg/bamddpg_arm_experiment")
        if os.path.exists(os.path.join(out, "run.ckpt")):
            command = [tool, "--resume", out]
        else:
            command = [tool, "--seed", str(seed), "--threads", "1", "--eval-episodes", "100", "--quiet", "--out", out,
                       "--force"] + ARM[name]
        os.makedirs(out, exist_ok=True)
        with open(os.path.join(out, "log.txt"), "a") as f:
            subprocess.run(command, stdout=f, stderr=subprocess.STDOUT, check=True)
    return job


def torcs_job(args, name, seed):
    def job(slot):
        command = [sys.executable, os.path.join(HERE, "seed_sweep.py"), "--out", os.path.join(args.out, "torcs", name),
                   "--seeds", str(seed), "--minutes", str(args.budget), "--jobs", "1",
                   "--base-port", str(args.base_port + 100 * slot), "--progress-every", "600",
                   "--tool", os.path.join(args.ws, "devel/lib/bamddpg/bamddpg_torcs_experiment"),
                   "--driver-dir", os.path.join(args.ws, "devel/lib/bamddpg/torcs_driver"), "--"] + TORCS[name]
        with open(os.path.join(args.out, "torcs_%s.log" % name), "a") as f:
            subprocess.run(command, stdout=f, stderr=subprocess.STDOUT, check=True)
    return job


def mean_std(values):
    values = [v for v in values if v is not None]
    if not values:
        return "-"
    if len(values) == 1:
        return "%.0f" % values[0]
    return "%.0f +- %.0f" % (statistics.mean(values), statistics.stdev(values))


def torcs_results(args, name):
    results = []
    for seed in range(1, args.seeds + 1):
        path = os.path.join(args.out, "torcs", name, "seed_%d" % seed, "result.json")
        if os.path.exists(path):
            with open(path) as f:
                results.append(json.load(f))
    return results


def chosen(result):
    return result.get("best") or result.get("last")


def aggregate_row(table, track):
    rows = [r for r in table or [] if r["track"] == track and r["policy"] == "aggregated"]
    return rows[0] if rows else None


def lap_times(results):
    """Each seed's wall time to its first lap-completing policy, sorted; inf for a seed that never lapped."""
    return sorted([r["first_lap"]["wall_time"] if r.get("first_lap") else float("inf") for r in results])


def show_time(args, t):
    return "> %.0f (budget)" % (60.0 * args.budget) if t is None or t == float("inf") else "%.0f" % t


def fig8_section(args):
    lines = ["## Fig. 8: BAMDDPG against DDPG on TORCS", "",
             "Time and episodes to the first lap-completing policy (the aggregate for BAMDDPG) within the budget "
             "of %g minutes per run, %d seeds." % (args.budget, args.seeds), "",
             "| configuration | seeds lapping | median / worst wall time to the first lap (s) | median episodes to it |",
             "| --- | ---: | ---: | ---: |"]
    medians = {}
    for name, label in [("ddpg", "DDPG (1 member, m/n = 1)"), ("bamddpg", "BAMDDPG N = 3, members take turns"),
                        ("bamddpg_3_races", "BAMDDPG N = 3, one race per member")]:
        results = torcs_results(args, name)
        firsts = [r["first_lap"] for r in results if r.get("first_lap")]
        times = lap_times(results)  # a seed that never lapped counts as longer than the budget
        median = statistics.median(times) if times else None
        medians[name] = median
        episodes = [f["episode"] for f in firsts]
        lines.append("| %s | %d of %d | %s / %s | %s |" % (label, len(firsts), len(results), show_time(args, median),
                                                       show_time(args, times[-1] if times else None),
                                                       "%.0f" % statistics.median(episodes) if episodes else "-"))
    lines.append("")
    for name in ("bamddpg", "bamddpg_3_races"):
        a, b = medians.get("ddpg"), medians.get(name)
        if a and b and a != float("inf") and b != float("inf"):
            lines.append("- %s: median time to the first lap %.1f %% %s than DDPG's (the paper: 56.7 %% less, "
                         "22.84 h against 52.77 h for 6000 episodes)." % (name, abs(100.0 * (1 - b / a)),
                                                                           "less" if b < a else "more"))
        else:
            lines.append("- %s against DDPG: no ratio (a median beyond the budget)." % name)
    lines += ["", "![Fig. 8: return against episodes and wall time](fig8.png)", ""]
    return lines


def policy_table(args, names, labels, title, paper=None):
    lines = ["| %s | seeds | lapping within the budget | median time to the first lap (s) | aggregate's steps "
             "driven (Aalborg) | total reward (Aalborg) | pass Aalborg / CG1 / CG2 (seeds) |" % title,
             "| --- | ---: | ---: | ---: | ---: | ---: | --- |"]
    for name in names:
        results = torcs_results(args, name)
        times = lap_times(results)
        steps, rewards, passes = [], [], []
        for r in results:
            agg = aggregate_row(chosen(r), "road/aalborg")
            steps.append(agg["steps"] if agg else None)
            rewards.append(agg["total_reward"] if agg else None)
        for track in TRACKS:
            passes.append(sum(1 for r in results if (aggregate_row(chosen(r), track) or {}).get("pass")))
        lines.append("| %s | %d | %d | %s | %s | %s | %s |" % (
            labels[name], len(results), sum(1 for t in times if t != float("inf")),
            show_time(args, statistics.median(times)) if times else "-", mean_std(steps), mean_std(rewards),
            " / ".join(str(p) for p in passes)))
    if paper:
        lines += ["", "The paper's Table 5 (one run each, 6000 episodes):", "",
                  "| subpolicies | training time (h) | total steps | total reward | pass Aalborg / CG1 / CG2 |",
                  "| --- | ---: | ---: | ---: | --- |"]
        for n, (hours, steps, reward, passes) in paper.items():
            lines.append("| %s | %.2f | %d | %.2f | %s |" % (n, hours, steps, reward, passes))
    return lines + [""]


def arm_section(args):
    lines = ["## The arm: Table 1 and Fig. 5", "",
             "%d seeds; each policy on the same evaluation episodes without noise. Mean +- std over the seeds "
             "of the total reward and of the successes." % args.arm_seeds, ""]
    for episodes, suffix in ((100, ""), (20, "_20")):
        lines += ["### %d evaluation episodes%s" % (episodes, " (the paper's number)" if episodes == 20 else ""), "",
                  "| configuration | policy | total reward | successes |", "| --- | --- | ---: | ---: |"]
        for name, label in [("arm_bamddpg", "BAMDDPG, members take turns"),
                            ("arm_bamddpg_3_envs", "BAMDDPG, one environment per member"), ("arm_ddpg", "DDPG")]:
            per_policy = {}
            for seed in range(1, args.arm_seeds + 1):
                path = os.path.join(args.out, "arm", name, "seed_%d" % seed, "table1%s.json" % suffix)
                if not os.path.exists(path):
                    continue
                with open(path) as f:
                    for p in json.load(f)["policies"]:
                        per_policy.setdefault(p["name"], []).append(p)
            for policy, rows in per_policy.items():
                rewards = [p["total_reward"] for p in rows]
                successes = [p["successes"] for p in rows]
                fmt = lambda v: "%.1f +- %.1f" % (statistics.mean(v), statistics.stdev(v)) if len(v) > 1 else "%.1f" % v[0]
                lines.append("| %s (%d seeds) | %s | %s | %s |" % (label, len(rows), policy, fmt(rewards), fmt(successes)))
        lines.append("")
    lines += ["The paper's Table 1 (20 episodes, one run): " + ", ".join("%s %.2f" % p for p in PAPER_TABLE1) + ".", "",
              "![Fig. 5: the subpolicies of BAMDDPG against DDPG](fig5.png)", ""]
    return lines


def plot(args, out, groups, by_member=False):
    existing = [(label, path) for label, path in groups if os.path.isdir(path)]
    if not existing:
        return
    command = ["/usr/bin/python3", os.path.join(HERE, "plot_runs.py"), "--out", os.path.join(args.out, out), "--compare"]
    command += ["%s=%s" % (label, path) for label, path in existing]
    if by_member:
        command.append("--by-member")
    subprocess.run(command, check=True, stdout=subprocess.DEVNULL)


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--out", required=True)
    parser.add_argument("--budget", type=float, default=4.0,
                        help="minutes of wall time per TORCS run (4: the whole set in about 2 hours here)")
    parser.add_argument("--seeds", type=int, default=3, help="seeds per TORCS configuration")
    parser.add_argument("--arm-seeds", type=int, default=10)
    parser.add_argument("--parts", default="arm,fig8,table5,ratio")
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--base-port", type=int, default=3901)
    parser.add_argument("--ws", default=os.path.join(REPO, ".ws"), help="the catkin workspace with the tools")
    args = parser.parse_args()
    parts = args.parts.split(",")
    unknown = [p for p in parts if p != "arm" and p not in PARTS]
    if unknown:
        parser.error("unknown parts %s" % unknown)
    os.makedirs(args.out, exist_ok=True)
    with open(os.path.join(args.out, "command.txt"), "a") as f:
        f.write(" ".join(sys.argv) + "\n")

    jobs = []
    if "arm" in parts:
        jobs += [("%s seed %d" % (n, s), arm_job(args, n, s)) for n in ARM for s in range(1, args.arm_seeds + 1)]
    names = []
    for part in parts:
        for name in PARTS.get(part, []):
            if name not in names:
                names.append(name)
    for seed in range(1, args.seeds + 1):  # seeds outermost: every configuration gets its first seed first
        jobs += [("%s seed %d" % (n, seed), torcs_job(args, n, seed)) for n in names
                 if not os.path.exists(os.path.join(args.out, "torcs", n, "seed_%d" % seed, "result.json"))]
    log("paper_experiments: %d runs to do, %d at a time" % (len(jobs), args.jobs))
    failures = run_jobs(jobs, args.jobs)
    # Each run was a one-seed sweep into its configuration's directory: summarise all its seeds.
    seeds = list(range(1, args.seeds + 1))
    for name in names:
        out = os.path.join(args.out, "torcs", name)
        if os.path.isdir(out):
            seed_sweep.write_summary(out, seeds, seed_sweep.load_results(out, seeds), args.budget, TORCS[name])

    lines = ["# The paper's experiments, reproduced with this package's tools", "",
             "Made by `%s`." % " ".join(["scripts/paper_experiments.py"] + sys.argv[1:]), ""]
    if "arm" in parts:
        plot(args, "fig5.png", [("BAMDDPG", os.path.join(args.out, "arm", "arm_bamddpg")),
                                ("DDPG", os.path.join(args.out, "arm", "arm_ddpg"))], by_member=True)
        lines += arm_section(args)
    if "fig8" in parts:
        plot(args, "fig8.png", [("DDPG", os.path.join(args.out, "torcs", "ddpg")),
                                ("BAMDDPG", os.path.join(args.out, "torcs", "bamddpg")),
                                ("BAMDDPG 3 races", os.path.join(args.out, "torcs", "bamddpg_3_races"))])
        lines += fig8_section(args)
    if "table5" in parts:
        lines += ["## Table 5: the number of subpolicies", ""]
        lines += policy_table(args, PARTS["table5"], TABLE5_N, "subpolicies N", PAPER_TABLE5)
    if "ratio" in parts:
        lines += ["## m of m-out-of-n (N = 3)", ""]
        lines += policy_table(args, PARTS["ratio"], RATIO, "m/n")
    text = "\n".join(lines) + "\n"
    with open(os.path.join(args.out, "results.md"), "w") as f:
        f.write(text)
    print(text)
    if failures:
        sys.exit("paper_experiments: %d runs failed (%s); the same command runs them again" % (len(failures),
                                                                                              ", ".join(failures)))


if __name__ == "__main__":
    main()
