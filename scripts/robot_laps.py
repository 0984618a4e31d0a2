#!/usr/bin/python3
"""Reference laps: TORCS's own robots race headless, alone, in the car our policies drive
(car1-trb1), and their lap times become the yardstick of a driving table's pace column.

Each robot that has a car1-trb1 slot drives two races per track, both from a standing start on
the grid: one lap (its race time is the first lap, timed from the start signal as our own
first-lap time is) and `--laps` laps (best lap, laps completed). Robots fuel for the distance
they are told; our car carries the car's full 94 l.

  scripts/robot_laps.py --tracks road [--robots berniw,inferno,...] [--laps 3] --out DIR
  scripts/robot_laps.py --tracks road/aalborg,road/g-track-1 --out DIR

--tracks: `road` (every road track TORCS ships), `paper` (Aalborg, CG1, CG2) or category/name
items. Writes DIR/robot_laps.json (one row per robot and track; read again on a rerun, so an
interrupted run goes on where it stopped) and DIR/robot_laps.md; prints each race as it ends.
"""
import argparse
import json
import os
import subprocess
import sys
import time
import xml.etree.ElementTree as ET

HERE = os.path.dirname(os.path.abspath(__file__))
DATA = "/usr/share/games/torcs"
STOCK = "/usr/lib/x86_64-linux-gnu/torcs"
CAR = "car1-trb1"
PAPER_TRACKS = ["road/aalborg", "road/g-track-1", "road/g-track-2"]


def road_tracks():
    root = os.path.join(DATA, "tracks", "road")
    if not os.path.isdir(root):
        raise SystemExit("robot_laps: no TORCS tracks under %s (is torcs installed?)" % root)
    return ["road/" + name for name in sorted(os.listdir(root))
            if os.path.isfile(os.path.join(root, name, name + ".xml"))]


def expand_tracks(spec):
    tracks = []
    for item in spec.split(","):
        item = item.strip()
        if item == "road":
            tracks += road_tracks()
        elif item == "paper":
            tracks += PAPER_TRACKS
        elif item:
            if not os.path.isdir(os.path.join(DATA, "tracks", item)):
                raise SystemExit("robot_laps: no track %s under %s/tracks" % (item, DATA))
            tracks.append(item)
    return list(dict.fromkeys(tracks))


def car_slot(robot):
    """The index of the robot's car1-trb1 slot in its driver XML, or None."""
    path = os.path.join(DATA, "drivers", robot, robot + ".xml")
    if not os.path.isfile(path):
        return None
    index = ET.parse(path).getroot().find("./section[@name='Robots']/section[@name='index']")
    for slot in index if index is not None else []:
        car = slot.find("./attstr[@name='car name']")
        if car is not None and car.get("val") == CAR:
            return int(slot.get("name"))
    return None


def all_robots():
    robots = []
    for name in sorted(os.listdir(os.path.join(STOCK, "drivers"))):
        if name != "human" and os.path.isfile(os.path.join(STOCK, "drivers", name, name + ".so")):
            if car_slot(name) is not None:
                robots.append(name)
    return robots


def race(robot, slot, track, laps):
    """One race of the robot alone; returns (laps, time, best lap) from TORCS's results."""
    command = ["bash", os.path.join(HERE, "torcs_race.sh"), "--robot", "%s:%d" % (robot, slot),
               "--track", track, "--laps", str(laps), "--time-limit", "900"]
    done = subprocess.run(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    if done.returncode != 0:
        raise RuntimeError("%s on %s: %s" % (robot, track, done.stderr.strip()[-400:]))
    rank = ET.fromstring(done.stdout).find(".//section[@name='Rank']/section[@name='1']")
    if rank is None:
        raise RuntimeError("%s on %s: the results name no car" % (robot, track))
    value = {a.get("name"): a.get("val") for a in rank}
    if value.get("car") != CAR:
        raise RuntimeError("%s:%d on %s drove %s, not %s" % (robot, slot, track, value.get("car"), CAR))
    return int(value["laps"]), float(value["time"]), float(value["best lap time"])


def measure(robot, slot, track, laps):
    one_laps, one_time, _ = race(robot, slot, track, 1)
    many_laps, many_time, best = race(robot, slot, track, laps)
    return {"track": track, "robot": robot, "slot": slot, "car": CAR,
            "first_lap": one_time if one_laps >= 1 else None,
            "best_lap": best if many_laps >= 1 and best > 0 else None,
            "laps": many_laps, "of_laps": laps, "race_time": many_time}


def best_per_track(rows):
    """The fastest first lap and the fastest best lap per track, over every robot that drove it."""
    best = {}
    for r in rows:
        b = best.setdefault(r["track"], {"first_lap": None, "first_robot": None, "best_lap": None})
        if r["first_lap"] is not None and (b["first_lap"] is None or r["first_lap"] < b["first_lap"]):
            b["first_lap"], b["first_robot"] = r["first_lap"], r["robot"]
        if r["best_lap"] is not None and (b["best_lap"] is None or r["best_lap"] < b["best_lap"]):
            b["best_lap"] = r["best_lap"]
    return best


def seconds(value):
    return "-" if value is None else "%.2f" % value


def markdown(rows, robots):
    tracks = list(dict.fromkeys(r["track"] for r in rows))
    by = {(r["track"], r["robot"]): r for r in rows}
    best = best_per_track(rows)
    head = "| track | " + " | ".join(robots) + " | fastest first lap | fastest best lap |"
    lines = ["First lap from a standing start (a 1-lap race) / best lap of a %d-lap race, s; "
             "`x` where the robot did not finish." % rows[0]["of_laps"], "", head,
             "| --- |" + " ---: |" * (len(robots) + 2)]
    for t in tracks:
        cells = []
        for robot in robots:
            r = by.get((t, robot))
            cells.append("x" if r is None or r["first_lap"] is None
                         else "%s / %s" % (seconds(r["first_lap"]), seconds(r["best_lap"])))
        b = best[t]
        lines.append("| %s | %s | %s (%s) | %s |" % (t, " | ".join(cells), seconds(b["first_lap"]),
                                                     b["first_robot"] or "-", seconds(b["best_lap"])))
    return "\n".join(lines) + "\n"


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--tracks", default="paper", help="road, paper, or category/name items, comma-separated")
    parser.add_argument("--robots", default="", help="comma-separated; default: every robot with a %s slot" % CAR)
    parser.add_argument("--laps", type=int, default=3, help="laps of the best-lap race (>= 2)")
    parser.add_argument("--out", required=True)
    args = parser.parse_args()
    if args.laps < 2:
        parser.error("--laps must be >= 2 (a best lap needs a flying lap)")
    robots = [r for r in args.robots.split(",") if r] or all_robots()
    slots = {}
    for robot in robots:
        slot = car_slot(robot)
        if slot is None:
            parser.error("robot %s has no %s slot in %s/drivers/%s/%s.xml" % (robot, CAR, DATA, robot, robot))
        slots[robot] = slot
    tracks = expand_tracks(args.tracks)
    os.makedirs(args.out, exist_ok=True)
    path = os.path.join(args.out, "robot_laps.json")
    rows = json.load(open(path)) if os.path.exists(path) else []
    done = {(r["track"], r["robot"]) for r in rows if r.get("of_laps") == args.laps}
    rows = [r for r in rows if r.get("of_laps") == args.laps]
    total, count, start = len(tracks) * len(robots), len(done), time.time()
    failures = 0
    for track in tracks:
        for robot in robots:
            if (track, robot) in done:
                continue
            count += 1
            try:
                row = measure(robot, slots[robot], track, args.laps)
            except RuntimeError as error:
                print("robot_laps: %s" % error, file=sys.stderr)
                failures += 1
                continue
            rows.append(row)
            tmp = path + ".tmp"
            with open(tmp, "w") as f:
                json.dump(rows, f, indent=1)
            os.replace(tmp, path)
            print("[%d/%d %.0fs] %-22s %-9s first lap %s s, best lap %s s, %d of %d laps" % (
                count, total, time.time() - start, track, robot, seconds(row["first_lap"]),
                seconds(row["best_lap"]), row["laps"], args.laps), flush=True)
    rows.sort(key=lambda r: (tracks.index(r["track"]) if r["track"] in tracks else len(tracks), r["robot"]))
    with open(os.path.join(args.out, "robot_laps.md"), "w") as f:
        f.write(markdown(rows, robots) if rows else "no races\n")
    print("robot_laps: %s and robot_laps.md in %s" % (os.path.basename(path), args.out))
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
