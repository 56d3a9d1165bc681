#!/usr/bin/env bash
# Every test: native, lints and docs, wasm on Node (bit-for-bit parity), the
# npm package from JS (entries, workers, files, three.js, the packed tarball,
# browser pages). `npm test` runs this.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
echo "== native tests (cargo test)"
cargo test --release
echo "== lints and docs (clippy native and wasm, rustdoc; warnings denied)"
cargo clippy --release --all-targets -- -D warnings
cargo clippy --release --target wasm32-unknown-unknown --lib -- -D warnings
RUSTDOCFLAGS="-D warnings" cargo doc --no-deps
echo "== wasm tests on Node (golden parity): cargo test --target wasm32-unknown-unknown, scalar and simd128 builds"
cargo test --release --target wasm32-unknown-unknown
CARGO_TARGET_DIR=target/wasm-simd RUSTFLAGS="-C target-feature=+simd128" \
  cargo test --release --target wasm32-unknown-unknown -p colorsmooth --test parity
echo "== the npm package"
scripts/build-wasm.sh
echo "== JS tests (node --test)"
node --test tests/js/
