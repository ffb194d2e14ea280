"""Rewrites a folder of 1 kHz scenario CSVs (`examples/arm_session`) as a real controller's
text logs, with make_sessions.py's difficulties: every DEC-th row (default 10: 100 Hz), motor
currents through the constants GEAR and make_sessions' KT with the gains WRONG (default: joints 3
and 4 flipped, joint 5 60 % high, joint 6 30 % low) and torque ripple (RIPPLE=0: none), or
EFFORT=torque; degrees; 3 % of the rows swapped, near-duplicate rows, a 0.19 s gap before the
end of each test log. Writes input.toml beside them; the truth files are copied.

    python3 tools/rehearsal/controller_logs.py SRC_DIR OUT_DIR
"""
import csv
import os
import random
import shutil
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import make_sessions as ms  # noqa: E402

src, dst = sys.argv[1], sys.argv[2]
ms.GEAR = [float(x) for x in os.environ.get('GEAR', '120,120,100,80,80,80').split(',')]
wrong = [float(x) for x in os.environ.get('WRONG', '1,1,-1,-1,1.6,0.7').split(',')]
effort = os.environ.get('EFFORT', 'current')
ripple = ms.RIPPLE if effort == 'current' and os.environ.get('RIPPLE', '1') == '1' else None
dec = int(os.environ.get('DEC', '10'))
shutil.rmtree(dst, ignore_errors=True)
os.makedirs(dst)
rng = random.Random(7)
for f in sorted(os.listdir(src)):
    if f.endswith('.json'):
        shutil.copy(os.path.join(src, f), dst)
    if f.endswith('.csv'):
        rows = [[float(x) for x in r] for r in list(csv.reader(open(os.path.join(src, f))))[1:]]
        base = f[:-4]
        ms.write_text(rows[::dec], os.path.join(dst, base + '.txt'),
                      wrong if effort == 'current' else [1] * 6, ripple, rng,
                      base.startswith('test'), effort)
motor = ('[input.motor]\ngear_ratio = %s\ntorque_constant = %s\n' % (ms.GEAR, ms.KT)
         if effort == 'current' else '')
column = 'current' if effort == 'current' else 'tau'
with open(os.path.join(dst, 'input.toml'), 'w') as out:
    out.write('[input]\nformat = "custom"\ndelimiter = "blanks"\nheader = false\ntime = "1"\n'
              'time_scale = 0.001\n%s = "{j+1}"\nq = "{j+7}"\nqd = "{j+13}"\nangle_unit = "deg"\n%s'
              % (column, motor))
print('wrote', dst)
