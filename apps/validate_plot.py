#!/usr/bin/env python3
"""Plots a slvs validate run: the image loop beside the analytic loop.

Usage: validate_plot.py VALIDATE_CSV OUTPUT_DIR

Embedded in the slvs binary; `slvs validate` runs it. Writes three PNG files into OUTPUT_DIR:
spot_error.png (|detected - true| of each spot with status ok, px, against t),
trajectory_difference.png (position difference, mm, and rotation difference, deg, between the
two loops, against t) and error_norm.png (|s - s*| of both loops, log scale). Exit codes: 0 done,
2 bad input, 3 matplotlib cannot be imported.
"""
import csv
import math
import os
import sys

from plot_common import arguments, fail, import_pyplot, number, save_png


def main(argv):
    csv_path, out = arguments(argv, "validate_plot.py VALIDATE_CSV OUTPUT_DIR")
    plt = import_pyplot()
    try:
        with open(csv_path, newline="") as f:
            rows = list(csv.DictReader(f))
    except OSError as e:
        fail("cannot read %s (%s)" % (csv_path, e))
    if not rows:
        fail("%s has no rows" % csv_path)
    for column in ("t", "dpos_mm", "drot_deg", "e_norm", "ref_e_norm"):
        if column not in rows[0]:
            fail("%s has no column %s" % (csv_path, column))
    t = [number(r["t"]) for r in rows]
    spots = 0
    while ("status%d" % (spots + 1)) in rows[0]:
        spots += 1

    fig, ax = plt.subplots(figsize=(8, 3.6))
    for k in range(1, spots + 1):
        err = [number(r["err%d" % k]) if r["status%d" % k] == "ok" else math.nan for r in rows]
        ax.plot(t, err, lw=1, label="spot %d" % k)
    ax.set_title("Spot error |detected - true| (ok detections)")
    ax.set_xlabel("t (s)")
    ax.set_ylabel("px")
    ax.grid(alpha=0.3)
    if spots:
        ax.legend(fontsize=8)
    fig.tight_layout()
    save_png(fig, os.path.join(out, "spot_error.png"))
    plt.close(fig)

    fig, axes = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
    axes[0].plot(t, [number(r["dpos_mm"]) for r in rows], lw=1, label="|p_image - p_analytic|")
    axes[0].set_title("Image loop vs analytic loop: position difference")
    axes[0].set_ylabel("mm")
    axes[1].plot(t, [number(r["drot_deg"]) for r in rows], lw=1, color="C1",
                 label="angle(R_a' R_i)")
    axes[1].set_title("Image loop vs analytic loop: rotation difference")
    axes[1].set_ylabel("deg")
    axes[1].set_xlabel("t (s)")
    for a in axes:
        a.grid(alpha=0.3)
        a.legend(fontsize=8)
    fig.tight_layout()
    save_png(fig, os.path.join(out, "trajectory_difference.png"))
    plt.close(fig)

    fig, ax = plt.subplots(figsize=(8, 3.6))
    for column, label in (("e_norm", "image loop"), ("ref_e_norm", "analytic loop")):
        values = [number(r[column]) for r in rows]
        ax.plot(t, [v if v > 0 else math.nan for v in values], lw=1, label=label)
    ax.set_yscale("log")
    ax.set_title("Task error |s - s*|")
    ax.set_xlabel("t (s)")
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=8)
    fig.tight_layout()
    save_png(fig, os.path.join(out, "error_norm.png"))
    plt.close(fig)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
