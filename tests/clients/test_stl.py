"""The plates as solids (part_<plate>.stl) read by trimesh, checked against the cut
files read by ezdxf and shapely: every STL is one watertight solid with outward normals,
as thick as the design's plate, and its volume is the DXF contour's area less its holes,
times the thickness (to the chords' sagitta: the STL's arcs are 2-degree chords, the
DXF's true arcs)."""

import math

import ezdxf
import pytest
import shapely
import trimesh
from ezdxf import path as ezpath

from conftest import record


def dxf_plate_area(dxf_file):
    """The CUT contour's area less its holes, mm², from the DXF's true arcs."""
    doc = ezdxf.readfile(dxf_file)
    outer, holes = None, []
    for e in doc.modelspace():
        if e.dxf.layer != "CUT":
            continue
        if e.dxftype() == "CIRCLE":
            holes.append(math.pi * e.dxf.radius**2)
        elif e.dxftype() == "LWPOLYLINE":
            pts = [(v.x, v.y) for v in ezpath.make_path(e).flattening(0.0005)]
            poly = shapely.Polygon(pts)
            assert outer is None, "one outer contour"
            outer = poly.area
    assert outer is not None
    return outer - sum(holes)


def test_every_plate_stl_is_a_watertight_solid_of_its_dxf_contour(outputs):
    name, out, design, report = outputs
    fab = design.get("fabrication", {})
    t = fab.get("thickness", 3.0)
    kerf = fab.get("kerf", 0.0)
    assert kerf == 0.0, "the DXF is cut with the kerf, the STL is as designed: compared only without one"
    plates = [p["name"] for p in report["stack"]["plates"]]
    assert plates
    for plate in plates:
        mesh = trimesh.load(out / f"part_{plate}.stl", force="mesh")
        assert mesh.is_watertight, plate
        assert mesh.is_winding_consistent, plate
        assert mesh.volume > 0, f"{plate}: normals point inward"
        assert mesh.body_count == 1, plate
        lo, hi = mesh.bounds
        assert abs((hi[2] - lo[2]) - t) < 1e-6, plate
        area = dxf_plate_area(out / f"part_{plate}.dxf")
        assert mesh.volume == pytest.approx(area * t, rel=2e-3), plate
    record(f"{name}.stl_watertight_plates", len(plates))
