#!/usr/bin/python3
"""altfront.py PREFIX: front = largest x where s>0.5 anywhere in y<H/4 (from 1-s snapshots)"""
import sys, numpy as np
SQ = np.sqrt(0.0981*0.2)
for pre in sys.argv[1:]:
    Z = np.load(pre + "_snaps.npz"); ks = sorted(Z.files)
    t = np.array([float(k[2:]) for k in ks]); xs = []
    for k in ks:
        s = Z[k]; nx, ny = s.shape; dx = 2.0/nx
        prof = s[:, :ny//4].max(axis=1); i = np.nonzero(prof > 0.5)[0][-1]
        a, b = prof[i], prof[i+1]; xs.append((i+0.5)*dx + (a-0.5)/(a-b)*dx)
    xs = np.array(xs)
    out = []
    for lo, hi in ((0.25, .45), (.5, 1.2), (1.2, 1.6)):
        m = (xs >= lo) & (xs <= hi)
        out.append("%.3f" % (np.polyfit(t[m], xs[m], 1)[0]/SQ) if m.sum() >= 3 and xs.max() > hi-0.02 else "--")
    print(pre, "Fr(a,b,c) with front = max over y<H/4:", out)
    print("  t:", " ".join("%.0f:%.3f" % p for p in zip(t, xs)))
