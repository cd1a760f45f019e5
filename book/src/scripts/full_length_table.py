"""usage: full_length_table.py OUT_DIR
The Calibration page table: each point's four fate rules over 5e5 acceptances (min-max of N/N0,
or where the run left the band), from out/*/summary.json."""
import glob, json, re, sys
rows = {}
for f in sorted(glob.glob(sys.argv[1] + '/out/*/summary.json')):
    name = f.split('/')[-2]; pt, rule, _ = name.split('_')
    s = json.load(open(f)); pop = s['observers']['population']
    ron = open(f.rsplit('/', 1)[0] + '/scenario.resolved.ron').read()
    p = float(re.search(r'params: \((?:death_form: \w+, )?p: ([0-9.e-]+)', ron).group(1)) if rule != 'none' else 0
    cyc = int(re.search(r' cycle: (\d+)', ron).group(1))
    left = s['stop_reason'] != 'max_acceptances'
    cell = ('%.2f–%.2f' % (pop['min_rel'], pop['max_rel'])) + (' (left at %.0fk)' % (s['acceptances'] / 1000) if left else '')
    ok = pop['min_rel'] >= 0.9 and pop['max_rel'] <= 1.1 and not left
    rows.setdefault(pt, {})[rule] = (cell, ok)
    if rule == 'random':
        per = 1.0 if 'clock: Acceptances' in ron else s['stats']['proposals'] / s['acceptances']
        rows[pt]['rate'] = p * per / cyc
print('| point | p/cycle per acceptance | area | perimeter | random | shape | H1 over 5 × 10⁵ |')
print('|---|---:|---|---|---|---|---|')
for pt, r in sorted(rows.items(), key=lambda x: x[1].get('rate', 0)):
    cells = [r[k][0] + ('' if r[k][1] else ' ✗') for k in ['area', 'perimeter', 'random', 'shape']]
    allok = all(r[k][1] for k in ['area', 'perimeter', 'random', 'shape'])
    print('| `%s…` | %.1f × 10⁻⁶ | %s | %s |' % (pt, r['rate'] * 1e6, ' | '.join(cells), 'holds' if allok else 'fails'))

# The shape rule's runs: mean interior shape index at the start and over the run's second half.
import csv, statistics
print('\n| point | S at the start | S over the second half |')
print('|---|---:|---:|')
for f in sorted(glob.glob(sys.argv[1] + '/out/*_shape_s1/timeseries.csv')):
    S = [float(x['interior_mean_shape']) for x in csv.DictReader(open(f))]
    print('| `%s…` | %.3f | %.3f |' % (f.split('/')[-2].split('_')[0], S[0], statistics.mean(S[len(S) // 2:])))
