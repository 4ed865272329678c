#!/usr/bin/python3
"""tools/plot: the geodesic attitude error against an independent quaternion computation, at the
Euler singularity, and an end-to-end run on a synthetic output folder."""
import csv
import importlib.machinery
import importlib.util
import math
import os
import random
import subprocess
import tempfile
import unittest

PLOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "tools", "plot")
loader = importlib.machinery.SourceFileLoader("omav_plot", PLOT)
spec = importlib.util.spec_from_loader("omav_plot", loader)
plot = importlib.util.module_from_spec(spec)
loader.exec_module(plot)


def qmul(a, b):
    aw, ax, ay, az = a
    bw, bx, by, bz = b
    return (aw * bw - ax * bx - ay * by - az * bz, aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx, aw * bz + ax * by - ay * bx + az * bw)


def q_zyx(yaw, pitch, roll):
    """Independent of tools/plot: q = q_z(yaw) ⊗ q_y(pitch) ⊗ q_x(roll)."""
    qz = (math.cos(yaw / 2), 0.0, 0.0, math.sin(yaw / 2))
    qy = (math.cos(pitch / 2), 0.0, math.sin(pitch / 2), 0.0)
    qx = (math.cos(roll / 2), math.sin(roll / 2), 0.0, 0.0)
    return qmul(qmul(qz, qy), qx)


def angle_deg(q_ref, q):
    w, x, y, z = qmul((q_ref[0], -q_ref[1], -q_ref[2], -q_ref[3]), q)
    return math.degrees(2.0 * math.atan2(math.sqrt(x * x + y * y + z * z), abs(w)))


def cols_of(rows):
    keys = ["t_s", "yaw_rad", "pitch_rad", "roll_rad", "yaw_ref_rad", "pitch_ref_rad", "roll_ref_rad"]
    return {k: [r[i] for r in rows] for i, k in enumerate(keys)}


class GeodesicError(unittest.TestCase):
    def test_matches_quaternions_on_random_attitudes(self):
        rng = random.Random(7)
        rows = []
        for i in range(500):
            a = [rng.uniform(-math.pi, math.pi), rng.uniform(-math.pi / 2, math.pi / 2), rng.uniform(-math.pi, math.pi)]
            # Half of the references near the attitude (small errors: acos would lose them).
            if i % 2:
                b = [v + rng.gauss(0.0, 1e-4) for v in a]
            else:
                b = [rng.uniform(-math.pi, math.pi), rng.uniform(-math.pi / 2, math.pi / 2), rng.uniform(-math.pi, math.pi)]
            rows.append([0.01 * i] + a + b)
        got = plot.geodesic_error_deg(cols_of(rows))
        for r, e in zip(rows, got):
            want = angle_deg(q_zyx(*r[4:7]), q_zyx(*r[1:4]))
            self.assertAlmostEqual(e, want, delta=1e-9 + 1e-9 * want, msg=str(r))

    def test_hand_cases(self):
        d = math.radians
        rows = [[0.0, d(30), 0, 0, 0, 0, 0],          # yaw alone: 30°
                [0.0, 0, 0, d(180), 0, 0, 0],         # upside down: 180°
                [0.0, d(50), d(90), d(50), 0, d(90), 0]]  # at 90° pitch yaw and roll cancel: 0°
        got = plot.geodesic_error_deg(cols_of(rows))
        self.assertAlmostEqual(got[0], 30.0, places=9)
        self.assertAlmostEqual(got[1], 180.0, places=9)
        self.assertAlmostEqual(got[2], 0.0, places=6)
        # The Euler differences of the last row say 50° of yaw and roll error: the panel that
        # this error replaces near 90° of pitch.
        self.assertAlmostEqual(math.degrees(rows[2][1] - rows[2][4]), 50.0, places=9)


class EndToEnd(unittest.TestCase):
    def test_writes_the_plots_of_a_log_folder(self):
        header = ["t_s", "x_ref_m", "y_ref_m", "z_ref_m", "yaw_ref_rad", "pitch_ref_rad", "roll_ref_rad",
                  "x_m", "y_m", "z_m", "yaw_rad", "pitch_rad", "roll_rad", "fx_N", "fy_N", "fz_N",
                  "tx_Nm", "ty_Nm", "tz_Nm", "rotor0_rad_s", "tilt0_cmd_rad", "tilt0_rate_rad_s",
                  "tilt_cmd_rate_rad_s", "mode"]
        with tempfile.TemporaryDirectory() as tmp:
            with open(os.path.join(tmp, "log.csv"), "w", newline="") as f:
                w = csv.writer(f)
                w.writerow(header)
                for i in range(200):
                    t = 0.01 * i
                    row = [t, 0, 0, 1, 0, math.pi / 2 * t / 2, 0, 0.001, 0, 1, 0.01, math.pi / 2 * t / 2, 0.01,
                           0, 0, 44, 0, 0, 0, 600, 0.1, 0.0, 0.0, 1 if i < 100 else 5]
                    w.writerow(row)
            r = subprocess.run([PLOT, tmp], capture_output=True, text=True)
            self.assertEqual(r.returncode, 0, r.stderr)
            for name in ("tracking.png", "actuators.png", "errors_boxplot.png"):
                p = os.path.join(tmp, name)
                self.assertTrue(os.path.getsize(p) > 10000, name)


if __name__ == "__main__":
    unittest.main()
