//! From the file as written to the validated design: every value checked and put in
//! SI units, every default given.

use super::error::{DesignError, Source, decimals, grams, rounded_up, short};
use super::file::*;
use super::*;
use crate::kinematics::{GearModel, Posture, Segments, gear_spring_for_speed};
use toml::Spanned;

const MM: f64 = 1e-3;
const G: f64 = 1e-3;

/// Most layers a leg may stack on either side of the segments' layer 0.
pub const MAX_LAYER: i64 = 16;

/// A layer number within ±[`MAX_LAYER`].
fn check_layer(src: &Source, layer: &Spanned<i64>, key: &str) -> Result<i64, DesignError> {
    let l = *layer.get_ref();
    if l.abs() > MAX_LAYER {
        return Err(src.error_for(
            layer,
            key,
            format!("{} is out of range: give a layer from -{MAX_LAYER} to {MAX_LAYER}", short(l as f64)),
        ));
    }
    Ok(l)
}

/// The plate's material (`[fabrication] material`): one of
/// [`crate::materials::PLATE_MATERIALS`], or any short name beside an explicit `density`;
/// its strength values from the table, each overridden by `modulus_gpa`, `strength_mpa`
/// or `bearing_mpa` where the design gives it.
fn material_of(src: &Source, f: Option<&FabricationFile>) -> Result<Material, DesignError> {
    use crate::materials::{PLATE_MATERIALS, Props};
    let (name, table) = match f.and_then(|f| f.material.as_ref()) {
        None => ("plate".to_string(), None),
        Some(m) => {
            let given = m.get_ref().trim();
            match PLATE_MATERIALS.iter().find(|p| p.name.eq_ignore_ascii_case(given)) {
                Some(p) => (p.name.to_string(), Some(p)),
                None if f.and_then(|f| f.density.as_ref()).is_some()
                    && !given.is_empty()
                    && given.len() <= 60
                    && !given.contains(|c: char| c.is_control()) =>
                {
                    (given.to_string(), None)
                }
                None => {
                    let names: Vec<String> =
                        PLATE_MATERIALS.iter().map(|p| format!("\"{}\"", p.name)).collect();
                    return Err(src.error_for(
                        m,
                        "fabrication.material",
                        format!(
                            "`{given}` is not a material synth knows: use one of {}, or give its `density` beside it (at most 60 characters)",
                            names.join(", ")
                        ),
                    ));
                }
            }
        }
    };
    let value = |v: Option<&Num>, key: &str, unit: f64| -> Result<Option<f64>, DesignError> {
        v.map(|v| src.positive(v, key).map(|x| x * unit)).transpose()
    };
    let modulus = value(f.and_then(|f| f.modulus_gpa.as_ref()), "fabrication.modulus_gpa", 1e9)?;
    let strength = value(f.and_then(|f| f.strength_mpa.as_ref()), "fabrication.strength_mpa", 1e6)?;
    let bearing = value(f.and_then(|f| f.bearing_mpa.as_ref()), "fabrication.bearing_mpa", 1e6)?;
    let props = match (
        modulus.or(table.map(|t| t.modulus_pa)),
        strength.or(table.map(|t| t.strength_pa)),
        bearing.or(table.map(|t| t.bearing_pa)),
    ) {
        (Some(modulus_pa), Some(strength_pa), Some(bearing_pa)) => {
            Some(Props { modulus_pa, strength_pa, bearing_pa })
        }
        _ => None,
    };
    Ok(Material { name, table_density_kg_m3: table.map(|t| t.density_kg_m3), props })
}

/// The pins' material (`[fabrication] pin_material`), default `steel`.
fn pin_material_of(
    src: &Source,
    f: Option<&FabricationFile>,
) -> Result<crate::materials::PinMaterial, DesignError> {
    use crate::materials::PIN_MATERIALS;
    let Some(m) = f.and_then(|f| f.pin_material.as_ref()) else { return Ok(PIN_MATERIALS[0]) };
    let given = m.get_ref().trim();
    PIN_MATERIALS.iter().find(|p| p.name.eq_ignore_ascii_case(given)).copied().ok_or_else(|| {
        let names: Vec<String> = PIN_MATERIALS.iter().map(|p| format!("\"{}\"", p.name)).collect();
        src.error_for(
            m,
            "fabrication.pin_material",
            format!("`{given}` is not a pin material synth knows: use one of {}", names.join(", ")),
        )
    })
}

/// Each four-bar's links must be at least 3 pin diameters (a hole with a wall) and at most
/// max_link times its ground segment: where the two contradict, no four-bar can be made at
/// all, whatever the search does. The error names the segment, with `metres_hint` first
/// when the segments look like metres.
fn check_link_limits(
    src: &Source,
    s: &SegmentsFile,
    segments: &Segments,
    linkage: &LinkageSettings,
    fabrication: &Fabrication,
    metres_hint: Option<&str>,
) -> Result<(), DesignError> {
    let min_link_m = 3.0 * fabrication.pin_diameter_m;
    for spec in &crate::kinematics::FOURBARS {
        let d_m = spec.ground_length_m(segments);
        let max_link_m = linkage.max_link_ratio * d_m;
        if min_link_m > max_link_m {
            let seg = spec.ground.segment_name();
            let key = format!("segments.{seg}");
            let span = match seg {
                "thigh" => &s.thigh,
                "shin" => &s.shin,
                "foot" => &s.foot,
                "toe" => &s.toe,
                _ => &s.hip_cg,
            };
            let hint = metres_hint.map_or(String::new(), |h| format!("{h}. "));
            return Err(src.error_for(
                span,
                &key,
                format!(
                    "{hint}the {seg} ({} mm) is too short for the {} four-bar: its links must be at least 3 × pin_diameter = {} mm and at most max_link × {seg} = {} mm, which contradict; make the {seg} at least {} mm, linkage.max_link at least {}, or fabrication.pin_diameter at most {} mm",
                    decimals(d_m / MM, 3),
                    spec.label,
                    decimals(min_link_m / MM, 3),
                    decimals(max_link_m / MM, 3),
                    decimals(rounded_up(min_link_m / linkage.max_link_ratio / MM, 2), 2),
                    decimals(rounded_up(min_link_m / d_m, 2), 2),
                    decimals(-rounded_up(-max_link_m / 3.0 / MM, 3), 3),
                ),
            ));
        }
    }
    Ok(())
}

/// Each four-bar's problem, resolved once from the validated design's parts.
fn fourbar_problems(
    segments: &Segments,
    gear: &GearModel,
    linkage: &LinkageSettings,
    fabrication: &Fabrication,
) -> [FourBarProblem; 3] {
    crate::kinematics::FOURBARS.map(|spec| FourBarProblem {
        task: spec.task(segments, gear),
        limits: crate::synthesis::Limits {
            min_link_m: 3.0 * fabrication.pin_diameter_m,
            max_link_m: linkage.max_link_ratio * spec.ground_length_m(segments),
            min_transmission_rad: linkage.min_transmission_rad,
        },
    })
}

fn posture_deg(src: &Source, p: &PostureFile, key: &str) -> Result<[f64; 4], DesignError> {
    Ok([
        src.finite(&p.hip, &format!("{key}.hip"))?,
        src.finite(&p.knee, &format!("{key}.knee"))?,
        src.finite(&p.ankle, &format!("{key}.ankle"))?,
        src.finite(&p.tmt, &format!("{key}.tmt"))?,
    ])
}

fn posture_from_deg(p: [f64; 4]) -> Posture {
    Posture {
        hip_rad: p[0].to_radians(),
        knee_rad: p[1].to_radians(),
        ankle_rad: p[2].to_radians(),
        tmt_rad: p[3].to_radians(),
    }
}

/// A number given or its default: positive, or (`positive` false) not negative.
fn value_or(
    src: &Source,
    v: Option<&Num>,
    key: &str,
    default: f64,
    positive: bool,
) -> Result<f64, DesignError> {
    match v {
        Some(v) if positive => src.positive(v, key),
        Some(v) => src.nonnegative(v, key),
        None => Ok(default),
    }
}

/// A number within [lo, hi] (lo excluded when `open_lo`).
fn in_range(src: &Source, v: &Num, key: &str, lo: f64, hi: f64, open_lo: bool) -> Result<f64, DesignError> {
    let x = src.finite(v, key)?;
    let ok = if open_lo { x > lo } else { x >= lo } && x <= hi;
    if ok {
        Ok(x)
    } else {
        Err(src.error_for(
            v,
            key,
            format!(
                "{x} is out of range: give a value from {lo}{} to {hi}",
                if open_lo { " (not)" } else { "" }
            ),
        ))
    }
}

/// Validates the file as written into the design, one table at a time.
pub(super) fn validate(src: &Source, raw: &DesignFile) -> Result<Design, DesignError> {
    let mut warnings = Vec::new();
    let name = name(src, raw)?;
    let (segments, metres_hint) = segments(src, raw, &mut warnings)?;
    let (gear, stand) = postures(src, raw, &mut warnings)?;
    let masses = masses(src, raw)?;
    let actuator = actuator(src, raw)?;
    let linkage = linkage(src, raw)?;
    let fabrication = fabrication(src, raw)?;
    check_link_limits(src, &raw.segments, &segments, &linkage, &fabrication, metres_hint.as_deref())?;
    let body = body(src, raw)?;
    let jump = jump(src, raw)?;
    let landing = landing(src, raw)?;
    let export = export(src, raw)?;
    let fourbars = fourbar_problems(&segments, &gear, &linkage, &fabrication);
    let hip_spring_nm_per_rad = actuator.spring_nm_per_rad.or_else(|| {
        actuator.target_takeoff_speed_mps.and_then(|v| {
            let total_kg = masses.body_kg + masses.leg_kg;
            gear_spring_for_speed(&segments, &gear, masses.body_kg, masses.body_inertia_kgm2, total_kg, v)
        })
    });
    Ok(Design {
        fourbars,
        hip_spring_nm_per_rad,
        name,
        segments,
        gear,
        stand,
        masses,
        actuator,
        linkage,
        fabrication,
        body,
        jump,
        landing,
        export,
        warnings,
    })
}

/// The design's name, which names its output files.
fn name(src: &Source, raw: &DesignFile) -> Result<String, DesignError> {
    let name = raw.name.get_ref().trim().to_string();
    if !is_file_name(&name) {
        return Err(src.error_for(
            &raw.name,
            "name",
            format!(
                "`{}` cannot name output files: use at most 100 letters, digits, `-`, `_` or `.`",
                raw.name.get_ref()
            ),
        ));
    }
    Ok(name)
}

/// `[segments]`, and the hint when they look like metres.
fn segments(
    src: &Source,
    raw: &DesignFile,
    warnings: &mut Vec<String>,
) -> Result<(Segments, Option<String>), DesignError> {
    let s = &raw.segments;
    let segments = Segments {
        toe_m: src.positive(&s.toe, "segments.toe")? * MM,
        foot_m: src.positive(&s.foot, "segments.foot")? * MM,
        shin_m: src.positive(&s.shin, "segments.shin")? * MM,
        thigh_m: src.positive(&s.thigh, "segments.thigh")? * MM,
        hip_cg_m: src.positive(&s.hip_cg, "segments.hip_cg")? * MM,
        heel_m: match &s.heel {
            Some(h) => src.nonnegative(h, "segments.heel")? * MM,
            None => 0.0,
        },
    };

    // Units a designer may have mixed up: metres for millimetres, radians for degrees.
    let all_mm = [segments.toe_m, segments.foot_m, segments.shin_m, segments.thigh_m, segments.hip_cg_m];
    let metres_hint = all_mm.iter().all(|l| *l < 2.0 * MM).then(|| {
        format!(
            "every segment is under 2 mm: they look like metres, but synth reads millimetres (toe = {} is {} mm; for {} m write {})",
            short(segments.toe_m / MM),
            short(segments.toe_m / MM),
            short(segments.toe_m / MM),
            short(segments.toe_m / MM * 1e3)
        )
    });
    if let Some(h) = &metres_hint {
        warnings.push(h.clone());
    }
    Ok((segments, metres_hint))
}

/// `[postures]` (and `[gear]`): the gear model from the crouch and the extended posture,
/// and the stand posture.
fn postures(
    src: &Source,
    raw: &DesignFile,
    warnings: &mut Vec<String>,
) -> Result<(GearModel, Option<Posture>), DesignError> {
    let crouch = posture_deg(src, raw.postures.crouch.get_ref(), "postures.crouch")?;
    let names = ["hip", "knee", "ankle", "tmt"];
    let extended = extended_deg(src, raw, &crouch)?;
    for (label, p) in [("crouch", &crouch), ("extended", &extended)] {
        for (i, a) in p.iter().enumerate() {
            if !(0.0..=360.0).contains(a) {
                warnings.push(format!(
                    "{label} posture: the {} angle {a}° is outside 0–360° (the thesis's tables use 0–360°)",
                    names[i]
                ));
            }
        }
    }
    let stand_deg = match &raw.postures.stand {
        Some(st) => Some(posture_deg(src, st.get_ref(), "postures.stand")?),
        None => None,
    };
    let every_angle = crouch.iter().chain(&extended).chain(stand_deg.iter().flatten());
    if every_angle.clone().all(|a| a.abs() <= std::f64::consts::TAU) {
        warnings.push(format!(
            "every posture angle is within ±2π: they look like radians, but synth reads degrees (the hip's stroke is {}°)",
            decimals((extended[0] - crouch[0]).abs(), 2)
        ));
    }
    let gear = GearModel::new(posture_from_deg(crouch), posture_from_deg(extended));

    // The stand's angles were parsed above, with the other postures'.
    let stand = match stand_deg {
        Some(pd) => {
            let (lo, hi) = (crouch[0].min(extended[0]), crouch[0].max(extended[0]));
            if pd[0] == crouch[0] {
                warnings.push("stand posture: its hip angle equals the crouch's".to_string());
            } else if !(lo..=hi).contains(&pd[0]) {
                warnings.push(format!(
                    "stand posture: its hip angle {}° is outside the stroke ({lo}° to {hi}°); it is not checked against the linkage",
                    pd[0]
                ));
            }
            let p = posture_from_deg(pd);
            let on_line = gear.posture_at(p.hip_rad);
            let off =
                [p.knee_rad - on_line.knee_rad, p.ankle_rad - on_line.ankle_rad, p.tmt_rad - on_line.tmt_rad];
            for (i, o) in off.iter().enumerate() {
                if o.to_degrees().abs() > STAND_OFF_GEAR_TOLERANCE_DEG {
                    warnings.push(format!(
                        "stand posture: the {} is {:+.2}° off the gear line (tolerance {STAND_OFF_GEAR_TOLERANCE_DEG}°)",
                        names[i + 1],
                        o.to_degrees()
                    ));
                }
            }
            Some(p)
        }
        None => None,
    };
    Ok((gear, stand))
}

/// The extended posture, degrees: as given, or from `[gear]`'s ratios (both must agree).
fn extended_deg(src: &Source, raw: &DesignFile, crouch: &[f64; 4]) -> Result<[f64; 4], DesignError> {
    let names = ["hip", "knee", "ankle", "tmt"];
    // Extended posture from either form.
    let from_gear = match &raw.gear {
        Some(g) => {
            let hip_ext = src.finite(&g.hip_extended, "gear.hip_extended")?;
            let dh = hip_ext - crouch[0];
            if dh == 0.0 {
                return Err(src.error_for(
                    &g.hip_extended,
                    "gear.hip_extended",
                    "the hip does not move: it equals the crouch hip angle",
                ));
            }
            let r = [
                src.finite(&g.ratios.knee, "gear.ratios.knee")?,
                src.finite(&g.ratios.ankle, "gear.ratios.ankle")?,
                src.finite(&g.ratios.tmt, "gear.ratios.tmt")?,
            ];
            let spans = [&g.ratios.knee, &g.ratios.ankle, &g.ratios.tmt];
            for (i, ri) in r.iter().enumerate() {
                if *ri == 0.0 {
                    return Err(src.error_for(
                        spans[i],
                        &format!("gear.ratios.{}", names[i + 1]),
                        "a ratio of 0 leaves the joint still: every joint must move",
                    ));
                }
            }
            Some([hip_ext, crouch[1] + r[0] * dh, crouch[2] + r[1] * dh, crouch[3] + r[2] * dh])
        }
        None => None,
    };
    let extended = match (&raw.postures.extended, from_gear) {
        (Some(e), g) => {
            let ext = posture_deg(src, e.get_ref(), "postures.extended")?;
            if let Some(g) = g {
                for i in 0..4 {
                    if (g[i] - ext[i]).abs() > FORMS_AGREE_TOLERANCE_DEG {
                        let key = format!("postures.extended.{}", names[i]);
                        let span =
                            [&e.get_ref().hip, &e.get_ref().knee, &e.get_ref().ankle, &e.get_ref().tmt][i];
                        return Err(src.error_for(
                            span,
                            &key,
                            format!(
                                "disagrees with [gear]: the extended posture says {:.4}°, the ratios and hip_extended give {:.4}°",
                                ext[i], g[i]
                            ),
                        ));
                    }
                }
            }
            ext
        }
        (None, Some(g)) => g,
        (None, None) => {
            return Err(src.error_at(
                raw.postures.crouch.span(),
                "postures.extended",
                "missing: give the extended posture, or [gear] ratios with hip_extended".into(),
            ));
        }
    };
    if extended[0] == crouch[0] {
        let span =
            raw.postures.extended.as_ref().map_or(raw.postures.crouch.span(), |e| e.get_ref().hip.span());
        return Err(src.error_at(
            span,
            "postures.extended.hip",
            "the hip does not move: crouch and extended hip angles are equal".into(),
        ));
    }
    for i in 1..4 {
        if extended[i] == crouch[i] {
            let span = raw.postures.extended.as_ref().map_or(raw.postures.crouch.span(), |e| {
                [&e.get_ref().hip, &e.get_ref().knee, &e.get_ref().ankle, &e.get_ref().tmt][i].span()
            });
            return Err(src.error_at(
                span,
                &format!("postures.extended.{}", names[i]),
                format!(
                    "the {} does not move: crouch and extended angles are equal; every joint must be driven",
                    names[i]
                ),
            ));
        }
    }
    // A joint may turn at most a full turn over the stroke.
    for i in 0..4 {
        if (extended[i] - crouch[i]).abs() > 360.0 {
            let span = raw.postures.extended.as_ref().map_or(raw.postures.crouch.span(), |e| {
                [&e.get_ref().hip, &e.get_ref().knee, &e.get_ref().ankle, &e.get_ref().tmt][i].span()
            });
            return Err(src.error_at(
                span,
                &format!("postures.extended.{}", names[i]),
                format!(
                    "the {} turns {:.1}° from the crouch: a joint's stroke may be at most 360°",
                    names[i],
                    (extended[i] - crouch[i]).abs()
                ),
            ));
        }
    }
    Ok(extended)
}

/// `[mass]`.
fn masses(src: &Source, raw: &DesignFile) -> Result<Masses, DesignError> {
    let m = &raw.mass;
    let mut parts_kg = [None; 4];
    if let Some(p) = &m.parts {
        for (i, (v, k)) in [(&p.toe, "toe"), (&p.foot, "foot"), (&p.shin, "shin"), (&p.thigh, "thigh")]
            .into_iter()
            .enumerate()
        {
            if let Some(v) = v {
                parts_kg[i] = Some(src.positive(v, &format!("mass.parts.{k}"))? * G);
            }
        }
    }
    let masses = Masses {
        body_kg: src.positive(&m.body, "mass.body")? * G,
        leg_kg: src.positive(&m.leg, "mass.leg")? * G,
        body_inertia_kgm2: src.positive(&m.body_inertia, "mass.body_inertia")?,
        parts_kg,
    };
    let given: f64 = parts_kg.iter().flatten().sum();
    if given > masses.leg_kg {
        let p = m.parts.as_ref().expect("parts given");
        let first = [&p.toe, &p.foot, &p.shin, &p.thigh].into_iter().flatten().next().expect("one given");
        return Err(src.error_for(
            first,
            "mass.parts",
            format!(
                "the parts weigh {} g, more than mass.leg = {} g: give mass.leg at least their sum, or lighter parts",
                grams(given / G),
                grams(masses.leg_kg / G)
            ),
        ));
    }
    Ok(masses)
}

/// `[actuator]`.
fn actuator(src: &Source, raw: &DesignFile) -> Result<Actuator, DesignError> {
    let actuator = match &raw.actuator {
        Some(a) => Actuator {
            spring_nm_per_rad: a.spring.as_ref().map(|v| src.positive(v, "actuator.spring")).transpose()?,
            target_takeoff_speed_mps: a
                .target_takeoff_speed
                .as_ref()
                .map(|v| src.positive(v, "actuator.target_takeoff_speed"))
                .transpose()?,
            stop_stiffness_nm_per_rad: a
                .stop_stiffness
                .as_ref()
                .map(|v| src.positive(v, "actuator.stop_stiffness"))
                .transpose()?
                .unwrap_or(DEFAULT_STOP_STIFFNESS_NM_PER_RAD),
        },
        None => Actuator {
            spring_nm_per_rad: None,
            target_takeoff_speed_mps: None,
            stop_stiffness_nm_per_rad: DEFAULT_STOP_STIFFNESS_NM_PER_RAD,
        },
    };
    Ok(actuator)
}

/// `[linkage]`.
fn linkage(src: &Source, raw: &DesignFile) -> Result<LinkageSettings, DesignError> {
    let l = raw.linkage.as_ref();
    let min_transmission_deg = match l.and_then(|l| l.min_transmission.as_ref()) {
        Some(v) => {
            let x = src.nonnegative(v, "linkage.min_transmission")?;
            if x >= 90.0 {
                return Err(src.error_for(v, "linkage.min_transmission", "must be below 90°"));
            }
            x
        }
        None => 40.0,
    };
    let max_link_ratio = match l.and_then(|l| l.max_link.as_ref()) {
        Some(v) => src.positive(v, "linkage.max_link")?,
        None => 1.5,
    };
    let max_error_deg = match l.and_then(|l| l.max_error.as_ref()) {
        Some(v) => src.positive(v, "linkage.max_error")?,
        None => 4.0,
    };
    let mut layers = crate::kinematics::FOURBARS.map(|f| f.default_layer);
    let mut layers_given = [None; 3];
    if let Some(l) = l {
        for (i, (f, k)) in [(&l.knee, "knee"), (&l.ankle, "ankle"), (&l.tmt, "tmt")].into_iter().enumerate() {
            if let Some(layer) = f.as_ref().and_then(|f| f.layer.as_ref()) {
                check_layer(src, layer, &format!("linkage.{k}.layer"))?;
                if *layer.get_ref() == 0 {
                    return Err(src.error_for(
                        layer,
                        &format!("linkage.{k}.layer"),
                        "layer 0 belongs to the segments: give the four-bar a layer of its own",
                    ));
                }
                layers[i] = *layer.get_ref();
                layers_given[i] = Some(layers[i]);
            }
        }
    }
    let linkage = LinkageSettings {
        min_transmission_rad: min_transmission_deg.to_radians(),
        max_link_ratio,
        max_error_rad: max_error_deg.to_radians(),
        interference_in_search: l.and_then(|l| l.interference).unwrap_or(true),
        layers,
        layers_given,
        in_series: l.and_then(|l| l.in_series).unwrap_or(false),
        paired: l.and_then(|l| l.paired).unwrap_or(true),
        objective: match l.and_then(|l| l.objective.as_ref()) {
            None => Objective::Joints,
            Some(o) => match Objective::ALL.into_iter().find(|x| x.name() == o.get_ref().as_str()) {
                Some(x) => x,
                None => {
                    return Err(src.error_for(
                        o,
                        "linkage.objective",
                        format!(
                            "`{}` is not an objective: use \"joints\", \"body\", \"takeoff\" or \"jump\"",
                            o.get_ref()
                        ),
                    ));
                }
            },
        },
    };
    Ok(linkage)
}

/// `[fabrication]`, with the checks of the cut hole against the link.
fn fabrication(src: &Source, raw: &DesignFile) -> Result<Fabrication, DesignError> {
    let f = raw.fabrication.as_ref();
    let material = material_of(src, f)?;
    let fabrication = Fabrication {
        link_width_m: value_or(
            src,
            f.and_then(|f| f.link_width.as_ref()),
            "fabrication.link_width",
            6.0,
            true,
        )? * MM,
        pin_diameter_m: value_or(
            src,
            f.and_then(|f| f.pin_diameter.as_ref()),
            "fabrication.pin_diameter",
            3.0,
            true,
        )? * MM,
        clearance_m: value_or(
            src,
            f.and_then(|f| f.clearance.as_ref()),
            "fabrication.clearance",
            1.0,
            false,
        )? * MM,
        thickness_m: value_or(src, f.and_then(|f| f.thickness.as_ref()), "fabrication.thickness", 3.0, true)?
            * MM,
        density_kg_m3: match (f.and_then(|f| f.density.as_ref()), &material.table_density_kg_m3) {
            (Some(v), _) => src.positive(v, "fabrication.density")?,
            (None, Some(rho)) => *rho,
            (None, None) => 1600.0,
        },
        material: material.clone(),
        pin_material: pin_material_of(src, f)?,
        safety_factor: value_or(
            src,
            f.and_then(|f| f.safety_factor.as_ref()),
            "fabrication.safety_factor",
            DEFAULT_SAFETY_FACTOR,
            true,
        )?,
        layer_gap_m: value_or(
            src,
            f.and_then(|f| f.layer_gap.as_ref()),
            "fabrication.layer_gap",
            0.5,
            false,
        )? * MM,
        pin_fit_m: match f.and_then(|f| f.pin_fit.as_ref()) {
            Some(v) => src.finite(v, "fabrication.pin_fit")?,
            None => DEFAULT_PIN_FIT_MM,
        } * MM,
        kerf_m: value_or(src, f.and_then(|f| f.kerf.as_ref()), "fabrication.kerf", 0.0, false)? * MM,
        sheet: sheet(src, f)?,
    };
    let hole_m = fabrication.pin_diameter_m + fabrication.pin_fit_m - fabrication.kerf_m;
    if !(hole_m > 0.0 && hole_m < fabrication.link_width_m) {
        let message = format!(
            "the cut hole (pin_diameter + pin_fit − kerf = {:.2} mm) must be wider than nothing and narrower than link_width = {:.2} mm",
            hole_m / MM,
            fabrication.link_width_m / MM
        );
        // The key of a value the file gives (a default is never to blame alone).
        let given = if hole_m > 0.0 {
            [
                ("fabrication.link_width", f.and_then(|f| f.link_width.as_ref())),
                ("fabrication.pin_diameter", f.and_then(|f| f.pin_diameter.as_ref())),
                ("fabrication.pin_fit", f.and_then(|f| f.pin_fit.as_ref())),
                ("fabrication.kerf", f.and_then(|f| f.kerf.as_ref())),
            ]
        } else {
            [
                ("fabrication.kerf", f.and_then(|f| f.kerf.as_ref())),
                ("fabrication.pin_fit", f.and_then(|f| f.pin_fit.as_ref())),
                ("fabrication.pin_diameter", f.and_then(|f| f.pin_diameter.as_ref())),
                ("fabrication.link_width", f.and_then(|f| f.link_width.as_ref())),
            ]
        };
        return Err(match given.iter().find_map(|(k, v)| v.map(|v| (*k, v))) {
            Some((key, v)) => src.error_for(v, key, message),
            None => DesignError {
                file: src.file.to_string(),
                line: None,
                column: None,
                key: Some("fabrication.link_width".into()),
                message,
            },
        });
    }
    if fabrication.pin_diameter_m >= fabrication.link_width_m {
        let v = f.and_then(|f| f.pin_diameter.as_ref()).or(f.and_then(|f| f.link_width.as_ref()));
        let e = DesignError {
            file: src.file.to_string(),
            line: None,
            column: None,
            key: Some("fabrication.pin_diameter".into()),
            message: "the pin hole must be narrower than the link".into(),
        };
        return Err(match v {
            Some(v) => src.error_for(v, "fabrication.pin_diameter", e.message),
            None => e,
        });
    }
    Ok(fabrication)
}

/// `[fabrication] sheet`: A4, A3 or a size in mm.
fn sheet(src: &Source, f: Option<&FabricationFile>) -> Result<Sheet, DesignError> {
    Ok(match f.and_then(|f| f.sheet.as_ref()) {
        None => Sheet { name: "A4".into(), width_m: 0.297, height_m: 0.210 },
        Some(s) => match s.get_ref() {
            SheetFile::Named(n) if n.eq_ignore_ascii_case("a4") => {
                Sheet { name: "A4".into(), width_m: 0.297, height_m: 0.210 }
            }
            SheetFile::Named(n) if n.eq_ignore_ascii_case("a3") => {
                Sheet { name: "A3".into(), width_m: 0.420, height_m: 0.297 }
            }
            SheetFile::Size([w, h])
                if w.is_finite() && h.is_finite() && w.min(*h) >= 20.0 && w.max(*h) <= 5000.0 =>
            {
                Sheet {
                    name: format!("{}x{}", w.max(*h), w.min(*h)),
                    width_m: w.max(*h) * MM,
                    height_m: w.min(*h) * MM,
                }
            }
            SheetFile::Size(_) => {
                return Err(src.error_for(
                    s,
                    "fabrication.sheet",
                    "a sheet's sides must be from 20 to 5000 mm",
                ));
            }
            SheetFile::Named(other) => {
                return Err(src.error_for(
                    s,
                    "fabrication.sheet",
                    format!("`{other}` is not a sheet: use \"A4\", \"A3\" or [width, height] in mm"),
                ));
            }
        },
    })
}

/// `[body]` (thesis §5.4.2: the rook's body is about 10 × 5 cm).
fn body(src: &Source, raw: &DesignFile) -> Result<Body, DesignError> {
    let b = raw.body.as_ref();
    let shape = match b.and_then(|b| b.shape.as_ref()) {
        None => BodyShape::Ellipse,
        Some(s) => match s.get_ref().as_str() {
            "ellipse" => BodyShape::Ellipse,
            "box" => BodyShape::Box,
            other => {
                return Err(src.error_for(
                    s,
                    "body.shape",
                    format!("`{other}` is not a body shape: use \"ellipse\" or \"box\""),
                ));
            }
        },
    };
    let body = Body {
        shape,
        length_m: value_or(src, b.and_then(|b| b.length.as_ref()), "body.length", 100.0, true)? * MM,
        height_m: value_or(src, b.and_then(|b| b.height.as_ref()), "body.height", 50.0, true)? * MM,
        layer: match b.and_then(|b| b.layer.as_ref()) {
            Some(l) => Some(check_layer(src, l, "body.layer")?),
            None => None,
        },
    };
    Ok(body)
}

/// `[jump]`.
fn jump(src: &Source, raw: &DesignFile) -> Result<JumpSettings, DesignError> {
    let jf = raw.jump.as_ref();
    let jump = JumpSettings {
        delay_s: match jf.and_then(|j| j.delay_s.as_ref()) {
            Some(v) => in_range(src, v, "jump.delay_s", 0.0, MAX_DELAY_S, false)?,
            None => 0.0,
        },
        target_angle_rad: match jf.and_then(|j| j.target_angle_deg.as_ref()) {
            Some(v) => Some(in_range(src, v, "jump.target_angle_deg", 0.0, 180.0, true)?.to_radians()),
            None => None,
        },
        friction: match jf.and_then(|j| j.friction.as_ref()) {
            Some(v) => in_range(src, v, "jump.friction", 0.0, MAX_FRICTION, false)?,
            None => 1.0,
        },
    };
    Ok(jump)
}

/// `[landing]`.
fn landing(src: &Source, raw: &DesignFile) -> Result<LandingSettings, DesignError> {
    let lf = raw.landing.as_ref();
    let landing = LandingSettings {
        drop_height_m: match lf.and_then(|l| l.drop_height_m.as_ref()) {
            Some(v) => in_range(src, v, "landing.drop_height_m", 0.0, MAX_DROP_HEIGHT_M, false)?,
            None => DEFAULT_DROP_HEIGHT_M,
        },
        pitch_rad: match lf.and_then(|l| l.pitch_deg.as_ref()) {
            Some(v) => in_range(src, v, "landing.pitch_deg", -45.0, 45.0, false)?.to_radians(),
            None => 0.0,
        },
        forward_speed_mps: match lf.and_then(|l| l.forward_speed_mps.as_ref()) {
            Some(v) => in_range(src, v, "landing.forward_speed_mps", -10.0, 10.0, false)?,
            None => 0.0,
        },
    };
    Ok(landing)
}

/// `[export]`.
fn export(src: &Source, raw: &DesignFile) -> Result<ExportSettings, DesignError> {
    let collisions = match raw.export.as_ref().and_then(|e| e.collisions.as_ref()) {
        None => Collisions::Layers,
        Some(c) => match c.get_ref().as_str() {
            "layers" => Collisions::Layers,
            "ground-only" => Collisions::GroundOnly,
            "none" => Collisions::None,
            other => {
                return Err(src.error_for(
                    c,
                    "export.collisions",
                    format!("`{other}` is not a collision mode: use \"layers\", \"ground-only\" or \"none\""),
                ));
            }
        },
    };
    let export = ExportSettings { collisions };
    Ok(export)
}
