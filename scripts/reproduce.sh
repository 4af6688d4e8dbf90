#!/usr/bin/env bash
# make reproduce: regenerates the reproduced tables under runs/reproduce/ and prints them.
# Today: Table 6.1's peer rows (scripts/rawseeds_peers.sh) and the search for the thesis
# segment that produces them (scripts/find_thesis_segment.py); the pipeline's Table 6.2 rows
# join as their stages land.
set -euo pipefail
VISMAP=${1:-build/vismap}
export VISMAP
echo "== the thesis segment of Bicocca 2009-02-25b (Table 6.1 peer figures)"
/usr/bin/python3 scripts/find_thesis_segment.py
echo
echo "== Table 6.1, peer rows (vismap eval)"
OUT=runs/reproduce/rawseeds_peers bash scripts/rawseeds_peers.sh
