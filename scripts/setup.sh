#!/usr/bin/env bash
# Installs what the build and the tests need on a fresh machine, skipping
# whatever is already there: the wasm32 target, clippy, wasm-bindgen-cli at
# the version Cargo.lock pins, Debian's chromium (browser tests), laspy and
# Dask (PyPI), npm packages.
set -euo pipefail
cd "$(dirname "$0")/.."
say() { echo "setup: $*" >&2; }

command -v cargo >/dev/null || { say "cargo is missing: install Rust from https://rustup.rs"; exit 1; }
command -v node >/dev/null || { say "node is missing: install Node.js 18 or newer"; exit 1; }

if ! rustup target list --installed | grep -qx wasm32-unknown-unknown; then
  say "adding the wasm32-unknown-unknown target"
  rustup target add wasm32-unknown-unknown
fi

if ! cargo clippy --version >/dev/null 2>&1; then
  say "adding clippy"
  rustup component add clippy
fi

want=$(awk '/^name = "wasm-bindgen"$/ { getline; gsub(/version = |"/, ""); print; exit }' Cargo.lock)
have=$(wasm-bindgen --version 2>/dev/null | awk '{ print $2 }' || true)
if [ "$have" != "$want" ]; then
  say "installing wasm-bindgen-cli $want (found ${have:-none}; about 3 minutes)"
  cargo install wasm-bindgen-cli --version "$want"
fi

if [ ! -x "${CHROMIUM:-/usr/bin/chromium}" ]; then
  say "installing Debian's chromium for the browser tests"
  sudo=""; [ "$(id -u)" = 0 ] || sudo=sudo
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq chromium >/dev/null
fi

# The field's own readers and the distributed engine, from PyPI: laspy
# (with lazrs) checks smoothed LAS/LAZ/COPC files in the tests; Dask runs
# the tiles as jobs (scripts/dask_smooth.py).
if ! python3 -c "import laspy, lazrs, numpy, dask.distributed" 2>/dev/null; then
  say "installing laspy, lazrs, numpy and dask[distributed] from PyPI"
  python3 -m pip install --quiet "laspy==2.7.0" "lazrs==0.8.2" numpy "dask[distributed]==2026.11.0"
fi

if [ ! -d node_modules/binaryen ] || [ ! -d node_modules/playwright-core ] || [ ! -d node_modules/three ] || [ ! -d node_modules/copc ] || [ ! -d node_modules/@loaders.gl/las ] || [ package.json -nt node_modules/.package-lock.json ]; then
  say "installing npm packages"
  npm install --no-audit --no-fund
fi
