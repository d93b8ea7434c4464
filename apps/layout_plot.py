#!/usr/bin/env python3
"""Plots a `slvs optimise` report.json: the emitter mount seen from the front and the spots in
the image, for the optimised layout and the nominal cross.

Usage: layout_plot.py REPORT_JSON OUTPUT_PNG [TITLE]

Embedded in the slvs binary; `slvs optimise` runs it. Exit codes: 0 done, 2 bad input,
3 matplotlib cannot be imported.
"""
import json
import math
import sys


def fail(message, code=2):
    print("layout_plot.py: " + message, file=sys.stderr)
    sys.exit(code)


def main(argv):
    if len(argv) not in (3, 4):
        fail("usage: layout_plot.py REPORT_JSON OUTPUT_PNG [TITLE]")
    try:
        with open(argv[1]) as f:
            report = json.load(f)
    except (OSError, ValueError) as e:
        fail("cannot read %s: %s" % (argv[1], e))
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        from matplotlib.patches import Circle, Rectangle
    except Exception as e:  # ImportError, or a broken installation
        fail("cannot import matplotlib (%s)" % e, code=3)

    try:
        best = report["best"]
        cross = report["nominal_cross"]
        radius = report["design_space"]["mount_radius"]
        width = report["camera"]["width"]
        height = report["camera"]["height"]
        margin = report["constraints"]["image_margin_px"]
    except (KeyError, TypeError) as e:
        fail("%s: missing key %s" % (argv[1], e))

    fig, (ax_mount, ax_image) = plt.subplots(1, 2, figsize=(13, 5.6))

    # Mount: origins and where each direction points (its tilt, scaled to the mount).
    ax_mount.add_patch(Circle((0, 0), radius, fill=False, ls="--", color="0.5"))
    tmax = report["design_space"]["max_tilt_deg"]
    arrow = 0.5 * radius / max(math.tan(math.radians(tmax)), 1e-9)
    for layout, colour, marker, name in ((cross, "0.55", "s", "nominal cross"),
                                         (best, "C3", "o", "optimised")):
        first = True
        for k, laser in enumerate(layout["lasers"]):
            (ox, oy, _), (ux, uy, uz) = laser["origin"], laser["direction"]
            ax_mount.plot(ox, oy, marker, color=colour, ms=8, mfc="none" if layout is cross else colour,
                          label=name if first else None)
            first = False
            if abs(ux) + abs(uy) > 1e-12:
                ax_mount.annotate("", xy=(ox + arrow * ux / uz, oy + arrow * uy / uz), xytext=(ox, oy),
                                  arrowprops=dict(arrowstyle="->", color=colour))
            if layout is best:
                ax_mount.text(ox, oy, " %d" % (k + 1), color=colour, fontsize=9)
    ax_mount.plot(0, 0, "k+", ms=12)
    lim = 1.15 * radius
    ax_mount.set_xlim(-lim, lim)
    ax_mount.set_ylim(lim, -lim)  # camera frame: y down
    ax_mount.set_aspect("equal")
    ax_mount.set_xlabel("x (m)")
    ax_mount.set_ylabel("y (m)")
    ax_mount.set_title("mount (front view); arrows: direction tilt (%.0f deg = half the radius)" %
                       tmax, fontsize=9)
    ax_mount.legend(loc="upper center", bbox_to_anchor=(0.5, -0.12), ncol=2, fontsize=8)

    # Image: every constraint sample (grey), the tilt-0 samples coloured by depth, the cross at
    # the desired pose.
    ax_image.add_patch(Rectangle((0, 0), width, height, fill=False, color="k"))
    ax_image.add_patch(Rectangle((margin, margin), width - 2 * margin, height - 2 * margin,
                                 fill=False, ls=":", color="0.5"))
    level = 0
    for sample in best["spots"]:
        pts = [p for p in sample["pixels"] if p is not None]
        if not pts:
            continue
        xs, ys = [p[0] for p in pts], [p[1] for p in pts]
        label = sample["label"]
        if "tilt=0" in label or label == "desired":
            ax_image.plot(xs, ys, "o", color="C%d" % level, ms=7, label="optimised, " + label)
            for k, p in enumerate(sample["pixels"]):
                if p is not None and label == "desired":
                    ax_image.text(p[0], p[1], " %d" % (k + 1), fontsize=9, color="C%d" % level)
            level += 1
        else:
            ax_image.plot(xs, ys, ".", color="0.7", ms=4)
    for sample in cross["spots"]:
        if sample["label"] == "desired":
            pts = [p for p in sample["pixels"] if p is not None]
            ax_image.plot([p[0] for p in pts], [p[1] for p in pts], "s", color="0.4", mfc="none",
                          ms=8, label="nominal cross, desired")
    ax_image.set_xlim(-20, width + 20)
    ax_image.set_ylim(height + 20, -20)
    ax_image.set_aspect("equal")
    ax_image.set_xlabel("u (px)")
    ax_image.set_ylabel("v (px)")
    ax_image.set_title("spots (grey: tilted and initial-pose samples; dotted: margin)", fontsize=9)
    ax_image.legend(loc="upper center", bbox_to_anchor=(0.5, -0.12), ncol=2, fontsize=7)

    rows = ["%s: %.4g (cross %.4g)" % (row["term"], row["best"], row["nominal_cross"])
            for row in report["comparison"]
            if row["best"] is not None and row["nominal_cross"] is not None]
    fig.text(0.5, 0.01, "   ".join(rows), ha="center", fontsize=8)
    title = argv[3] if len(argv) == 4 else "slvs optimise"
    fig.suptitle(title + "  [" + report["features"] + " features]", fontsize=11)
    fig.tight_layout(rect=(0, 0.04, 1, 0.95))
    try:
        fig.savefig(argv[2], dpi=110)
    except OSError as e:
        fail("cannot write %s: %s" % (argv[2], e))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
