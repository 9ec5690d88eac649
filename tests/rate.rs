//! The constant-rate protocol of `lab::constant_rate_run` (the paper's "1% model height per
//! second", Secs. 2.1.3 and 2.2.3): a slow run reproduces the static oracle, and the paper's rate
//! on its 60 × 120 boxes (an `#[ignore]`d test that prints the numbers `spec/equations.md` gives).

use hcpdem::lab::{self, RateRun};
use hcpdem::scene::Scene;

fn paper_scene(file: &str) -> Scene {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("spec/scenes").join(file);
    Scene::from_file(&path).expect("scene parses")
}

/// A run loaded over 400 P-wave transits is quasi-static: its secant modulus at the final strain
/// equals the static oracle's modulus up to the geometric nonlinearity of a strain of 1e-3 (the
/// DEM's contact normals rotate; a few 1e-4) and the damped residue of the start-up wave, whose
/// relative size scales with rate·transit/strain (measured −2.1e-4 here; +2.1e-2 over 25
/// transits): tolerance 1e-3. The tangent over [ε/2, ε] is more sensitive to that residue
/// (measured −1.1e-3): tolerance 3e-3.
#[test]
fn slow_constant_rate_matches_the_static_oracle() {
    let scene = paper_scene("sec2.1.3_hcp_ks0_10x20.toml");
    let final_strain = 1e-3;
    let probe = lab::constant_rate_run(&scene, 1.0, 1e-6, 10).expect("probe run");
    let rate = final_strain / (400.0 * probe.transit_time_s);
    let run = lab::constant_rate_run(&scene, rate, final_strain, 400).expect("run");
    let secant = run.secant_modulus_pa(final_strain).expect("in the run") / run.static_modulus_pa - 1.0;
    let tangent =
        run.tangent_modulus_pa(0.5 * final_strain, final_strain).expect("samples") / run.static_modulus_pa - 1.0;
    println!("10x20 at {rate:.3e}/s: secant {secant:+.3e}, tangent {tangent:+.3e} against the static oracle");
    assert!(secant.abs() < 1e-3, "{secant}");
    assert!(tangent.abs() < 3e-3, "{tangent}");
    assert!(run.samples.last().unwrap().strain >= final_strain);
    assert!(run.samples.windows(2).all(|w| w[1].strain > w[0].strain), "the wall moves steadily");
}

fn print_run(run: &RateRun, reads: &[f64]) {
    println!(
        "{}: rate {:.1e}/s (v = {:.4e} m/s), ρ = {} kg/m³, α = {}, dt = {:.4e} s, {} steps, H/c = {:.4} s, static {:.1} Pa",
        run.scene,
        run.strain_rate_per_s,
        run.wall_speed_m_per_s,
        run.density_kg_per_m3,
        run.local_damping,
        run.dt_s,
        run.steps,
        run.transit_time_s,
        run.static_modulus_pa
    );
    for &e in reads {
        let secant = run.secant_modulus_pa(e).unwrap_or(f64::NAN);
        let tangent = run.tangent_modulus_pa(0.5 * e, e).unwrap_or(f64::NAN);
        println!(
            "  strain {e:.0e}: secant {secant:>12.1} Pa ({:+.4}), tangent over [ε/2, ε] {tangent:>12.1} Pa ({:+.4})",
            secant / run.static_modulus_pa - 1.0,
            tangent / run.static_modulus_pa - 1.0
        );
    }
}

/// The paper's rate on the 60 × 120 boxes of Secs. 2.1.3 (ks = 0) and 2.2.3 (ks = kn), with the
/// scenes' `[dem]` defaults (ρ = 2650 kg/m³, local damping 0.7, dt = 0.8·dt_crit), and the same
/// at 1/10 and 1/100 of the rate as the quasi-static reference. About 2.5 minutes in release (on
/// the shared 2-core machine).
/// `cargo test --release --test lib rate::paper_rate -- --ignored --nocapture`
#[test]
#[ignore]
fn paper_rate_on_the_60x120_boxes() {
    let reads = [1e-4, 1e-3, 2e-3, 5e-3, 1e-2];
    for file in ["sec2.1.3_hcp_ks0_60x120.toml", "sec2.2.3_hcp_ks_eq_kn_60x120.toml"] {
        let scene = paper_scene(file);
        for rate in [1e-2, 1e-3, 1e-4] {
            let run = lab::constant_rate_run(&scene, rate, 1e-2, 4000).expect("run");
            print_run(&run, &reads);
        }
    }
}
