#!/usr/bin/env bash
# Scale benchmark (issue 6): cost per particle-step and memory per pellet of the paper's periodic
# screw section (preset `screw-section`: Walton–Braun and Walton laws, heat, 100 rpm, lattice
# fill 0.85) at about 20,000 pellets (10 leads) and about 1,000,000 pellets (513 leads), the same
# number of steps from the same lattice start (the pellets settle into the turning screw).
#
# Usage: bench/scale.sh [THREADS]   (default 2)
#   SCALE_STEPS (default 500), SCALE_SMALL_LEADS (10), SCALE_LARGE_LEADS (513)
# The large run needs about 1.5 GiB of memory and a few minutes per 500 steps on 2 cores.
# Last lines:
#   ratio cost-large-vs-small: X    (seconds per particle-step, large / small; target <= 1.3)
#   bytes_per_pellet_after_loop: Y  (resident memory after the time loop / pellets, large run;
#                                    target < 1024)
set -euo pipefail
cd "$(dirname "$0")/.."
threads="${1:-2}"
steps="${SCALE_STEPS:-500}"
small="${SCALE_SMALL_LEADS:-10}"
large="${SCALE_LARGE_LEADS:-513}"
cargo build --release -q -p screwdem-cli
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
duration=$(python3 -c "print($steps * 4.72e-5)")
for leads in "$small" "$large"; do
    echo "scale: $leads leads, $steps steps, $threads thread(s)" >&2
    ./target/release/screwdem run --preset screw-section --out "$work/leads-$leads" --threads "$threads" --quiet \
        --set extruder.periodic.leads="$leads" --set extruder.periodic.fill=0.85 \
        --set time.duration="$duration" --set output.interval="$duration" --set output.vtk.interval=1000 \
        > /dev/null
done
python3 - "$work/leads-$small/summary.json" "$work/leads-$large/summary.json" <<'P'
import json, sys
small, large = (json.load(open(p)) for p in sys.argv[1:3])
for name, s in (("small", small), ("large", large)):
    m, st = s["memory"], s["stages_s"]
    stages = " ".join(f"{k} {v:.1f} s" for k, v in st.items() if not k.endswith("rebuilds"))
    print(f"{name}: {s['particles']['in_system']} pellets, {s['particle_steps_per_second']:.3e} particle-steps/s, "
          f"resident after loop {m['resident_bytes_after_loop'] / 2**20:.0f} MiB "
          f"({m['bytes_per_particle_after_loop']:.0f} B/pellet), peak {m['peak_resident_bytes'] / 2**20:.0f} MiB; "
          f"{stages}, {st['rebuilds']} rebuilds ({st['fast_skin_rebuilds']} with fast skins)")
print(f"ratio cost-large-vs-small: {small['particle_steps_per_second'] / large['particle_steps_per_second']:.3f}")
print(f"bytes_per_pellet_after_loop: {large['memory']['bytes_per_particle_after_loop']:.0f}")
P
