//! Integration tests: the explicit DEM solver against the static oracle (the twin check),
//! determinism, energy balance, stability limits and extremes.

use hcpdem::Error;
use hcpdem::contact::ContactLaw;
use hcpdem::dynamics::{DemParams, Simulation};
use hcpdem::exec::Dem;
use hcpdem::lab::{self, TWIN_TOLERANCE};
use hcpdem::lattice::{BoxLattice, LatticeKind};
use hcpdem::model::Model;
use hcpdem::scene::Scene;
use hcpdem::statics::{self, RotationDofs};
use proptest::prelude::*;

pub(crate) fn scene(kind: &str, columns: u32, rows: u32, ks: f64, load: &str, extra: &str) -> Scene {
    Scene::from_toml(&format!(
        r#"
[lattice]
kind = "{kind}"
columns = {columns}
rows = {rows}
radius_m = 0.01
[contacts]
kn_n_per_m = 1.0e5
ks_n_per_m = {ks:e}
[load]
kind = "{load}"
strain = 1.0e-4
{extra}
"#
    ))
    .unwrap()
}

/// The issue's twin check at small sizes: every lattice, ks = 0 and ks = kn, compression and
/// tension. Tolerance 1e-3 (the issue's 0.1 %); measured differences are ≤ 4e-5 (HCP ks = 0 shows
/// the geometric nonlinearity, ~0.4·strain, with the sign of the load).
#[test]
fn twin_check_small_scenes() {
    for kind in ["hcp", "scc"] {
        for ks in [0.0, 1.0e5] {
            for load in ["confined_compression", "confined_tension"] {
                for (c, r) in [(5, 10), (10, 20)] {
                    let s = scene(kind, c, r, ks, load, "");
                    let t = lab::twin_check(&s).unwrap();
                    assert!(t.dem.converged, "{}: not converged", t.scene);
                    assert!(
                        t.relative_difference.abs() <= TWIN_TOLERANCE,
                        "{}: static {} dem {} rel {:e}",
                        t.scene,
                        t.static_modulus_pa,
                        t.dem_modulus_pa,
                        t.relative_difference
                    );
                }
            }
        }
    }
}

/// Bonded scene below its first-break strain: the DEM's equilibrium contact forces scaled to the
/// first break agree with the static first-break stress (same 1e-3 tolerance: they are the same
/// forces up to the geometric nonlinearity).
#[test]
fn twin_first_break_stress_in_confined_tension() {
    let s =
        scene("hcp", 10, 20, 0.0, "confined_tension", "[bonds]\ntensile_strength_n = 0.5\nshear_strength_n = 1e30\n");
    let t = lab::twin_check(&s).unwrap();
    let (a, b) = (t.static_first_break_stress_pa.unwrap(), t.dem_first_break_stress_pa.unwrap());
    assert!((b / a - 1.0).abs() < 1e-3, "static {a} dem {b}");
}

/// Loaded past the first break, the DEM measures the break during the ramp. Loading slowly
/// (ramp of 40 transits), the measured first-break stress is within 2 % of the static (measured −0.10 %)
/// linear-scaling value (the difference is the dynamic overshoot of a finite loading rate and the
/// nonlinearity; both shrink with the rate).
#[test]
fn dem_breaks_bonds_near_the_static_first_break() {
    let bonds = "[bonds]\ntensile_strength_n = 0.5\nshear_strength_n = 1e30\n";
    let s = scene("hcp", 10, 20, 0.0, "confined_tension", bonds);
    let (st, _, _) = lab::run_static(&s).unwrap();
    let fb = st.first_break_strain.unwrap();
    let text = format!(
        "[lattice]\nkind = \"hcp\"\ncolumns = 10\nrows = 20\nradius_m = 0.01\n[contacts]\nkn_n_per_m = 1.0e5\n\
         [load]\nkind = \"confined_tension\"\nstrain = {:e}\n{bonds}[dem]\nramp_transits = 40.0\nmax_steps = 200000\n",
        1.5 * fb
    );
    let s2 = Scene::from_toml(&text).unwrap();
    let (rep, _) = lab::run_dem(&s2, &mut |_, _| {}).unwrap();
    let measured = rep.measured_first_break_stress_pa.expect("a bond broke");
    let expect = st.first_break_stress_pa.unwrap();
    eprintln!("first break: DEM measured {measured} Pa, static {expect} Pa, rel {:e}", measured / expect - 1.0);
    assert!(rep.bonds_broken[0] > 0);
    assert!((measured / expect - 1.0).abs() < 0.02, "measured {measured} static {expect}");
}

fn final_digest(s: &Scene) -> (u64, Vec<u64>) {
    let (rep, sim) = lab::run_dem(s, &mut |_, _| {}).unwrap();
    let bits = vec![rep.confined.top_wall_force_n.to_bits(), rep.dem.steps, rep.energy.kinetic_j.to_bits()];
    (sim.digest(), bits)
}

/// Same scene, same bits (digest of every position, velocity, rotation and contact force).
#[test]
fn runs_are_bit_identical() {
    let s = scene("hcp", 10, 20, 1.0e5, "confined_compression", "");
    assert_eq!(final_digest(&s), final_digest(&s));
}

/// The golden digest of a fixed scene catches drift of the solver's arithmetic: any change to the
/// force law, the integrator or an iteration order changes it. Accept (after review) with
/// `HCPDEM_BLESS=1 cargo test --release` (the one accept flow, `tests/accept.rs`).
#[test]
fn golden_digest() {
    let s = scene(
        "hcp",
        10,
        20,
        1.0e5,
        "confined_tension",
        "[dem]\nramp_steps = 300\nmax_steps = 600\nunbalanced_ratio = 1e-15\n",
    );
    let (digest, _) = final_digest(&s);
    crate::accept::check_digest("dem/hcp10x20_tension_600steps.digest", digest);
}

/// Undamped elastic run: wall work = strain + kinetic energy. The leapfrog-consistent kinetic term
/// ½v₋·Mv₊ and the trapezoidal wall work close the balance to O(dt²); we require 1e-4 of the
/// wall work (measured 9.6e-6), with no damping, slip or break terms.
#[test]
fn energy_balance_closes_undamped() {
    let s = scene(
        "hcp",
        10,
        20,
        1.0e5,
        "confined_compression",
        "[dem]\nlocal_damping = 0.0\nramp_transits = 2.0\nmax_steps = 3000\nunbalanced_ratio = 1e-15\n",
    );
    let (rep, _) = lab::run_dem(&s, &mut |_, _| {}).unwrap();
    let e = rep.energy;
    assert!(e.wall_work_j > 0.0 && e.kinetic_j > 1e-3 * e.wall_work_j, "{e:?}");
    assert_eq!((e.damping_j, e.slip_j, e.break_j), (0.0, 0.0, 0.0));
    let rel = e.imbalance_j().abs() / e.wall_work_j;
    eprintln!("undamped energy imbalance / wall work = {rel:e}");
    assert!(rel < 1e-4, "energy imbalance {rel:e}: {e:?}");
}

/// Damped run: the balance including damping dissipation closes too (1e-3: the damping work is
/// integrated with the mid-step velocity, O(dt) in the switching of sign(v); measured 1.1e-8).
#[test]
fn energy_balance_closes_damped() {
    let s = scene("hcp", 10, 20, 1.0e5, "confined_compression", "");
    let (rep, _) = lab::run_dem(&s, &mut |_, _| {}).unwrap();
    let e = rep.energy;
    assert!(e.damping_j > 0.0);
    let rel = e.imbalance_j().abs() / e.wall_work_j;
    eprintln!("damped energy imbalance / wall work = {rel:e}");
    assert!(rel < 1e-3, "energy imbalance {rel:e}: {e:?}");
}

/// A fixed time step above the guaranteed-stable one is refused with an error naming `dem.dt_s`.
#[test]
fn dt_above_critical_is_a_clear_error() {
    let s = scene("hcp", 5, 10, 1.0e5, "confined_compression", "");
    let (_, model) = s.build().unwrap();
    let crit = Simulation::new(&model, &DemParams::default()).unwrap().dt_crit_s();
    let p = DemParams { dt_s: Some(1.01 * crit), ..DemParams::default() };
    match Simulation::new(&model, &p) {
        Err(Error::OutOfRange { field, .. }) => assert_eq!(field, "dem.dt_s"),
        other => panic!("expected an OutOfRange error, got {other:?}"),
    }
}

/// The free `dynamics::critical_step` (what `lab` plans a run with) is, bit for bit, the critical
/// step `Simulation::new` computes, and `DemParams::time_step_s` its step: on a box lattice with
/// frictional walls and unbonded contacts, on the same lattice listing no contact (the skin search
/// adds every pair and wall candidate) and on the CI IDT specimen (segment strips, three phases with their
/// densities). Exact equality: both run the same operations on the same contacts in the same
/// order; a different contact set, order, density or damping moves the bits.
#[test]
fn free_critical_step_is_the_simulations_to_the_bit() {
    let s = scene("hcp", 6, 9, 1.0e5, "confined_compression", "");
    let (_, mut model) = s.build().unwrap();
    for w in &mut model.walls {
        (w.friction, w.ks_n_per_m) = (0.4, 5e4);
    }
    for c in model.contacts.iter_mut().step_by(3) {
        c.bonded = false;
    }
    // the model lists no contact: the skin search adds the touching pairs and, walls 100 × stiffer
    // than the balls (their rows set the bound), the wall candidates
    let mut bare = model.clone();
    bare.contacts.clear();
    bare.wall_contacts.clear();
    for w in &mut bare.walls {
        w.kn_n_per_m = 1e7;
    }
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/spec/scenes/idt/idt_ci_mix1_seed7.toml");
    let idt = match hcpdem::scene::AnyScene::from_file(std::path::Path::new(path)).unwrap() {
        hcpdem::scene::AnyScene::Idt(s) => lab::IdtTest::from_scene(&s).unwrap().setup(|_| {}).unwrap(),
        hcpdem::scene::AnyScene::Box(_) => panic!("the CI IDT scene was read as a box scene"),
    };
    let params = DemParams { local_damping: 0.3, dt_factor: 0.6, ..DemParams::default() };
    let cases = [("lattice", &model, &params), ("bare lattice", &bare, &params), ("CI IDT", &idt.model, &idt.dem)];
    for (name, model, params) in cases {
        let sim = Simulation::new(model, params).unwrap();
        let crit = hcpdem::dynamics::critical_step(model, params).unwrap();
        assert_eq!(crit.to_bits(), sim.dt_crit_s().to_bits(), "{name}: {crit:e} against {:e}", sim.dt_crit_s());
        assert_eq!(params.time_step_s(crit).unwrap().to_bits(), sim.dt_s().to_bits(), "{name}");
    }
}

/// A ball not held by anything and flung away stops the run with an `Unstable` error naming it.
#[test]
fn ball_leaving_the_domain_is_reported() {
    let lattice = BoxLattice::new(LatticeKind::Hcp, 4, 4, 0.01).unwrap();
    let law = ContactLaw { kn_n_per_m: 1e5, ks_n_per_m: 0.0, friction: 0.5, bond: None };
    let mut model = Model::from_box_lattice(&lattice, law, 1e5, 1.0).unwrap();
    for c in &mut model.contacts {
        c.bonded = false;
    }
    let mut sim = Simulation::new(&model, &DemParams { local_damping: 0.0, ..DemParams::default() }).unwrap();
    // interior ball 5, flung upwards: unbonded contacts cannot hold it, walls are lines it has left
    sim.release_wall_contacts();
    sim.set_velocity(5, [0.0, 1e3], 0.0);
    let err = (0..100_000).try_for_each(|_| sim.step()).unwrap_err();
    match err {
        Error::Unstable { quantity, .. } => assert!(quantity.contains("left the domain"), "{quantity}"),
        other => panic!("{other:?}"),
    }
}

/// A ball that broke loose (its bonds broken) and left the domain is a fragment, not an
/// instability: it is taken out of the run, recorded with its kinetic energy, and the run goes on
/// with the energy balance closed by `ejected_j`. The same ball still bonded is an error (the test
/// above, without bonds).
#[test]
fn ball_broken_loose_is_ejected_and_the_run_goes_on() {
    use hcpdem::contact::BondStrength;
    let lattice = BoxLattice::new(LatticeKind::Hcp, 4, 4, 0.01).unwrap();
    let bond = BondStrength { tensile_n: 1.0, shear_n: 1.0 };
    let law = ContactLaw { kn_n_per_m: 1e5, ks_n_per_m: 0.0, friction: 0.5, bond: Some(bond) };
    let mut model = Model::from_box_lattice(&lattice, law, 1e5, 1.0).unwrap();
    // no walls: nothing for the ball to bounce off
    model.walls.clear();
    model.wall_contacts.clear();
    let params = DemParams { local_damping: 0.0, track_energy: true, ..DemParams::default() };
    let mut sim = Simulation::new(&model, &params).unwrap();
    // ball 13 of the top row flung upwards at 10 m/s (nothing above it): its bonds (T_f = 1 N)
    // break in the first steps
    let speed = 10.0;
    sim.set_velocity(13, [0.0, speed], 0.0);
    let mut ejected = Vec::new();
    for _ in 0..200_000 {
        sim.step().unwrap();
        ejected.extend(sim.take_ejections());
        if !ejected.is_empty() {
            break;
        }
    }
    assert_eq!(ejected.len(), 1, "{ejected:?}");
    let e = ejected[0];
    assert_eq!(e.ball, 13, "{e:?}");
    assert!(sim.counters().tensile_breaks > 0 && sim.counters().ejected == 1);
    // it kept (almost) its launch speed: a bond stretched to T_f = 1 N stores
    // T_f²/2k_n = 5e-6 J, against ½mv² ≈ 50·m (m ≈ 0.8 kg) — under 1e-6 relative
    assert!((e.speed_m_per_s / speed - 1.0).abs() < 1e-3, "{e:?}");
    assert!((sim.energy().ejected_j - e.kinetic_j).abs() < 1e-12 * e.kinetic_j);
    // the run goes on and the ball stays where it was taken out
    for _ in 0..1000 {
        sim.step().unwrap();
    }
    assert_eq!(sim.position_m(13), [e.x_m, e.y_m]);
    assert_eq!(sim.counters().ejected, 1);
    // the energy terms stay finite and the ejected one is booked (the balance itself is not tested
    // here: a bond overshot in one step books its trial force's energy as break_j)
    let e_now = sim.energy();
    assert!(e_now.kinetic_j.is_finite() && e_now.break_j.is_finite(), "{e_now:?}");
    assert_eq!(e_now.ejected_j, e.kinetic_j);
}

/// The quasi-static ramp protocol on wall `wall` of `model`: a half-cosine ramp to `target_y_m`
/// over `ramp_steps`, the other walls fixed, then hold until the force ratio is below `ratio`.
pub(crate) fn ramp_protocol(
    model: &Model,
    wall: usize,
    target_y_m: f64,
    ramp_steps: u64,
    ratio: f64,
    max_steps: u64,
) -> lab::Protocol {
    let mut drives = vec![lab::Drive::Fixed; model.walls.len()];
    drives[wall] =
        lab::Drive::Ramp { displacement_m: [0.0, target_y_m], duration: lab::RampDuration::Steps(ramp_steps) };
    lab::Protocol {
        drives,
        gauge: lab::LoadGauge {
            name: "top wall".into(),
            walls: vec![wall as u32],
            direction: [0.0, target_y_m.signum()],
        },
        termination: lab::Termination {
            equilibrium_ratio: Some(ratio),
            servo_tolerance: None,
            displacement_limit_m: None,
            post_peak_fraction: None,
            post_peak_hold_m: 0.0,
            first_break: false,
            max_steps,
        },
        sampling: lab::Sampling::Every(1 << 40),
    }
}

/// Two groups with a stiffness contrast: the lower half soft, the upper half `contrast` times
/// stiffer, their interface in series. The DEM's wall force agrees with the static oracle on the
/// same model within 1e-3.
fn contrast_case(contrast: f64) {
    let lattice = BoxLattice::new(LatticeKind::Hcp, 5, 10, 0.01).unwrap();
    let soft = ContactLaw { kn_n_per_m: 1e4, ks_n_per_m: 1e4, friction: 0.5, bond: None };
    let mut model = Model::from_box_lattice(&lattice, soft, 1e4 * contrast, 1.0).unwrap();
    let stiff = ContactLaw { kn_n_per_m: 1e4 * contrast, ks_n_per_m: 1e4 * contrast, ..soft };
    let series = 1e4 * contrast / (1.0 + contrast);
    let iface = ContactLaw { kn_n_per_m: series, ks_n_per_m: series, ..soft };
    model.laws = vec![soft, stiff, iface];
    model.group_names = vec!["soft".into(), "stiff".into()];
    model.group_laws = vec![0, 2, 2, 1];
    let half = lattice.height_m / 2.0;
    for k in 0..model.balls.len() {
        model.balls.group[k] = (model.balls.y_m[k] > half) as u32;
    }
    let laws: Vec<u32> = model
        .contacts
        .iter()
        .map(|c| model.law_between(model.balls.group[c.i as usize], model.balls.group[c.j as usize]))
        .collect();
    for (c, law) in model.contacts.iter_mut().zip(laws) {
        c.law = law;
    }
    let target = -1e-4 * lattice.height_m;
    let sol = statics::solve(&model, &[[0.0; 2], [0.0, target], [0.0; 2], [0.0; 2]], RotationDofs::Auto, &[]).unwrap();
    // ramp over ~ a few periods of the slowest (soft) mode
    let protocol = ramp_protocol(&model, 1, target, 20 * contrast.sqrt() as u64 * 10, 1e-7, 3_000_000);
    let (m, sim) = Dem::default().run_with_state(&model, &protocol, &mut lab::Quiet).unwrap();
    assert!(m.converged(), "contrast {contrast}: ratio {}", m.final_ratio);
    let (fs, fd) = (sol.wall_force_n[1][1], sim.walls()[1].force_n[1]);
    eprintln!("contrast {contrast}: rel {:e}, {} steps", fd / fs - 1.0, sim.counters().steps);
    assert!((fd / fs - 1.0).abs() < 1e-3, "contrast {contrast}: static {fs} dem {fd}");
}

#[test]
fn stiffness_contrast_1e4_matches_static() {
    contrast_case(1e4);
}

#[test]
fn stiffness_contrast_1e5_matches_static() {
    contrast_case(1e5);
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(32))]
    /// Generated scenes over the extremes: radii 1e-5–1 m, kn 1e2–1e9 N/m, ks/kn ∈ {0, ½, 1},
    /// both lattices, dt up to 0.9 of critical, damping 0.3–0.9, strains 1e-6–1e-4: the DEM
    /// converges and its modulus agrees with the static oracle within 1e-3.
    #[test]
    fn twin_check_holds_over_extremes(
        scc in any::<bool>(),
        columns in 3u32..9,
        rows in 4u32..14,
        log_r in -5.0f64..0.0,
        log_kn in 2.0f64..9.0,
        ks_ratio in prop::sample::select(vec![0.0, 0.5, 1.0]),
        dt_factor in 0.1f64..0.9,
        damping in 0.3f64..0.9,
        log_strain in -6.0f64..-4.0,
        tension in any::<bool>(),
    ) {
        let kn = 10f64.powf(log_kn);
        let text = format!(
            "[lattice]\nkind = \"{}\"\ncolumns = {columns}\nrows = {rows}\nradius_m = {:e}\n[contacts]\nkn_n_per_m = {kn:e}\n\
             ks_n_per_m = {:e}\n[load]\nkind = \"{}\"\nstrain = {:e}\n[dem]\ndt_factor = {dt_factor}\nlocal_damping = {damping}\n",
            if scc { "scc" } else { "hcp" },
            10f64.powf(log_r),
            ks_ratio * kn,
            if tension { "confined_tension" } else { "confined_compression" },
            10f64.powf(log_strain),
        );
        let s = Scene::from_toml(&text).unwrap();
        let t = lab::twin_check(&s).unwrap();
        prop_assert!(t.dem.converged, "{text}: not converged ({:e})", t.dem.final_ratio);
        prop_assert!(t.relative_difference.abs() <= TWIN_TOLERANCE, "{text}: rel {:e}", t.relative_difference);
    }
}

fn spec_scenes(filter: &dyn Fn(&Scene) -> bool) -> Vec<(String, Scene)> {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("spec/scenes");
    let mut paths: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    paths.sort();
    paths
        .into_iter()
        .map(|p| (p.display().to_string(), Scene::from_file(&p).unwrap()))
        .filter(|(_, s)| filter(s))
        .collect()
}

fn assert_twins(scenes: &[(String, Scene)]) {
    assert!(!scenes.is_empty());
    for (path, s) in scenes {
        let t = lab::twin_check(s).unwrap();
        assert!(t.pass, "{path}: rel {:e}, converged {}", t.relative_difference, t.dem.converged);
        if let (Some(a), Some(b)) = (t.static_first_break_stress_pa, t.dem_first_break_stress_pa) {
            assert!((b / a - 1.0).abs() < 1e-3, "{path}: first break static {a} dem {b}");
        }
    }
}

/// The issue's "done": the twin check holds on every elastic scene in `spec/scenes/` (this test:
/// up to 40 × 80; the 60 × 120 ones are in the next). Tolerance 1e-3 (measured ≤ 4e-5).
#[test]
fn twin_check_spec_scenes_up_to_40x80() {
    assert_twins(&spec_scenes(&|s| s.lattice.rows <= 80));
}

/// The 60 × 120 scenes of `spec/scenes/` (~10 s in release on a 2-core box).
#[test]
fn twin_check_spec_scenes_60x120() {
    assert_twins(&spec_scenes(&|s| s.lattice.rows > 80));
}

/// One ball of radius `r_m` at `x` (law k_n = 1e5 N/m, μ = 0.5, no bond) above the wall "floor"
/// through the origin with normal +y (k_n = 1e5 N/m, shear stiffness `wall_ks_n_per_m`, friction
/// `wall_friction`; a segment when `segment` is given), no contacts yet.
fn ball_on_floor(
    x: [f64; 2],
    r_m: f64,
    segment: Option<[[f64; 2]; 2]>,
    wall_ks_n_per_m: f64,
    wall_friction: f64,
) -> Model {
    let law = ContactLaw { kn_n_per_m: 1.0e5, ks_n_per_m: 0.0, friction: 0.5, bond: None };
    Model {
        thickness_m: 1.0,
        balls: hcpdem::model::Balls { x_m: vec![x[0]], y_m: vec![x[1]], radius_m: vec![r_m], group: vec![0] },
        group_names: vec!["ball".into()],
        laws: vec![law],
        group_laws: vec![0],
        contacts: vec![],
        walls: vec![hcpdem::model::Wall {
            name: "floor".into(),
            point_m: [0.0, 0.0],
            normal: [0.0, 1.0],
            kn_n_per_m: 1.0e5,
            segment_m: segment,
            ks_n_per_m: wall_ks_n_per_m,
            friction: wall_friction,
        }],
        wall_contacts: vec![],
        fixed: vec![],
    }
}

/// One ball of radius 0.01 m and one wall along y = 0 (inward normal +y), `segment` its finite
/// extent; steps once (from rest, so the force is that of the initial position) and returns the
/// wall link's normal force (tension positive) and the balls' force on the wall.
fn one_ball_against_wall(x: [f64; 2], segment: Option<[[f64; 2]; 2]>) -> (f64, [f64; 2]) {
    let model = ball_on_floor(x, 0.01, segment, 0.0, 0.0);
    // a fixed step: the ball clear of every wall has no spring to take a critical step from
    let params = DemParams { dt_s: Some(1e-7), ..DemParams::default() };
    let mut sim = Simulation::new(&model, &params).unwrap();
    sim.step().unwrap();
    let f = sim.wall_links().first().map_or(0.0, |l| l.fn_n);
    (f, sim.walls()[0].force_n)
}

/// A ball pressed 1 mm into a segment's interior gets exactly the force of the infinite line
/// (same bits: the interior uses the line's arithmetic), `k_n·overlap = 100 N` (to rounding).
#[test]
fn segment_interior_acts_as_the_line() {
    let seg = Some([[0.0, 0.0], [1.0, 0.0]]);
    let x = [0.5, 0.009];
    let (f_seg, w_seg) = one_ball_against_wall(x, seg);
    let (f_line, w_line) = one_ball_against_wall(x, None);
    assert_eq!(f_seg.to_bits(), f_line.to_bits());
    assert_eq!(w_seg, w_line);
    // 1e-9 relative: the overlap 0.001 m comes from 0.009 − 0.01 in floating point
    assert!((f_seg + 100.0).abs() < 1e-9 * 100.0, "force {f_seg}");
    assert!((w_seg[1] + 100.0).abs() < 1e-9 * 100.0 && w_seg[0] == 0.0, "wall force {w_seg:?}");
}

/// Beyond an end point the end cap acts as a point: the force is along the line from the end
/// point to the centre, with magnitude `k_n·(R − |x − e|)`.
#[test]
fn segment_end_cap_pushes_along_the_end_point_normal() {
    let seg = Some([[0.0, 0.0], [1.0, 0.0]]);
    let x = [1.006, 0.006];
    let (f, w) = one_ball_against_wall(x, seg);
    let d = (0.006f64 * 0.006 * 2.0).sqrt();
    let want = 1.0e5 * (d - 0.01);
    // 1e-9 relative: rounding of the positions
    assert!((f - want).abs() < 1e-9 * want.abs(), "force {f}, want {want}");
    let n = std::f64::consts::FRAC_1_SQRT_2;
    for (got, exp) in w.iter().zip([want * n, want * n]) {
        assert!((got - exp).abs() < 1e-9 * exp.abs(), "wall force {w:?}, want {want}·(1,1)/√2");
    }
    // the same ball against the infinite line: overlap 0.004 m along +y only
    let (f_line, w_line) = one_ball_against_wall(x, None);
    assert!((f_line + 400.0).abs() < 1e-9 * 400.0 && w_line[0] == 0.0, "line: {f_line} {w_line:?}");
}

/// Past the end and clear of the end point: no force (the infinite line would push with 900 N).
#[test]
fn segment_past_the_end_and_clear_gets_nothing() {
    let x = [1.012, 0.001];
    let (f, w) = one_ball_against_wall(x, Some([[0.0, 0.0], [1.0, 0.0]]));
    assert_eq!((f, w), (0.0, [0.0, 0.0]));
    let (f_line, _) = one_ball_against_wall(x, None);
    assert!((f_line + 900.0).abs() < 1e-9 * 900.0, "line: {f_line}");
}

/// A segment off the wall's line is refused with the field named.
#[test]
fn segment_off_its_line_is_an_error() {
    let law = ContactLaw { kn_n_per_m: 1.0e5, ks_n_per_m: 0.0, friction: 0.5, bond: None };
    let lat = BoxLattice::new(LatticeKind::Hcp, 4, 8, 0.01).unwrap();
    let mut model = Model::from_box_lattice(&lat, law, 1.0e5, 1.0).unwrap();
    model.walls[0].segment_m = Some([[0.0, 0.001], [1.0, 0.0]]);
    let e = Simulation::new(&model, &DemParams::default()).unwrap_err().to_string();
    assert!(e.contains("walls[0].segment_m"), "{e}");
}

/// The stress servo against the static oracle: confined compression of a 10×20 HCP box (ks = kn)
/// held by the top-wall servo at σ* = E_static·1e-4. At equilibrium the wall stress is σ* within
/// the servo tolerance (1e-6 relative here) and the strain is σ*/E_static within 1e-3 relative
/// (the twin tolerance; geometric nonlinearity at strain 1e-4 is ~1e-5 on HCP ks = kn, the
/// equilibrium criterion 1e-8 leaves ~1e-6).
#[test]
fn servo_holds_the_target_stress_at_the_static_strain() {
    let base = scene("hcp", 10, 20, 1.0e5, "confined_compression", "");
    let (st, _, _) = lab::run_static(&base).unwrap();
    let target = st.apparent_modulus_pa * 1e-4;
    let s = scene(
        "hcp",
        10,
        20,
        1.0e5,
        "confined_compression",
        &format!(
            "[dem]\nservo_wall = \"top\"\nservo_stress_pa = {target:e}\nservo_tolerance = 1e-6\nunbalanced_ratio = 1e-8\n"
        ),
    );
    let (rep, sim) = lab::run_dem(&s, &mut |_, _| {}).unwrap();
    assert!(rep.dem.converged, "servo did not converge: {:?}", rep.dem);
    let stress_err = rep.confined.stress_pa / target - 1.0;
    let strain_err = rep.confined.strain / 1e-4 - 1.0;
    let modulus_err = rep.confined.apparent_modulus_pa / st.apparent_modulus_pa - 1.0;
    eprintln!(
        "servo 10x20: target {target:.6e} Pa, stress err {stress_err:.3e}, strain {:.6e} (err {strain_err:.3e}), \
         modulus err {modulus_err:.3e}, steps {} (reached at {}), peak/target {:.4}",
        rep.confined.strain,
        rep.dem.steps,
        rep.schedule.ramp_steps,
        rep.peak_stress_pa / target
    );
    assert!(stress_err.abs() <= 1e-6, "stress {} vs {target}", rep.confined.stress_pa);
    assert!(strain_err.abs() <= 1e-3, "strain {} vs 1e-4", rep.confined.strain);
    // the wall force is the servo wall's, reported every step
    let top = &sim.walls()[1];
    assert!((top.normal_stress_pa(rep.confined.width_m) / target - 1.0).abs() <= 1e-6);
}

/// Bad servo keys get an error naming the key.
#[test]
fn bad_servo_keys_are_named() {
    let cases = [
        ("servo_wall = \"roof\"\nservo_stress_pa = 1e3\n", "dem.servo_wall"),
        ("servo_wall = \"top\"\nservo_stress_pa = 1e3\nservo_gain_factor = 0.0\n", "dem.servo_gain_factor"),
        ("servo_wall = \"top\"\nservo_stress_pa = 1e3\nservo_gain_factor = -0.5\n", "dem.servo_gain_factor"),
        ("servo_wall = \"top\"\nservo_stress_pa = 1e3\nservo_gain_factor = 1.5\n", "dem.servo_gain_factor"),
        ("servo_wall = \"top\"\n", "dem.servo_stress_pa"),
        ("servo_stress_pa = 1e3\n", "dem.servo_wall"),
        ("servo_wall = \"top\"\nservo_stress_pa = 0.0\n", "dem.servo_stress_pa"),
        (
            "servo_wall = \"top\"\nservo_stress_pa = 1e3\nservo_max_velocity_m_per_s = -1.0\n",
            "dem.servo_max_velocity_m_per_s",
        ),
        (
            "servo_wall = \"top\"\nservo_stress_pa = 1e3\n[dem.wall_velocity_m_per_s]\ntop = [0.0, -1e-3]\n",
            "dem.servo_wall",
        ),
        ("[dem.wall_velocity_m_per_s]\nroof = [0.0, 1e-3]\n", "dem.wall_velocity_m_per_s.roof"),
    ];
    for (extra, key) in cases {
        let text = format!(
            "[lattice]\nkind = \"hcp\"\ncolumns = 4\nrows = 8\nradius_m = 0.01\n[contacts]\nkn_n_per_m = 1.0e5\n\
             [load]\nkind = \"confined_compression\"\nstrain = 1.0e-4\n[dem]\n{extra}"
        );
        let e = Scene::from_toml(&text).unwrap_err().to_string();
        assert!(e.contains(key), "error for {key} was: {e}");
    }
}

/// The servo in tension (σ* < 0; the initial wall contacts are bilateral, as in the static
/// oracle), with the fastest allowed gain (factor 1): same tolerances as in compression.
#[test]
fn servo_holds_a_tensile_stress_at_the_static_strain() {
    let base = scene("hcp", 10, 20, 0.0, "confined_tension", "");
    let (st, _, _) = lab::run_static(&base).unwrap();
    let target = -st.apparent_modulus_pa * 1e-4;
    let s = scene(
        "hcp",
        10,
        20,
        0.0,
        "confined_compression",
        &format!(
            "[dem]\nservo_wall = \"top\"\nservo_stress_pa = {target:e}\nservo_gain_factor = 1.0\n\
             servo_tolerance = 1e-6\nunbalanced_ratio = 1e-8\n"
        ),
    );
    let (rep, _) = lab::run_dem(&s, &mut |_, _| {}).unwrap();
    assert!(rep.dem.converged, "servo did not converge: {:?}", rep.dem);
    assert_eq!(rep.confined.load, hcpdem::scene::LoadKind::ConfinedTension);
    let stress_err = -rep.confined.stress_pa / target - 1.0;
    let strain_err = rep.confined.strain / 1e-4 - 1.0;
    eprintln!(
        "servo tension 10x20 ks=0: stress err {stress_err:.3e}, strain err {strain_err:.3e}, steps {}",
        rep.dem.steps
    );
    assert!(stress_err.abs() <= 1e-6, "stress {} vs {target}", rep.confined.stress_pa);
    // 1e-3: the twin tolerance; HCP ks = 0 has a geometric nonlinearity of ~0.4·strain = 4e-5
    assert!(strain_err.abs() <= 1e-3, "strain {} vs 1e-4", rep.confined.strain);
}

/// A wall with a prescribed velocity moves `v·dt` per step (exactly, in the wall's point), and a
/// wall has one drive: prescribing the displacement or a servo on it is refused.
#[test]
fn prescribed_wall_velocity_moves_the_wall_and_excludes_other_drives() {
    let s = scene("hcp", 4, 8, 0.0, "confined_compression", "");
    let (_, model) = s.build().unwrap();
    let mut sim = Simulation::new(&model, &s.dem.solver()).unwrap();
    let v = [0.0, -1e-3];
    sim.set_wall_velocity(1, v).unwrap();
    let y0 = sim.walls()[1].point_m[1];
    let mut y = y0;
    for _ in 0..50 {
        sim.step().unwrap();
        y += v[1] * sim.dt_s();
    }
    assert_eq!(sim.walls()[1].point_m[1].to_bits(), y.to_bits());
    // the balls resist the advancing wall: its force points up (against the motion)
    assert!(sim.walls()[1].force_n[1] > 0.0, "force {:?}", sim.walls()[1].force_n);
    let e = sim.set_wall_displacement(1, [0.0, 0.0]).unwrap_err().to_string();
    assert!(e.contains("'top'"), "{e}");
    let servo =
        hcpdem::dynamics::Servo { target_stress_pa: 1.0, area_m2: 1.0, gain_factor: 0.5, max_velocity_m_per_s: 1.0 };
    let e = sim.set_servo(1, servo).unwrap_err().to_string();
    assert!(e.contains("'top'"), "{e}");
    let e = sim.set_servo(0, hcpdem::dynamics::Servo { gain_factor: 0.0, ..servo }).unwrap_err().to_string();
    assert!(e.contains("dem.servo_gain_factor"), "{e}");
}

/// Segment walls that span the box walls exactly change nothing: every wall contact projects onto
/// a segment's interior, so a confined-tension run gives the same bits as with infinite lines.
#[test]
fn box_of_segments_gives_the_bits_of_the_box_of_lines() {
    let s = scene("hcp", 10, 20, 1.0e5, "confined_tension", "");
    let (lattice, model) = s.build().unwrap();
    let (w, h) = (lattice.width_m, lattice.height_m);
    let mut segs = model.clone();
    for wall in segs.walls.iter_mut() {
        wall.segment_m = Some(match wall.name.as_str() {
            "bottom" => [[0.0, 0.0], [w, 0.0]],
            "top" => [[0.0, h], [w, h]],
            "left" => [[0.0, 0.0], [0.0, h]],
            _ => [[w, 0.0], [w, h]],
        });
    }
    let run = |m: &Model| {
        let protocol = ramp_protocol(m, 1, 1e-4 * h, 400, s.dem.unbalanced_ratio, 600);
        Dem::new(s.dem.solver()).run_with_state(m, &protocol, &mut lab::Quiet).unwrap().1.digest()
    };
    assert_eq!(run(&model), run(&segs));
    // the same with the top wall on a servo (the segment moves with its wall)
    let servo = |m: &Model| {
        let mut sim = Simulation::new(m, &s.dem.solver()).unwrap();
        let sv = hcpdem::dynamics::Servo {
            target_stress_pa: -13.0,
            area_m2: w,
            gain_factor: 0.5,
            max_velocity_m_per_s: 1e-4,
        };
        sim.set_servo(1, sv).unwrap();
        for _ in 0..600 {
            sim.step().unwrap();
        }
        assert!(sim.walls()[1].point_m[1] > h, "the tensile servo lifts the top wall");
        sim.digest()
    };
    assert_eq!(servo(&model), servo(&segs));
}

/// The servo's equilibrium does not depend on its gain: relaxation factors 0.1, 0.5 and 1 reach
/// the same strain (within 1e-5 relative: each stops within 1e-6 of σ* and at a force ratio of
/// 1e-8), and the energy balance closes (wall work = strain + kinetic + damping within 1e-4
/// relative; measured ~1e-8: the trapezoidal wall work is second-order accurate in dt).
#[test]
fn servo_equilibrium_is_independent_of_the_gain() {
    let target = 13.76307;
    let mut strains = Vec::new();
    for gain in [0.1, 0.5, 1.0] {
        let s = scene(
            "hcp",
            10,
            20,
            1.0e5,
            "confined_compression",
            &format!(
                "[dem]\nservo_wall = \"top\"\nservo_stress_pa = {target:e}\nservo_gain_factor = {gain}\n\
                 servo_tolerance = 1e-6\nunbalanced_ratio = 1e-8\n"
            ),
        );
        let (rep, _) = lab::run_dem(&s, &mut |_, _| {}).unwrap();
        assert!(rep.dem.converged, "gain {gain}: not converged");
        let e = rep.energy;
        eprintln!(
            "gain factor {gain}: strain {:.9e}, steps {} (target reached at {}), peak/target {:.6}, energy imbalance {:.3e} of {:.4e} J",
            rep.confined.strain,
            rep.dem.steps,
            rep.schedule.ramp_steps,
            rep.peak_stress_pa / target,
            e.imbalance_j() / e.wall_work_j,
            e.wall_work_j
        );
        assert!(e.imbalance_j().abs() <= 1e-4 * e.wall_work_j, "energy {e:?}");
        strains.push(rep.confined.strain);
    }
    for s in &strains {
        assert!((s / strains[0] - 1.0).abs() <= 1e-5, "strains {strains:?}");
    }
}

proptest! {
    /// Segment geometry over arbitrary positions: the contact normal is a unit vector; the gap to a
    /// segment is never smaller than the signed gap to its line (the segment is part of the line);
    /// equal to it when the centre projects onto the segment on its inward side, and to the
    /// unsigned distance behind it (a segment is a thin two-sided plate); the gap is continuous
    /// across the end points (within 1e-12 m of rounding) on both sides.
    #[test]
    fn segment_gap_properties(x in -2.0f64..3.0, y in -2.0f64..2.0, r in 1e-3f64..0.5, len in 0.1f64..2.0) {
        use hcpdem::dynamics::wall_gap;
        let seg = Some([[0.0, 0.0], [len, 0.0]]);
        let (g, n) = wall_gap([x, y], r, [0.0, 0.0], [0.0, 1.0], seg);
        let (gl, _) = wall_gap([x, y], r, [0.0, 0.0], [0.0, 1.0], None);
        prop_assert!(((n[0] * n[0] + n[1] * n[1]) - 1.0).abs() < 1e-12);
        prop_assert!(g >= gl - 1e-12);
        if (0.0..=len).contains(&x) && y >= 0.0 {
            prop_assert_eq!(g.to_bits(), gl.to_bits());
        }
        if (0.0..=len).contains(&x) && y < 0.0 {
            prop_assert_eq!(g, -y - r);
            prop_assert_eq!(n, [0.0, -1.0]);
        }
        for end in [0.0, len] {
            for side in [y.abs(), -y.abs()] {
                let (a, _) = wall_gap([end - 1e-13, side], r, [0.0, 0.0], [0.0, 1.0], seg);
                let (b, _) = wall_gap([end + 1e-13, side], r, [0.0, 0.0], [0.0, 1.0], seg);
                prop_assert!((a - b).abs() < 1e-12, "jump at {}: {} vs {}", end, a, b);
            }
        }
    }
}

/// The servo at one of the paper's sizes, 40×80 HCP ks = kn, default servo settings except the
/// stress tolerance: strain σ*/E_static within 1e-3 relative (measured 2.9e-6).
#[test]
fn servo_matches_the_static_oracle_on_40x80() {
    let base = scene("hcp", 40, 80, 1.0e5, "confined_compression", "");
    let (st, _, _) = lab::run_static(&base).unwrap();
    let target = st.apparent_modulus_pa * 1e-4;
    let s = scene(
        "hcp",
        40,
        80,
        1.0e5,
        "confined_compression",
        &format!("[dem]\nservo_wall = \"top\"\nservo_stress_pa = {target:e}\nservo_tolerance = 1e-6\n"),
    );
    let (rep, _) = lab::run_dem(&s, &mut |_, _| {}).unwrap();
    assert!(rep.dem.converged);
    let strain_err = rep.confined.strain / 1e-4 - 1.0;
    eprintln!(
        "servo 40x80: strain err {strain_err:.3e}, steps {}, peak/target {:.4}, {:.2} s",
        rep.dem.steps,
        rep.peak_stress_pa / target,
        rep.dem.wall_s
    );
    assert!((rep.confined.stress_pa / target - 1.0).abs() <= 1e-6);
    assert!(strain_err.abs() <= 1e-3, "strain {}", rep.confined.strain);
}

/// A ball held by supports (x, y and rotation fixed) pressed into a frictional wall that slides
/// under it: the shear spring loads until Coulomb's cap and then slips, so the wall carries
/// exactly `μ·N` along its motion (the cap is applied exactly), and the energy balance closes:
/// the wall work equals the slip dissipation plus the change of the stored spring energy (the
/// normal spring starts loaded by the initial overlap). Tolerance `k_s·Δ²` with `Δ = v·dt` the
/// slide of one step: sliding steps balance exactly (the slip work is the capped force times the
/// slip, as the trapezoidal wall work counts it); only the step where sliding starts carries a term
/// of at most `k_s·Δ²/2`.
#[test]
fn frictional_wall_slides_at_mu_n_and_balances_energy() {
    let (r, overlap, mu) = (0.01, 1e-4, 0.4);
    let mut model = ball_on_floor([0.0, r - overlap], r, None, 5.0e4, mu);
    model.fixed = vec![hcpdem::model::BallFix { ball: 0, x: true, y: true, rotation: true }];
    let mut sim = Simulation::new(&model, &DemParams::default()).unwrap();
    let v = 1e-3;
    sim.set_wall_velocity(0, [v, 0.0]).unwrap();
    for _ in 0..20_000 {
        sim.step().unwrap();
    }
    let f = sim.walls()[0].force_n;
    let n = -f[1];
    assert!((n / (1.0e5 * overlap) - 1.0).abs() < 1e-12, "the ball presses the wall down with k_n·overlap: {n}");
    assert_eq!(f[0], -(mu * n), "sliding: the wall is held back by exactly μN, got {f:?}");
    assert_eq!(sim.position_m(0)[0], 0.0);
    sim.update_strain_energy();
    let e = sim.energy();
    assert!(e.slip_j > 0.0);
    let e0 = n * n / (2.0 * 1.0e5);
    let step = v * sim.dt_s();
    assert!((e.imbalance_j() + e0).abs() <= 5.0e4 * step * step, "{e:?}, initial {e0}");
}

/// A frictional wall needs a shear spring: `friction > 0` with `ks = 0` is refused, naming it.
#[test]
fn friction_without_a_shear_spring_is_refused() {
    let mut model = BoxLattice::new(LatticeKind::Hcp, 4, 4, 0.01)
        .and_then(|l| {
            Model::from_box_lattice(
                &l,
                ContactLaw { kn_n_per_m: 1e5, ks_n_per_m: 0.0, friction: 0.5, bond: None },
                1e5,
                1.0,
            )
        })
        .unwrap();
    model.walls[0].friction = 0.3;
    let e = Simulation::new(&model, &DemParams::default()).unwrap_err().to_string();
    assert!(e.contains("ks_n_per_m") && e.contains("bottom"), "{e}");
}
