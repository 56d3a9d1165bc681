#!/usr/bin/env bash
# Every test: native, wasm on Node (bit-for-bit parity), the npm package from
# JS (entries, workers, PLY, the packed tarball, a browser page). `npm test` runs this.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
echo "== native tests (cargo test)"
cargo test --release
echo "== wasm tests on Node (golden parity), scalar and simd128 builds"
cargo test --release --target wasm32-unknown-unknown --no-default-features --test parity
CARGO_TARGET_DIR=target/wasm-simd RUSTFLAGS="-C target-feature=+simd128" \
  cargo test --release --target wasm32-unknown-unknown --no-default-features --test parity
echo "== the npm package"
scripts/build-wasm.sh
echo "== JS tests (node --test)"
node --test tests/js/
