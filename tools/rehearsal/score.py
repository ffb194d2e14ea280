"""Scores `tauwatch observe --json` output against a session's truth (`test_*.json`), by the
rules of `src/scoring.rs` (a detection within [t_start - 10 ms, t_end + 0.1 s] of an event;
later episodes in one event and episodes outside every event are false alarms; the link is right
when it is the hit link or the most distal one carrying >= 10 % of the peak true torque and
>= 1 N m). Prints the problems and the table row.

    python3 tools/rehearsal/score.py SESSION_DIR EVENTS.json
"""
import json
import os
import sys

d = sys.argv[1]
events = json.load(open(sys.argv[2]))['events']
tot = dict(events=0, found=0, coll=0, coll_found=0, kind=0, link=0, fa=0); delays = []
for name in sorted(f[:-5] for f in os.listdir(d) if f.startswith('test_') and f.endswith('.json')):
    truth = json.load(open(f'{d}/{name}.json')).get('events', [])
    eps = [e for e in events if e['log'] == name]
    owner = []
    for e in eps:
        o = next((k for k, t in enumerate(truth) if t['t_start'] - 0.01 <= e['t_detect'] <= t['t_end'] + 0.1), None)
        owner.append(o)
        if o is None:
            tot['fa'] += 1; print(f'  {name}: false alarm {e["kind"]} at {e["t_detect"]:.3f} link {e["link"]} peak {[round(x,2) for x in e["peak_lpob"]]}')
    for k, t in enumerate(truth):
        tot['events'] += 1
        if t['kind'] == 'collision': tot['coll'] += 1
        mine = [e for e, o in zip(eps, owner) if o == k]
        peak = t['peak_abs_tau_ext_Nm']
        if not mine:
            print(f'  {name}: missed {t["kind"]} link {t["link"]} at {t["t_start"]:.3f} peaks {[round(x,1) for x in peak]}'); continue
        tot['found'] += 1; tot['fa'] += len(mine) - 1
        f = mine[0]
        if f['kind'] == t['kind']: tot['kind'] += 1
        else: print(f'  {name}: {t["kind"]} at {t["t_start"]:.3f} reported as {f["kind"]}')
        m = max(peak)
        alt = next((i + 1 for i in reversed(range(6)) if peak[i] >= 0.1 * m and peak[i] >= 1.0), None)
        if f['link'] == t['link'] or f['link'] == alt: tot['link'] += 1
        else: print(f'  {name}: {t["kind"]} link {t["link"]} (alt {alt}) named {f["link"]}')
        if t['kind'] == 'collision':
            c = next((e for e in mine if e['kind'] == 'collision'), None)
            if c: tot['coll_found'] += 1; delays.append(1e3 * (c['t_detect'] - t['t_start']))
delays.sort()
med = delays[len(delays) // 2] if delays else float('nan')
print(f"| {os.path.basename(d)} | {tot['found']}/{tot['events']} | {tot['coll_found']}/{tot['coll']} | {tot['fa']} | {tot['kind']}/{tot['found']} | {tot['link']}/{tot['found']} | {med:.1f} | {max(delays) if delays else float('nan'):.1f} |")
