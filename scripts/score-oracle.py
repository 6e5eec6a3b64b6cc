#!/usr/bin/env python3
# The ceiling of `coherence bench score`'s graded ranking when the noise itself is known
# (crates/analyze/src/bench/mod.rs cites it): python3 scripts/score-oracle.py (plain Python,
# about 5 CPU-s). Seeded; prints the Spearman quantiles over 400 simulated sets.
# Ceiling: an oracle that knows the clean policy sees each graded episode's AR(1) noise
# exactly (both action values, before clamping) and ranks the episodes by its mean square.
import random, math, statistics
rng = random.Random(12345)
levels = [0.0, 0.08, 0.16, 0.24, 0.32]
rho = 0.9
def ranks(v):
    idx = sorted(range(len(v)), key=lambda i: v[i]); r = [0.0]*len(v); i = 0
    while i < len(v):
        j = i
        while j + 1 < len(v) and v[idx[j+1]] == v[idx[i]]: j += 1
        for k in range(i, j+1): r[idx[k]] = (i + j) / 2.0
        i = j + 1
    return r
def spearman(a, b):
    ra, rb = ranks(a), ranks(b); ma, mb = statistics.fmean(ra), statistics.fmean(rb)
    num = sum((x-ma)*(y-mb) for x, y in zip(ra, rb))
    return num / math.sqrt(sum((x-ma)**2 for x in ra) * sum((y-mb)**2 for y in rb))
res = []
for rep in range(400):
    lv, sc = [], []
    for l in levels:
        for e in range(6):
            n = rng.randint(150, 400); tot = 0.0
            inn = math.sqrt(1 - rho*rho) * l
            for d in range(2):
                v = l * rng.gauss(0, 1)
                for t in range(n):
                    v = rho * v + inn * rng.gauss(0, 1); tot += v * v
            lv.append(l); sc.append(tot / n)
    res.append(spearman(lv, sc))
res.sort()
print("oracle rho over 400 sets: median %.3f, 5th percentile %.3f, min %.3f, share below 0.95 %.2f, below 0.90 %.3f" % (res[200], res[20], res[0], sum(r < 0.95 for r in res)/400, sum(r < 0.90 for r in res)/400))
