#!/usr/bin/env python3
"""Do two reproductions agree statistically? (before a change that moves results)

    scripts/compare_reproductions.py OLD_DIR NEW_DIR [--t 2.78]

Reads each directory's report.json (`tessera reproduce`, the same mode and
replicates) and compares, for every stage and scenario variant, every value
the runs report (summary.json values: means, counts, trace measures, fits)
between OLD and NEW with Welch's t over the replicates (seeds 1, 2, ...).

With 3 replicates on each side, Welch's t has about 4 degrees of freedom, and
|t| > 2.78 has probability 5 % when both sides sample the same distribution;
so about 5 % of the values should exceed it even when nothing changed (more
if values are correlated, which many are). Values equal on both sides in
every replicate (counts, deterministic settings) are counted as identical.
Single-replicate stages (the strain-rate sweep) cannot be tested this way and
are listed by their relative difference only.

Prints the share above the threshold, the largest |t| per stage, the claims
and verdicts that differ, and exits 0 (it is a report, not a gate).
"""
import json
import math
import sys
from collections import defaultdict


def load(d):
    with open(f"{d}/report.json") as f:
        return json.load(f)


def groups(report):
    g = defaultdict(lambda: defaultdict(list))
    for run in report["runs"]:
        if run.get("error"):
            continue
        key = (run["stage"], run["variant"])
        for k, v in run["values"].items():
            if isinstance(v, (int, float)) and v is not None and math.isfinite(v):
                g[key][k].append(v)
    return g


def mean_var(v):
    n = len(v)
    m = sum(v) / n
    var = sum((x - m) ** 2 for x in v) / (n - 1) if n > 1 else float("nan")
    return m, var, n


def main():
    args = [a for a in sys.argv[1:] if not a.startswith("--")]
    t_crit = 2.78
    if "--t" in sys.argv:
        t_crit = float(sys.argv[sys.argv.index("--t") + 1])
    if len(args) != 2:
        print(__doc__)
        sys.exit(2)
    old, new = load(args[0]), load(args[1])
    go, gn = groups(old), groups(new)
    tested = identical = above = 0
    worst = defaultdict(lambda: (0.0, ""))
    single = []
    for key in sorted(set(go) & set(gn)):
        for k in sorted(set(go[key]) & set(gn[key])):
            a, b = go[key][k], gn[key][k]
            if a == b:
                identical += 1
                continue
            if len(a) < 2 or len(b) < 2:
                scale = max(abs(a[0]), abs(b[0]), 1e-300)
                single.append((abs(a[0] - b[0]) / scale, key, k))
                continue
            (ma, va, na), (mb, vb, nb) = mean_var(a), mean_var(b)
            se = math.sqrt(va / na + vb / nb)
            if se == 0.0:
                t = math.inf if ma != mb else 0.0
            else:
                t = abs(ma - mb) / se
            tested += 1
            if t > t_crit:
                above += 1
            stage = key[0]
            if t > worst[stage][0]:
                worst[stage] = (t, f"{key[1]} {k}: {ma:.6g} vs {mb:.6g}")
    print(f"values tested: {tested}; identical in every replicate: {identical}")
    share = above / tested if tested else float("nan")
    print(f"|t| > {t_crit}: {above} of {tested} ({100 * share:.1f} %; about 5 % expected if nothing changed)")
    for stage in sorted(worst):
        t, what = worst[stage]
        print(f"  largest |t| in {stage}: {t:.2f} ({what})")
    if single:
        single.sort(reverse=True)
        rel = sorted(x[0] for x in single)
        med = rel[len(rel) // 2]
        print(f"single-replicate values: {len(single)}, median relative difference {med:.3g}, largest {single[0][0]:.3g} ({single[0][1][1]} {single[0][2]})")
    vo = {(c["stage"], c["claim"]): c["verdict"] for c in old["comparisons"]}
    vn = {(c["stage"], c["claim"]): c["verdict"] for c in new["comparisons"]}
    changed = [(k, vo[k], vn[k]) for k in sorted(set(vo) & set(vn)) if vo[k] != vn[k]]
    print(f"verdicts that differ: {len(changed)} of {len(set(vo) & set(vn))}")
    for (stage, claim), a, b in changed:
        print(f"  {stage}: {claim}: {a} -> {b}")
    co = {c["id"]: c.get("outcome") for c in old["claims"]}
    cn = {c["id"]: c.get("outcome") for c in new["claims"]}
    diff = [(k, co[k], cn[k]) for k in sorted(set(co) & set(cn)) if co[k] != cn[k]]
    print(f"claims that differ: {len(diff)} of {len(set(co) & set(cn))}")
    for k, a, b in diff:
        print(f"  {k}: {a} -> {b}")


if __name__ == "__main__":
    main()
