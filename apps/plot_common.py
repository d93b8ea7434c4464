# ---- apps/plot_common.py: the helpers of the slvs plot scripts ----
# Run from apps/, a script imports these helpers (`from plot_common import ...`). In the slvs
# binary (and in `slvs plot --print-script`) that import line is replaced by this file at build
# time (cmake/SlvsEmbedText.cmake), so each embedded script runs alone.
import csv
import json
import math
import os
import sys

_script = os.path.basename(sys.argv[0])  # the script's name in messages; arguments() sets it


def arguments(argv, usage):
    """The arguments of argv as the usage line names them: "NAME A B [C]" gives [a, b, c], c None
    when absent. Any other count fails with "usage: USAGE". NAME then prefixes every message."""
    global _script
    words = usage.split()
    _script = words[0]
    names = words[1:]
    required = len([w for w in names if not w.startswith("[")])
    if not required <= len(argv) - 1 <= len(names):
        fail("usage: " + usage)
    return argv[1:] + [None] * (len(names) + 1 - len(argv))


def fail(message, code=2):
    """Exits with code (2: bad input) after printing "NAME: message" on stderr."""
    print(_script + ": " + message, file=sys.stderr)
    sys.exit(code)


def import_pyplot():
    """matplotlib.pyplot on the Agg backend; exit 3 when matplotlib cannot be imported."""
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except Exception as e:  # ImportError, or a broken installation
        fail("cannot import matplotlib (%s)" % e, code=3)
    return plt


def number(cell):
    """The value of a CSV cell; NaN for an empty, missing (None) or non-numeric cell."""
    try:
        return float(cell)
    except (TypeError, ValueError):
        return math.nan


def read_summary_and_csv(summary_path, csv_path, reader=csv.reader):
    """(summary.json as a dict, the CSV rows as reader gives them); exit 2 when either cannot
    be read."""
    try:
        with open(summary_path) as f:
            summary = json.load(f)
        with open(csv_path, newline="") as f:
            rows = list(reader(f))
    except (OSError, ValueError) as e:
        fail("cannot read the inputs: %s" % e)
    return summary, rows


def cell_edges(values):
    """Cell edges around sorted grid values (midpoints; unit cells for a single value)."""
    if len(values) == 1:
        return [values[0] - 0.5, values[0] + 0.5]
    mids = [(a + b) / 2 for a, b in zip(values, values[1:])]
    return [2 * values[0] - mids[0]] + mids + [2 * values[-1] - mids[-1]]


def save_png(fig, path, dpi=100):
    """Writes fig to path as PNG; exit 2 when it cannot be written."""
    try:
        fig.savefig(path, format="png", dpi=dpi)
    except OSError as e:
        fail("cannot write %s: %s" % (path, e.strerror))
# ---- end of apps/plot_common.py ----
