#!/usr/bin/env bash
# Instructions per state of the full closure, by callgrind: two runs with different N, differenced.
# Only instructions executed inside `evaluate_batch` are collected (--toggle-collect), so the
# generation of the random input batch (O(N), it would not cancel) is not counted; start-up and the
# per-call set-up of the batch (workspace, validation of the mixture) cancel in the difference.
# Usage: bash crates/enskog/benches/instructions.sh [S ...]   (needs valgrind)
# The build honours RUSTFLAGS and CARGO_TARGET_DIR, e.g. for the AVX2/FMA column of BENCHMARKS.md:
#   RUSTFLAGS='-C target-cpu=x86-64-v3' CARGO_TARGET_DIR=target/x86-64-v3 bash crates/enskog/benches/instructions.sh
set -euo pipefail
cd "$(dirname "$0")/../../.."
cargo build --release -q -p enskog --example instructions
bin=${CARGO_TARGET_DIR:-target}/release/examples/instructions
count() { valgrind --tool=callgrind --callgrind-out-file=/dev/null --toggle-collect='enskog::batch::evaluate_batch*' "$bin" "$1" "$2" 2>&1 | awk '/refs:/ {gsub(",", "", $4); print $4}'; }
[ $# -gt 0 ] || set -- 2 3 5 10
for s in "$@"; do
  a=$(count "$s" 200); b=$(count "$s" 1200)
  echo "s=$s instructions/state $(( (b - a) / 1000 ))"
done
