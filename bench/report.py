#!/usr/bin/python3
"""Markdown report of the slvs benchmark results (Google Benchmark JSON), standard library only.

    report.py RESULTS_DIR [--output FILE]

Reads RESULTS_DIR/bench_{features,control,trajectory}.json (bench/run_benchmarks.sh writes them),
prints the report and writes it to FILE when given. Times are CPU time per iteration; when the
runs were repeated (--benchmark_repetitions) the medians are used. The ratios compare
benchmarks of the same run: finite-difference L / closed-form L per feature set, planar /
full-pose and discrete / continuous trajectory throughput. Exit status 1 if a file is missing or
unreadable or a benchmark reported an error.
"""

import argparse
import json
import os
import sys

PROGRAMS = ("bench_features", "bench_control", "bench_trajectory")
# Programs reported generically (one table each: time per iteration and every counter), in this
# order when their JSON is present: detection, basins, layouts, certification.
EXTRA_PROGRAMS = ("bench_detect", "bench_basin", "bench_layout", "bench_certify", "bench_coded")
LASER_SETS = ("plane3d", "points", "points_combination", "area_angles", "decoupled", "robust")
TO_NS = {"ns": 1.0, "us": 1e3, "ms": 1e6, "s": 1e9}


class Results:
    def __init__(self):
        self.runs = {}  # run name -> benchmark entry
        self.contexts = {}  # program -> context
        self.problems = []

    def load(self, directory, program):
        path = os.path.join(directory, program + ".json")
        try:
            with open(path, encoding="utf-8") as f:
                data = json.load(f)
        except (OSError, ValueError) as e:
            self.problems.append(f"{path}: {e}")
            return
        self.contexts[program] = data.get("context", {})
        medians = {}
        for b in data.get("benchmarks", []):
            name = b.get("run_name", b["name"])
            if b.get("error_occurred"):
                self.problems.append(f"{name}: {b.get('error_message', 'error')}")
                self.runs[name] = b
            elif b.get("run_type") == "aggregate":
                if b.get("aggregate_name") == "median":
                    medians[name] = b
            elif name not in self.runs:
                self.runs[name] = b
        self.runs.update(medians)

    def get(self, name):
        b = self.runs.get(name)
        if b is None or b.get("error_occurred"):
            return None
        return b

    def ns(self, name):
        b = self.get(name)
        return None if b is None else b["cpu_time"] * TO_NS[b.get("time_unit", "ns")]

    def counter(self, name, key):
        b = self.get(name)
        return None if b is None else b.get(key)

    def cell_time(self, name):
        t = self.ns(name)
        if t is not None:
            return fmt_time(t)
        b = self.runs.get(name)
        return "error" if b is not None else "missing"


def fmt_3(x):
    """Three significant figures, trailing zeros kept (1.50, 12.0, 639)."""
    if x >= 100:
        return f"{x:.0f}"
    return f"{x:.1f}" if x >= 10 else f"{x:.2f}"


def fmt_time(ns):
    for unit, scale in (("s", 1e9), ("ms", 1e6), ("µs", 1e3)):
        if ns >= scale:
            return f"{fmt_3(ns / scale)} {unit}"
    return f"{fmt_3(ns)} ns"


def fmt_ratio(a, b):
    if a is None or b is None or b == 0:
        return "n/a"
    return f"{a / b:.2f}"


def fmt_number(x):
    return "n/a" if x is None else fmt_3(x)


def header(results):
    ctx = next(iter(results.contexts.values()), {})
    lines = ["# slvs benchmarks", ""]
    if ctx:
        load = ", ".join(f"{x:.2f}" for x in ctx.get("load_avg", []))
        lines.append(
            f"Run {ctx.get('date', '?')} on {ctx.get('host_name', '?')}: "
            f"{ctx.get('num_cpus', '?')} CPUs at {ctx.get('mhz_per_cpu', '?')} MHz, "
            f"load average {load or '?'}, Google Benchmark library built as "
            f"{ctx.get('library_build_type', '?')}."
        )
    lines.append(
        "CPU time per iteration, one run (medians if repeated); ratios are between benchmarks "
        "of the same run."
    )
    return lines


def features_table(r):
    lines = [
        "",
        "## Features and interaction matrix, default plane, default initial pose",
        "",
        "Closed form: `feature_value` + `true_interaction` from a precomputed measurement. "
        "Baseline: the same s, L by central differences (12 extra spot casts + feature "
        "evaluations). `evaluate_pose`: spots + s + L + L_hat + control.",
        "",
        "| set | features | s + L closed form | s + L finite differences | FD / closed form "
        "| evaluate_pose | evaluate_pose / closed form |",
        "|---|---:|---:|---:|---:|---:|---:|",
    ]
    for s in LASER_SETS:
        cf, fd, ev = f"BM_FeaturesAndL/{s}", f"BM_FiniteDifferenceL/{s}", f"BM_EvaluatePose/{s}"
        dim = r.counter(cf, "features")
        lines.append(
            f"| {s} | {'n/a' if dim is None else int(dim)} | {r.cell_time(cf)} | "
            f"{r.cell_time(fd)} | {fmt_ratio(r.ns(fd), r.ns(cf))} | {r.cell_time(ev)} | "
            f"{fmt_ratio(r.ns(ev), r.ns(cf))} |"
        )
    ev = "BM_EvaluatePose/object_points"
    dim = r.counter(ev, "features")
    lines.append(
        f"| object_points | {'n/a' if dim is None else int(dim)} | – | – | – | "
        f"{r.cell_time(ev)} | – |"
    )
    return lines


def control_table(r):
    lines = [
        "",
        "## One discrete control period (evaluation + SE(3) update), default initial pose",
        "",
        "| set | full pose (`evaluate_pose`) | planar (`evaluate_plane`) | planar / full pose |",
        "|---|---:|---:|---:|",
    ]
    for s in ("decoupled", "robust"):
        full, planar = f"BM_ControlStep/{s}", f"BM_ControlStepPlanar/{s}"
        lines.append(
            f"| {s} | {r.cell_time(full)} | {r.cell_time(planar)} | "
            f"{fmt_ratio(r.ns(planar), r.ns(full))} |"
        )
    return lines


def trajectory_tables(r):
    lines = [
        "",
        "## Whole trajectories, decoupled set, to |s - s*| < 1e-6 (t_final 20 s, no samples kept)",
        "",
        "| trajectory | time | trajectories/s | sim steps | t converged (s) |",
        "|---|---:|---:|---:|---:|",
    ]
    cases = [
        ("continuous_full_pose", "continuous, full pose (CVODE)"),
        ("continuous_planar", "continuous, planar (CVODE)"),
        ("discrete_full_pose", "discrete T = 0.04 s, full pose"),
        ("discrete_planar", "discrete T = 0.04 s, planar"),
    ]
    tput = {}
    for key, label in cases:
        name = f"BM_Trajectory/{key}"
        tput[key] = r.counter(name, "items_per_second")
        steps = r.counter(name, "sim_steps")
        lines.append(
            f"| {label} | {r.cell_time(name)} | {fmt_number(tput[key])} | "
            f"{'n/a' if steps is None else int(steps)} | "
            f"{fmt_number(r.counter(name, 't_converged'))} |"
        )
    lines += [
        "",
        "| throughput ratio | value |",
        "|---|---:|",
        "| planar / full pose, continuous | "
        f"{fmt_ratio(tput['continuous_planar'], tput['continuous_full_pose'])} |",
        "| planar / full pose, discrete | "
        f"{fmt_ratio(tput['discrete_planar'], tput['discrete_full_pose'])} |",
        "| discrete / continuous, full pose | "
        f"{fmt_ratio(tput['discrete_full_pose'], tput['continuous_full_pose'])} |",
        "| discrete / continuous, planar | "
        f"{fmt_ratio(tput['discrete_planar'], tput['continuous_planar'])} |",
    ]
    return lines


def extra_table(r, directory, program):
    """Every benchmark of `program` with its CPU time and counters (the ratios these programs
    report, e.g. the detector's speed-up over SimpleBlobDetector, are counters computed in the
    same run)."""
    path = os.path.join(directory, program + ".json")
    if not os.path.exists(path):
        return []
    try:
        with open(path, encoding="utf-8") as f:
            data = json.load(f)
    except (OSError, ValueError) as e:
        r.problems.append(f"{path}: {e}")
        return []
    lines = ["", f"## {program}", "", "| benchmark | time | counters |", "|---|---|---|"]
    seen = set()
    skip = {"name", "run_name", "run_type", "family_index", "per_family_instance_index",
            "repetitions", "repetition_index", "threads", "iterations", "real_time", "cpu_time",
            "time_unit", "aggregate_name", "aggregate_unit", "label", "error_occurred",
            "error_message"}
    for b in data.get("benchmarks", []):
        name = b.get("run_name", b["name"])
        if b.get("run_type") == "aggregate" and b.get("aggregate_name") != "median":
            continue
        if name in seen and b.get("run_type") != "aggregate":
            continue
        seen.add(name)
        if b.get("error_occurred"):
            r.problems.append(f"{name}: {b.get('error_message', 'error')}")
            lines.append(f"| {name} | error | |")
            continue
        t = b["cpu_time"] * TO_NS[b.get("time_unit", "ns")]
        counters = ", ".join(f"{k} {v:.4g}" for k, v in b.items()
                             if k not in skip and isinstance(v, (int, float)))
        lines.append(f"| {name} | {fmt_time(t)} | {counters} |")
    return lines


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("results_dir")
    parser.add_argument("--output", help="also write the report to this file")
    args = parser.parse_args()

    results = Results()
    for program in PROGRAMS:
        results.load(args.results_dir, program)
    lines = header(results) + features_table(results) + control_table(results)
    lines += trajectory_tables(results)
    for program in EXTRA_PROGRAMS:
        lines += extra_table(results, args.results_dir, program)
    if results.problems:
        lines += ["", "## Problems", ""] + [f"- {p}" for p in results.problems]
    text = "\n".join(lines) + "\n"
    sys.stdout.write(text)
    if args.output:
        with open(args.output, "w", encoding="utf-8") as f:
            f.write(text)
    return 1 if results.problems else 0


if __name__ == "__main__":
    sys.exit(main())
