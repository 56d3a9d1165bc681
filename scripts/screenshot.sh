#!/usr/bin/env bash
# Regenerates the README's screenshot of the demo page (docs/images/demo-page.png):
# the page test's screenshot step with UPDATE_SCREENSHOTS=1. `npm test` never
# writes it: tests leave tracked files alone.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/build-wasm.sh >/dev/null
UPDATE_SCREENSHOTS=1 node --test --test-name-pattern='screenshot for the README' tests/js/page.test.mjs
git status --short docs/images/demo-page.png
