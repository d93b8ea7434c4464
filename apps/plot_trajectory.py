#!/usr/bin/env python3
"""Plots a slvs trajectory.csv: feature errors, applied velocities and the camera trajectory.

Usage: plot_trajectory.py TRAJECTORY_CSV OUTPUT_PNG [TITLE]

Embedded in the slvs binary (with apps/plot_common.py inlined); `slvs demo`,
`slvs simulate --plot` and `slvs plot` run it. Exit codes: 0 done, 2 bad input, 3 matplotlib
cannot be imported.
"""
import csv
import sys

from plot_common import arguments, fail, import_pyplot, number, save_png


def read_columns(path):
    try:
        with open(path, newline="") as f:
            rows = list(csv.reader(f))
    except OSError as e:
        fail("cannot read %s: %s" % (path, e.strerror))
    if not rows:
        fail("%s is empty" % path)
    header = rows[0]
    columns = {name: [] for name in header}
    for row in rows[1:]:
        for name, cell in zip(header, row):
            columns[name].append(cell)
    return header, columns


def main(argv):
    csv_path, png_path, title = arguments(
        argv, "plot_trajectory.py TRAJECTORY_CSV OUTPUT_PNG [TITLE]")
    plt = import_pyplot()

    header, columns = read_columns(csv_path)
    if "t" not in columns:
        fail("%s has no column 't'" % csv_path)
    t = [number(c) for c in columns["t"]]

    def series(name):
        return [number(c) for c in columns[name]]

    def has_values(name):
        return name in columns and any(c != "" for c in columns[name])

    fig, axes = plt.subplots(3, 1, figsize=(8, 10), sharex=True)

    errors = [n for n in header if n.startswith("e_")]
    for name in errors:
        axes[0].plot(t, series(name), label=name[2:])
    axes[0].axhline(0.0, color="black", linewidth=0.5)
    axes[0].set_ylabel("feature error s - s*")
    axes[0].set_title("Feature error")

    velocities = [("v_vx", "Vx (m/s)"), ("v_vy", "Vy (m/s)"), ("v_vz", "Vz (m/s)"),
                  ("v_wx", "Wx (rad/s)"), ("v_wy", "Wy (rad/s)"), ("v_wz", "Wz (rad/s)")]
    for name, label in velocities:
        if name in columns:
            axes[1].plot(t, series(name), label=label)
    axes[1].axhline(0.0, color="black", linewidth=0.5)
    axes[1].set_ylabel("applied screw")
    axes[1].set_title("Applied velocities")

    if has_values("px"):
        for name, label in (("px", "x"), ("py", "y"), ("pz", "z")):
            axes[2].plot(t, series(name), label=label)
        axes[2].set_ylabel("position (m)")
        axes[2].set_title("Camera position (world frame)")
    elif has_values("gamma"):
        for name in ("alpha", "beta", "gamma"):
            axes[2].plot(t, series(name), label=name)
        axes[2].set_ylabel("plane Z = alpha X + beta Y + gamma")
        axes[2].set_title("True plane in the camera frame (planar plant)")
    else:
        axes[2].set_title("No camera trajectory in this file")
    axes[2].set_xlabel("t (s)")

    for ax in axes:
        ax.grid(True, alpha=0.3)
        if ax.get_legend_handles_labels()[0]:
            ax.legend(loc="upper right", fontsize="small", ncol=2)
    if title:
        fig.suptitle(title)
    fig.tight_layout()
    save_png(fig, png_path)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
