#!/usr/bin/env bash
# Whole-run benchmark: 20,000 paper pellets settling into a bed (scenarios/bench-bed.toml).
# Usage: bench/bed.sh [THREADS]   (default 2). Last line: particle_steps_per_second: X
set -euo pipefail
cd "$(dirname "$0")/.."
threads="${1:-2}"
cargo build --release -q -p screwdem-cli
out="$(mktemp -d)/bench-bed"
./target/release/screwdem run --preset bench-bed --out "$out" --threads "$threads" --quiet
grep -E '"(wall_time_s|steps|particle_steps_per_second|neighbours|pair_forces|wall_forces|integrate|bookkeeping|rebuilds|fast_skin_rebuilds)"' "$out/summary.json"
rate=$(sed -n 's/.*"particle_steps_per_second": \([0-9.e+-]*\).*/\1/p' "$out/summary.json")
echo "particle_steps_per_second: $rate"
