#!/usr/bin/python3
"""TORCS learning throughput: the default training (config/train_torcs.yaml: 3 members, 3 races,
128-128 networks, action repeat 4) for a fixed number of episodes from a fixed seed, in one process
(bamddpg_torcs_experiment) and over ROS (train_torcs.launch: bridges and trainer_node), twice:
with the bridges as nodes of their own (`ros_`) and inside trainer_node (`bridges_in_trainer:=true`,
`ros_in_trainer_`), without lap checks or evaluation. Prints `key: value` lines: the learning
steps per second of each and their ratio to the in-process run, where the training loop's wall
time went (TrainingRun's time_breakdown.txt), and whether each ROS run learnt exactly what the
in-process run did.

  scripts/bench_torcs_learning.py [--episodes 100] [--seed 1] [--skip-ros] [--skip-in-process]
                                  [--perf] [--ws DIR] [--port 3701]

--perf runs both trainings under `perf sched record` (Debian's linux-perf, as root) and adds the
CPU seconds of each process kind: torcs-bin, the race launcher's commands, the training loop's
thread, the environment threads and the update workers, over ROS the bridges, the trainer's loop
and roscpp threads and the master with roslaunch, and the idle share of the cores.
Training is deterministic: the same seed and settings always take the same number of steps.
"""
import argparse
import os
import shutil
import subprocess
import sys
import tempfile

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
CURVE_KEY_COLUMNS = 6  # episode, env, member, steps, return, success


def read_key_values(path):
    values = {}
    with open(path) as f:
        for line in f:
            key, _, value = line.partition(":")
            if value:
                values[key.strip()] = value.strip()
    return values


def curve(path):
    with open(path) as f:
        return [",".join(line.rstrip("\n").split(",")[:CURVE_KEY_COLUMNS]) for line in f][1:]


def print_run(prefix, rate_key, breakdown):
    print(f"{rate_key}: {breakdown['steps_per_s']}")
    for key, value in breakdown.items():
        if key != "steps_per_s":
            print(f"{prefix}{key}: {value}")


def in_process_command(args, out):
    lib = os.path.join(args.ws, "devel", "lib", "bamddpg")
    return [os.path.join(lib, "bamddpg_torcs_experiment"), "--race-script", os.path.join(REPO, "scripts", "torcs_race.sh"),
            "--driver-dir", os.path.join(lib, "torcs_driver"), "--episodes", str(args.episodes), "--check-every", "0",
            "--no-eval", "--seed", str(args.seed), "--port", str(args.port), "--out", out, "--force"]


# Process names in `perf sched timehist -s`, by kind. The threads of the training process carry
# names of their own (UpdateScheduler and LockstepThreads name theirs).
def cpu_kind(comm):
    if comm == "torcs-bin":  # the race zygotes and the races they fork
        return "torcs_bin"
    if comm.startswith("bamddpg_update"):
        return "update_workers"
    if comm.startswith("bamddpg_env"):
        return "environment_threads"
    if comm.startswith("bamddpg_torcs_e"):
        return "training_loop"
    if comm.startswith("torcs_bridge"):  # the bridges over ROS (each its link, spinners and roscpp threads)
        return "bridges"
    if comm.startswith("trainer_node"):  # over ROS: the training loop and roscpp's threads
        return "trainer_loop_and_ros"
    if comm in ("rosmaster", "roslaunch", "rosout", "python3"):
        return "ros_master_and_launch"
    if comm in ("bash", "rm", "mkdir", "ln", "cp", "timeout", "stat", "mktemp", "setsid", "cat", "sh", "sleep"):
        return "race_launcher"
    return "other"


KINDS_ALWAYS_PRINTED = ("torcs_bin", "update_workers", "other")


def perf_cpu(data, wall_s, prefix):
    summary = subprocess.run(["perf", "sched", "timehist", "-i", data, "-s"], check=True, capture_output=True,
                             text=True).stdout
    seconds = {}
    idle = None
    for line in summary.splitlines():
        fields = line.split()
        if len(fields) >= 4 and "[" in fields[0] and fields[0].endswith("]"):
            comm = fields[0][:fields[0].rindex("[")]
            try:
                seconds[cpu_kind(comm)] = seconds.get(cpu_kind(comm), 0.0) + float(fields[3]) / 1000.0
            except ValueError:
                continue
        if line.strip().startswith("CPU") and "idle for" in line:
            idle = (idle or 0.0) + float(line.split("idle for")[1].split()[0]) / 1000.0
    for kind in ("torcs_bin", "race_launcher", "training_loop", "environment_threads", "update_workers", "bridges",
                 "trainer_loop_and_ros", "ros_master_and_launch", "other"):
        if kind in seconds or kind in KINDS_ALWAYS_PRINTED:
            print(f"{prefix}cpu_s_{kind}: {seconds.get(kind, 0.0):.2f}")
    if idle is not None:
        print(f"{prefix}cpu_idle_share: {idle / (wall_s * os.cpu_count()):.4f}")


def run_in_process(args, work):
    out = os.path.join(work, "in_process")
    command = in_process_command(args, out)
    data = os.path.join(work, "perf_sched.data")
    if args.perf:
        command = ["perf", "sched", "record", "-o", data, "--"] + command
    with open(os.path.join(work, "in_process.log"), "w") as log:
        subprocess.run(command, check=True, stdout=log, stderr=subprocess.STDOUT)
    breakdown = read_key_values(os.path.join(out, "time_breakdown.txt"))
    print_run("in_process_", "torcs_learning_steps_per_s", breakdown)
    if args.perf:
        perf_cpu(data, float(breakdown["wall_s"]), "in_process_")
    return out, float(breakdown["steps_per_s"])


LAUNCH = """<launch>
  <include file="$(find bamddpg)/launch/train_torcs.launch">
    <arg name="episodes" value="{episodes}"/><arg name="seed" value="{seed}"/><arg name="evaluate" value="false"/>
    <arg name="force" value="true"/><arg name="out" value="{out}"/><arg name="port" value="{port}"/>
    <arg name="diagnostics" value="false"/><arg name="bridges_in_trainer" value="{in_trainer}"/>
  </include>
  <param name="/trainer/check_every" value="0"/>
</launch>
"""


def run_ros(args, work, in_trainer):
    name = "ros_in_trainer" if in_trainer else "ros"
    out = os.path.join(work, name)
    launch = os.path.join(work, name + ".launch")
    with open(launch, "w") as f:
        f.write(LAUNCH.format(episodes=args.episodes, seed=args.seed, out=out, port=args.port + 50,
                              in_trainer="true" if in_trainer else "false"))
    env = dict(os.environ)
    env["PATH"] = "/usr/bin:" + env.get("PATH", "")
    env["ROS_HOME"] = os.path.join(work, "ros_home")
    setup = os.path.join(args.ws, "devel", "setup.bash")
    data = os.path.join(work, f"perf_sched_{name}.data")
    perf = f'perf sched record -o "{data}" -- ' if args.perf else ""
    with open(os.path.join(work, name + ".log"), "w") as log:
        subprocess.run(["bash", "-c", f'source "{setup}" && exec {perf}roslaunch "{launch}"'], check=True, env=env,
                       stdout=log, stderr=subprocess.STDOUT, timeout=3600)
    path = os.path.join(out, "time_breakdown.txt")
    if not os.path.exists(path):
        sys.exit(f"bench_torcs_learning: the ROS run wrote no {path}; its log: {work}/{name}.log")
    breakdown = read_key_values(path)
    print_run(name + "_", f"torcs_learning_{name}_steps_per_s", breakdown)
    if args.perf:
        perf_cpu(data, float(breakdown["wall_s"]), name + "_")
    return name, out, float(breakdown["steps_per_s"])


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--episodes", type=int, default=100, help="training episodes (with 3 races: rounds of 3)")
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--skip-ros", action="store_true")
    parser.add_argument("--skip-in-process", action="store_true")
    parser.add_argument("--perf", action="store_true", help="CPU seconds per process kind (perf sched)")
    parser.add_argument("--ws", default=os.environ.get("BAMDDPG_WS", os.path.join(REPO, ".ws")))
    parser.add_argument("--port", type=int, default=3701, help="in-process races on PORT.., ROS on PORT+50..")
    parser.add_argument("--keep", help="keep the runs in this directory (default: a temporary one, removed)")
    args = parser.parse_args()
    if args.perf and shutil.which("perf") is None:
        sys.exit("bench_torcs_learning: --perf needs perf (Debian's linux-perf)")
    work = args.keep or tempfile.mkdtemp(prefix="bamddpg_bench_torcs.")
    os.makedirs(work, exist_ok=True)
    try:
        print(f"config: default TORCS training, {args.episodes} episodes, seed {args.seed}, no lap checks")
        in_process = None if args.skip_in_process else run_in_process(args, work)
        for in_trainer in ([] if args.skip_ros else [False, True]):
            name, out, rate = run_ros(args, work, in_trainer)
            if in_process:
                same = curve(os.path.join(in_process[0], "learning_curve.csv")) == curve(
                    os.path.join(out, "learning_curve.csv"))
                print(f"{name}_learnt_the_same_episodes: {'true' if same else 'false'}")
                print(f"{name}_over_in_process_steps_per_s: {rate / in_process[1]:.3f}")
    finally:
        if not args.keep:
            shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    main()
