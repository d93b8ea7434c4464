#!/usr/bin/env python3
"""One row of results/certify/certify.csv from a certify output directory (run.sh).

Usage: row.py OUT_DIR SET MODE S CHECKED CHECK_SECONDS   |   row.py --header
For a cell certificate: level and bound are the centre cell's, fraction the smallest c_k / bound_k
over the cells, mean_fraction weighted by parameter volume; volume is the certified set's volume
(the centre cell's), common_volume that of the largest {V_centre <= t} inside every cell's set (a
p known only to lie in the box). coverage: the share of the sampled converging starts (slices
through x*, the box's centre p) inside the certified set; coverage_every: inside every cell's.
"""
import json
import math
import os
import sys

COLUMNS = ["set", "mode", "width_fraction", "verdict", "cells", "level", "bound", "fraction",
           "mean_fraction", "volume", "common_volume", "bound_confirmed", "coverage",
           "coverage_every", "work", "seconds", "checked", "check_seconds", "detail"]


def det3(a):
    return (a[0][0] * (a[1][1] * a[2][2] - a[1][2] * a[2][1])
            - a[0][1] * (a[1][0] * a[2][2] - a[1][2] * a[2][0])
            + a[0][2] * (a[1][0] * a[2][1] - a[1][1] * a[2][0]))


def volume(P, c):
    return 4.0 / 3.0 * math.pi * c ** 1.5 / math.sqrt(det3(P)) if c > 0 else 0.0


def main(argv):
    if argv[1:] == ["--header"]:
        print(",".join(COLUMNS))
        return 0
    out, set_name, mode, s, checked, check_seconds = argv[1:7]
    cert = json.load(open(os.path.join(out, "certificate.json")))
    run = json.load(open(os.path.join(out, "run.json")))
    certified = cert["verdict"] == "certified"
    row = dict(set=set_name, mode=mode, width_fraction=s, verdict=cert["verdict"], checked=checked,
               check_seconds=check_seconds, detail=cert["detail"].replace(",", ";"))
    basin = run.get("basin", {})
    conv = basin.get("converged", 0)
    if cert["format"] == "slvs-cell-certificate-1":
        sm = cert["summary"]
        cells = cert["cells"]
        row["cells"] = len(cells)
        centre = cells[sm.get("centre_cell", 0)] if cells else None
        row["fraction"] = sm["min_fraction"]
        row["mean_fraction"] = sm["mean_fraction"]
        row["bound_confirmed"] = "%d/%d" % (sm["cells_with_confirmed_bound"], len(cells))
        row["work"] = sm["work"]
        row["seconds"] = "%.1f" % run["seconds"]
        if certified and centre:
            row["level"], row["bound"] = centre["level"], centre["falsification_bound"]
            row["volume"] = volume(centre["candidate"]["P"], centre["level"])
            row["common_volume"] = row["volume"] * sm["common_volume_fraction"]
        if conv:
            row["coverage"] = basin["covered_by_centre_cell"] / conv
            row["coverage_every"] = basin["covered_by_every_cell"] / conv
    else:
        row["cells"] = 1
        fb = cert["falsification_bound"]
        row["level"], row["bound"] = cert["level"], fb
        row["fraction"] = cert["level"] / fb if certified and fb else 0.0
        row["mean_fraction"] = row["fraction"]
        row["volume"] = volume(cert["candidate"]["P"], cert["level"]) if certified else 0.0
        row["common_volume"] = row["volume"]
        row["bound_confirmed"] = "1/1" if cert.get("falsification_bound_confirmed") else "0/1"
        row["work"] = cert["stats"]["work"]
        row["seconds"] = "%.1f" % run["seconds_total"]
        if conv:
            row["coverage"] = row["coverage_every"] = basin["covered"] / conv
    print(",".join(str(row.get(c, "")) for c in COLUMNS))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
