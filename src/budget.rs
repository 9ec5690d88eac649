//! Resources checked before they are spent: memory estimates of every size-driven allocation and
//! the memory the machine has, step budgets, and force scales that would fall into subnormal
//! numbers.
//!
//! # Memory
//! Each `*_bytes` function is an upper estimate of the peak heap use of one stage, fitted to the
//! allocations actually made (counted by a wrapping allocator in `tests/budget.rs`, which also
//! checks that every estimate bounds them). Print the measurements with `cargo test --release
//! budget::print_measured -- --ignored --nocapture --test-threads 1`; on this machine (HCP boxes,
//! bytes per ball, in brackets measured / estimated):
//!
//! | balls | lattice | model | static solve, ks = 0 | static solve, ks > 0 | `Simulation` (new + 200 steps) |
//! |---|---|---|---|---|---|
//! | 3,200 | 41 (0.98) | 76 (0.99) | 1,926 (0.56) | 5,080 (0.72) | 829 (0.74) |
//! | 80,000 | 40 (1.00) | 76 (1.00) | 2,361 (0.55) | 5,673 (0.60) | 703 (0.87) |
//! | 320,000 | 40 (1.00) | 76 (1.00) | 2,878 (0.60) | 6,852 (0.65) | 703 (0.88) |
//! | 980,000 | 40 (1.00) | 76 (1.00) | 3,211 (0.64) | 7,673 (0.69) | |
//!
//! (The lattice and model estimates of that run were exact counts; they now carry a 20–25 %
//! margin. The `Simulation` column is the SIMD kernel of issue 10, re-measured.) The sparse Cholesky factor grows like `n·log n` on these planar contact graphs (nested
//! dissection fill), so the static solve is estimated as the larger of the assembly (56 bytes per
//! triplet slot) and the factor (`per_ball² · 60 · ⌈log₂ balls⌉` bytes per ball). [`check_memory`]
//! compares an estimate with [`available_memory`]: the smallest of `MemAvailable` in
//! `/proc/meminfo`, the cgroup's `memory.max − memory.current` and the address-space limit
//! (`ulimit -v`) less the address space in use; where none can be read (not Linux), an assumed
//! 4 GiB. `HCPDEM_MEMORY_BYTES` (bytes) always lowers the figure, so a run can be given less.
//! Estimates up to [`ALWAYS_ALLOWED_BYTES`] are accepted without reading anything.

use std::fmt;

use crate::error::{Error, Num, Result};

/// A byte count as a message shows it (`512 B`, `1.50 KiB`, `2.00 GiB`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Bytes(pub u64);

impl fmt::Display for Bytes {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        const UNITS: [&str; 6] = ["B", "KiB", "MiB", "GiB", "TiB", "PiB"];
        let mut v = self.0 as f64;
        let mut u = 0;
        while v >= 1024.0 && u + 1 < UNITS.len() {
            v /= 1024.0;
            u += 1;
        }
        if u == 0 { write!(f, "{} B", self.0) } else { write!(f, "{v:.2} {}", UNITS[u]) }
    }
}

/// Estimates at or below this (64 MiB) are accepted without looking at the machine.
pub const ALWAYS_ALLOWED_BYTES: u64 = 64 << 20;

/// Saturating `a·b` of counts, as bytes.
fn mul(a: u64, b: u64) -> u64 {
    a.saturating_mul(b)
}

/// `⌈log₂ n⌉`, at least 8 (exact integer arithmetic: the same answer on every machine).
fn ceil_log2(n: u64) -> u64 {
    (64 - n.saturating_sub(1).leading_zeros() as u64).max(8)
}

/// Peak bytes of a box lattice of `balls` balls (positions, contact list at its reserved capacity
/// of 3 per ball, wall contacts at up to twice their count): 40 bytes per ball measured,
/// estimated 48.
pub fn box_lattice_bytes(balls: u64, wall_contacts: u64) -> u64 {
    mul(balls, 48).saturating_add(mul(wall_contacts, 16)).saturating_add(64 << 10)
}

/// Peak bytes of a disc lattice over a grid of `sites` sites (site map, kept balls with their
/// grid index, contacts): 56 bytes per site measured, estimated 64.
pub fn disc_lattice_bytes(sites: u64) -> u64 {
    mul(sites, 64).saturating_add(4096)
}

/// Bytes of a [`crate::model::Model`] of `balls` balls, `contacts` ball contacts and
/// `wall_contacts` wall contacts (76 bytes per HCP ball measured, estimated 92).
pub fn model_bytes(balls: u64, contacts: u64, wall_contacts: u64) -> u64 {
    mul(balls, 32).saturating_add(mul(contacts, 20)).saturating_add(mul(wall_contacts, 16)).saturating_add(64 << 10)
}

/// Peak bytes of the static solve of a model (assembly, sparse matrix, Cholesky factor, solution),
/// `per_ball` = 2 (no rotation DOFs) or 3: the larger of the assembly (56 bytes per triplet slot)
/// and the factor (`per_ball² · 60 · ⌈log₂ balls⌉` per ball, see the module docs), plus the
/// solution vectors.
pub fn static_solve_bytes(balls: u64, contacts: u64, wall_contacts: u64, per_ball: u64) -> u64 {
    let per_contact = if per_ball >= 3 { 21 } else { 10 };
    let slots = mul(contacts, per_contact).saturating_add(mul(wall_contacts, 3));
    let assembly = mul(slots, 56);
    let factor = mul(mul(balls, per_ball * per_ball * 60), ceil_log2(balls));
    let solution = mul(balls, 8 * (3 + 4 * per_ball)).saturating_add(mul(contacts, 48));
    assembly.max(factor).saturating_add(solution).saturating_add(1 << 20)
}

/// Bytes of the explicit DEM [`crate::dynamics::Simulation`] of `balls` balls and `contacts`
/// contacts while it runs: 703–829 bytes per HCP ball measured at construction, estimated
/// `320 + 160·contacts/balls` (≈ 800) per ball to leave room for contacts that form later.
pub fn simulation_bytes(balls: u64, contacts: u64) -> u64 {
    mul(balls, 320).saturating_add(mul(contacts, 160)).saturating_add(1 << 20)
}

/// Grid sites of the HCP disc fill of a specimen of `diameter_m` with balls of `ball_radius_m`
/// (the bounding square's grid of [`crate::lattice::DiscLattice`], rounded up).
pub fn specimen_sites(diameter_m: f64, ball_radius_m: f64) -> u64 {
    let columns = (diameter_m / (2.0 * ball_radius_m)).ceil() + 1.0;
    let rows = (diameter_m / (3f64.sqrt() * ball_radius_m)).ceil() + 1.0;
    let sites = columns * rows;
    if sites.is_finite() && sites < 1.8e19 { sites as u64 } else { u64::MAX }
}

/// Peak bytes of building a specimen (clump skeleton, HCP fill, groupings, phases, model) over
/// `sites` grid sites: 150–179 bytes per site measured, estimated 256 plus 16 MiB for the
/// templates and clumps.
pub fn specimen_bytes(sites: u64) -> u64 {
    mul(sites, 256).saturating_add(16 << 20)
}

/// Memory the machine can give this process, and where the figure comes from.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Available {
    /// Bytes.
    pub bytes: u64,
    /// Source, in words (`MemAvailable in /proc/meminfo`, …).
    pub source: String,
}

fn meminfo_available() -> Option<u64> {
    let text = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = text.lines().find(|l| l.starts_with("MemAvailable:"))?;
    let kib: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kib.saturating_mul(1024))
}

fn cgroup_available() -> Option<u64> {
    let max = std::fs::read_to_string("/sys/fs/cgroup/memory.max").ok()?;
    let max: u64 = max.trim().parse().ok()?; // "max" (no limit) does not parse
    let current: u64 = std::fs::read_to_string("/sys/fs/cgroup/memory.current").ok()?.trim().parse().ok()?;
    Some(max.saturating_sub(current))
}

fn address_space_available() -> Option<u64> {
    let limits = std::fs::read_to_string("/proc/self/limits").ok()?;
    let line = limits.lines().find(|l| l.starts_with("Max address space"))?;
    let soft: u64 = line.split_whitespace().nth(3)?.parse().ok()?; // "unlimited" does not parse
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let vm = status.lines().find(|l| l.starts_with("VmSize:"))?;
    let used_kib: u64 = vm.split_whitespace().nth(1)?.parse().ok()?;
    Some(soft.saturating_sub(used_kib.saturating_mul(1024)))
}

/// The memory available to this process now (see the module docs for the sources).
pub fn available_memory() -> Available {
    let mut best: Option<Available> = None;
    let mut consider = |bytes: Option<u64>, source: &str| {
        if let Some(b) = bytes
            && best.as_ref().is_none_or(|a| b < a.bytes)
        {
            best = Some(Available { bytes: b, source: source.to_string() });
        }
    };
    consider(meminfo_available(), "MemAvailable in /proc/meminfo");
    consider(cgroup_available(), "the cgroup's memory.max − memory.current");
    consider(address_space_available(), "the address-space limit (ulimit -v) less the space in use");
    let env = std::env::var("HCPDEM_MEMORY_BYTES").ok().and_then(|v| v.trim().parse::<u64>().ok());
    consider(env, "HCPDEM_MEMORY_BYTES");
    best.unwrap_or(Available {
        bytes: 4 << 30,
        source: "assumed: this system has no /proc/meminfo; set HCPDEM_MEMORY_BYTES".to_string(),
    })
}

/// Refuse `needed_bytes` for `what` when it exceeds `available`; `input` names what to reduce.
pub fn check_memory_against(what: &str, needed_bytes: u64, input: &str, available: &Available) -> Result<()> {
    if needed_bytes <= ALWAYS_ALLOWED_BYTES || needed_bytes <= available.bytes {
        Ok(())
    } else {
        Err(Error::OutOfMemory {
            what: what.to_string(),
            needed_bytes,
            available_bytes: available.bytes,
            available_source: available.source.clone(),
            input: input.to_string(),
        })
    }
}

/// Refuse `needed_bytes` for `what` when the machine does not have them ([`available_memory`]);
/// estimates up to [`ALWAYS_ALLOWED_BYTES`] pass without a look.
pub fn check_memory(what: &str, needed_bytes: u64, input: &str) -> Result<()> {
    if needed_bytes <= ALWAYS_ALLOWED_BYTES {
        return Ok(());
    }
    check_memory_against(what, needed_bytes, input, &available_memory())
}

// ------------------------------------------------------------------ steps

/// Steps of a phase lasting `duration_s` at step `dt_s`, as a float (it may exceed `u64`;
/// infinite or NaN inputs give infinity, which every budget refuses).
pub fn steps_for(duration_s: f64, dt_s: f64) -> f64 {
    let n = (duration_s / dt_s).ceil();
    if n.is_nan() { f64::INFINITY } else { n.max(0.0) }
}

/// Refuse a run whose estimated `steps_needed` exceeds `budget` (the value of `budget_key`),
/// before it starts: `what` says what the steps are for and `advice` what to change, e.g.
/// `check_steps("the top-wall ramp", 3e7, 5_000_000, "dem.max_steps", "raise dem.max_steps or
/// lower dem.ramp_transits")`.
pub fn check_steps(what: &str, steps_needed: f64, budget: u64, budget_key: &str, advice: &str) -> Result<()> {
    if steps_needed.is_finite() && steps_needed <= budget as f64 {
        Ok(())
    } else {
        Err(Error::StepBudget {
            what: what.to_string(),
            steps_needed: if steps_needed.is_nan() { f64::INFINITY } else { steps_needed },
            budget,
            budget_key: budget_key.to_string(),
            advice: advice.to_string(),
        })
    }
}

/// The step count `⌈steps_needed⌉` of `what` (an estimate in `f64`, which may exceed `u64`) as
/// a `u64`, when it is finite and at most `ceiling`; else an [`Error::StepBudget`] naming `key`
/// (the input that sets the count) — never a count that wrapped or saturated.
pub fn step_count(what: &str, steps_needed: f64, ceiling: u64, key: &str) -> Result<u64> {
    let n = steps_needed.ceil();
    check_steps(what, n, ceiling, &format!("the ceiling of {key}"), &format!("change {key}"))?;
    Ok(n.max(0.0) as u64)
}

// ------------------------------------------------------------------ number scales

/// Smallest force (or other product) scale accepted by [`check_scale`]: 1e-200. A quantity of
/// this size keeps 100 orders of magnitude above the smallest normal `f64` (2.2e-308), so that
/// residuals a factor 1e-100 below it are still computed at full precision and speed; products
/// that fall into subnormal numbers lose digits and make the arithmetic up to 100× slower.
pub const MIN_SCALE: f64 = 1e-200;
/// Largest scale accepted by [`check_scale`]: 1e200 (squares of it still overflow, so norms of
/// such quantities are computed scaled).
pub const MAX_SCALE: f64 = 1e200;

/// Check that the product `value · Π factors` (a force scale such as `k_n · Δ`) lies within
/// [`MIN_SCALE`] … [`MAX_SCALE`]; the error names `key` (the input to change), the value, the
/// factors and the product. A zero product (a zero value or factor) passes: nothing is loaded.
pub fn check_scale(key: &str, value: f64, factors: &[(&str, f64)], product_name: &str) -> Result<()> {
    let product = factors.iter().fold(value.abs(), |p, (_, f)| p * f.abs());
    if product == 0.0 || (product.is_finite() && (MIN_SCALE..=MAX_SCALE).contains(&product)) {
        return Ok(());
    }
    let mut terms = format!("{key} = {}", Num(value));
    for (name, f) in factors {
        terms.push_str(&format!(" × {name} = {}", crate::error::approx(*f)));
    }
    Err(Error::OutOfRange {
        field: key.to_string(),
        value,
        allowed: format!(
            "a value whose {product_name} ({terms} = {}) lies within {} … {}: beyond that the arithmetic \
             underflows into subnormal numbers (slow, imprecise) or overflows; choose units that bring it into range",
            crate::error::approx(product),
            Num(MIN_SCALE),
            Num(MAX_SCALE)
        ),
    })
}

/// Check the force scale `k·|Δ|` of every stiffness of `model` — each law's `k_n` and `k_s`
/// (when > 0) against the largest wall displacement `|Δ|`, each wall's `k_n` against its own —
/// with [`check_scale`], before a solver spends time on numbers that underflow. A box model's
/// single law is named by its scene keys (`contacts.kn_n_per_m`, `walls.kn_n_per_m`), other
/// models' laws and walls by index. The static solve calls it with the prescribed wall
/// displacements; a DEM protocol should call it with the displacement its drive will reach.
pub fn check_force_scales(model: &crate::model::Model, wall_displacement_m: &[[f64; 2]]) -> Result<()> {
    let delta = wall_displacement_m.iter().fold(0.0f64, |m, d| m.max(d[0].abs()).max(d[1].abs()));
    if !delta.is_finite() {
        return Err(Error::Invalid(format!("a wall displacement is not finite ({wall_displacement_m:?})")));
    }
    let factor = [("the largest wall displacement |Δ| (m)", delta)];
    let single = model.laws.len() == 1;
    for (k, law) in model.laws.iter().enumerate() {
        let key = |name: &str| if single { format!("contacts.{name}") } else { format!("laws[{k}].{name}") };
        check_scale(&key("kn_n_per_m"), law.kn_n_per_m, &factor, "force scale k_n·|Δ| (N)")?;
        check_scale(&key("ks_n_per_m"), law.ks_n_per_m, &factor, "force scale k_s·|Δ| (N)")?;
    }
    for (w, wall) in model.walls.iter().enumerate() {
        let d = wall_displacement_m.get(w).map_or(0.0, |d| d[0].abs().max(d[1].abs()));
        let key = if single { "walls.kn_n_per_m".to_string() } else { format!("walls[{w}].kn_n_per_m") };
        check_scale(&key, wall.kn_n_per_m, &[("its displacement |Δ| (m)", d)], "force scale k_w·|Δ| (N)")?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bytes_read_well() {
        assert_eq!(Bytes(512).to_string(), "512 B");
        assert_eq!(Bytes(1536).to_string(), "1.50 KiB");
        assert_eq!(Bytes(2 << 30).to_string(), "2.00 GiB");
    }

    #[test]
    fn memory_refusal_states_both_numbers_and_the_input() {
        let avail = Available { bytes: 1 << 30, source: "a test".into() };
        let e = check_memory_against("the static solve", 3 << 30, "lattice.columns × lattice.rows", &avail)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("3.00 GiB") && e.contains("1.00 GiB") && e.contains("lattice.columns × lattice.rows"),
            "{e}"
        );
        assert!(check_memory_against("x", 1 << 29, "y", &avail).is_ok());
        // small estimates pass whatever the machine says
        assert!(check_memory_against("x", 1 << 20, "y", &Available { bytes: 0, source: "none".into() }).is_ok());
        assert!(available_memory().bytes > 0);
    }

    #[test]
    fn estimates_grow_and_saturate() {
        assert!(static_solve_bytes(20_000_000, 60_000_000, 200_000, 3) > 100 << 30);
        assert_eq!(static_solve_bytes(u64::MAX, u64::MAX, 1, 3), u64::MAX);
        assert_eq!(specimen_sites(0.1, 0.0), u64::MAX);
        assert_eq!(ceil_log2(1), 8);
        assert_eq!(ceil_log2(1 << 20), 20);
        assert_eq!(ceil_log2((1 << 20) + 1), 21);
    }

    #[test]
    fn step_budget_states_the_numbers() {
        let e = check_steps("the top-wall ramp", 3e7, 5_000_000, "dem.max_steps", "raise it").unwrap_err().to_string();
        assert!(e.contains("30000000") && e.contains("dem.max_steps = 5000000"), "{e}");
        assert!(check_steps("x", 10.0, 10, "k", "").is_ok());
        assert!(check_steps("x", f64::NAN, 10, "k", "").is_err());
        assert_eq!(steps_for(1.0, 0.25), 4.0);
        assert_eq!(steps_for(1.0, 0.0), f64::INFINITY);
        assert!(check_steps("x", steps_for(1.0, 1e-300), u64::MAX, "k", "").is_err());
    }

    #[test]
    fn subnormal_force_scales_are_refused_with_the_key() {
        let e = check_scale("contacts.kn_n_per_m", 1e-300, &[("Δ", 2e-5)], "force scale k_n·Δ").unwrap_err();
        let text = e.to_string();
        assert!(text.contains("contacts.kn_n_per_m") && text.contains("1e-300") && text.contains("2e-305"), "{text}");
        assert!(check_scale("contacts.kn_n_per_m", 1e5, &[("Δ", 2e-5)], "f").is_ok());
        assert!(check_scale("k", 1e5, &[("Δ", 0.0)], "f").is_ok());
        assert!(check_scale("k", 1e150, &[("Δ", 1e60)], "f").is_err());
    }
}
