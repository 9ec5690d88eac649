//! Integration tests: the IDT experiment (strips, protocol, stop, outputs), its twin check (the
//! static sequentially-linear path against the DEM) and the path solver against the linear static
//! oracle.

use hcpdem::dynamics::wall_gap;
use hcpdem::lab::{self, IdtTest};
use hcpdem::lattice::LatticeKind;
use hcpdem::scene::{AnyScene, IdtScene, StripShape};
use hcpdem::statics::{self, PathEnd, PathSpec, PathStop, RotationDofs};

fn ci_scene() -> IdtScene {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/spec/scenes/idt/idt_ci_mix1_seed7.toml");
    match AnyScene::from_file(std::path::Path::new(path)).expect("the CI IDT scene parses") {
        AnyScene::Idt(s) => s,
        AnyScene::Box(_) => panic!("the CI IDT scene was read as a box scene"),
    }
}

/// The twin check on the CI-size specimen (912 balls): at the slowest rate (0.5 mm/s,
/// v/c = 1.8e-6) the DEM's secant stiffness and first-break load agree with the static path within
/// 0.5 % and 1 % (measured −0.16 % and −0.35 %: the residual is the geometric nonlinearity at the
/// loaded balls, of the order of the local strain, 1.6e-3 at this load); the agreement degrades as
/// the rate rises (at the paper's 50 mm/s the stiffness is off by more than the tolerance). The
/// first break is the same bond in every run.
#[test]
fn idt_twin_check_on_the_ci_specimen() {
    let scene = ci_scene();
    let test = IdtTest::from_scene(&scene).unwrap();
    let setup = test.setup(|_| {}).unwrap();
    let t = lab::idt_twin(&test, &setup, &scene.check.rates_mm_per_s, scene.check.strength_scale).unwrap();
    eprintln!("{}", hcpdem::report::idt_twin_text(&t));
    assert!(t.pass, "the slowest rate is outside the tolerances");
    let slow = &t.rates[0];
    assert!(slow.same_bond);
    let fast = t.rates.last().unwrap();
    assert!(fast.rate_mm_per_s == 50.0 && fast.stiffness_difference.abs() > t.stiffness_tolerance);
    // static path: a few strip contacts close before the first break, no bond breaks early
    assert!(t.static_events >= 2 && t.static_factorisations == t.static_events + 1);
}

fn ci_test(edit: impl FnOnce(&mut IdtScene)) -> IdtTest {
    let mut scene = ci_scene();
    edit(&mut scene);
    IdtTest::from_scene(&scene).unwrap()
}

/// The curved strips: `strip_segments` segment walls with their vertices on an arc of the
/// specimen's radius (moved rigidly by the seating), chord 12.7 mm end to end, normals pointing
/// into the specimen; seated: the smallest gap over every ball is 0 within 1e-9 R, none penetrates.
#[test]
fn curved_strips_are_seated_arcs_of_the_specimen_circle() {
    let test = ci_test(|_| {});
    let setup = test.setup(|_| {}).unwrap();
    let m = &setup.model;
    let r_spec = 0.05;
    for (walls, seat, top) in
        [(&setup.top_walls, setup.seating_m[0], true), (&setup.bottom_walls, setup.seating_m[1], false)]
    {
        assert_eq!(walls.len(), 8);
        let first = m.walls[walls[0] as usize].segment_m.unwrap()[0];
        let last = m.walls[*walls.last().unwrap() as usize].segment_m.unwrap()[1];
        let chord = ((last[0] - first[0]).powi(2) + (last[1] - first[1]).powi(2)).sqrt();
        assert!((chord - 0.0127).abs() < 1e-12, "chord {chord}");
        // the arc, moved back by the seating, lies on the specimen's circle
        for &w in walls.iter() {
            let wall = &m.walls[w as usize];
            for v in wall.segment_m.unwrap() {
                let y = if top { v[1] + seat } else { v[1] - seat };
                let d = ((v[0] - r_spec).powi(2) + (y - r_spec).powi(2)).sqrt();
                assert!((d - r_spec).abs() < 1e-12, "vertex at {d}");
            }
            // the normal points to the specimen's side
            let n = wall.normal;
            assert!(if top { n[1] < -0.99 } else { n[1] > 0.99 }, "normal {n:?}");
        }
        let b = &m.balls;
        let rmin = b.radius_m[0];
        let mut min_gap = f64::INFINITY;
        for &w in walls.iter() {
            let wall = &m.walls[w as usize];
            for k in 0..b.len() {
                let (g, _) = wall_gap([b.x_m[k], b.y_m[k]], b.radius_m[k], wall.point_m, wall.normal, wall.segment_m);
                min_gap = min_gap.min(g);
            }
        }
        assert!(min_gap >= -1e-9 * rmin && min_gap <= 1e-9 * rmin, "min gap {min_gap}");
    }
}

/// Flat platens are one segment of the strip's width, horizontal.
#[test]
fn flat_platens_are_one_horizontal_segment() {
    let test = ci_test(|s| s.idt.strip = StripShape::Flat);
    let setup = test.setup(|_| {}).unwrap();
    for w in setup.top_walls.iter().chain(&setup.bottom_walls) {
        let wall = &setup.model.walls[*w as usize];
        let [a, b] = wall.segment_m.unwrap();
        assert_eq!(a[1], b[1]);
        assert!((b[0] - a[0] - 0.0127).abs() < 1e-15);
    }
    assert_eq!(setup.top_walls.len(), 1);
}

/// Bad input gets an error naming the key: a strip as wide as the disc, a rate ≤ 0, and a rate
/// that is not quasi-static (refused unless `allow_dynamic`).
#[test]
fn idt_bad_input_names_the_key() {
    let mut s = ci_scene();
    s.idt.strip_width_m = 0.1;
    assert!(IdtTest::from_scene(&s).unwrap_err().to_string().contains("idt.strip_width_m"));
    let mut s = ci_scene();
    s.idt.rate_mm_per_s = 0.0;
    assert!(IdtTest::from_scene(&s).unwrap_err().to_string().contains("idt.rate_mm_per_s"));
    let fast = ci_test(|s| s.idt.rate_mm_per_s = 5000.0);
    let e = fast.setup(|_| {}).unwrap_err().to_string();
    assert!(e.contains("idt.rate_mm_per_s") && e.contains("allow_dynamic") && e.contains("P-wave"), "{e}");
    let forced = ci_test(|s| {
        s.idt.rate_mm_per_s = 5000.0;
        s.idt.allow_dynamic = true;
    });
    assert!(forced.setup(|_| {}).is_ok());
    let e = IdtScene::from_toml("[idt]\nrate = 5.0\n").unwrap_err().to_string();
    assert!(e.contains("rate"), "{e}");
}

/// The CI-size IDT at the paper's rate runs to post-peak: it stops because the load fell below 0.4
/// of its peak after bonds broke; the top and bottom strips carry the same load at the peak
/// within 2 % (the specimen is in near-equilibrium there; over the whole curve the dynamic
/// imbalance is larger); `S_t = 2P/(πDt)`; and a second run gives the same curve, bit for bit.
#[test]
fn ci_idt_runs_to_post_peak_and_is_deterministic() {
    let test = ci_test(|_| {});
    let run = |t: &IdtTest| lab::run_idt(t, t.setup(|_| {}).unwrap(), &mut lab::Quiet).unwrap();
    let a = run(&test);
    let s = &a.summary;
    eprintln!("{}", hcpdem::report::idt_text(s));
    assert_eq!(s.stop, "post_peak");
    assert!(s.final_load_over_peak < 0.4);
    assert!(s.bonds_broken[0] + s.bonds_broken[1] > 0);
    assert!(s.force_balance.relative_at_peak < 0.02, "{:?}", s.force_balance);
    let st = 2.0 * s.peak_force_n / (std::f64::consts::PI * 0.1 * 0.063);
    assert_eq!(s.indirect_tensile_strength_pa, st);
    let fb = s.first_break.as_ref().unwrap();
    assert!(fb.load_n <= s.peak_force_n);
    let b = run(&test);
    assert_eq!(a.curve, b.curve, "same input, same curve");
    assert_eq!(a.measurements.breaks, b.measurements.breaks);
}

/// The path solver on a box with bilateral walls and unbreakable bonds is the linear static
/// solve: no event before the displacement limit, and the load at the limit equals the linear
/// oracle's top-wall force to 1e-9 (two independent assemblies and factorisations of the same
/// matrix; rounding only).
#[test]
fn static_path_on_a_linear_box_is_the_linear_solve() {
    let text = "[lattice]\nkind = \"hcp\"\ncolumns = 10\nrows = 20\nradius_m = 0.01\n[contacts]\nkn_n_per_m = 1.0e5\n\
                ks_n_per_m = 1.0e5\n[load]\nkind = \"confined_compression\"\nstrain = 1.0e-4\n";
    let scene = hcpdem::scene::Scene::from_toml(text).unwrap();
    let (lattice, model) = scene.build().unwrap();
    assert_eq!(lattice.kind, LatticeKind::Hcp);
    let delta = 1e-4 * lattice.height_m;
    let mut dir = vec![[0.0, 0.0]; model.walls.len()];
    dir[1] = [0.0, -1.0];
    let spec = PathSpec {
        wall_direction: dir,
        gauge_walls: vec![1],
        gauge_direction: [0.0, -1.0],
        candidate_gap_m: 0.0,
        stop: PathStop::FirstBreak,
        max_displacement_m: delta,
        max_events: 100,
    };
    let path = statics::sequentially_linear(&model, &spec).unwrap();
    assert_eq!(path.end, PathEnd::DisplacementLimit);
    assert_eq!(path.points.len(), 2, "start and end only: {:?}", path.points);
    let sol = statics::solve(&model, &[[0.0; 2], [0.0, -delta], [0.0; 2], [0.0; 2]], RotationDofs::Auto, &[]).unwrap();
    let linear = sol.wall_force_n[1][1];
    let p = path.points[1].load_n;
    assert!((p / linear - 1.0).abs() < 1e-9, "path {p} linear {linear}");
}
