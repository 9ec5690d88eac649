//! The performance kernel: a bonded HCP lattice (normal + shear springs, rotation) stepped with
//! the production [`Simulation::step`], energy tracking off. Used by `hcpdem bench-dem` and the
//! criterion bench so that both time the same code.

use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg64;
use serde::Serialize;

use super::{DemParams, Simulation};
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
    /// Final state digest (to show that the bench did the work and is deterministic).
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
    let model = lattice_model(balls)?;
    let mut sim = Simulation::new(&model, &DemParams::default())?;
    sim.track_energy = false;
    let mut rng = Pcg64::seed_from_u64(2023);
    let v = 1e-3 * 0.01 / sim.dt_crit_s;
    for k in 0..model.balls.len() {
        sim.state.vx_m_per_s[k] = v * rng.random_range(-1.0..1.0);
        sim.state.vy_m_per_s[k] = v * rng.random_range(-1.0..1.0);
        sim.state.omega_rad_per_s[k] = v / 0.01 * rng.random_range(-1.0..1.0);
    }
    Ok(sim)
}

/// Time `steps` steps of [`lattice_simulation`].
pub fn run(balls: u32, steps: u64) -> Result<BenchResult> {
    if steps == 0 {
        return Err(crate::Error::OutOfRange {
            field: "--steps".into(),
            value: 0.0,
            allowed: "≥ 1 (the rates divide by the time of the steps)".into(),
        });
    }
    let mut sim = lattice_simulation(balls)?;
    sim.step()?; // warm the caches
    let searches = sim.counters.contact_searches;
    let c0 = thread_cpu_s();
    let t0 = std::time::Instant::now();
    for _ in 0..steps {
        sim.step()?;
    }
    let seconds = t0.elapsed().as_secs_f64();
    let cpu_seconds = c0.zip(thread_cpu_s()).map(|(a, b)| b - a);
    let (nb, nc) = (sim.bodies.len(), sim.contacts.len());
    Ok(BenchResult {
        balls: nb,
        contacts: nc,
        steps,
        seconds,
        ball_steps_per_s: nb as f64 * steps as f64 / seconds,
        cpu_seconds,
        ball_steps_per_cpu_s: cpu_seconds.map(|c| nb as f64 * steps as f64 / c),
        contact_steps_per_s: nc as f64 * steps as f64 / seconds,
        contact_searches: sim.counters.contact_searches - searches,
        threads: 1,
        digest: format!("{:016x}", sim.digest()),
    })
}

/// On-CPU time of the calling thread, s (Linux only; reporting only, never used to decide).
fn thread_cpu_s() -> Option<f64> {
    let text = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
    let ns: f64 = text.split_whitespace().next()?.parse().ok()?;
    Some(ns * 1e-9)
}
