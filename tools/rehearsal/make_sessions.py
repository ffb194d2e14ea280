"""Rehearsal sessions for a real arm (issue 16): the reallike sessions rewritten with a real
controller's difficulties at once, as the Doosan logs of the issue came.

    python3 tools/rehearsal/make_sessions.py REALLIKE_DIR OUT_DIR [NAME ...]

NAME is any of: current (heavy_friction_100hz as motor currents with joints 3 and 4 of the
wrong sign, joint 5's constant 60 % high and joint 6's 30 % low, torque ripple at 1x and 2x the
motor revolution), sensor (sensor_delay at 100 Hz with the torque 25 ms later still: about
86 ms late and smoothed), payload (payload_fast at 100 Hz), payload_current (payload_fast at
100 Hz with current's constants and ripple). Every log is written as a controller's own text
log: no header, blank-separated columns (time in ms, effort, q in deg, q̇ in deg/s), 3 % of
the rows swapped with the next, near-duplicate rows 4-7 ms after 2 % of the grid rows, and in
the test logs a 0.19 s gap 0.4 s before the end. The truth files are copied: the transforms
keep every event's time. Each session gets the input.toml that reads it
(`calibrate --input`). Standard library only; deterministic (seed 7).
"""
import csv
import gzip
import math
import os
import random
import shutil
import sys

GEAR = [120, 120, 100, 80, 80, 80]
KT = [0.09, 0.09, 0.075, 0.06, 0.06, 0.06]
WRONG = [1, 1, -1, -1, 1.6, 0.7]
RIPPLE = [(0.6, 0.3), (0.6, 0.3), (0.5, 0.25), (0.3, 0.15), (0.3, 0.15), (0.3, 0.15)]


def read(path):
    rows = list(csv.reader(gzip.open(path, "rt")))
    return [[float(x) for x in r] for r in rows[1:]]


def write_text(rows, path, gain, ripple, rng, gap_at_end, effort):
    out = []
    for r in rows:
        t, q, qd, tau = r[0], r[1:7], r[7:13], r[13:19]
        eff = []
        for j in range(6):
            x = tau[j]
            if ripple:
                th = GEAR[j] * q[j]
                a1, a2 = ripple[j]
                x += a1 * math.sin(th + 0.7 * j) + a2 * math.cos(2 * th + 0.3 * j)
            x *= gain[j]
            eff.append(x / (GEAR[j] * KT[j]) if effort == "current" else x)
        out.append([t] + eff + [math.degrees(v) for v in q] + [math.degrees(v) for v in qd])
    if gap_at_end:
        t_end = out[-1][0]
        out = [r for r in out if not (t_end - 0.59 < r[0] < t_end - 0.40 + 1e-9)]
    text = ["%10.0f " % (r[0] * 1e3) + " ".join("%15.6f" % v for v in r[1:]) for r in out]
    i = 1
    while i < len(text) - 1:
        if rng.random() < 0.03:
            text[i], text[i + 1] = text[i + 1], text[i]
            i += 2
        else:
            i += 1
    final = []
    for s in text:
        final.append(s)
        if rng.random() < 0.02:
            parts = s.split()
            parts[0] = "%10.0f" % (float(parts[0]) + rng.randint(4, 7))
            final.append(" ".join(parts))
    with open(path, "w") as f:
        f.write("\n".join(final) + "\n")


def make(reallike, out, name, src, gain, ripple, effort, decimate=1, extra_delay=0):
    dst = os.path.join(out, name)
    shutil.rmtree(dst, ignore_errors=True)
    os.makedirs(dst)
    rng = random.Random(7)
    folder = os.path.join(reallike, src)
    for f in sorted(os.listdir(folder)):
        if f.endswith(".json") or f.endswith(".labels.csv") or f == "robot.urdf":
            shutil.copy(os.path.join(folder, f), dst)
        if f.endswith(".csv.gz") and ".truth." not in f:
            rows = read(os.path.join(folder, f))
            if extra_delay:
                taus = [r[13:19] for r in rows]
                rows = [r[:13] + taus[max(0, k - extra_delay)] for k, r in enumerate(rows)]
            rows = rows[::decimate]
            base = f.split(".")[0]
            write_text(rows, os.path.join(dst, base + ".txt"), gain, ripple, rng,
                       base.startswith("test"), effort)
    motor = ("[input.motor]\ngear_ratio = %s\ntorque_constant = %s\n" % (GEAR, KT)
             if effort == "current" else "")
    column = "current" if effort == "current" else "tau"
    with open(os.path.join(dst, "input.toml"), "w") as f:
        f.write('[input]\nformat = "custom"\ndelimiter = "blanks"\nheader = false\ntime = "1"\n'
                'time_scale = 0.001\n%s = "{j+1}"\nq = "{j+7}"\nqd = "{j+13}"\n'
                'angle_unit = "deg"\n%s' % (column, motor))


SESSIONS = {
    "current": ("heavy_friction_100hz", WRONG, RIPPLE, "current", 1, 0),
    "sensor": ("sensor_delay", [1] * 6, None, "torque", 10, 25),
    "payload": ("payload_fast", [1] * 6, None, "torque", 10, 0),
    "payload_current": ("payload_fast", WRONG, RIPPLE, "current", 10, 0),
}

if __name__ == "__main__":
    if len(sys.argv) < 3:
        sys.exit(__doc__)
    reallike, out = sys.argv[1], sys.argv[2]
    for name in sys.argv[3:] or SESSIONS:
        src, gain, ripple, effort, decimate, delay = SESSIONS[name]
        make(reallike, out, name, src, gain, ripple, effort, decimate, delay)
        print("wrote", os.path.join(out, name))
