//! The performance kernel: a bonded HCP lattice (normal + shear springs, rotation) stepped with
//! the production [`Simulation::step`], energy tracking off. Used by `hcpdem bench-dem` and the
//! criterion bench so that both time the same code.

use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg64;
use serde::Serialize;

use super::{DemParams, SimdPath, Simulation};
use crate::budget;
use crate::contact::{BondStrength, ContactLaw};
use crate::error::Result;
use crate::lattice::{BoxLattice, LatticeKind};
use crate::model::Model;

/// A bench measurement (machine-dependent).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BenchResult {
    /// Balls.
    pub balls: usize,
    /// Ball–ball contacts (bonds).
    pub contacts: usize,
    /// Steps timed.
    pub steps: u64,
    /// Time step, s.
    pub dt_s: f64,
    /// Wall-clock seconds of the timed steps.
    pub seconds: f64,
    /// Balls × steps / seconds.
    pub ball_steps_per_s: f64,
    /// Seconds this thread was actually on a CPU during the timed steps (Linux
    /// `/proc/thread-self/schedstat`; absent elsewhere). On a shared machine this is the honest
    /// denominator.
    pub cpu_seconds: Option<f64>,
    /// Balls × steps / CPU seconds.
    pub ball_steps_per_cpu_s: Option<f64>,
    /// Contacts × steps / seconds.
    pub contact_steps_per_s: f64,
    /// Cell-grid contact searches during the timed steps.
    pub contact_searches: u64,
    /// Threads used (always 1).
    pub threads: u32,
    /// The SIMD path of the force pass.
    pub simd_path: SimdPath,
    /// Resident bytes of the per-ball arrays, per ball.
    pub bytes_per_ball: f64,
    /// Resident bytes of the contact layout, per contact.
    pub bytes_per_contact: f64,
    /// Lanes allocated per contact (pads included).
    pub lanes_per_contact: f64,
    /// Bytes one step reads and writes per ball (each array element once, write-allocate
    /// included; see [`crate::dynamics::MemoryFigures`]).
    pub bytes_moved_per_ball_step: f64,
    /// Streaming bandwidth measured just before, GB/s (see [`stream_bandwidth_gb_per_s`]).
    pub stream_gb_per_s: f64,
    /// The bandwidth bound `stream_gb_per_s / bytes_moved_per_ball_step`, ball-steps/s.
    pub roofline_ball_steps_per_s: f64,
    /// Final state digest (to show that the bench did the work and is deterministic; the same on
    /// every SIMD path).
    pub digest: String,
}

/// The bench model: an HCP box of about `balls` balls, R = 0.01 m, kn = ks = 1e5 N/m, bonded with
/// strengths no force reaches, its four walls with bilateral springs of 1e5 N/m.
pub fn lattice_model(balls: u32) -> Result<Model> {
    // square-ish box: columns·2R ≈ rows·√3R
    let columns = ((balls as f64 / 1.1547).sqrt().round() as u32).max(2);
    let rows = (balls / columns).max(2);
    let n = columns as u64 * rows as u64;
    let contacts = 3 * n;
    budget::check_memory(
        &format!("the bench lattice of {n} balls"),
        budget::box_lattice_bytes(n, 2 * (columns + rows) as u64)
            + budget::model_bytes(n, contacts, 2 * (columns + rows) as u64)
            + budget::simulation_bytes(n, contacts),
        "--balls",
    )?;
    let lattice = BoxLattice::new(LatticeKind::Hcp, columns, rows, 0.01)?;
    let law = ContactLaw {
        kn_n_per_m: 1e5,
        ks_n_per_m: 1e5,
        friction: 0.5,
        bond: Some(BondStrength { tensile_n: 1e30, shear_n: 1e30 }),
    };
    Model::from_box_lattice(&lattice, law, 1e5, 1.0)
}

/// The bench lattice ([`lattice_model`]) at rest with seeded random velocities of 1e-3·R per
/// critical step.
pub fn lattice_simulation(balls: u32) -> Result<Simulation> {
    seeded(&lattice_model(balls)?)
}

/// `model` (the bench lattice or a variant) with the bench's seeded velocities, energy off.
fn seeded(model: &Model) -> Result<Simulation> {
    let mut sim = Simulation::new(model, &DemParams::default())?;
    sim.track_energy = false;
    let mut rng = Pcg64::seed_from_u64(2023);
    let v = 1e-3 * 0.01 / sim.dt_crit_s;
    for k in 0..model.balls.len() {
        let (vx, vy) = (v * rng.random_range(-1.0..1.0), v * rng.random_range(-1.0..1.0));
        sim.set_velocity(k, [vx, vy], v / 0.01 * rng.random_range(-1.0..1.0));
    }
    Ok(sim)
}

/// The most ball-steps a timing run may take: 1e11, about three hours at the 1e7 ball-steps per
/// second of this kernel on one core.
pub const MAX_BALL_STEPS: f64 = 1e11;

/// Refuse a timing run of `steps` steps (the option `key`) on about `balls` balls beyond
/// [`MAX_BALL_STEPS`], before it starts.
pub fn check_cost(key: &str, balls: u32, steps: u64) -> Result<()> {
    let ball_steps = balls.max(1) as f64 * steps as f64;
    if ball_steps <= MAX_BALL_STEPS {
        return Ok(());
    }
    Err(crate::Error::OutOfRange {
        field: key.into(),
        value: steps as f64,
        allowed: format!(
            "at most {} steps on {balls} balls: a timing run is capped at {} ball-steps (about three hours at 1e7 \
             ball-steps/s)",
            crate::error::num((MAX_BALL_STEPS / balls.max(1) as f64).floor()),
            crate::error::num(MAX_BALL_STEPS)
        ),
    })
}

/// Time `steps` steps of [`lattice_simulation`] on `path` (default: the widest the CPU supports).
pub fn run(balls: u32, steps: u64, path: Option<SimdPath>) -> Result<BenchResult> {
    if steps == 0 {
        return Err(crate::Error::OutOfRange {
            field: "--steps".into(),
            value: 0.0,
            allowed: "≥ 1 (the rates divide by the time of the steps)".into(),
        });
    }
    check_cost("--steps", balls, steps)?;
    let stream_gb_per_s = stream_bandwidth_gb_per_s();
    let mut sim = lattice_simulation(balls)?;
    if let Some(p) = path {
        sim.set_simd_path(p)?;
    }
    sim.step()?; // warm the caches
    let searches = sim.counters.contact_searches;
    let c0 = thread_cpu_s();
    let t0 = std::time::Instant::now();
    for _ in 0..steps {
        sim.step()?;
    }
    let seconds = t0.elapsed().as_secs_f64();
    let cpu_seconds = c0.zip(thread_cpu_s()).map(|(a, b)| b - a);
    let (nb, nc) = (sim.ball_count(), sim.contact_count());
    let mem = sim.memory();
    Ok(BenchResult {
        balls: nb,
        contacts: nc,
        steps,
        dt_s: sim.dt_s,
        seconds,
        ball_steps_per_s: nb as f64 * steps as f64 / seconds,
        cpu_seconds,
        ball_steps_per_cpu_s: cpu_seconds.map(|c| nb as f64 * steps as f64 / c),
        contact_steps_per_s: nc as f64 * steps as f64 / seconds,
        contact_searches: sim.counters.contact_searches - searches,
        threads: 1,
        simd_path: sim.simd_path(),
        bytes_per_ball: mem.bytes_per_ball,
        bytes_per_contact: mem.bytes_per_contact,
        lanes_per_contact: mem.lanes_per_contact,
        bytes_moved_per_ball_step: mem.bytes_moved_per_ball_step,
        stream_gb_per_s,
        roofline_ball_steps_per_s: stream_gb_per_s * 1e9 / mem.bytes_moved_per_ball_step,
        digest: format!("{:016x}", sim.digest()),
    })
}

/// Single-thread streaming bandwidth, GB/s: the best of 5 passes of `a[k] = b[k] + s·c[k]` (the
/// STREAM triad) over three 32 MiB arrays (larger than a core's private caches; on a machine
/// whose shared last-level cache holds 96 MiB — the 2-core development box's 480 MiB L3 does —
/// it is that cache's bandwidth for one core), counting 3 × 8 bytes per element plus the
/// write-allocate read of `a` (32 bytes per element). (Compiled for AVX-512 it measures the same
/// on that box, 17–18 GB/s.)
pub fn stream_bandwidth_gb_per_s() -> f64 {
    let n = 4 << 20;
    let (b, c) = (vec![1.0f64; n], vec![2.0f64; n]);
    let mut a = vec![0.0f64; n];
    let mut best = f64::INFINITY;
    for pass in 0..6 {
        let s = 1.0 + pass as f64 * 1e-3;
        let t0 = std::time::Instant::now();
        for ((a, b), c) in a.iter_mut().zip(&b).zip(&c) {
            *a = b + s * c;
        }
        std::hint::black_box(&mut a);
        // the first pass also faults the pages in
        if pass > 0 {
            best = best.min(t0.elapsed().as_secs_f64());
        }
    }
    32.0 * n as f64 / best / 1e9
}

/// On-CPU time of the calling thread, s (Linux only; reporting only, never used to decide).
fn thread_cpu_s() -> Option<f64> {
    let text = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
    let ns: f64 = text.split_whitespace().next()?.parse().ok()?;
    Some(ns * 1e-9)
}

/// What events cost on the kernel's fast path, measured on the bench lattice (machine-dependent;
/// each figure the fastest of `repeats` runs, wall clock).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct EventCosts {
    /// Balls.
    pub balls: usize,
    /// Contacts.
    pub contacts: usize,
    /// The SIMD path.
    pub simd_path: SimdPath,
    /// A plain first step, s.
    pub step_s: f64,
    /// Bonds broken in the first step of the variant with weak bonds.
    pub breaks: u64,
    /// Extra time of that step per broken bond, s (the event's group of lanes redone on the scalar
    /// path, `update_linear_bond`, the break record).
    pub per_break_s: f64,
    /// Extra time of a step that runs a contact search (cell grid, merge, layout rebuild, the
    /// critical-step check of the new contacts), s.
    pub search_s: f64,
    /// A step of the lattice with every bond broken beforehand (every contact unbonded and
    /// touching, on the vector path), s.
    pub unbonded_step_s: f64,
}

/// Measure [`EventCosts`] on a lattice of about `balls` balls: a variant where every 64th bond
/// has zero strength (it breaks in shear in the first step, the random spins load it), a step
/// after one ball is kicked far enough to force a contact search, and the lattice with no bond.
pub fn event_costs(balls: u32, repeats: u32, path: Option<SimdPath>) -> Result<EventCosts> {
    let plain = lattice_model(balls)?;
    let mut weak = plain.clone();
    weak.laws.push(ContactLaw { bond: Some(BondStrength { tensile_n: 1e-300, shear_n: 1e-300 }), ..plain.laws[0] });
    for c in weak.contacts.iter_mut().step_by(64) {
        c.law = 1;
    }
    let mut unbonded = plain.clone();
    for c in unbonded.contacts.iter_mut() {
        c.bonded = false;
    }
    let prepare = |m: &Model| -> Result<Simulation> {
        let mut sim = seeded(m)?;
        if let Some(p) = path {
            sim.set_simd_path(p)?;
        }
        Ok(sim)
    };
    let time = |sim: &mut Simulation| -> Result<f64> {
        let t0 = std::time::Instant::now();
        sim.step()?;
        Ok(t0.elapsed().as_secs_f64())
    };
    let (mut step_s, mut weak_s, mut search_s, mut unbonded_s) =
        (f64::INFINITY, f64::INFINITY, f64::INFINITY, f64::INFINITY);
    let mut breaks = 0;
    let mut sim = prepare(&plain)?;
    for _ in 0..repeats.max(1) {
        sim = prepare(&plain)?;
        step_s = step_s.min(time(&mut sim)?);
        let mut w = prepare(&weak)?;
        weak_s = weak_s.min(time(&mut w)?);
        breaks = w.counters.tensile_breaks + w.counters.shear_breaks;
        // a kick of ball 0 by 1 mm in one step (the skin: 0.1·R) forces a search at the next
        let plain_step = time(&mut sim)?;
        let before = sim.counters.contact_searches;
        let (v, spin) = sim.velocity(0);
        sim.set_velocity(0, [v[0] + 1e-3 / sim.dt_s, v[1]], spin);
        sim.step()?;
        let searched = time(&mut sim)?;
        if sim.counters.contact_searches > before {
            search_s = search_s.min(searched - plain_step);
        }
        let mut u = prepare(&unbonded)?;
        u.step()?;
        unbonded_s = unbonded_s.min(time(&mut u)?);
    }
    Ok(EventCosts {
        balls: sim.ball_count(),
        contacts: sim.contact_count(),
        simd_path: sim.simd_path(),
        step_s,
        breaks,
        per_break_s: (weak_s - step_s) / breaks.max(1) as f64,
        search_s,
        unbonded_step_s: unbonded_s,
    })
}
