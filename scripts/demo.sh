#!/usr/bin/env bash
# make demo. For now (issue 2): the evaluator on real data — the published CI-Graph and
# H-SLAM trajectories of Bicocca 2009-02-25b against the real ground truth, on the thesis
# segment (Table 6.1) and on the external ground truth, with their plots.
set -euo pipefail
VISMAP=${1:-build/vismap}
export VISMAP
"$VISMAP" --version
OUT=${OUT:-runs/demo/rawseeds_peers} bash scripts/rawseeds_peers.sh
echo
echo "plots: runs/demo/rawseeds_peers/<solution>/thesis_segment/{topview,histogram}.png"
