#!/usr/bin/env python3
"""Slices of a certified set {V <= c} over a sampled basin (slvs certify).

Usage: certify_plot.py CERTIFICATE_JSON BASIN_SLICES_CSV OUT_PNG
Exit 0 done, 2 bad input, 3 matplotlib cannot be imported.
"""
import csv
import json
import math
import sys


def main(argv):
    if len(argv) != 4:
        print("usage: certify_plot.py CERTIFICATE_JSON BASIN_SLICES_CSV OUT_PNG", file=sys.stderr)
        return 2
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("matplotlib cannot be imported", file=sys.stderr)
        return 3
    try:
        with open(argv[1]) as f:
            cert = json.load(f)
        with open(argv[2]) as f:
            rows = list(csv.DictReader(f))
    except (OSError, ValueError) as e:
        print(f"cannot read the inputs: {e}", file=sys.stderr)
        return 2
    # A cell certificate (slvs-cell-certificate-1): the cell holding the box's centre, where the
    # samples were simulated, and the intersection of every cell's set (an unknown p).
    others = []
    if cert.get("format") == "slvs-cell-certificate-1":
        cells = cert["cells"]
        if cert["verdict"] == "certified" and cells:
            others = [(k["candidate"]["P"], k["level"]) for k in cells]
            main_cell = cells[cert["summary"]["centre_cell"]]
        else:
            main_cell = cells[-1] if cells else None
        if main_cell is None:
            print("the cell certificate holds no cell", file=sys.stderr)
            return 2
        cert = dict(main_cell, verdict=cert["verdict"], parameters=cert["parameters"])
    P = cert["candidate"]["P"]
    x0 = cert["candidate"]["center"]
    c = cert["level"] if cert["verdict"] == "certified" else 0.0
    fig, axes = plt.subplots(1, 2, figsize=(11, 5))
    colors = {"converged": "tab:green"}
    for ax, (slice_name, i, j, k) in zip(axes, [("alpha_beta", 0, 1, 2), ("alpha_gamma", 0, 2, 1)]):
        pts = [r for r in rows if r["slice"] == slice_name]
        names = ["alpha", "beta", "gamma"]
        for cls in sorted({r["class"] for r in pts}):
            sel = [r for r in pts if r["class"] == cls]
            ax.scatter([float(r[names[i]]) for r in sel], [float(r[names[j]]) for r in sel], s=14,
                       color=colors.get(cls, None), marker="o" if cls == "converged" else "x",
                       label=f"sampled: {cls} ({len(sel)})")
        if c > 0:
            # {d : d' P d <= c} in the plane d_k = 0: a 2x2 quadratic form.
            a, b, d = P[i][i], P[i][j], P[j][j]
            tr, det = a + d, a * d - b * b
            xs, ys = [], []
            for t in range(201):
                th = 2 * math.pi * t / 200
                u, v = math.cos(th), math.sin(th)
                q = a * u * u + 2 * b * u * v + d * v * v
                r = math.sqrt(c / q)
                xs.append(x0[i] + r * u)
                ys.append(x0[j] + r * v)
            ax.plot(xs, ys, color="k", lw=2,
                    label=f"certified V <= {c:.4g}" + (" (centre cell)" if others else ""))
        if others:
            # Every cell's set contains a point x0 + r u (u in the slice) iff r^2 q_k(u) <= c_k.
            xs, ys = [], []
            for t in range(401):
                th = 2 * math.pi * t / 400
                u, v = math.cos(th), math.sin(th)
                r = min(math.sqrt(ck / (Pk[i][i] * u * u + 2 * Pk[i][j] * u * v + Pk[j][j] * v * v))
                        for Pk, ck in others)
                xs.append(x0[i] + r * u)
                ys.append(x0[j] + r * v)
            ax.plot(xs, ys, color="tab:blue", lw=1.5, ls="--",
                    label=f"certified for every p of the box ({len(others)} cells)")
        ax.plot([x0[i]], [x0[j]], "k*", ms=10, label="equilibrium")
        ax.set_xlabel(names[i])
        ax.set_ylabel(names[j])
        ax.set_title(f"slice {names[i]}-{names[j]} at {names[k]} = {x0[k]:.4g}")
        ax.legend(fontsize=7)
    keys = ", ".join(f"{p['key']} in [{p['lower']:g}, {p['upper']:g}]" for p in cert["parameters"])
    fig.suptitle(f"{cert['verdict']}: {keys}\n(samples: planar plant at the box centre)", fontsize=9)
    fig.tight_layout()
    fig.savefig(argv[3], dpi=110)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
