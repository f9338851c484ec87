//! The landing, simulated (docs/landing.md): the robot falls with its leg at the extended
//! stop, the toe meets the ground, and the spring takes the energy as the hip flexes.
//!
//! **Model.** The take-off's ([`super`]): the same planar rigid bodies, contacts, friction
//! and integrator. At first contact the robot moves as one rigid body at
//! (`forward_speed_mps`, −√(2 g `drop_height_m`)) with the toe at `pitch_deg`: the state
//! a fall from rest gives, since gravity alone turns no joint. Touch-down is a plastic
//! impact at the points that meet the ground. Both of the hip's stops are unilateral
//! limits with plastic impacts: the extended stop (where the fall starts, and where a
//! rebound ends the stroke) and the crouch stop; each lets go where its force would pull.
//!
//! **Ending.** Lift-off again (a rebound: its speed and the height its Cg rises), the body
//! meeting the ground, or [`LANDING_TIME_S`] on the ground (it settles).
//!
//! Entry point: [`land`].

use super::*;

/// Longest simulated time after touch-down, s.
pub const LANDING_TIME_S: f64 = 0.5;
/// The toe's pitch beyond which the landing tips over, rad (30°).
pub const TIP_RAD: f64 = std::f64::consts::PI / 6.0;
/// Spacing of the landing's samples, s.
pub const LANDING_SAMPLE_S: f64 = 0.2e-3;

/// Which way a landing tips, if it does.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Tips {
    /// It does not: the toe stays within [`TIP_RAD`] of flat and the body off the ground.
    No,
    /// Forward (the toe pitches nose down, or the body falls ahead of the toe).
    Forward,
    /// Back.
    Back,
}

impl Tips {
    /// Its name in the outputs.
    pub fn name(self) -> &'static str {
        match self {
            Tips::No => "no",
            Tips::Forward => "forward",
            Tips::Back => "back",
        }
    }
}

/// The simulated landing.
#[derive(Debug, Clone, PartialEq)]
pub struct Landing {
    /// The drop, m.
    pub drop_height_m: f64,
    /// The toe's pitch at touch-down, rad.
    pub pitch_rad: f64,
    /// Forward speed at touch-down, m/s.
    pub forward_speed_mps: f64,
    /// The time series, phases and ending (times from touch-down).
    pub run: Jump,
    /// The state at first contact, before the touch-down impact: q = (θ_hip, x, z, β).
    pub start_q: [f64; 4],
    /// Its rates q̇.
    pub start_qd: [f64; 4],
    /// The ground's impulse at touch-down, N·s (its magnitude).
    pub touchdown_impulse_ns: f64,
    /// Peak ground force after touch-down (the sum over both points; impacts are given as
    /// impulses), N.
    pub peak_ground_force_n: f64,
    /// When, s from touch-down.
    pub peak_at_s: f64,
    /// The robot's weight, N.
    pub weight_n: f64,
    /// The hip's deepest angle (toward the crouch), rad.
    pub deepest_hip_rad: f64,
    /// The crouch stop's impact, when the hip reaches it.
    pub crouch_impact: Option<StopImpact>,
    /// Which way it tips.
    pub tips: Tips,
    /// Upward speed of the whole robot's Cg at a rebound's lift-off, m/s (0: it settles).
    pub rebound_mps: f64,
    /// The height the Cg rises after that lift-off, m.
    pub rebound_height_m: f64,
    /// The most energy the spring holds, J.
    pub energy_spring_j: f64,
    /// The energy the landing takes: its impacts' and its slipping contacts' friction
    /// (the energy at touch-down less the energy at the end), J.
    pub energy_lost_j: f64,
    /// Of that, what the plastic impacts take (touch-down, the stops, touch-downs after), J.
    pub energy_impacts_j: f64,
    /// Total mechanical energy at touch-down, before its impact, J.
    pub energy_start_j: f64,
    /// Total mechanical energy at the end, J.
    pub energy_end_j: f64,
}

fn total_energy(dy: &Dynamics, y: &State) -> f64 {
    let (k, p) = dy.energy(y);
    k + p
}

/// Simulates the landing of a massed model (see the module doc).
pub fn land(
    design: &Design,
    table: &Table,
    settings: &crate::design::LandingSettings,
) -> Result<Landing, JumpError> {
    let spring = table.spring_nm_per_rad.ok_or(JumpError::NoSpring)?;
    let g = &design.gear;
    let (hc, he) = (g.crouch.hip_rad, g.extended.hip_rad);
    let sim = Settings::of(design);
    let dy = Dynamics {
        table,
        spring,
        hip_rest: he,
        hip_stop: he,
        stop_sign: if hc > he { 1.0 } else { -1.0 },
        points: [Vector2::new(-design.segments.heel_m, 0.0), Vector2::new(design.segments.toe_m, 0.0)],
        r: sim.contact_radius_m,
        outline_lift_m: design.fabrication.link_width_m / 2.0 - sim.contact_radius_m,
        mu: sim.friction,
        tolerances: sim.tolerances,
        event_time_s: sim.event_time_s,
        crouch_stop: Some(hc),
    };
    let beta = settings.pitch_rad;
    let turn = Turn::of(beta);
    let low = (0..2).map(|k| dy.rc(&turn, k).y).fold(f64::INFINITY, f64::min);
    let q0 = [he, 0.0, dy.r - low, beta];
    let vz = -(2.0 * G_MPS2 * settings.drop_height_m).sqrt();
    let v0 = [0.0, settings.forward_speed_mps, vz, 0.0];
    let mut y = join(&q0, &v0);
    let start = (q0, v0);
    let energy_start_j = total_energy(&dy, &y);
    let mut run = Jump {
        delay_s: 0.0,
        ending: Ending::Timeout,
        liftoff_s: f64::NAN,
        v_mps: Vector2::zeros(),
        omega_radps: 0.0,
        hip_at_liftoff_rad: f64::NAN,
        tilt_at_release_rad: beta,
        dynamically_stable: false,
        max_friction_ratio: 0.0,
        slips: false,
        phases: vec![("touch-down".into(), 0.0)],
        contacts: vec![],
        samples: vec![],
        reached_stop: false,
        v_body_at_stop_mps: None,
        failure: None,
        stop_impact: None,
        grounded: None,
    };
    let mut lost = 0.0;
    let mut crouch_impact = None;
    // Touch-down: the hip free, or held at its stop if the impact would open it further.
    let (_, v_before) = system_cg(table, &y);
    let mut hip = Hip::Free;
    let mut after = impact(&dy, &y, hip, false);
    if dy.stop_sign * after[4] < 0.0 {
        hip = Hip::Stopped;
        after = impact(&dy, &y, hip, false);
    }
    let (_, v_after) = system_cg(table, &after);
    let touchdown_impulse_ns = (table.mass_kg * (v_after - v_before)).norm();
    let e_before = total_energy(&dy, &y);
    y = after;
    lost += e_before - total_energy(&dy, &y);
    let Some(mut mode) = choose_mode(&dy, &y, hip, false) else {
        run.ending = Ending::Failed;
        run.failure = Some("no contact mode is consistent at touch-down".into());
        let tally =
            Tally { start, touchdown_impulse_ns, impacts_j: lost, energy_start_j, crouch_impact: None };
        return Ok(finish(design, &dy, run, settings, tally, &y));
    };
    run.contacts.push((mode.label().to_string(), 0.0));
    let mut tau = 0.0;
    let mut next_sample = 0.0;
    let mut switches = 0usize;
    loop {
        switches += 1;
        if switches > 2000 {
            run.ending = Ending::Failed;
            run.failure = Some("the contact mode changed over 2000 times (chatter)".into());
            break;
        }
        let log = RefCell::new(EventLog::default());
        {
            let mut l = log.borrow_mut();
            l.last = dy.events(&y, &mode, false).iter().map(|(v, _)| (*v, *v > ARM)).collect();
            l.last_t = tau;
        }
        let seg = Segment::new(&dy, mode, false, &log);
        let mut st = stepper(seg, tau, LANDING_TIME_S, y);
        let mut cont = ContinuousOutputModel::default();
        if let Err(e) = st.integrate_with_continuous_output_model(&mut cont) {
            run.ending = Ending::Failed;
            run.failure =
                Some(format!("the integrator stopped at t = {tau:.4} s ({e}) in mode {}", mode.label()));
            break;
        }
        let hit = log.borrow().hit;
        let (t_stop, event) = match hit {
            None => (LANDING_TIME_S, None),
            Some((a, b)) => locate(&dy, &cont, &mode, false, &y, a, b),
        };
        while next_sample <= t_stop {
            if let Some(s) = dense(&cont, next_sample.max(tau)) {
                push_sample(&dy, &mut run, &s, next_sample, &mode, false);
            }
            next_sample += LANDING_SAMPLE_S;
        }
        let Some(y_end) = dense(&cont, t_stop).or(st.y_out().last().copied()) else {
            run.ending = Ending::Failed;
            break;
        };
        y = y_end;
        tau = t_stop;
        // The body pitched past the limit: it tips.
        if y[3].abs() > 2.0 * TIP_RAD {
            run.ending = Ending::Fell;
            break;
        }
        match event {
            None => {
                run.ending = Ending::Timeout;
                break;
            }
            Some(Event::Fell) => {
                run.ending = Ending::Fell;
                run.grounded = Some(table.grounded(&y, tau));
                break;
            }
            Some(Event::Stop) => {
                hip = Hip::Stopped;
                run.phases.push(("extended stop".into(), tau));
                let e0 = total_energy(&dy, &y);
                y = impact(&dy, &y, hip, false);
                lost += e0 - total_energy(&dy, &y);
            }
            Some(Event::CrouchStop) => {
                hip = Hip::Crouched;
                run.phases.push(("crouch stop".into(), tau));
                let before = y;
                let e0 = total_energy(&dy, &y);
                y = impact(&dy, &y, hip, false);
                lost += e0 - total_energy(&dy, &y);
                if crouch_impact.is_none() {
                    let (q, qd_before) = split(&before);
                    crouch_impact =
                        Some(StopImpact { t_s: tau, in_flight: false, q, qd_before, qd_after: split(&y).1 });
                }
            }
            Some(Event::Unstop) => {
                hip = Hip::Free;
            }
            Some(Event::Touchdown(_)) => {
                let e0 = total_energy(&dy, &y);
                y = impact(&dy, &y, hip, false);
                lost += e0 - total_energy(&dy, &y);
            }
            Some(_) => {}
        }
        let before = mode;
        mode = match next_mode(&dy, &mut y, hip, false, event.map(|e| (&before, e))) {
            Some(m) => m,
            None => {
                run.ending = Ending::Failed;
                break;
            }
        };
        if mode.contacts.iter().any(|c| matches!(c, Contact::Slide(_))) {
            run.slips = true;
        }
        if mode.contacts != before.contacts {
            run.contacts.push((mode.label().to_string(), tau));
        }
        if !mode.on_ground() {
            run.phases.push(("lift-off".into(), tau));
            let (_, v) = system_cg(table, &y);
            run.v_mps = v;
            run.liftoff_s = tau;
            run.hip_at_liftoff_rad = y[0];
            run.ending = Ending::LiftOff;
            push_sample(&dy, &mut run, &y, tau, &mode, false);
            break;
        }
    }
    let tally = Tally { start, touchdown_impulse_ns, impacts_j: lost, energy_start_j, crouch_impact };
    Ok(finish(design, &dy, run, settings, tally, &y))
}

/// What the landing's loop counted on the way.
struct Tally {
    start: ([f64; 4], [f64; 4]),
    touchdown_impulse_ns: f64,
    impacts_j: f64,
    energy_start_j: f64,
    crouch_impact: Option<StopImpact>,
}

/// The landing's figures from its run and its tally; `y` the state at the end.
fn finish(
    design: &Design,
    dy: &Dynamics,
    run: Jump,
    settings: &crate::design::LandingSettings,
    tally: Tally,
    y: &State,
) -> Landing {
    let Tally { start, touchdown_impulse_ns, impacts_j: lost, energy_start_j, crouch_impact } = tally;
    let he = design.gear.extended.hip_rad;
    let (mut peak, mut peak_at) = (0.0_f64, 0.0);
    let mut deepest = he;
    let mut spring_j = 0.0_f64;
    let mut max_pitch = 0.0_f64;
    for s in &run.samples {
        let n = s.forces.heel_n + s.forces.tip_n;
        if n > peak {
            (peak, peak_at) = (n, s.t_s);
        }
        if dy.stop_sign * (s.hip_rad - deepest) > 0.0 {
            deepest = s.hip_rad;
        }
        spring_j = spring_j.max(0.5 * dy.spring * (s.hip_rad - he).powi(2));
        if s.tilt_rad.abs() > max_pitch.abs() {
            max_pitch = s.tilt_rad;
        }
    }
    // A link that comes down onto the ground ends the landing without the leg tipping;
    // the body coming down (or the toe pitched past the limit) is a fall.
    let link_down = run.grounded.as_ref().is_some_and(|g| g.part != "body");
    let fell = run.ending == Ending::Fell && !link_down;
    let tips = if max_pitch.abs() > TIP_RAD || fell {
        let sign = if fell && max_pitch.abs() <= TIP_RAD {
            // The body came down beside the toe: which side its Cg is on.
            let cg = run.samples.last().map_or(0.0, |s| s.cg_m.x - s.toe_xz_m.x);
            -cg
        } else {
            max_pitch
        };
        if sign < 0.0 { Tips::Forward } else { Tips::Back }
    } else {
        Tips::No
    };
    let (rebound_mps, rebound_height_m) = if run.ending == Ending::LiftOff && run.v_mps.y > 0.0 {
        (run.v_mps.y, run.v_mps.y.powi(2) / (2.0 * G_MPS2))
    } else {
        (0.0, 0.0)
    };
    Landing {
        drop_height_m: settings.drop_height_m,
        pitch_rad: settings.pitch_rad,
        forward_speed_mps: settings.forward_speed_mps,
        start_q: start.0,
        start_qd: start.1,
        touchdown_impulse_ns,
        peak_ground_force_n: peak,
        peak_at_s: peak_at,
        weight_n: dy.table.mass_kg * G_MPS2,
        deepest_hip_rad: deepest,
        crouch_impact,
        tips,
        rebound_mps,
        rebound_height_m,
        energy_spring_j: spring_j,
        energy_lost_j: energy_start_j - total_energy(dy, y),
        energy_impacts_j: lost,
        energy_start_j,
        energy_end_j: total_energy(dy, y),
        run,
    }
}
