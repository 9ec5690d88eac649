//! Memory estimates of `hcpdem::budget` against the allocations really made.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

use hcpdem::budget;
use hcpdem::contact::ContactLaw;
use hcpdem::lattice::{BoxLattice, LatticeKind};
use hcpdem::model::Model;
use hcpdem::statics::{self, RotationDofs};

/// The system allocator, counting the bytes live and their peak on each thread (so that tests
/// running in parallel do not see each other's allocations).
struct Counting;

thread_local! {
    static LIVE: Cell<isize> = const { Cell::new(0) };
    static PEAK: Cell<isize> = const { Cell::new(0) };
}

fn add(delta: isize) {
    let _ = LIVE.try_with(|l| {
        let v = l.get() + delta;
        l.set(v);
        let _ = PEAK.try_with(|p| {
            if v > p.get() {
                p.set(v)
            }
        });
    });
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        let p = unsafe { System.alloc(layout) };
        if !p.is_null() {
            add(layout.size() as isize);
        }
        p
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) };
        add(-(layout.size() as isize));
    }
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        let p = unsafe { System.alloc_zeroed(layout) };
        if !p.is_null() {
            add(layout.size() as isize);
        }
        p
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        let p = unsafe { System.realloc(ptr, layout, new_size) };
        if !p.is_null() {
            add(new_size as isize - layout.size() as isize);
        }
        p
    }
}

#[global_allocator]
static COUNTING: Counting = Counting;

/// Peak bytes allocated on this thread above the level at the call, while `f` runs.
pub(crate) fn peak_of<T>(f: impl FnOnce() -> T) -> (T, u64) {
    let base = LIVE.with(|l| l.get());
    PEAK.with(|p| p.set(base));
    let out = f();
    let peak = PEAK.with(|p| p.get());
    (out, (peak - base).max(0) as u64)
}

/// Measured peaks of every stage of an HCP box of `columns × rows` balls with shear stiffness
/// `ks` and the budget's estimates: `(measured, estimated)` for the lattice, the model, the
/// static solve and `Simulation::new` plus 200 steps.
fn box_stages(columns: u32, rows: u32, ks: f64, with_dem: bool) -> [(u64, u64); 4] {
    let law = ContactLaw { kn_n_per_m: 1e5, ks_n_per_m: ks, friction: 0.5, bond: None };
    let (lat, b_lat) = peak_of(|| BoxLattice::new(LatticeKind::Hcp, columns, rows, 0.01).unwrap());
    let (model, b_model) = peak_of(|| Model::from_box_lattice(&lat, law, 1e5, 1.0).unwrap());
    let d = vec![[0.0, 0.0], [0.0, -1e-4 * lat.height_m], [0.0, 0.0], [0.0, 0.0]];
    let (sol, b_solve) = peak_of(|| statics::solve(&model, &d, RotationDofs::Auto, &[]).unwrap());
    let (n, c, w) = (lat.len() as u64, lat.contacts.len() as u64, lat.wall_contacts.len() as u64);
    let per_ball = if sol.rotation_modelled { 3 } else { 2 };
    drop(sol);
    let b_sim = if with_dem {
        peak_of(|| {
            let mut sim = hcpdem::dynamics::Simulation::new(&model, &hcpdem::dynamics::DemParams::default()).unwrap();
            for _ in 0..200 {
                sim.step().unwrap();
            }
        })
        .1
    } else {
        0
    };
    [
        (b_lat, budget::box_lattice_bytes(n, w)),
        (b_model, budget::model_bytes(n, c, w)),
        (b_solve, budget::static_solve_bytes(n, c, w, per_ball)),
        (b_sim, budget::simulation_bytes(n, c)),
    ]
}

/// Every estimate bounds the allocations really made, and is not absurdly loose (≤ 8× from a
/// few thousand balls up, where the fixed allowances no longer dominate).
#[test]
fn estimates_bound_the_measured_peaks() {
    for (c, r) in [(10u32, 20u32), (40, 80), (100, 200)] {
        for ks in [0.0, 1e5] {
            let stages = box_stages(c, r, ks, true);
            for (k, (measured, estimate)) in stages.into_iter().enumerate() {
                assert!(measured <= estimate, "{c}x{r} ks={ks} stage {k}: measured {measured} > estimate {estimate}");
                if c >= 40 {
                    assert!(estimate <= 8 * measured.max(1), "{c}x{r} ks={ks} stage {k}: {estimate} vs {measured}");
                }
            }
        }
    }
    let r = hcpdem::specimen::table2_ball_radius_m();
    let sites = budget::specimen_sites(0.1, r);
    let (l, measured) = peak_of(|| hcpdem::lattice::DiscLattice::new(LatticeKind::Hcp, r, [0.05, 0.05], 0.05).unwrap());
    assert!(sites >= l.grid_columns as u64 * l.grid_rows as u64);
    assert!(measured <= budget::disc_lattice_bytes(sites), "{measured} vs {}", budget::disc_lattice_bytes(sites));
}

/// The table of the `budget` module docs: measured bytes per ball of each stage and the ratio
/// measured / estimated.
#[test]
#[ignore]
fn print_measured_memory() {
    println!("balls ks: lattice model solve sim (bytes per ball; measured/estimate)");
    for (c, r) in [(40u32, 80u32), (200, 400), (400, 800), (700, 1400)] {
        for ks in [0.0, 1e5] {
            let stages = box_stages(c, r, ks, c <= 400);
            let n = (c * r) as f64;
            let row: Vec<String> =
                stages.iter().map(|(m, e)| format!("{:.0} ({:.2})", *m as f64 / n, *m as f64 / *e as f64)).collect();
            println!("{} {ks}: {}", c * r, row.join("  "));
        }
    }
}

/// Measured peak of a specimen build against [`budget::specimen_bytes`], at the default ball
/// radius and half of it.
#[test]
#[ignore]
fn print_measured_specimen_memory() {
    for r in [hcpdem::specimen::table2_ball_radius_m(), 0.5 * hcpdem::specimen::table2_ball_radius_m()] {
        let mut p = hcpdem::specimen::SpecimenParams::table1(1, 7).unwrap();
        p.ball_radius_m = r;
        let (s, b) = peak_of(|| hcpdem::specimen::build(&p, |_| {}).unwrap());
        let sites = s.lattice.grid_columns as u64 * s.lattice.grid_rows as u64;
        let estimate = budget::specimen_bytes(budget::specimen_sites(p.diameter_m, r));
        println!(
            "R {r:e} m: {} balls, {sites} sites, peak {b} bytes = {:.0} per site; measured/estimate {:.2}",
            s.lattice.x_m.len(),
            b as f64 / sites as f64,
            b as f64 / estimate as f64
        );
    }
}

/// Stiffness × displacement products outside 1e-200 … 1e200 are refused naming the key; inside,
/// even at 1e-190 N, the static solve's residual stays a relative one (its norms are scaled
/// where the squares would underflow).
#[test]
fn force_scales_out_of_range_are_refused_and_tiny_ones_solve() {
    let scene = |kn: &str| {
        hcpdem::scene::Scene::from_toml(&format!(
            "[lattice]\nkind = \"hcp\"\ncolumns = 4\nrows = 8\nradius_m = 0.01\n[contacts]\nkn_n_per_m = {kn}\n\
             ks_n_per_m = {kn}\n[load]\nkind = \"confined_compression\"\nstrain = 1e-4\n"
        ))
        .unwrap()
    };
    let solve = |kn: &str| {
        let s = scene(kn);
        let (lat, model) = s.build().unwrap();
        let d = vec![[0.0, 0.0], [0.0, -1e-4 * lat.height_m], [0.0, 0.0], [0.0, 0.0]];
        statics::solve(&model, &d, RotationDofs::Auto, &[])
    };
    let e = solve("1e-300").unwrap_err().to_string();
    assert!(e.contains("contacts.kn_n_per_m") && e.contains("1e-300") && e.contains("subnormal"), "{e}");
    // k·Δ = 1e-180 × 1.4e-5 m: accepted; the solution is the kn = 1e5 one scaled (linearity), and
    // the residual is relative (a plain sum of squares would underflow to 0 and report the
    // absolute residual ~1e-200 as if it were relative, or 0)
    let tiny = solve("1e-180").unwrap();
    let unit = solve("1e5").unwrap();
    let scale = 1e-180 / 1e5;
    for (a, b) in tiny.contact_fn_n.iter().zip(&unit.contact_fn_n) {
        assert!((a - b * scale).abs() <= 1e-12 * (b * scale).abs().max(1e-195), "{a} vs {}", b * scale);
    }
    // the same relative residual as the unscaled problem, to rounding (both ~1e-16)
    assert!(tiny.relative_residual > 0.0 && tiny.relative_residual < 1e-12, "{}", tiny.relative_residual);
    assert!(
        tiny.relative_residual < 1e3 * unit.relative_residual.max(1e-16),
        "{} vs {}",
        tiny.relative_residual,
        unit.relative_residual
    );
}
