#!/usr/bin/env bash
# Installs what the build and the tests need, skipping what is already there.
set -euo pipefail
cd "$(dirname "$0")/.."
command -v cargo >/dev/null || { echo "setup: cargo is missing: install Rust from https://rustup.rs" >&2; exit 1; }
cargo fetch --quiet
