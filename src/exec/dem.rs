//! The explicit DEM as an [`Executor`] (documented in the [`exec`](super) module docs, "DEM").

use std::time::Instant;

use super::Executor;
use super::measure::{BondBreak, ContactForces, DemRun, Measurements, Observer, Sample, StopReason, WallSample};
use super::protocol::{CHECK_EVERY, Drive, Protocol, ramp_fraction};
use crate::cases::Method;
use crate::dynamics::{DemParams, Simulation};
use crate::error::Result;
use crate::model::Model;

/// The explicit DEM ([`crate::dynamics`]) as an [`Executor`]: the protocol's drives run in time
/// with these solver settings (see the [`exec`](super) module docs).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Dem {
    /// Time step, damping, contact search and kernel settings (and, until they move into the
    /// model, the densities).
    pub params: DemParams,
}

impl Dem {
    /// The DEM with `params`.
    pub fn new(params: DemParams) -> Self {
        Dem { params }
    }

    /// [`Executor::run`], returning the solver's final state as well (digests, tests).
    pub fn run_with_state(
        &self,
        model: &Model,
        protocol: &Protocol,
        observer: &mut dyn Observer,
    ) -> Result<(Measurements, Simulation)> {
        run_dem(model, protocol, &self.params, observer)
    }
}

impl Executor for Dem {
    fn name(&self) -> String {
        "hcpdem DEM".into()
    }
    fn method(&self) -> Method {
        Method::Dynamic
    }
    fn run(&self, model: &Model, protocol: &Protocol, observer: &mut dyn Observer) -> Result<Measurements> {
        Ok(self.run_with_state(model, protocol, observer)?.0)
    }
}

/// The gauge's load, N: `−Σ_w F_w·d` over the gauge walls (positive when the specimen resists,
/// spec/conventions.md).
pub(super) fn gauge_load(protocol: &Protocol, force: impl Fn(usize) -> [f64; 2]) -> f64 {
    let d = protocol.gauge.direction;
    let mut sum = 0.0;
    for &w in &protocol.gauge.walls {
        let f = force(w as usize);
        sum += f[0] * d[0] + f[1] * d[1];
    }
    -sum
}

/// The gauge's displacement, m: the mean of `Δp_w·d` over the gauge walls.
pub(super) fn gauge_displacement(protocol: &Protocol, disp: impl Fn(usize) -> [f64; 2]) -> f64 {
    let d = protocol.gauge.direction;
    let mut sum = 0.0;
    for &w in &protocol.gauge.walls {
        let u = disp(w as usize);
        sum += u[0] * d[0] + u[1] * d[1];
    }
    sum / protocol.gauge.walls.len() as f64
}

fn dem_walls(sim: &Simulation) -> Vec<WallSample> {
    sim.walls()
        .iter()
        .map(|w| WallSample {
            displacement_m: [w.point_m[0] - w.initial_point_m[0], w.point_m[1] - w.initial_point_m[1]],
            velocity_m_per_s: w.velocity_m_per_s,
            force_n: w.force_n,
        })
        .collect()
}

fn dem_contacts(sim: &Simulation) -> ContactForces {
    let contacts = sim.contacts();
    let n = contacts.len();
    let mut c = ContactForces {
        i: Vec::with_capacity(n),
        j: Vec::with_capacity(n),
        origin: Vec::with_capacity(n),
        fn_n: Vec::with_capacity(n),
        fs_n: Vec::with_capacity(n),
        bonded: Vec::with_capacity(n),
    };
    for k in &contacts {
        c.i.push(k.i);
        c.j.push(k.j);
        c.origin.push(k.origin);
        c.fn_n.push(k.state.fn_n);
        c.fs_n.push(k.state.fs_n);
        c.bonded.push(k.state.bonded);
    }
    c
}

/// Run `protocol` on `model` with the explicit DEM. Returns the measurements and the final solver
/// state.
fn run_dem(
    model: &Model,
    protocol: &Protocol,
    params: &DemParams,
    observer: &mut dyn Observer,
) -> Result<(Measurements, Simulation)> {
    protocol.check(model)?;
    // resources before they are spent: memory, force scales, and the ramps against the budget
    let (nb, nc) = (model.balls.len() as u64, model.contacts.len() as u64);
    crate::budget::check_memory(
        "the DEM simulation",
        crate::budget::simulation_bytes(nb, nc),
        "the model size (balls and contacts)",
    )?;
    let reach: Vec<[f64; 2]> = protocol
        .drives
        .iter()
        .map(|d| match d {
            Drive::Ramp { displacement_m, .. } => *displacement_m,
            _ => [0.0, 0.0],
        })
        .collect();
    crate::budget::check_force_scales(model, &reach)?;
    let mut sim = Simulation::new(model, params)?;
    let mut ramps: Vec<(usize, [f64; 2], u64)> = Vec::new();
    for (w, drive) in protocol.drives.iter().enumerate() {
        match drive {
            Drive::Fixed => {}
            Drive::Ramp { displacement_m, duration } => ramps.push((w, *displacement_m, duration.steps(sim.dt_s()))),
            Drive::Velocity { velocity_m_per_s } => sim.set_wall_velocity(w, *velocity_m_per_s)?,
            Drive::Servo(s) => sim.set_servo(w, *s)?,
        }
    }
    let servo = protocol.servo();
    let settle_from = ramps.iter().map(|r| r.2).max().unwrap_or(0);
    let term = protocol.termination;
    if let Some((w, _, steps)) = ramps.iter().max_by_key(|r| r.2) {
        crate::budget::check_steps(
            &format!("the ramp of wall '{}' (dt = {:.4e} s)", model.walls[*w].name, sim.dt_s()),
            *steps as f64,
            term.max_steps,
            "max_steps",
            "raise the step budget, shorten the ramp, or use a larger time step",
        )?;
    }
    let mut every = protocol.sampling.every(sim.dt_s());
    // the step budget, and the sample interval, are in steps of the initial time step; when the
    // solver reduces its step (new contacts stiffened the assembly, see `Simulation::dt_s`), the
    // remaining budget and the interval are stretched by the ratio, so that they still cover the
    // same simulated time (checked arithmetic: a budget that no longer fits `u64` is `u64::MAX`)
    let mut budget = term.max_steps;
    let mut dt_now = sim.dt_s();
    let load_of = |sim: &Simulation| gauge_load(protocol, |w| sim.walls()[w].force_n);
    let disp_of = |sim: &Simulation| {
        gauge_displacement(protocol, |w| {
            let wall = &sim.walls()[w];
            [wall.point_m[0] - wall.initial_point_m[0], wall.point_m[1] - wall.initial_point_m[1]]
        })
    };
    let (mut peak, mut peak_step, mut peak_disp) = (f64::NEG_INFINITY, 0u64, 0.0);
    let mut ratio = f64::INFINITY;
    let mut reached: Option<u64> = None;
    let mut breaks: Vec<BondBreak> = Vec::new();
    let mut ejections = Vec::new();
    // the post-peak stop's window of (gauge displacement, load), per step
    let mut window: std::collections::VecDeque<(f64, f64)> = std::collections::VecDeque::new();
    let (mut window_sum, mut window_full) = (0.0, false);
    let mut history: Vec<Sample> = Vec::new();
    let mut stop = StopReason::MaxSteps;
    let started = Instant::now();
    while sim.counters().steps < budget {
        let n = sim.counters().steps;
        for &(w, d, steps) in &ramps {
            let f = ramp_fraction(n + 1, steps);
            sim.set_wall_displacement(w, [d[0] * f, d[1] * f])?;
        }
        sim.step()?;
        if sim.dt_s() != dt_now {
            let stretch = dt_now / sim.dt_s();
            let remaining = (budget - n) as f64 * stretch;
            budget = n.saturating_add(if remaining < u64::MAX as f64 { remaining.ceil() as u64 } else { u64::MAX });
            every = ((every as f64 * stretch).round() as u64).max(1);
            dt_now = sim.dt_s();
        }
        let load = load_of(&sim);
        let disp = disp_of(&sim);
        if load > peak {
            (peak, peak_step, peak_disp) = (load, sim.counters().steps, disp);
        }
        if !sim.ejections().is_empty() {
            ejections.append(&mut sim.take_ejections());
        }
        if !sim.breaks().is_empty() {
            for b in sim.take_breaks() {
                let e = BondBreak {
                    step: b.step,
                    time_s: Some(sim.time_s()),
                    contact: b.origin,
                    i: b.i,
                    j: b.j,
                    groups: [model.balls.group[b.i as usize], model.balls.group[b.j as usize]],
                    mode: b.mode,
                    fn_n: b.fn_n,
                    fs_n: b.fs_n,
                    load_n: load,
                    displacement_m: disp,
                };
                observer.bond_break(&e);
                breaks.push(e);
            }
        }
        let done = sim.counters().steps;
        let within = match servo {
            Some((_, s)) => {
                // the servo's stress is the gauge load over its area (compression positive)
                let sigma = load / s.area_m2;
                let ok = (sigma - s.target_stress_pa).abs()
                    <= term.servo_tolerance.unwrap_or(0.0) * s.target_stress_pa.abs();
                if ok && reached.is_none() {
                    reached = Some(done);
                }
                ok
            }
            None => true,
        };
        let mut stopping = false;
        if let Some(target) = term.equilibrium_ratio
            && done >= settle_from
            && (done - settle_from) % CHECK_EVERY == 0
        {
            ratio = sim.balance().ratio;
            if within && ratio < target {
                (stop, stopping) = (StopReason::Equilibrium, true);
            }
        }
        if !stopping && term.first_break && !breaks.is_empty() {
            (stop, stopping) = (StopReason::FirstBreak, true);
        }
        if let Some(f) = term.post_peak_fraction {
            // the load averaged over the last `post_peak_hold_m` of gauge travel (the current
            // step's load when the hold is 0)
            let mean = if term.post_peak_hold_m > 0.0 {
                window.push_back((disp, load));
                window_sum += load;
                while let Some(&(d0, l0)) = window.front()
                    && disp - d0 > term.post_peak_hold_m
                {
                    window.pop_front();
                    window_sum -= l0;
                    window_full = true;
                }
                window_full.then(|| window_sum / window.len() as f64)
            } else {
                Some(load)
            };
            if !stopping
                && !breaks.is_empty()
                && let Some(mean) = mean
                && mean < f * peak
            {
                (stop, stopping) = (StopReason::PostPeak, true);
            }
        }
        if !stopping
            && let Some(limit) = term.displacement_limit_m
            && disp >= limit
        {
            (stop, stopping) = (StopReason::DisplacementLimit, true);
        }
        if done % every == 0 || stopping {
            if sim.track_energy() {
                sim.update_strain_energy();
                sim.check_energy()?;
            }
            let fraction = fraction_done(protocol, done, settle_from, ratio, load, peak, disp, reached, &breaks);
            let s = sample(&sim, load, disp, ratio);
            observer.sample(&s, fraction);
            history.push(s);
        }
        if stopping {
            break;
        }
    }
    sim.update_strain_energy();
    let wall_s = started.elapsed().as_secs_f64();
    let steps = sim.counters().steps;
    let hold_from = if servo.is_some() { reached.unwrap_or(steps) } else { settle_from };
    let load = load_of(&sim);
    let disp = disp_of(&sim);
    let m = Measurements {
        solver: "dem",
        stop,
        steps,
        time_s: sim.time_s(),
        walls: dem_walls(&sim),
        load_n: load,
        displacement_m: disp,
        peak_load_n: peak,
        peak_step,
        peak_displacement_m: peak_disp,
        final_ratio: ratio,
        history,
        breaks,
        ejections,
        contacts: dem_contacts(&sim),
        energy: sim.track_energy().then_some(*sim.energy()),
        statics: None,
        path: None,
        dem: Some(DemRun {
            dt_s: sim.dt_s(),
            dt_crit_s: sim.dt_crit_s(),
            hold_steps: steps.saturating_sub(hold_from),
            contact_searches: sim.counters().contact_searches,
            wall_s,
            ball_steps_per_s: (steps as f64 * model.balls.len() as f64) / wall_s.max(1e-12),
            servo_reached_step: reached,
            profile: sim.profile(),
            dt_reductions: sim.counters().dt_reductions,
            initial_dt_s: (sim.counters().dt_reductions > 0).then_some(sim.initial_dt_s()),
            max_steps: budget,
            final_state_digest: sim.digest(),
        }),
    };
    Ok((m, sim))
}

fn sample(sim: &Simulation, load: f64, disp: f64, ratio: f64) -> Sample {
    Sample {
        step: sim.counters().steps,
        time_s: sim.time_s(),
        load_n: load,
        displacement_m: disp,
        walls: dem_walls(sim),
        bonds_broken: [sim.counters().tensile_breaks, sim.counters().shear_breaks],
        unbalanced_ratio: ratio,
        energy: sim.track_energy().then_some(*sim.energy()),
    }
}

/// A rough progress estimate: ramp by steps, servo approach by stress, hold by the log of the
/// force ratio, post-peak by the fall of the load, displacement by the limit.
#[allow(clippy::too_many_arguments)]
fn fraction_done(
    protocol: &Protocol,
    done: u64,
    settle_from: u64,
    ratio: f64,
    load: f64,
    peak: f64,
    disp: f64,
    reached: Option<u64>,
    breaks: &[BondBreak],
) -> f64 {
    let t = &protocol.termination;
    if let Some(target) = t.equilibrium_ratio {
        let hold = 0.5 + 0.5 * (ratio.ln() / target.ln()).clamp(0.0, 1.0);
        return match protocol.servo() {
            Some((_, s)) if reached.is_none() => 0.5 * (load / s.area_m2 / s.target_stress_pa).clamp(0.0, 1.0),
            Some(_) => hold,
            None if done < settle_from => 0.5 * done as f64 / settle_from as f64,
            None => hold,
        };
    }
    let by_disp = t.displacement_limit_m.map_or(0.0, |l| (disp / l).clamp(0.0, 1.0));
    let by_peak = match t.post_peak_fraction {
        Some(f) if !breaks.is_empty() && peak > 0.0 => 0.5 + 0.5 * ((peak - load) / ((1.0 - f) * peak)).clamp(0.0, 1.0),
        _ => 0.0,
    };
    by_disp.max(by_peak)
}
