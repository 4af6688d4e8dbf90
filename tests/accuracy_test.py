#!/usr/bin/python3
"""The CI accuracy check (docs/studies.md, "Accuracy regression in CI").

  accuracy_test.py check   VISMAP SOURCE WORK   the CI study (results/ci_study.json) against
                                                results/baselines/ci_study.json: exit 1 on a regression
  accuracy_test.py detects VISMAP SOURCE WORK   the proof that it can fail: the same check on a run
                                                of a deliberately worse variant must report a regression

Without the KITTI slice in $VISMAP_DATA the KITTI runs are left out (and said so).
"""
import glob
import json
import os
import shutil
import subprocess
import sys

# The deliberately worse setting: Stereo PTAM tracking on corners of FAST threshold 120 instead
# of 15 (far fewer corners: on the tiny seed-1 run mean ATE 0.0070 -> 0.044 m, 0 -> 14 lost frames).
WORSE = {"variant": "stereo_ptam", "options": {"features": {"corners": {"fast_threshold": 120}}}}


def run(cmd):
    print("+ " + " ".join(cmd), flush=True)
    return subprocess.run(cmd).returncode


def kitti_present(vismap, source):
    """The KITTI slice opens (its descriptor finds VISMAP_DATA, or shared/datasets above it)."""
    descriptor = os.path.join(source, "datasets", "descriptors", "kitti_01_slice.json")
    return subprocess.run([vismap, "-q", "dataset-info", descriptor], capture_output=True).returncode == 0


def check(vismap, source, work):
    study = os.path.join(source, "results", "ci_study.json")
    s = json.load(open(study))
    listed = sorted(os.path.basename(v) for v in s["variants"])
    existing = sorted(os.path.basename(v) for v in glob.glob(os.path.join(source, "pipeline", "variants", "*.json")))
    if listed != existing:
        print("results/ci_study.json must list every variant of pipeline/variants/: %s vs %s" % (listed, existing))
        return 1
    ids = subprocess.run([vismap, "study", "plan", study, "--ids"], capture_output=True, text=True,
                         check=True).stdout.split()
    only, subset = [], []
    if not kitti_present(vismap, source):
        only = ["--only"] + [i for i in ids if not i.startswith("kitti")]
        subset = ["--subset"]
        print("the KITTI slice is not in VISMAP_DATA: its runs are left out of the check")
    if run([vismap, "study", "run", study, "--runs", work, "--jobs", "2"] + only) != 0:
        print("a run of the CI study failed (logs in %s/logs/)" % work)
        return 1
    if run([vismap, "-q", "study", "report", study, "--runs", work, "--out", work + "/report"]) != 0:
        return 1
    return run(["/usr/bin/python3", os.path.join(source, "scripts", "check_baselines.py"),
                work + "/report/metrics.csv", os.path.join(source, "results", "baselines", "ci_study.json")] + subset)


def detects(vismap, source, work):
    # The worse setting goes into a copy of the variant with the same stem, so that the run id
    # is the baseline's: the CI study's tiny seed-1 run, same frames.
    worse_dir = os.path.join(work, "variant")
    os.makedirs(worse_dir, exist_ok=True)
    worse = json.load(open(os.path.join(source, "pipeline", "variants", WORSE["variant"] + ".json")))
    worse["features"]["corners"].update(WORSE["options"]["features"]["corners"])
    variant = os.path.join(worse_dir, WORSE["variant"] + ".json")
    json.dump(worse, open(variant, "w"), indent=2)
    ci = json.load(open(os.path.join(source, "results", "ci_study.json")))
    tiny = [d for d in ci["datasets"] if d.get("preset") == "tiny"][0]
    study = os.path.join(work, "worse_study.json")
    json.dump({"name": "worse", "out": work, "threads": 1, "seeds": [1],
               "datasets": [{"preset": "tiny", "max_frames": tiny["max_frames"]}], "variants": [variant]},
              open(study, "w"))
    if run([vismap, "study", "run", study]) != 0:
        print("the worse variant's run failed: it must run and be measured")
        return 1
    if run([vismap, "-q", "study", "report", study, "--out", work + "/report"]) != 0:
        return 1
    out = subprocess.run(["/usr/bin/python3", os.path.join(source, "scripts", "check_baselines.py"),
                          work + "/report/metrics.csv", os.path.join(source, "results", "baselines", "ci_study.json"),
                          "--subset"], capture_output=True, text=True)
    print(out.stdout + out.stderr)
    if out.returncode != 1 or "REGRESSION tiny_s1__stereo_ptam" not in out.stdout:
        print("the check did not report the worse variant as a regression (exit %d)" % out.returncode)
        return 1
    print("the check reports the worse variant as a regression, as it must")
    return 0


def main():
    mode, vismap, source, work = sys.argv[1], os.path.abspath(sys.argv[2]), os.path.abspath(sys.argv[3]), \
        os.path.abspath(sys.argv[4])
    # From scratch: the stages' cache keys hash inputs and options, not the code, so runs of an
    # earlier build would count as up to date and hide what this build does.
    shutil.rmtree(work, ignore_errors=True)
    return {"check": check, "detects": detects}[mode](vismap, source, work)


if __name__ == "__main__":
    sys.exit(main())
