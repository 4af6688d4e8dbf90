#!/usr/bin/env bash
# make demo: filled in by the evaluator (issue 2) and the pipeline (issue 5).
set -euo pipefail
VISMAP=${1:-build/vismap}
"$VISMAP" --version
