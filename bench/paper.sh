#!/usr/bin/env bash
# The paper's open-discharge case (preset moysey2005-open) timed from a filled state.
#
# Usage: bench/paper.sh [THREADS]            (default 2)
#   PAPER_FILL_S=1.0    simulated seconds of filling before the timed segment (cached)
#   PAPER_SEGMENT_S=0.1 simulated seconds timed
#   PAPER_FULL=1        instead: the whole 20 s run from an empty machine, timed end to end
#
# Method: the fill (t = 0 .. PAPER_FILL_S, the hopper and throat full, pellets entering the
# screw) is run once and its output folder, with its final checkpoint, kept under
# target/bench/paper-fill-<version>-<preset>-<fill> (<preset>: the start of the preset text's
# SHA-256, so that a changed preset is filled again: the resumed segment runs the scenario saved
# in the fill's checkpoint); it is re-made when missing or refused (a checkpoint from another
# program version). Each timing copies that folder and runs `screwdem resume` for
# PAPER_SEGMENT_S more seconds; the rate is the resumed segment's own particle-steps over its own
# wall time (summary.json totals minus the fill's); so are its stage timers.
# Last line: particle_steps_per_second: X
set -euo pipefail
cd "$(dirname "$0")/.."
threads="${1:-2}"
fill="${PAPER_FILL_S:-1.0}"
segment="${PAPER_SEGMENT_S:-0.1}"
target_dir="${CARGO_TARGET_DIR:-target}"
cargo build --release -q -p screwdem-cli
bin="$target_dir/release/screwdem"
version="$("$bin" --version | awk '{print $2}')"
preset="$("$bin" preset moysey2005-open | sha256sum | cut -c1-12)"
# No VTK frames: the timing is of the simulation, not of writing ParaView files.
no_vtk=(--set output.vtk.interval=1000)

summary_field() { # FILE KEY: a number from summary.json
  python3 -c 'import json,sys; s=json.load(open(sys.argv[1])); print(s[sys.argv[2]])' "$1" "$2"
}

print_stages() { # FILE
  python3 - "$1" <<'EOF'
import json, sys
s = json.load(open(sys.argv[1]))
st = s["stages_s"]
total = sum(v for k, v in st.items() if not k.endswith("rebuilds"))
for k, v in st.items():
    if k.endswith("rebuilds"):
        print(f"  {k:<18}  {v}")
    else:
        print(f"  {k:<18}  {v:9.2f} s  {100 * v / total:5.1f} %")
p = s["particles"]
print(f"  pellets: inserted {p['inserted']}, removed {p['removed']}, in system {p['in_system']}, lost {p['lost']}")
EOF
}

echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //'), load $(cut -d' ' -f1-3 /proc/loadavg)"
if [ "${PAPER_FULL:-0}" = 1 ]; then
  out="$(mktemp -d)/paper-full"
  echo "full run: moysey2005-open, 20 s simulated, $threads threads"
  start=$(date +%s.%N)
  "$bin" run --preset moysey2005-open --out "$out" --threads "$threads" --quiet "${no_vtk[@]}"
  end=$(date +%s.%N)
  echo "wall time (whole command): $(python3 -c "print(f'{$end - $start:.1f}')") s"
  print_stages "$out/summary.json"
  echo "particle_steps_per_second: $(summary_field "$out/summary.json" particle_steps_per_second)"
  exit 0
fi

cache="target/bench/paper-fill-$version-$preset-$fill"
make_fill() {
  rm -rf "$cache"
  mkdir -p target/bench
  echo "filling: moysey2005-open from empty to t = $fill s (once; cached in $cache)"
  "$bin" run --preset moysey2005-open --out "$cache" --threads "$threads" --quiet \
    --set time.duration="$fill" "${no_vtk[@]}" >/dev/null
}
[ -f "$cache/summary.json" ] || make_fill

work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
run_segment() {
  rm -rf "$work/run"
  cp -r "$cache" "$work/run"
  "$bin" resume "$work/run" --duration "$(python3 -c "print($fill + $segment)")" --threads "$threads" --quiet >"$work/log" 2>&1
}
if ! run_segment; then
  echo "the cached fill was refused ($(tail -1 "$work/log")); filling again"
  make_fill
  run_segment || { cat "$work/log"; exit 1; }
fi

python3 - "$cache/summary.json" "$work/run/summary.json" "$threads" "$fill" "$segment" <<'EOF'
import json, sys
a = json.load(open(sys.argv[1]))
b = json.load(open(sys.argv[2]))
ps_a = a["particle_steps_per_second"] * a["wall_time_s"]
ps_b = b["particle_steps_per_second"] * b["wall_time_s"]
wall = b["wall_time_s"] - a["wall_time_s"]
steps = b["steps"] - a["steps"]
rate = (ps_b - ps_a) / wall
print(f"segment: t = {sys.argv[4]} .. {float(sys.argv[4]) + float(sys.argv[5]):g} s, {steps} steps, "
      f"{(ps_b - ps_a) / steps:.0f} pellets on average, {wall:.2f} s wall, {sys.argv[3]} threads")
print("per-stage wall time of the segment:")
# A resumed run's timers cover every segment: the segment's are the difference.
st = {k: v - a["stages_s"][k] for k, v in b["stages_s"].items()}
total = sum(v for k, v in st.items() if not k.endswith("rebuilds"))
for k, v in st.items():
    if not k.endswith("rebuilds"):
        print(f"  {k:<18}  {v:9.2f} s  {100 * v / total:5.1f} %")
print(f"  rebuilds            {st['rebuilds']} ({st['fast_skin_rebuilds']} with fast skins)")
p = b["particles"]
print(f"pellets: inserted {p['inserted']}, removed {p['removed']}, in system {p['in_system']}, lost {p['lost']}")
print(f"20 s at this rate: {20.0 / 4.72e-5 * (ps_b - ps_a) / steps / rate / 60:.1f} min")
print(f"particle_steps_per_second: {rate:.4g}")
EOF
