#!/usr/bin/env bash
# Regenerates the measured columns of BENCHMARKS.md: instructions per state (benches/instructions.sh:
# callgrind inside `evaluate_batch`, two N differenced) and states per second from `enskog bench`
# with 1 and 2 threads. Prints a markdown table. Needs valgrind.
set -euo pipefail
cd "$(dirname "$0")/../../.."
cargo build --release -q -p enskog-cli
rate() { target/release/enskog bench --species "$1" --states "$2" --threads "$3" | awk '/states\/s/ {print $4}'; }
declare -A mfix=([2]=104000 [3]=212000 [5]=657000 [10]=4050000)
declare -A target=([2]=5200 [3]=10600 [5]=33000 [10]=200000)
declare -A states=([2]=200000 [3]=100000 [5]=40000 [10]=10000)
echo "| s | instructions/state | MFIX GHD [issue] | ratio MFIX/enskog | target | states/s, 1 thread | states/s, 2 threads |"
echo "|---|---|---|---|---|---|---|"
for s in 2 3 5 10; do
  per=$(bash crates/enskog/benches/instructions.sh "$s" | awk '{print $3}')
  ratio=$(awk -v m="${mfix[$s]}" -v p="$per" 'BEGIN {printf "%.1f", m / p}')
  echo "| $s | $per | ${mfix[$s]} | $ratio | ${target[$s]} | $(rate "$s" "${states[$s]}" 1) | $(rate "$s" "${states[$s]}" 2) |"
done
