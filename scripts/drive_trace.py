#!/usr/bin/python3
"""What the car did along a stretch of track, from a recorded drive: each control step's speed,
gear, track position, heading and the command that answered it, read from a bag of
`roslaunch bamddpg drive_torcs.launch record:=true` (its env0/car_state and env0/car_command).

  scripts/drive_trace.py BAG [--from 0] [--to 1e9] [--lap 1] [--every 4] [--ns env0] [--summary]
                        [--gears [--rpm 9000]]

--from/--to are metres from the start line (distFromStart: the drive tables' `ended at`,
scripts/track_turns.py --at names the segment there); --lap which lap of the first race (from
the start signal); --every one row per so many packets (4: one per control step of action_repeat 4).
Prints a Markdown table; --summary instead the stretch in a line: the speed entering it, the
slowest and the widest (abs track position) in it, the strongest brake and the share of packets
braking (brake above 0.1), and the throttle's median while braking; --gears instead a table of
the time in each gear: its packets, how many of them at --rpm or above (car1-trb1's limiter cuts
in at 9152 rpm: a car held there gains no speed) and its top speed. Needs Debian's python3-rosbag
(run with /usr/bin/python3).
"""
import argparse
import statistics
import sys

KMH_PER_MS = 3.6


def rows(bag_path, ns, lap):
    """(state, command or None) of every packet of the first race's lap `lap`, in order. A command
    is recorded after the state it answers, so the states are joined once read."""
    import rosbag
    states, commands, race, completed, last_lap = [], {}, None, 0, None
    with rosbag.Bag(bag_path) as bag:
        for topic, m, _ in bag.read_messages(topics=["/%s/car_state" % ns, "/%s/car_command" % ns]):
            if topic.endswith("car_command"):
                commands[(m.race, m.step)] = m
                continue
            race = m.race if race is None else race
            if m.race != race or completed >= lap:
                break
            if m.cur_lap_time < 0:
                continue
            if last_lap is not None and m.last_lap_time != last_lap:
                completed += 1  # TORCS sets lastLapTime as a lap completes
            last_lap = m.last_lap_time
            if completed + 1 == lap:
                states.append(m)
    return [(m, commands.get((m.race, m.step))) for m in states]


def summary(stretch):
    answered = [(s, c) for s, c in stretch if c]
    braking = [c.throttle for _, c in answered if c.brake > 0.1]
    text = "%d packets from %.0f m: entering at %.1f km/h, slowest %.1f km/h, widest %.2f" % (
        len(stretch), stretch[0][0].dist_from_start, stretch[0][0].speed_x * KMH_PER_MS,
        min(s.speed_x for s, _ in stretch) * KMH_PER_MS, max(abs(s.track_pos) for s, _ in stretch))
    if answered:
        text += "; strongest brake %.2f, braking in %.0f %% of packets" % (
            max(c.brake for _, c in answered), 100.0 * len(braking) / len(answered))
    if braking:
        text += ", throttle while braking %.2f (median)" % statistics.median(braking)
    return text


def gears(stretch, rpm):
    """A Markdown table: per gear the packets, those at `rpm` or above, and the top speed."""
    lines = ["| gear | packets | share | at %.0f rpm or above | top speed (km/h) |" % rpm,
             "| ---: | ---: | ---: | ---: | ---: |"]
    for gear in sorted({s.gear for s, _ in stretch}):
        in_gear = [s for s, _ in stretch if s.gear == gear]
        lines.append("| %d | %d | %.1f %% | %d | %.1f |" % (
            gear, len(in_gear), 100.0 * len(in_gear) / len(stretch), sum(1 for s in in_gear if s.rpm >= rpm),
            max(s.speed_x for s in in_gear) * KMH_PER_MS))
    high = sum(1 for s, _ in stretch if s.rpm >= rpm)
    lines.append("| all | %d | 100 %% | %d (%.1f %%) | %.1f |" % (
        len(stretch), high, 100.0 * high / len(stretch), max(s.speed_x for s, _ in stretch) * KMH_PER_MS))
    return "\n".join(lines)


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("bag")
    parser.add_argument("--from", dest="start", type=float, default=0.0, help="m from the start line")
    parser.add_argument("--to", dest="end", type=float, default=1e9, help="m from the start line")
    parser.add_argument("--lap", type=int, default=1)
    parser.add_argument("--every", type=int, default=4, help="one row per so many packets")
    parser.add_argument("--ns", default="env0", help="the environment's namespace")
    parser.add_argument("--summary", action="store_true", help="one line about the stretch instead of the table")
    parser.add_argument("--gears", action="store_true", help="the time in each gear instead of the table")
    parser.add_argument("--rpm", type=float, default=9000.0, help="--gears counts the packets at this rpm or above")
    args = parser.parse_args()
    if args.every < 1 or args.lap < 1 or args.end <= args.start:
        parser.error("--every and --lap must be >= 1 and --to beyond --from")
    stretch = [(s, c) for s, c in rows(args.bag, args.ns, args.lap) if args.start <= s.dist_from_start <= args.end]
    if args.summary and stretch:
        print(summary(stretch))
        return 0
    if args.gears and stretch:
        print(gears(stretch, args.rpm))
        return 0
    lines = []
    for k, (s, c) in enumerate(stretch):
        if k % args.every:
            continue
        command = "%.2f | %.2f | %.2f" % (c.steer, c.throttle, c.brake) if c else "- | - | -"
        lines.append("| %.1f | %.2f | %.1f | %.1f | %d | %.0f | %.2f | %.2f | %s |" % (
            s.dist_from_start, s.cur_lap_time, s.speed_x * KMH_PER_MS, s.speed_y * KMH_PER_MS, s.gear, s.rpm,
            s.track_pos, s.angle, command))
    if not lines:
        print("drive_trace: no packet of lap %d between %g and %g m in %s" % (args.lap, args.start, args.end, args.bag),
              file=sys.stderr)
        return 1
    print("| m from start | lap time (s) | speed (km/h) | lateral (km/h) | gear | rpm | track position | "
          "angle (rad) | steer | throttle | brake |")
    print("| ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |")
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    sys.exit(main())
