#!/usr/bin/env bash
# make demo: the main job on generated data (thesis Table 6.2), then the evaluator on the real
# Rawseeds files (Table 6.1).
#  1. `vismap synth --preset icg` and `--preset bicocca`, shortened (README "make demo": which
#     part of each path is shown): synthetic buildings seen by a stereo robot, in the Rawseeds
#     layout (no download, no real data needed);
#  2. on each, both variants (Stereo PTAM, SURF PTAM) through `vismap run`: features -> track
#     (local BA) -> eval. The features stage is computed once per dataset and handed to the
#     second variant's run folder as hard links (both variants use the same feature options;
#     `vismap run` re-checks the manifest and recomputes if they ever differ); the two track
#     stages, single-threaded each, then run side by side on two cores;
#  3. the Table 6.2 rows (scripts/table62.py, also written to runs/demo/table62.md) and the
#     plots of scripts/plot_eval.py for every run;
#  4. when ../shared/datasets (or $VISMAP_DATA) is there: the published CI-Graph, H-SLAM and
#     laser trajectories of Bicocca 2009-02-25b against the real ground truth (Table 6.1).
# Idempotent: generated data and finished stages are skipped on a re-run (`vismap run` is
# resumable); a different frame count is a different folder.
# Environment: ICG_FRAMES (default 500), BICOCCA_FRAMES (default 1200), DEMO_OUT (runs/demo).
set -euo pipefail
VISMAP=${1:-build/vismap}
export VISMAP
OUT=${DEMO_OUT:-runs/demo}
ICG_FRAMES=${ICG_FRAMES:-500}
BICOCCA_FRAMES=${BICOCCA_FRAMES:-1200}
PY=/usr/bin/python3
VARIANTS=(stereo_ptam surf_ptam)
declare -A VARIANT_LABEL=([stereo_ptam]="Stereo PTAM" [surf_ptam]="SURF PTAM")
"$VISMAP" --version
mkdir -p "$OUT"
DEMO_START=$SECONDS

step_time() { echo "   ($1: $((SECONDS - $2)) s)"; }

# run_variants PRESET DATASET_DIR: both variants on one dataset; the run folders are
# $OUT/<dataset folder name>_<variant>.
run_variants() {
  local preset=$1 data=$2 name t0
  name=$(basename "$data")
  t0=$SECONDS
  echo "== $preset: features once for both variants (vismap features, all cores)"
  "$VISMAP" features --dataset "$data/dataset.json" --config "pipeline/variants/${VARIANTS[0]}.json" \
    --out "$OUT/${name}_${VARIANTS[0]}"
  local first=$OUT/${name}_${VARIANTS[0]}
  for v in "${VARIANTS[@]:1}"; do
    local run=$OUT/${name}_$v
    if [ ! -d "$run/features" ]; then
      mkdir -p "$run"
      cp -al "$first/features" "$run/features"
    fi
  done
  step_time "features" "$t0"

  t0=$SECONDS
  echo "== $preset: vismap run (features -> track -> eval), ${VARIANTS[*]} side by side"
  local pids=() rcs=() v i
  for i in "${!VARIANTS[@]}"; do
    v=${VARIANTS[$i]}
    local run=$OUT/${name}_$v
    mkdir -p "$run"
    "$VISMAP" run --dataset "$data/dataset.json" --variant "pipeline/variants/$v.json" --out "$run" \
      >"$run/run.log" 2>&1 &
    pids[$i]=$!
    # One track stage per core; with a single core they run one after the other.
    if [ "$(nproc)" -lt 2 ]; then
      rcs[$i]=0
      wait "${pids[$i]}" || rcs[$i]=$?
    fi
  done
  local failed=0
  for i in "${!VARIANTS[@]}"; do
    v=${VARIANTS[$i]}
    if [ -z "${rcs[$i]:-}" ]; then
      rcs[$i]=0
      wait "${pids[$i]}" || rcs[$i]=$?
    fi
    [ "${rcs[$i]}" = 0 ] || failed=1
    echo "-- ${VARIANT_LABEL[$v]} ($OUT/${name}_$v/run.log, exit ${rcs[$i]}):"
    sed 's/^/   /' "$OUT/${name}_$v/run.log"
  done
  [ "$failed" = 0 ] || { echo "demo: a run failed (its log is above)" >&2; exit 1; }
  step_time "track + eval" "$t0"
  for v in "${VARIANTS[@]}"; do
    $PY scripts/plot_eval.py "$OUT/${name}_$v/eval" --title "${VARIANT_LABEL[$v]}, synthetic $preset ($name)"
  done
}

# synth PRESET FRAMES: the shortened preset in $OUT/<preset>_<frames>f (skipped when there).
synth() {
  local preset=$1 frames=$2 data=$OUT/${1}_${2}f t0=$SECONDS
  echo "== $preset: vismap synth --preset $preset --seed 1 --max-frames $frames"
  if [ -f "$data/dataset.json" ]; then
    echo "   already there: $data"
  else
    "$VISMAP" synth --preset "$preset" --seed 1 --max-frames "$frames" --out "$data"
  fi
  step_time "synth" "$t0"
}

synth icg "$ICG_FRAMES"
run_variants icg "$OUT/icg_${ICG_FRAMES}f"
synth bicocca "$BICOCCA_FRAMES"
run_variants bicocca "$OUT/bicocca_${BICOCCA_FRAMES}f"

echo
echo "== Table 6.2 form (synthetic icg: first $ICG_FRAMES frames, bicocca: first $BICOCCA_FRAMES frames)"
ROWS=()
for preset in icg bicocca; do
  frames_var=${preset^^}_FRAMES
  for v in "${VARIANTS[@]}"; do
    ROWS+=("$preset ${VARIANT_LABEL[$v]}=$OUT/${preset}_${!frames_var}f_$v")
  done
done
$PY scripts/table62.py "${ROWS[@]}" --markdown "$OUT/table62.md"
echo "table: $OUT/table62.md; plots: $OUT/<dataset>_<variant>/eval/{topview,histogram}.png"
step_time "synthetic part" "$DEMO_START"

DATA=${VISMAP_DATA:-../shared/datasets}
if [ -d "$DATA/rawseeds/Bicocca_2009-02-25b" ]; then
  echo
  echo "== the evaluator on real data: published Bicocca 2009-02-25b solutions (Table 6.1)"
  OUT=$OUT/rawseeds_peers bash scripts/rawseeds_peers.sh
  echo "plots: $OUT/rawseeds_peers/<solution>/thesis_segment/{topview,histogram}.png"
else
  echo "(skipping the Rawseeds part: $DATA/rawseeds/Bicocca_2009-02-25b is not there; set VISMAP_DATA)"
fi
step_time "demo" "$DEMO_START"
