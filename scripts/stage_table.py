#!/usr/bin/python3
"""Stage-by-stage timings of vismap run folders, from their manifests (docs/performance.md).

    scripts/stage_table.py "bicocca SURF PTAM=runs/b" "KITTI=runs/k" [--markdown FILE]

One row per run: frames, keyframes, then the wall time of each stage as the manifests record
it: features in ms a frame; the track stage's sub-steps in ms a frame (reading the features
and images, predict, associate, refine) or ms a keyframe (map building, local BA); the loops
stage, full BA and eval in seconds. A stage the run did not have is "–"; a features stage
taken from another folder (a study's shared features) is still reported, from its manifest.
The figures are wall times of the stage's own clock: on a loaded machine they are upper bounds.
"""
import argparse
import json
import os
import sys


def manifest(run, stage):
    path = os.path.join(run, stage, "manifest.json")
    if not os.path.exists(path):
        return None
    with open(path) as f:
        return json.load(f)


def fmt(value, digits=1):
    return "–" if value is None else f"{value:.{digits}f}"


def row(label, run):
    feats = manifest(run, "features")
    track = manifest(run, "local_ba")
    if track is None:
        raise SystemExit(f"stage_table.py: {run}: no local_ba/manifest.json (not a tracked run folder)")
    t = track.get("timings_s", {})
    c = track.get("counts", {})
    frames = max(1, int(c.get("frames", 0)))
    keyframes = max(1, int(c.get("keyframes", 0)))
    per_frame = lambda key: 1000.0 * t[key] / frames if key in t else None
    per_kf = lambda key: 1000.0 * t[key] / keyframes if key in t else None
    features_ms = None
    if feats is not None and "total" in feats.get("timings_s", {}):
        features_ms = 1000.0 * feats["timings_s"]["total"] / max(1, int(feats["counts"].get("frames", 1)))
    reading = sum(t.get(k, 0.0) for k in ("load_images", "corners"))
    loops = manifest(run, "loop_candidates")
    loops_s = None
    if loops is not None:
        loops_s = sum(v for k, v in loops.get("timings_s", {}).items() if k in ("vocabulary", "detect", "correction", "revisit_queries"))
    ba = manifest(run, "full_ba")
    ba_s = ba.get("timings_s", {}).get("total") if ba else None
    if ba is not None and ba_s is None:
        ba_s = sum(ba.get("timings_s", {}).values())
    ev = manifest(run, "eval")
    eval_s = sum(ev.get("timings_s", {}).values()) if ev else None
    return [label, str(c.get("frames", 0)), str(c.get("keyframes", 0)), fmt(features_ms),
            fmt(1000.0 * reading / frames), fmt(per_frame("predict"), 2), fmt(per_frame("associate")),
            fmt(per_frame("refine")), fmt(per_kf("map_building")), fmt(per_kf("local_ba")),
            fmt(t.get("total"), 1), fmt(loops_s), fmt(ba_s), fmt(eval_s, 2)]


HEADER = ["run", "frames", "keyframes", "features ms/frame", "track: read ms/frame", "predict ms/frame",
          "associate ms/frame", "refine ms/frame", "map building ms/kf", "local BA ms/kf", "track total s",
          "loops s", "full BA s", "eval s"]


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("runs", nargs="+", help="LABEL=RUN_FOLDER")
    parser.add_argument("--markdown", help="also write the table to this file")
    args = parser.parse_args()
    rows = []
    for spec in args.runs:
        if "=" not in spec:
            raise SystemExit(f"stage_table.py: '{spec}': expected LABEL=RUN_FOLDER")
        label, run = spec.split("=", 1)
        rows.append(row(label, run))
    lines = ["| " + " | ".join(HEADER) + " |", "|" + "---|" * len(HEADER)]
    lines += ["| " + " | ".join(r) + " |" for r in rows]
    text = "\n".join(lines) + "\n"
    sys.stdout.write(text)
    if args.markdown:
        with open(args.markdown, "w") as f:
            f.write(text)


if __name__ == "__main__":
    main()
