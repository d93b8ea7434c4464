"""Plots of the coded-light comparison (results/coded_light/run.sh).

    plot.py DIR

Reads DIR/comparison.csv and DIR/pages_vs_debruijn.csv (table.py); writes DIR/comparison_error.png
(RMS error against points, one panel per condition), DIR/wrong_codes.png (wrong codes per pattern
and condition) and DIR/pages_vs_debruijn.png (the stripe sweeps).
"""

import csv
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

CONDITIONS = ["plane", "curved", "albedo", "noise"]


def read(path):
    with open(path) as f:
        return list(csv.DictReader(f))


def main():
    out = sys.argv[1]
    rows = read(os.path.join(out, "comparison.csv"))
    patterns = list(dict.fromkeys(r["pattern"] for r in rows))
    cmap = plt.get_cmap("tab20")
    colour = {p: cmap(i / max(1, len(patterns) - 1)) for i, p in enumerate(patterns)}

    # RMS error (correct codes) against points.
    fig, axes = plt.subplots(2, 2, figsize=(12, 9), sharex=True, sharey=True)
    for ax, condition in zip(axes.flat, CONDITIONS):
        for r in rows:
            if r["condition"] != condition or int(r["points"]) == 0 or r["rms_error_mm"] == "":
                continue
            one_shot = r["one_shot"] == "True"
            x, y = int(r["points"]), float(r["rms_error_mm"])
            ax.scatter(x, y, s=70, marker="o" if one_shot else "s",
                       facecolors=colour[r["pattern"]] if one_shot else "none",
                       edgecolors=colour[r["pattern"]], linewidths=1.8)
            ax.annotate(f"{r['pattern']} ({r['frames']})", (x, y), fontsize=7,
                        xytext=(4, 3), textcoords="offset points")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_title(condition)
        ax.grid(True, which="both", alpha=0.3)
    for ax in axes[1]:
        ax.set_xlabel("points (triangulated correspondences)")
    for ax in axes[:, 0]:
        ax.set_ylabel("RMS error of the correct codes (mm)")
    fig.suptitle("Coded structured light: points against RMS error (filled: one-shot; label: "
                 "pattern (frames))")
    fig.tight_layout()
    fig.savefig(os.path.join(out, "comparison_error.png"), dpi=110)
    plt.close(fig)

    # Wrong codes.
    fig, ax = plt.subplots(figsize=(12, 5))
    width = 0.2
    for k, condition in enumerate(CONDITIONS):
        values = {r["pattern"]: 100 * float(r["wrong_codes"]) for r in rows
                  if r["condition"] == condition}
        xs = [i + (k - 1.5) * width for i in range(len(patterns))]
        ax.bar(xs, [values[p] for p in patterns], width, label=condition)
    ax.set_yscale("symlog", linthresh=0.01)
    ax.set_ylim(0, 100)
    ax.set_xticks(range(len(patterns)))
    ax.set_xticklabels(patterns, rotation=30, ha="right")
    ax.set_ylabel("wrong codes (% of decoded pixels; linear below 0.01 %)")
    ax.set_title("Wrong codes: decoded farther than one code width from the truth")
    ax.legend()
    ax.grid(True, axis="y", alpha=0.3)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "wrong_codes.png"), dpi=110)
    plt.close(fig)

    # pages_debruijn against debruijn_stripes.
    sweep = read(os.path.join(out, "pages_vs_debruijn.csv"))
    style = {"debruijn_stripes": "s-", "pages_debruijn": "o-"}
    hue = {"debruijn_stripes": "tab:blue", "pages_debruijn": "tab:orange"}
    fig, axes = plt.subplots(2, 2, figsize=(11, 8))
    ax = axes[0, 0]
    for p in style:
        pts = [(int(r["stripe_width"]), int(r["points"])) for r in sweep
               if r["sweep"] == "width" and r["pattern"] == p]
        ax.plot(*zip(*pts), style[p], color=hue[p], label=p)
    pts = [(int(r["stripe_width"]), int(r["points"])) for r in sweep if r["sweep"] == "diagnose"]
    ax.plot(*zip(*pts), "o--", color="grey", label="pages_debruijn, min_signal 5")
    ax.set_xlabel("stripe width (projector px)")
    ax.set_ylabel("points")
    ax.set_title("plane, equal stripe widths")
    ax.legend(fontsize=8)
    for ax, key, label in ((axes[0, 1], "points", "points"),
                           (axes[1, 0], "rms_error_mm", "RMS error, correct codes (mm)"),
                           (axes[1, 1], "wrong_code_count", "wrong codes (count)")):
        for p in style:
            for w, dash in (("8", "-"), ("12", ":")):
                pts = [(float(r["read_noise"]), float(r[key]) if r[key] != "" else float("nan"))
                       for r in sweep if r["sweep"] == "noise" and r["pattern"] == p
                       and r["stripe_width"] == w]
                ax.plot(*zip(*pts), style[p][0] + dash, color=hue[p], label=f"{p}, width {w}")
        ax.set_xlabel("read noise (grey levels)")
        ax.set_ylabel(label)
        ax.set_title(f"plane, {label} vs noise")
        ax.legend(fontsize=8)
    for ax in axes.flat:
        ax.grid(True, alpha=0.3)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "pages_vs_debruijn.png"), dpi=110)
    plt.close(fig)


if __name__ == "__main__":
    main()
