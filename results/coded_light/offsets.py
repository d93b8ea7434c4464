"""Column offsets of decoded pixels against the truth (results/coded_light/run.sh).

    offsets.py OUT_CSV RUN_DIR ...

For each run (slvs scan output), over its decoded pixels that the true projector lights
(correspondences.csv), the offset d = u - u_true in projector pixels: its mean (a bias), its
standard deviation, and the share of pixels with |d| > 1 projector pixel (a stricter test than
the summary's wrong codes, which allow one code width: 8 to 16 px for the stripe and spot codes).
"""

import csv
import math
import os
import sys


def main():
    out = sys.argv[1]
    rows = []
    for run in sys.argv[2:]:
        n = 0
        total = total_sq = 0.0
        over = 0
        with open(os.path.join(run, "correspondences.csv")) as f:
            for r in csv.DictReader(f):
                if r["proj_col"] == "" or r["true_proj_col"] == "":
                    continue
                d = float(r["proj_col"]) - float(r["true_proj_col"])
                n += 1
                total += d
                total_sq += d * d
                over += abs(d) > 1.0
        mean = total / n if n else math.nan
        sd = math.sqrt(max(0.0, total_sq / n - mean * mean)) if n else math.nan
        rows.append({"id": os.path.basename(run.rstrip("/")), "lit_decoded": n,
                     "mean_offset_px": f"{mean:.4f}", "sd_offset_px": f"{sd:.4f}",
                     "offset_over_1px": f"{over / n:.5f}" if n else "nan"})
    with open(out, "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=list(rows[0].keys()), lineterminator="\n")
        writer.writeheader()
        writer.writerows(rows)


if __name__ == "__main__":
    main()
