"""Stripe features found against stripe borders and centres crossed (results/coded_light/run.sh).

    features.py TRUTH_CSV OUT_CSV WIDTH:LABEL:RUN_DIR ...

TRUTH_CSV: correspondences.csv of a dense scan of the same scene (every camera pixel with its true
projector column). The pattern has S stripes (coded/stripe_patterns.hpp): S = max(2, min(k^n + 1,
W // w)) with W the projector width ([projector] width of RUN_DIR/scenario.toml) and k^n + 1 the
length of the pattern's De Bruijn stripe sequence from the run's options (debruijn_stripes:
k = scan.debruijn_symbols, n = scan.debruijn_order; pages_debruijn: k = scan.pages_hues - 1,
n = scan.pages_order); columns past S w keep the last stripe's colour, so they hold no feature.
The real features are the borders u_p = k w, k = 1 .. S - 1, and the centres u_p = (k + 1/2) w,
k = 1 .. S - 2 (the stripes between two borders; the decoder finds a peak only between two
edges). Along each camera row, a border or centre is crossed between two neighbouring pixels
whose true columns straddle it. For each run, its decoded pixels (RUN_DIR/correspondences.csv)
are edges when the true column is within w / 4 of a border, else peaks; an edge counts when its
nearest border is a real one, a peak when its stripe is one of 1 .. S - 2, and the decoded pixels
near no real feature are counted apart (`outside`). Peaks are also counted by the hue of their
stripe (RUN_DIR/patterns/000.png). The RMS column offset u - u_true (projector px) of the edges
and of the peaks is given apart.
"""

import collections
import csv
import math
import sys
import tomllib

import numpy as np
from PIL import Image


def true_columns(path):
    rows = collections.defaultdict(list)
    with open(path) as f:
        for r in csv.DictReader(f):
            rows[int(r["cam_row"])].append((int(r["cam_col"]), float(r["true_proj_col"])))
    for v in rows.values():
        v.sort()
    return rows


def hue_name(rgb):
    name = "".join(n for n, level in zip("RGB", rgb) if level > 100)
    return {"R": "red", "G": "green", "B": "blue", "RG": "yellow", "GB": "cyan", "RB": "magenta", "RGB": "white"}.get(
        name, "black"
    )


def stripe_count(run):
    """S, the number of stripes of the run's pattern (coded/stripe_patterns.cpp)."""
    with open(run + "/scenario.toml", "rb") as f:
        scenario = tomllib.load(f)
    scan, width = scenario["scan"], scenario["projector"]["width"]
    if scan["pattern"] == "debruijn_stripes":
        sequence = scan["debruijn_symbols"] ** scan["debruijn_order"] + 1
    elif scan["pattern"] == "pages_debruijn":
        sequence = (scan["pages_hues"] - 1) ** scan["pages_order"] + 1
    else:
        raise ValueError(f"{run}: not a stripe pattern: {scan['pattern']}")
    return max(2, min(sequence, width // scan["stripe_width"]))


def main():
    truth = true_columns(sys.argv[1])
    out = sys.argv[2]
    lines = []
    hues_seen = []
    for spec in sys.argv[3:]:
        width, label, run = spec.split(":", 2)
        w = int(width)
        pattern = np.asarray(Image.open(run + "/patterns/000.png").convert("RGB"))
        stripes = stripe_count(run)

        def hue(stripe):
            col = min(int((stripe + 0.5) * w), pattern.shape[1] - 1)
            return hue_name(pattern[pattern.shape[0] // 2, col])

        # The pattern image agrees with S: the last border is a change of hue, none follows it.
        middle = pattern[pattern.shape[0] // 2]
        assert hue(stripes - 2) != hue(stripes - 1), (run, stripes)
        last = hue(stripes - 1)
        assert all(hue_name(c) == last for c in middle[(stripes - 1) * w:]), (run, stripes)

        borders = centres = 0
        centres_by_hue = collections.Counter()
        for v in truth.values():
            for (c0, u0), (c1, u1) in zip(v, v[1:]):
                if c1 != c0 + 1:
                    continue
                lo, hi = min(u0, u1), max(u0, u1)
                for k in range(math.floor(lo / w) + 1, math.floor(hi / w) + 1):
                    borders += 1 <= k <= stripes - 1
                for k in range(math.floor(lo / w - 0.5) + 1, math.floor(hi / w - 0.5) + 1):
                    if 1 <= k <= stripes - 2:
                        centres += 1
                        centres_by_hue[hue(k)] += 1
        edges = peaks = outside = 0
        edge_sq = peak_sq = 0.0
        peaks_by_hue = collections.Counter()
        with open(run + "/correspondences.csv") as f:
            for r in csv.DictReader(f):
                if r["true_proj_col"] == "":
                    continue
                t = float(r["true_proj_col"]) / w
                d2 = (float(r["proj_col"]) - float(r["true_proj_col"])) ** 2
                phase = t % 1.0
                if min(phase, 1.0 - phase) < 0.25:
                    if not 1 <= round(t) <= stripes - 1:
                        outside += 1
                        continue
                    edges += 1
                    edge_sq += d2
                else:
                    if not 1 <= math.floor(t) <= stripes - 2:
                        outside += 1
                        continue
                    peaks += 1
                    peak_sq += d2
                    peaks_by_hue[hue(math.floor(t))] += 1
        row = {
            "stripe_width": w,
            "run": label,
            "stripes": stripes,
            "borders_crossed": borders,
            "edges": edges,
            "edge_fraction": edges / borders,
            "centres_crossed": centres,
            "peaks": peaks,
            "peak_fraction": peaks / centres,
            "outside": outside,
            "edge_rms_offset_px": math.sqrt(edge_sq / edges) if edges else math.nan,
            "peak_rms_offset_px": math.sqrt(peak_sq / peaks) if peaks else math.nan,
        }
        for h, n in centres_by_hue.items():
            if peaks == 0:  # no luminance peaks in this pattern
                break
            if h not in hues_seen:
                hues_seen.append(h)
            row["peak_fraction_" + h] = peaks_by_hue[h] / n
        lines.append(row)
    columns = list(lines[0].keys())
    for h in hues_seen:
        if "peak_fraction_" + h not in columns:
            columns.append("peak_fraction_" + h)
    with open(out, "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=columns, restval="", lineterminator="\n")
        writer.writeheader()
        for row in lines:
            writer.writerow(
                {k: (f"{v:.4f}" if isinstance(v, float) else v) for k, v in row.items()}
            )


if __name__ == "__main__":
    main()
