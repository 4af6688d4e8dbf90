#!/usr/bin/python3
"""The CI accuracy check (docs/studies.md, "Accuracy regression in CI").

  check_baselines.py METRICS.csv BASELINE.json [--subset]   compare; exit 1 on a regression
  check_baselines.py METRICS.csv BASELINE.json --write      rewrite the baseline's figures

METRICS.csv is `vismap study report`'s metrics.csv; BASELINE.json (results/baselines/) holds
the figures of every run and, per figure, its tolerance, which way is worse, and the
seed-to-seed spread measured when the figures were written. A figure worse than its baseline
by more than the tolerance is a regression (exit 1); a better one passes and is printed as an
improvement. Every baseline run must be in METRICS.csv and done, unless --subset (then only the
runs present are compared). --write keeps the tolerances, rewrites "runs" and re-measures
"seed_spread" from the runs of the datasets rendered with two or more seeds.
"""
import csv
import json
import re
import statistics
import sys

FIGURES = ["ate_mean", "length_error", "lost_frames", "reinitializations", "map_points", "loops_true", "loops_false"]


def figures(row):
    """The checked figures of one metrics.csv row (None where the run has none)."""
    def num(key):
        return float(row[key]) if row.get(key, "") != "" else None
    f = {k: num(k) for k in ("ate_mean", "lost_frames", "reinitializations", "map_points", "loops_true", "loops_false")}
    gt, est = num("length_gt"), num("length_est")
    # Estimated vs true path length, as a fraction of the true length (Table 6.2's two columns).
    f["length_error"] = round(abs(est - gt) / gt, 6) if gt and est is not None else None
    f["length_gt"], f["length_est"] = gt, est
    return f


def read_metrics(path):
    with open(path) as f:
        return {row["id"]: row for row in csv.DictReader(f)}


def allowed(tol, base):
    return max(tol.get("abs", 0.0), tol.get("rel", 0.0) * abs(base))


def compare(name, base, now, tol):
    """('ok' | 'better' | 'worse', text) of one figure."""
    if base is None and now is None:
        return "ok", ""
    if base is None or now is None:
        return "worse", "%s: %s -> %s (a figure appeared or vanished)" % (name, base, now)
    delta = now - base
    limit = allowed(tol, base)
    worse = tol["worse"]
    if worse == "either":
        bad, good = abs(delta) > limit, False
    elif worse == "higher":
        bad, good = delta > limit, delta < 0
    else:
        bad, good = -delta > limit, delta > 0
    text = "%s: %.6g -> %.6g (%+.6g, tolerance %.6g)" % (name, base, now, delta, limit)
    if bad:
        return "worse", text
    return ("better" if good else "ok"), text


def check(metrics, baseline, subset):
    tolerances = baseline["tolerances"]
    worse = better = compared = 0
    for run_id, base in sorted(baseline["runs"].items()):
        row = metrics.get(run_id)
        if row is None or row["status"] != "done":
            if subset and row is None:
                continue
            print("REGRESSION %s: %s" % (run_id, "not in the metrics" if row is None else "status " + row["status"]))
            worse += 1
            continue
        now = figures(row)
        for name in FIGURES:
            if name not in base and now.get(name) is None:
                continue
            compared += 1
            verdict, text = compare(name, base.get(name), now.get(name), tolerances[name])
            if verdict == "worse":
                worse += 1
                print("REGRESSION %s %s" % (run_id, text))
            elif verdict == "better":
                better += 1
                print("improvement %s %s" % (run_id, text))
    print("accuracy check: %d figures of %d runs compared, %d worse than the baseline, %d better"
          % (compared, len(baseline["runs"]), worse, better))
    return 1 if worse else 0


def seed_spread(metrics):
    """Per figure: the absolute differences between the seeds of one dataset and variant."""
    groups = {}
    for run_id, row in metrics.items():
        if row["status"] != "done":
            continue
        key = re.sub(r"_s[0-9]+__", "__", run_id, count=1)
        if key != run_id:
            groups.setdefault(key, []).append(figures(row))
    spread = {}
    for name in FIGURES:
        diffs = []
        for runs in groups.values():
            values = [r[name] for r in runs if r[name] is not None]
            if len(values) >= 2:
                diffs.append(max(values) - min(values))
        if diffs:
            spread[name] = {"median": round(statistics.median(diffs), 6), "max": round(max(diffs), 6),
                            "pairs": len(diffs)}
    return spread


def write(metrics, baseline, path):
    runs = {}
    for run_id, row in sorted(metrics.items()):
        if row["status"] != "done":
            sys.exit("check_baselines: %s: status %s: the baseline needs every run done" % (run_id, row["status"]))
        f = figures(row)
        runs[run_id] = {k: f[k] for k in FIGURES + ["length_gt", "length_est"] if f[k] is not None}
    baseline["runs"] = runs
    baseline["seed_spread"] = seed_spread(metrics)
    with open(path, "w") as out:
        json.dump(baseline, out, indent=2, sort_keys=False)
        out.write("\n")
    print("wrote %s: %d runs; seed-to-seed spread %s" % (path, len(runs), json.dumps(baseline["seed_spread"])))


def main():
    args = [a for a in sys.argv[1:] if not a.startswith("--")]
    if len(args) != 2:
        sys.exit(__doc__)
    metrics = read_metrics(args[0])
    with open(args[1]) as f:
        baseline = json.load(f)
    if "--write" in sys.argv:
        write(metrics, baseline, args[1])
        return 0
    return check(metrics, baseline, "--subset" in sys.argv)


if __name__ == "__main__":
    sys.exit(main())
