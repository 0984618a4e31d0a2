#!/usr/bin/python3
"""How tight each TORCS track's turns are, from its own XML (the Main Track's segments): its tightest
radius and the degrees it turns below two radii. A training set's turns can then be
set beside the turns of the tracks a policy loses.

  scripts/track_turns.py [--tracks road] [--tight 25] [--medium 40] [--track-dir /usr/share/games/torcs/tracks]

A turn segment's radius may change along it (`end radius`); its smaller radius is the one counted.
Prints a Markdown table, the tightest tracks first.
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


def segments(root):
    """(smallest radius m, arc rad) of each main-track turn, in order."""
    main = next(s for s in root.iter("section") if s.get("name") == "Main Track")
    listed = next(s for s in main.findall("section") if s.get("name") == "Track Segments")
    for seg in listed.findall("section"):
        kind = next((a.get("val") for a in seg.findall("attstr") if a.get("name") == "type"), "str")
        if kind != "str":
            radius = number(seg, "radius")
            yield min(radius, number(seg, "end radius") or radius), number(seg, "arc") or 0.0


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
    args = parser.parse_args()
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
