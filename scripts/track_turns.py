#!/usr/bin/python3
"""How tight each TORCS track's turns are, from its own XML (the Main Track's segments): its tightest
radius and the degrees it turns below two radii. A training set's turns can then be
set beside the turns of the tracks a policy loses.

  scripts/track_turns.py [--tracks road] [--tight 25] [--medium 40] [--track-dir /usr/share/games/torcs/tracks]
  scripts/track_turns.py --at road/aalborg:1234,1500

A turn segment's radius may change along it (`end radius`); its smaller radius is the one counted.
Prints a Markdown table, the tightest tracks first. With --at, the segment at each distance from
the start line (the drive tables' "ended at"), measured along the track's middle as TORCS's
distFromStart is, and the last turn before it.
"""
import argparse
import math
import os
import re
import xml.etree.ElementTree as ET

TRACK_DIR = "/usr/share/games/torcs/tracks"


def parse_track_xml(path):
    """The XML's root; TORCS's files declare entities in a DOCTYPE that ElementTree cannot load."""
    with open(path, encoding="latin-1") as f:
        text = f.read()
    text = re.sub(r"<!DOCTYPE.*?\]>", "", text, flags=re.S)
    text = re.sub(r"&[\w-]+;", "", text)
    return ET.fromstring(text)


def number(segment, name):
    """An attnum's value in m or rad (TORCS's files give arcs in deg, lengths in m)."""
    for a in segment.findall("attnum"):
        if a.get("name") == name:
            value = float(a.get("val"))
            return math.radians(value) if a.get("unit") == "deg" else value
    return None


def track_segments(root):
    """Each main-track segment in order: name, kind (str, lft, rgt), length along the middle (m),
    smallest radius (m, turns) and arc (rad, turns)."""
    main = next((s for s in root.iter("section") if s.get("name") == "Main Track"), None)
    # Older tracks (dirt-4, mixed-1, ...) name the list "segments".
    listed = next((s for s in main.findall("section") if s.get("name") in ("Track Segments", "segments")),
                  None) if main is not None else None
    if listed is None:
        raise SystemExit("track_turns: no Main Track segments in the track's XML")
    for seg in listed.findall("section"):
        kind = next((a.get("val") for a in seg.findall("attstr") if a.get("name") == "type"), "str")
        if kind == "str":
            yield {"name": seg.get("name"), "kind": kind, "length": number(seg, "lg") or 0.0}
            continue
        radius = number(seg, "radius")
        end_radius = number(seg, "end radius") or radius
        arc = number(seg, "arc") or 0.0
        # TORCS narrows a turn's radius linearly along it: the middle's length is the mean's arc.
        yield {"name": seg.get("name"), "kind": kind, "length": arc * (radius + end_radius) / 2,
               "radius": min(radius, end_radius), "arc": arc}


def segments(root):
    """(smallest radius m, arc rad) of each main-track turn, in order."""
    for seg in track_segments(root):
        if seg["kind"] != "str":
            yield seg["radius"], seg["arc"]


def describe(seg, into=None):
    if seg["kind"] == "str":
        text = "straight %s" % seg["name"]
    else:
        text = "%s turn %s (radius %.1f m, %.0f deg)" % ("left" if seg["kind"] == "lft" else "right", seg["name"],
                                                        seg["radius"], math.degrees(seg["arc"]))
    return text if into is None else text + ", %.0f m into its %.0f m" % (into, seg["length"])


def where(path, distance):
    """What of the track lies `distance` m from the start line, and the last turn up to there."""
    start, last_turn = 0.0, None
    listed = list(track_segments(parse_track_xml(path)))
    length = sum(seg["length"] for seg in listed)
    distance %= length
    for seg in listed:
        if start + seg["length"] >= distance:
            text = "%.0f m of %.0f: %s" % (distance, length, describe(seg, distance - start))
            if seg["kind"] == "str" and last_turn:
                text += "; %.0f m after the %s" % (distance - last_turn[1], describe(last_turn[0]))
            return text
        start += seg["length"]
        if seg["kind"] != "str":
            last_turn = (seg, start)
    return "%.0f m: beyond the segments' %.0f m" % (distance, length)


def turns(path, tight, medium):
    smallest, below_tight, below_medium = float("inf"), 0.0, 0.0
    for radius, arc in segments(parse_track_xml(path)):
        smallest = min(smallest, radius)
        if radius < tight:
            below_tight += math.degrees(arc)
        if radius < medium:
            below_medium += math.degrees(arc)
    return {"min_radius": smallest, "tight_deg": below_tight, "medium_deg": below_medium}


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--tracks", default="road", help="a category (every track in it) or category/name items, "
                                                         "comma-separated")
    parser.add_argument("--tight", type=float, default=25.0, help="m")
    parser.add_argument("--medium", type=float, default=40.0, help="m")
    parser.add_argument("--track-dir", default=TRACK_DIR)
    parser.add_argument("--at", default="", help="TRACK:M[,M...]: the segment at each distance from the start")
    args = parser.parse_args()
    if args.at:
        track, _, distances = args.at.rpartition(":")
        path = os.path.join(args.track_dir, track, track.split("/")[-1] + ".xml")
        if not track or not os.path.exists(path):
            raise SystemExit("track_turns: --at needs TRACK:M with an installed track (no %s)" % path)
        for d in distances.split(","):
            try:
                metres = float(d)
            except ValueError:
                raise SystemExit("track_turns: --at's distances are metres, not %r" % d)
            print("%s at %s" % (track, where(path, metres)))
        return
    names = []
    for item in args.tracks.split(","):
        item = item.strip()
        if "/" in item:
            names.append(item)
        else:
            names += ["%s/%s" % (item, n) for n in sorted(os.listdir(os.path.join(args.track_dir, item)))]
    rows = []
    for name in names:
        path = os.path.join(args.track_dir, name, name.split("/")[-1] + ".xml")
        if not os.path.exists(path):
            raise SystemExit("track_turns: no %s" % path)
        rows.append((name, turns(path, args.tight, args.medium)))
    rows.sort(key=lambda r: -r[1]["tight_deg"])
    print("| track | tightest radius (m) | degrees turned below %g m | below %g m |" % (args.tight, args.medium))
    print("| --- | ---: | ---: | ---: |")
    for name, t in rows:
        print("| %s | %.1f | %.0f | %.0f |" % (name.split("/")[-1], t["min_radius"], t["tight_deg"], t["medium_deg"]))


if __name__ == "__main__":
    main()
