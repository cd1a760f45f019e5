"""Read one Tessera frame (VTU, ASCII) with Python's standard library only
and print its cells as JSON, with each cell's area recomputed from the
points and the connectivity (shoelace formula). An independent reader for
tests/suite/frames.rs: it knows the VTK XML format, not Tessera's code."""
import json
import sys
import xml.etree.ElementTree as ET


def arrays(node):
    return {a.get("Name"): a.text.split() for a in node.iter("DataArray")}


def main(path):
    root = ET.parse(path).getroot()
    assert root.get("type") == "UnstructuredGrid", root.get("type")
    grid = root.find("UnstructuredGrid")
    field = arrays(grid.find("FieldData"))
    piece = grid.find("Piece")
    n_points = int(piece.get("NumberOfPoints"))
    n_cells = int(piece.get("NumberOfCells"))
    pts = [float(v) for v in piece.find("Points").find("DataArray").text.split()]
    assert len(pts) == 3 * n_points
    cells = arrays(piece.find("Cells"))
    conn = [int(v) for v in cells["connectivity"]]
    offsets = [int(v) for v in cells["offsets"]]
    assert len(offsets) == n_cells
    assert all(int(t) == 7 for t in cells["types"])  # VTK_POLYGON
    data = arrays(piece.find("CellData"))
    out = []
    start = 0
    for k, end in enumerate(offsets):
        poly = [(pts[3 * p], pts[3 * p + 1]) for p in conn[start:end]]
        start = end
        twice = sum(x0 * y1 - x1 * y0 for (x0, y0), (x1, y1) in zip(poly, poly[1:] + poly[:1]))
        cell = {"shoelace_area": twice / 2.0, "vertices": len(poly)}
        for name, values in data.items():
            v = values[k]
            cell[name] = int(v) if name in ("id", "type", "parent", "fate", "phantom") else float(v)
        out.append(cell)
    json.dump({"time": float(field["TimeValue"][0]), "acceptance": int(field["acceptance"][0]), "cells": out}, sys.stdout)


if __name__ == "__main__":
    main(sys.argv[1])
