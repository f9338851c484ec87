//! `part_<plate>.stl`: each plate as a closed solid for printing or CAD, binary STL in
//! millimetres in the plate's own frame (the cut sheet's, z across the plate from 0 to
//! the thickness).
//!
//! The plate's contour as designed (no kerf), its arcs in chords of at most
//! [`CHORD_RAD`], and its holes at pin + `pin_fit` as polygons of [`HOLE_SIDES`] sides,
//! are capped top and bottom by an ear-clipping triangulation (earcutr, which adds no
//! vertex of its own) and joined by a wall of two triangles per edge. Every edge is then
//! shared by exactly two triangles: the mesh is watertight, its normals outward.
//!
//! Entry point: [`plate_stl`].

use super::cut::{CutPart, polygon};
use nalgebra::Vector2;

/// Longest arc of the contour one chord stands for, rad.
pub const CHORD_RAD: f64 = 2.0 * std::f64::consts::PI / 180.0;
/// Sides of a hole's polygon.
pub const HOLE_SIDES: usize = 64;

/// Why a plate has no STL.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("the contour of {0} cannot be triangulated")]
pub struct StlError(pub String);

/// Signed area of a ring (counter-clockwise positive), mm².
fn area(ring: &[Vector2<f64>]) -> f64 {
    (0..ring.len()).map(|i| ring[i].perp(&ring[(i + 1) % ring.len()])).sum::<f64>() / 2.0
}

/// The triangles of one plate: the caps and the walls, each (a, b, c) counter-clockwise
/// seen from outside, mm.
pub fn plate_triangles(p: &CutPart, thickness_mm: f64, hole_mm: f64) -> Result<Vec<[[f64; 3]; 3]>, StlError> {
    let mut outer = polygon(&p.nominal, CHORD_RAD);
    if area(&outer) < 0.0 {
        outer.reverse();
    }
    let holes: Vec<Vec<Vector2<f64>>> = p
        .holes
        .iter()
        .map(|h| {
            // Clockwise: the material is on the left of every ring, walking it.
            (0..HOLE_SIDES)
                .map(|k| {
                    let t = -std::f64::consts::TAU * k as f64 / HOLE_SIDES as f64;
                    h.centre_mm + Vector2::new(t.cos(), t.sin()) * (hole_mm / 2.0)
                })
                .collect()
        })
        .collect();
    let mut rings = vec![outer];
    rings.extend(holes);
    let points: Vec<Vector2<f64>> = rings.iter().flatten().copied().collect();
    let mut flat = Vec::with_capacity(points.len() * 2);
    for q in &points {
        flat.extend([q.x, q.y]);
    }
    let mut starts = Vec::new();
    let mut at = rings[0].len();
    for r in &rings[1..] {
        starts.push(at);
        at += r.len();
    }
    let tri = earcutr::earcut(&flat, &starts, 2).map_err(|_| StlError(p.name.clone()))?;
    if tri.is_empty() {
        return Err(StlError(p.name.clone()));
    }
    let up = |q: Vector2<f64>, z: f64| [q.x, q.y, z];
    let mut out = Vec::with_capacity(tri.len() / 3 * 2 + points.len() * 2);
    for t in tri.chunks(3) {
        let (a, b, c) = (points[t[0]], points[t[1]], points[t[2]]);
        let ccw = (b - a).perp(&(c - a)) > 0.0;
        let (b, c) = if ccw { (b, c) } else { (c, b) };
        out.push([up(a, thickness_mm), up(b, thickness_mm), up(c, thickness_mm)]);
        out.push([up(a, 0.0), up(c, 0.0), up(b, 0.0)]);
    }
    for r in &rings {
        for i in 0..r.len() {
            let (a, b) = (r[i], r[(i + 1) % r.len()]);
            out.push([up(a, 0.0), up(b, 0.0), up(b, thickness_mm)]);
            out.push([up(a, 0.0), up(b, thickness_mm), up(a, thickness_mm)]);
        }
    }
    Ok(out)
}

/// The binary STL of a plate.
pub fn plate_stl(p: &CutPart, thickness_mm: f64, hole_mm: f64) -> Result<Vec<u8>, StlError> {
    let tris = plate_triangles(p, thickness_mm, hole_mm)?;
    let mut out = Vec::with_capacity(84 + 50 * tris.len());
    let mut header = format!("synth plate {} (mm)", p.name).into_bytes();
    header.resize(80, b' ');
    out.extend(header);
    out.extend((tris.len() as u32).to_le_bytes());
    for t in &tris {
        let (a, b, c) = (t[0], t[1], t[2]);
        let u = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
        let v = [c[0] - a[0], c[1] - a[1], c[2] - a[2]];
        let n = [u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]];
        let len = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt().max(1e-30);
        for x in n.iter().map(|x| x / len).chain(t.iter().flatten().copied()) {
            out.extend((x as f32).to_le_bytes());
        }
        out.extend(0u16.to_le_bytes());
    }
    Ok(out)
}
