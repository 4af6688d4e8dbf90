#!/usr/bin/python3
"""scripts/check_baselines.py on hand-made figures (no runs): a worse figure beyond its tolerance
is a regression (exit 1), one within it passes, a better one passes and prints the improvement,
a missing run fails unless --subset, --write keeps the tolerances and measures the seed spread.

Usage (ctest): check_baselines_test.py SOURCE_DIR
"""
import json
import os
import shutil
import subprocess
import sys
import tempfile
import unittest

SCRIPT = None
HEADER = ("id,dataset,seed,variant,override,status,ate_mean,ate_std,ate_rmse,length_gt,length_est,matched,frames,"
          "lost_frames,reinitializations,keyframes,map_points,loops_true,loops_false\n")
TOLERANCES = {
    "ate_mean": {"worse": "higher", "rel": 0.5, "abs": 0.002},
    "length_error": {"worse": "higher", "abs": 0.003},
    "lost_frames": {"worse": "higher", "abs": 0},
    "reinitializations": {"worse": "higher", "abs": 0},
    "map_points": {"worse": "either", "rel": 0.15},
    "loops_true": {"worse": "lower", "abs": 0},
    "loops_false": {"worse": "higher", "abs": 0},
}


def row(run_id, ate, lost=0, points=1000, loops=("", "")):
    seed = run_id.split("_s")[1].split("__")[0]
    return "%s,tiny,%s,v,,done,%s,0,0,10,10.01,60,90,%d,0,10,%d,%s,%s\n" % (run_id, seed, ate, lost, points, *loops)


class CheckBaselinesTest(unittest.TestCase):
    def setUp(self):
        self.dir = tempfile.mkdtemp(prefix="vismap_baselines_")
        self.baseline = os.path.join(self.dir, "baseline.json")
        self.metrics = os.path.join(self.dir, "metrics.csv")
        self.write_metrics([row("tiny_s1__v", 0.010), row("tiny_s2__v", 0.014, points=1100)])
        with open(self.baseline, "w") as f:
            json.dump({"tolerances": TOLERANCES, "runs": {}}, f)
        self.assertEqual(self.check("--write").returncode, 0)

    def tearDown(self):
        shutil.rmtree(self.dir, ignore_errors=True)

    def write_metrics(self, rows):
        with open(self.metrics, "w") as f:
            f.write(HEADER + "".join(rows))

    def check(self, *args):
        return subprocess.run(["/usr/bin/python3", SCRIPT, self.metrics, self.baseline] + list(args),
                              capture_output=True, text=True)

    def test_write_keeps_tolerances_and_measures_the_seed_spread(self):
        with open(self.baseline) as f:
            b = json.load(f)
        self.assertEqual(b["tolerances"], TOLERANCES)
        self.assertEqual(sorted(b["runs"]), ["tiny_s1__v", "tiny_s2__v"])
        self.assertAlmostEqual(b["runs"]["tiny_s1__v"]["length_error"], 0.001)
        self.assertAlmostEqual(b["seed_spread"]["ate_mean"]["median"], 0.004)
        self.assertEqual(b["seed_spread"]["map_points"]["max"], 100)
        self.assertEqual(self.check().returncode, 0)

    def test_worse_beyond_the_tolerance_is_a_regression(self):
        self.write_metrics([row("tiny_s1__v", 0.016), row("tiny_s2__v", 0.014, points=1100)])  # +0.006 > 0.005
        out = self.check()
        self.assertEqual(out.returncode, 1, out.stdout)
        self.assertIn("REGRESSION tiny_s1__v ate_mean: 0.01 -> 0.016", out.stdout)
        self.write_metrics([row("tiny_s1__v", 0.010, lost=1), row("tiny_s2__v", 0.014, points=1100)])
        self.assertIn("REGRESSION tiny_s1__v lost_frames", self.check().stdout)
        self.write_metrics([row("tiny_s1__v", 0.010, points=1200), row("tiny_s2__v", 0.014, points=1100)])
        self.assertIn("REGRESSION tiny_s1__v map_points", self.check().stdout)  # either way: +20 % > 15 %

    def test_within_the_tolerance_passes_and_better_prints_the_improvement(self):
        self.write_metrics([row("tiny_s1__v", 0.0145), row("tiny_s2__v", 0.009, points=1100)])
        out = self.check()
        self.assertEqual(out.returncode, 0, out.stdout)
        self.assertIn("improvement tiny_s2__v ate_mean: 0.014 -> 0.009", out.stdout)
        self.assertNotIn("REGRESSION", out.stdout)

    def test_a_missing_run_fails_unless_subset(self):
        self.write_metrics([row("tiny_s1__v", 0.010)])
        self.assertEqual(self.check().returncode, 1)
        self.assertIn("REGRESSION tiny_s2__v: not in the metrics", self.check().stdout)
        self.assertEqual(self.check("--subset").returncode, 0)


if __name__ == "__main__":
    SCRIPT = os.path.join(os.path.abspath(sys.argv[1]), "scripts", "check_baselines.py")
    unittest.main(argv=sys.argv[:1], verbosity=2)
