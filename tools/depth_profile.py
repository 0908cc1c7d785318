#!/usr/bin/env python3
"""Lab-frame velocity of the pellets in a screw channel by depth, from a run's VTK frames.

Usage: tools/depth_profile.py RUN_DIR [--frames 5,6,7] [--section 1.0 3.5] [--bins 5]
       [--barrel-diameter 0.0508] [--depth 0.01016] [--opening-end 0.0508]

Reads RUN_DIR/vtk/particles_NNNNN.vtp (screwdem's VTK XML, appended raw data, UInt64 headers)
and bins the pellets inside the bore, between the root and the barrel, in the axial section
s = (z - opening_end)/D, by depth y* = (r - R_s)/(R_b - R_s). Per bin it prints the mean
circumferential velocity v_theta (m/s, about +z), the mean axial velocity v_z, their angle
atan(v_z/|v_theta|) (the angle at which the pellets move, plug-flow theory's conveying angle
when taken at the barrel), and the bed's angular speed |v_theta|/r at the bin's mean radius.
A rigid plug has one angular speed at every depth. The defaults are the paper's machine
(preset moysey2005-open). Python 3 standard library only.
"""
import argparse
import array
import math
import re
import struct
from pathlib import Path


def read_vtp(path):
    """The appended arrays of a VTP file, by name ('points' for the coordinates)."""
    data = path.read_bytes()
    head_end = data.index(b'<AppendedData encoding="raw">')
    head = data[:head_end].decode()
    start = data.index(b"_", head_end) + 1
    arrays = {}
    pattern = r'<DataArray type="(\w+)"(?: Name="(\w+)")? NumberOfComponents="(\d+)" format="appended" offset="(\d+)"'
    for m in re.finditer(pattern, head):
        kind, name, offset = m.group(1), m.group(2) or "points", int(m.group(4))
        at = start + offset
        length = struct.unpack_from("<Q", data, at)[0]
        values = array.array({"Float64": "d", "Int64": "q"}[kind])
        values.frombytes(data[at + 8 : at + 8 + length])
        arrays[name] = values
    return arrays


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("run", type=Path)
    ap.add_argument("--frames", default="5,6,7,8,9,10", help="frame numbers, comma-separated")
    ap.add_argument("--section", nargs=2, type=float, default=[1.0, 3.5], metavar=("S0", "S1"))
    ap.add_argument("--bins", type=int, default=5)
    ap.add_argument("--barrel-diameter", type=float, default=0.0508)
    ap.add_argument("--depth", type=float, default=0.01016)
    ap.add_argument("--opening-end", type=float, default=0.0508, help="z of the feed opening's downstream edge (m)")
    a = ap.parse_args()
    rb = 0.5 * a.barrel_diameter
    rs = rb - a.depth
    bins = [[0.0, 0.0, 0.0, 0] for _ in range(a.bins)]  # sum v_theta, sum v_z, sum r, count
    for frame in a.frames.split(","):
        arrays = read_vtp(a.run / "vtk" / f"particles_{int(frame):05d}.vtp")
        points, velocities = arrays["points"], arrays["velocity"]
        for k in range(len(points) // 3):
            x, y, z = points[3 * k : 3 * k + 3]
            s = (z - a.opening_end) / a.barrel_diameter
            r = math.hypot(x, y)
            if not (a.section[0] <= s <= a.section[1]) or not (rs <= r < rb):
                continue
            vx, vy, vz = velocities[3 * k : 3 * k + 3]
            b = min(int((r - rs) / (rb - rs) * a.bins), a.bins - 1)
            acc = bins[b]
            acc[0] += (x * vy - y * vx) / r
            acc[1] += vz
            acc[2] += r
            acc[3] += 1
    print(f"{'y*':>9} {'pellets':>8} {'v_theta':>9} {'v_z':>8} {'angle':>7} {'omega':>8}")
    for b, (vt, vz, r, n) in enumerate(bins):
        if n == 0:
            continue
        vt, vz, r = vt / n, vz / n, r / n
        angle = math.degrees(math.atan2(vz, abs(vt)))
        print(f"{b / a.bins:.1f}-{(b + 1) / a.bins:.1f} {n:8d} {vt:+9.4f} {vz:+8.4f} {angle:6.1f}° {abs(vt) / r:6.2f}/s")


if __name__ == "__main__":
    main()
