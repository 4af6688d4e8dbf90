#!/usr/bin/python3
"""`vismap study` end to end (docs/studies.md): bad input, plan, run (serial, --jobs 2, GNU
parallel: byte-identical run folders), resume, a failed run among good ones, report's runs.json
and metrics.csv, the Slurm array script (syntax and task -> run mapping).

The study: the `tiny` preset's first FRAMES frames, seed 3, three variants (stereo_ptam,
surf_ptam, surf_ptam_fusion): 3 runs of ~2 s CPU each; the last two read the same features, which
`study run` computes once and hard-links into both (GNU parallel's one-run jobs compute their own:
the folders must still agree).

Usage (ctest): study_test.py PATH/TO/vismap SOURCE_DIR
"""
import csv
import json
import os
import shutil
import subprocess
import sys
import tempfile
import unittest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from reliability_kill_test import snapshot  # noqa: E402  (the documented volatile fields)

VISMAP = None
SOURCE = None
FRAMES = 12


def vismap(*args, check=True):
    out = subprocess.run([VISMAP] + list(args), capture_output=True, text=True, timeout=600)
    if check and out.returncode != 0:
        raise AssertionError("vismap %s: exit %d\n%s%s" % (" ".join(args), out.returncode, out.stdout, out.stderr))
    return out


def load(path):
    with open(path) as f:
        return json.load(f)


def write_json(path, obj):
    with open(path, "w") as f:
        json.dump(obj, f, indent=2)


class StudyTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.work = tempfile.mkdtemp(prefix="vismap_study_")
        cls.variants = [os.path.join(SOURCE, "pipeline", "variants", v + ".json") for v in ("stereo_ptam", "surf_ptam", "surf_ptam_fusion")]
        cls.study = os.path.join(cls.work, "study.json")
        write_json(cls.study, {"name": "t", "out": "out", "seeds": [3], "threads": 1,
                               "datasets": [{"preset": "tiny", "max_frames": FRAMES}],
                               "variants": cls.variants})
        cls.out = os.path.join(cls.work, "out")
        cls.ids = ["tiny_s3__stereo_ptam", "tiny_s3__surf_ptam", "tiny_s3__surf_ptam_fusion"]

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.work, ignore_errors=True)

    def bad(self, study_obj, words):
        path = os.path.join(self.work, "bad.json")
        write_json(path, study_obj)
        out = vismap("study", "plan", path, check=False)
        self.assertEqual(out.returncode, 2, out.stderr)
        lines = out.stderr.strip().splitlines()
        self.assertEqual(len(lines), 1, out.stderr)
        self.assertTrue(lines[0].startswith("vismap: error: " + path), lines[0])
        for w in words:
            self.assertIn(w, lines[0])
        self.assertEqual(out.stdout, "")

    def test_bad_input(self):
        good = {"out": "o", "seeds": [1], "datasets": [{"preset": "tiny"}], "variants": self.variants}
        self.bad(dict(good, colour="red"), ["key 'colour'", "unknown key"])
        self.bad(dict(good, datasets=[{"preset": "tiny", "frames": 3}]), ["datasets[0].frames", "unknown key"])
        self.bad(dict(good, variants=[os.path.join(self.work, "nope.json")]), ["nope.json: no such file"])
        self.bad(dict(good, seeds=[1.5]), ["key 'seeds'", "whole number"])
        self.bad(dict(good, seeds=[-1]), ["key 'seeds'", "whole number"])
        self.bad(dict(good, seeds=["one"]), ["key 'seeds'"])
        self.bad(dict(good, datasets=[{"preset": "mars"}]), ["unknown preset 'mars'"])
        self.bad(dict(good, overrides=[{"id": "x", "options": {"track": {"warp": 9}}}]), ["override 'x'", "warp"])
        self.bad(dict(good, datasets=[{"preset": "tiny", "variants": ["nope"]}]), ["'nope' is not the stem"])
        out = vismap("study", "run", self.study, "--only", "no_such_run", check=False)
        self.assertEqual(out.returncode, 2)
        self.assertIn("no run 'no_such_run'", out.stderr)
        out = vismap("study", "plan", os.path.join(self.work, "absent.json"), check=False)
        self.assertEqual(out.returncode, 2)
        self.assertIn("cannot open file", out.stderr)

    def test_plan_run_resume_parallel_report_slurm(self):
        # plan: the runs, stable ids, nothing written.
        ids = vismap("study", "plan", self.study, "--ids").stdout.split()
        self.assertEqual(ids, self.ids)
        self.assertFalse(os.path.exists(self.out))
        self.assertIn("missing  tiny_s3__surf_ptam", vismap("study", "plan", self.study).stdout)

        # serial
        vismap("study", "run", self.study, "--jobs", "1")
        for i in self.ids:
            run = os.path.join(self.out, "runs", i)
            frozen = load(os.path.join(run, "study_run.json"))
            self.assertEqual(frozen["id"], i)
            self.assertEqual(frozen["dataset"]["seed"], 3)
            self.assertEqual(frozen["effective_variant"], load(os.path.join(self.out, "configs", i + ".json")))
            self.assertTrue(os.path.exists(os.path.join(run, "eval", "metrics.json")))
            self.assertEqual(load(os.path.join(self.out, "status", i + ".json"))["status"], "Done")
        self.assertIn("done     tiny_s3__stereo_ptam", vismap("study", "plan", self.study).stdout)
        serial = {i: snapshot(os.path.join(self.out, "runs", i)) for i in self.ids}

        # shared features: one stage for the two SURF variants, hard-linked; stereo_ptam its own.
        def inode(i):
            return os.stat(os.path.join(self.out, "runs", i, "features", "frames", "000000.bin")).st_ino
        self.assertEqual(inode(self.ids[1]), inode(self.ids[2]))
        self.assertNotEqual(inode(self.ids[0]), inode(self.ids[1]))
        shared = [d for d in os.listdir(os.path.join(self.out, "shared_features")) if not os.path.splitext(d)[1]]
        self.assertEqual(len(shared), 1, shared)
        for i in self.ids[1:]:
            stages = load(os.path.join(self.out, "runs", i, "run.json"))["stages"]
            self.assertEqual(stages["features"], "skipped (manifest matches)")

        # resume: a second run skips every stage and leaves the folders as they were.
        vismap("study", "run", self.study)
        for i in self.ids:
            stages = load(os.path.join(self.out, "runs", i, "run.json"))["stages"]
            self.assertEqual(stages["features"], "skipped (manifest matches)")
            self.assertEqual(stages["track"], "skipped (manifest matches)")
            self.assertEqual(snapshot(os.path.join(self.out, "runs", i)), serial[i])

        # --jobs 2 and GNU parallel, each from scratch in the same place (paths inside agree).
        runs = os.path.join(self.out, "runs")
        shutil.move(runs, os.path.join(self.work, "serial_runs"))
        vismap("study", "run", self.study, "--jobs", "2")
        for i in self.ids:
            self.assertEqual(snapshot(os.path.join(runs, i)), serial[i], "--jobs 2 differs from serial: " + i)
        shutil.move(runs, os.path.join(self.work, "jobs2_runs"))
        jobs = os.path.join(self.work, "jobs.txt")
        vismap("study", "export", self.study, "--parallel", jobs)
        with open(jobs) as f:
            lines = f.read().splitlines()
        self.assertEqual(len(lines), 3)
        self.assertTrue(lines[0].endswith("--only tiny_s3__stereo_ptam"), lines[0])
        with open(jobs) as f:
            subprocess.run(["parallel", "-j", "2"], stdin=f, check=True, timeout=600)
        for i in self.ids:
            self.assertEqual(snapshot(os.path.join(runs, i)), serial[i], "GNU parallel differs from serial: " + i)

        # report: runs.json (the contract with scripts/report.py) and metrics.csv.
        report = os.path.join(self.work, "report")
        vismap("study", "report", self.study, "--out", report)
        r = load(os.path.join(report, "runs.json"))
        self.assertEqual(r["study"], "t")
        self.assertEqual(r["study_file"], self.study)
        self.assertEqual([x["id"] for x in r["runs"]], self.ids)
        keys = {"id", "dataset", "preset", "seed", "variant", "overrides", "run_dir", "status", "error"}
        for x in r["runs"]:
            self.assertEqual(set(x), keys)
            self.assertEqual((x["dataset"], x["preset"], x["seed"], x["status"], x["error"], x["overrides"]),
                             ("tiny", "tiny", 3, "done", None, {}))
            self.assertEqual(x["run_dir"], os.path.join(runs, x["id"]))
        with open(os.path.join(report, "metrics.csv")) as f:
            rows = list(csv.DictReader(f))
        self.assertEqual([row["id"] for row in rows], self.ids)
        for row in rows:
            m = load(os.path.join(runs, row["id"], "eval", "metrics.json"))
            self.assertAlmostEqual(float(row["ate_mean"]), m["ate"]["mean"], places=5)
            self.assertEqual(int(row["frames"]), FRAMES)

        # Slurm: the script's syntax, and task 1 runs the second run and only that one.
        script = os.path.join(self.work, "array.sbatch")
        vismap("study", "export", self.study, "--slurm", script)
        with open(script) as f:
            text = f.read()
        self.assertIn("#SBATCH --array=0-2\n", text)
        subprocess.run(["bash", "-n", script], check=True)
        shutil.move(runs, os.path.join(self.work, "parallel_runs"))
        env = dict(os.environ, SLURM_ARRAY_TASK_ID="1")
        subprocess.run(["bash", script], env=env, check=True, timeout=600)
        self.assertEqual(os.listdir(runs), [self.ids[1]])
        self.assertEqual(snapshot(os.path.join(runs, self.ids[1])), serial[self.ids[1]])
        env["SLURM_ARRAY_TASK_ID"] = "3"
        out = subprocess.run(["bash", script], env=env, capture_output=True, text=True)
        self.assertEqual(out.returncode, 2)
        self.assertIn("the study has 3 runs", out.stderr)
        env.pop("SLURM_ARRAY_TASK_ID")
        out = subprocess.run(["bash", script], env=env, capture_output=True, text=True)
        self.assertNotEqual(out.returncode, 0)
        self.assertIn("submit this script with sbatch", out.stderr)

    def test_failed_run_does_not_stop_the_others(self):
        # A descriptor that plans (the file is there) but cannot be opened by the run.
        broken = os.path.join(self.work, "broken.json")
        write_json(broken, {"name": "broken", "reader": "kitti", "root": os.path.join(self.work, "no_such_folder"),
                            "rate_hz": 10.0, "ground_truth": "auto"})
        study = os.path.join(self.work, "failing.json")
        write_json(study, {"out": "failing_out", "seeds": [3], "variants": self.variants[1:],
                           "datasets": [{"descriptor": broken}, {"preset": "tiny", "max_frames": FRAMES}]})
        out = vismap("study", "run", study, "--jobs", "2", check=False)
        self.assertEqual(out.returncode, 1, out.stdout + out.stderr)
        base = os.path.join(self.work, "failing_out")
        failed = load(os.path.join(base, "status", "broken__surf_ptam.json"))
        self.assertEqual(failed["status"], "Failed")
        self.assertTrue(failed["error"].startswith("vismap: error: "), failed["error"])
        self.assertIn("no_such_folder", failed["error"])
        self.assertEqual(load(os.path.join(base, "status", "tiny_s3__surf_ptam.json"))["status"], "Done")
        report = os.path.join(self.work, "failing_report")
        vismap("study", "report", study, "--out", report)
        r = {x["id"]: x for x in load(os.path.join(report, "runs.json"))["runs"]}
        self.assertEqual((r["broken__surf_ptam"]["status"], r["broken__surf_ptam"]["error"]), ("failed", failed["error"]))
        self.assertEqual(r["broken__surf_ptam"]["seed"], None)
        self.assertEqual(r["broken__surf_ptam"]["preset"], None)
        self.assertEqual(r["tiny_s3__surf_ptam"]["status"], "done")


if __name__ == "__main__":
    VISMAP, SOURCE = os.path.abspath(sys.argv[1]), os.path.abspath(sys.argv[2])
    unittest.main(argv=sys.argv[:1], verbosity=2)
