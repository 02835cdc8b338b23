#!/usr/bin/python3
"""analyse.py PREFIX [PREFIX ...] -- tables from ns2d.py *_front.txt output."""
import sys
import numpy as np

SQ = np.sqrt(0.0981 * 0.2)


def fit(t, x, lo, hi):
    m = (x >= lo) & (x <= hi)
    if m.sum() < 5 or x.max() < hi - 0.02:
        return None
    p = np.polyfit(t[m], x[m], 1)
    return p


def main():
    for pre in sys.argv[1:]:
        R = np.loadtxt(pre + "_front.txt")
        t, xf, xf1, xl, xl1 = R.T
        print("=" * 70)
        print(pre, " t_end=%.2f xf_end=%.4f" % (t[-1], xf[-1]))
        print("Front windows (bottom 2 cells | bottom 1 cell):")
        for name, (lo, hi) in dict(a=(0.25, 0.45), b=(0.5, 1.2),
                                   c=(1.2, 1.6)).items():
            out = []
            for x in (xf, xf1):
                p = fit(t, x, lo, hi)
                out.append("   --   " if p is None else
                           "U=%.4f Fr=%.3f" % (p[0], p[0] / SQ))
            print("  (%s) x_f in %.2f..%.2f: %s | %s" % (name, lo, hi, *out))
        # x_f table every 0.5 s
        tt = np.arange(0, t[-1] + 1e-9, 0.5)
        print("  t[s]   x_f(2c)  x_f(1c)  x_l(top2c)  U_loc(+-1s)  Fr_loc")
        for T in tt:
            m = np.abs(t - T) <= 1.0
            Ul = np.polyfit(t[m], xf[m], 1)[0] if (T >= 1.0 and T <= t[-1] - 1.0) else np.nan
            print("  %5.1f  %.4f   %.4f   %.4f      %.4f      %.3f" %
                  (T, np.interp(T, t, xf), np.interp(T, t, xf1),
                   np.interp(T, t, xl), Ul, Ul / SQ))
        # light front: early speed and wall hit
        p = fit(-t, xl, 0.05, 0.15)
        m = (xl >= 0.05) & (xl <= 0.15)
        if m.sum() > 5:
            p = np.polyfit(t[m], xl[m], 1)
            hit = np.nonzero(xl <= 0.0)[0]
            thit = t[hit[0]] if len(hit) else np.nan
            print("  light front: U=%.4f m/s (Fr=%.3f) over x_l 0.05..0.15;"
                  " x_l=0 (top-2-cell avg <0.5 in 1st cell) at t=%.2f s;"
                  " line extrapolates to 0 at t=%.2f s" %
                  (p[0], p[0] / SQ, thit, -p[1] / p[0]))


if __name__ == "__main__":
    main()
