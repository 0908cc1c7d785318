#!/usr/bin/env python3
"""Convert a LAMMPS granular data file (the chute benchmark's data.chute) into a screwdem scenario.

Usage: bench/chute/convert.py [DATA] [--out FILE] [--steps N] [--limit N] [--stats-every N]

--limit N keeps the N lowest moving spheres (a dense layer on the base) and the whole base,
for quick tests.

DATA defaults to ../shared/bench/data.chute relative to the repository root. The scenario is
written to --out (default: standard output). Units: LAMMPS `units lj` numbers are used 1:1 as
screwdem's SI numbers (length 1 = 1 m, mass 1 = 1 kg, time 1 = 1 s), so every figure below is
the LAMMPS one. Physics (see docs/performance.md, "The chute port"):

- 32,000 spheres of diameter 1, density 1; type 1 moves, type 2 (the rough base) is frozen;
- periodic in x (0..40) and y (0..20); z bounded below by the base, open above;
- gravity of magnitude 1 tilted by 26 degrees as LAMMPS `fix gravity 1.0 chute 26.0`:
  g = (sin 26°, 0, -cos 26°);
- LAMMPS `pair_style gran/hooke/history 200000.0 NULL 50.0 NULL 0.5 0`: linear normal spring
  kn = 2e5 with dashpot gamma_n = 50 (times m*), tangential history spring kt = 2/7 kn,
  dampflag 0 (no tangential dashpot), friction 0.5;
- dt = 1e-4, skin 0.1.

Only the Python 3 standard library is used.
"""

import argparse
import math
import os
import sys

KN = 2.0e5
GAMMA_N = 50.0
KT = 2.0 / 7.0 * KN  # LAMMPS default for kt = NULL
FRICTION = 0.5
DT = 1.0e-4
SKIN = 0.1
CHUTE_ANGLE_DEG = 26.0
GRAVITY = 1.0


def read_data(path):
    """Returns (box, atoms) with atoms {id: dict(type, diameter, density, x, v, w)}."""
    with open(path) as f:
        lines = f.read().splitlines()
    box = {}
    atoms = {}
    section = None
    for raw in lines[1:]:
        line = raw.split("#", 1)[0].strip()
        if not line:
            continue
        words = line.split()
        if len(words) == 4 and words[2].endswith("lo") and words[3].endswith("hi"):
            box[words[2][0]] = (float(words[0]), float(words[1]))
            continue
        if words[0] in ("Atoms", "Velocities"):
            section = words[0]
            continue
        if section is None:
            continue
        if section == "Atoms":
            # atom_style granular/sphere: id type diameter density x y z [ix iy iz]
            aid = int(words[0])
            atoms[aid] = {
                "type": int(words[1]),
                "diameter": float(words[2]),
                "density": float(words[3]),
                "x": [float(w) for w in words[4:7]],
                "v": [0.0, 0.0, 0.0],
                "w": [0.0, 0.0, 0.0],
            }
        elif section == "Velocities":
            # id vx vy vz wx wy wz
            a = atoms[int(words[0])]
            a["v"] = [float(w) for w in words[1:4]]
            a["w"] = [float(w) for w in words[4:7]]
    for axis in "xyz":
        if axis not in box:
            raise SystemExit(f"{path}: no {axis}lo {axis}hi line")
    return box, atoms


def fmt(v):
    return "[" + ", ".join(repr(float(c)) for c in v) + "]"


def scenario(box, atoms, steps, stats_every, source):
    ids = sorted(atoms)
    mobile = [atoms[i] for i in ids if atoms[i]["type"] == 1]
    frozen = [atoms[i] for i in ids if atoms[i]["type"] != 1]
    densities = {a["density"] for a in atoms.values()}
    if len(densities) != 1:
        raise SystemExit("more than one density: the converter handles one material")
    density = densities.pop()
    theta = math.radians(CHUTE_ANGLE_DEG)
    gravity = [GRAVITY * math.sin(theta), 0.0, -GRAVITY * math.cos(theta)]
    (x0, x1), (y0, y1), (z0, z1) = box["x"], box["y"], box["z"]
    zmin = min(a["x"][2] for a in atoms.values()) - 1.0
    out = []
    w = out.append
    w(f"# LAMMPS chute benchmark ported to screwdem by bench/chute/convert.py from {os.path.basename(source)}.")
    w("# LAMMPS lj units are used 1:1 as SI numbers. See docs/performance.md for the mapping.")
    w("version = 1")
    w('name = "chute"')
    w("seed = 1")
    w("")
    w("[time]")
    w(f"dt = {DT!r}")
    w(f"duration = {steps * DT!r}   # {steps} steps")
    w("")
    w("[physics]")
    w(f"gravity = {fmt(gravity)}   # |g| = 1 at {CHUTE_ANGLE_DEG} degrees (fix gravity 1.0 chute 26.0)")
    w(f"skin = {SKIN!r}")
    w("")
    w("[domain]")
    # z: the base sits at z >= 0; the flow surface is free (LAMMPS shrink-wraps it). A generous
    # ceiling catches nothing in a correct run.
    w(f"min = {fmt([x0, y0, zmin])}")
    w(f"max = {fmt([x1, y1, z1 + 1000.0])}")
    w('periodic = ["x", "y"]')
    w("")
    w("[[material]]")
    w('name = "grain"')
    w(f"density = {density!r}")
    w("")
    w("[[contact]]   # gran/hooke/history 200000.0 NULL 50.0 NULL 0.5 0")
    w('materials = ["grain", "grain"]')
    w(f'normal = {{ model = "linear", kn = {KN!r}, damping = {GAMMA_N!r} }}')
    w(f'tangential = {{ model = "history", friction = {FRICTION!r}, kt = {KT!r}, damping = 0.0 }}   # dampflag 0')
    w("")
    w(f"[output]\ninterval = {stats_every * DT!r}   # a stats.csv row every {stats_every} steps")
    for group, is_frozen in ((mobile, False), (frozen, True)):
        if not group:
            continue
        w("")
        w("[[particles]]")
        w('material = "grain"')
        w(f"frozen = {'true' if is_frozen else 'false'}")
        w("explicit = [")
        for a in group:
            entry = f"  {{ position = {fmt(a['x'])}, radius = {a['diameter'] / 2.0!r}"
            if not is_frozen:
                entry += f", velocity = {fmt(a['v'])}, angular_velocity = {fmt(a['w'])}"
            w(entry + " },")
        w("]")
    return "\n".join(out) + "\n"


def main():
    root = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    default = os.path.normpath(os.path.join(root, "..", "shared", "bench", "data.chute"))
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("data", nargs="?", default=default, help=f"LAMMPS data file (default {default})")
    ap.add_argument("--out", help="scenario file to write (default: standard output)")
    ap.add_argument("--steps", type=int, default=1000, help="steps to run (default 1000)")
    ap.add_argument("--stats-every", type=int, default=100, help="steps between stats.csv rows (default 100)")
    ap.add_argument(
        "--limit", type=int, help="keep only the N lowest moving particles (a dense layer on the base) and the whole base"
    )
    args = ap.parse_args()
    box, atoms = read_data(args.data)
    if args.limit is not None:
        mobile = [i for i in sorted(atoms) if atoms[i]["type"] == 1]
        keep = sorted(sorted(mobile, key=lambda i: (atoms[i]["x"][2], i))[: args.limit])
        keep += [i for i in sorted(atoms) if atoms[i]["type"] != 1]
        atoms = {i: atoms[i] for i in keep}
    text = scenario(box, atoms, args.steps, args.stats_every, args.data)
    if args.out:
        os.makedirs(os.path.dirname(os.path.abspath(args.out)), exist_ok=True)
        with open(args.out, "w") as f:
            f.write(text)
    else:
        sys.stdout.write(text)


if __name__ == "__main__":
    main()
