#!/usr/bin/python3
"""The report of scripts/paper_experiments.py: each of the paper's claims, its figure beside ours
and a verdict by a rule stated with it, as OUT/results.md and OUT/*.png.

  scripts/paper_report.py OUT [--parts arm,fig8,table5,tables46,ratio]

(paper_experiments.py calls it after its runs; alone it rewrites the report from what is there.)
"""
import argparse
import csv
import json
import math
import os
import statistics
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import plot_runs  # noqa: E402
import seed_sweep  # noqa: E402  (a sweep's seed directories, a run's settings.yaml)

TRACKS = ["road/aalborg", "road/g-track-1", "road/g-track-2"]
TRACK_NAMES = ["Aalborg", "CG1", "CG2"]
PAPER_FIG8_RATIO = 22.84 / 52.77  # BAMDDPG's 6000 episodes over DDPG's
PAPER_TABLE1 = [("subpolicy 1", 720.69), ("subpolicy 2", 538.28), ("subpolicy 3", 463.98), ("aggregated", 829.17)]
PAPER_TABLE5 = {"3": (22.84, 5000, "yes / yes / yes"), "5": (24.40, 5000, "yes / yes / yes"),
                "10": (24.16, 5000, "yes / yes / yes"), "15": (22.09, 771, "yes / no / yes"),
                "20": (20.49, 567, "yes / no / yes"), "30": (21.74, 1541, "yes / no / yes")}
TABLE5 = [("n1", "1 (DDPG)", 1), ("n3", "3", 3), ("n5", "5", 5), ("n10", "10", 10), ("n15", "15", 15),
          ("n20", "20", 20), ("n30", "30", 30), ("n15_replay_1m", "15, buffer 1 000 000", 15),
          ("n20_replay_1m", "20, buffer 1 000 000", 20), ("n30_replay_1m", "30, buffer 1 000 000", 30)]
RATIOS = [("ratio_0.1", "0.1"), ("ratio_0.25", "0.25"), ("n3", "0.5"), ("ratio_1", "1.0")]
PART_OF = {"arm": "arm", "paper_bamddpg": "fig8", "paper_ddpg": "fig8", "defaults_bamddpg": "fig8",
           "defaults_ddpg": "fig8", "ratio_0.1": "ratio", "ratio_0.25": "ratio", "ratio_1": "ratio"}


# ---- reading the runs ----

def runs(out, name):
    """The finished seeds of a TORCS configuration: dicts of seed, dir, result, curve."""
    found = []
    base = os.path.join(out, "torcs", name)
    if not os.path.isdir(base):
        return found
    for seed, run_dir in seed_sweep.seed_dirs(base):
        path = os.path.join(run_dir, "result.json")
        if os.path.exists(path):
            with open(path) as f:
                result = json.load(f)
            found.append({"seed": seed, "dir": run_dir, "result": result, "curve": curve(run_dir),
                          "settings": seed_sweep.run_settings(run_dir)})
    return found


def curve(run_dir):
    """Per finished episode of experience, in the order they ended: (wall s, total steps, return)."""
    rows = []
    with open(os.path.join(run_dir, "learning_curve.csv"), newline="") as f:
        for r in csv.DictReader(f):
            try:
                rows.append((float(r["wall_time"]), int(r["total_steps"]), float(r["return"])))
            except (TypeError, ValueError, KeyError):
                continue  # a line cut off by a kill
    return rows


def drive(result, track, policy="aggregated", which="last"):
    for r in result.get(which) or []:
        if r["track"] == track and r["policy"] == policy:
            return r
    return None


def subdrives(result, track, which="last"):
    return [r for r in result.get(which) or [] if r["track"] == track and r["policy"] != "aggregated"]


def episodes_at_first_lap(run):
    first = run["result"].get("first_lap")
    if not first:
        return None
    return sum(1 for _, steps, _ in run["curve"] if steps <= first["total_steps"])


# ---- formatting ----

def med(values):
    values = [v for v in values if v is not None]
    return statistics.median(values) if values else None


def num(value, digits=0):
    if value is None:
        return "-"
    if math.isinf(value):
        return "never"
    return "%.*f" % (digits, value)


def mean_std(values, digits=0):
    values = [v for v in values if v is not None]
    if not values:
        return "-"
    if len(values) == 1:
        return num(values[0], digits)
    return "%s +- %s" % (num(statistics.mean(values), digits), num(statistics.stdev(values), digits))


def spread(values, digits=0):
    """median (lowest-highest)"""
    values = [v for v in values if v is not None]
    if not values:
        return "-"
    return "%s (%s-%s)" % (num(statistics.median(values), digits), num(min(values), digits), num(max(values), digits))


def table(header, rows):
    lines = ["| " + " | ".join(header) + " |", "| " + " | ".join("---" for _ in header) + " |"]
    return lines + ["| " + " | ".join(str(c) for c in row) + " |" for row in rows] + [""]


# ---- Fig. 8 ----

def fig8_pair(out, label, bam_name, ddpg_name, episodes_budget):
    bam, ddpg = runs(out, bam_name), runs(out, ddpg_name)
    lines = ["### %s" % label, ""]
    if not bam or not ddpg:
        return lines + ["Not run yet.", ""], None
    common = min(len(r["curve"]) for r in bam + ddpg)
    rows = []
    for name, group in (("BAMDDPG N = 3", bam), ("DDPG", ddpg)):
        firsts = [r["result"]["first_lap"]["wall_time"] if r["result"].get("first_lap") else math.inf for r in group]
        rows.append([name, len(group), spread([len(r["curve"]) for r in group]),
                     spread([r["curve"][common - 1][0] for r in group]),
                     spread([r["curve"][common - 1][1] / 1000.0 for r in group]),
                     "%d of %d" % (sum(1 for t in firsts if not math.isinf(t)), len(group)),
                     "%s / %s" % (num(statistics.median(firsts)), num(max(firsts))),
                     spread([episodes_at_first_lap(r) for r in group])])
    lines += table(["configuration", "seeds", "episodes reached", "wall s to episode %d" % common,
                    "k steps to episode %d" % common, "lapped (aggregate)", "median / worst s to the first lap",
                    "episodes to the first lap"], rows)
    by_seed = {r["seed"]: r for r in ddpg}
    ratios = [r["curve"][common - 1][0] / by_seed[r["seed"]]["curve"][common - 1][0] for r in bam
              if r["seed"] in by_seed]
    if not ratios:
        return lines + ["No seed was run in both configurations yet.", ""], None
    lines.append("Episodes are episodes of experience (with three races, three per round). Every run of the pair "
                 "reached %d of the %d episodes budgeted (the wall-time cap ended the rest)%s. BAMDDPG's wall time "
                 "to episode %d over DDPG's, seed by seed: %s; median %.2f (the paper: %.2f for 6000 episodes)." % (
                     common, episodes_budget, "" if common >= episodes_budget else ": the comparison is at "
                     "%d episodes, not the paper's %d" % (common, episodes_budget), common,
                     ", ".join("%.2f" % q for q in ratios), statistics.median(ratios), PAPER_FIG8_RATIO))
    return lines + [""], {"ratios": ratios, "common": common}


def fig8_verdict(pair):
    """Reproduced: BAMDDPG takes at most 0.6 of DDPG's time on the median seed and less on every
    seed; partly: less on the median seed; else not reproduced."""
    if pair is None:
        return "not measured"
    ratios = pair["ratios"]
    if statistics.median(ratios) <= 0.6 and max(ratios) < 1.0:
        verdict = "reproduced"
    elif statistics.median(ratios) < 1.0:
        verdict = "partly reproduced"
    else:
        verdict = "not reproduced"
    return "%s (median time ratio %.2f over %d seeds at %d episodes; rule: reproduced at <= 0.6 on the median " \
           "seed and < 1 on every seed, partly at < 1 on the median seed)" % (
               verdict, statistics.median(ratios), len(ratios), pair["common"])


def fig8b_plot(out, groups, path):
    """Fig. 8(b): cumulative wall time and environment steps against episodes, mean +- std over seeds."""
    fig, (by_time, by_steps) = plot_runs.plt.subplots(1, 2, figsize=(12, 4.5))
    colors = ["tab:blue", "tab:red", "tab:green", "tab:orange"]
    for (label, name), color in zip(groups, colors):
        group = runs(out, name)
        if not group:
            continue
        hours, steps = plot_runs.mean_std([[w / 3600.0 for w, _, _ in r["curve"]] for r in group]), \
            plot_runs.mean_std([[s / 1e6 for _, s, _ in r["curve"]] for r in group])
        x = list(range(1, len(hours[0]) + 1))
        plot_runs.band(by_time, x, hours[0], hours[1], label, color)
        plot_runs.band(by_steps, x, steps[0], steps[1], label, color)
    by_time.set_ylabel("wall time (h)")
    by_steps.set_ylabel("environment steps (millions)")
    for ax in (by_time, by_steps):
        ax.set_xlabel("episodes of experience")
        ax.grid(alpha=0.3)
    by_time.legend(loc="upper left", fontsize=8)
    fig.suptitle("Fig. 8(b): training time and steps against episodes (mean +- std over seeds)", fontsize=10)
    fig.tight_layout()
    fig.savefig(os.path.join(out, path), dpi=110)
    plot_runs.plt.close(fig)


def compare_plot(out, path, groups, by_member=False):
    existing = ["%s=%s" % (label, d) for label, d in groups if os.path.isdir(d)]
    if not existing:
        return
    command = ["/usr/bin/python3", os.path.join(HERE, "plot_runs.py"), "--out", os.path.join(out, path), "--compare"]
    subprocess.run(command + existing + (["--by-member"] if by_member else []), check=True, stdout=subprocess.DEVNULL)


def fig8_section(out, budget):
    lines = ["## Fig. 8: BAMDDPG against DDPG on TORCS", "",
             "The paper trained each 6000 episodes on Aalborg: BAMDDPG in 22.84 h, DDPG in 52.77 h (56.7 %% less). "
             "Here each run has --episodes %d under a cap of %g minutes of wall time, 5 seeds, two runs at a time "
             "with one worker thread each." % (budget["episodes"], budget["fig8_minutes"]), ""]
    verdicts = {}
    for key, label, bam, ddpg in (("paper", "The paper's configuration (`--paper`)", "paper_bamddpg", "paper_ddpg"),
                                  ("defaults", "The package's defaults (three races for BAMDDPG, TD3's additions)",
                                   "defaults_bamddpg", "defaults_ddpg")):
        text, pair = fig8_pair(out, label, bam, ddpg, budget["episodes"])
        lines += text
        verdicts[key] = fig8_verdict(pair)
    groups = [("BAMDDPG --paper", "paper_bamddpg"), ("DDPG --paper", "paper_ddpg"),
              ("BAMDDPG defaults", "defaults_bamddpg"), ("DDPG defaults", "defaults_ddpg")]
    fig8b_plot(out, groups, "fig8b.png")
    compare_plot(out, "fig8a.png", [(label, os.path.join(out, "torcs", name)) for label, name in groups])
    lines += ["![Fig. 8(a): episode return against episodes and wall time](fig8a.png)", "",
              "![Fig. 8(b): wall time and steps against episodes](fig8b.png)", ""]
    return lines, {"Fig. 8, the paper's configuration": verdicts["paper"],
                   "Fig. 8, the package's defaults": verdicts["defaults"]}


# ---- Table 5 and m/n ----

def final_row(label, group):
    """A configuration's runs and their final ensembles' 5000-step drives."""
    aal = [drive(r["result"], "road/aalborg") for r in group]
    passes = [sum(1 for r in group if (drive(r["result"], t) or {}).get("pass")) for t in TRACKS]
    capacity = [int(r["settings"].get("replay_capacity", 0)) for r in group]
    wraps = [r["result"]["total_steps"] / c for r, c in zip(group, capacity) if c]
    return [label, len(group), spread([r["result"]["episodes"] for r in group]),
            spread([r["result"]["total_steps"] / 1000.0 for r in group]), num(min(wraps), 1) if wraps else "-",
            spread([r["result"]["wall_time"] / 60.0 for r in group], 1),
            "%d of %d" % (sum(1 for r in group if r["result"].get("first_lap")), len(group)),
            mean_std([d["steps"] if d else None for d in aal]), mean_std([d["total_reward"] if d else None for d in aal]),
            " / ".join(str(p) for p in passes)]


FINAL_HEADER = ["", "seeds", "episodes", "k steps", "buffer wraps (fewest)", "training min",
                "lapped in training", "Aalborg steps driven", "Aalborg total reward", "pass Aalborg / CG1 / CG2 (seeds)"]


def passes_of(group, track):
    return sum(1 for r in group if (drive(r["result"], track) or {}).get("pass"))


def table5_verdicts(out):
    """Claim: N = 3-10 pass all three tracks, N = 15-30 fail CG1 (100000 buffer); its cause, the
    buffer, shows if the 1 000 000 runs pass CG1 where those fail. A claim holds on a configuration
    when it holds on the majority of its seeds."""
    def majority(name, test):
        group = runs(out, name)
        return bool(group) and sum(1 for r in group if test(r)) * 2 > len(group)

    needed = ["n3", "n5", "n10", "n15", "n20", "n30"]
    if not all(runs(out, n) for n in needed):
        return {"Table 5": "not measured (%s not run yet)" % ", ".join(n for n in needed if not runs(out, n))}
    all_three = lambda r: all((drive(r["result"], t) or {}).get("pass") for t in TRACKS)
    fails_cg1 = lambda r: not (drive(r["result"], "road/g-track-1") or {}).get("pass")
    small = [majority(n, all_three) for n in ("n3", "n5", "n10")]
    large = [majority(n, fails_cg1) for n in ("n15", "n20", "n30")]
    fixed = [not majority(n + "_replay_1m", fails_cg1) for n in ("n15", "n20", "n30")]
    grade = lambda hits: "reproduced" if all(hits) else ("partly reproduced" if any(hits) else "not reproduced")
    return {"Table 5, N = 3-10 pass Aalborg, CG1 and CG2": "%s (%d of 3 sizes on most seeds)" % (grade(small), sum(small)),
            "Table 5, N = 15-30 fail CG1": "%s (%d of 3 sizes on most seeds)" % (grade(large), sum(large)),
            "Table 5's cause, the 100000 buffer (N = 15-30 pass CG1 with 1 000 000)":
                "%s (of the sizes that failed CG1 with 100000, %d pass it with 1 000 000)" % (
                    grade([f for f, l in zip(fixed, large) if l]), sum(f for f, l in zip(fixed, large) if l))
                if any(large) else "not testable: no size failed CG1 with 100000"}


def passes_plot(out, path, series, xlabel, title):
    """Seeds passing each track against a setting: series = [(label, [(x, group)])]."""
    fig, axes = plot_runs.plt.subplots(1, 3, figsize=(12, 3.8), sharey=True)
    for ax, track, name in zip(axes, TRACKS, TRACK_NAMES):
        for (label, points), style in zip(series, ["o-", "s--"]):
            points = [(x, g) for x, g in points if g]
            if points:
                ax.plot([x for x, _ in points], [passes_of(g, track) / len(g) for _, g in points], style, label=label)
        ax.set_title(name, fontsize=9)
        ax.set_xlabel(xlabel)
        ax.set_ylim(-0.05, 1.05)
        ax.grid(alpha=0.3)
    axes[0].set_ylabel("share of seeds passing")
    axes[0].legend(fontsize=8)
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    fig.savefig(os.path.join(out, path), dpi=110)
    plot_runs.plt.close(fig)


def table5_section(out, budget):
    lines = ["## Table 5: the number of subpolicies", "",
             "`--paper` with N members, %d x 100000 environment steps each (`step_budget`; the 100000 buffer wraps "
             "%d times), 3 seeds; the final ensemble (no keep rule) drives 5000 steps of each track, its pass being "
             "a completed lap. The paper trained 6000 episodes." % (budget["wraps"], budget["wraps"]), ""]
    groups = {name: runs(out, name) for name, _, _ in TABLE5}
    lines += table(["subpolicies N"] + FINAL_HEADER[1:], [final_row(label, groups[name]) for name, label, _ in TABLE5
                                                            if groups[name]])
    short = ["%s seed %d" % (label, r["seed"]) for name, label, _ in TABLE5 for r in groups[name]
             if r["result"]["total_steps"] < budget["wraps"] * 100000]
    if short:
        lines += ["Ended by the %g-minute safety cap before the step budget: %s." % (budget["steps_cap_minutes"],
                                                                                   ", ".join(short)), ""]
    lines += ["The paper's Table 5 (one run each, 6000 episodes):", ""]
    lines += table(["subpolicies", "training time (h)", "steps driven (Aalborg)", "pass Aalborg / CG1 / CG2"],
                   [[n, "%.2f" % h, s, p] for n, (h, s, p) in PAPER_TABLE5.items()])
    sizes = [(n, name) for name, _, n in TABLE5]
    passes_plot(out, "table5.png", [("buffer 100000", [(n, groups[name]) for n, name in sizes if "1m" not in name]),
                                    ("buffer 1 000 000", [(n, groups[name]) for n, name in sizes if "1m" in name])],
                "subpolicies N", "Table 5: the final aggregate's passes against N")
    lines += ["![Table 5: passes against N](table5.png)", ""]
    return lines, table5_verdicts(out)


def ratio_section(out, budget):
    lines = ["## m of m-out-of-n (N = 3)", "",
             "r = m/n, each member's subsample as a share of the buffer, `--paper` N = 3, the Table 5 budget "
             "(%d x 100000 steps), 5 seeds; 0.5 is `--paper`'s (the N = 3 row above, its 5 seeds)." % budget["wraps"], ""]
    groups = [(label, runs(out, name)) for name, label in RATIOS]
    lines += table(["m/n"] + FINAL_HEADER[1:], [final_row(label, g) for label, g in groups if g])
    passes_plot(out, "ratio.png", [("N = 3", [(float(label), g) for label, g in groups])], "m/n",
                "m/n: the final aggregate's passes")
    lines += ["![m/n: passes](ratio.png)", ""]
    measured = [(float(label), sum(passes_of(g, t) for t in TRACKS) / len(g)) for label, g in groups if g]
    if len(measured) < 2:
        return lines, {"m much smaller than n (m/n 0.1-0.25 against 1.0)": "not measured"}
    small = max(p for r, p in measured if r <= 0.25) if any(r <= 0.25 for r, _ in measured) else None
    whole = dict(measured).get(1.0)
    if small is None or whole is None:
        verdict = "not measured"
    else:
        verdict = "%s (tracks passed per seed: best of m/n <= 0.25 %.1f, m/n = 1 %.1f; rule: reproduced when a small " \
                  "m/n passes more)" % ("reproduced" if small > whole else "not reproduced", small, whole)
    return lines, {"m much smaller than n (m/n 0.1-0.25 against 1.0)": verdict}


# ---- Tables 4 and 6 ----

def tables46_section(out):
    group = runs(out, "paper_bamddpg")
    lines = ["## Tables 4 and 6: the aggregate against its subpolicies", "",
             "Each seed's final ensemble of the Fig. 8 `--paper` BAMDDPG runs (no keep rule), every subpolicy and the "
             "aggregate driving each track (5000 steps; a pass is a completed first lap, the paper's one-lap drive: "
             "the drive is the same until then). The paper (Table 4, Aalborg): the aggregate laps with the largest "
             "total reward, every subpolicy leaves the track; (Table 6) the aggregate passes CG1 and CG2.", ""]
    if not group:
        return lines + ["Not run yet.", ""], {"Table 4": "not measured", "Table 6": "not measured"}
    rows, counts = [], {"only the aggregate": 0, "aggregate and some subpolicy fail": 0, "a subpolicy, not the aggregate": 0,
                        "largest reward": 0, "cases": 0}
    for r in group:
        for track, name in zip(TRACKS, TRACK_NAMES):
            agg, subs = drive(r["result"], track), subdrives(r["result"], track)
            if agg is None:
                continue
            passing = sum(1 for s in subs if s["pass"])
            best_sub = max((s["total_reward"] for s in subs), default=None)
            counts["cases"] += 1
            counts["only the aggregate"] += agg["pass"] and passing == 0
            counts["aggregate and some subpolicy fail"] += agg["pass"] and passing < len(subs)
            counts["a subpolicy, not the aggregate"] += (not agg["pass"]) and passing > 0
            counts["largest reward"] += best_sub is None or agg["total_reward"] >= best_sub
            rows.append([r["seed"], name, "yes" if agg["pass"] else "no", "%d of %d" % (passing, len(subs)),
                         "%.0f" % agg["total_reward"], num(best_sub), num(agg["first_lap_time"] or None, 1)])
    lines += table(["seed", "track", "aggregate passes", "subpolicies passing", "aggregate's reward",
                    "best subpolicy's reward", "aggregate's first lap (s)"], rows)
    lines += ["Over %d seed-track cases: the aggregate passes where some subpolicy fails in %d (where every one "
              "fails in %d); a subpolicy passes where the aggregate fails in %d; the aggregate's reward is the "
              "largest in %d." % (counts["cases"], counts["aggregate and some subpolicy fail"],
                                  counts["only the aggregate"], counts["a subpolicy, not the aggregate"],
                                  counts["largest reward"]), ""]

    def share(track, test):
        cases = [(drive(r["result"], track), subdrives(r["result"], track)) for r in group]
        cases = [(a, s) for a, s in cases if a]
        return sum(1 for a, s in cases if test(a, s)), len(cases)

    t4 = share("road/aalborg", lambda a, s: a["pass"] and all(a["total_reward"] >= x["total_reward"] for x in s))
    t6 = [share(t, lambda a, s: a["pass"]) for t in TRACKS[1:]]
    grade = lambda k, n: "reproduced" if k * 2 > n else ("partly reproduced" if k else "not reproduced")
    won, seeds = t4
    return lines, {
        "Table 4, the aggregate laps Aalborg with more reward than every subpolicy":
            "%s (%d of %d seeds; rule: on most seeds)" % (grade(won, seeds), won, seeds),
        "Table 6, the aggregate passes CG1 and CG2":
            "%s (CG1 %d of %d, CG2 %d of %d seeds; rule: both on most seeds)" % (
                grade(min(t6[0][0], t6[1][0]), t6[0][1]), t6[0][0], t6[0][1], t6[1][0], t6[1][1])}


# ---- the arm ----

def arm_tables(out, name, suffix):
    per_policy, gains = {}, []
    base = os.path.join(out, "arm", name)
    for entry in sorted(os.listdir(base)) if os.path.isdir(base) else []:
        path = os.path.join(base, entry, "table1%s.json" % suffix)
        if not os.path.exists(path):
            continue
        with open(path) as f:
            policies = json.load(f)["policies"]
        for p in policies:
            per_policy.setdefault(p["name"], []).append(p)
        subs = [p["total_reward"] for p in policies if p["name"] != "aggregated"]
        agg = [p["total_reward"] for p in policies if p["name"] == "aggregated"]
        if subs and agg and len(subs) > 1:
            gains.append(agg[0] / statistics.mean(subs) - 1.0 if statistics.mean(subs) > 0 else None)
    return per_policy, [g for g in gains if g is not None]


def arm_section(out):
    lines = ["## The arm: Table 1 and Fig. 5", "",
             "Section 4.1.2's set-up: BAMDDPG N = 3 with one arm per member (333 rounds of 3: 999 episodes) and DDPG "
             "(one member, m/n = 1, 1000 episodes), the package's arm settings (plain DDPG members), 10 seeds. Each "
             "policy drives the same evaluation episodes without noise; mean +- std over the seeds.", ""]
    verdict = "not measured"
    for suffix, episodes in (("", 100), ("_20", 20)):
        rows = []
        for name, label in (("arm_bamddpg", "BAMDDPG, one arm per member"), ("arm_ddpg", "DDPG")):
            per_policy, gains = arm_tables(out, name, suffix)
            for policy, found in per_policy.items():
                rows.append([label, policy, len(found), mean_std([p["total_reward"] for p in found], 1),
                             mean_std([p["successes"] for p in found], 1)])
            if name == "arm_bamddpg" and suffix == "_20" and gains:
                verdict = "%s (the aggregate's reward over its subpolicies' mean, median over %d seeds: %+.1f %%, " \
                          "range %+.1f to %+.1f %%; rule: reproduced at >= +10 %% on the median seed)" % (
                              "reproduced" if statistics.median(gains) >= 0.10 else "not reproduced", len(gains),
                              100 * statistics.median(gains), 100 * min(gains), 100 * max(gains))
        lines += ["### %d evaluation episodes%s" % (episodes, " (the paper's number)" if episodes == 20 else ""), ""]
        lines += table(["configuration", "policy", "seeds", "total reward", "successes"], rows)
    lines += ["The paper's Table 1 (20 episodes, one run): " + ", ".join("%s %.2f" % p for p in PAPER_TABLE1) + ".", ""]
    compare_plot(out, "fig5.png", [("BAMDDPG", os.path.join(out, "arm", "arm_bamddpg")),
                                   ("DDPG", os.path.join(out, "arm", "arm_ddpg"))], by_member=True)
    lines += ["![Fig. 5: the subpolicies of BAMDDPG against DDPG](fig5.png)", ""]
    return lines, {"Table 1, the arm's aggregate 10-50 % above its subpolicies": verdict}


# ---- the whole report ----

def machine_time(out):
    """Hours of runs per part (from OUT/runs.csv) and the highest load a run started under."""
    path = os.path.join(out, "runs.csv")
    if not os.path.exists(path):
        return ["No run logged yet.", ""]
    hours, loads = {}, []
    with open(path, newline="") as f:
        for r in csv.DictReader(f):
            part = PART_OF.get(r["configuration"], "arm" if r["kind"] == "arm" else "table5")
            hours[part] = hours.get(part, 0.0) + float(r["seconds"]) / 3600.0
            loads.append(float(r["load_at_start"]))
    rows = [[part, "%.2f" % h] for part, h in sorted(hours.items())]
    return table(["part", "run hours (two at a time: about half of it in machine time)"], rows) + [
        "Load average when a run started: at most %.2f (two runs of their own make about 2)." % max(loads), ""]


def write(out, parts, budget):
    sections, verdicts = [], {}
    for part, make in (("arm", lambda: arm_section(out)), ("fig8", lambda: fig8_section(out, budget)),
                       ("tables46", lambda: tables46_section(out)), ("table5", lambda: table5_section(out, budget)),
                       ("ratio", lambda: ratio_section(out, budget))):
        if part in parts:
            text, found = make()
            sections += text
            verdicts.update(found)
    lines = ["# The paper's claims on the paper's terms", "",
             "Made by `scripts/paper_experiments.py --out %s`; the rule behind each verdict is stated with it." % out, "",
             "## Verdicts", ""]
    lines += table(["claim", "verdict"], [[claim, verdict] for claim, verdict in verdicts.items()])
    lines += ["## Machine time", ""] + machine_time(out) + sections
    text = "\n".join(lines) + "\n"
    with open(os.path.join(out, "results.md"), "w") as f:
        f.write(text)
    print(text)


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("out")
    parser.add_argument("--parts", default="arm,fig8,table5,tables46,ratio")
    parser.add_argument("--fig8-minutes", type=float, default=15.0)
    parser.add_argument("--wraps", type=int, default=3)
    args = parser.parse_args()
    import paper_experiments  # its budgets (it imports this module: here, not at the top)
    write(args.out, args.parts.split(","), {"fig8_minutes": args.fig8_minutes, "wraps": args.wraps,
                                            "episodes": paper_experiments.EPISODES,
                                            "steps_cap_minutes": paper_experiments.STEPS_CAP_MINUTES})


if __name__ == "__main__":
    main()
