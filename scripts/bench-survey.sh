#!/usr/bin/env bash
# The survey measurement of docs/scale.md: a generated aerial cloud of 10⁸
# points cut by laspy into 8 × 8 LAZ tiles, smoothed as one survey in one
# process (`smooth --out-dir --memory`) and on Dask (`local:1` and
# `local:2`, one thread a job), RUNS times each in turns; every output is
# compared with the one process's (cmp) and, through laspy, with the one
# file smoothed whole (its cut into the same tiles).
#
#     scripts/bench-survey.sh WORK_DIR [RUNS] [SMOOTH OPTIONS…]
#
# Writes WORK_DIR/runs.jsonl (one line a run: kind, seconds, the Dask
# report) and prints it. Needs ~6 GB of disk for the files and ~8 GB of
# memory for laspy's cut.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
work="$1"; runs="${2:-3}"; shift $(( $# >= 2 ? 2 : 1 ))
options=("$@")
[ ${#options[@]} -gt 0 ] || options=(--filter bilateral --radius 0.5)
bin="$root/target/release/colorsmooth"
mkdir -p "$work"
cd "$work"
[ -f cloud.laz ] || python3 "$root/scripts/make_aerial_laz.py" cloud.laz --points 100000000
[ -d tiles ] || python3 "$root/scripts/cut_tiles.py" cloud.laz tiles --grid 8 > /dev/null
log="$work/runs.jsonl"
: > "$log"
seconds() { python3 -c "import time; print(time.monotonic())"; }
for run in $(seq 1 "$runs"); do
  rm -rf one && start=$(seconds)
  "$bin" smooth tiles/*.laz --out-dir one --memory 4GiB "${options[@]}" > /dev/null
  echo "{\"kind\": \"one process\", \"run\": $run, \"seconds\": $(python3 -c "print($(seconds) - $start)")}" >> "$log"
  for workers in 1 2; do
    rm -rf "dask$workers"
    report=$(RAYON_NUM_THREADS=$workers python3 "$root/scripts/dask_smooth.py" 'tiles/*.laz' --out-dir "dask$workers" \
      --scheduler "local:$workers" --bin "$bin" --job-threads 1 --threads "$workers" --job-memory 2GiB "${options[@]}" 2> /dev/null | tail -1)
    echo "{\"kind\": \"local:$workers\", \"run\": $run, \"report\": $report}" >> "$log"
    for f in one/*; do cmp "$f" "dask$workers/$(basename "$f")"; done
  done
done
# The one file smoothed whole, cut as the survey was: each tile's colors, in order.
if [ ! -d whole-tiles ]; then
  "$bin" smooth cloud.laz whole.laz --memory 4GiB "${options[@]}" > /dev/null
  python3 "$root/scripts/cut_tiles.py" whole.laz whole-tiles --grid 8 > /dev/null
fi
python3 - "$work" <<'EOF'
import glob, os, sys
import laspy, numpy as np
work = sys.argv[1]
tiles = sorted(glob.glob(os.path.join(work, "whole-tiles", "*.laz")))
for path in tiles:
    a, b = laspy.read(path), laspy.read(os.path.join(work, "one", os.path.basename(path)))
    for c in ("red", "green", "blue", "X", "Y", "Z", "gps_time"):
        assert np.array_equal(np.asarray(a[c]), np.asarray(b[c])), (path, c)
print(f"bench-survey: the {len(tiles)} tiles' colors are the one file's smoothed whole")
EOF
cat "$log"
