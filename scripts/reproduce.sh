#!/usr/bin/env bash
# make reproduce: the thesis study (results/thesis_study.json: the icg and bicocca presets x every
# variant of pipeline/variants/) through `vismap study run`, then `vismap study report` into
# runs/reproduce/report/ (Tables 6.1 and 6.2, the figures, report.html). The presets are rendered
# by the study when missing; finished runs are skipped, so a second `make reproduce` only redoes
# what changed. With the Rawseeds files beside it, the peers' published trajectories are evaluated
# too (Table 6.1's peer rows, scripts/rawseeds_peers.sh).
# Environment:
#   VISMAP_RAWSEEDS=DIR      a Rawseeds Bicocca_2009-02-25b session folder (SVS_L/, SVS_R/, lists,
#                            odometry, ground truth): adds the real thesis segment to the study
#   REPRODUCE_MAX_FRAMES=N   only the first N frames of each dataset: a quick end-to-end check,
#                            in runs/reproduce_<N>f/ (never mixed with the full runs)
#   REPRODUCE_JOBS=N         runs at a time (default: the number of cores)
set -euo pipefail
VISMAP=${1:-build/vismap}
export VISMAP
PY=/usr/bin/python3
STUDY=results/thesis_study.json
OUT=runs/reproduce${REPRODUCE_MAX_FRAMES:+_${REPRODUCE_MAX_FRAMES}f}
JOBS=${REPRODUCE_JOBS:-$(nproc)}
mkdir -p "$OUT"

# A derived study file (absolute paths) when the frames are limited or Rawseeds is added.
if [ -n "${REPRODUCE_MAX_FRAMES:-}" ] || [ -n "${VISMAP_RAWSEEDS:-}" ]; then
  DERIVED=$OUT/thesis_study.json
  "$PY" - "$STUDY" "$DERIVED" "$(realpath "$OUT")" "${REPRODUCE_MAX_FRAMES:-0}" "${VISMAP_RAWSEEDS:-}" <<'EOF'
import json, os, sys
src, dst, out, frames, rawseeds = sys.argv[1], sys.argv[2], sys.argv[3], int(sys.argv[4]), sys.argv[5]
base = os.path.dirname(os.path.abspath(src))
s = json.load(open(src))
s["out"] = out
s["variants"] = [os.path.normpath(os.path.join(base, v)) for v in s["variants"]]
s["peers"] = os.path.normpath(os.path.join(base, s["peers"]))
if rawseeds:
    # The repository's descriptor with the user's folder as its root.
    d = json.load(open(os.path.join(base, "..", "datasets", "descriptors", "bicocca_2009-02-25b.json")))
    d["root"] = os.path.abspath(rawseeds)
    desc = os.path.join(out, "bicocca_2009-02-25b.json")
    json.dump(d, open(desc, "w"), indent=2)
    s["datasets"].append({"descriptor": desc, "segment": "thesis_segment"})
for d in s["datasets"]:
    if "descriptor" in d:
        d["descriptor"] = os.path.normpath(os.path.join(base, d["descriptor"]))
    if frames > 0:
        d["max_frames"] = frames
json.dump(s, open(dst, "w"), indent=2)
EOF
  STUDY=$DERIVED
fi

echo "== vismap study plan $STUDY"
"$VISMAP" study plan "$STUDY"
echo
echo "== vismap study run $STUDY --jobs $JOBS (wall time and peak memory: $OUT/time.txt)"
uptime
rc=0
/usr/bin/time -v -o "$OUT/time.txt" "$VISMAP" study run "$STUDY" --jobs "$JOBS" || rc=$?
grep -E "Elapsed|Maximum resident|User time|System time" "$OUT/time.txt" | sed 's/^\s*/   /'
echo
echo "== vismap study report $STUDY --out $OUT/report"
"$VISMAP" study report "$STUDY" --out "$OUT/report"

DATA=${VISMAP_DATA:-../shared/datasets}
if [ -d "$DATA/rawseeds/Bicocca_2009-02-25b/solutions" ]; then
  echo
  echo "== Table 6.1, peer rows: the published Bicocca 2009-02-25b solutions (vismap eval)"
  OUT=$OUT/rawseeds_peers bash scripts/rawseeds_peers.sh
fi
[ "$rc" = 0 ] || { echo "reproduce: a run failed (vismap study plan $STUDY shows which)" >&2; exit "$rc"; }
