#!/usr/bin/env python3
"""Inputs for the LIGGGHTS periodic-screw deck from a screwdem run (Python 3 standard library).

  to_liggghts.py data VTP OUT [--zmax L]  particle frame (particles_NNNNN.vtp, raw appended,
                                          UInt64 headers) -> LIGGGHTS data file (granular:
                                          id type diameter density x y z), atom type 1
  to_liggghts.py stl STL OUT --zmax L     binary STL from `screwdem geometry --stl` -> ASCII STL
                                          clipped to 0 <= z <= L (the periodic box), so that the
                                          two ends of the periodic screw meet without overlap
"""

import re
import struct
import sys


def read_vtp(path):
    raw = open(path, "rb").read()
    head, _, tail = raw.partition(b'<AppendedData encoding="raw">')
    base = tail.index(b"_") + 1
    arrays = {}
    for m in re.finditer(rb'<DataArray type="(\w+)"(?: Name="(\w+)")? NumberOfComponents="(\d+)" format="appended" offset="(\d+)"', head):
        kind, name, comps, off = m.group(1).decode(), (m.group(2) or b"points").decode(), int(m.group(3)), int(m.group(4))
        start = base + off
        nbytes = struct.unpack("<Q", tail[start:start + 8])[0]
        fmt = {"Float64": "d", "Int64": "q"}[kind]
        values = struct.unpack(f"<{nbytes // 8}{fmt}", tail[start + 8:start + 8 + nbytes])
        arrays[name] = [values[i:i + comps] for i in range(0, len(values), comps)] if comps > 1 else list(values)
    return arrays


def write_data(vtp, out, density, extent, zmax):
    a = read_vtp(vtp)
    pts, radii = a["points"], a["radius"]
    with open(out, "w") as f:
        f.write("screwdem periodic screw: initial pellets\n\n")
        f.write(f"{len(pts)} atoms\n3 atom types\n\n")
        f.write(f"{-extent} {extent} xlo xhi\n{-extent} {extent} ylo yhi\n0.0 {zmax} zlo zhi\n\nAtoms\n\n")
        for k, (p, r) in enumerate(zip(pts, radii)):
            z = p[2] % zmax
            f.write(f"{k + 1} 1 {2 * r!r} {density!r} {p[0]!r} {p[1]!r} {z!r}\n")


def clip(poly, keep):
    """Sutherland-Hodgman: the part of polygon `poly` where keep(p) >= 0."""
    out = []
    for i, p in enumerate(poly):
        q = poly[(i + 1) % len(poly)]
        a, b = keep(p), keep(q)
        if a >= 0:
            out.append(p)
        if (a >= 0) != (b >= 0):
            t = a / (a - b)
            out.append(tuple(p[k] + t * (q[k] - p[k]) for k in range(3)))
    return out


def write_stl(stl, out, zmax):
    d = open(stl, "rb").read()
    n = struct.unpack("<I", d[80:84])[0]
    kept = 0
    with open(out, "w") as f:
        f.write("solid screw\n")
        for i in range(n):
            rec = struct.unpack("<12f", d[84 + 50 * i:84 + 50 * i + 48])
            tri = [tuple(rec[3 + 3 * k:6 + 3 * k]) for k in range(3)]
            poly = clip(clip(tri, lambda p: p[2]), lambda p: zmax - p[2])
            for k in range(1, len(poly) - 1):
                a, b, c = poly[0], poly[k], poly[k + 1]
                u = [b[j] - a[j] for j in range(3)]
                v = [c[j] - a[j] for j in range(3)]
                nrm = [u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]]
                length = sum(x * x for x in nrm) ** 0.5
                if length < 1e-14:
                    continue
                kept += 1
                f.write(" facet normal {} {} {}\n  outer loop\n".format(*(x / length for x in nrm)))
                for p in (a, b, c):
                    f.write("   vertex {!r} {!r} {!r}\n".format(*p))
                f.write("  endloop\n endfacet\n")
        f.write("endsolid screw\n")
    return kept


def main():
    args = sys.argv[1:]
    zmax = None
    if "--zmax" in args:
        k = args.index("--zmax")
        zmax = float(args[k + 1])
        del args[k:k + 2]
    if len(args) == 3 and args[0] == "data":
        write_data(args[1], args[2], 945.0, 0.0264, zmax)
    elif len(args) == 3 and args[0] == "stl" and zmax:
        print(write_stl(args[1], args[2], zmax))
    else:
        sys.exit(__doc__)


if __name__ == "__main__":
    main()
