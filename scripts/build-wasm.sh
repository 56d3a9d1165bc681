#!/usr/bin/env bash
# Builds the npm package's wasm (crates/colorsmooth-wasm): cargo for wasm32 with SIMD (simd128: the
# distance and weight loops vectorize; bit-identical to the scalar build, which
# the golden tests check), wasm-bindgen for the web (ES module) and for Node
# (CommonJS), then wasm-opt from the npm binaryen.
set -euo pipefail
cd "$(dirname "$0")/.."
export CARGO_TARGET_DIR=target/wasm-simd RUSTFLAGS="-C target-feature=+simd128"
cargo build --release --target wasm32-unknown-unknown -p colorsmooth-wasm
wasm=$CARGO_TARGET_DIR/wasm32-unknown-unknown/release/colorsmooth_wasm.wasm
wasm-bindgen --target web --no-typescript --out-name colorsmooth --out-dir www/pkg "$wasm"
wasm-bindgen --target nodejs --no-typescript --out-name colorsmooth --out-dir www/pkg-node "$wasm"
# The package is "type": "module"; the Node glue is CommonJS.
echo '{ "type": "commonjs" }' > www/pkg-node/package.json
features=(--enable-bulk-memory --enable-mutable-globals --enable-nontrapping-float-to-int
          --enable-sign-ext --enable-reference-types --enable-multivalue --enable-simd)
for dir in www/pkg www/pkg-node; do
  node_modules/.bin/wasm-opt -O3 "${features[@]}" "$dir/colorsmooth_bg.wasm" -o "$dir/colorsmooth_bg.wasm"
done

# The types for `require` (TypeScript reads .d.cts for CommonJS): the same
# declarations, copied so that there is one source.
cp www/lib/index.d.ts www/lib/index.d.cts
ls -l www/pkg/colorsmooth_bg.wasm
