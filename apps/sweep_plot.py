#!/usr/bin/env python3
"""Plots a slvs sweep: equilibrium, stability and simulation results against the parameters.

Usage: sweep_plot.py SWEEP_CSV SUMMARY_JSON OUTPUT_PNG

Embedded in the slvs binary; `slvs sweep` runs it. Four panels: the equilibrium's tilt error
(and the simulation's final tilt), its depth error, the stability numbers (max real part of the
closed-loop Jacobian's eigenvalues, min real part of eig(L_hat^+ L)) and the simulation's final
time. One parameter: curves against it. Two grid parameters: heat maps. More: curves against
the first, one per combination of the others (at most 12). Monte Carlo: scatter plots (against
the first parameter, or over the first two coloured by value). Exit codes: 0 done, 2 bad
input, 3 matplotlib cannot be imported.
"""
import math
import sys

from plot_common import (arguments, cell_edges, fail, import_pyplot, number, read_summary_and_csv,
                         save_png)

PANELS = [
    ("Equilibrium tilt error (deg)", ["eq_tilt_error_deg", "sim_final_tilt_deg"],
     ["equilibrium", "simulation end"]),
    ("Equilibrium depth error (m)", ["eq_depth_error"], ["equilibrium"]),
    ("Stability", ["stability_max_real", "lhat_l_min_real"],
     ["max Re eig(J)", "min Re eig(L_hat^+ L)"]),
    ("Simulation final time (s)", ["sim_t_final"], ["t_final"]),
]


def main(argv):
    csv_path, summary_path, png_path = arguments(
        argv, "sweep_plot.py SWEEP_CSV SUMMARY_JSON OUTPUT_PNG")
    plt = import_pyplot()
    import numpy  # a dependency of matplotlib

    summary, rows = read_summary_and_csv(summary_path, csv_path)
    if not rows:
        fail("%s is empty" % csv_path)
    header, body = rows[0], rows[1:]
    col = {name: [number(r[i]) if i < len(r) else math.nan for r in body]
           for i, name in enumerate(header)}
    keys = [p["key"] for p in summary.get("params", [])]
    if not keys or any(k not in col for k in keys):
        fail("the summary's parameters are not columns of %s" % csv_path)
    converged = [r[header.index("sim_converged")] == "1" if "sim_converged" in header else False
                 for r in body]
    monte_carlo = summary.get("mode") == "monte_carlo"

    fig, axes = plt.subplots(2, 2, figsize=(12, 9))
    axes = axes.ravel()
    x = col[keys[0]]
    if monte_carlo or len(keys) == 1 or len(keys) > 2:
        heat = False
    else:
        heat = True

    for ax, (title, names, labels) in zip(axes, PANELS):
        ax.set_title(title)
        if heat:
            name = names[0]
            values = col[name]
            xs = sorted(set(col[keys[0]]))
            ys = sorted(set(col[keys[1]]))
            nx, ny = len(xs), len(ys)
            grid = [[math.nan] * nx for _ in range(ny)]
            xi = {v: i for i, v in enumerate(xs)}
            yi = {v: i for i, v in enumerate(ys)}
            for a, b, v in zip(col[keys[0]], col[keys[1]], values):
                if a in xi and b in yi and yi[b] < ny and xi[a] < nx:
                    grid[yi[b]][xi[a]] = v
            im = ax.pcolormesh(cell_edges(xs), cell_edges(ys), numpy.ma.masked_invalid(grid),
                               cmap="viridis", shading="flat")
            fig.colorbar(im, ax=ax, label=labels[0])
            if name == "sim_t_final":
                bad = [(a, b) for a, b, c in zip(col[keys[0]], col[keys[1]], converged) if not c]
                if bad:
                    ax.plot([p[0] for p in bad], [p[1] for p in bad], "rx", markersize=5,
                            label="not converged")
                    ax.legend(loc="upper right", fontsize="small")
            ax.set_xlabel(keys[0])
            ax.set_ylabel(keys[1])
            continue
        if monte_carlo and len(keys) >= 2:
            values = col[names[0]]
            sc = ax.scatter(col[keys[0]], col[keys[1]], c=values, s=12, cmap="viridis")
            fig.colorbar(sc, ax=ax, label=labels[0])
            ax.set_xlabel(keys[0])
            ax.set_ylabel(keys[1])
            continue
        if monte_carlo:
            for name, label in zip(names, labels):
                ax.scatter(x, col[name], s=10, label=label)
        elif len(keys) == 1:
            for name, label in zip(names, labels):
                ax.plot(x, col[name], marker=".", label=label)
        else:
            # Curves against the first parameter, one per combination of the others.
            groups = {}
            for i in range(len(body)):
                groups.setdefault(tuple(col[k][i] for k in keys[1:]), []).append(i)
            name = names[0]
            for n, (combo, idx) in enumerate(sorted(groups.items())):
                if n >= 12:
                    break
                label = ", ".join("%s=%.4g" % (k, v) for k, v in zip(keys[1:], combo))
                ax.plot([x[i] for i in idx], [col[name][i] for i in idx], marker=".", label=label)
            ax.set_ylabel(labels[0])
            if len(groups) > 12:
                ax.set_title(title + " (first 12 of %d curves)" % len(groups))
        if name_is_stability(title):
            ax.axhline(0.0, color="black", linewidth=0.5)
        ax.set_xlabel(keys[0])
        ax.grid(True, alpha=0.3)
        if ax.get_legend_handles_labels()[0] and (len(keys) <= 3 or monte_carlo):
            ax.legend(loc="best", fontsize="x-small")

    mode = "Monte Carlo" if monte_carlo else "grid"
    fig.suptitle("%s: sweep (%s, %d points)" % (summary.get("scenario", "?"), mode, len(body)))
    fig.tight_layout()
    save_png(fig, png_path)
    return 0


def name_is_stability(title):
    return title.startswith("Stability")


if __name__ == "__main__":
    sys.exit(main(sys.argv))
