#!/usr/bin/env python3
"""Writes results/layouts/README.md (on stdout) from the N*_*/report.json files of run_study.sh.

Usage: make_table.py STUDY_DIR [TOTAL_SECONDS]
"""
import json
import os
import sys

OBJECTIVES = ["conditioning", "decoupling", "noise", "worst_tilt", "convergence", "mix"]
TERMS = ["conditioning", "decoupling", "noise", "worst_tilt", "convergence"]


def g(v, digits=4):
    if v is None:
        return "n/a"
    if isinstance(v, (int,)) and not isinstance(v, bool):
        return str(v)
    return "%.*g" % (digits, v)


def term_cells(layout):
    t, d = layout["terms"], layout["details"]
    return [
        "%s (c = %s)" % (g(t["conditioning"]), g(d["conditioning_ratio"])),
        g(t["decoupling"], 3),
        "%s (%s deg, %s mm)" % (g(t["noise"]), g(d["noise_tilt_std_deg"], 3),
                                g(d["noise_depth_std_mm"], 3)),
        g(t["worst_tilt"]),
        "%s (%d/%d; %s deg, %s mm)" % (g(t["convergence"]), d["converged_runs"],
                                       d["convergence_runs"], g(d["mean_residual_tilt_deg"], 3),
                                       g(d["mean_residual_depth_mm"], 3)),
    ]


def main(argv):
    root = argv[1]
    total = argv[2] if len(argv) > 2 else None
    runs = {}
    for n in (3, 4, 5, 6):
        for o in OBJECTIVES:
            path = os.path.join(root, "N%d_%s" % (n, o), "report.json")
            if os.path.exists(path):
                with open(path) as f:
                    runs[(n, o)] = json.load(f)
    if not runs:
        sys.exit("make_table.py: no report.json under " + root)
    any_run = next(iter(runs.values()))
    c = any_run["constraints"]
    s = any_run["settings"]
    d = any_run["design_space"]
    out = []
    w = out.append
    w("# Laser layout study")
    w("")
    w("Best layouts of N = 3, 4, 5, 6 lasers for the default scenario (`scenarios/default.toml`: "
      "640 x 480 px, f = 800 px, plane at Z* = %g m; nominal cross half-width 0.1 m), "
      "**%s features** (the scenario's `decoupled` set needs the cross), under each single "
      "objective and one weighted mix, against the nominal cross (4 parallel lasers) and the "
      "regular N-gon of parallel lasers at the same radius (the cross for N = 4). Definitions: "
      "`docs/layout.md`." % (c["desired_depth"], any_run["features"]))
    w("")
    w("Regenerate (from the repository root, after building; %s s wall clock on the 2-core "
      "build machine while other builds were running, i.e. about half a core):" %
      (total if total else "?"))
    w("")
    w("```sh")
    w("results/layouts/run_study.sh build/slvs")
    w("```")
    w("")
    w("Settings (the CLI defaults): origins in a disc of R = %g m on z = %g, directions in a "
      "%g deg cone, general (4N variables) parametrisation; every spot at least %g px inside the "
      "image and %g px from the others on %d sample planes (depths %g, %g, %g m x tilt 0 and %g deg "
      "at %d azimuths, plus the plane seen from the scenario's initial pose); origins %g m apart. "
      "noise: sigma = %g px; worst_tilt box: sensor rotation +-%g deg and translation +-%g m per "
      "axis, focal scale +-%g, principal point +-%g px (s* from the model); convergence: 8 starts "
      "tilted %g deg at Zmin and Zmax." % (
          d["mount_radius"], d["mount_z"], d["max_tilt_deg"], c["image_margin_px"],
          c["min_separation_px"], len(c["samples"]), c["min_depth"], c["desired_depth"],
          c["max_depth"], c["plane_tilt_deg"], c["tilt_azimuths"], c["min_origin_separation"],
          s["noise_px"], s["box_rotation_deg"], s["box_translation"], s["box_focal"],
          s["box_principal_px"], s["convergence_tilt_deg"]))
    w("")
    w("Budgets (per run; see `run_study.sh`): conditioning, decoupling, noise: 2 starts x "
      "(GN_ISRES 1500 + LN_COBYLA 1000 evaluations); worst_tilt and mix: 3 x (GN_CRS2_LM, "
      "penalised, 1000 + LN_COBYLA 800); convergence: 1 x (GN_ISRES 300 + LN_COBYLA 200). Each "
      "general run first solves the symmetric problem with the same budgets and polishes its "
      "best layout and the regular N-gon (LN_COBYLA). mix = conditioning + 0.05 noise + 0.05 "
      "worst_tilt. Seed 1, no time limit.")
    w("")
    w("Evaluation speed: `bench/bench_layout.cpp`, results of one run in `bench_layout.json` "
      "(`build/bench/bench_layout --benchmark_min_time=0.5 --benchmark_out=bench_layout.json "
      "--benchmark_out_format=json`); summary in `docs/layout.md` section 7.")
    w("")
    w("## Objective values")
    w("")
    w("J of the optimised objective (smaller is better) for the optimised layout, the regular "
      "N-gon and the nominal cross, with the search's cost.")
    w("")
    w("| N | objective | J optimised | J N-gon | J cross | vs N-gon | evaluations | time (s) | "
      "time to best (s) | evaluations/s | image margin (px) | min separation (px) |")
    w("|---|---|---|---|---|---|---|---|---|---|---|---|")
    for (n, o), r in sorted(runs.items(), key=lambda kv: (kv[0][0], OBJECTIVES.index(kv[0][1]))):
        best = r["best"]["objective"]
        poly = r["regular_polygon"]["objective"] if r["regular_polygon"] else r["nominal_cross"]["objective"]
        cross = r["nominal_cross"]["objective"]
        rel = "%+.1f%%" % (100 * (best / poly - 1)) if poly else ("0" if best == 0 else "n/a")
        sr = r["search"]
        m = r["best"]["constraint_margins"]
        w("| %d | %s | %s | %s | %s | %s | %d | %s | %s | %s | %s | %s |" % (
            n, o, g(best), g(poly), g(cross), rel, sr["evaluations"], g(sr["seconds"], 3),
            g(sr["seconds_to_best"], 3), g(sr["evaluations_per_second"], 3),
            g(m["image_margin_px"], 4), g(m["min_separation_px"], 4)))
    w("")
    w("## Every term of every layout")
    w("")
    w("conditioning = 1 - sigma_3/sigma_1 of L* (c = sigma_3/sigma_1); noise in milli-units "
      "(tilt std, depth std for 0.5 px); worst_tilt in degrees (90: some box sample has no "
      "equilibrium with every spot in the image); convergence = mean relative pose error left "
      "at T = 3/gain = 3 s (runs that kept every spot; mean residual tilt and depth error). "
      "Reference rows first.")
    w("")
    w("| N | layout | conditioning | decoupling | noise | worst_tilt (deg) | convergence |")
    w("|---|---|---|---|---|---|---|")
    ref = runs.get((4, "conditioning")) or any_run
    w("| 4 | nominal cross | " + " | ".join(term_cells(ref["nominal_cross"])) + " |")
    for n in (3, 5, 6):
        r = runs.get((n, "conditioning"))
        if r and r["regular_polygon"]:
            w("| %d | regular %d-gon | " % (n, n) + " | ".join(term_cells(r["regular_polygon"])) + " |")
    for (n, o), r in sorted(runs.items(), key=lambda kv: (kv[0][0], OBJECTIVES.index(kv[0][1]))):
        w("| %d | best for %s | " % (n, o) + " | ".join(term_cells(r["best"])) + " |")
    w("")
    seeds = []
    for name, base in (("conditioning", (4, "conditioning")), ("worst_tilt", (4, "worst_tilt"))):
        values = []
        if base in runs:
            values.append((1, runs[base]))
        for seed in range(2, 6):
            path = os.path.join(root, "seeds", "N4_%s_seed%d" % (name, seed), "report.json")
            if os.path.exists(path):
                with open(path) as f:
                    values.append((seed, json.load(f)))
        if len(values) > 1:
            seeds.append((name, values))
    if seeds:
        w("## Seed spread (N = 4)")
        w("")
        w("| objective | seed: J (evaluations, s) | max / min - 1 |")
        w("|---|---|---|")
        for name, values in seeds:
            js = [r["best"]["objective"] for _, r in values]
            cells = ", ".join("%d: %s (%d, %s)" % (seed, g(r["best"]["objective"], 5),
                                                  r["search"]["evaluations"],
                                                  g(r["search"]["seconds"], 3))
                              for seed, r in values)
            w("| %s | %s | %.2f%% |" % (name, cells, 100 * (max(js) / min(js) - 1)))
        w("")
    w("## Layouts")
    w("")
    w("Per laser: origin radius (mm) @ azimuth (deg), direction tilt (deg) @ azimuth (deg).")
    w("")
    w("| N | objective | lasers | plot |")
    w("|---|---|---|---|")
    import math
    for (n, o), r in sorted(runs.items(), key=lambda kv: (kv[0][0], OBJECTIVES.index(kv[0][1]))):
        cells = []
        for l in r["best"]["lasers"]:
            ox, oy, _ = l["origin"]
            cells.append("%.0f@%.0f, %.1f@%.0f" % (1000 * math.hypot(ox, oy),
                                                    math.degrees(math.atan2(oy, ox)),
                                                    l["tilt_deg"], l["azimuth_deg"]))
        w("| %d | %s | %s | [png](N%d_%s/layout.png) |" % (n, o, "; ".join(cells), n, o))
    w("")
    print("\n".join(out))


if __name__ == "__main__":
    main(sys.argv)
