//! The closed forms of `spec/equations.md` added by issue 12 (strength by loading direction, the
//! rigid-wall box, the IDT centre) and the audit's smaller points, each against a computation that
//! does not use the closed form: the static oracle on finite boxes, the homogenised periodic cell
//! with a scan over its bonds (the `hcpdem validate` rows), or a scan over every loading
//! direction. Run with `-- --nocapture` to see the numbers the spec quotes.

use hcpdem::calibrate::{self, TABLE2};
use hcpdem::contact::BondStrength;
use hcpdem::lab::{self, ValidationRow};
use hcpdem::lattice::LatticeKind;
use hcpdem::scene::{LoadKind, Scene};
use hcpdem::specimen;
use hcpdem::theory::{self, BondedHcp, IdtRows};

/// A rigid wall for the static oracle: 1e6 × the paper's kn (what `hcpdem validate`'s rows
/// `rigid_box.*` use).
const RIGID_WALL_KN_N_PER_M: f64 = 1.0e11;

/// A scene of `spec/scenes/` by file name.
fn paper_scene(file: &str) -> Scene {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("spec/scenes").join(file);
    Scene::from_file(&path).expect("scene parses")
}

/// The stiffness scene of the paper's size `c × r` (Sec. 2.1.3 for ks = 0, Sec. 2.2.3 for ks = kn).
fn stiffness_scene(ks_eq_kn: bool, c: u32, r: u32) -> Scene {
    if ks_eq_kn {
        paper_scene(&format!("sec2.2.3_hcp_ks_eq_kn_{c}x{r}.toml"))
    } else {
        paper_scene(&format!("sec2.1.3_hcp_ks0_{c}x{r}.toml"))
    }
}

fn validation_rows() -> Vec<ValidationRow> {
    lab::validate(false).expect("validate").rows
}

/// Every `strength.*` and `idt_centre.*` row of `hcpdem validate`: the closed form (`exact`)
/// against the homogenised periodic cell with a scan over its bonds (`static`). Both are exact for
/// the affine HCP lattice, so they differ by round-off only: the homogenised tensor agrees with
/// the exact one to 1e-12 (statics::homogenise's test), and inverting it for the strain multiplies
/// that by its condition number, a small constant for these ks/kn; measured 2.7e-15, tolerance
/// 1e-11.
#[test]
fn first_break_closed_forms_equal_the_homogenised_bond_scan() {
    let rows = validation_rows();
    let mut checked = Vec::new();
    let mut largest = 0.0f64;
    for r in rows.iter().filter(|r| r.case.starts_with("strength.") || r.case.starts_with("idt_centre.")) {
        let d = (r.static_over_exact - 1.0).abs();
        assert!(d < 1e-11, "{}: closed form {} vs homogenised {}", r.case, r.exact_theory, r.static_oracle);
        largest = largest.max(d);
        checked.push(r.case.as_str());
    }
    println!("{} first-break rows, largest |homogenised/closed form − 1| = {largest:.2e}", checked.len());
    for id in [
        "strength.hcp.ks0.confined_normal",
        "strength.hcp.ks0.confined_along",
        "strength.hcp.ks0.uniaxial_along",
        "strength.hcp.ks0.uniaxial_normal",
        "strength.hcp.ks_eq_kn.confined_along",
        "strength.hcp.table2_aggregate.pure_shear",
        "idt_centre.hcp.ks0.rows_horizontal",
        "idt_centre.hcp.ks0.rows_vertical",
        "idt_centre.hcp.table2_interface.rows_horizontal",
    ] {
        assert!(checked.contains(&id), "row {id} missing from hcpdem validate");
    }
    // ks = kn with rows vertical stretches no bond (ν = 0) and the bond test has no shear strength
    assert!(!checked.contains(&"idt_centre.hcp.ks_eq_kn.rows_vertical"));
}

/// Uniaxial tension along a bond is the weakest direction of uniaxial tension, and FBPS is the
/// worst orientation of pure shear: `calibrate::worst_bond_response` scans every direction in
/// 0.25° steps (0° and 45° among them) with the exact compliance. Same affine forces, other
/// code path: round-off only, 1e-12.
#[test]
fn uniaxial_along_a_bond_and_fbps_are_the_worst_directions() {
    let mut lattices: Vec<BondedHcp> = [0.0, 0.3, 1.0].iter().map(|k| BondedHcp::paper_bond_test(k * 1e5)).collect();
    lattices.push(BondedHcp::table2(&TABLE2[0]));
    for l in lattices {
        let bond = Some(BondStrength { tensile_n: l.tensile_n, shear_n: l.shear_n });
        let worst = |stress: [f64; 3]| {
            calibrate::worst_bond_response(
                LatticeKind::Hcp,
                l.kn_n_per_m,
                l.ks_n_per_m,
                l.radius_m,
                l.thickness_m,
                stress,
                bond,
            )
            .expect("not a mechanism")
            .2
        };
        let uniaxial = theory::fbub_uniaxial_along_bond_first_break_pa(&l).unwrap();
        assert!((worst([1.0, 0.0, 0.0]) / uniaxial - 1.0).abs() < 1e-12, "ks {}: uniaxial", l.ks_n_per_m);
        // normal to the rows is the strongest direction: no direction is stronger than FBUN
        let normal = theory::fbun_uniaxial_normal_to_rows_first_break_pa(&l).unwrap();
        assert!(normal >= uniaxial);
        if l.ks_n_per_m > 0.0 {
            let shear = theory::fbps_pure_shear_first_break_pa(&l).unwrap();
            assert!((worst([0.0, 0.0, 1.0]) / shear - 1.0).abs() < 1e-12, "ks {}: pure shear", l.ks_n_per_m);
        }
    }
}

/// BOXRW: with rigid frictionless walls and ks = 0 the confined box deforms affinely, so its
/// apparent modulus is the geometric factor (2c − 1)/(2c + 1)·H/(H − 2R) times M, at every size.
/// "Rigid" is kw = 1e11 = 1e6·kn: the wall springs' compliance then costs a relative 4.2e-7 at
/// 5 × 10 down to 2.6e-8 at 60 × 120 (measured; 3.4e-7 at 60 × 120 with kw = 1e10, below), and
/// the solve's round-off, ~rows·(kw/kn)·ε (tests/statics/properties.rs), stays below 3e-8;
/// tolerance 1e-6. With ks = kn the
/// two corner balls held by one inclined bond rotate, so the box is softer than BOXRW by a
/// corner effect that shrinks with size (measured −0.53% at 5×10, −3.1e-5 at 60×120).
#[test]
fn rigid_wall_box_deficit_is_geometric() {
    let mut corner_gap = Vec::new();
    for ks_eq_kn in [false, true] {
        for (c, r) in [(5, 10), (10, 20), (20, 40), (40, 80), (60, 120)] {
            let mut scene = stiffness_scene(ks_eq_kn, c, r);
            scene.walls.kn_n_per_m = Some(RIGID_WALL_KN_N_PER_M);
            let (rep, _, _) = lab::run_static(&scene).expect("static");
            let (kn, ks) = (scene.contacts.kn_n_per_m, scene.contacts.ks_n_per_m);
            let closed = theory::boxrw_hcp_rigid_wall_box_modulus_pa(c, r, kn, ks, 1.0);
            let ratio = rep.apparent_modulus_pa / closed;
            println!(
                "ks = kn: {ks_eq_kn:5}  {c:>3}x{r:<3}  static {:.6} Pa  BOXRW {closed:.6} Pa  ratio {ratio:.9}",
                rep.apparent_modulus_pa
            );
            if ks_eq_kn {
                assert!(ratio < 1.0 && ratio > 0.99, "{c}x{r}: {ratio}");
                corner_gap.push(1.0 - ratio);
            } else {
                assert!((ratio - 1.0).abs() < 1e-6, "{c}x{r}: static {} vs BOXRW {closed}", rep.apparent_modulus_pa);
            }
        }
    }
    assert!(corner_gap.windows(2).all(|w| w[1] < w[0]), "the corner effect shrinks with size: {corner_gap:?}");
    // the audit's figure: kw = 1e10 at 60 × 120 gives 128,996 of M = 129,904 Pa
    let mut scene = stiffness_scene(false, 60, 120);
    scene.walls.kn_n_per_m = Some(1e10);
    let (rep, _, _) = lab::run_static(&scene).expect("static");
    let closed = theory::boxrw_hcp_rigid_wall_box_modulus_pa(60, 120, 1e5, 0.0, 1.0);
    println!("60x120 kw = 1e10: static {:.3} Pa, BOXRW {closed:.3} Pa", rep.apparent_modulus_pa);
    assert!((rep.apparent_modulus_pa / closed - 1.0).abs() < 1e-4);
}

/// FBCN on a finite box: with rigid walls and ks = 0 every inclined bond of the confined tension
/// box carries the same force (affine), so the box's first-break stress, measured as wall force
/// over W, is FBCN × (2c − 1)/(2c + 1) (the top wall's force is carried over (2c − 1)·R of
/// lattice width, BOXRW). Tolerance as for BOXRW: 1e-6 (measured 4.3e-7 at 40 × 80).
#[test]
fn rigid_wall_box_first_break_is_the_infinite_lattice_one() {
    for (c, r) in [(40, 80), (13, 7)] {
        let mut scene = paper_scene("sec2.3.3_bond_hcp_ks0_40x80.toml");
        (scene.lattice.columns, scene.lattice.rows) = (c, r);
        scene.walls.kn_n_per_m = Some(RIGID_WALL_KN_N_PER_M);
        assert_eq!(scene.load.kind, LoadKind::ConfinedTension);
        let (rep, _, _) = lab::run_static(&scene).expect("static");
        let l = BondedHcp::paper_bond_test(0.0);
        let expected = theory::fbcn_confined_normal_to_rows_first_break_pa(&l).unwrap() * (2.0 * c as f64 - 1.0)
            / (2.0 * c as f64 + 1.0);
        let got = rep.first_break_stress_pa.expect("a bond breaks");
        println!("{c}x{r} rigid walls: first break {got:.9} Pa, FBCN·(2c−1)/(2c+1) = {expected:.9} Pa");
        assert!((got / expected - 1.0).abs() < 1e-6, "{c}x{r}: {got} vs {expected}");
    }
}

/// Item 5 of issue 12: the wall stiffness that makes the static 60 × 120 box reproduce one of the
/// paper's DEM values misses the other. The box modulus grows monotonically with kw; each fit is
/// an Illinois (regula falsi) solve on ln kw to |E − target| < 1e-7·target. The paper's values
/// are printed to 0.1 kPa, so a fit is known to ±0.05 kPa: the mismatch asserted (> 1%) is 20×
/// that.
#[test]
fn one_wall_stiffness_cannot_reproduce_both_60x120_values() {
    let modulus = |ks_eq_kn: bool, kw: f64| {
        let mut scene = stiffness_scene(ks_eq_kn, 60, 120);
        scene.walls.kn_n_per_m = Some(kw);
        lab::run_static(&scene).expect("static").0.apparent_modulus_pa
    };
    let fit = |ks_eq_kn: bool, target: f64| {
        let f = |ln_kw: f64| modulus(ks_eq_kn, ln_kw.exp()) - target;
        let (mut a, mut b) = ((3.0e4f64).ln(), (1.0e7f64).ln());
        let (mut fa, mut fb) = (f(a), f(b));
        assert!(fa < 0.0 && fb > 0.0, "bracket");
        for _ in 0..60 {
            let c = b - fb * (b - a) / (fb - fa);
            let fc = f(c);
            if fc.abs() < 1e-7 * target {
                return c.exp();
            }
            if fc * fb < 0.0 {
                (a, fa) = (b, fb);
            } else {
                fa *= 0.5;
            }
            (b, fb) = (c, fc);
        }
        panic!("no convergence");
    };
    let kw_ks0 = fit(false, 124.9e3);
    let kw_bonded = fit(true, 168.5e3);
    let bonded_at_kw_ks0 = modulus(true, kw_ks0);
    let ks0_at_kw_bonded = modulus(false, kw_bonded);
    println!("kw reproducing 124.9 kPa (ks = 0): {kw_ks0:.5e} N/m; with it ks = kn gives {bonded_at_kw_ks0:.1} Pa");
    println!("kw reproducing 168.5 kPa (ks = kn): {kw_bonded:.5e} N/m; with it ks = 0 gives {ks0_at_kw_bonded:.1} Pa");
    assert!((kw_ks0 / 1e5 - 1.0).abs() < 0.03, "kw = kn fits the ks = 0 value: {kw_ks0}");
    assert!(168.5e3 / bonded_at_kw_ks0 - 1.0 > 0.01);
    assert!(ks0_at_kw_bonded / 124.9e3 - 1.0 > 0.01);
}

/// IDTC/IDTD: the disc-centre state is σyy = −3σxx, and along the loaded diameter the compression
/// grows towards the platens. With rows horizontal the 0° bonds stretch by (σxx − νσyy)/E, which
/// grows with it (first break away from the centre); with rows vertical the inclined bonds stretch
/// by (σyy(1 − 3ν) + σxx(3 − ν))/(4E), largest at the centre for ν < 1/3 and constant for ν = 1/3.
/// Checked with the affine bond forces of the exact compliance; tolerance round-off, 1e-12.
#[test]
fn idt_bond_tension_along_the_loaded_diameter() {
    let (d, p, t) = (0.1, 1.0e3, 0.063);
    let centre = theory::idtc_disc_centre_stress_pa(p, d, t);
    assert!((centre[1] / centre[0] + 3.0).abs() < 1e-12);
    for ks in [0.0, 0.5e5] {
        let c = theory::exact_stiffness(LatticeKind::Hcp, 1e5, ks, t);
        let s = c.compliance().unwrap();
        // the largest bond tension with rows horizontal (stress as is) and rows vertical (x ↔ y)
        let tension = |stress: [f64; 3], vertical: bool| {
            let st = if vertical { [stress[1], stress[0], 0.0] } else { stress };
            let strain = [0, 1, 2].map(|a| (0..3).map(|b| s[a][b] * st[b]).sum::<f64>());
            theory::affine_bond_forces(LatticeKind::Hcp, 1e5, ks, 0.01, strain)
                .iter()
                .map(|f| f.0)
                .fold(f64::MIN, f64::max)
        };
        let along = |y: f64| theory::idtd_disc_diameter_stress_pa(p, d, t, y);
        let (h0, v0) = (tension(along(0.0), false), tension(along(0.0), true));
        for y in [0.1 * d, 0.25 * d, 0.4 * d] {
            let (h, v) = (tension(along(y), false), tension(along(y), true));
            println!(
                "ks/kn {:.1} y/D {:.2}: rows horizontal {:.4}×centre, rows vertical {:.4}×centre",
                ks / 1e5,
                y / d,
                h / h0,
                v / v0
            );
            assert!(h > h0);
            if ks == 0.0 {
                assert!((v / v0 - 1.0).abs() < 1e-12);
            } else {
                assert!(v < v0);
            }
        }
    }
    // the centre's first break against Eq. (21), rows horizontal, ks = 0: one third
    let l = BondedHcp::paper_bond_test(0.0);
    let h = theory::idtb_centre_first_break_pa(IdtRows::Horizontal, &l).unwrap();
    assert!((h / l.eq21_pa() - 1.0 / 3.0).abs() < 1e-12);
    // Sec. 4.3: the splitting stress S_t = 2P/(πDt) of the paper's peak forces (lab 6.25, 10.12,
    // 10.81 kN; its DEM 6.21, 9.96, 10.56 kN; D = 100 mm, t = 63 mm) is below a third of the
    // centre's first break of a lattice of Table 2's weakest phase (interface), rows horizontal
    let rows = validation_rows();
    let interface = rows.iter().find(|r| r.case == "idt_centre.hcp.table2_interface.rows_horizontal").unwrap();
    for peak_n in [6.25e3, 10.12e3, 10.81e3, 6.21e3, 9.96e3, 10.56e3] {
        let st = theory::idtc_disc_centre_stress_pa(peak_n, 0.1, 0.063)[0];
        println!(
            "peak {peak_n:.0} N: S_t = {st:.4e} Pa, interface first break / S_t = {:.2}",
            interface.exact_theory / st
        );
        assert!(interface.exact_theory / st > 3.0);
    }
}

/// Items 1, 7, 10, 11 of issue 12 and Sec. 3's packing claim: arithmetic on the paper's own
/// numbers through the crate's functions (each tolerance says what it covers).
#[test]
fn audit_points_on_the_papers_numbers() {
    // T2NU: ν = E/(2G) − 1 holds for the lattice with its 2D E and G = μ (round-off)
    for ks in [0.0, 0.3, 1.0, 2.4] {
        let (_, mu) = theory::hcp_lame_pa(1.0, ks, 1.0);
        let nu = theory::t2_poisson(theory::hcp_young_pa(1.0, ks, 1.0), mu);
        assert!((nu - theory::hcp_poisson(1.0, ks)).abs() < 1e-14, "ks/kn {ks}");
    }
    // T2KSTAR: kn/ks = 2(1 + ν) = 2.4 gives the lattice ν = 0.1707, not 0.2
    let k = theory::t2_stiffness_ratio(0.2);
    let nu = theory::hcp_poisson(k, 1.0);
    println!("T2KSTAR: k* = {k} gives the lattice ν = {nu:.5}");
    assert!((nu - 0.2).abs() > 0.02);
    // item 7: the interface ks of Table 2 is the harmonic mean with the printed mastic ks (3.05e6),
    // not with kn/k* = 2.37e6; printed values carry 3 digits, so 0.1% and > 20%
    let (agg, mas, int) = (&TABLE2[0], &TABLE2[1], &TABLE2[2]);
    let with_printed = theory::eq22_interface_harmonic(agg.ks_n_per_m, mas.ks_n_per_m);
    let with_kstar = theory::eq22_interface_harmonic(agg.ks_n_per_m, theory::t2_ks(mas.kn_n_per_m, mas.kstar));
    println!(
        "interface ks: printed {:.3e}, harmonic with mastic ks 3.05e6 {with_printed:.5e}, with kn/k* {with_kstar:.5e}",
        int.ks_n_per_m
    );
    assert!((with_printed / int.ks_n_per_m - 1.0).abs() < 1e-3);
    assert!((with_kstar / int.ks_n_per_m - 1.0).abs() > 0.2);
    // item 10: Eq. (20) with T_F and T_σ·S swapped is Eq. (21) (round-off)
    let swapped = theory::eq20s_hcp_tensile_strength_swapped_pa(0.5, 0.01, 1.0);
    assert!((swapped / theory::eq21_hcp_tensile_strength_pa(0.5, 0.01, 1.0) - 1.0).abs() < 1e-14);
    // item 11: Eq. 23 at ks = kn, φ = 15°. Since cos φ − (sin φ/sin θ) cos θ = sin(θ − φ)/sin θ, at
    // φ = 15° both terms carry sin 15°/sin 30°: E = (sin 15°/sin 30°)(2√3/3 + 3√3/4)·kn
    let phi = 15f64.to_radians();
    let e23 = theory::eq23_paper_anisotropy_pa(phi, 1e5, 1e5, 1.0);
    let s3 = 3f64.sqrt();
    let simplified = phi.sin() / 0.5 * (2.0 * s3 / 3.0 + 3.0 * s3 / 4.0) * 1e5;
    println!("Eq. 23 at ks = kn, φ = 15°: {e23:.3} Pa");
    assert!((e23 / simplified - 1.0).abs() < 1e-12);
    assert_eq!(e23.round(), 127_015.0);
    // Sec. 3: HCP fills π/(2√3) = 0.9069 of the plane, the square packing π/4 = 0.7854
    let fill = |kind: LatticeKind| std::f64::consts::PI / kind.area_per_ball_m2(1.0);
    println!("packing fraction: HCP {:.4}, SCC {:.4}", fill(LatticeKind::Hcp), fill(LatticeKind::Scc));
    assert!((fill(LatticeKind::Hcp) - std::f64::consts::PI / (2.0 * s3)).abs() < 1e-15);
    assert!((fill(LatticeKind::Scc) - std::f64::consts::FRAC_PI_4).abs() < 1e-15);
    // item 9: the step counts' saving, 1 − 21.4e6/(88,489 × 142,266)
    let naive = (specimen::PAPER_BALLS * specimen::PAPER_PEBBLES) as f64;
    let saving = 1.0 - 21.4e6 / naive;
    println!("search steps: naive {naive:.0}, saving of the narrowed search {:.3}%", 100.0 * saving);
    assert!((saving - 0.989).abs() > 0.009);
}

/// The bond test turned through 90° (`hcpdem validate`, rows `bond.hcp.*.along_rows.*`): the right
/// wall touches only the odd rows, so it pulls on half the rows, and the first bond to break is the
/// last horizontal bond of a pulled row, next to the moving wall; its stress is 59% (ks = 0) and
/// 58% (ks = kn) of FBCR, against 77% and 62% of FBCN for the paper's direction.
#[test]
fn box_pulled_along_the_rows_breaks_at_a_pulled_row_end() {
    use hcpdem::statics::{self, RotationDofs};
    for file in ["sec2.3.3_bond_hcp_ks0_40x80.toml", "sec2.3.3_bond_hcp_ks_eq_kn_40x80.toml"] {
        let scene = paper_scene(file);
        let (lattice, model) = scene.build().expect("model");
        let right = model.wall_index("right").expect("a right wall");
        let mut disp = vec![[0.0; 2]; model.walls.len()];
        disp[right] = [scene.load.strain * lattice.width_m, 0.0];
        let sol = statics::solve(&model, &disp, RotationDofs::Auto, &[]).expect("static");
        let (_, first) = lab::first_break(&model, &sol.contact_fn_n, &sol.contact_fs_n).expect("a bond breaks");
        let c = scene.lattice.columns;
        let (ball_i, ball_j) = ((first.i % c, first.i / c), (first.j % c, first.j / c));
        println!("{file} pulled along the rows: first break {ball_i:?}–{ball_j:?} (column, row), {:?}", first.mode);
        assert_eq!(ball_i.1, ball_j.1, "a horizontal bond");
        assert_eq!(ball_j.0, c - 1, "at the row's right end");
        assert_eq!(ball_j.1 % 2, 1, "of an odd row, which the right wall touches");
        let touches_right = model.wall_contacts.iter().any(|w| w.wall as usize == right && w.ball == first.j);
        assert!(touches_right);
    }
}

/// Which strength Table 2's springs reach first (the spec's "tension governs" / "shear"): a
/// first break equal to the one with the other strength removed (set infinite) is that mode's.
/// Same closed form both ways, so exact equality.
#[test]
fn table2_failure_modes() {
    let tension_only = |l: &BondedHcp| BondedHcp { shear_n: f64::INFINITY, ..*l };
    let shear_only = |l: &BondedHcp| BondedHcp { tensile_n: f64::INFINITY, ..*l };
    let aggregate = BondedHcp::table2(&TABLE2[0]);
    for f in [
        theory::fbcn_confined_normal_to_rows_first_break_pa,
        theory::fbcr_confined_along_rows_first_break_pa,
        theory::fbub_uniaxial_along_bond_first_break_pa,
        theory::fbun_uniaxial_normal_to_rows_first_break_pa,
        theory::fbps_pure_shear_first_break_pa,
    ] {
        assert_eq!(f(&aggregate), f(&tension_only(&aggregate)), "aggregate: tension governs");
    }
    for m in &TABLE2 {
        let l = BondedHcp::table2(m);
        let horizontal = theory::idtb_centre_first_break_pa(IdtRows::Horizontal, &l);
        let vertical = theory::idtb_centre_first_break_pa(IdtRows::Vertical, &l);
        assert_eq!(
            horizontal,
            theory::idtb_centre_first_break_pa(IdtRows::Horizontal, &tension_only(&l)),
            "{}",
            m.name
        );
        assert_eq!(vertical, theory::idtb_centre_first_break_pa(IdtRows::Vertical, &shear_only(&l)), "{}", m.name);
        let tension_vertical = theory::idtb_centre_first_break_pa(IdtRows::Vertical, &tension_only(&l)).unwrap();
        println!(
            "{}: IDT centre rows horizontal {:.4e} Pa (tension), rows vertical {:.4e} Pa (shear; tension alone {tension_vertical:.4e} Pa)",
            m.name,
            horizontal.unwrap(),
            vertical.unwrap()
        );
        assert!(tension_vertical > vertical.unwrap());
    }
}

// ---------------------------------------------------------------- media without shear stiffness
// `Stiffness2d::young_pa` and `poisson` fall back, when the compliance does not exist, to the 2×2
// normal block if the load's direction decouples shear; every spec vector has an invertible
// tensor, so cargo-mutants (docs/mutants.md) found that branch unchecked. Expected values are
// hand computations stated beside each case; the scales are powers of two, so a scaled medium must
// give exactly the scaled answer (the fallback's thresholds are relative to the largest entry).

#[test]
fn media_without_shear_stiffness_young_and_poisson() {
    // SCC with k_s = 0 (C = diag(k_n, k_n, 0)/t) along an axis is a bar: E = k_n/t = 4e5 Pa, ν = 0
    let scc = theory::exact_stiffness(LatticeKind::Scc, 2.0e5, 0.0, 0.5);
    assert!((scc.young_pa(0.0) / 4.0e5 - 1.0).abs() < 4.0 * f64::EPSILON, "{}", scc.young_pa(0.0));
    assert_eq!(scc.poisson(0.0), 0.0);
    // no shear stiffness, normal block [[3, 1/2], [1/2, 2]] Pa: its inverse is
    // [[2, −1/2], [−1/2, 3]]/5.75, so along x E = 5.75/2 = 2.875 Pa and ν = (1/2)/2 = 0.25
    let coupled = [[3.0, 0.5, 0.0], [0.5, 2.0, 0.0], [0.0, 0.0, 0.0]];
    // shear coupled to ε_yy only (rows 2 and 3 equal): under σ_xx alone ε_yy and γ are undetermined,
    // a mechanism under that load: E = 0, ν = NaN; likewise with shear coupled to ε_xx only
    let shear_with_y = [[1.0, 0.0, 0.0], [0.0, 1.0, 1.0], [0.0, 1.0, 1.0]];
    let shear_with_x = [[1.0, 0.0, 1.0], [0.0, 1.0, 0.0], [1.0, 0.0, 1.0]];
    for scale in [1.0, 2f64.powi(-66), 2f64.powi(66)] {
        let medium = |c: [[f64; 3]; 3]| theory::Stiffness2d { c: c.map(|row| row.map(|v| v * scale)) };
        let m = medium(coupled);
        // a 2×2 solve and a reciprocal: 4 ulp
        assert!((m.young_pa(0.0) / (2.875 * scale) - 1.0).abs() < 4.0 * f64::EPSILON, "scale {scale}");
        assert!((m.poisson(0.0) - 0.25).abs() < 4.0 * f64::EPSILON, "scale {scale}: {}", m.poisson(0.0));
        for c in [shear_with_y, shear_with_x] {
            assert_eq!(medium(c).young_pa(0.0), 0.0, "scale {scale}: {c:?}");
            assert!(medium(c).poisson(0.0).is_nan(), "scale {scale}: {c:?}");
        }
    }
}

#[test]
fn confined_first_break_beyond_the_largest_stress_is_none() {
    // T_f = 1e308 N on bonds of R = 1e-5 m: the confined HCP lattice (k_s = 0) first breaks at
    // σ* = √3·T_f/(2Rt) ≈ 8.7e312 Pa (Paper Eq. (21)), beyond f64: no finite stress, so None
    let s = theory::confined_first_break_pa(LatticeKind::Hcp, 1e5, 0.0, 1e-5, 1.0, 1e308, f64::INFINITY, true);
    assert_eq!(s, None);
    // 1e8 times weaker bonds break at a finite stress: Eq. (21) to round-off (1e-12)
    let s = theory::confined_first_break_pa(LatticeKind::Hcp, 1e5, 0.0, 1e-5, 1.0, 1e300, f64::INFINITY, true);
    let eq21 = theory::eq21_hcp_tensile_strength_pa(1e300, 1e-5, 1.0);
    assert!((s.expect("finite") / eq21 - 1.0).abs() < 1e-12);
}
