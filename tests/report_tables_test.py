#!/usr/bin/python3
"""scripts/report.py on fake run folders with known figures (tests/report_fixture.py): the numbers
in the CSV and Markdown tables are the run folders' metrics, a failed run is a row with its
error, the LaTeX is well-formed, the map frame is recovered, the output is deterministic, and
a bad runs.json is one line, exit 2, nothing written.

Usage (ctest): report_tables_test.py PATH/TO/scripts/report.py
"""
import csv
import glob
import hashlib
import json
import os
import re
import subprocess
import sys
import tempfile
import unittest

import report_fixture as fx

SCRIPT = None

# Figures of the fixture runs: (id, folder, ate mean/std, lengths, counts, loops, full_ba points)
RUNS = [
    ("tiny/surf_ptam_loops", "a", (0.04567, 0.01234), (18.4512, 18.5034),
     {"frames": 284, "lost_frames": 5, "map_points": 15509, "reinitializations": 1}, (3, 2, 1), 12000),
    ("tiny_stereo_ptam", "b", (1.5, 0.25), (33.51, 33.52),
     {"frames": 1000, "lost_frames": 0, "map_points": 7, "reinitializations": 0}, None, None),
]
FAILED_ERROR = "track: vismap: error: frames/000012.png: cannot read"


def report(*args):
    return subprocess.run([sys.executable, SCRIPT, *args], capture_output=True, text=True, timeout=120)


def read_text(path):
    with open(path) as f:
        return f.read()


def read_bytes(path):
    with open(path, "rb") as f:
        return f.read()


def read_csv(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def md_rows(path):
    """Rows of the first Markdown table in PATH as dicts (links reduced to their text)."""
    lines = [l for l in read_text(path).splitlines() if l.startswith("|")]
    split = lambda l: [re.sub(r"^\[(.*)\]\(.*\)$", r"\1", c.strip()) for c in l.strip("|").split(" | ")]
    header = split(lines[0])
    return [dict(zip(header, split(l))) for l in lines[2:]]


class ReportTablesTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.TemporaryDirectory()
        root = cls.tmp.name
        entries = []
        for rid, folder, ate, lengths, counts, loops, fba in RUNS:
            run = fx.write_run(os.path.join(root, "runs"), folder, ate=ate, lengths=lengths, counts=counts,
                               loops=loops, full_ba_points=fba)
            entries.append({"id": rid, "run_dir": run})
        entries.append({"id": "tiny_surf_ptam_seed2", "run_dir": os.path.join(root, "runs", "c"), "seed": 2,
                        "status": "failed", "error": FAILED_ERROR})
        entries.append({"id": "tiny_missing", "run_dir": os.path.join(root, "runs", "d"), "status": "missing"})
        # "done" but its metrics file is gone: a row with the reader's error, not a crash.
        broken = fx.write_run(os.path.join(root, "runs"), "e")
        os.remove(os.path.join(broken, "eval", "metrics.json"))
        entries.append({"id": "tiny_unreadable", "run_dir": broken})
        cls.runs_json = fx.write_runs_json(os.path.join(root, "report", "runs.json"), "ci_tiny", entries)
        cls.out = os.path.join(root, "report")
        cls.result = report(cls.runs_json, "--out", cls.out)

    @classmethod
    def tearDownClass(cls):
        cls.tmp.cleanup()

    def test_exit_and_files(self):
        self.assertEqual(self.result.returncode, 0, self.result.stderr)
        for t in ("table_6_1", "table_6_2", "table_runtime"):
            for ext in ("md", "csv", "tex"):
                self.assertTrue(os.path.isfile(os.path.join(self.out, f"{t}.{ext}")), f"{t}.{ext}")
        self.assertFalse(os.path.exists(os.path.join(self.out, ".report.partial")))
        pngs = sorted(os.path.relpath(p, self.out) for p in glob.glob(os.path.join(self.out, "figures", "*", "*.png")))
        # 5 figures of the run with loops, 4 of the other (no nn_matrix), none of the three bad ones.
        self.assertEqual(len(pngs), 9, pngs)
        self.assertIn("figures/tiny_surf_ptam_loops/nn_matrix.png", pngs)

    def test_csv_equals_the_run_folders(self):
        rows = {r["run"]: r for r in read_csv(os.path.join(self.out, "table_6_2.csv"))}
        for rid, folder, ate, lengths, counts, loops, fba in RUNS:
            r = rows[rid]
            with open(os.path.join(self.tmp.name, "runs", folder, "eval", "metrics.json")) as f:
                m = json.load(f)
            self.assertEqual(float(r["mean ATE [m]"]), m["ate"]["mean"])
            self.assertEqual(float(r["std ATE [m]"]), m["ate"]["std"])
            self.assertEqual(float(r["GT length [m]"]), m["length"]["gt"])
            self.assertEqual(float(r["est. length [m]"]), m["length"]["est"])
            self.assertEqual(int(r["map points"]), fba if fba is not None else counts["map_points"])
            self.assertEqual(int(r["lost frames"]), counts["lost_frames"])
            self.assertEqual(int(r["frames"]), counts["frames"])
            self.assertEqual(int(r["re-inits"]), counts["reinitializations"])
            self.assertEqual(r["loops accepted"], str(loops[0]) if loops else "")
            self.assertEqual(r["true loops"], str(loops[1]) if loops else "")
            self.assertEqual(r["false loops"], str(loops[2]) if loops else "")
            self.assertEqual(r["status"], "done")
        times = {r["run"]: r for r in read_csv(os.path.join(self.out, "table_runtime.csv"))}
        t = times["tiny/surf_ptam_loops"]  # fixture: features 12.5, track 30.25, loops 4, full_ba 2.5, eval 0.5
        self.assertEqual([float(t[f"{s} [s]"]) for s in ("features", "track", "loops", "full_ba", "eval")],
                         [12.5, 30.25, 4.0, 2.5, 0.5])
        self.assertEqual(float(t["total [s]"]), 49.75)
        self.assertEqual(times["tiny_stereo_ptam"]["loops [s]"], "")

    def test_markdown_equals_the_run_folders(self):
        rows = {r["run"]: r for r in md_rows(os.path.join(self.out, "table_6_2.md"))}
        a = rows["tiny/surf_ptam_loops"]
        self.assertEqual([a["GT length [m]"], a["est. length [m]"], a["mean ATE [m]"], a["std ATE [m]"],
                          a["map points"], a["lost frames"], a["frames"], a["re-inits"], a["loops accepted"],
                          a["true loops"], a["false loops"]],
                         ["18.45", "18.50", "0.046", "0.012", "12,000", "5", "284", "1", "3", "2", "1"])
        b = rows["tiny_stereo_ptam"]
        self.assertEqual([b["mean ATE [m]"], b["map points"], b["frames"], b["loops accepted"]],
                         ["1.500", "7", "1,000", "—"])
        self.assertEqual(rows["thesis: Rawseeds loop closing"]["mean ATE [m]"], "0.55")
        # each run row links to its run folder, relative to the report
        text = read_text(os.path.join(self.out, "table_6_2.md"))
        self.assertIn("[tiny/surf_ptam_loops](../runs/a)", text)

    def test_failed_missing_and_unreadable_runs_say_so(self):
        for name in ("table_6_2.csv", "table_runtime.csv"):
            rows = {r["run"]: r for r in read_csv(os.path.join(self.out, name))}
            self.assertEqual(rows["tiny_surf_ptam_seed2"]["status"], f"failed: {FAILED_ERROR}")
            self.assertEqual(rows["tiny_missing"]["status"], "missing: no error recorded")
            self.assertTrue(rows["tiny_unreadable"]["status"].startswith("unreadable: "), rows["tiny_unreadable"])
            self.assertIn("eval/metrics.json: missing", rows["tiny_unreadable"]["status"])
        md = md_rows(os.path.join(self.out, "table_6_2.md"))
        failed = [r for r in md if r["run"] == "tiny_surf_ptam_seed2"][0]
        self.assertEqual(failed["status"], f"failed: {FAILED_ERROR}")
        self.assertEqual(failed["mean ATE [m]"], "—")
        page = read_text(os.path.join(self.out, "report.html"))
        self.assertIn(f"failed: {FAILED_ERROR}", page)

    def test_table_6_1_peers(self):
        with open(os.path.join(os.path.dirname(SCRIPT), "..", "results", "baselines", "rawseeds_peers.json")) as f:
            peers = json.load(f)
        rows = {r["method"]: r for r in read_csv(os.path.join(self.out, "table_6_1.csv"))}
        ci = peers["runs"]["CI-GRAPH_Stereo"]["thesis_segment"]
        self.assertEqual(float(rows["CI-Stereo Graph"]["mean ATE [m]"]), ci["ate_mean"])
        self.assertEqual(float(rows["CI-Stereo Graph"]["std ATE [m]"]), ci["ate_std"])
        self.assertEqual(rows["CI-Stereo Graph"]["thesis Table 6.1 [m]"], "1.12 ± 0.51")
        self.assertEqual(rows["Our approach (thesis)"]["thesis Table 6.1 [m]"], "0.55 ± 0.30")
        self.assertIn("No run of this study is on the real Rawseeds", read_text(os.path.join(self.out, "table_6_1.md")))

    def test_latex_is_well_formed(self):
        for name in ("table_6_1", "table_6_2", "table_runtime"):
            tex = read_text(os.path.join(self.out, f"{name}.tex"))
            self.assertEqual(tex.count("{"), tex.count("}"), name)
            depth = 0
            for ch in re.sub(r"\\[{}]", "", tex):  # braces balance in order, escaped ones aside
                depth += {"{": 1, "}": -1}.get(ch, 0)
                self.assertGreaterEqual(depth, 0, name)
            self.assertEqual(re.findall(r"\\begin\{(\w+)\}", tex), ["table", "tabular"])
            self.assertEqual(re.findall(r"\\end\{(\w+)\}", tex), ["tabular", "table"])
            body = [l for l in tex.splitlines() if not l.startswith("\\label")]
            for line in body:
                self.assertIsNone(re.search(r"(?<!\\)[_%#&$]", line.replace(" & ", " ").replace("$\\pm$", "")
                                            .replace("$\\times$", "")), line)
            spec = re.search(r"\\begin\{tabular\}\{(\w+)\}", tex).group(1)
            rows = [l for l in tex.splitlines() if l.endswith(r"\\")]
            for row in rows:  # every row has one cell per column
                self.assertEqual(row.count(" & ") + 1, len(spec), row)
        self.assertIn(r"tiny\_stereo\_ptam", read_text(os.path.join(self.out, "table_6_2.tex")))

    def test_deterministic(self):
        def digest(folder):
            out = {}
            for path in sorted(glob.glob(os.path.join(folder, "**", "*"), recursive=True)):
                if os.path.isfile(path) and not path.endswith("runs.json"):
                    out[os.path.relpath(path, folder)] = hashlib.sha256(read_bytes(path)).hexdigest()
            return out

        again = os.path.join(self.tmp.name, "again")
        r = report(self.runs_json, "--out", again)
        self.assertEqual(r.returncode, 0, r.stderr)
        first, second = digest(self.out), digest(again)
        self.assertEqual(sorted(first), sorted(second))
        self.assertEqual(first, second)


class Table61RunsTest(unittest.TestCase):
    """A run on recorded Rawseeds data and the thesis segment is a row of Table 6.1; the same on a
    synthetic descriptor (same reader, names its world.json) or another segment is not."""

    def test_rows(self):
        with tempfile.TemporaryDirectory() as tmp:
            def descriptor(name, extra):
                path = os.path.join(tmp, f"{name}.json")
                with open(path, "w") as f:
                    json.dump({"name": name, "reader": "rawseeds", "extra_files": extra}, f)
                return path

            real = descriptor("bicocca_2009-02-25b", {"relations": "x.relations"})
            synth = descriptor("bicocca_synth", {"world": "world.json"})
            entries = []
            for rid, desc, segment in [("real_seg", real, "thesis_segment"), ("real_whole", real, ""),
                                       ("synth_seg", synth, "thesis_segment")]:
                run = fx.write_run(os.path.join(tmp, "runs"), rid, ate=(0.61, 0.33), descriptor=desc, segment=segment)
                entries.append({"id": rid, "run_dir": run, "variant": "surf_ptam_loops"})
            entries.append({"id": "real_failed", "run_dir": os.path.join(tmp, "runs", "real_seg"), "status": "failed",
                            "error": "no images"})
            runs_json = fx.write_runs_json(os.path.join(tmp, "runs.json"), "rawseeds", entries)
            r = report(runs_json, "--out", os.path.join(tmp, "out"))
            self.assertEqual(r.returncode, 0, r.stderr)
            rows = read_csv(os.path.join(tmp, "out", "table_6_1.csv"))
            md = read_text(os.path.join(tmp, "out", "table_6_1.md"))
        ours = [row for row in rows if row["source"].startswith("vismap run")]
        self.assertEqual([row["method"] for row in ours], ["real_seg"])
        self.assertEqual(float(ours[0]["mean ATE [m]"]), 0.61)
        self.assertEqual(float(ours[0]["std ATE [m]"]), 0.33)
        self.assertEqual(ours[0]["source"], "vismap run, surf_ptam_loops")
        self.assertNotIn("No run of this study", md)
        # a failed run cannot say which segment it would have run: it is in Table 6.2 only
        self.assertNotIn("real_failed", md)


class BadInputTest(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()

    def tearDown(self):
        self.tmp.cleanup()

    def check_error(self, doc, expected):
        path = os.path.join(self.tmp.name, "runs.json")
        with open(path, "w") as f:
            f.write(doc if isinstance(doc, str) else json.dumps(doc, indent=1))
        out = os.path.join(self.tmp.name, "out")
        r = report(path, "--out", out)
        self.assertEqual(r.returncode, 2, r.stderr)
        self.assertEqual(r.stdout, "")
        self.assertEqual(len(r.stderr.splitlines()), 1, r.stderr)
        self.assertTrue(r.stderr.startswith(f"vismap: error: {path}"), r.stderr)
        self.assertIn(expected, r.stderr)
        self.assertFalse(os.path.exists(out), "nothing is written on bad input")

    def good(self):
        return {"study": "s", "study_file": "/s.json", "runs": [
            {"id": "a", "dataset": "d", "preset": None, "seed": None, "variant": "v", "overrides": {},
             "run_dir": "/x", "status": "done", "error": None}]}

    def test_errors(self):
        self.check_error("{\n  \"study\": ,\n}", ":2: not JSON")
        doc = self.good()
        doc["extra"] = 1
        self.check_error(doc, "key 'extra': unknown key")
        doc = self.good()
        doc["runs"][0]["status"] = "running"
        self.check_error(doc, "runs[0].status: \"running\" is not one of done, failed, missing")
        doc = self.good()
        del doc["runs"][0]["run_dir"]
        self.check_error(doc, "runs[0]: key 'run_dir': missing")
        doc = self.good()
        doc["runs"][0]["seed"] = "1"
        self.check_error(doc, "runs[0].seed: \"1\" is not an integer or null")
        doc = self.good()
        doc["runs"].append(dict(doc["runs"][0]))
        self.check_error(doc, "runs[1].id: \"a\" is empty or not unique")


class MapFrameTest(unittest.TestCase):
    """The world -> ground truth map recovered from a fixture run equals the one it was made with."""

    def test_recovers_the_fixture_similarity(self):
        sys.path.insert(0, os.path.dirname(SCRIPT))
        from report import map_frame
        with tempfile.TemporaryDirectory() as tmp:
            run = fx.write_run(tmp, "r")
            with open(os.path.join(run, "eval", "metrics.json")) as f:
                metrics = json.load(f)
            m = map_frame.recover(os.path.join(run, "eval"), metrics)
        self.assertEqual(m.pairs, fx.N_FRAMES)
        self.assertLess(m.rms, 1e-6)  # the fixture writes 9 decimals
        self.assertAlmostEqual(m.scale, fx.GT_SCALE, places=6)
        for p in [(0.0, 0.0, 0.0), (1.0, 2.0, 0.5), (-3.0, 4.0, 1.0)]:
            got = m.apply(__import__("numpy").array([p]))[0]
            for g, want in zip(got, fx.gt_from_world(p)):
                self.assertAlmostEqual(g, want, places=5)


if __name__ == "__main__":
    SCRIPT = os.path.abspath(sys.argv.pop(1))
    unittest.main(verbosity=2)
