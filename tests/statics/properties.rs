//! Properties of the static oracle (issue 2 §7): linearity, scale invariance, isotropy,
//! convergence with size, equilibrium on every solve, extremes of stiffness, contrast and size.
//! Case counts are kept small so the suite stays fast in release; each tolerance says why.

use hcpdem::lab::{self, ConfinedReport};
use hcpdem::lattice::{BoxLattice, LatticeKind, PeriodicLattice};
use hcpdem::model::Model;
use hcpdem::scene::{LoadKind, Scene};
use hcpdem::statics::{self, RotationDofs, StaticSolution, homogenise};
use hcpdem::theory;
use proptest::prelude::*;
use quickcheck::quickcheck;

use super::support::{bonded_law, law, pins, scene, top_moved, two_region_model};

const EPS: f64 = f64::EPSILON;

/// Residual bound of a well-conditioned solve: the element-by-element net force on every ball,
/// relative to the applied wall forces. Measured ≤ 1e-14 on every lattice of the paper; 1e-11
/// leaves room for the 200 × 400 lattice (80 000 balls) and stiffness ratios up to 10.
const RESIDUAL_MAX: f64 = 1e-11;

fn kind_strategy() -> impl Strategy<Value = LatticeKind> {
    prop_oneof![Just(LatticeKind::Hcp), Just(LatticeKind::Scc)]
}

fn run(s: &Scene) -> (ConfinedReport, Model, StaticSolution) {
    lab::run_static(s).expect("static solve")
}

#[allow(clippy::too_many_arguments)]
fn confined(
    kind: LatticeKind,
    columns: u32,
    rows: u32,
    radius_m: f64,
    kn: f64,
    ks: f64,
    wall_kn: f64,
    load: LoadKind,
    strain: f64,
    tf: f64,
) -> (ConfinedReport, Model, StaticSolution) {
    run(&scene(kind, columns, rows, radius_m, 1.0, kn, ks, wall_kn, load, strain, Some((tf, 1e30))))
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs().max(f64::MIN_POSITIVE)
}

fn max_abs(v: &[f64]) -> f64 {
    v.iter().fold(0.0f64, |m, x| m.max(x.abs()))
}

/// `K·u − f` from the assembled matrix (lower triangle, used symmetrically), relative to `‖f‖`:
/// a check of the solve that does not go through the solver's own residual.
fn matrix_residual(model: &Model, disp: &[[f64; 2]], sol: &StaticSolution, pinned: &[u32]) -> f64 {
    let asm = statics::assemble(model, disp, RotationDofs::Auto, pinned).expect("assemble");
    let n = asm.rhs.len();
    let mut u = vec![0.0; n];
    for b in 0..model.balls.len() {
        let vals = [sol.ux_m[b], sol.uy_m[b], sol.rotation_rad[b] * model.balls.radius_m[b]];
        for (k, v) in vals.iter().enumerate().take(asm.per_ball) {
            let d = asm.dof_index[b * asm.per_ball + k];
            if d != usize::MAX {
                u[d] = *v;
            }
        }
    }
    let a = asm.matrix.as_ref();
    let (col_ptr, row_idx, val) = (a.symbolic().col_ptr(), a.symbolic().row_idx(), a.val());
    let mut ku = vec![0.0; n];
    for j in 0..n {
        for p in col_ptr[j]..col_ptr[j + 1] {
            let i = row_idx[p];
            ku[i] += val[p] * u[j];
            if i != j {
                ku[j] += val[p] * u[i];
            }
        }
    }
    let r: f64 = ku.iter().zip(&asm.rhs).map(|(a, b)| (a - b).powi(2)).sum::<f64>().sqrt();
    r / asm.rhs.iter().map(|x| x * x).sum::<f64>().sqrt()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]

    /// Scaling every stiffness by `a` scales every force and the modulus by `a` and leaves the
    /// displacements unchanged, for kn from 1 to 1e12 and ks/kn from 0 to 10. Tolerance 1e-10:
    /// both solves are backward stable to ~1e-15; the matrix entries differ by the factor `a` only.
    #[test]
    fn linear_in_stiffness(kind in kind_strategy(), columns in 2u32..10, rows in 2u32..14,
                           log_kn in 0.0f64..12.0, ratio in 0.0f64..10.0, log_a in -3.0f64..3.0) {
        let (kn, a) = (10f64.powf(log_kn), 10f64.powf(log_a));
        let ks = if kind == LatticeKind::Scc && ratio < 1e-3 { 0.0 } else { ratio * kn };
        let (r1, _, s1) = confined(kind, columns, rows, 0.01, kn, ks, kn, LoadKind::ConfinedCompression, 1e-4, 1.0);
        let (r2, _, s2) = confined(kind, columns, rows, 0.01, a * kn, a * ks, a * kn, LoadKind::ConfinedCompression, 1e-4, 1.0);
        prop_assert!(rel(r2.apparent_modulus_pa, a * r1.apparent_modulus_pa) < 1e-10);
        let scale = max_abs(&s1.contact_fn_n).max(max_abs(&s1.contact_fs_n));
        for (f1, f2) in s1.contact_fn_n.iter().zip(&s2.contact_fn_n).chain(s1.contact_fs_n.iter().zip(&s2.contact_fs_n)) {
            prop_assert!((f2 - a * f1).abs() <= 1e-10 * a * scale);
        }
        prop_assert!(s1.relative_residual < RESIDUAL_MAX && s2.relative_residual < RESIDUAL_MAX);
    }

    /// Forces are proportional to the strain, the modulus independent of it, and confined tension
    /// gives exactly the negated forces of confined compression (the load vector is negated and the
    /// solve is sign-symmetric: 1e-14 of the largest force).
    #[test]
    fn linear_in_strain_and_tension_is_negated_compression(kind in kind_strategy(), columns in 2u32..10, rows in 2u32..14,
                                                           ratio in 0.0f64..3.0, log_e in -8.0f64..-1.0) {
        let e = 10f64.powf(log_e);
        let ks = if kind == LatticeKind::Scc && ratio < 1e-3 { 0.0 } else { ratio * 1e5 };
        let (c1, _, s1) = confined(kind, columns, rows, 0.01, 1e5, ks, 1e5, LoadKind::ConfinedCompression, e, 1.0);
        let (c2, _, s2) = confined(kind, columns, rows, 0.01, 1e5, ks, 1e5, LoadKind::ConfinedCompression, 1e-4, 1.0);
        let (t1, _, s3) = confined(kind, columns, rows, 0.01, 1e5, ks, 1e5, LoadKind::ConfinedTension, e, 1.0);
        prop_assert!(rel(c1.apparent_modulus_pa, c2.apparent_modulus_pa) < 1e-10);
        prop_assert!(rel(t1.apparent_modulus_pa, c1.apparent_modulus_pa) < 1e-14);
        let scale = max_abs(&s1.contact_fn_n).max(max_abs(&s1.contact_fs_n));
        for k in 0..s1.contact_fn_n.len() {
            prop_assert!((s1.contact_fn_n[k] * 1e-4 / e - s2.contact_fn_n[k]).abs() <= 1e-10 * scale * 1e-4 / e);
            prop_assert!((s3.contact_fn_n[k] + s1.contact_fn_n[k]).abs() <= 1e-14 * scale);
            prop_assert!((s3.contact_fs_n[k] + s1.contact_fs_n[k]).abs() <= 1e-14 * scale);
        }
        prop_assert!(s1.relative_residual < RESIDUAL_MAX && s3.relative_residual < RESIDUAL_MAX);
    }

    /// The modulus does not depend on the ball radius (R from 1e-6 m to 10 m); forces scale with R
    /// (the same strain is a displacement ∝ R). 1e-10: rotations are carried as R·ω, so the
    /// matrix is the same up to rounding of the geometry.
    #[test]
    fn invariant_under_scaling_radius(kind in kind_strategy(), columns in 2u32..10, rows in 2u32..14,
                                      ratio in 0.0f64..3.0, log_r in -6.0f64..1.0) {
        let r = 10f64.powf(log_r);
        let ks = if kind == LatticeKind::Scc && ratio < 1e-3 { 0.0 } else { ratio * 1e5 };
        let (a, _, sa) = confined(kind, columns, rows, 0.01, 1e5, ks, 1e5, LoadKind::ConfinedCompression, 1e-4, 1.0);
        let (b, _, sb) = confined(kind, columns, rows, r, 1e5, ks, 1e5, LoadKind::ConfinedCompression, 1e-4, 1.0);
        prop_assert!(rel(b.apparent_modulus_pa, a.apparent_modulus_pa) < 1e-10);
        let scale = max_abs(&sa.contact_fn_n);
        for (fa, fb) in sa.contact_fn_n.iter().zip(&sb.contact_fn_n) {
            prop_assert!((fb / r - fa / 0.01).abs() <= 1e-10 * scale / 0.01);
        }
        prop_assert!(sb.relative_residual < RESIDUAL_MAX);
    }

    /// The static SCC box modulus equals the exact finite-box formula
    /// rows/(t((rows − 1)/kn + 2/kw)) to 1e-12 for any size, ks ≤ kn and wall stiffness within a
    /// factor 100 of kn. A wall contrast c costs ~rows·c·ε to cancellation (see spec/cases.json),
    /// and ks > kn widens the spread of the rotational eigenvalues (the SCC gear mode is pinned at
    /// one ball only), so the bound grows by (1 + ks/kn): measured 1.08e-12 at 5 × 35, ks/kn = 6.7.
    #[test]
    fn scc_box_equals_exact_series_formula(columns in 1u32..30, rows in 2u32..60, ratio in 0.0f64..10.0,
                                           log_w in -2.0f64..2.0, tension in any::<bool>()) {
        let (kn, kw) = (1e5, 1e5 * 10f64.powf(log_w));
        let ks = if ratio < 1e-3 { 0.0 } else { ratio * kn };
        let load = if tension { LoadKind::ConfinedTension } else { LoadKind::ConfinedCompression };
        let (rep, _, sol) = confined(LatticeKind::Scc, columns, rows, 0.01, kn, ks, kw, load, 1e-4, 0.5);
        let exact = theory::scc_box_confined_modulus_pa(rows, kn, kw, 1.0);
        let c = (kn / kw).max(kw / kn);
        let bound = 1e-12_f64.max(10.0 * EPS * rows as f64 * c) * if ratio > 1.0 { 1.0 + ratio } else { 1.0 };
        prop_assert!(rel(rep.apparent_modulus_pa, exact) < bound,
            "{} vs {exact}", rep.apparent_modulus_pa);
        if tension {
            // every vertical bond carries the column force: first break exactly at Eq. (19)
            // (the same bound: the break stress is T_f/F_max times the stress, both carrying that error)
            let fb = rep.first_break_stress_pa.unwrap();
            let eq19 = theory::eq19_scc_tensile_strength_pa(0.5, 0.01, 1.0);
            prop_assert!(rel(fb, eq19) < 2.0 * bound, "first break {fb} vs {eq19}");
        }
        prop_assert!(sol.relative_residual < RESIDUAL_MAX);
    }

    /// The first-break stress is linear in T_f (λ = T_f/F_n for the same most loaded bond).
    #[test]
    fn first_break_scales_with_tf(kind in kind_strategy(), columns in 2u32..10, rows in 2u32..14,
                                  ratio in 0.0f64..2.0, log_tf in -3.0f64..3.0) {
        let tf = 10f64.powf(log_tf);
        let ks = if kind == LatticeKind::Scc && ratio < 1e-3 { 0.0 } else { ratio * 1e5 };
        let (a, _, _) = confined(kind, columns, rows, 0.01, 1e5, ks, 1e5, LoadKind::ConfinedTension, 1e-4, 1.0);
        let (b, _, _) = confined(kind, columns, rows, 0.01, 1e5, ks, 1e5, LoadKind::ConfinedTension, 1e-4, tf);
        prop_assert!(rel(b.first_break_stress_pa.unwrap(), tf * a.first_break_stress_pa.unwrap()) < 1e-13);
        // the broken contact is at its strength (which contact among exact ties — every SCC vertical
        // bond — wins depends on rounding, so only the force is compared)
        let broken = b.first_break.as_ref().unwrap();
        prop_assert!(rel(broken.fn_n, tf) < 1e-13 || rel(broken.fs_n.abs(), 1e30) < 1e-13);
    }

    /// The homogenised HCP tensor is isotropic: the same in every rotated frame, and equal to the
    /// exact λ, μ; the SCC tensor's constrained modulus at 45° is (kn + ks)/(2t), not kn/t.
    /// 1e-11 of the largest entry: a periodic-cell solve and a tensor rotation, all rounding.
    #[test]
    fn hcp_is_isotropic_and_scc_is_not(log_kn in 0.0f64..12.0, ratio in 0.0f64..10.0, phi in 0.0f64..6.3) {
        let kn = 10f64.powf(log_kn);
        let h = homogenise(&PeriodicLattice::new(LatticeKind::Hcp, 4, 4, 0.01).unwrap(), kn, ratio * kn, 1.0).unwrap();
        prop_assert!(h.stiffness.relative_difference(&h.stiffness.rotated(phi)) < 1e-11);
        prop_assert!(h.stiffness.relative_difference(&theory::exact_stiffness(LatticeKind::Hcp, kn, ratio * kn, 1.0)) < 1e-11);
        let ks = (ratio + 0.01) * kn;
        let s = homogenise(&PeriodicLattice::new(LatticeKind::Scc, 4, 4, 0.01).unwrap(), kn, ks, 1.0).unwrap();
        let e45 = s.stiffness.constrained_modulus_pa(std::f64::consts::FRAC_PI_4);
        prop_assert!(rel(e45, (kn + ks) / 2.0) < 1e-11);
        prop_assert!(rel(s.stiffness.constrained_modulus_pa(0.0), kn) < 1e-11);
    }

    /// K·u = f checked from the assembled matrix (independent of the solver's own residual), and
    /// the reported residual small, on random lattices with random stiffness ratios.
    #[test]
    fn equilibrium_residual_small(kind in kind_strategy(), extra_columns in 0u32..11, rows in 2u32..16,
                                  ratio in 0.0f64..10.0, log_w in -1.0f64..1.0) {
        // a 1-column HCP box with ks > 0 has a gear mode (see quickcheck_wall_forces_and_energy_balance)
        let columns = if kind == LatticeKind::Hcp { 2 } else { 1 } + extra_columns;
        let ks = if kind == LatticeKind::Scc && ratio < 1e-3 { 0.0 } else { ratio * 1e5 };
        let kw = 1e5 * 10f64.powf(log_w);
        let (rep, model, sol) = confined(kind, columns, rows, 0.01, 1e5, ks, kw, LoadKind::ConfinedCompression, 1e-4, 1.0);
        prop_assert!(sol.relative_residual < RESIDUAL_MAX);
        let disp = top_moved(-1e-4 * rep.height_m);
        prop_assert!(matrix_residual(&model, &disp, &sol, pins(kind)) < RESIDUAL_MAX);
    }
}

/// Global balance (the walls' forces sum to zero: the balls are in equilibrium) and energy
/// balance (½·F_top·Δ equals the strain energy stored in every spring) on random lattices.
/// Both are computed from the reported forces only. 1e-10 relative: sums of ~1e3 terms.
fn balance_holds(seed: u64) -> bool {
    let kind = if seed.is_multiple_of(2) { LatticeKind::Hcp } else { LatticeKind::Scc };
    // HCP needs 2 columns: a 1-column HCP box is a zig-zag chain whose rotations have a force-free
    // alternating ("gear") mode when ks > 0, which the solver rightly refuses (singular matrix).
    let columns = if kind == LatticeKind::Hcp { 2 } else { 1 } + (seed / 2 % 9) as u32;
    let rows = 2 + (seed / 18 % 11) as u32;
    let ratio = (seed / 198 % 7) as f64 * 0.5;
    let (kn, ks, kw) = (1e5, ratio * 1e5, 1e5 * (1.0 + (seed / 1386 % 5) as f64));
    let (rep, model, sol) = confined(kind, columns, rows, 0.01, kn, ks, kw, LoadKind::ConfinedCompression, 1e-4, 1.0);
    let (fx, fy): (f64, f64) = sol.wall_force_n.iter().fold((0.0, 0.0), |a, f| (a.0 + f[0], a.1 + f[1]));
    let scale = rep.top_wall_force_n.abs();
    let balanced = fx.abs() < 1e-10 * scale && fy.abs() < 1e-10 * scale;
    let mut energy = 0.0;
    for k in 0..model.contacts.len() {
        energy += 0.5 * sol.contact_fn_n[k].powi(2) / kn;
        if ks > 0.0 {
            energy += 0.5 * sol.contact_fs_n[k].powi(2) / ks;
        }
    }
    for wc in &model.wall_contacts {
        let w = &model.walls[wc.wall as usize];
        let b = wc.ball as usize;
        let d = if w.name == "top" { -1e-4 * rep.height_m } else { 0.0 };
        let gap = (sol.ux_m[b]) * w.normal[0] + (sol.uy_m[b] - d) * w.normal[1];
        energy += 0.5 * w.kn_n_per_m * gap * gap;
    }
    let work = 0.5 * rep.top_wall_force_n * 1e-4 * rep.height_m;
    balanced && rel(energy, work) < 1e-10
}

#[test]
fn quickcheck_wall_forces_and_energy_balance() {
    quickcheck::QuickCheck::new().tests(40).quickcheck(balance_holds as fn(u64) -> bool);
}

quickcheck! {
    /// The contact list of a box lattice is exactly the touching pairs: every contact has centre
    /// distance 2R (1e-12·R: coordinates are sums of a few multiples of R).
    fn box_contacts_touch(seed: u64) -> bool {
        let kind = if seed.is_multiple_of(2) { LatticeKind::Hcp } else { LatticeKind::Scc };
        let l = BoxLattice::new(kind, 1 + (seed / 2 % 20) as u32, 2 + (seed / 40 % 20) as u32, 0.01).unwrap();
        l.contacts.iter().all(|&(a, b)| {
            let (a, b) = (a as usize, b as usize);
            let d = ((l.x_m[a] - l.x_m[b]).powi(2) + (l.y_m[a] - l.y_m[b]).powi(2)).sqrt();
            (d - 0.02).abs() < 1e-12 * 0.01
        })
    }
}

/// Deficit `1 − E_app/E_∞` of a confined HCP box (kn = kw = 1e5).
fn hcp_deficit(columns: u32, rows: u32, ks: f64) -> (f64, f64) {
    let (rep, _, sol) =
        confined(LatticeKind::Hcp, columns, rows, 0.01, 1e5, ks, 1e5, LoadKind::ConfinedCompression, 1e-4, 1.0);
    assert!(sol.relative_residual < RESIDUAL_MAX, "residual {}", sol.relative_residual);
    (1.0 - rep.apparent_modulus_pa / rep.theory.exact_constrained_modulus_pa, sol.relative_residual)
}

/// The static solve converges to the exact constrained modulus as the box grows: the deficit is
/// positive, falls monotonically, and falls like 1/rows (deficit·rows changes by < 10 % per
/// doubling from 20 × 40 on — measured: see the report; the wall layers are a fixed-thickness
/// compliant skin, so the deficit is ∝ 1/H).
#[test]
fn hcp_box_converges_to_exact_like_one_over_rows() {
    for ks in [0.0, 1e5] {
        let sizes = [(5u32, 10u32), (10, 20), (20, 40), (40, 80), (80, 160)];
        let d: Vec<f64> = sizes.iter().map(|&(c, r)| hcp_deficit(c, r, ks).0).collect();
        for k in 0..d.len() {
            assert!(d[k] > 0.0, "ks {ks}: deficit {d:?}");
            if k > 0 {
                assert!(d[k] < d[k - 1], "ks {ks}: not monotone {d:?}");
            }
        }
        for k in 3..d.len() {
            let ratio = (d[k] * sizes[k].1 as f64) / (d[k - 1] * sizes[k - 1].1 as f64);
            assert!((0.9..1.1).contains(&ratio), "ks {ks}: deficit·rows ratio {ratio} ({d:?})");
        }
    }
}

/// Far from the walls the box's bond forces approach the affine values of the infinite lattice
/// under the bulk strain: inclined bonds Fn = −1.5·kn·R·ε (compression), horizontal ≈ 0
/// (ks = 0), with ε the strain of the balls' own vertical displacement field in the middle third.
/// Tolerances: inclined 1.5 %, horizontal 5 % of 1.5·kn·R·ε — measured 0.78 % and 3.07 % at
/// 60 × 120: the side walls touch every other row only, so the lateral confinement is imperfect
/// and leaves a residual horizontal force field that decays with the box size.
#[test]
fn hcp_bulk_bond_forces_are_affine() {
    let (c, r, eps) = (60u32, 120u32, 1e-4);
    let (rep, model, sol) =
        confined(LatticeKind::Hcp, c, r, 0.01, 1e5, 0.0, 1e5, LoadKind::ConfinedCompression, eps, 1.0);
    let (w, h) = (rep.width_m, rep.height_m);
    let inner = |b: usize| {
        let (x, y) = (model.balls.x_m[b], model.balls.y_m[b]);
        x > w / 3.0 && x < 2.0 * w / 3.0 && y > h / 3.0 && y < 2.0 * h / 3.0
    };
    // bulk strain from the displacement field of the inner balls: uy = −ε_b·y + const (least squares)
    let pts: Vec<(f64, f64)> =
        (0..model.balls.len()).filter(|&b| inner(b)).map(|b| (model.balls.y_m[b], sol.uy_m[b])).collect();
    let n = pts.len() as f64;
    let (my, mu) = (pts.iter().map(|p| p.0).sum::<f64>() / n, pts.iter().map(|p| p.1).sum::<f64>() / n);
    let slope =
        pts.iter().map(|p| (p.0 - my) * (p.1 - mu)).sum::<f64>() / pts.iter().map(|p| (p.0 - my).powi(2)).sum::<f64>();
    let eps_bulk = -slope;
    let affine = 1.5 * 1e5 * 0.01 * eps_bulk;
    let (mut worst_inclined, mut worst_horizontal, mut count) = (0.0f64, 0.0f64, 0);
    for (k, ct) in model.contacts.iter().enumerate() {
        let (i, j) = (ct.i as usize, ct.j as usize);
        if !(inner(i) && inner(j)) {
            continue;
        }
        count += 1;
        let horizontal = (model.balls.y_m[i] - model.balls.y_m[j]).abs() < 1e-9;
        if horizontal {
            worst_horizontal = worst_horizontal.max(sol.contact_fn_n[k].abs() / affine);
        } else {
            worst_inclined = worst_inclined.max((sol.contact_fn_n[k] + affine).abs() / affine);
        }
    }
    eprintln!(
        "bulk strain {eps_bulk:e} (nominal {eps:e}); {count} inner bonds; worst inclined dev {worst_inclined:e}, horizontal {worst_horizontal:e} of 1.5·kn·R·ε"
    );
    assert!(count > 1000);
    assert!(worst_inclined < 0.015 && worst_horizontal < 0.05);
    // the bulk strain is the nominal strain less what the wall layers take (the modulus deficit)
    assert!(eps_bulk < eps && eps_bulk > 0.9 * eps);
}

/// A 200 × 400 HCP lattice with ks = kn (80 000 balls, 240 000 unknowns) solves without loss of
/// accuracy: residual small, and its deficit continues the 1/rows law of the 100 × 200 box
/// (ratio of deficit·rows within 5 %).
#[test]
fn largest_lattice_200x400_is_accurate() {
    let (d1, _) = hcp_deficit(100, 200, 1e5);
    let (d2, res) = hcp_deficit(200, 400, 1e5);
    eprintln!("200x400 ks=kn: deficit {d2:e} (100x200: {d1:e}), residual {res:e}");
    assert!(d2 > 0.0 && d2 < d1);
    assert!(((d2 * 400.0) / (d1 * 200.0) - 1.0).abs() < 0.05);
}

/// Extremes: kn = 1 and kn = 1e12, ks/kn = 0 and 10, on a 40 × 80 HCP box — the apparent modulus
/// over kn is the same for every kn (the problem is homogeneous in the stiffness) to 1e-10, and
/// the residual is small.
#[test]
fn extreme_stiffness_values_keep_accuracy() {
    for ratio in [0.0, 10.0] {
        let reference =
            confined(LatticeKind::Hcp, 40, 80, 0.01, 1e5, ratio * 1e5, 1e5, LoadKind::ConfinedCompression, 1e-4, 1.0).0;
        for kn in [1.0, 1e12] {
            let (rep, _, sol) =
                confined(LatticeKind::Hcp, 40, 80, 0.01, kn, ratio * kn, kn, LoadKind::ConfinedCompression, 1e-4, 1.0);
            assert!(rel(rep.apparent_modulus_pa / kn, reference.apparent_modulus_pa / 1e5) < 1e-10);
            assert!(sol.relative_residual < RESIDUAL_MAX, "kn {kn} ratio {ratio}: {}", sol.relative_residual);
        }
    }
}

/// Stiffness contrast 1e6 between two regions: an SCC box whose lower half has kn1 and upper half
/// kn2 = 1e6·kn1 (contacts across the split kn_x). Each column is springs in series, so
/// E_app = rows/(t(1/kw_bottom + (nL − 1)/kn1 + 1/kn_x + (nU − 1)/kn2 + 1/kw_top)). Tolerance
/// 10·rows·c·ε (c = 1e6; 2.2e-8 at 10 rows): the stiff half moves almost rigidly, so its
/// elongations are differences of displacements ~c times larger and lose ~c·ε each (measured
/// 9.5e-10 at 6 × 10, 4e-15 when the stiff half sits on the fixed bottom wall). The residual is
/// ~1e-16 here even so: it measures backward error, not this forward error.
#[test]
fn contrast_1e6_between_regions_matches_series_springs() {
    for (columns, rows, soft_below) in [(6u32, 10u32, true), (20, 40, false), (3, 7, true)] {
        let lattice = BoxLattice::new(LatticeKind::Scc, columns, rows, 0.01).unwrap();
        let (k_soft, k_stiff) = (1e3, 1e9);
        let (k1, k2) = if soft_below { (k_soft, k_stiff) } else { (k_stiff, k_soft) };
        let kx = 2.0 * k1 * k2 / (k1 + k2);
        let n_lower = rows / 2;
        let split = 0.01 + 2.0 * 0.01 * n_lower as f64 - 0.01;
        let mut model = two_region_model(&lattice, law(k1, 0.0), law(k2, 0.0), law(kx, 0.0), 1e5, split);
        model.walls[0].kn_n_per_m = k1; // bottom wall as stiff as the lower region
        model.walls[1].kn_n_per_m = k2; // top wall as the upper region
        let n_upper = rows - n_lower;
        let compliance = 1.0 / k1 + (n_lower - 1) as f64 / k1 + 1.0 / kx + (n_upper - 1) as f64 / k2 + 1.0 / k2;
        let expected = rows as f64 / compliance;
        let h = lattice.height_m;
        let disp = top_moved(-1e-4 * h);
        let sol = statics::solve(&model, &disp, RotationDofs::Auto, &[]).unwrap();
        let stress = sol.wall_force_n[1][1] / lattice.width_m;
        let modulus = stress / 1e-4;
        eprintln!(
            "contrast 1e6 {columns}x{rows}: E {modulus:e} vs series {expected:e} (rel {:e}), residual {:e}",
            rel(modulus, expected),
            sol.relative_residual
        );
        assert!(rel(modulus, expected) < 10.0 * rows as f64 * 1e6 * EPS);
        assert!(sol.relative_residual < 1e-8);
        let disp_back = disp.clone();
        assert!(matrix_residual(&model, &disp_back, &sol, &[]) < 1e-8);
    }
}

/// The HCP box with two regions of contrast 1e6 (no closed form): the solve stays in equilibrium
/// and the modulus lies between the soft and stiff homogeneous boxes.
#[test]
fn contrast_1e6_hcp_two_regions_is_bounded_and_in_equilibrium() {
    let lattice = BoxLattice::new(LatticeKind::Hcp, 20, 40, 0.01).unwrap();
    let (k_soft, k_stiff) = (1e3, 1e9);
    let split = lattice.height_m / 2.0;
    let model = two_region_model(
        &lattice,
        bonded_law(k_soft, k_soft, 1.0, 1.0),
        bonded_law(k_stiff, k_stiff, 1.0, 1.0),
        bonded_law(2.0 * k_soft * k_stiff / (k_soft + k_stiff), 0.0, 1.0, 1.0),
        k_soft,
        split,
    );
    let disp = top_moved(-1e-4 * lattice.height_m);
    let sol = statics::solve(&model, &disp, RotationDofs::Auto, &[]).unwrap();
    let modulus = sol.wall_force_n[1][1] / lattice.width_m / 1e-4;
    let soft = theory::hcp_constrained_modulus_pa(k_soft, k_soft, 1.0);
    let stiff = theory::hcp_constrained_modulus_pa(k_stiff, k_stiff, 1.0);
    eprintln!("hcp contrast 1e6: E {modulus:e} in [{soft:e}, {stiff:e}], residual {:e}", sol.relative_residual);
    // stiffer than the all-soft lattice, softer than two soft halves in series with a rigid one
    assert!(modulus > soft && modulus < stiff && modulus < 2.0 * soft * 1.01);
    // contrast c = 1e6: forces in the stiff half are k·(differences of displacements c times
    // larger than the elongations), ~c·ε relative error each, ~√balls of them per sum; 1e-7
    // bounds it (measured 8.7e-9)
    assert!(sol.relative_residual < 1e-7);
    let (fx, fy): (f64, f64) = sol.wall_force_n.iter().fold((0.0, 0.0), |a, f| (a.0 + f[0], a.1 + f[1]));
    let top = sol.wall_force_n[1][1].abs();
    eprintln!("hcp contrast 1e6: wall force sums fx {fx:e}, fy {fy:e} (top {top:e})");
    // the wall forces sum to minus the sum of the balls' residual forces: ≤ √balls·‖residual‖
    // (800 balls: ~30 × 1e-8 of the applied forces); measured fy/top = 1.5e-7
    assert!(fx.abs() < 1e-6 * top && fy.abs() < 1e-6 * top);
}

/// A malformed or physically invalid scene is an error naming the key.
#[test]
fn scene_errors_name_the_key() {
    let ok = "[lattice]\nkind = \"hcp\"\ncolumns = 4\nrows = 8\nradius_m = 0.01\nthickness_m = 1.0\n\
              [contacts]\nkn_n_per_m = 1.0e5\nks_n_per_m = 0.0\n[walls]\nkn_n_per_m = 1.0e5\n\
              [load]\nkind = \"confined_compression\"\nstrain = 1.0e-4\n\
              [bonds]\ntensile_strength_n = 0.5\nshear_strength_n = 1.0e30\n";
    assert!(Scene::from_toml(ok).is_ok());
    let cases = [
        ("thickness_m = 1.0", "thickness_m = 0.0", "lattice.thickness_m"),
        ("ks_n_per_m = 0.0", "ks_n_per_m = -1.0", "contacts.ks_n_per_m"),
        ("[walls]\nkn_n_per_m = 1.0e5", "[walls]\nkn_n_per_m = -1.0e5", "walls.kn_n_per_m"),
        ("[walls]\nkn_n_per_m = 1.0e5", "[walls]\nkn = 1.0e5", "kn"),
        ("tensile_strength_n = 0.5", "tensile_strength_n = 0.0", "bonds.tensile_strength_n"),
        ("shear_strength_n = 1.0e30", "shear_strength_n = inf", "bonds.shear_strength_n"),
        ("kind = \"confined_compression\"", "kind = \"uniaxial\"", "uniaxial"),
        ("strain = 1.0e-4", "strain = -1.0e-4", "load.strain"),
        ("columns = 4", "columns = 4.5", "columns"),
        ("kn_n_per_m = 1.0e5\nks", "kn_n_per_m = 1.0e25\nks", "contacts.kn_n_per_m"),
    ];
    for (from, to, key) in cases {
        assert!(ok.contains(from), "test text lacks {from}");
        let e = Scene::from_toml(&ok.replacen(from, to, 1)).unwrap_err().to_string();
        assert!(e.contains(key), "error for `{to}` does not name `{key}`: {e}");
    }
}

/// Determinism: the same scene gives the same bits (no time or hash-order dependence).
#[test]
fn same_scene_same_bits() {
    let s =
        scene(LatticeKind::Hcp, 12, 24, 0.01, 1.0, 1e5, 1e5, 1e5, LoadKind::ConfinedTension, 1e-4, Some((0.5, 1.0)));
    let (a, _, sa) = run(&s);
    let (b, _, sb) = run(&s);
    assert_eq!(a.apparent_modulus_pa.to_bits(), b.apparent_modulus_pa.to_bits());
    assert_eq!(
        sa.contact_fn_n.iter().map(|x| x.to_bits()).collect::<Vec<_>>(),
        sb.contact_fn_n.iter().map(|x| x.to_bits()).collect::<Vec<_>>()
    );
    assert_eq!(
        sa.contact_fs_n.iter().map(|x| x.to_bits()).collect::<Vec<_>>(),
        sb.contact_fs_n.iter().map(|x| x.to_bits()).collect::<Vec<_>>()
    );
}

/// Was a bug (fixed in lab::first_break with a round-off floor): in confined compression of an SCC box no bond is in
/// tension (every horizontal bond is exactly unstrained), but round-off leaves forces of ~1e-17 N
/// and `first_break` divides T_f by them, reporting a first-break stress of ~1e15 Pa (the same
/// happens with round-off shear forces: HCP 1 × 10, ks = kn, compression reports a ShearBreak at
/// 6.8e45 Pa). A force below round-off of the largest contact force should not count.
#[test]
fn no_first_break_from_round_off() {
    let (rep, _, _) = confined(LatticeKind::Scc, 20, 40, 0.01, 1e5, 1e5, 1e5, LoadKind::ConfinedCompression, 1e-4, 0.5);
    let fb = rep.first_break_stress_pa;
    assert!(fb.is_none_or(|s| s < 1e6), "first break {fb:?} Pa from round-off forces");
}

/// Was a bug (rotations were pinned only for SCC; now `statics::gear_mode_pins`): a 1-column HCP box
/// is a zig-zag chain, so with ks > 0 its rotations have the same force-free alternating ("gear")
/// mode as the square lattice. The matrix is singular: sometimes the Cholesky reports a
/// non-positive pivot (1 × 9, ks = 2.5·kn, walls 2·kn), sometimes it passes on a round-off pivot
/// (1 × 10, ks = kn) and the rotations are undefined. Pinning one rotation (as for SCC) fixes it.
#[test]
fn hcp_single_column_with_shear_solves() {
    let s = scene(LatticeKind::Hcp, 1, 9, 0.01, 1.0, 1e5, 2.5e5, 2e5, LoadKind::ConfinedCompression, 1e-4, None);
    assert!(lab::run_static(&s).is_ok(), "{:?}", lab::run_static(&s).err());
}

// ---------------------------------------------------------------- the contact law both solvers use
// `hcpdem::contact` (src/contact.rs) on what its unit tests leave open, found by cargo-mutants
// (docs/mutants.md): a geometry in which no coordinate difference is 0 or 2 (the unit tests' axis-
// aligned pair cannot tell `xj − xi` from `xj + xi` with xi = 0, nor `dx·dx` from `dx + dx` with
// dx = 2), a normal force other than 1 N under the friction cap, and the rule at a strength or cap
// exactly: PFC's criteria are strict (`F_n > T_f`, `|F_s| > S_f`, slip when `|F_s| > μ|F_n|`), and
// a contact is active at gap 0. All inputs are chosen exact in binary floating point, so the
// expected values are exact unless a tolerance is stated.

use hcpdem::contact::{self, BondCheck, BondStrength, ContactEvent, ContactLaw, ContactState};

#[test]
fn contact_law_kinematics_on_a_3_4_5_triangle() {
    // centres (0.25, −0.5) and (3.25, 3.5): d = (3, 4), |d| = 5; 3/5 and 4/5 are correctly
    // rounded divisions, so they equal the literals 0.6 and 0.8.
    let c = contact::ball_ball(0.25, -0.5, 1.5, 3.25, 3.5, 2.25).expect("distinct centres");
    assert_eq!(c.distance_m, 5.0);
    assert_eq!(c.normal, [0.6, 0.8]);
    assert_eq!(c.tangent, [-0.8, 0.6], "t = n turned 90° anticlockwise");
    assert_eq!(c.gap_m, 1.25, "5 − 1.5 − 2.25");
    // seen from the other ball: the normal and the tangent reverse, the gap does not
    let d = contact::ball_ball(3.25, 3.5, 2.25, 0.25, -0.5, 1.5).expect("distinct centres");
    assert_eq!((d.normal, d.tangent, d.gap_m), ([-0.6, -0.8], [0.8, -0.6], 1.25));
    // overlap is a negative gap
    assert_eq!(contact::ball_ball(0.25, -0.5, 3.0, 3.25, 3.5, 2.5).expect("distinct").gap_m, -0.5);
}

#[test]
fn contact_law_wall_gap_on_an_inclined_wall() {
    // (x − p)·m − r = (2, 4)·(0.6, 0.8) − 0.5 = 1.2 + 3.2 − 0.5 = 3.9; the two products and the sum
    // round, so 4 ulp of 4.4 (≈ 3.6e-15) is allowed.
    let g = contact::ball_wall([2.5, 3.0], 0.5, [0.5, -1.0], [0.6, 0.8]);
    assert!((g - 3.9).abs() < 4e-15, "gap {g}");
    // a ball behind the wall (negative gap) and one just touching it
    assert_eq!(contact::ball_wall([0.5, -3.0], 1.0, [0.5, -1.0], [0.0, 1.0]), -3.0);
    assert_eq!(contact::ball_wall([-1.5, 7.0], 2.0, [0.5, -1.0], [-1.0, 0.0]), 0.0);
}

#[test]
fn contact_law_strengths_are_strict() {
    let b = BondStrength { tensile_n: 1.0, shear_n: 2.0 };
    let above = |v: f64| f64::from_bits(v.to_bits() + 1);
    assert_eq!(contact::check_bond(1.0, 0.0, &b), BondCheck::Intact, "F_n = T_f holds");
    assert_eq!(contact::check_bond(above(1.0), 0.0, &b), BondCheck::TensileBreak);
    assert_eq!(contact::check_bond(0.0, 2.0, &b), BondCheck::Intact, "F_s = S_f holds");
    assert_eq!(contact::check_bond(0.0, -2.0, &b), BondCheck::Intact, "F_s = −S_f holds");
    assert_eq!(contact::check_bond(0.0, -above(2.0), &b), BondCheck::ShearBreak);
    // a zero normal force of either sign never breaks a bond in tension: only the shear can
    assert_eq!(contact::break_factor(-0.0, 1.0, &b), (2.0, BondCheck::ShearBreak));
    assert_eq!(contact::break_factor(0.0, 1.0, &b), (2.0, BondCheck::ShearBreak));
}

#[test]
fn contact_law_unbonded_friction_cap() {
    // k_n = 64 N/m and gaps of −1/64, −1/32 m give F_n = −1, −2 N exactly; μ = 0.5
    let law = ContactLaw { kn_n_per_m: 64.0, ks_n_per_m: 32.0, friction: 0.5, bond: None };
    // touching at gap 0 is an active contact (no force yet), not a separated one
    let mut s = ContactState::default();
    assert_eq!(contact::update_linear_bond(&law, &mut s, 0.0, 0.0), ContactEvent::None);
    // exactly at the cap μ|F_n| = 0.5 N the contact sticks
    let mut s = ContactState::default();
    assert_eq!(contact::update_linear_bond(&law, &mut s, -1.0 / 64.0, 1.0 / 64.0), ContactEvent::None);
    assert_eq!((s.fn_n, s.fs_n), (-1.0, 0.5));
    // F_n = −2 N: cap 1 N; a trial shear of −1.5 N slips back to −1 N
    let mut s = ContactState::default();
    assert_eq!(contact::update_linear_bond(&law, &mut s, -1.0 / 32.0, -3.0 / 64.0), ContactEvent::Slip);
    assert_eq!((s.fn_n, s.fs_n), (-2.0, -1.0));
}

#[test]
fn contact_law_shear_break_in_compression_below_the_cap() {
    // bonded, F_n = −10 N (gap −10/64 m), F_s = 2.5 N > S_f = 2 N: the bond breaks in shear; the
    // Coulomb cap μ·|F_n| = 5 N is not reached, so F_s stays 2.5 N (the unit tests only check a
    // shear force above its cap, where `μ·F_n` and `μ·|F_n|` give the same capped value)
    let strength = BondStrength { tensile_n: 1.0, shear_n: 2.0 };
    let law = ContactLaw { kn_n_per_m: 64.0, ks_n_per_m: 32.0, friction: 0.5, bond: Some(strength) };
    let mut s = ContactState { bonded: true, ..Default::default() };
    assert_eq!(contact::update_linear_bond(&law, &mut s, -10.0 / 64.0, 2.5 / 32.0), ContactEvent::ShearBreak);
    assert_eq!((s.fn_n, s.fs_n, s.bonded), (-10.0, 2.5, false));
}
