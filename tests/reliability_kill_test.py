#!/usr/bin/python3
"""kill -9 of `vismap run` at random moments of every stage, then a resume: the resumed run
folder must equal an uninterrupted run byte for byte, except the fields documented as timings
or as a record of the last invocation (docs/reliability.md, "The kill -9 test"), and no
`*.partial.*` / `*.tmp.*` / `*.old.*` may be left anywhere.

The stages are a table: a stage is killed between the moment its predecessor's manifest
appears and the moment its own does. Stages that do not exist yet (their manifest never
appears in the reference run) are reported and skipped, so rows can be added as stages land.

Usage (ctest): reliability_kill_test.py PATH/TO/vismap SOURCE_DIR [KILLS] [SEED]
"""
import json
import os
import random
import re
import shutil
import signal
import subprocess
import sys
import tempfile
import time

# (stage, the file that appears when it is done): in pipeline order.
STAGES = [
    ("features", "features/manifest.json"),
    ("track", "local_ba/manifest.json"),
    ("loops", "loop_candidates/manifest.json"),
    ("ba", "full_ba/manifest.json"),
    ("eval", "eval/manifest.json"),
]
FRAMES = 10  # of the tiny preset: a run of ~2 s CPU
# Fields that differ between invocations by design (documented in docs/reliability.md).
VOLATILE_KEYS = {"timings_s"}          # any manifest: wall-clock seconds
VOLATILE_RUN_JSON = {"stages"}         # run.json: what this invocation did ("done" / "skipped")
# CSV columns of wall-clock seconds: frames.csv predict_s ... local_ba_s, local_ba.csv seconds.
def volatile_column(name):
    return name.endswith("_s") or name == "seconds"
TEMPORARY = re.compile(r".*\.(tmp|partial|old)\.[0-9]+$")


def strip(value):
    if isinstance(value, dict):
        return {k: strip(v) for k, v in value.items() if k not in VOLATILE_KEYS}
    if isinstance(value, list):
        return [strip(v) for v in value]
    return value


def snapshot(run):
    """relative path -> comparable content of every file under `run`."""
    files = {}
    for root, dirs, names in os.walk(run):
        for name in dirs + names:
            if TEMPORARY.match(name) or name.endswith(".partial"):
                raise AssertionError("temporary left: " + os.path.join(root, name))
        for name in names:
            path = os.path.join(root, name)
            rel = os.path.relpath(path, run)
            with open(path, "rb") as f:
                data = f.read()
            if name.endswith(".json"):
                j = strip(json.loads(data))
                if rel == "run.json":
                    j = {k: v for k, v in j.items() if k not in VOLATILE_RUN_JSON}
                data = json.dumps(j, sort_keys=True)
            elif name.endswith(".csv"):
                rows = [line.split(",") for line in data.decode().splitlines()]
                keep = [i for i, c in enumerate(rows[0]) if not volatile_column(c)] if rows else []
                data = "\n".join(",".join(r[i] for i in keep if i < len(r)) for r in rows)
            files[rel] = data
    return files


def wait_for(path, proc, timeout):
    start = time.monotonic()
    while not os.path.exists(path):
        if proc.poll() is not None or time.monotonic() - start > timeout:
            return False
        time.sleep(0.002)
    return True


def main():
    vismap, source = sys.argv[1], sys.argv[2]
    kills = int(sys.argv[3]) if len(sys.argv) > 3 else 12
    rng = random.Random(int(sys.argv[4]) if len(sys.argv) > 4 else 11)
    variant = os.path.join(source, "pipeline", "variants", "surf_ptam.json")
    work = tempfile.mkdtemp(prefix="vismap_kill_")
    try:
        data = os.path.join(work, "data")
        subprocess.run([vismap, "-q", "synth", "--preset", "tiny", "--seed", "2", "--max-frames", str(FRAMES),
                        "--out", data], check=True)
        run = os.path.join(work, "run")  # every attempt runs here: paths inside outputs agree
        command = [vismap, "-q", "run", "--dataset", os.path.join(data, "dataset.json"), "--variant", variant,
                   "--out", run, "--max-frames", str(FRAMES)]

        # The reference, and when each stage's manifest appears in it.
        t0 = time.monotonic()
        proc = subprocess.Popen(command)
        done_at = {}
        while proc.poll() is None:
            for stage, marker in STAGES:
                if stage not in done_at and os.path.exists(os.path.join(run, marker)):
                    done_at[stage] = time.monotonic() - t0
            time.sleep(0.002)
        total = time.monotonic() - t0
        assert proc.returncode == 0, "reference run failed"
        for stage, marker in STAGES:
            if stage not in done_at and os.path.exists(os.path.join(run, marker)):
                done_at[stage] = total
        present = [(s, m) for s, m in STAGES if s in done_at]
        for s, _ in STAGES:
            if s not in done_at:
                print("stage %s: not in this build's run, skipped" % s)
        reference = snapshot(run)
        shutil.rmtree(run)
        print("reference run: %.2f s, stages done at %s" % (total, {s: round(t, 3) for s, t in done_at.items()}))

        # Kills spread over the stages in turn; each lands between the predecessor's manifest
        # and a random fraction of the stage's reference duration later.
        landed = {s: 0 for s, _ in present}
        attempts = 0
        while sum(landed.values()) < kills and attempts < 4 * kills:
            index = attempts % len(present)
            stage, _ = present[index]
            attempts += 1
            previous = present[index - 1][1] if index > 0 else None
            begin = done_at[present[index - 1][0]] if index > 0 else 0.0
            duration = max(0.005, done_at[stage] - begin)
            proc = subprocess.Popen(command)
            if previous and not wait_for(os.path.join(run, previous), proc, 120):
                proc.wait()
                shutil.rmtree(run, ignore_errors=True)
                continue
            delay = rng.uniform(0.0, duration)
            time.sleep(delay)
            if proc.poll() is None:
                proc.send_signal(signal.SIGKILL)
                proc.wait()
                landed[stage] += 1
                print("kill %2d in %-8s %.3f s into it (reference duration %.3f s)"
                      % (sum(landed.values()), stage, delay, duration))
            else:
                proc.wait()
            resumed = subprocess.run(command)
            assert resumed.returncode == 0, "resume failed after a kill in " + stage
            got = snapshot(run)
            if got != reference:
                missing = sorted(set(reference) - set(got))
                extra = sorted(set(got) - set(reference))
                differ = sorted(k for k in set(got) & set(reference) if got[k] != reference[k])
                raise AssertionError("resumed run differs after a kill in %s: missing %s, extra %s, differ %s"
                                     % (stage, missing, extra, differ))
            shutil.rmtree(run)
        print("kills landed per stage:", landed)
        assert sum(landed.values()) >= kills, "only %d kills landed" % sum(landed.values())
        for index, (stage, _) in enumerate(present):
            begin = done_at[present[index - 1][0]] if index > 0 else 0.0
            if done_at[stage] - begin >= 0.05:  # a stage of 50 ms or more must have been hit
                assert landed[stage] >= 1, "no kill landed in stage " + stage
        print("OK: %d kills, every resume equal to the uninterrupted run" % sum(landed.values()))
    finally:
        shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    main()
