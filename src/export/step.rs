//! `<name>_<posture>.step`: the leg assembled at the crouch, the stand and the extended
//! posture, every plate a solid, in STEP AP214 (ISO 10303-214) in millimetres.
//!
//! Each plate is an exact boundary representation (`MANIFOLD_SOLID_BREP` of
//! `ADVANCED_FACE`s): its contour as designed (no kerf) extruded across the plane by the
//! plate's thickness at its layer's depth, planes for the faces and the straight sides,
//! cylinders for the arcs and for the holes (pin + `pin_fit`, each as two half
//! cylinders). Arcs stay arcs, so a solid's volume is its contour's area times the
//! thickness exactly. The solids are placed as the leg frame puts them at the posture
//! (x forward, z up, y across the plane, the toe's underside at z = −link_width/2), so
//! the holes' axes are where the robot descriptions put the joints.
//!
//! Written by hand: the faces are only planes and cylinders, a few hundred lines of
//! entities, and a B-rep kernel would add much for this. OpenCascade reads the files
//! back in the client tests (`tests/clients/test_step.py`).
//!
//! Entry point: [`assembly_step`].

use super::cut::{CutPart, bulge_arc};
use super::decimal::NineDecimals as Num;
use crate::frames::frame;
use crate::kinematics::WorldPose;
use crate::pipeline::Analysis;
use cavalier_contours::polyline::PlineSource;
use nalgebra::{Vector2, Vector3};
use std::fmt::Write as _;

/// A STEP file being written: its text so far, and how many entities it has (numbered
/// from 1, each written as it is added).
struct Step {
    out: String,
    count: usize,
}

/// One edge of a ring in the leg's sagittal plane (x, z), mm: to the next vertex, along a
/// line or an arc about `centre` (counter-clockwise in (x, z) when `ccw`).
#[derive(Clone, Copy)]
struct Seg {
    from: Vector2<f64>,
    arc: Option<(Vector2<f64>, f64, bool)>,
}

impl Step {
    fn add(&mut self, e: std::fmt::Arguments) -> usize {
        self.count += 1;
        let _ = writeln!(self.out, "#{}={e};", self.count);
        self.count
    }

    fn point(&mut self, p: Vector3<f64>) -> usize {
        self.add(format_args!("CARTESIAN_POINT('',({},{},{}))", Num(p.x), Num(p.y), Num(p.z)))
    }

    fn dir(&mut self, d: Vector3<f64>) -> usize {
        let d = d.normalize();
        self.add(format_args!("DIRECTION('',({},{},{}))", Num(d.x), Num(d.y), Num(d.z)))
    }

    fn axis(&mut self, at: Vector3<f64>, z: Vector3<f64>, x: Vector3<f64>) -> usize {
        let (p, a, r) = (self.point(at), self.dir(z), self.dir(x));
        self.add(format_args!("AXIS2_PLACEMENT_3D('',#{p},#{a},#{r})"))
    }

    fn vertex(&mut self, p: Vector3<f64>) -> usize {
        let q = self.point(p);
        self.add(format_args!("VERTEX_POINT('',#{q})"))
    }

    fn line_edge(&mut self, a: (usize, Vector3<f64>), b: (usize, Vector3<f64>)) -> usize {
        let d = b.1 - a.1;
        let (p, u) = (self.point(a.1), self.dir(d));
        let v = self.add(format_args!("VECTOR('',#{u},{})", Num(d.norm())));
        let l = self.add(format_args!("LINE('',#{p},#{v})"));
        self.add(format_args!("EDGE_CURVE('',#{},#{},#{l},.T.)", a.0, b.0))
    }

    fn arc_edge(&mut self, a: usize, b: usize, centre: Vector3<f64>, radius: f64, ccw: bool) -> usize {
        // A circle runs counter-clockwise about its axis: about −y, that is from x toward
        // z, counter-clockwise in the (x, z) plane.
        let ax = self.axis(centre, Vector3::new(0.0, if ccw { -1.0 } else { 1.0 }, 0.0), Vector3::x());
        let c = self.add(format_args!("CIRCLE('',#{ax},{})", Num(radius)));
        self.add(format_args!("EDGE_CURVE('',#{a},#{b},#{c},.T.)"))
    }

    fn face(&mut self, loops: &[Vec<(usize, bool)>], surface: usize, same_sense: bool) -> usize {
        let mut bounds = Vec::new();
        for (k, l) in loops.iter().enumerate() {
            let oriented: Vec<String> = l
                .iter()
                .map(|&(e, fwd)| {
                    let o = self
                        .add(format_args!("ORIENTED_EDGE('',*,*,#{e},{})", if fwd { ".T." } else { ".F." }));
                    format!("#{o}")
                })
                .collect();
            let el = self.add(format_args!("EDGE_LOOP('',({}))", oriented.join(",")));
            let kind = if k == 0 { "FACE_OUTER_BOUND" } else { "FACE_BOUND" };
            bounds.push(format!("#{}", self.add(format_args!("{kind}('',#{el},.T.)"))));
        }
        let s = if same_sense { ".T." } else { ".F." };
        self.add(format_args!("ADVANCED_FACE('',({}),#{surface},{s})", bounds.join(",")))
    }

    /// A prism: `rings` (the outer ring first, each with the material on its left in
    /// the (x, z) plane) extruded across y from `y0` to `y1`. Returns its solid.
    fn prism(&mut self, name: &str, rings: &[Vec<Seg>], y0: f64, y1: f64) -> usize {
        let at = |p: Vector2<f64>, y: f64| Vector3::new(p.x, y, p.y);
        let mut faces = Vec::new();
        let mut bottom_loops = Vec::new();
        let mut top_loops = Vec::new();
        for ring in rings {
            let n = ring.len();
            let vb: Vec<usize> = ring.iter().map(|s| self.vertex(at(s.from, y0))).collect();
            let vt: Vec<usize> = ring.iter().map(|s| self.vertex(at(s.from, y1))).collect();
            let vertical: Vec<usize> = (0..n)
                .map(|i| self.line_edge((vb[i], at(ring[i].from, y0)), (vt[i], at(ring[i].from, y1))))
                .collect();
            let mut bottom = Vec::new();
            let mut top = Vec::new();
            for i in 0..n {
                let (s, j) = (ring[i], (i + 1) % n);
                let to = ring[j].from;
                let (eb, et) = match s.arc {
                    None => (
                        self.line_edge((vb[i], at(s.from, y0)), (vb[j], at(to, y0))),
                        self.line_edge((vt[i], at(s.from, y1)), (vt[j], at(to, y1))),
                    ),
                    Some((c, r, ccw)) => (
                        self.arc_edge(vb[i], vb[j], at(c, y0), r, ccw),
                        self.arc_edge(vt[i], vt[j], at(c, y1), r, ccw),
                    ),
                };
                bottom.push(eb);
                top.push(et);
                // The side: its outward normal to the right of the edge in (x, z).
                let side_loop = vec![(vertical[i], true), (et, true), (vertical[j], false), (eb, false)];
                let (surface, same) = match s.arc {
                    None => {
                        let d = to - s.from;
                        let out = Vector3::new(d.y, 0.0, -d.x);
                        (self.plane(at(s.from, y0), out, Vector3::new(d.x, 0.0, d.y)), true)
                    }
                    Some((c, r, ccw)) => {
                        let ax = self.axis(at(c, y0), Vector3::y(), Vector3::x());
                        let cyl = self.add(format_args!("CYLINDRICAL_SURFACE('',#{ax},{})", Num(r)));
                        // Material inside the circle (a counter-clockwise arc): the outward
                        // normal is the cylinder's own.
                        (cyl, ccw)
                    }
                };
                faces.push(self.face(&[side_loop], surface, same));
            }
            bottom_loops.push(bottom.iter().map(|&e| (e, true)).collect::<Vec<_>>());
            top_loops.push(top.iter().rev().map(|&e| (e, false)).collect::<Vec<_>>());
        }
        let pb = self.plane(Vector3::new(0.0, y0, 0.0), -Vector3::y(), Vector3::x());
        faces.push(self.face(&bottom_loops, pb, true));
        let pt = self.plane(Vector3::new(0.0, y1, 0.0), Vector3::y(), Vector3::x());
        faces.push(self.face(&top_loops, pt, true));
        let list: Vec<String> = faces.iter().map(|f| format!("#{f}")).collect();
        let shell = self.add(format_args!("CLOSED_SHELL('',({}))", list.join(",")));
        self.add(format_args!("MANIFOLD_SOLID_BREP('{name}',#{shell})"))
    }

    fn plane(&mut self, at: Vector3<f64>, normal: Vector3<f64>, x: Vector3<f64>) -> usize {
        let ax = self.axis(at, normal, x);
        self.add(format_args!("PLANE('',#{ax})"))
    }
}

/// The rings of a cut part placed at a pose: the outer contour (counter-clockwise in
/// (x, z)), then each hole as two half circles clockwise, mm in the leg frame.
fn rings(p: &CutPart, place: &dyn Fn(Vector2<f64>) -> Vector2<f64>, hole_mm: f64) -> Vec<Vec<Seg>> {
    let o = &p.nominal;
    let n = o.vertex_count();
    let mut outer = Vec::with_capacity(n);
    for i in 0..n {
        let (v, w) = (o.at(i), o.at((i + 1) % n));
        let (a, b) = (Vector2::new(v.x, v.y), Vector2::new(w.x, w.y));
        let arc = (v.bulge.abs() > 1e-12).then(|| {
            let (c, r, sweep) = bulge_arc(a, b, v.bulge);
            (place(c), r, sweep > 0.0)
        });
        outer.push(Seg { from: place(a), arc });
    }
    let mut out = vec![outer];
    for h in &p.holes {
        let c = place(h.centre_mm);
        let r = hole_mm / 2.0;
        // Clockwise, the material outside: the top, then the bottom point.
        let (top, bottom) = (c + Vector2::new(0.0, r), c - Vector2::new(0.0, r));
        out.push(vec![
            Seg { from: top, arc: Some((c, r, false)) },
            Seg { from: bottom, arc: Some((c, r, false)) },
        ]);
    }
    out
}

/// `<name>_<posture>.step`: every plate of `cut` (the analysis's cut parts, one a plate
/// in stack order) as a solid where the leg puts it at pose `w`.
pub fn assembly_step(an: &Analysis, cut: &[CutPart], w: &WorldPose, posture: &str) -> String {
    let fab = &an.design.fabrication;
    let t_mm = fab.thickness_m * 1e3;
    let hole_mm = (fab.pin_diameter_m + fab.pin_fit_m) * 1e3;
    let name = format!("{} at the {posture}", an.design.name);
    let mut s = Step { out: String::with_capacity(1 << 18), count: 0 };
    s.out.push_str("ISO-10303-21;\nHEADER;\n");
    let _ = writeln!(s.out, "FILE_DESCRIPTION(('{name}: every plate a solid, mm'),'2;1');");
    let _ = writeln!(
        s.out,
        "FILE_NAME('{}_{posture}.step','',(''),(''),'synth {}','synth','');",
        an.design.name,
        env!("CARGO_PKG_VERSION")
    );
    s.out.push_str("FILE_SCHEMA(('AUTOMOTIVE_DESIGN { 1 0 10303 214 1 1 1 1 }'));\nENDSEC;\nDATA;\n");
    let mut solids = Vec::new();
    for (p, plate) in cut.iter().zip(&an.stack.plates) {
        let fr = frame(plate.rigid, w);
        let place = |q: Vector2<f64>| fr.world(q * 1e-3).coords * 1e3;
        let y = fab.layer_y_m(plate.layer) * 1e3;
        solids.push(s.prism(&plate.name, &rings(p, &place, hole_mm), y - t_mm / 2.0, y + t_mm / 2.0));
    }
    // The units (mm, radians, steradians), the context and the product around the solids.
    let mm = s.add(format_args!("(LENGTH_UNIT()NAMED_UNIT(*)SI_UNIT(.MILLI.,.METRE.))"));
    let rad = s.add(format_args!("(NAMED_UNIT(*)PLANE_ANGLE_UNIT()SI_UNIT($,.RADIAN.))"));
    let sr = s.add(format_args!("(NAMED_UNIT(*)SI_UNIT($,.STERADIAN.)SOLID_ANGLE_UNIT())"));
    let unc = s.add(format_args!(
        "UNCERTAINTY_MEASURE_WITH_UNIT(LENGTH_MEASURE(1.E-06),#{mm},'distance_accuracy_value','')"
    ));
    let ctx = s.add(format_args!(
        "(GEOMETRIC_REPRESENTATION_CONTEXT(3)GLOBAL_UNCERTAINTY_ASSIGNED_CONTEXT((#{unc}))GLOBAL_UNIT_ASSIGNED_CONTEXT((#{mm},#{rad},#{sr}))REPRESENTATION_CONTEXT('',''))"
    ));
    let origin = s.axis(Vector3::zeros(), Vector3::z(), Vector3::x());
    let items: Vec<String> = solids.iter().map(|k| format!("#{k}")).chain([format!("#{origin}")]).collect();
    let rep =
        s.add(format_args!("ADVANCED_BREP_SHAPE_REPRESENTATION('{}',({}),#{ctx})", posture, items.join(",")));
    let app = s.add(format_args!("APPLICATION_CONTEXT('automotive design')"));
    s.add(format_args!(
        "APPLICATION_PROTOCOL_DEFINITION('international standard','automotive_design',2000,#{app})"
    ));
    let pctx = s.add(format_args!("PRODUCT_CONTEXT('',#{app},'mechanical')"));
    let prod = s.add(format_args!("PRODUCT('{0}','{0}','',(#{pctx}))", name));
    let pdf = s.add(format_args!("PRODUCT_DEFINITION_FORMATION('','',#{prod})"));
    let pdctx = s.add(format_args!("PRODUCT_DEFINITION_CONTEXT('part definition',#{app},'design')"));
    let pd = s.add(format_args!("PRODUCT_DEFINITION('design','',#{pdf},#{pdctx})"));
    let pds = s.add(format_args!("PRODUCT_DEFINITION_SHAPE('','',#{pd})"));
    s.add(format_args!("SHAPE_DEFINITION_REPRESENTATION(#{pds},#{rep})"));
    s.out.push_str("ENDSEC;\nEND-ISO-10303-21;\n");
    s.out
}
