#!/usr/bin/env bash
# make demo: the main job on embedded data, then the evaluator on the real Rawseeds files.
#  1. `vismap synth --preset tiny`: a small synthetic building seen by a stereo robot,
#     written in the Rawseeds layout (no download, no real data needed);
#  2. `vismap run` with the SURF PTAM variant: features -> track (local BA) -> eval;
#  3. when ../shared/datasets (or $VISMAP_DATA) is there: the published CI-Graph, H-SLAM and
#     laser trajectories of Bicocca 2009-02-25b against the real ground truth (Table 6.1).
set -euo pipefail
VISMAP=${1:-build/vismap}
export VISMAP
OUT=runs/demo
"$VISMAP" --version
mkdir -p "$OUT"

echo "== 1. synthetic world: vismap synth --preset tiny --seed 1"
if [ ! -f "$OUT/tiny/dataset.json" ]; then
  "$VISMAP" synth --preset tiny --seed 1 --out "$OUT/tiny"
fi

echo "== 2. SURF PTAM on it: vismap run (features -> track -> eval)"
"$VISMAP" run --dataset "$OUT/tiny/dataset.json" --variant pipeline/variants/surf_ptam.json --out "$OUT/tiny_surf_ptam"
/usr/bin/python3 scripts/plot_eval.py "$OUT/tiny_surf_ptam/eval" --title "SURF PTAM, synthetic tiny"
/usr/bin/python3 - "$OUT/tiny_surf_ptam" <<'PY'
import json, sys
run = sys.argv[1]
m = json.load(open(run + "/eval/metrics.json"))
k = json.load(open(run + "/keyframes/manifest.json"))["counts"]
print(f"{'experiment':22s} {'GT length':>9s} {'est length':>10s} {'mean ATE':>9s} {'std ATE':>8s} {'map points':>10s} {'lost':>5s}")
print(f"{'tiny SURF PTAM':22s} {m['length']['gt']:9.2f} {m['length']['est']:10.2f} {m['ate']['mean']:9.3f} "
      f"{m['ate']['std']:8.3f} {k['map_points']:10d} {k['lost_frames']:5d}")
PY
echo "plots: $OUT/tiny_surf_ptam/eval/{topview,histogram}.png"

DATA=${VISMAP_DATA:-../shared/datasets}
if [ -d "$DATA/rawseeds/Bicocca_2009-02-25b" ]; then
  echo
  echo "== 3. the evaluator on real data: published Bicocca 2009-02-25b solutions (Table 6.1)"
  OUT=$OUT/rawseeds_peers bash scripts/rawseeds_peers.sh
  echo "plots: $OUT/rawseeds_peers/<solution>/thesis_segment/{topview,histogram}.png"
else
  echo "(skipping the Rawseeds part: $DATA/rawseeds/Bicocca_2009-02-25b is not there; set VISMAP_DATA)"
fi
