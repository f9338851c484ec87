//! Cut-ready parts (`export::cut`): one closed contour per part, the holes as the pins
//! need them, every dimension, and sheets whose labels cross no outline and no other
//! label. Checked on both templates and on designs made from the rook with other
//! segment lengths (the same two the client tests run).

use nalgebra::Vector2;
use synth::design::Design;
use synth::export::cut::{
    Dimension, Fabrication, SHEET_MARGIN_MM, box_meets_polygon, boxes_overlap, fabrication, placed_outline,
    polygon,
};
use synth::pipeline::{Analysis, Options, analyse};
use synth::templates::template;

fn design(name: &str) -> Analysis {
    let t = match name {
        "gen-a" => {
            template("rook").unwrap().replace("foot = 69", "foot = 62").replace("shin = 102", "shin = 96")
        }
        "gen-b" => template("rook")
            .unwrap()
            .replace("toe = 54", "toe = 48")
            .replace("foot = 69", "foot = 72")
            .replace("shin = 102", "shin = 98"),
        n => template(n).unwrap().to_string(),
    };
    analyse(&Design::from_toml_str(&t, "d.toml").unwrap(), &Options::default()).unwrap()
}

const DESIGNS: [&str; 4] = ["rook", "rook-initial", "gen-a", "gen-b"];

fn check_sheets(f: &Fabrication) {
    for sheet in &f.sheets {
        let (sw, sh) = sheet.size_mm;
        let outlines: Vec<Vec<Vector2<f64>>> =
            sheet.placed.iter().map(|pl| polygon(&placed_outline(f, pl), 2f64.to_radians())).collect();
        for o in &outlines {
            assert!(o.iter().all(|p| p.x >= SHEET_MARGIN_MM - 1e-9 && p.x <= sw - SHEET_MARGIN_MM + 1e-9));
            assert!(o.iter().all(|p| p.y >= SHEET_MARGIN_MM - 1e-9 && p.y <= sh - SHEET_MARGIN_MM + 1e-9));
        }
        for (i, l) in sheet.labels.iter().enumerate() {
            let b = l.bbox();
            assert!(
                b.0 >= 0.0 && b.1 >= 0.0 && b.0 + b.2 <= sw && b.1 + b.3 <= sh,
                "{} off the sheet",
                l.text
            );
            for o in &outlines {
                assert!(!box_meets_polygon(o, b), "label {:?} crosses an outline", l.text);
            }
            for m in &sheet.labels[i + 1..] {
                assert!(!boxes_overlap(b, m.bbox()), "labels {:?} and {:?} overlap", l.text, m.text);
            }
        }
        // Blocks apart: parts and their label blocks never share room.
        for (i, a) in sheet.placed.iter().enumerate() {
            for b in &sheet.placed[i + 1..] {
                assert!(!boxes_overlap(a.block_box, b.block_box));
            }
        }
    }
}

#[test]
fn every_part_is_one_contour_with_its_holes_dimensions_and_labels() {
    for name in DESIGNS {
        let an = design(name);
        let f = fabrication(&an).unwrap();
        // One contour a plate (8 where each rigid body is one plate; more where one is
        // cut in two layers).
        let plates = an.stack.plates.len();
        assert!(
            f.parts.len() == plates && plates >= 8,
            "{name}: {} contours, {plates} plates",
            f.parts.len()
        );
        let placed: usize = f.sheets.iter().map(|s| s.placed.len()).sum();
        assert_eq!(placed, plates, "{name}: every part on a sheet, once");
        check_sheets(&f);
        // Every hole and mark is named on its part's sheet, each once, and every part has
        // its title line.
        for sheet in &f.sheets {
            let mut want: Vec<String> = sheet
                .placed
                .iter()
                .flat_map(|pl| {
                    let p = &f.parts[pl.part];
                    // A mark on a hole is named by the hole's label.
                    let on_hole = |m: &Vector2<f64>| p.holes.iter().any(|h| (h.centre_mm - m).norm() < 1e-6);
                    let marks = p.marks.iter().filter(move |m| !on_hole(&m.1)).map(|m| m.0.clone());
                    p.holes.iter().map(|h| h.name.clone()).chain(marks)
                })
                .collect();
            let mut got: Vec<String> =
                sheet.labels.iter().filter(|l| want.contains(&l.text)).map(|l| l.text.clone()).collect();
            want.sort();
            got.sort();
            assert_eq!(got, want, "{name}: the hole and mark names on a sheet");
        }
        let lines: usize =
            f.sheets.iter().flat_map(|s| &s.labels).filter(|l| l.text.contains(": qty 1, ")).count();
        assert_eq!(lines, plates, "{name}: one title line per part");
        let d = &an.design;
        for p in &f.parts {
            // Holes as cut: pin + the default fit (0.1 mm), no kerf.
            for h in &p.holes {
                assert!((h.diameter_mm - (d.fabrication.pin_diameter_m * 1e3 + 0.1)).abs() < 1e-9);
            }
            // Every pair of holes is dimensioned, and the distances are the holes'.
            let n = p.holes.len();
            let dists = p.dims.iter().filter(|x| matches!(x, Dimension::Distance { .. })).count();
            assert!(dists >= n * (n - 1) / 2, "{}", p.name);
            // The contour holds every hole with material round it.
            let poly = polygon(&p.outline, 1f64.to_radians());
            for h in &p.holes {
                let b = (
                    h.centre_mm.x - h.diameter_mm / 2.0,
                    h.centre_mm.y - h.diameter_mm / 2.0,
                    h.diameter_mm,
                    h.diameter_mm,
                );
                assert!(box_meets_polygon(&poly, b));
                let edge = (0..poly.len())
                    .map(|i| {
                        let (a, c) = (poly[i], poly[(i + 1) % poly.len()]);
                        let t = ((h.centre_mm - a).dot(&(c - a)) / (c - a).norm_squared()).clamp(0.0, 1.0);
                        (a + (c - a) * t - h.centre_mm).norm()
                    })
                    .fold(f64::INFINITY, f64::min);
                // Half a link width round a hole, to the chords' sagitta.
                assert!(
                    edge > d.fabrication.link_width_m * 1e3 / 2.0 - 0.01,
                    "{} {}: {edge}",
                    p.name,
                    h.name
                );
            }
        }
        // The toe tip from the Tmt and the Cg from the hip (thesis Table 5.3: 54 and 75 mm on the rook).
        let toe = f.parts.iter().find(|p| p.name.starts_with("toe.")).unwrap();
        let bracket = f.parts.iter().find(|p| p.name.starts_with("body_bracket.")).unwrap();
        let has = |p: &synth::export::cut::CutPart, a: &str, b: &str, mm: f64| {
            p.dims.iter().any(|x| matches!(x, Dimension::Distance { a: x, b: y, mm: v } if x == a && y == b && (v - mm).abs() < 1e-9))
        };
        assert!(has(toe, "Tmt", "toe tip", d.segments.toe_m * 1e3), "{name}");
        assert!(has(bracket, "hip", "Cg", d.segments.hip_cg_m * 1e3), "{name}");
        assert!(bracket.dims.iter().any(|x| matches!(x, Dimension::Angle { .. })));
    }
}

#[test]
fn kerf_and_fit_move_the_contours_and_holes_by_what_they_say() {
    let base = fabrication(&design("rook")).unwrap();
    let t = template("rook").unwrap().replace("density = 1600", "density = 1600\nkerf = 0.2\npin_fit = 0.3");
    let an = analyse(&Design::from_toml_str(&t, "k.toml").unwrap(), &Options::default()).unwrap();
    let k = fabrication(&an).unwrap();
    for (a, b) in base.parts.iter().zip(&k.parts) {
        assert_eq!(a.name, b.name);
        // Holes: 3 + 0.3 − 0.2.
        assert!(b.holes.iter().all(|h| (h.diameter_mm - 3.1).abs() < 1e-9));
        // Contour: every point of the kerf contour lies 0.1 mm outside the nominal one.
        let nominal = polygon(&a.nominal, 0.5f64.to_radians());
        for p in polygon(&b.outline, 5f64.to_radians()) {
            let d = (0..nominal.len())
                .map(|i| {
                    let (u, v) = (nominal[i], nominal[(i + 1) % nominal.len()]);
                    let t = ((p - u).dot(&(v - u)) / (v - u).norm_squared()).clamp(0.0, 1.0);
                    (u + (v - u) * t - p).norm()
                })
                .fold(f64::INFINITY, f64::min);
            assert!((d - 0.1).abs() < 2e-3, "{}: {d}", a.name);
        }
    }
}

#[test]
fn a_part_too_big_for_the_stock_gets_a_sheet_of_its_own() {
    let t = template("rook").unwrap().replace("density = 1600", "density = 1600\nsheet = [60, 40]");
    let an = analyse(&Design::from_toml_str(&t, "s.toml").unwrap(), &Options::default()).unwrap();
    // Every part is larger than a 60 × 40 mm stock: each gets a sheet of its own, as
    // large as it needs, and says so.
    let f = fabrication(&an).unwrap();
    assert_eq!(f.sheets.len(), an.stack.plates.len());
    for s in &f.sheets {
        assert!(s.oversize.is_some() && s.placed.len() == 1);
        assert!(s.size_mm.0 >= 60.0 && s.size_mm.1 >= 40.0);
    }
    check_sheets(&f);
    // And a named sheet: A3 takes everything on one.
    let t = template("rook").unwrap().replace("density = 1600", "density = 1600\nsheet = \"A3\"");
    let an = analyse(&Design::from_toml_str(&t, "s.toml").unwrap(), &Options::default()).unwrap();
    let f = fabrication(&an).unwrap();
    assert_eq!((f.sheet_mm, f.sheets.len()), ((420.0, 297.0), 1));
    let bad = template("rook").unwrap().replace("density = 1600", "density = 1600\nsheet = \"B5\"");
    let e = Design::from_toml_str(&bad, "s.toml").unwrap_err();
    assert_eq!(e.key.as_deref(), Some("fabrication.sheet"));
    assert!(e.line.is_some());
}

/// Distance from `p` to the segment [a, b].
fn to_segment(p: Vector2<f64>, a: Vector2<f64>, b: Vector2<f64>) -> f64 {
    let d = b - a;
    let t = if d.norm_squared() > 0.0 { ((p - a).dot(&d) / d.norm_squared()).clamp(0.0, 1.0) } else { 0.0 };
    (p - (a + d * t)).norm()
}

#[test]
fn every_cut_contour_is_its_plates_collision_outline() {
    // The plate as cut (its contour, no kerf) and as checked and simulated are one shape.
    // Checked independently of the cut code: every point of the contour lies on the
    // boundary of the union of its parts' capsules (the interference check's shapes:
    // link_width wide about each pin-to-pin line of the plate's members, placed by the
    // body's crouch pose), and every collision piece of the robot descriptions is one of
    // those capsules' box or end cylinders, where the same pose puts it.
    use synth::export::collision::{Solid, collision_model};
    use synth::frames::{crouch_pose, frame};
    for name in DESIGNS {
        let an = design(name);
        let f = fabrication(&an).unwrap();
        let crouch = crouch_pose(&an.linkage).unwrap();
        let model = collision_model(&an.design, &an.takeoff.layout, &crouch);
        let r_mm = an.design.fabrication.link_width_m * 1e3 / 2.0;
        let heel = an.takeoff.layout.heel_m;
        assert_eq!(f.parts.len(), an.stack.plates.len(), "{name}: one contour per plate");
        for plate in &an.stack.plates {
            let cut = f.parts.iter().find(|p| p.name == plate.name).unwrap();
            let fr = frame(plate.rigid, &crouch);
            let members: Vec<_> = plate.members.iter().map(|&m| &an.takeoff.layout.parts[m]).collect();
            let capsules: Vec<(Vector2<f64>, Vector2<f64>)> = members
                .iter()
                .map(|p| (fr.local(p.a.at(&crouch, heel)) * 1e3, fr.local(p.b.at(&crouch, heel)) * 1e3))
                .collect();
            let mut worst: f64 = 0.0;
            for q in polygon(&cut.nominal, 0.5f64.to_radians()) {
                let sd =
                    capsules.iter().map(|(a, b)| to_segment(q, *a, *b) - r_mm).fold(f64::INFINITY, f64::min);
                worst = worst.max(sd.abs());
            }
            assert!(worst < 1e-6, "{name} {}: the contour is {worst} mm off its capsules", plate.name);
            // The collision pieces of the plate's parts lie on the same capsules.
            for (p, (a, b)) in members.iter().zip(&capsules) {
                // The body's strut is no plate of the robot descriptions (its outline is).
                if p.is_body() {
                    continue;
                }
                // A segment bar cut again in a further plate is its own part there,
                // `<bar>_<layer>` (`Stack::layered`).
                let stem = if p.layer == plate.layer {
                    p.name.clone()
                } else {
                    format!("{}_{}", p.name, synth::stack::layer_label(plate.layer))
                };
                // (The ground contacts, `toe_tip_contact` among them, lie on the mid-plane.)
                let own = |c: &&synth::export::collision::Piece| {
                    c.role != synth::export::collision::Role::Ground
                        && (c.name == format!("{stem}_box") || c.name.starts_with(&format!("{stem}_end_")))
                };
                for piece in model.pieces.iter().filter(own) {
                    let at = piece.at_m * 1e3;
                    match piece.solid {
                        Solid::Box([len, _, h]) => {
                            assert!((h * 1e3 - 2.0 * r_mm).abs() < 1e-9);
                            let u = Vector2::new(piece.angle_rad.cos(), piece.angle_rad.sin())
                                * (len * 1e3 / 2.0);
                            // The box's axis on the capsule's centre line (the foot's stops
                            // a link width short of the Tmt, for the ground: docs).
                            assert!(
                                to_segment(at - u, *a, *b) < 1e-6 && to_segment(at + u, *a, *b) < 1e-6,
                                "{}",
                                piece.name
                            );
                        }
                        Solid::Cylinder { radius_m, .. } | Solid::Sphere { radius_m } => {
                            assert!((radius_m * 1e3 - r_mm).abs() < 1e-9);
                            assert!(to_segment(at, *a, *b) < 1e-6, "{}", piece.name);
                        }
                    }
                    assert_eq!(piece.y_m, an.design.fabrication.layer_y_m(plate.layer), "{}", piece.name);
                }
            }
        }
    }
}

#[test]
fn the_bill_of_materials_holds_every_plate_and_pin_at_its_length() {
    // The rook's stack (3 mm plates, 0.5 mm washers, 3 mm pins: the template): a joint
    // pin from layer lo to hi grips hi − lo + 1 layers of 3 mm and the hi − lo washers of
    // 0.5 mm between them, plus 1 mm for each e-clip (two neighbouring layers: 3 + 0.5 +
    // 3 + 2 = 8.5 mm, with one washer); a layer it passes with no plate of its own there
    // holds a spacer sleeve one plate thick. Each plate is one row of its material.
    let an = design("rook");
    let bom = &an.bom;
    use synth::bom::Item;
    let count = |i: Item| bom.rows.iter().filter(|r| r.item == i).count();
    assert_eq!(count(Item::Plate), an.stack.plates.len());
    assert_eq!(count(Item::Pin), an.stack.pins.iter().filter(|p| p.turning).count());
    assert_eq!(count(Item::Pin), 10, "4 joints and 2 pins a four-bar");
    let quantity =
        |i: Item, name: &str| bom.rows.iter().find(|r| r.item == i && r.name == name).map(|r| r.quantity);
    let mut spanning = 0;
    for r in bom.rows.iter().filter(|r| r.item == Item::Pin) {
        let (lo, hi) = r.layers.unwrap();
        let n = (hi - lo) as f64;
        let grip_mm = 3.0 * (n + 1.0) + 0.5 * n;
        assert!((r.length_mm.unwrap() - (grip_mm + 2.0)).abs() < 1e-12, "{}: {:?}", r.name, r.length_mm);
        let stem = r.name.trim_start_matches("pin ");
        assert_eq!(
            quantity(Item::Washer, &format!("washers {stem}")),
            Some((hi - lo) as usize),
            "{}",
            r.name
        );
        // The layers between with no plate of this pin: one spacer each.
        let pin = an.stack.pins.iter().find(|p| p.name == stem).expect("the pin's stack");
        let held: Vec<i64> = pin.plates.iter().map(|&k| an.stack.plates[k].layer).collect();
        let empty = (lo..=hi).filter(|l| !held.contains(l)).count();
        assert_eq!(quantity(Item::Spacer, &format!("spacers {stem}")).unwrap_or(0), empty, "{}", r.name);
        spanning += usize::from(hi - lo > 1);
    }
    // (The rook's Tmt pin and tmt A pin span three layers: its toe is two plates, L+2 and
    // L+3, and tmt A passes L+3 on a spacer.)
    assert!(spanning > 0);
    assert_eq!(count(Item::Spring), 1);
    // n layers: n plates of 3 mm and n − 1 washers of 0.5 mm between them.
    let n = an.stack.layer_count() as f64;
    assert!((bom.stack_mm - (3.0 * n + 0.5 * (n - 1.0))).abs() < 1e-12, "{n} layers: {} mm", bom.stack_mm);
    // bom.csv: a header and a line a row, every field as the rows say.
    let text = bom.csv().unwrap();
    let mut r = csv::Reader::from_reader(text.as_bytes());
    let rows: Vec<csv::StringRecord> = r.records().map(|x| x.unwrap()).collect();
    assert_eq!(rows.len(), bom.rows.len());
    let shin = rows.iter().find(|x| &x[1] == "pin knee").unwrap();
    assert_eq!((&shin[0], &shin[5], &shin[7]), ("pin", "3.00", "8.50"));
}
