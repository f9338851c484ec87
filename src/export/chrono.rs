//! `jump.svg`: the simulated take-off as a chronophotograph (thesis Figs. 5.22, 5.27, in
//! the manner of Marey's sequences): the poses from the release to lift-off side by
//! side, each shifted by a fixed step so that every pose is seen, coloured by time on
//! one ramp with its time bar; the ground contacts as they change; the lift-off velocity
//! as an arrow with its value and the toe-flat estimate's direction beside it. Under it,
//! the same for the gear model's simulated take-off, ghosted; then the Cg speed and the
//! contact forces against time with the contact phases shaded.
//!
//! Entry point: [`jump`].

use super::svg::{document, finish};
use crate::jump::{Ending, Jump, Model, Sample, world_bars};
use crate::kinematics::Rigid;
use crate::palette::{CG, GEAR, time_ramp};
use crate::parts::Parts;
use crate::pipeline::Analysis;
use crate::plot::{PathText, arrow, line, r, text};
use nalgebra::{Rotation2, Vector2};
use svg::node::element::{Circle, Group, Path, Rectangle};

/// Poses drawn over the extension (the release and lift-off among them).
const FRAMES: usize = 6;
/// The page width the strip aims for, mm.
const STRIP_MM: f64 = 250.0;
/// The ramp's end used for lift-off: short of its lightest yellow, which is faint on white.
const RAMP_TOP: f64 = 0.85;
/// Velocity arrows: mm on the page per m/s.
const ARROW_MM_PER_MPS: f64 = 9.0;
/// The page margin, mm.
const MARGIN_MM: f64 = 12.0;

/// One strip of poses: the model, its parts, its run, and how it is drawn.
struct Strip<'a> {
    title: String,
    model: Model<'a>,
    parts: &'a Parts,
    jump: &'a Jump,
    ghost: bool,
    /// The toe-flat estimate drawn beside the lift-off velocity (a take-off's).
    estimate: Option<&'a crate::takeoff::Takeoff>,
}

/// The sample nearest `t`.
fn at(samples: &[Sample], t: f64) -> &Sample {
    samples.iter().min_by(|a, b| (a.t_s - t).abs().total_cmp(&(b.t_s - t).abs())).unwrap_or(&samples[0])
}

/// The snapshot times: the start of the hold (when there is one), then the extension
/// from the release to lift-off in equal steps.
fn times(j: &Jump) -> Vec<f64> {
    let t_end = j.samples.last().map_or(0.0, |s| s.t_s).max(0.0);
    let mut ts = Vec::new();
    if j.delay_s > 0.0
        && let Some(s) = j.samples.first()
    {
        ts.push(s.t_s);
    }
    ts.extend((0..FRAMES).map(|k| t_end * k as f64 / (FRAMES - 1) as f64));
    ts.dedup_by(|a, b| (*a - *b).abs() < 1e-9);
    ts
}

/// A contact mode's short name for a band: held, flat, pivot, slip or flight.
fn short(mode: &str) -> &'static str {
    if mode.contains("slipping") {
        "slip"
    } else if mode.contains("pivot") {
        "pivot"
    } else if mode == "no contact" {
        "flight"
    } else {
        "flat"
    }
}

/// The contact phases of a run as shaded bands (ms): the hold, then each contact mode.
fn bands(j: &Jump) -> Vec<(f64, f64, String)> {
    let t_end = j.samples.last().map_or(0.0, |s| s.t_s);
    let mut out = Vec::new();
    if let Some(s) = j.samples.first()
        && s.t_s < 0.0
    {
        out.push((s.t_s * 1e3, 0.0, "held".to_string()));
    }
    let modes: Vec<&(String, f64)> = j.contacts.iter().filter(|c| c.1 >= 0.0).collect();
    for (k, (mode, t0)) in modes.iter().map(|c| (&c.0, c.1.max(0.0))).enumerate() {
        let t1 = modes.get(k + 1).map_or(t_end, |c| c.1);
        if t1 > t0 {
            out.push((t0 * 1e3, t1 * 1e3, short(mode).to_string()));
        }
    }
    out
}

/// The strips of poses and the time bar under them: (the drawing, the page y below the
/// bar, the page width, the scale's denominator); `None` where no pose can be drawn.
fn chronophotograph(d: &crate::design::Design, strips: &[Strip]) -> Option<(Group, f64, f64, f64)> {
    // The extent of one pose in its own frame (every snapshot of every strip), m.
    let (mut lo, mut hi) =
        (Vector2::new(f64::INFINITY, 0.0), Vector2::new(f64::NEG_INFINITY, f64::NEG_INFINITY));
    // Each strip's height: the highest point of its own poses, m.
    let mut tops = Vec::new();
    for s in strips {
        let mut top = 0.0_f64;
        for t in times(s.jump) {
            if let Some(bars) = world_bars(d, s.model, s.parts, at(&s.jump.samples, t)) {
                for (_, a, b) in bars {
                    lo = lo.inf(&a).inf(&b);
                    hi = hi.sup(&a).sup(&b);
                    top = top.max(a.y).max(b.y);
                }
            }
        }
        // Room for the velocity arrow above the last pose.
        let v = s.jump.v_mps.y.max(0.0) * ARROW_MM_PER_MPS;
        tops.push((top, v));
    }
    if !lo.x.is_finite() {
        return None;
    }
    let pose_w_m = hi.x - lo.x;
    let n_frames = strips.iter().map(|s| times(s.jump).len()).max().unwrap_or(1);
    // Each pose shifted by half a pose's width: neighbours overlap, none hides another.
    let step_m = 0.5 * pose_w_m;
    let total_m = pose_w_m + step_m * (n_frames - 1) as f64 + 0.06;
    // The scale: 1:n with n the smallest of 1, 2, 3, 4, 5, 10 that fits the strip.
    let denom =
        [1.0, 2.0, 3.0, 4.0, 5.0, 10.0].into_iter().find(|n| total_m * 1e3 / n <= STRIP_MM).unwrap_or(20.0);
    let k = 1e3 / denom;
    let m = MARGIN_MM;
    let w_mm = (2.0 * m + total_m * k).max(190.0);
    let mut y_top = 22.0;
    let mut body = Group::new().set("id", "chronophotograph");
    let t_end_all = strips.iter().map(|s| s.jump.samples.last().map_or(0.0, |x| x.t_s)).fold(0.0, f64::max);
    let t_start_all = strips.iter().map(|s| s.jump.samples[0].t_s).fold(0.0, f64::min);
    let u_of =
        |t: f64| if t_end_all > t_start_all { (t - t_start_all) / (t_end_all - t_start_all) } else { 1.0 };
    for (si, s) in strips.iter().enumerate() {
        let jj = s.jump;
        let ts = times(jj);
        let (top_m, arrow_mm) = tops[si];
        let strip_h = (top_m - lo.y.min(0.0)) * k + 16.0 + (arrow_mm - 4.0).max(0.0);
        let base_y = y_top + 6.0 + top_m * k + (arrow_mm - 4.0).max(0.0); // page y of z = 0
        let x0 = m + 0.03 * k - lo.x * k;
        let to = |p: Vector2<f64>, f: usize| (x0 + (p.x + step_m * f as f64) * k, base_y - p.y * k);
        let mut g = Group::new()
            .set("id", format!("strip-{si}"))
            .set("class", if s.ghost { "gear" } else { "linkage" });
        g = g.add(text(m, y_top + 2.0, 2.8, s.title.clone()));
        // The ground.
        g = g.add(line((m, base_y), (w_mm - m, base_y), "#555", 0.4));
        for (fi, t) in ts.iter().enumerate() {
            let smp = at(&jj.samples, *t);
            let colour = if s.ghost { GEAR.to_string() } else { time_ramp(RAMP_TOP * u_of(smp.t_s)) };
            let mut fg = Group::new()
                .set("class", "frame")
                .set("data-t-ms", r(smp.t_s * 1e3))
                .set("opacity", if s.ghost { 0.55 } else { 1.0 });
            if let Some(bars) = world_bars(d, s.model, s.parts, smp) {
                for (rigid, a, b) in bars {
                    let width = if matches!(rigid, Rigid::Coupler(_)) { 0.35 } else { 0.8 };
                    fg = fg.add(line(to(a, fi), to(b, fi), &colour, width).set("stroke-linecap", "round"));
                }
            }
            // The contacts: filled when they carry load.
            for (x, load) in [(-d.segments.heel_m, smp.forces.heel_n), (d.segments.toe_m, smp.forces.tip_n)] {
                let p = smp.toe_xz_m + Rotation2::new(smp.tilt_rad) * Vector2::new(x, 0.0);
                let loaded = load > 1e-6;
                fg = fg.add(
                    Circle::new()
                        .set("class", if loaded { "contact loaded" } else { "contact" })
                        .set("cx", r(to(p, fi).0))
                        .set("cy", r(to(p, fi).1))
                        .set("r", 0.8)
                        .set("fill", if loaded { "#000" } else { "white" })
                        .set("stroke", "#000")
                        .set("stroke-width", 0.25),
                );
            }
            // The system Cg.
            let c = to(smp.cg_m, fi);
            fg = fg.add(
                Circle::new()
                    .set("cx", r(c.0))
                    .set("cy", r(c.1))
                    .set("r", 0.9)
                    .set("fill", "white")
                    .set("stroke", CG)
                    .set("stroke-width", 0.3),
            );
            // Under each pose, its time.
            fg = fg.add(
                text(to(smp.toe_xz_m, fi).0 - 3.0, base_y + 4.0, 2.2, format!("{:.0} ms", smp.t_s * 1e3))
                    .set("class", "frame-time"),
            );
            g = g.add(fg);
        }
        // The last frame: the Cg path up to it, and the lift-off velocity.
        let last = ts.len().saturating_sub(1);
        let mut path = PathText::new();
        for (kk, p) in jj.samples.iter().enumerate() {
            let q = to(p.cg_m, last);
            path = if kk == 0 { path.move_to((r(q.0), r(q.1))) } else { path.line_to((r(q.0), r(q.1))) };
        }
        g = g.add(
            Path::new()
                .set("d", path)
                .set("fill", "none")
                .set("stroke", CG)
                .set("stroke-width", 0.25)
                .set("stroke-dasharray", "0.8 0.5"),
        );
        if jj.ending == Ending::LiftOff {
            let smp = at(&jj.samples, *ts.last().unwrap_or(&0.0));
            let c = to(smp.cg_m, last);
            let v = jj.v_mps;
            let tip = (c.0 + v.x * ARROW_MM_PER_MPS, c.1 - v.y * ARROW_MM_PER_MPS);
            let colour = if s.ghost { GEAR } else { CG };
            let label = format!("{:.2} m/s at {:.1}°", jj.speed_mps(), jj.angle_deg());
            // Right of the tip, or left of it where the page ends.
            let t = if tip.0 + 2.0 + 1.5 * label.chars().count() as f64 > w_mm - 2.0 {
                text(tip.0 - 1.5, tip.1 + 1.0, 2.5, label).set("text-anchor", "end")
            } else {
                text(tip.0 + 1.5, tip.1 + 1.0, 2.5, label)
            };
            g = g
                .add(arrow(c, tip, colour, 0.45, 2.4).set("class", "arrow velocity"))
                .add(t.set("fill", colour));
            // The toe-flat estimate's direction (massed, the same model), dashed.
            if let Some(e) = s.estimate {
                let a = e.angle_deg.to_radians();
                let len = e.v_plus_mps * ARROW_MM_PER_MPS;
                let tip2 = (c.0 + a.cos() * len, c.1 - a.sin() * len);
                g = g
                    .add(
                        arrow(c, tip2, colour, 0.3, 2.0)
                            .set("class", "arrow estimate")
                            .set("stroke-dasharray", "1.2 0.8")
                            .set("opacity", 0.6),
                    )
                    .add(
                        text(
                            tip2.0 - 2.0,
                            tip2.1 - 2.0,
                            2.2,
                            format!("toe-flat estimate {:.1}°", e.angle_deg),
                        )
                        .set("text-anchor", "end")
                        .set("fill", "#555"),
                    );
            }
        }
        body = body.add(g);
        y_top += strip_h + 10.0;
    }
    // The time bar: the ramp from the first snapshot to lift-off, ticks in ms.
    let (bx0, bx1, by) = (m + 40.0, (w_mm - m - 40.0).max(m + 80.0), y_top - 2.0);
    let mut bar = Group::new()
        .set("id", "time-bar")
        .add(text(m, by + 3.0, 2.6, "time (ms)").set("class", "axis-title"));
    let nb = 60;
    for i in 0..nb {
        let u = RAMP_TOP * (i as f64 + 0.5) / nb as f64;
        bar = bar.add(
            Rectangle::new()
                .set("x", r(bx0 + (bx1 - bx0) * i as f64 / nb as f64))
                .set("y", r(by))
                .set("width", r((bx1 - bx0) / nb as f64 + 0.05))
                .set("height", 3.5)
                .set("fill", time_ramp(u)),
        );
    }
    let t_ms = (t_start_all * 1e3, t_end_all * 1e3);
    let tk = crate::plot::ticks(t_ms.0, t_ms.1, 6);
    for t in &tk {
        let x = bx0 + (bx1 - bx0) * (t - t_ms.0) / (t_ms.1 - t_ms.0).max(1e-9);
        bar = bar.add(line((x, by + 3.5), (x, by + 4.7), "#000", 0.2)).add(text(
            x - 1.5,
            by + 7.5,
            2.2,
            format!("{t:.0}"),
        ));
    }
    body = body.add(bar);
    Some((body, by, w_mm, denom))
}

/// A page that says only why there is no drawing.
fn note_page(width_mm: f64, message: impl Into<String>) -> String {
    finish(document(width_mm, 20.0).add(text(5.0, 12.0, 4.0, message.into())))
}

/// `jump.svg`.
pub fn jump(an: &Analysis) -> String {
    let d = &an.design;
    let run = match &an.jump.linkage_massed {
        Ok(run) => run,
        Err(e) => {
            return note_page(160.0, format!("no simulated take-off: {e}"));
        }
    };
    let j = &run.jump;
    if j.samples.is_empty() {
        return note_page(120.0, "no samples");
    }
    // What a run's strip spans: to lift-off, or to where a part met the ground.
    let span = |j: &crate::jump::Jump| match &j.grounded {
        Some(g) => format!("until {} meets the ground (no lift-off)", g.part),
        None => "take-off from the release to lift-off".to_string(),
    };
    let mut strips = vec![Strip {
        title: format!("linkage, every part's mass: {}", span(j)),
        model: Model::Linkage(&an.linkage),
        parts: &an.takeoff.layout,
        jump: j,
        ghost: false,
        estimate: an.takeoff.linkage_massed.as_ref(),
    }];
    if let Ok(g) = &an.jump.gear_massed
        && !g.jump.samples.is_empty()
    {
        strips.push(Strip {
            title: format!("gear model, every segment's mass (ghosted): {}", span(&g.jump)),
            model: Model::Gear,
            parts: &an.takeoff.gear_layout,
            jump: &g.jump,
            ghost: true,
            estimate: an.takeoff.gear_massed.as_ref(),
        });
    }
    let Some((mut body, by, w_mm, denom)) = chronophotograph(d, &strips) else {
        return note_page(120.0, "no pose to draw");
    };
    let m = MARGIN_MM;
    let mut y = by + 14.0;
    // The key to the marks.
    for (kk, line_text) in [
        "open dots: heel and toe tip; filled: on the ground; open circle: the system Cg, dashed its path",
        "arrow: the lift-off velocity; dashed arrow: the toe-flat estimate's direction (massed)",
    ]
    .iter()
    .enumerate()
    {
        body = body.add(text(m, y + 4.0 * kk as f64, 2.4, *line_text).set("class", "key"));
    }
    y += 12.0;
    // Speed and contact forces against time, the contact phases shaded.
    let samples = &j.samples;
    let ts: Vec<f64> = samples.iter().map(|s| s.t_s * 1e3).collect();
    let series = |f: fn(&Sample) -> f64| samples.iter().map(f).collect::<Vec<f64>>();
    let mut speed = vec![("linkage".to_string(), series(|s| s.cg_v_mps.norm()))];
    if let Some(g) = strips.get(1) {
        // The gear model's speed on the linkage's time axis (NaN beyond its run).
        let gs = &g.jump.samples;
        let v: Vec<f64> = samples
            .iter()
            .map(|s| {
                if s.t_s > gs.last().map_or(0.0, |x| x.t_s) || s.t_s < gs[0].t_s {
                    f64::NAN
                } else {
                    at(gs, s.t_s).cg_v_mps.norm()
                }
            })
            .collect();
        speed.push(("gear model".to_string(), v));
    }
    let phases = bands(j);
    let panels = [
        crate::plot::Panel {
            title: "system Cg speed (m/s)".into(),
            series: speed,
            colours: vec![None, Some(GEAR)],
            bands: phases.clone(),
            ..Default::default()
        },
        crate::plot::Panel {
            title: "contact forces, linkage (N)".into(),
            series: vec![
                ("heel normal".into(), series(|s| s.forces.heel_n)),
                ("heel tangential".into(), series(|s| s.forces.heel_t)),
                ("toe tip normal".into(), series(|s| s.forces.tip_n)),
                ("toe tip tangential".into(), series(|s| s.forces.tip_t)),
            ],
            bands: phases,
            ..Default::default()
        },
    ];
    let t_lo = ts.first().copied().unwrap_or(0.0);
    let t_hi = ts.last().copied().unwrap_or(1.0);
    let pw = w_mm.clamp(180.0, 230.0);
    let (pg, ph) = crate::plot::panels(
        &ts,
        (t_lo, t_hi),
        "time from the release of the hip (ms)",
        &panels,
        pw,
        y + 6.0,
        45.0,
    );
    let h_mm = y + 6.0 + ph + 6.0;
    // The poses after the release are equally spaced; a run that ends in the hold has
    // only its first and its last.
    let t_end_s = j.samples.last().map_or(0.0, |s| s.t_s);
    let spacing = if t_end_s > 0.0 {
        format!("{:.0} ms between poses", t_end_s * 1e3 / (FRAMES - 1) as f64)
    } else {
        "the run ends in the hold".to_string()
    };
    let title = format!(
        "{}: simulated take-off (hold {:.3} s, friction {:.2}), chronophotograph at 1:{denom:.0}, {spacing}",
        d.name,
        run.solved_delay_s.unwrap_or(j.delay_s),
        d.jump.friction,
    );
    finish(document(w_mm, h_mm).add(text(m, 10.0, 3.2, title)).add(body).add(pg))
}

/// `landing.svg`: the simulated landing as a chronophotograph, from touch-down to its end
/// (a rebound's lift-off, the body on the ground, or settled), then the ground's force and
/// the hip angle against time with the contact phases shaded (docs/landing.md).
pub fn landing(an: &Analysis) -> String {
    let d = &an.design;
    let l = match &an.jump.landing {
        Ok(l) if !l.run.samples.is_empty() => l,
        Ok(_) => return note_page(120.0, "no samples"),
        Err(e) => {
            return note_page(160.0, format!("no simulated landing: {e}"));
        }
    };
    let j = &l.run;
    let ending = match j.ending {
        Ending::LiftOff => "to the rebound's lift-off",
        Ending::Fell => "until the body meets the ground",
        Ending::Timeout => "over 0.5 s: it settles",
        Ending::Failed => "until the simulation stopped",
    };
    let strips = [Strip {
        title: format!("linkage, every part's mass: landing from touch-down {ending}"),
        model: Model::Linkage(&an.linkage),
        parts: &an.takeoff.layout,
        jump: j,
        ghost: false,
        estimate: None,
    }];
    let Some((mut body, by, w_mm, denom)) = chronophotograph(d, &strips) else {
        return note_page(120.0, "no pose to draw");
    };
    let m = MARGIN_MM;
    let mut y = by + 14.0;
    let lines = [
        "open dots: heel and toe tip; filled: on the ground; open circle: the system Cg, dashed its path"
            .to_string(),
        "arrow: the rebound's velocity".to_string(),
        format!(
            "peak ground force {:.1} N = {:.2} × weight; touch-down takes an impulse of {:.3} N·s; the spring holds {:.2} J at most; the landing takes {:.2} J",
            l.peak_ground_force_n,
            l.peak_ground_force_n / l.weight_n,
            l.touchdown_impulse_ns,
            l.energy_spring_j,
            l.energy_lost_j
        ),
    ];
    for (kk, line_text) in lines.iter().enumerate() {
        body = body.add(text(m, y + 4.0 * kk as f64, 2.4, line_text.clone()).set("class", "key"));
    }
    y += 16.0;
    let samples = &j.samples;
    let ts: Vec<f64> = samples.iter().map(|s| s.t_s * 1e3).collect();
    let series = |f: &dyn Fn(&Sample) -> f64| samples.iter().map(f).collect::<Vec<f64>>();
    let phases = bands(j);
    let (hc, he) = (d.gear.crouch.hip_rad.to_degrees(), d.gear.extended.hip_rad.to_degrees());
    let panels = [
        crate::plot::Panel {
            title: "ground force, linkage (N)".into(),
            series: vec![
                ("normal, heel + toe tip".into(), series(&|s| s.forces.heel_n + s.forces.tip_n)),
                ("tangential, heel + toe tip".into(), series(&|s| s.forces.heel_t + s.forces.tip_t)),
            ],
            bounds: Some((vec![l.weight_n], "the robot's weight".into())),
            bands: phases.clone(),
            ..Default::default()
        },
        crate::plot::Panel {
            title: "hip angle (°)".into(),
            series: vec![("hip".into(), series(&|s| s.hip_rad.to_degrees()))],
            bounds: Some((vec![hc, he], "the stops: crouch and extended".into())),
            bands: phases,
            ..Default::default()
        },
    ];
    let t_lo = ts.first().copied().unwrap_or(0.0);
    let t_hi = ts.last().copied().unwrap_or(1.0);
    let pw = w_mm.clamp(180.0, 230.0);
    let (pg, ph) =
        crate::plot::panels(&ts, (t_lo, t_hi), "time from touch-down (ms)", &panels, pw, y + 6.0, 45.0);
    let h_mm = y + 6.0 + ph + 6.0;
    let title = format!(
        "{}: simulated landing from {:.2} m (pitch {:.1}°, {:.2} m/s forward), chronophotograph at 1:{denom:.0}",
        d.name,
        l.drop_height_m,
        l.pitch_rad.to_degrees(),
        l.forward_speed_mps,
    );
    finish(document(w_mm, h_mm).add(text(m, 10.0, 3.2, title)).add(body).add(pg))
}
