#!/usr/bin/env python3
"""certify.png from certify.csv (run.sh): the certified fraction of the falsification bound, the
certified volume and the covered share of the sampled basin, vs the box width."""
import csv
import sys

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt

rows = list(csv.DictReader(open(sys.argv[1])))
fig, axes = plt.subplots(1, 3, figsize=(15, 4.5))
num = lambda x: float(x) if x not in ("", None) else float("nan")
for name, marker in [("decoupled", "o"), ("robust", "s")]:
    for mode, ls in [("single", "-"), ("cells", "--")]:
        r = [x for x in rows if x["set"] == name and x["mode"] == mode]
        if not r:
            continue
        s = [num(x["width_fraction"]) for x in r]
        label = f"{name}, {'one certificate' if mode == 'single' else 'cells'}"
        axes[0].plot(s, [num(x["fraction"]) if x["verdict"] == "certified" else 0.0 for x in r],
                     marker=marker, ls=ls, label=label + (" (smallest cell)" if mode == "cells" else ""))
        axes[1].plot(s, [num(x["common_volume"]) if x["verdict"] == "certified" else 0.0 for x in r],
                     marker=marker, ls=ls, label=label)
        axes[2].plot(s, [num(x["coverage_every"]) for x in r], marker=marker, ls=ls, label=label)
axes[0].axhline(0.9, color="k", lw=0.8, ls=":")
axes[0].set_ylabel("certified level / falsification bound")
axes[1].set_ylabel("volume certified for every p of the box (rad^2 m)")
axes[1].set_yscale("log")
axes[2].set_ylabel("share of sampled converging starts certified")
for ax in axes:
    ax.set_xscale("log")
    ax.set_xlabel("box width s (fx, fy in 1 +- 0.1 s; u0, v0 in +- 10 s px)")
    ax.legend(fontsize=7)
fig.suptitle("slvs certify: the default scenario, s* taught, work budgets (results/certify/run.sh)",
             fontsize=9)
fig.tight_layout()
fig.savefig(sys.argv[2], dpi=110)
