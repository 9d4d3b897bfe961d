#!/usr/bin/python3
"""qrecover-envelope-plot on five hits of the 2,000-hit sweep (seed 1; tests/montecarlo/data):
a PNG of the size it draws, not blank, and per panel the counts the CSV holds (the strategy
recovered 2 of the 3 hits at or above the CG that the baseline lost, 1 of the 2 below); a file
that is not a sweep's CSV is refused with its name."""
import os
import subprocess
import sys
import tempfile

import matplotlib.image

PLOT = os.environ["QRECOVER_ENVELOPE_PLOT"]
DATA = os.path.join(os.path.dirname(os.path.abspath(__file__)), "data", "envelope-sample.csv")


def main():
    failures = []
    with tempfile.TemporaryDirectory() as tmp:
        png = os.path.join(tmp, "envelope.png")
        out = subprocess.run([PLOT, DATA, png], capture_output=True, text=True)
        if out.returncode != 0:
            sys.exit(f"FAIL: exit {out.returncode}: {out.stderr}")
        for line in ("strategy, at or above the CG: 3 hits, 2 recovered",
                     "baseline, at or above the CG: 3 hits, 0 recovered",
                     "strategy, below the CG: 2 hits, 1 recovered",
                     "baseline, below the CG: 2 hits, 1 recovered"):
            if line not in out.stdout.splitlines():
                failures.append(f"missing line '{line}' in:\n{out.stdout}")
        image = matplotlib.image.imread(png)
        if image.shape[:2] != (900, 1200):
            failures.append(f"size {image.shape[:2]}, not 900 x 1200")
        if image.std() < 0.05:
            failures.append("the figure is blank")
        bad = subprocess.run([PLOT, PLOT, png], capture_output=True, text=True)
        if bad.returncode == 0 or f"{PLOT}: not a qrecover-montecarlo --csv file" not in bad.stderr:
            failures.append(f"a script taken for a CSV: exit {bad.returncode}, '{bad.stderr}'")
    for f in failures:
        print("FAIL:", f)
    if failures:
        sys.exit(1)
    print("envelope_plot_test: passed")


if __name__ == "__main__":
    main()
