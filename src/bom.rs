//! The bill of materials: every plate, pin, washer, spacer, clip, screw and the hip
//! spring of a leg, from its plate stack ([`crate::stack`]) and its design
//! (docs/fabrication.md#the-bill-of-materials). `bom.csv`, the report's parts list and
//! `stack.svg` format it.
//!
//! - **Plates:** one row each, its layer, the design's material and thickness.
//! - **Pins:** one a joint or four-bar pin, Ø `pin_diameter`, as long as the plates,
//!   washers and spacers it passes through plus [`RETENTION_MM`] at each end for an
//!   e-clip (DIN 6799) in a groove; the holes are cut `pin_fit` over the pin, a running
//!   clearance fit.
//! - **Washers:** `layer_gap` thick, between every two neighbouring layers on a pin, the
//!   pin's hole inside and the link width outside.
//! - **Spacers:** a sleeve one plate thick in each layer a pin passes through without a
//!   plate of its own there.
//! - **Rivets and screws:** a fixing hole that holds a body's plates together is a rivet
//!   through them; the body bracket's mounting holes take screws into the robot's body.
//! - **The hip spring:** a torsion spring at the hip pin between the body bracket and
//!   the thigh, its rate and the angle it is free at (`[actuator]`).
//!
//! Entry point: [`Bom::of`].

use crate::design::Design;
use crate::stack::Stack;

/// Length a pin reaches past its outer plates at each end, for an e-clip groove and its
/// land, mm (DIN 6799 clips for 3 mm pins are 0.6 mm thick; the land keeps the groove
/// off the plate).
pub const RETENTION_MM: f64 = 1.0;

/// What a row is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Item {
    /// A plate cut from the stock.
    Plate,
    /// A pin a joint or a four-bar turns on.
    Pin,
    /// A washer between two layers.
    Washer,
    /// A spacer sleeve filling a layer on a pin.
    Spacer,
    /// An e-clip holding a pin.
    Clip,
    /// A rivet holding a body's plates together.
    Rivet,
    /// A screw holding the body bracket to the robot's body.
    Screw,
    /// The hip's torsion spring.
    Spring,
}

impl Item {
    /// Its name in bom.csv.
    pub fn name(self) -> &'static str {
        match self {
            Item::Plate => "plate",
            Item::Pin => "pin",
            Item::Washer => "washer",
            Item::Spacer => "spacer",
            Item::Clip => "e-clip",
            Item::Rivet => "rivet",
            Item::Screw => "screw",
            Item::Spring => "spring",
        }
    }
}

/// One row of the bill of materials.
#[derive(Debug, Clone, PartialEq)]
pub struct Row {
    /// What it is.
    pub item: Item,
    /// Its name (`shin.L+2`, `pin knee`, `washers knee`).
    pub name: String,
    /// How many.
    pub quantity: usize,
    /// Its material, where the design says.
    pub material: String,
    /// Thickness, mm (plates, washers, spacers).
    pub thickness_mm: Option<f64>,
    /// Diameter, mm: a pin's, or a washer's or spacer's bore.
    pub diameter_mm: Option<f64>,
    /// Outer diameter, mm (washers, spacers, the clip's groove for a pin).
    pub outer_mm: Option<f64>,
    /// Length, mm (pins, rivets).
    pub length_mm: Option<f64>,
    /// The layers it spans, lowest to highest.
    pub layers: Option<(i64, i64)>,
    /// What a workshop needs besides.
    pub note: String,
}

impl Row {
    fn new(item: Item, name: String, quantity: usize) -> Row {
        Row {
            item,
            name,
            quantity,
            material: String::new(),
            thickness_mm: None,
            diameter_mm: None,
            outer_mm: None,
            length_mm: None,
            layers: None,
            note: String::new(),
        }
    }
}

/// The bill of materials of a leg.
#[derive(Debug, Clone, PartialEq)]
pub struct Bom {
    /// Every row: the plates, then each pin with its washers, spacers and clips, then
    /// the fixings, then the spring.
    pub rows: Vec<Row>,
    /// The stack's layers.
    pub layers: usize,
    /// The stack's thickness across the plane, mm.
    pub stack_mm: f64,
}

/// The grip of a pin through layers `lo..=hi`: their plates or spacers and the washers
/// between, mm.
pub fn grip_mm(design: &Design, lo: i64, hi: i64) -> f64 {
    let f = &design.fabrication;
    let n = (hi - lo + 1) as f64;
    (n * f.thickness_m + (n - 1.0) * f.layer_gap_m) * 1e3
}

impl Bom {
    /// The bill of materials of a stack. `spring_nm_per_rad` is the hip spring the
    /// analysis resolved (`None`: the leg has none).
    pub fn of(design: &Design, stack: &Stack, spring_nm_per_rad: Option<f64>) -> Bom {
        let f = &design.fabrication;
        let (t_mm, gap_mm, pin_mm) = (f.thickness_m * 1e3, f.layer_gap_m * 1e3, f.pin_diameter_m * 1e3);
        let bore_mm = (f.pin_diameter_m + f.pin_fit_m) * 1e3;
        let w_mm = f.link_width_m * 1e3;
        let mut rows = Vec::new();
        for p in &stack.plates {
            let mut r = Row::new(Item::Plate, p.name.clone(), 1);
            r.material = f.material.name.clone();
            r.thickness_mm = Some(t_mm);
            r.layers = Some((p.layer, p.layer));
            r.note = format!("cut from the DXF as part_{}.dxf", p.name);
            rows.push(r);
        }
        let mut fixings = Vec::new();
        for pin in &stack.pins {
            let (lo, hi) = pin.span(stack);
            let grip = grip_mm(design, lo, hi);
            let order: Vec<&str> = pin.plates.iter().map(|&k| stack.plates[k].name.as_str()).collect();
            if !pin.turning {
                fixings.push((pin, lo, hi, grip, order));
                continue;
            }
            let mut r = Row::new(Item::Pin, format!("pin {}", pin.name), 1);
            r.material = "steel".into();
            r.diameter_mm = Some(pin_mm);
            r.length_mm = Some(grip + 2.0 * RETENTION_MM);
            r.layers = Some((lo, hi));
            r.note = format!(
                "through {} in this order; holes Ø{bore_mm:.2} (running fit); e-clip grooves {grip:.2} mm apart",
                order.join(", ")
            );
            rows.push(r);
            let washers = (hi - lo) as usize;
            if washers > 0 {
                let mut r = Row::new(Item::Washer, format!("washers {}", pin.name), washers);
                r.thickness_mm = Some(gap_mm);
                r.diameter_mm = Some(bore_mm);
                r.outer_mm = Some(w_mm);
                r.layers = Some((lo, hi));
                r.note = "one between every two neighbouring layers".into();
                rows.push(r);
            }
            if !pin.spacers.is_empty() {
                let mut r = Row::new(Item::Spacer, format!("spacers {}", pin.name), pin.spacers.len());
                r.thickness_mm = Some(t_mm);
                r.diameter_mm = Some(bore_mm);
                r.outer_mm = Some(w_mm);
                r.layers = Some((lo, hi));
                let at: Vec<String> = pin.spacers.iter().map(|l| crate::stack::layer_label(*l)).collect();
                r.note = format!("in layer {} (no plate of this pin there)", at.join(", "));
                rows.push(r);
            }
            let mut r = Row::new(Item::Clip, format!("e-clips {}", pin.name), 2);
            r.diameter_mm = Some(pin_mm);
            r.note = "DIN 6799, one at each end".into();
            rows.push(r);
        }
        for (pin, lo, hi, grip, order) in fixings {
            let bracket = pin.name.starts_with("body fix");
            let item = if bracket { Item::Screw } else { Item::Rivet };
            let mut r = Row::new(item, format!("{} {}", item.name(), pin.name), 1);
            r.material = "steel".into();
            r.diameter_mm = Some(pin_mm);
            r.layers = Some((lo, hi));
            if bracket {
                r.note = format!(
                    "mounts {} to the robot's body: the bracket's grip is {grip:.2} mm, add the body's wall",
                    order.join(", ")
                );
            } else {
                r.length_mm = Some(grip + 2.0 * RETENTION_MM);
                r.note = format!("holds {} together (no turning)", order.join(", "));
            }
            rows.push(r);
        }
        let mut r = Row::new(Item::Spring, "hip spring".into(), usize::from(spring_nm_per_rad.is_some()));
        r.note = match spring_nm_per_rad {
            Some(k) => format!(
                "torsion spring on the hip pin between the body bracket and the thigh: {k:.4} N·m/rad, free at the extended hip angle {:.1}°, wound {:.1}° at the crouch",
                design.gear.extended.hip_rad.to_degrees(),
                (design.gear.crouch.hip_rad - design.gear.extended.hip_rad).abs().to_degrees()
            ),
            None => "none: the design gives no spring and no take-off speed to size one for".into(),
        };
        rows.push(r);
        Bom {
            rows,
            layers: stack.layer_count(),
            stack_mm: stack.thickness_m(f.thickness_m, f.layer_gap_m) * 1e3,
        }
    }

    /// `bom.csv`: a header and one line per row.
    pub fn csv(&self) -> Result<String, csv::Error> {
        let mut w = csv::Writer::from_writer(Vec::new());
        w.write_record([
            "item",
            "name",
            "quantity",
            "material",
            "thickness_mm",
            "diameter_mm",
            "outer_diameter_mm",
            "length_mm",
            "layer_from",
            "layer_to",
            "note",
        ])?;
        let opt = |x: Option<f64>| x.map_or(String::new(), |v| format!("{v:.2}"));
        for r in &self.rows {
            let (lo, hi) =
                r.layers.map_or((String::new(), String::new()), |(a, b)| (a.to_string(), b.to_string()));
            w.write_record([
                r.item.name().to_string(),
                r.name.clone(),
                r.quantity.to_string(),
                r.material.clone(),
                opt(r.thickness_mm),
                opt(r.diameter_mm),
                opt(r.outer_mm),
                opt(r.length_mm),
                lo,
                hi,
                r.note.clone(),
            ])?;
        }
        crate::output::csv_text(w)
    }
}
