#!/usr/bin/env python3
"""The random rule's population as a birth-death process (Calibration page,
"H1 over the paper's length against C5").

usage: random_rule_growth.py SWEEP_DIR [SWEEP_DIR ...]

Part 1 checks, on every finished homeostasis_random run of the campaign sweeps
given, the prediction for the net growth over k fate cycles:

    (divisions - deaths) / N0  =  (2P - 1) p^2 k   (draw Sequential)
                               =   2P     p^2 k   (draw Exclusive)

(P = protect_cycles: daughters cannot die for P cycles but can divide), with the
birth-death noise sqrt(deaths + divisions) / N0 as its standard error.

Part 2 extrapolates each point to the full protocol's homeostasis, 5e5
acceptances: k = 5e5 / cycle (a Proposals clock scaled by the run's own
proposals per acceptance), drift as above, noise sd sqrt(2 p k / N0), and the
chance that the end lies within +-10 % (an upper bound for the whole run)."""
import csv, glob, json, math, re, statistics as st, sys

FULL = 5e5  # acceptances of the full protocol's homeostasis runs


def phi(x):
    return 0.5 * (1 + math.erf(x / math.sqrt(2)))


def runs(dirs):
    for d in dirs:
        results = {r['point']: r for r in csv.DictReader(open(f'{d}/results.csv')) if r['status'] == 'done'}
        for f in sorted(glob.glob(f'{d}/runs/*-s*/homeostasis/homeostasis_random_s*/summary.json')):
            run = f.rsplit('/', 1)[0]
            point = run.split('/runs/')[1].split('-s')[0]
            if point not in results:
                continue
            s = json.load(open(f))
            ron = open(run + '/scenario.resolved.ron').read()
            yield dict(
                point=point, row=results[point], summary=s, pop=s['observers']['population'],
                p=float(re.search(r'name: "random",\s*params: \(p: ([0-9.e-]+)', ron).group(1)),
                cycle=int(re.search(r'cycle: (\d+)', ron).group(1)),
                clock=re.search(r'clock: (\w+)', ron).group(1),
                draw=re.search(r'draw: (\w+)', ron).group(1),
                protect=int(re.search(r'protect_cycles: (\d+)', ron).group(1)),
            )


def factor(r):
    return 2 * r['protect'] - 1 if r['draw'] == 'Sequential' else 2 * r['protect']


def per_acceptance(r):
    s = r['summary']
    return 1.0 if r['clock'] == 'Acceptances' else s['stats']['proposals'] / s['acceptances']


all_runs = list(runs(sys.argv[1:]))
print('# Part 1: net growth of the random rule against (2P-1) p^2 k')
z, z0, ratio = [], [], []
for r in all_runs:
    s, pop = r['summary'], r['pop']
    ticks = s['acceptances'] if r['clock'] == 'Acceptances' else s['stats']['proposals']
    k = ticks // r['cycle']
    n0 = pop['n_start']
    net = (pop['divisions'] - pop['deaths']) / n0
    pred = factor(r) * r['p'] ** 2 * k
    noise = math.sqrt(pop['divisions'] + pop['deaths']) / n0
    if noise > 0:
        z.append((net - pred) / noise)
        z0.append(net / noise)
    if pred > 0.02:
        ratio.append(net / pred)
print(f'{len(all_runs)} runs; (net - prediction) / noise: mean {st.mean(z):.2f}, sd {st.stdev(z):.2f}')
print(f'without the protection term (prediction 0): mean {st.mean(z0):.2f}, sd {st.stdev(z0):.2f}')
print(f'{len(ratio)} runs with a prediction above 2 %: net / prediction, median {st.median(ratio):.2f}')

print('\n# Part 2: the random rule over 5e5 acceptances, one line per point (its first seed)')
seen, rows = set(), []
for r in all_runs:
    if r['point'] in seen:
        continue
    seen.add(r['point'])
    k = FULL * per_acceptance(r) / r['cycle']
    drift = factor(r) * r['p'] ** 2 * k
    sd = math.sqrt(2 * r['p'] * k / r['pop']['n_start'])
    inside = phi((0.1 - drift) / sd) - phi((-0.1 - drift) / sd)
    rows.append((r['point'][:8], r['row']['claims.C5'] or '-', r['row']['claims.H1'] or '-',
                 r['row']['claims.held'], r['p'], r['cycle'], r['clock'], r['p'] * per_acceptance(r) / r['cycle'],
                 k, drift, sd, inside))
rows.sort(key=lambda x: -x[-1])
print('point     C5 H1 held  p       cycle clock        p/cycle per acc.  k     drift   sd     P(end within 10 %)')
for x in rows:
    if x[1] == '1' or x[-1] > 0.5:
        print('%s  %s  %s  %2s   %.4f %6d %-12s %.2e %9.0f %+.3f %.3f %.3f' % x)
print(f'{len(rows)} points; {sum(x[-1] > 0.5 for x in rows)} with P > 0.5; C5 points: '
      + ', '.join(f'{x[0]} {x[-1]:.3f}' for x in rows if x[1] == '1'))

print('\n# Part 3: every fate rule, net growth per expected death mark of a cell, (divisions - deaths)/N0 / (p k)')
groups = {}
for d in sys.argv[1:]:
    for rule in ['area', 'perimeter', 'random', 'shape']:
        for f in glob.glob(f'{d}/runs/*-s*/homeostasis/homeostasis_{rule}_s*/summary.json'):
            s = json.load(open(f)); pop = s['observers']['population']
            ron = open(f.rsplit('/', 1)[0] + '/scenario.resolved.ron').read()
            params = re.search(r'fate: \(\s*name: "%s",\s*params: \(([^)]*)\)' % rule, ron).group(1)
            p = float(re.search(r'p: ([0-9.e-]+)', params).group(1))
            form = re.search(r'death_form: (\w+)', params)
            p0 = re.search(r'p0: (\w+)', params)
            cycle = int(re.search(r' cycle: (\d+)', ron).group(1))
            ticks = s['acceptances'] if 'clock: Acceptances' in ron else s['stats']['proposals']
            k = ticks // cycle
            if p * k == 0 or not 0.51 < pop['final_rel'] < 1.49:
                continue  # no fate event, or stopped at the band
            key = (rule, form.group(1) if form else '-', p0.group(1) if p0 else '-')
            groups.setdefault(key, []).append((pop['divisions'] - pop['deaths']) / pop['n_start'] / (p * k))
for key, v in sorted(groups.items()):
    q = st.quantiles(v, n=4) if len(v) > 1 else [v[0]] * 3
    print('%-10s form %-12s p0 %-12s %3d runs: median %+.3f, quartiles %+.3f .. %+.3f' % (*key, len(v), st.median(v), q[0], q[2]))
