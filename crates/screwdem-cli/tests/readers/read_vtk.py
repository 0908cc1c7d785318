#!/usr/bin/env python3
"""Reads every ParaView file of a screwdem run folder with the real VTK reader and prints JSON.

Usage: read_vtk.py RUN_DIR  (or: read_vtk.py --version, to check that vtk imports)

The `vtk` wheel has no PVD reader (`vtkPVDReader` is ParaView's, and the wheel does not wrap
`vtkXMLCollectionReader`), so each `.pvd` collection is parsed as the XML it is with
xml.etree, strictly, and every file it lists is opened with `vtkXMLPolyDataReader`, as ParaView's
PVD reader does. Every `.vtp` under `vtk/` is read, listed by a collection or not.

Output, on stdout:
  {"vtk_version": "9.x.y",
   "collections": {"particles.pvd": [{"timestep": t, "file": "vtk/particles_00000.vtp"}, ...], ...},
   "files": {"vtk/particles_00000.vtp": {"points": n, "verts": n, "polys": n, "cells": n,
             "coordinates": [[x, y, z], ...],
             "point_data": {name: {"type": "double", "components": c, "values": [...]}},
             "cell_data": {...}, "cell_sizes": [3, 3, ...] (polygons only)}, ...}}
Anything the reader or the XML parser complains about (VTK's error and warning output included)
makes the script exit 1 with the messages on stderr.
"""

import json
import os
import sys
import xml.etree.ElementTree as ET

from vtkmodules.vtkCommonCore import vtkCommand, vtkLogger, vtkOutputWindow, vtkStringOutputWindow, vtkVersion
from vtkmodules.vtkIOXML import vtkXMLPolyDataReader


def array_json(arr):
    comps = arr.GetNumberOfComponents()
    n = arr.GetNumberOfTuples()
    if comps == 1:
        values = [arr.GetValue(i) for i in range(n)]
    else:
        values = [list(arr.GetTuple(i)) for i in range(n)]
    return {
        "type": arr.GetDataTypeAsString(),
        "type_size": arr.GetDataTypeSize(),
        "components": comps,
        "tuples": n,
        "values": values,
    }


def field_json(data):
    out = {}
    for k in range(data.GetNumberOfArrays()):
        arr = data.GetArray(k)
        out[arr.GetName()] = array_json(arr)
    return out


def read_polydata(path, problems):
    reader = vtkXMLPolyDataReader()
    messages = []
    for event in (vtkCommand.ErrorEvent, vtkCommand.WarningEvent):
        reader.AddObserver(event, lambda obj, ev, m=messages: m.append(f"{ev} from {obj.GetClassName()}"))
    if not reader.CanReadFile(path):
        problems.append(f"{path}: vtkXMLPolyDataReader cannot read this file")
        return None
    reader.SetFileName(path)
    reader.Update()
    if reader.GetErrorCode() != 0:
        messages.append(f"error code {reader.GetErrorCode()}")
    problems.extend(f"{path}: {m}" for m in messages)
    poly = reader.GetOutput()
    points = poly.GetPoints()
    n = poly.GetNumberOfPoints()
    polys = poly.GetPolys()
    cell_sizes = []
    if polys.GetNumberOfCells() > 0:
        offsets = polys.GetOffsetsArray()
        cell_sizes = [int(offsets.GetValue(i + 1) - offsets.GetValue(i)) for i in range(polys.GetNumberOfCells())]
    return {
        "points": n,
        "points_type": points.GetData().GetDataTypeAsString() if points is not None else None,
        "verts": poly.GetNumberOfVerts(),
        "polys": poly.GetNumberOfPolys(),
        "lines": poly.GetNumberOfLines(),
        "cells": poly.GetNumberOfCells(),
        "coordinates": [list(points.GetPoint(i)) for i in range(n)] if points is not None else [],
        "point_data": field_json(poly.GetPointData()),
        "cell_data": field_json(poly.GetCellData()),
        "cell_sizes": cell_sizes,
    }


def read_collection(path, problems):
    root = ET.parse(path).getroot()
    if root.tag != "VTKFile" or root.get("type") != "Collection":
        problems.append(f"{path}: not a VTKFile of type Collection")
        return []
    collection = root.find("Collection")
    if collection is None:
        problems.append(f"{path}: no <Collection> element")
        return []
    frames = []
    for ds in collection.findall("DataSet"):
        if ds.get("file") is None or ds.get("timestep") is None:
            problems.append(f"{path}: <DataSet> without file or timestep")
            continue
        frames.append({"timestep": float(ds.get("timestep")), "file": ds.get("file")})
    return frames


def main():
    if sys.argv[1:] == ["--version"]:
        print(vtkVersion.GetVTKVersion())
        return 0
    if len(sys.argv) != 2:
        print(__doc__, file=sys.stderr)
        return 2
    run_dir = sys.argv[1]
    # VTK's own error and warning output (the XML parser's included) goes to this string.
    vtkLogger.SetStderrVerbosity(vtkLogger.VERBOSITY_OFF)  # reported once, below, not twice
    log = vtkStringOutputWindow()
    vtkOutputWindow.SetInstance(log)
    problems = []
    collections = {}
    for name in sorted(os.listdir(run_dir)):
        if name.endswith(".pvd"):
            collections[name] = read_collection(os.path.join(run_dir, name), problems)
    files = set()
    vtk_dir = os.path.join(run_dir, "vtk")
    if os.path.isdir(vtk_dir):
        files.update("vtk/" + f for f in os.listdir(vtk_dir) if f.endswith(".vtp"))
    for frames in collections.values():
        files.update(f["file"] for f in frames)
    out = {"vtk_version": vtkVersion.GetVTKVersion(), "collections": collections, "files": {}}
    for rel in sorted(files):
        path = os.path.join(run_dir, rel)
        if not os.path.isfile(path):
            problems.append(f"{rel}: listed by a collection but missing")
            continue
        out["files"][rel] = read_polydata(path, problems)
    text = log.GetOutput()
    if text.strip():
        problems.append("VTK output window:\n" + text)
    if problems:
        print("\n".join(problems), file=sys.stderr)
        return 1
    json.dump(out, sys.stdout)
    return 0


if __name__ == "__main__":
    sys.exit(main())
