#!/usr/bin/env bash
# The main job on a fresh machine: build, make a scene, add noise, smooth, score, draw.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
cargo build --release --quiet
cs=target/release/colorsmooth
out=demo-out
mkdir -p "$out"
$cs scene "$out/clean.ply" --name office
$cs noise "$out/clean.ply" "$out/noisy.ply" --kind gaussian --sigma 15 --seed 1
$cs smooth "$out/noisy.ply" "$out/smooth.ply" --filter bilateral --method original --radius 0.03 --sigma-c 20
echo -n "noisy:    "; $cs uqi "$out/clean.ply" "$out/noisy.ply"
echo -n "smoothed: "; $cs uqi "$out/clean.ply" "$out/smooth.ply"
$cs render "$out/side-by-side.png" "$out/noisy.ply" "$out/smooth.ply"
