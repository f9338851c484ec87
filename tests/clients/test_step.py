"""The leg assembled at its postures (<name>_<posture>.step) read by OpenCascade
(cadquery-ocp): every plate one valid solid, its volume the DXF contour's area less its
holes times the thickness (exact: the STEP's arcs and the DXF's bulges are both true
arcs), its holes where the part's DXF puts them, the joint pins' axes where the URDF's
forward kinematics (yourdfpy) puts the joints at that posture (the linkage's angles
there), and no two solids with any volume in common."""

import itertools
import math

import ezdxf
import pytest

from conftest import in_toe_frame, postures, record

LEG_JOINTS = ["hip", "knee", "ankle", "tmt"]


def read_solids(path):
    from OCP.IFSelect import IFSelect_RetDone
    from OCP.STEPControl import STEPControl_Reader
    from OCP.TopAbs import TopAbs_SOLID
    from OCP.TopExp import TopExp_Explorer
    from OCP.TopoDS import TopoDS

    r = STEPControl_Reader()
    assert r.ReadFile(str(path)) == IFSelect_RetDone, path
    r.TransferRoots()
    shape = r.OneShape()
    out = []
    e = TopExp_Explorer(shape, TopAbs_SOLID)
    while e.More():
        out.append(TopoDS.Solid(e.Current()))
        e.Next()
    return out


def volume(shape):
    from OCP.BRepGProp import BRepGProp
    from OCP.GProp import GProp_GProps

    g = GProp_GProps()
    BRepGProp.VolumeProperties_s(shape, g)
    return g.Mass()


def hole_axes(solid, radius_mm):
    """The (x, z) of the axes of the solid's cylindrical faces of the given radius, mm."""
    from OCP.BRepAdaptor import BRepAdaptor_Surface
    from OCP.GeomAbs import GeomAbs_Cylinder
    from OCP.TopAbs import TopAbs_FACE
    from OCP.TopExp import TopExp_Explorer
    from OCP.TopoDS import TopoDS

    axes = []
    e = TopExp_Explorer(solid, TopAbs_FACE)
    while e.More():
        s = BRepAdaptor_Surface(TopoDS.Face(e.Current()))
        if s.GetType() == GeomAbs_Cylinder:
            c = s.Cylinder()
            d = c.Axis().Direction()
            assert abs(abs(d.Y()) - 1.0) < 1e-12, "every hole runs across the plane"
            if abs(c.Radius() - radius_mm) < 1e-9:
                p = c.Location()
                if not any(math.dist(a, (p.X(), p.Z())) < 1e-9 for a in axes):
                    axes.append((p.X(), p.Z()))
        e.Next()
    return axes


def dxf_part(path):
    """The exact area less holes (mm²) and the hole centres of a part's DXF."""
    doc = ezdxf.readfile(path)
    area, holes = None, []
    for e in doc.modelspace():
        if e.dxf.layer != "CUT":
            continue
        if e.dxftype() == "CIRCLE":
            holes.append((e.dxf.center.x, e.dxf.center.y, e.dxf.radius))
        elif e.dxftype() == "LWPOLYLINE":
            pts = list(e.get_points("xyb"))
            a = 0.0
            for (x0, y0, b), (x1, y1, _) in zip(pts, pts[1:] + pts[:1]):
                a += (x0 * y1 - x1 * y0) / 2.0
                if b:
                    theta = 4.0 * math.atan(b)
                    chord = math.dist((x0, y0), (x1, y1))
                    r = chord / (2.0 * math.sin(abs(theta) / 2.0))
                    a += math.copysign(r * r / 2.0 * (abs(theta) - math.sin(abs(theta))), b)
            area = abs(a)
    return area - sum(math.pi * r * r for _, _, r in holes), [(x, y) for x, y, _ in holes]


def pairwise(points):
    return sorted(math.dist(p, q) for p, q in itertools.combinations(points, 2))


def test_the_step_assembly_is_the_leg_at_each_posture(outputs):
    import yourdfpy
    from OCP.BRepAlgoAPI import BRepAlgoAPI_Common
    from OCP.BRepCheck import BRepCheck_Analyzer

    name, out, design, report = outputs
    fab = design.get("fabrication", {})
    t = fab.get("thickness", 3.0)
    hole_r = (fab.get("pin_diameter", 3.0) + fab.get("pin_fit", 0.1)) / 2.0
    plates = [p["name"] for p in report["stack"]["plates"]]
    parts = {p: dxf_part(out / f"part_{p}.dxf") for p in plates}
    robot = yourdfpy.URDF.load(str(out / f"{name}.urdf"), load_meshes=False, build_scene_graph=True)
    worst_volume, worst_pin, commons = 0.0, 0.0, 0
    for posture, angles in postures(design).items():
        solids = read_solids(out / f"{name}_{posture}.step")
        assert len(solids) == len(plates), posture
        for plate, solid in zip(plates, solids):
            assert BRepCheck_Analyzer(solid).IsValid(), f"{posture} {plate}"
            area, holes = parts[plate]
            v = volume(solid)
            worst_volume = max(worst_volume, abs(v - area * t) / (area * t))
            assert v == pytest.approx(area * t, rel=1e-6), f"{posture} {plate}: {v} against {area * t}"
            # The holes, as the cut sheet places them on the part (their distances).
            axes = hole_axes(solid, hole_r)
            assert len(axes) == len(holes), f"{posture} {plate}"
            for a, b in zip(pairwise(axes), pairwise(holes)):
                assert abs(a - b) < 1e-6, f"{posture} {plate}: {a} against {b}"
        # The joints' pins where the URDF's forward kinematics puts the joints: at the
        # linkage's own angles (the design's, at the crouch and the extended posture; at
        # the stand, the design's plus the linkage's error there, report.json's joints).
        cfg = {j: math.radians(angles[j]) for j in LEG_JOINTS}
        if posture == "stand":
            for j in report["joints"]:
                cfg[j["name"]] += math.radians(j["stand_error_deg"])
        robot.update_cfg(cfg)
        T = {link: robot.get_transform(link) for link in ["toe", "foot", "shin", "thigh"]}
        R_toe, p_toe = T["toe"][:3, :3], T["toe"][:3, 3]
        all_axes = [(p, a) for p, s in zip(plates, solids) for a in hole_axes(s, hole_r)]
        for link in ["toe", "foot", "shin", "thigh"]:
            x, z = in_toe_frame(R_toe, p_toe, T[link][:3, 3])
            joint = (x * 1e3, z * 1e3)
            through = {p for p, a in all_axes if math.dist(a, joint) < 1e-6}
            near = min(math.dist(a, joint) for _, a in all_axes)
            worst_pin = max(worst_pin, near)
            assert len(through) >= 2, f"{posture}: the {link} joint's pin passes through {through} ({near} mm)"
        # No two solids share any volume.
        for (pa, a), (pb, b) in itertools.combinations(zip(plates, solids), 2):
            common = volume(BRepAlgoAPI_Common(a, b).Shape())
            commons += 1
            assert common < 1e-9, f"{posture}: {pa} and {pb} share {common} mm³"
    record(f"{name}.step_worst_volume_rel", worst_volume)
    record(f"{name}.step_worst_pin_mm", worst_pin)
    record(f"{name}.step_pairs_without_common_volume", commons)
