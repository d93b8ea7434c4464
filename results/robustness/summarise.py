#!/usr/bin/python3
"""Markdown tables of the robustness studies (results/robustness/run.sh), standard library only.

    summarise.py DIR

Reads DIR/{misalignment,calibration}-<set>/sweep.csv and DIR/basin-<set>-<case>/basin.csv and
prints, per sweep, the equilibrium kind counts and the final tilt and depth errors at the corners
of the swept box, and per basin, the share of each class and the median time to converge.
"""

import csv
import glob
import os
import statistics
import sys


def number(text):
    try:
        return float(text)
    except ValueError:
        return None


def fmt(x, digits=3):
    return "n/a" if x is None else f"{x:.{digits}g}"


def sweep_table(directory, study):
    lines = []
    paths = sorted(glob.glob(os.path.join(directory, f"{study}-*", "sweep.csv")))
    if not paths:
        return lines
    with open(paths[0], encoding="utf-8") as f:
        keys = next(csv.reader(f))[1:3]
    lines += [f"### {study}: {keys[0]} x {keys[1]}", "",
              "Final tilt error (deg) and depth error (mm) of the simulation, and the equilibrium "
              "(`eq`, with its tilt error), at each end of each key with the other at its error-free "
              "value, and at both maxima. Cells: final tilt, final depth error (simulation "
              "outcome; equilibrium kind, equilibrium tilt error).", ""]
    header_done = False
    for path in paths:
        name = os.path.basename(os.path.dirname(path))[len(study) + 1:]
        with open(path, encoding="utf-8") as f:
            rows = list(csv.DictReader(f))
        a = [number(r[keys[0]]) for r in rows]
        b = [number(r[keys[1]]) for r in rows]
        kinds = {k: sum(r["eq_kind"] == k for r in rows) for k in ("converged", "stalled", "not_found")}
        conv = sum(r["sim_converged"] == "1" for r in rows)
        lost = sum(r["sim_reason"] == "spot_lost" for r in rows)

        def at(va, vb):
            for r, x, y in zip(rows, a, b):
                if x == va and y == vb:
                    tilt = number(r["sim_final_tilt_deg"])
                    depth = number(r["sim_final_depth"])
                    de = None if depth is None else 1000 * (depth - 0.6)
                    return (f"{fmt(tilt)} deg, {fmt(de)} mm ({r['sim_reason']}; eq "
                            f"{r['eq_kind']}, {fmt(number(r['eq_tilt_error_deg']))} deg)")
            return "n/a"

        def nominal(key, values):  # the error-free value: 1 for scales, else 0
            target = 1.0 if key.endswith("scale") or "scale+" in key else 0.0
            return min(values, key=lambda v: abs(v - target))
        na, nb = nominal(keys[0], a), nominal(keys[1], b)
        corners = [(min(a), nb), (max(a), nb), (na, min(b)), (na, max(b)), (max(a), max(b))]
        corners = [c for i, c in enumerate(corners) if c not in corners[:i] and c != (na, nb)]
        if not header_done:
            head = " | ".join(f"({fmt(x)}, {fmt(y)})" for x, y in corners)
            lines += [f"| set | equilibria (converged / stalled / not found) | simulations "
                      f"converged | spot lost | {head} |",
                      "|---|---|---|---|" + "---|" * len(corners)]
            header_done = True
        cells = " | ".join(at(x, y) for x, y in corners)
        lines.append(f"| {name} | {kinds['converged']} / {kinds['stalled']} / {kinds['not_found']} "
                     f"| {conv} of {len(rows)} | {lost} | {cells} |")
    return lines + [""]


def curvature_table(directory):
    path = os.path.join(directory, "curvature-concave_cylinder", "sweep.csv")
    if not os.path.exists(path):
        return []
    with open(path, encoding="utf-8") as f:
        rows = list(csv.DictReader(f))
    lines = ["### Curvature limit: concave cylinder, R = 0.5 m", "",
             "docs/math.md 7.6 predicts the tilt gain across the axis 1 + kappa Z0 = 1 - Z0 / R.", "",
             "| Z0 (m) | equilibrium | max Re eig(J) | predicted -(1 - Z0/R) | verdict | simulation |",
             "|---|---|---|---|---|---|"]
    for r in rows:
        z0 = number(r["task.desired_depth"])
        if r["outcome"] != "ok":
            lines.append(f"| {fmt(z0)} | {r['outcome']}: {r['message']} | | | | |")
            continue
        lines.append(f"| {fmt(z0)} | {r['eq_kind']} | {fmt(number(r['stability_max_real']))} "
                     f"| {fmt(-(1 - z0 / 0.5))} | {r['stability']} | {r['sim_reason']} |")
    return lines + [""]


def basin_table(directory):
    paths = sorted(glob.glob(os.path.join(directory, "basin-*", "basin.csv")))
    if not paths:
        return []
    lines = ["### Basins: initial tilt about x and y, -80..80 deg", "",
             "| set | case | starts | converged | stalled | spot lost | diverged | time limit "
             "| median time to converge (s) |", "|---|---|---|---|---|---|---|---|---|"]
    for path in paths:
        name = os.path.basename(os.path.dirname(path))[len("basin-"):]
        feature_set, case = name.rsplit("-", 1)
        with open(path, encoding="utf-8") as f:
            rows = list(csv.DictReader(f))
        n = len(rows)

        def share(c):
            k = sum(r["class"] == c for r in rows)
            return f"{100.0 * k / n:.1f}%"
        times = [number(r["t_converged"]) for r in rows if number(r["t_converged"]) is not None]
        median = statistics.median(times) if times else None
        lines.append(f"| {feature_set} | {case} | {n} | {share('converged')} | {share('stalled')} "
                     f"| {share('spot_lost')} | {share('diverged')} | {share('time_limit')} "
                     f"| {fmt(median)} |")
    return lines + [""]


def main():
    if len(sys.argv) != 2:
        sys.stderr.write(__doc__)
        return 2
    directory = sys.argv[1]
    lines = ["# Robustness studies: the numbers", "",
             "Generated by `results/robustness/summarise.py` (called by `run.sh`) from the CSV "
             "files beside it.", ""]
    lines += sweep_table(directory, "misalignment") + sweep_table(directory, "calibration")
    lines += curvature_table(directory) + basin_table(directory)
    sys.stdout.write("\n".join(lines))
    return 0


if __name__ == "__main__":
    sys.exit(main())
