#!/bin/bash
# The benchmark run behind docs/performance.md, one step after another on an
# otherwise idle machine: colorsmooth against the PCL baseline on the Kinect
# frame and the motorcycle scan, the wasm build in Node and in the page, and
# the kernels over 10^3..10^6 points. Usage:
#   scripts/bench-all.sh PCL_BINARY KINECT_640x480.ply [MOTORCYCLE.ply]
# (build the baseline and the frame as ../shared/bench/pcl/README.md says).
set -euo pipefail
cd "$(dirname "$0")/.."
PCL=$1
KINECT=$2
MOTORCYCLE=${3:-}
OUT=docs/bench
mkdir -p $OUT
npm run build >/dev/null
cargo build --release
date -u +"started %Y-%m-%dT%H:%M:%SZ" > $OUT/run.log
git rev-parse HEAD >> $OUT/run.log
node scripts/compare-pcl.mjs --pcl "$PCL" --input "$KINECT" --reps 5 --pcl-reps 3 --json $OUT/kinect-vs-pcl.json > $OUT/kinect-vs-pcl.md 2>>$OUT/run.log
date -u +"kinect done %H:%M:%S" >> $OUT/run.log
if [ -n "$MOTORCYCLE" ]; then
  node scripts/compare-pcl.mjs --pcl "$PCL" --input "$MOTORCYCLE" --reps 3 --pcl-reps 1 --radii 0.05,0.11 --json $OUT/motorcycle-vs-pcl.json > $OUT/motorcycle-vs-pcl.md 2>>$OUT/run.log
fi
date -u +"motorcycle done %H:%M:%S" >> $OUT/run.log
node scripts/bench.mjs --reps 5 --json $OUT/wasm.json > $OUT/wasm.md 2>>$OUT/run.log
# The native times of the same four configurations, right after.
for c in "bilateral original,variation 0.05" "gaussian original 0.03" "mean batch 0.05"; do
  set -- $c
  target/release/colorsmooth bench --input "$KINECT" --filters $1 --methods $2 --radii $3 --threads 1 --reps 5
done > $OUT/native-for-wasm.md
date -u +"wasm done %H:%M:%S" >> $OUT/run.log
# The same code built for this machine's CPU (AVX-512 here) instead of
# baseline x86-64: what a native-only build would give (not the shipped one).
RUSTFLAGS="-C target-cpu=native" CARGO_TARGET_DIR=target/native-cpu cargo build --release 2>>$OUT/run.log
target/native-cpu/release/colorsmooth bench --input "$KINECT" --methods original,batch --threads 1 --reps 5 --json $OUT/native-cpu.json > $OUT/native-cpu.md 2>>$OUT/run.log
date -u +"native-cpu done %H:%M:%S" >> $OUT/run.log
target/release/colorsmooth bench --sizes 1000,10000,100000,1000000 --methods original --radii 0.05 --reps 3 --json $OUT/sizes.json > $OUT/sizes.md 2>>$OUT/run.log
date -u +"finished %H:%M:%S" >> $OUT/run.log
