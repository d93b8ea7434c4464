#!/usr/bin/env python3
"""Plots a slvs basin of attraction: the class of every start over the two tilt axes.

Usage: basin_plot.py BASIN_CSV SUMMARY_JSON OUTPUT_PNG

Embedded in the slvs binary; `slvs basin` runs it. One panel per depth (at most 12), for the
first combination of the other parameters; cells coloured by class. Exit codes: 0 done, 2 bad input, 3 matplotlib cannot be imported.
"""
import csv
import math
import sys

from plot_common import (arguments, cell_edges, fail, import_pyplot, number, read_summary_and_csv,
                         save_png)

CLASSES = ["converged", "stalled", "time_limit", "spot_lost", "diverged", "invalid"]
COLOURS = ["#2ca02c", "#ff7f0e", "#ffd92f", "#9e9e9e", "#d62728", "#000000"]
MAX_PANELS = 12


def main(argv):
    csv_path, summary_path, png_path = arguments(
        argv, "basin_plot.py BASIN_CSV SUMMARY_JSON OUTPUT_PNG")
    plt = import_pyplot()
    from matplotlib.colors import ListedColormap
    from matplotlib.patches import Patch

    summary, rows = read_summary_and_csv(summary_path, csv_path, csv.DictReader)
    if not rows:
        fail("%s has no points" % csv_path)
    params = summary.get("params", [])
    first = {k: rows[0][k] for k in params}
    rows = [r for r in rows if all(r[k] == v for k, v in first.items())]

    tx = sorted({number(r["tilt_x_deg"]) for r in rows})
    ty = sorted({number(r["tilt_y_deg"]) for r in rows})
    depths = sorted({number(r["depth"]) for r in rows})
    shown = depths[:MAX_PANELS]
    n = len(shown)
    cols = min(n, 4)
    lines = (n + cols - 1) // cols
    fig, axes = plt.subplots(lines, cols, figsize=(5.2 * cols + 1.5, 4.8 * lines + 0.8),
                             squeeze=False)
    cmap = ListedColormap(COLOURS)
    ix = {v: i for i, v in enumerate(tx)}
    iy = {v: i for i, v in enumerate(ty)}

    for p, depth in enumerate(shown):
        ax = axes[p // cols][p % cols]
        grid = [[math.nan] * len(tx) for _ in ty]
        for r in rows:
            if number(r["depth"]) != depth:
                continue
            c = r["class"]
            grid[iy[number(r["tilt_y_deg"])]][ix[number(r["tilt_x_deg"])]] = (
                CLASSES.index(c) if c in CLASSES else CLASSES.index("invalid"))
        ax.pcolormesh(cell_edges(tx), cell_edges(ty), grid, cmap=cmap, vmin=-0.5,
                      vmax=len(CLASSES) - 0.5, shading="flat")
        ax.set_xlabel("tilt_x (deg, about camera x)")
        ax.set_ylabel("tilt_y (deg, about camera y)")
        ax.set_title("depth %.4g m" % depth)
        ax.set_aspect("equal" if len(tx) > 1 and len(ty) > 1 else "auto")
    for p in range(n, lines * cols):
        axes[p // cols][p % cols].axis("off")
    counts = summary.get("counts", {}).get("class", {})
    handles = [Patch(color=COLOURS[i], label="%s (%d)" % (c, counts.get(c, 0)))
               for i, c in enumerate(CLASSES) if counts.get(c, 0) > 0 or c == "converged"]
    fig.legend(handles=handles, loc="lower center", ncol=len(handles), fontsize="small")
    title = "%s: basin of attraction (%s features, %s plant)" % (
        summary.get("scenario", "?"), summary.get("feature_set", "?"), summary.get("plant", "?"))
    if params:
        title += "\n" + ", ".join("%s=%s" % (k, v) for k, v in first.items())
    if len(depths) > MAX_PANELS:
        title += " (first %d of %d depths)" % (MAX_PANELS, len(depths))
    fig.suptitle(title)
    fig.tight_layout(rect=(0, 0.06, 1, 0.93 if params else 0.96))
    save_png(fig, png_path)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
