"""qrecover-plot on the 2.0 m/s wall hit (qrecover-sim --record --truth): every figure is a PNG of
1000 x 750 pixels that is not blank, and the printed summary (mode intervals, peak residual, the
threshold, the trajectory's extent) agrees with what the CSV files hold, read here on their own.
"""
import csv
import os
import struct
import subprocess
import sys
import tempfile
import unittest

import matplotlib.image
import numpy as np

FIGURES = ("trajectory.png", "acceleration.png", "attitude.png", "motors.png")
PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"


def columns(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(line for line in f if not line.startswith("#")))
    header = rows[0]
    return {name: [row[i] for row in rows[1:]] for i, name in enumerate(header)}


def png_size(path):
    with open(path, "rb") as f:
        head = f.read(24)
    if head[:8] != PNG_SIGNATURE or head[12:16] != b"IHDR":
        return None
    return struct.unpack(">II", head[16:24])


class PlotWall2p0(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.dir = tempfile.TemporaryDirectory(prefix="qrecover-plot-test-")
        d = cls.dir.name
        cls.record = os.path.join(d, "record.csv")
        cls.truth = os.path.join(d, "truth.csv")
        cls.out = os.path.join(d, "figures")
        scenario = os.path.join(os.environ["QRECOVER_SCENARIOS"], "wall_2p0.toml")
        sim = subprocess.run([os.environ["QRECOVER_SIM"], "--after", "1.5", "--record", cls.record,
                              "--truth", cls.truth, scenario], capture_output=True, text=True)
        assert sim.returncode == 0, sim.stdout + sim.stderr
        plot = subprocess.run([sys.executable, os.environ["QRECOVER_PLOT"], "--record", cls.record,
                               "--truth", cls.truth, "--scenario", scenario, "--config",
                               os.environ["QRECOVER_CONFIG"], "--title", "2.0 m/s", "--out",
                               cls.out], capture_output=True, text=True)
        assert plot.returncode == 0, plot.stdout + plot.stderr
        cls.summary = plot.stdout.splitlines()

    @classmethod
    def tearDownClass(cls):
        cls.dir.cleanup()

    def test_every_figure_is_a_png_of_the_size_asked_for_and_not_blank(self):
        for name in FIGURES:
            path = os.path.join(self.out, name)
            self.assertTrue(os.path.exists(path), name)
            self.assertEqual(png_size(path), (1000, 750), name)
            pixels = matplotlib.image.imread(path)[:, :, :3]
            self.assertEqual(pixels.shape, (750, 1000, 3), name)
            self.assertGreater(float(pixels.var()), 0.005, f"{name} is nearly blank")
            # Lines are drawn in colour, not only the black of the axes and the text (an empty
            # figure: 0 such pixels; the trajectory, the sparsest, about 580).
            saturation = pixels.max(axis=2) - pixels.min(axis=2)
            self.assertGreater(int((saturation > 0.3).sum()), 200, f"{name} has no coloured lines")
            self.assertIn(f"wrote {path}", self.summary)

    def test_the_mode_intervals_printed_are_the_records(self):
        record = columns(self.record)
        times = [int(t) * 1e-9 for t in record["time_ns"]]
        expected = []
        for t, mode in zip(times, record["mode"]):
            if expected and expected[-1][0] == mode:
                expected[-1][2] = t
            else:
                expected.append([mode, t, t])
        printed = [line.split() for line in self.summary if line.startswith("mode ")]
        self.assertEqual([p[1] for p in printed], [e[0] for e in expected])
        self.assertEqual([p[1] for p in printed],
                         ["NORMAL", "COLLISION", "IDLING", "RECOVERY", "NORMAL"])
        for p, e in zip(printed, expected):
            self.assertAlmostEqual(float(p[2]), e[1], places=3)
            self.assertAlmostEqual(float(p[3]), e[2], places=3)

    def test_the_peaks_printed_are_the_records(self):
        record = columns(self.record)
        residual = [float(v) for v in record["horizontal_residual_m_s2"]]
        line = next(s for s in self.summary if s.startswith("peak horizontal residual"))
        self.assertAlmostEqual(float(line.split()[3]), max(residual), places=2)
        self.assertGreater(max(residual), 9.80665, "the wall hit is above the 1 g threshold")
        for axis in "ned":
            values = np.array([float(v) for v in record[f"accel_{axis}"]])
            line = next(s for s in self.summary if s.startswith(f"peak accel_{axis}"))
            self.assertAlmostEqual(abs(float(line.split()[2])), np.abs(values).max(), places=2)
        self.assertTrue(any("threshold 1.000 g from" in s for s in self.summary), self.summary)

    def test_the_trajectory_printed_is_the_truths(self):
        truth = columns(self.truth)
        north = [float(v) for v in truth["x_m"]]
        line = next(s for s in self.summary if s.startswith("truth:"))
        self.assertIn(f"{len(north)} rows", line)
        self.assertIn("walls drawn 1", line)
        self.assertIn(f"north {min(north):.3f}..{max(north):.3f} m", line)


class PlotBadInput(unittest.TestCase):
    """A file qrecover-plot cannot read is an error naming the file, the line and the column."""

    def plot(self, text, option):
        with tempfile.TemporaryDirectory(prefix="qrecover-plot-bad-") as d:
            path = os.path.join(d, "in.csv")
            with open(path, "w") as f:
                f.write(text)
            run = subprocess.run([sys.executable, os.environ["QRECOVER_PLOT"], option, path,
                                  "--out", os.path.join(d, "out")], capture_output=True, text=True)
            return run.returncode, run.stderr.replace(path, "in.csv")

    def test_a_missing_column_is_named(self):
        status, error = self.plot("time_ns,x_m,y_m\n1,2,3\n", "--truth")
        self.assertEqual(status, 1)
        self.assertIn("in.csv: line 1: missing column(s) z_m", error)

    def test_a_missing_record_column_is_named(self):
        header = "time_ns,mode,qw,qx,qy,qz,rate_x,rate_y,rate_z,accel_n,accel_e,accel_d"
        status, error = self.plot(f"{header}\n1000,NORMAL,1,0,0,0,0,0,0,0,0,0\n", "--record")
        self.assertEqual(status, 1, error)
        self.assertIn("in.csv: line 1: missing column horizontal_residual_m_s2", error)

    def test_a_cell_that_is_no_number_is_named_with_its_line_past_comments(self):
        header = ",".join(["time_ns", "mode", "qw", "qx", "qy", "qz", "rate_x", "rate_y",
                           "rate_z", "accel_n", "accel_e", "accel_d", "horizontal_residual_m_s2",
                           "cmd1", "cmd2", "cmd3", "cmd4", "rpm1", "rpm2", "rpm3", "rpm4"])
        good = "1000,NORMAL,1,0,0,0" + ",0" * 15
        bad = "2000,NORMAL,1,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,fast,0,0"
        status, error = self.plot(f"# info header\n{header}\n{good}\n{bad}\n", "--record")
        self.assertEqual(status, 1, error)
        self.assertIn("in.csv: line 4: column rpm2: 'fast' is not a number", error)


if __name__ == "__main__":
    unittest.main()
