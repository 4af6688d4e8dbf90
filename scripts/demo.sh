#!/usr/bin/env bash
# make demo: the main job on generated data (thesis Table 6.2), then the evaluator on the real
# Rawseeds files (Table 6.1).
#  1. `vismap synth --preset icg` and `--preset bicocca`, shortened (docs/evaluation.md, "make demo", says
#     which part of each path is shown): synthetic buildings seen by a stereo robot, in the
#     Rawseeds layout (no download, no real data needed);
#  2. on each, both variants (Stereo PTAM, SURF PTAM) through `vismap run`: features -> track
#     (local BA) -> eval. The features stage runs first (`vismap features`, all cores), shared
#     by hard links between variants whose feature options are the same; the two track stages
#     (single-threaded each) then run side by side, and the bicocca rendering runs beside icg's
#     track stages;
#  3. the Table 6.2 rows (scripts/table62.py, also written to runs/demo/table62.md) and the
#     plots of scripts/plot_eval.py for every run;
#  4. when ../shared/datasets (or $VISMAP_DATA) is there: the published CI-Graph, H-SLAM and
#     laser trajectories of Bicocca 2009-02-25b against the real ground truth (Table 6.1).
# Idempotent: generated data and finished stages are skipped on a re-run (`vismap run` is
# resumable); another frame count is another folder. Every figure printed is what the runs
# wrote: nothing is filtered.
# Environment: ICG_FRAMES (default 550), BICOCCA_FRAMES (default 1500), DEMO_OUT (runs/demo).
set -euo pipefail
VISMAP=${1:-build/vismap}
export VISMAP
OUT=${DEMO_OUT:-runs/demo}
ICG_FRAMES=${ICG_FRAMES:-550}
BICOCCA_FRAMES=${BICOCCA_FRAMES:-1500}
PY=/usr/bin/python3
VARIANTS=(stereo_ptam surf_ptam)
declare -A LABEL=([stereo_ptam]="Stereo PTAM" [surf_ptam]="SURF PTAM")
"$VISMAP" --version
mkdir -p "$OUT"
DEMO_START=$SECONDS
# On a failure or Ctrl-C, stop the runs this script started in the background (by their ids).
trap 'pids=$(jobs -p); [ -z "$pids" ] || kill $pids 2>/dev/null || true' EXIT
trap 'exit 130' INT TERM

took() { echo "   ($1: $((SECONDS - $2)) s since its start)"; }

# synth_start PRESET FRAMES: renders $OUT/<preset>_<frames>f in the background (log in
# $OUT/<preset>_<frames>f.synth.log) unless it is there; synth_wait PRESET FRAMES waits for it.
declare -A SYNTH_PID SYNTH_T0
synth_start() {
  local data=$OUT/${1}_${2}f
  SYNTH_T0[$1]=$SECONDS
  echo "== $1: vismap synth --preset $1 --seed 1 --max-frames $2 --out $data"
  if [ -f "$data/dataset.json" ]; then
    echo "   already there"
    return
  fi
  "$VISMAP" synth --preset "$1" --seed 1 --max-frames "$2" --out "$data" >"$data.synth.log" 2>&1 &
  SYNTH_PID[$1]=$!
}
synth_wait() {
  local data=$OUT/${1}_${2}f
  [ -n "${SYNTH_PID[$1]:-}" ] || return 0
  local rc=0
  wait "${SYNTH_PID[$1]}" || rc=$?
  sed 's/^/   /' "$data.synth.log"
  [ "$rc" = 0 ] || { echo "demo: vismap synth --preset $1 failed (exit $rc)" >&2; exit 1; }
  took "$1 synth" "${SYNTH_T0[$1]}"
}

# features PRESET DATA: the features stage of every variant (all cores each). The first one's
# result is handed to the others as hard links first, so a variant with the same feature
# options finds a matching manifest and skips; one with other options recomputes (the stage
# writes new files and renames, never in place).
features() {
  local name t0=$SECONDS v
  name=$(basename "$2")
  local first=$OUT/${name}_${VARIANTS[0]}
  echo "== $1: vismap features for each variant (shared when the options are the same)"
  for v in "${VARIANTS[@]}"; do
    if [ "$v" != "${VARIANTS[0]}" ] && [ ! -d "$OUT/${name}_$v/features" ]; then
      mkdir -p "$OUT/${name}_$v"
      cp -al "$first/features" "$OUT/${name}_$v/features"
    fi
    "$VISMAP" features --dataset "$2/dataset.json" --config "pipeline/variants/$v.json" --out "$OUT/${name}_$v"
  done
  took "$1 features" "$t0"
}

# tracks_start PRESET DATA: `vismap run` of every variant in the background (one track stage
# per core; with one core, one after the other); tracks_wait PRESET DATA prints their logs.
declare -A RUN_PID RUN_RC RUN_T0
tracks_start() {
  local name v run
  name=$(basename "$2")
  RUN_T0[$1]=$SECONDS
  echo "== $1: vismap run (features -> track -> eval): ${VARIANTS[*]} side by side"
  for v in "${VARIANTS[@]}"; do
    run=$OUT/${name}_$v
    mkdir -p "$run"
    "$VISMAP" run --dataset "$2/dataset.json" --variant "pipeline/variants/$v.json" --out "$run" >"$run/run.log" 2>&1 &
    RUN_PID[$name/$v]=$!
    if [ "$(nproc)" -lt 2 ]; then
      RUN_RC[$name/$v]=0
      wait "${RUN_PID[$name/$v]}" || RUN_RC[$name/$v]=$?
    fi
  done
}
tracks_wait() {
  local name v run failed=0
  name=$(basename "$2")
  for v in "${VARIANTS[@]}"; do
    run=$OUT/${name}_$v
    if [ -z "${RUN_RC[$name/$v]:-}" ]; then
      RUN_RC[$name/$v]=0
      wait "${RUN_PID[$name/$v]}" || RUN_RC[$name/$v]=$?
    fi
    echo "-- $1 ${LABEL[$v]} ($run/run.log, exit ${RUN_RC[$name/$v]}):"
    sed 's/^/   /' "$run/run.log"
    [ "${RUN_RC[$name/$v]}" = 0 ] || failed=1
  done
  [ "$failed" = 0 ] || { echo "demo: a run failed (its log is above)" >&2; exit 1; }
  took "$1 track + eval, both variants" "${RUN_T0[$1]}"
  for v in "${VARIANTS[@]}"; do
    $PY scripts/plot_eval.py "$OUT/${name}_$v/eval" --title "${LABEL[$v]}, synthetic $1 ($name)"
  done
}

ICG=$OUT/icg_${ICG_FRAMES}f
BICOCCA=$OUT/bicocca_${BICOCCA_FRAMES}f
synth_start icg "$ICG_FRAMES"
synth_wait icg "$ICG_FRAMES"
features icg "$ICG"
tracks_start icg "$ICG"
synth_start bicocca "$BICOCCA_FRAMES"  # renders while icg is tracked
synth_wait bicocca "$BICOCCA_FRAMES"
tracks_wait icg "$ICG"
features bicocca "$BICOCCA"
tracks_start bicocca "$BICOCCA"
tracks_wait bicocca "$BICOCCA"

echo
echo "== Table 6.2 form (synthetic icg: first $ICG_FRAMES frames, bicocca: first $BICOCCA_FRAMES frames; seed 1)"
ROWS=()
for v in "${VARIANTS[@]}"; do ROWS+=("icg ${LABEL[$v]}=${ICG}_$v"); done
for v in "${VARIANTS[@]}"; do ROWS+=("bicocca ${LABEL[$v]}=${BICOCCA}_$v"); done
$PY scripts/table62.py "${ROWS[@]}" --markdown "$OUT/table62.md"
echo "table: $OUT/table62.md; plots: $OUT/<dataset>_<variant>/eval/{topview,histogram}.png"
took "synthetic part" "$DEMO_START"

DATA=${VISMAP_DATA:-../shared/datasets}
if [ -d "$DATA/rawseeds/Bicocca_2009-02-25b" ]; then
  echo
  echo "== the evaluator on real data: published Bicocca 2009-02-25b solutions (Table 6.1)"
  OUT=$OUT/rawseeds_peers bash scripts/rawseeds_peers.sh
  echo "plots: $OUT/rawseeds_peers/<solution>/thesis_segment/{topview,histogram}.png"
else
  echo "(skipping the Rawseeds part: $DATA/rawseeds/Bicocca_2009-02-25b is not there; set VISMAP_DATA)"
fi
took "demo" "$DEMO_START"
