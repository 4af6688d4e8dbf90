#!/usr/bin/python3
"""Studies: a list of independent runs (dataset x variant), spread by any scheduler.

  scripts/study.py jobs STUDY.json            one `vismap run` command per line (GNU parallel,
                                              `xargs -P`, or a Slurm array: line $SLURM_ARRAY_TASK_ID)
  scripts/study.py gather STUDY.json [--md]   the metrics of every finished run as CSV (or Markdown)

STUDY.json:
  {"name": "icg_variants", "out": "runs/studies/icg_variants",
   "datasets": ["datasets/descriptors/synth_icg.json"],
   "variants": ["pipeline/variants/stereo_ptam.json", "pipeline/variants/surf_ptam.json"],
   "vismap": "build/vismap"}                (optional)
Seeds belong to datasets (`vismap synth --seed N` writes one descriptor per world): list each.
Each run lives in OUT/<dataset>__<variant>/ and is self-contained (frozen
configuration, manifests, a status file), so a run can be retried alone.
"""
import csv
import io
import json
import os
import shlex
import sys

KNOWN = {"name", "out", "datasets", "variants", "vismap", "comment"}


def load(path):
    try:
        study = json.load(open(path))
    except (OSError, ValueError) as e:
        sys.exit(f"study: {path}: {e}")
    unknown = set(study) - KNOWN
    if unknown:
        sys.exit(f"study: {path}: key '{sorted(unknown)[0]}': unknown key")
    for key in ("out", "datasets", "variants"):
        if key not in study:
            sys.exit(f"study: {path}: key '{key}': missing")
    return study


def runs(study):
    for d in study["datasets"]:
        for v in study["variants"]:
            name = f"{os.path.splitext(os.path.basename(d))[0]}__{os.path.splitext(os.path.basename(v))[0]}"
            yield d, v, os.path.join(study["out"], name)


def jobs(study):
    vismap = study.get("vismap", "build/vismap")
    for d, v, out in runs(study):
        cmd = [vismap, "-q", "run", "--dataset", d, "--variant", v, "--out", out]
        print(" ".join(shlex.quote(c) for c in cmd))


def gather(study, markdown):
    cols = ["run", "status", "matched", "ate_mean", "ate_std", "ate_rmse", "length_gt", "length_est"]
    rows = []
    for d, v, out in runs(study):
        metrics = os.path.join(out, "eval", "metrics.json")
        row = {"run": os.path.basename(out), "status": "missing"}
        if os.path.exists(metrics):
            m = json.load(open(metrics))
            row.update(status="done", matched=m["matched"], ate_mean=f"{m['ate']['mean']:.4f}",
                       ate_std=f"{m['ate']['std']:.4f}", ate_rmse=f"{m['ate']['rmse']:.4f}",
                       length_gt=f"{m['length']['gt']:.2f}", length_est=f"{m['length']['est']:.2f}")
        rows.append(row)
    if markdown:
        print("| " + " | ".join(cols) + " |")
        print("|" + "---|" * len(cols))
        for r in rows:
            print("| " + " | ".join(str(r.get(c, "")) for c in cols) + " |")
    else:
        buf = io.StringIO()
        w = csv.DictWriter(buf, fieldnames=cols)
        w.writeheader()
        w.writerows(rows)
        sys.stdout.write(buf.getvalue())


def main():
    if len(sys.argv) < 3 or sys.argv[1] not in ("jobs", "gather"):
        sys.exit(__doc__)
    study = load(sys.argv[2])
    if sys.argv[1] == "jobs":
        jobs(study)
    else:
        gather(study, "--md" in sys.argv)


if __name__ == "__main__":
    main()
