#!/usr/bin/python3
"""The paper's experiments on the paper's terms, as one resumable command.

  scripts/paper_experiments.py --out out/paper [--parts arm,fig8,table5,tables46,ratio] [--jobs 2]
                               [--fig8-minutes 15] [--wraps 3] [--plan]

Every TORCS run but the `defaults_*` rows starts from `--paper` (config/paper.yaml: plain DDPG
members, the paper's affine brake and episode end, one race the members take turns on, the latest
lapping check kept); DDPG is `--paper --members 1 --subsample-ratio 1`.

- fig8:     BAMDDPG N = 3 against DDPG, 5 seeds, --episodes 6000 under a cap of --fig8-minutes of
            wall time: the comparison is made at the largest episode count every run of the pair
            reached (read off each run's learning curve, so it is the run of that many episodes).
            The same with the package's defaults as a second pair.
- table5:   N = 1 (DDPG), 3, 5, 10, 15, 20, 30 and N = 15, 20, 30 with a 1 000 000 buffer, 3 seeds,
            each for --wraps x 100000 environment steps (`step_budget`: the 100000 buffer wraps that
            often, the same on any load); the final ensemble drives 5000 steps of Aalborg, CG1, CG2.
- tables46: the final ensembles (no keep rule) of fig8's BAMDDPG runs, every subpolicy and the
            aggregate on each track (their first lap is the paper's one-lap drive).
- ratio:    m/n = 0.1, 0.25, 0.5, 1.0 for N = 3, 5 seeds, the table5 step budget.
- arm:      section 4.1.2: one environment per member, 333 rounds of 3 (999 episodes), against
            DDPG for 1000 episodes, 10 seeds: Table 1 and Fig. 5.

Every TORCS run is one seed of a seed sweep (scripts/seed_sweep.py), so a finished run is skipped,
an interrupted one resumes from its checkpoint and the command can be continued in several
sittings. JOBS runs at a time, one worker thread each; OUT/runs.csv logs each run's start, end and
the load average it started under. Writes OUT/results.md (scripts/paper_report.py) and its plots.
--plan lists the runs still to do and their budgets without running anything.
"""
import argparse
import csv
import os
import subprocess
import sys
import threading
import time

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(HERE)
sys.path.insert(0, HERE)
import paper_report  # noqa: E402
import seed_sweep  # noqa: E402

PAPER = ["--paper"]
DDPG = ["--members", "1", "--subsample-ratio", "1"]
REPLAY_1M = ["--replay", "1000000"]
# configuration: (flags, budget family); "episodes": fig8's, "steps": table5's.
TORCS = {
    "paper_bamddpg": (PAPER, "episodes"),
    "paper_ddpg": (PAPER + DDPG, "episodes"),
    "defaults_bamddpg": ([], "episodes"),
    "defaults_ddpg": (DDPG + ["--envs", "1"], "episodes"),
    "n1": (PAPER + DDPG, "steps"),
    "n3": (PAPER, "steps"),
    "n5": (PAPER + ["--members", "5"], "steps"),
    "n10": (PAPER + ["--members", "10"], "steps"),
    "n15": (PAPER + ["--members", "15"], "steps"),
    "n20": (PAPER + ["--members", "20"], "steps"),
    "n30": (PAPER + ["--members", "30"], "steps"),
    "n15_replay_1m": (PAPER + ["--members", "15"] + REPLAY_1M, "steps"),
    "n20_replay_1m": (PAPER + ["--members", "20"] + REPLAY_1M, "steps"),
    "n30_replay_1m": (PAPER + ["--members", "30"] + REPLAY_1M, "steps"),
    "ratio_0.1": (PAPER + ["--subsample-ratio", "0.1"], "steps"),
    "ratio_0.25": (PAPER + ["--subsample-ratio", "0.25"], "steps"),
    "ratio_1": (PAPER + ["--subsample-ratio", "1"], "steps"),
}
# part: (configurations, seeds)
PARTS = {
    "fig8": (["paper_bamddpg", "paper_ddpg", "defaults_bamddpg", "defaults_ddpg"], 5),
    "table5": (["n1", "n3", "n5", "n10", "n15", "n20", "n30", "n15_replay_1m", "n20_replay_1m", "n30_replay_1m"], 3),
    "tables46": (["paper_bamddpg"], 5),
    "ratio": (["ratio_0.1", "ratio_0.25", "n3", "ratio_1"], 5),
}
ARM = {  # configuration: flags (the arm's settings are plain DDPG already)
    "arm_bamddpg": ["--members", "3", "--envs", "3", "--episodes", "333"],
    "arm_ddpg": DDPG + ["--episodes", "1000"],
}
ARM_SEEDS = 10
STEPS_CAP_MINUTES = 60  # a safety cap on the step-budget runs, reported where it cut one
EPISODES = 6000  # the paper's


def log(text):
    print(time.strftime("%H:%M:%S ") + text, flush=True)


def budget(args, family):
    """(minutes, extra flags) of a budget family."""
    if family == "episodes":
        return args.fig8_minutes, ["--episodes", str(EPISODES)]
    return STEPS_CAP_MINUTES, ["--episodes", str(EPISODES), "--step-budget", str(args.wraps * 100000)]


def runs_to_do(args, parts):
    """The (kind, configuration, seed) runs the parts need that have not finished."""
    todo = []
    if "arm" in parts:
        todo += [("arm", n, s) for s in range(1, ARM_SEEDS + 1) for n in ARM
                 if not os.path.exists(os.path.join(args.out, "arm", n, "seed_%d" % s, "table1.json"))]
    wanted = {}
    for part in parts:
        names, seeds = PARTS.get(part, ([], 0))
        for name in names:
            wanted[name] = max(wanted.get(name, 0), seeds)
    for seed in range(1, max(wanted.values(), default=0) + 1):  # every configuration's first seed first
        todo += [("torcs", n, seed) for n, seeds in wanted.items() if seed <= seeds and
                 not os.path.exists(os.path.join(args.out, "torcs", n, "seed_%d" % seed, "result.json"))]
    return todo


def record(args, kind, name, seed, start, end, load):
    path = os.path.join(args.out, "runs.csv")
    new = not os.path.exists(path)
    with open(path, "a", newline="") as f:
        w = csv.writer(f)
        if new:
            w.writerow(["kind", "configuration", "seed", "start", "end", "seconds", "load_at_start"])
        w.writerow([kind, name, seed, time.strftime("%Y-%m-%dT%H:%M:%S", time.localtime(start)),
                    time.strftime("%Y-%m-%dT%H:%M:%S", time.localtime(end)), "%.0f" % (end - start), "%.2f" % load])


def arm_command(args, name, seed, out):
    tool = os.path.join(args.ws, "devel/lib/bamddpg/bamddpg_arm_experiment")
    if os.path.exists(os.path.join(out, "run.ckpt")):
        return [tool, "--resume", out]
    return [tool, "--seed", str(seed), "--threads", "1", "--eval-episodes", "100", "--quiet", "--out", out,
            "--force"] + ARM[name]


def torcs_command(args, name, seed, slot):
    flags, family = TORCS[name]
    minutes, extra = budget(args, family)
    return [sys.executable, os.path.join(HERE, "seed_sweep.py"), "--out", os.path.join(args.out, "torcs", name),
            "--seeds", str(seed), "--minutes", str(minutes), "--jobs", "1",
            "--base-port", str(args.base_port + 100 * slot), "--progress-every", "600",
            "--tool", os.path.join(args.ws, "devel/lib/bamddpg/bamddpg_torcs_experiment"),
            "--driver-dir", os.path.join(args.ws, "devel/lib/bamddpg/torcs_driver"), "--"] + flags + extra


def run_one(args, kind, name, seed, slot):
    start, load = time.time(), os.getloadavg()[0]
    if kind == "arm":
        out = os.path.join(args.out, "arm", name, "seed_%d" % seed)
        os.makedirs(out, exist_ok=True)
        command, log_path = arm_command(args, name, seed, out), os.path.join(out, "log.txt")
    else:
        command, log_path = torcs_command(args, name, seed, slot), os.path.join(args.out, "torcs_%s.log" % name)
    with open(log_path, "a") as f:
        subprocess.run(command, stdout=f, stderr=subprocess.STDOUT, check=True)
    record(args, kind, name, seed, start, time.time(), load)


def run_all(args, todo):
    """Runs `todo`, args.jobs at a time; returns the names of those that failed."""
    lock = threading.Lock()
    pending, failures = list(todo), []

    def worker(slot):
        while True:
            with lock:
                if not pending:
                    return
                kind, name, seed = pending.pop(0)
            log("start %s seed %d (slot %d)" % (name, seed, slot))
            try:
                run_one(args, kind, name, seed, slot)
                log("done  %s seed %d" % (name, seed))
            except (subprocess.CalledProcessError, OSError) as e:
                log("FAILED %s seed %d: %s" % (name, seed, e))
                with lock:
                    failures.append("%s seed %d" % (name, seed))

    threads = [threading.Thread(target=worker, args=(k,)) for k in range(args.jobs)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    return failures


def print_plan(args, todo):
    print("%d runs to do, %d at a time:" % (len(todo), args.jobs))
    for kind, name, seed in todo:
        if kind == "arm":
            print("  arm   %-18s seed %2d  %s" % (name, seed, " ".join(ARM[name])))
        else:
            flags, family = TORCS[name]
            minutes, extra = budget(args, family)
            print("  torcs %-18s seed %2d  %s, at most %g min" % (name, seed, " ".join(flags + extra), minutes))


def summarise_sweeps(args):
    """Each configuration's directory is a sweep of one-seed runs: its summary over all of them."""
    for name, (flags, family) in TORCS.items():
        out = os.path.join(args.out, "torcs", name)
        if not os.path.isdir(out):
            continue
        seeds = [seed for seed, _ in seed_sweep.seed_dirs(out)]
        minutes, extra = budget(args, family)
        seed_sweep.write_summary(out, seeds, seed_sweep.load_results(out, seeds), minutes, flags + extra)


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--out", required=True)
    parser.add_argument("--parts", default="arm,fig8,table5,tables46,ratio")
    parser.add_argument("--fig8-minutes", type=float, default=15.0, help="wall-time cap of each fig8 run")
    parser.add_argument("--wraps", type=int, default=3, help="table5 and ratio: steps = this x 100000")
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--base-port", type=int, default=3901)
    parser.add_argument("--ws", default=os.path.join(REPO, ".ws"), help="the catkin workspace with the tools")
    parser.add_argument("--plan", action="store_true", help="list the runs still to do, run nothing")
    args = parser.parse_args()
    parts = args.parts.split(",")
    unknown = [p for p in parts if p != "arm" and p not in PARTS]
    if unknown:
        parser.error("unknown parts %s (known: arm, %s)" % (unknown, ", ".join(PARTS)))
    todo = runs_to_do(args, parts)
    if args.plan:
        print_plan(args, todo)
        return
    os.makedirs(args.out, exist_ok=True)
    with open(os.path.join(args.out, "command.txt"), "a") as f:
        f.write(time.strftime("%Y-%m-%dT%H:%M:%S ") + " ".join(sys.argv) + "\n")
    log("paper_experiments: %d runs to do, %d at a time" % (len(todo), args.jobs))
    failures = run_all(args, todo)
    summarise_sweeps(args)
    paper_report.write(args.out, parts, {"fig8_minutes": args.fig8_minutes, "wraps": args.wraps,
                                         "episodes": EPISODES, "steps_cap_minutes": STEPS_CAP_MINUTES})
    if failures:
        sys.exit("paper_experiments: %d runs failed (%s); the same command runs them again" % (len(failures),
                                                                                              ", ".join(failures)))


if __name__ == "__main__":
    main()
