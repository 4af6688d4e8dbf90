#!/usr/bin/python3
"""scripts/table62.py against run folders this test writes itself: the Table 6.2 row and its
markdown form, and the error path (a missing key or file: one line naming file and key,
exit status 2, nothing printed or written).

Usage (ctest): scripts_table62_test.py PATH/TO/table62.py
"""
import json
import os
import subprocess
import sys
import tempfile
import unittest

SCRIPT = None


def write_run(root, name, metrics, counts):
    run = os.path.join(root, name)
    os.makedirs(os.path.join(run, "eval"))
    os.makedirs(os.path.join(run, "keyframes"))
    with open(os.path.join(run, "eval", "metrics.json"), "w") as f:
        json.dump(metrics, f)
    with open(os.path.join(run, "keyframes", "manifest.json"), "w") as f:
        json.dump({"stage": "keyframes", "counts": counts}, f)
    return run


def good_metrics():
    return {"length": {"gt": 12.3456, "est": 12.6012}, "ate": {"mean": 0.04567, "std": 0.0123}}


def good_counts():
    return {"frames": 284, "lost_frames": 5, "map_points": 15509}


def table62(*args):
    return subprocess.run([sys.executable, SCRIPT, *args], capture_output=True, text=True, timeout=20)


class Table62Test(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()
        self.root = self.tmp.name

    def tearDown(self):
        self.tmp.cleanup()

    def test_rows_text_and_markdown(self):
        a = write_run(self.root, "a", good_metrics(), good_counts())
        m = good_metrics()
        m["ate"]["mean"] = 1.5
        b = write_run(self.root, "b", m, {"frames": 1000, "lost_frames": 0, "map_points": 7})
        md = os.path.join(self.root, "table.md")
        r = table62(f"tiny SURF={a}", f"other={b}", "--markdown", md)
        self.assertEqual(r.returncode, 0, r.stderr)
        lines = r.stdout.splitlines()
        self.assertEqual(len(lines), 4, r.stdout)  # header, rule, two rows
        self.assertEqual(lines[0].split()[:3], ["experiment", "GT", "length"])
        self.assertEqual(lines[2].split(), ["tiny", "SURF", "12.35", "12.60", "0.046", "0.012", "15,509", "5", "284"])
        self.assertEqual(lines[3].split(), ["other", "12.35", "12.60", "1.500", "0.012", "7", "0", "1,000"])
        with open(md) as f:
            rows = f.read().splitlines()
        self.assertEqual(rows[0], "| experiment | GT length [m] | est. length [m] | mean ATE [m] | std ATE [m] "
                                  "| map points | lost frames | frames |")
        self.assertEqual(rows[2], "| tiny SURF | 12.35 | 12.60 | 0.046 | 0.012 | 15,509 | 5 | 284 |")
        self.assertEqual(len(rows), 4)

    def test_loop_correction_map_points_and_thesis_row(self):
        # A run with full_ba/: its map points (after the merge) replace keyframes/'s; the
        # thesis's row of SPEC.md is appended as given.
        run = write_run(self.root, "loops", good_metrics(), good_counts())
        os.makedirs(os.path.join(run, "full_ba"))
        with open(os.path.join(run, "full_ba", "manifest.json"), "w") as f:
            json.dump({"stage": "full_ba", "counts": {"map_points": 12000}}, f)
        r = table62(f"loops={run}", "--thesis", "Rawseeds loop closing")
        self.assertEqual(r.returncode, 0, r.stderr)
        lines = r.stdout.splitlines()
        self.assertEqual(lines[2].split(), ["loops", "12.35", "12.60", "0.046", "0.012", "12,000", "5", "284"])
        self.assertEqual(lines[3].split(), ["thesis:", "Rawseeds", "loop", "closing", "186.17", "181.50", "0.55",
                                            "0.29", "31,678", "-", "-"])
        r = table62(f"loops={run}", "--thesis", "Rawseeds")
        self.assertEqual(r.returncode, 2)
        self.assertTrue(r.stderr.startswith("table62: --thesis: needs one of"), r.stderr)

    def assert_one_line_error(self, r, expected, md):
        self.assertEqual(r.returncode, 2)
        self.assertEqual(r.stdout, "")
        self.assertEqual(r.stderr.splitlines(), [expected])
        self.assertFalse(os.path.exists(md), "markdown written despite the error")

    def test_missing_metrics_key(self):
        good = write_run(self.root, "good", good_metrics(), good_counts())
        m = good_metrics()
        del m["ate"]["std"]
        bad = write_run(self.root, "bad", m, good_counts())
        md = os.path.join(self.root, "t.md")
        r = table62(f"ok={good}", f"bad={bad}", "--markdown", md)
        self.assert_one_line_error(r, f"table62: {bad}/eval/metrics.json: missing key 'ate.std'", md)

    def test_missing_manifest_key(self):
        c = good_counts()
        del c["map_points"]
        bad = write_run(self.root, "bad", good_metrics(), c)
        md = os.path.join(self.root, "t.md")
        r = table62(f"bad={bad}", "--markdown", md)
        self.assert_one_line_error(r, f"table62: {bad}/keyframes/manifest.json: missing key 'counts.map_points'", md)

    def test_wrong_type_and_missing_file(self):
        c = good_counts()
        c["frames"] = "284"
        bad = write_run(self.root, "bad", good_metrics(), c)
        md = os.path.join(self.root, "t.md")
        r = table62(f"bad={bad}", "--markdown", md)
        self.assert_one_line_error(r, f"table62: {bad}/keyframes/manifest.json: key 'counts.frames' is \"284\", "
                                      "not an integer", md)
        os.remove(os.path.join(bad, "eval", "metrics.json"))
        r = table62(f"bad={bad}", "--markdown", md)
        self.assert_one_line_error(r, f"table62: {bad}/eval/metrics.json: missing (has `vismap run` finished on "
                                      "this folder?)", md)

    def test_bad_argument(self):
        md = os.path.join(self.root, "t.md")
        r = table62("no-equals-sign", "--markdown", md)
        self.assert_one_line_error(r, "table62: argument 'no-equals-sign': expected LABEL=RUN_DIR", md)


if __name__ == "__main__":
    SCRIPT = sys.argv.pop(1)
    unittest.main()
