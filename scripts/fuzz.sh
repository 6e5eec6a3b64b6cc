#!/usr/bin/env bash
# Runs every fuzz target (crates/fuzz) for SECONDS each, from a clock seed, and prints how
# many inputs each ran. CI runs the same targets for a fixed number of cases instead.
#   scripts/fuzz.sh 60
set -euo pipefail
cd "$(dirname "$0")/.."
seconds="${1:?usage: scripts/fuzz.sh SECONDS}"
COHERENCE_FUZZ_SECONDS="$seconds" cargo test --release -p coherence-fuzz --test fuzz -- \
  --nocapture --test-threads 1 2>&1 | grep -E '^fuzz |^test |test result|panicked|failed'
