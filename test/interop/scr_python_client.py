#!/usr/bin/python3
"""An SCR client written from the SCR competition manual, in the style of the public Python
clients (one socket, regular expressions, a hand-written track-following rule), driving our
robot module in the real TORCS: the interoperability check of scripts/test.sh.

It sends what such clients send and our own client never does: its own track-sensor angles,
five focus angles where the module uses one, the gear as "2.000", its keys in another order and
a key the protocol does not have. Checks: identified; 2000 steps driven on the track with no
packet refused as malformed; meta 1 answered with ***restart***; the next race identifies again.

  scr_python_client.py --race-script scripts/torcs_race.sh --driver-dir DIR [--port 3193] [--xml FILE]
"""
import argparse
import math
import os
import re
import shutil
import socket
import subprocess
import sys
import tempfile
import time

ANGLES = "-45 -19 -12 -7 -4 -2.5 -1.7 -1 -.5 0 .5 1 1.7 2.5 4 7 12 19 45"
GROUP = re.compile(r"\((\w+)((?:\s+[^()\s]+)+)\)")


def sensors_of(message):
    return {key: [float(v) for v in values.split()] for key, values in GROUP.findall(message)}


class Race:
    """One headless race from the package's launcher, its files kept to read the module's log."""

    def __init__(self, script, driver_dir, port, work):
        self.work = work
        self.process = subprocess.Popen(
            ["bash", script, "--driver-dir", driver_dir, "--port", str(port), "--laps", "3", "--work", work],
            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)

    def log(self):
        try:
            with open(os.path.join(self.work, "torcs.log"), errors="replace") as f:
                return f.read()
        except OSError:
            return ""

    def stop(self):
        if self.process.poll() is None:
            self.process.terminate()
            try:
                self.process.wait(10)
            except subprocess.TimeoutExpired:
                self.process.kill()
                self.process.wait()


def identify(sock, address, seconds=30.0):
    deadline = time.time() + seconds
    while time.time() < deadline:
        sock.sendto(("SCR(init %s)" % ANGLES).encode(), address)
        try:
            data, _ = sock.recvfrom(4096)
        except socket.timeout:
            continue
        if data.startswith(b"***identified***"):
            return True
    return False


def command(s, step):
    """The manual's simple driver: steer to the track axis, hold about 60 km/h, shift by rpm."""
    angle, pos, speed = s["angle"][0], s["trackPos"][0], s["speedX"][0]
    steer = max(-1.0, min(1.0, angle * 10.0 / math.pi - 0.30 * pos))
    accel = 0.6 if speed < 60.0 else 0.0
    gear = int(s["gear"][0])
    rpm = s["rpm"][0]
    if gear < 1 or (rpm > 7000 and gear < 6):
        gear = max(gear, 0) + 1
    elif rpm < 3000 and gear > 1:
        gear -= 1
    # Another order than the manual's, the gear as a float, five focus angles, and an unknown key.
    return "(meta 0)(steer %.4f)(accel %.3f)(gear %.3f)(brake 0)(clutch 0)(focus -90 -45 0 45 90)(horn %d)" % (
        steer, accel, gear, step % 2)


def drive(sock, address, steps):
    """Answers up to `steps` sensor packets; returns the packets answered, the last sensors and
    how many packets found the car off the track. Stops at a control message or silence."""
    answered, off_track, last = 0, 0, {}
    while answered < steps:
        try:
            data, _ = sock.recvfrom(4096)
        except socket.timeout:
            break
        text = data.decode(errors="replace").rstrip("\0")
        if text.startswith("***"):
            break
        last = sensors_of(text)
        off_track += abs(last["trackPos"][0]) > 1.0
        sock.sendto(command(last, answered).encode(), address)
        answered += 1
    return answered, last, off_track


def run(args):
    checks = []
    work = tempfile.mkdtemp(prefix="bamddpg_scr_python_")
    sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    sock.settimeout(1.0)
    address = ("127.0.0.1", args.port)
    race = Race(args.race_script, args.driver_dir, args.port, os.path.join(work, "race1"))
    try:
        checks.append(("identified", identify(sock, address), ""))
        steps, last, off_track = drive(sock, address, 2000)
        dist = last.get("distRaced", [0.0])[0]
        checks.append(("drove 2000 steps", steps == 2000, "%d steps, %.0f m raced" % (steps, dist)))
        checks.append(("stayed on the track and moved", off_track == 0 and dist > 500.0,
                       "%d steps off the track, %.0f m raced" % (off_track, dist)))
        sock.sendto(b"(meta 1)(accel 0)(brake 0)(gear 1)(steer 0)(clutch 0)(focus 0)", address)
        restart = False
        for _ in range(20):
            try:
                data, _ = sock.recvfrom(4096)
            except socket.timeout:
                break
            if data.startswith(b"***restart***"):
                restart = True
                break
        checks.append(("meta 1 answered with ***restart***", restart, ""))
        race.process.wait(30)
        log = race.log()
        bad = re.search(r"(\d+) bad packets", log)
        checks.append(("no command refused as malformed", bad is not None and bad.group(1) == "0",
                       bad.group(0) if bad else "no count in torcs.log"))
        # The launcher's job after a restart: a new race; the client identifies with it again.
        race = Race(args.race_script, args.driver_dir, args.port, os.path.join(work, "race2"))
        again = identify(sock, address)
        packets = drive(sock, address, 100)[0] if again else 0
        checks.append(("identified with the next race and drove on", again and packets == 100, "%d packets" % packets))
    finally:
        race.stop()
        sock.close()
        shutil.rmtree(work, ignore_errors=True)
    return checks


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--race-script", required=True)
    parser.add_argument("--driver-dir", required=True)
    parser.add_argument("--port", type=int, default=3193)
    parser.add_argument("--xml")
    args = parser.parse_args()
    checks = run(args)
    for name, passed, detail in checks:
        print("scr_python_client: %s: %s%s" % ("ok" if passed else "FAILED", name, " (%s)" % detail if detail else ""))
    failed = [name for name, passed, _ in checks if not passed]
    if args.xml:
        os.makedirs(os.path.dirname(args.xml), exist_ok=True)
        cases = "".join(
            '<testcase name="%s" classname="scr_python_client">%s</testcase>' % (
                name.replace('"', "'").replace("*", ""),
                "" if passed else '<failure message="%s"/>' % detail.replace('"', "'"))
            for name, passed, detail in checks)
        with open(args.xml, "w") as f:
            f.write('<?xml version="1.0"?>\n<testsuite name="scr_python_client" tests="%d" failures="%d" errors="0">%s</testsuite>\n'
                    % (len(checks), len(failed), cases))
    sys.exit(1 if failed else 0)


if __name__ == "__main__":
    main()
