#!/usr/bin/python3
"""Prints the Table 6.1-style rows of scripts/rawseeds_peers.sh's output folder.

Usage: scripts/eval_table.py RUN_DIR [--baseline]
RUN_DIR/<solution>/{thesis_segment,groundtruth}/metrics.json. With --baseline the figures
are written to results/baselines/rawseeds_peers.json (what CI compares against).
"""
import json
import os
import sys

THESIS = {"CI-GRAPH_Stereo": (1.12, 0.51), "H-SLAM_Trinocular": (2.55, 1.14)}
NAMES = {"CI-GRAPH_Stereo": "CI-Stereo Graph", "H-SLAM_Trinocular": "H-Trinocular SLAM",
         "GraphSLAM_Laser": "GraphSLAM (laser)"}


def main():
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    run_dir = sys.argv[1]
    runs = {}
    for s in sorted(os.listdir(run_dir)):
        for tag in ("thesis_segment", "groundtruth"):
            p = os.path.join(run_dir, s, tag, "metrics.json")
            if os.path.exists(p):
                runs.setdefault(s, {})[tag] = json.load(open(p))
    print(f"{'solution':20s} {'ground truth':28s} {'matched':>7s} {'mean':>7s} {'std':>7s} {'rmse':>7s} "
          f"{'GT len':>7s} {'est len':>7s} {'RPE rms':>8s} {'RPE med':>8s} {'head rms':>8s}  thesis")
    for s, by in runs.items():
        for tag, m in by.items():
            r = m["rpe"].get("relations", {})
            th = THESIS.get(s) if tag == "thesis_segment" else None
            label = "GT-extended, thesis segment" if tag == "thesis_segment" else "GROUNDTRUTH, whole run"
            print(f"{NAMES.get(s, s):20s} {label:28s} {m['matched']:7d} {m['ate']['mean']:7.3f} {m['ate']['std']:7.3f} "
                  f"{m['ate']['rmse']:7.3f} {m['length']['gt']:7.2f} {m['length']['est']:7.2f} "
                  f"{r.get('trans_rms_m', float('nan')):8.3f} {r.get('trans_median_m', float('nan')):8.3f} "
                  f"{r.get('rot_rms_deg', float('nan')):8.2f}  {'%.2f ± %.2f' % th if th else ''}")
    if "--baseline" in sys.argv:
        out = {
            "comment": "Baseline of vismap eval on the published Bicocca 2009-02-25b solutions (Rawseeds method: "
                       "SE(2) alignment, mean and N-1 std). 'thesis_segment' uses -GT-extended.csv inside the "
                       "descriptor's thesis segment; 'groundtruth' uses -GROUNDTRUTH.csv over the whole run. The "
                       "segment figures agree with the independent numpy implementation in "
                       "scripts/find_thesis_segment.py to 1e-3 m. Regenerate: scripts/rawseeds_peers.sh --baseline.",
            "thesis_table_6_1": {k: {"mean": v[0], "std": v[1]} for k, v in THESIS.items()},
            "runs": {},
        }
        for s, by in runs.items():
            for tag, m in by.items():
                r = m["rpe"]["relations"]
                out["runs"].setdefault(s, {})[tag] = {
                    "ate_mean": round(m["ate"]["mean"], 4), "ate_std": round(m["ate"]["std"], 4),
                    "ate_rmse": round(m["ate"]["rmse"], 4), "ate_max": round(m["ate"]["max"], 4),
                    "matched": m["matched"], "length_gt": round(m["length"]["gt"], 4),
                    "length_est": round(m["length"]["est"], 4), "rpe_pairs": r["pairs"],
                    "rpe_trans_rms": round(r["trans_rms_m"], 4), "rpe_trans_median": round(r["trans_median_m"], 4),
                    "rpe_rot_rms_deg": round(r["rot_rms_deg"], 3)}
        os.makedirs("results/baselines", exist_ok=True)
        with open("results/baselines/rawseeds_peers.json", "w") as f:
            json.dump(out, f, indent=2)
            f.write("\n")
        print("wrote results/baselines/rawseeds_peers.json")


if __name__ == "__main__":
    main()
