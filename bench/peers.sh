#!/usr/bin/env bash
# screwdem side by side with LAMMPS and LIGGGHTS (Debian packages) on the same machine.
#
# Usage: bench/peers.sh            (about 15 minutes on 2 cores)
#   PEERS_CHUTE_STEPS=2000   steps of each chute segment (dt = 1e-4)
#   PEERS_SCREW_STEPS=3000   steps of each periodic-screw segment (dt = 4.7e-5)
#   PEERS_ROUNDS=3           alternations of peer and ours per comparison
#   CHUTE_DATA=PATH          the LAMMPS chute data file (default ../shared/bench/data.chute)
#
# Installs lammps, liggghts and openmpi-bin with apt-get when missing. Then, alternately, each
# peer and our equivalent from the same initial state for the same number of steps:
#   chute-1core   LAMMPS chute (bench/chute/in.chute.lmp), 1 MPI rank  vs  screwdem --threads 1
#   chute-2core   the same on 2 MPI ranks                              vs  screwdem --threads 2
#   screw-2core   LIGGGHTS periodic screw (bench/screw/in.screw.liggghts), 2 ranks vs --threads 2
# Peer rates are atoms x steps / "Loop time"; ours are summary.json's particle_steps_per_second
# (both: the time-step loop only, no start-up). Each comparison runs PEERS_ROUNDS rounds, each
# round the peer then ours right after it, and its ratio is the median of the rounds' ratios:
# this machine's speed moves by 20 % and more from minute to minute, so one pair of runs can
# land on either side of a change. The chute's kinetic energy series of both codes (first
# round, one core) are printed side by side and compared. Last lines: ratio NAME: X (ours /
# peer, the median over the rounds).
set -euo pipefail
cd "$(dirname "$0")/.."
root="$(pwd)"
chute_steps="${PEERS_CHUTE_STEPS:-2000}"
screw_steps="${PEERS_SCREW_STEPS:-3000}"
rounds="${PEERS_ROUNDS:-3}"
[[ "$rounds" =~ ^[1-9][0-9]*$ ]] || { echo "PEERS_ROUNDS must be a whole number of rounds, 1 or more, not '$rounds'" >&2; exit 2; }
chute_data="${CHUTE_DATA:-$root/../shared/bench/data.chute}"
chute_data="$(cd "$(dirname "$chute_data")" && pwd)/$(basename "$chute_data")"
target_dir="${CARGO_TARGET_DIR:-target}"
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_rmaps_base_oversubscribe=1

missing=()
command -v lmp >/dev/null || missing+=(lammps)
command -v liggghts >/dev/null || missing+=(liggghts)
command -v mpirun >/dev/null || missing+=(openmpi-bin)
if [ ${#missing[@]} -gt 0 ]; then
  echo "installing ${missing[*]}"
  sudo=""
  [ "$(id -u)" = 0 ] || sudo="sudo"
  # The package lists first: a fresh machine may have none, and install would not find them.
  $sudo apt-get -o DPkg::Lock::Timeout=300 update >/dev/null
  $sudo env DEBIAN_FRONTEND=noninteractive apt-get -o DPkg::Lock::Timeout=300 install -y --no-install-recommends \
    "${missing[@]}" >/dev/null
fi

cargo build --release -q -p screwdem-cli
bin="$(cd "$target_dir/release" && pwd)/screwdem"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //'), load $(cut -d' ' -f1-3 /proc/loadavg)"
lammps_banner="$(echo | lmp -log none 2>/dev/null || true)"
liggghts_banner="$(echo | liggghts -log none 2>/dev/null || true)"
echo "peers: $(grep -m1 -o 'LAMMPS ([^)]*)' <<<"$lammps_banner" || echo LAMMPS), $(grep -m1 -o 'LIGGGHTS-PUBLIC [0-9.]*' <<<"$liggghts_banner" || echo LIGGGHTS)"

# Rate of a LAMMPS/LIGGGHTS log: atoms x steps / loop time.
peer_rate() {
  grep -a -m1 '^Loop time of' "$1" | awk '{print $12 * $9 / $4}'
}
our_rate() {
  python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["particle_steps_per_second"])' "$1/summary.json"
}

# ---- chute ------------------------------------------------------------------------------------
every=200
python3 bench/chute/convert.py "$chute_data" --out "$work/chute.toml" --steps "$chute_steps" --stats-every "$every"
lammps_chute() { # RANKS LOG
  (cd "$work" && mpirun -np "$1" lmp -in "$root/bench/chute/in.chute.lmp" -var data "$chute_data" \
    -var steps "$chute_steps" -var every "$every" -log none -screen "$2" >/dev/null)
}
ours_chute() { # THREADS DIR
  "$bin" run "$work/chute.toml" --out "$2" --threads "$1" --quiet --force >/dev/null 2>"$work/ours.err" ||
    { cat "$work/ours.err"; exit 1; }
}
declare -A ratio
# The median of the numbers given (one per argument), printed with three decimals.
median() {
  python3 -c 'import statistics, sys; print(f"{statistics.median(map(float, sys.argv[1:])):.3f}")' "$@"
}
for n in 1 2; do
  echo
  echo "== chute, $n core(s): 32,000 spheres, $chute_steps steps, $rounds round(s) =="
  round_ratios=()
  for r in $(seq "$rounds"); do
    lammps_chute "$n" "$work/lammps-$n-$r.log"
    lr=$(peer_rate "$work/lammps-$n-$r.log")
    ours_chute "$n" "$work/ours-chute-$n-$r"
    our=$(our_rate "$work/ours-chute-$n-$r")
    round_ratios+=("$(python3 -c "print($our / $lr)")")
    printf 'round %d: LAMMPS %d rank(s) %.3e, screwdem %d thread(s) %.3e particle-steps/s, ratio %.3f\n' \
      "$r" "$n" "$lr" "$n" "$our" "${round_ratios[-1]}"
  done
  ratio[chute-${n}core]=$(median "${round_ratios[@]}")
done

echo
echo "== chute kinetic energy (translational, sum of m v^2/2), 1-core runs =="
python3 - "$work/lammps-1-1.log" "$work/ours-chute-1-1/stats.csv" <<'EOF'
import csv, sys
lmp = {}
lines = open(sys.argv[1], errors="replace").read().splitlines()
for k, line in enumerate(lines):
    if line.split()[:2] == ["Step", "Atoms"]:
        for row in lines[k + 1:]:
            w = row.split()
            if not w or not w[0].isdigit():
                break
            lmp[int(w[0])] = float(w[2])
        break
ours = {}
for row in csv.DictReader(open(sys.argv[2])):
    ours[round(float(row["time_s"]) / 1e-4)] = float(row["kinetic_translational_j"])
steps = sorted(set(lmp) & set(ours))
print(f"{'step':>6} {'LAMMPS':>14} {'screwdem':>14} {'rel. diff':>10}")
worst = 0.0
for s in steps:
    d = (ours[s] - lmp[s]) / lmp[s]
    worst = max(worst, abs(d))
    print(f"{s:>6} {lmp[s]:>14.6g} {ours[s]:>14.6g} {d:>10.2e}")
s0, s1 = steps[0], steps[-1]
trend_l = (lmp[s1] - lmp[s0]) / lmp[s0]
trend_o = (ours[s1] - ours[s0]) / ours[s0]
print(f"KE change over the run: LAMMPS {trend_l:+.3%}, screwdem {trend_o:+.3%}")
# Same physics: every sample within 0.1 % and the change over the run within a quarter of
# LAMMPS's change plus 0.03 % of KE. The flow starts steady, so its KE drifts slowly (+0.35 %
# in 2000 steps); the two codes agree to ~6e-5. A chute 1 degree steeper adds ~+0.07 % over
# 2000 steps, frictionless grains or gravity along the wrong axis change it by percents.
ok = worst <= 1e-3 and abs(trend_o - trend_l) <= 0.25 * abs(trend_l) + 3e-4
print(f"kinetic energy trend: {'same' if ok else 'DIFFERENT'} (largest relative difference {worst:.2e})")
EOF

# ---- periodic screw ---------------------------------------------------------------------------
echo
scenario="$root/bench/screw/screw-periodic.toml"
"$bin" run "$scenario" --out "$work/screw-0" --threads 2 --quiet --force --set time.duration=4.7e-5 >/dev/null 2>&1
lead=0.0508
zmax=$(python3 -c "print(10 * $lead)")
python3 bench/screw/to_liggghts.py data "$work/screw-0/vtk/particles_00000.vtp" "$work/screw.data" --zmax "$zmax"
"$bin" geometry "$scenario" --wall screw --stl "$work/screw-full.stl" --max-edge 0.01 --max-angle 6 >/dev/null
triangles=$(python3 bench/screw/to_liggghts.py stl "$work/screw-full.stl" "$work/screw.stl" --zmax "$zmax")
pellets=$(grep -m1 ' atoms' "$work/screw.data" | awk '{print $1}')
echo "== periodic screw, 2 cores: $pellets pellets, 10 leads, 60 rpm, $screw_steps steps, $rounds round(s) (LIGGGHTS mesh: $triangles triangles) =="
round_ratios=()
for r in $(seq "$rounds"); do
  (cd "$work" && mpirun -np 2 liggghts -in "$root/bench/screw/in.screw.liggghts" -var data "$work/screw.data" \
    -var stl "$work/screw.stl" -var steps "$screw_steps" -var every 1000 -log none -screen "$work/liggghts-$r.log" >/dev/null)
  lr=$(peer_rate "$work/liggghts-$r.log")
  "$bin" run "$scenario" --out "$work/screw-ours-$r" --threads 2 --quiet --force \
    --set time.duration="$(python3 -c "print($screw_steps * 4.7e-5)")" >/dev/null 2>"$work/ours.err" ||
    { cat "$work/ours.err"; exit 1; }
  our=$(our_rate "$work/screw-ours-$r")
  round_ratios+=("$(python3 -c "print($our / $lr)")")
  printf 'round %d: LIGGGHTS 2 ranks %.3e, screwdem 2 threads %.3e particle-steps/s, ratio %.3f\n' \
    "$r" "$lr" "$our" "${round_ratios[-1]}"
done
ratio[screw-2core]=$(median "${round_ratios[@]}")

echo
echo "load at the end: $(cut -d' ' -f1-3 /proc/loadavg)"
for name in chute-1core chute-2core screw-2core; do
  echo "ratio $name: ${ratio[$name]}"
done
