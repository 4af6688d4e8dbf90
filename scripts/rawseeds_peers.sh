#!/usr/bin/env bash
# Evaluates the three published Bicocca 2009-02-25b solutions with `vismap eval` (Rawseeds
# method) on the thesis segment and on the external ground truth, prints the table, draws
# the plots. `--baseline` also rewrites results/baselines/rawseeds_peers.json.
set -euo pipefail
VISMAP=${VISMAP:-build/vismap}
DATA=${VISMAP_DATA:-../shared/datasets}
ROOT="$DATA/rawseeds/Bicocca_2009-02-25b"
OUT=${OUT:-runs/rawseeds_peers}
DESC=datasets/descriptors/bicocca_2009-02-25b.json
if [ ! -d "$ROOT" ]; then echo "rawseeds_peers: $ROOT is missing (set VISMAP_DATA)" >&2; exit 1; fi
read -r T0 T1 < <(/usr/bin/python3 -c "import json;s=json.load(open('$DESC'))['segments']['thesis_segment'];print('%.6f %.6f'%(s['t_start'],s['t_end']))")
mkdir -p "$OUT"
for s in CI-GRAPH_Stereo H-SLAM_Trinocular GraphSLAM_Laser; do
  "$VISMAP" -q eval --est "$ROOT/solutions/$s.csv" --est-format rawseeds \
    --gt "$ROOT/Bicocca_2009-02-25b-GT-extended.csv" --gt-format rawseeds --align se2 \
    --t-start "$T0" --t-end "$T1" --relations "$ROOT/Bicocca_2009-02-25b.relations" --out "$OUT/$s/thesis_segment"
  "$VISMAP" -q eval --est "$ROOT/solutions/$s.csv" --est-format rawseeds \
    --gt "$ROOT/Bicocca_2009-02-25b-GROUNDTRUTH.csv" --gt-format rawseeds --align se2 \
    --relations "$ROOT/Bicocca_2009-02-25b.relations" --out "$OUT/$s/groundtruth"
  /usr/bin/python3 scripts/plot_eval.py "$OUT/$s/thesis_segment" --title "$s, thesis segment"
done
/usr/bin/python3 scripts/eval_table.py "$OUT" ${1:+$1}
