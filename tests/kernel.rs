//! The DEM kernel's promises (issue 10): every SIMD path this CPU supports gives the same bits on
//! the same scenes — a bonded lattice, a confined-tension box whose bonds break, a loose packing
//! where contacts form and slip (against frictional walls, with supports), the CI IDT specimen
//! between frictional curved strips with supports while its bonds break — the law in the lanes is
//! `contact::update_linear_bond`'s on every path (intact, breaking in tension and in shear,
//! slipping, separated), and the locality renumbering of the balls is invisible (a model given in
//! any ball order gives the same results, ball for ball).

use hcpdem::contact::{BondStrength, ContactEvent, ContactLaw, ContactState, update_linear_bond};
use hcpdem::dynamics::{DemParams, SimdPath, Simulation, bench};
use hcpdem::exec::Dem;
use hcpdem::lab;
use hcpdem::model::{BallContact, BallFix, Balls, Model, Wall, WallContact};
use hcpdem::scene::{AnyScene, IdtScene};
use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg64;

use crate::dem::{ramp_protocol, scene};

/// The paths to compare, narrowest (the reference) first. On a CPU with only the scalar path the
/// comparisons below are vacuous; this machine class runs all three (printed).
fn paths() -> Vec<SimdPath> {
    let p = SimdPath::supported();
    eprintln!("SIMD paths compared: {p:?}");
    p
}

/// Run `f` on every path and require the same result (with `what` in the message).
fn same_on_every_path<T: PartialEq + std::fmt::Debug>(what: &str, f: impl Fn(SimdPath) -> T) -> T {
    let paths = paths();
    let reference = f(paths[0]);
    for &p in &paths[1..] {
        assert_eq!(f(p), reference, "{what}: {} differs from {}", p.name(), paths[0].name());
    }
    reference
}

/// The bench lattice (bonded HCP, normal and shear springs, rotation, seeded random velocities),
/// 2,970 balls (a partial last chunk), 200 steps.
#[test]
fn every_path_gives_the_same_bits_on_a_bonded_lattice() {
    let start = bench::lattice_simulation(3000).unwrap().digest();
    let digest = same_on_every_path("bonded lattice", |p| {
        let mut sim = bench::lattice_simulation(3000).unwrap();
        sim.set_simd_path(p).unwrap();
        assert_eq!(sim.simd_path(), p);
        for _ in 0..200 {
            sim.step().unwrap();
        }
        assert_eq!(sim.counters().tensile_breaks + sim.counters().shear_breaks, 0);
        sim.digest()
    });
    assert_ne!(digest, start, "the lattice moved");
}

/// A 10×20 HCP box in confined tension to 1.5 × the static first-break strain with breakable
/// bonds (tensile strength 0.5 N), energy tracked: the bonds break on the vector paths' event
/// path; the measurements (breaks in order, forces, energies, history) and the final state agree
/// bit for bit.
#[test]
fn every_path_gives_the_same_bits_when_bonds_break() {
    let bonds = "[bonds]\ntensile_strength_n = 0.5\nshear_strength_n = 0.8\n";
    let s = scene("hcp", 10, 20, 5.0e4, "confined_tension", bonds);
    let (_, model) = s.build().unwrap();
    let (st, _, _) = lab::run_static(&s).unwrap();
    let h = model.walls[1].point_m[1];
    let target = 1.5 * st.first_break_strain.unwrap() * h;
    let (breaks, _) = same_on_every_path("breaking confined tension", |p| {
        let params = DemParams { simd_path: Some(p), track_energy: true, ..s.dem.solver() };
        let protocol = ramp_protocol(&model, 1, target, 800, 1e-9, 1200);
        let (mut m, sim) = Dem::new(params).run_with_state(&model, &protocol, &mut lab::Quiet).unwrap();
        m.dem = None; // wall-clock timings
        (m.breaks.len(), (sim.digest(), format!("{m:?}")))
    });
    assert!(breaks > 0, "bonds broke");
}

/// A loose random packing of unbonded balls of three sizes (no contact in the model), squeezed by
/// two walls moving inwards, with friction 0.3 and energy tracked: contacts form during the run
/// (contact searches, contacts the model did not have), slide (slip work) and separate; the
/// layout is gathered, not contiguous. Same bits on every path.
#[test]
fn every_path_gives_the_same_bits_when_contacts_form_and_slip() {
    let model = loose_packing(7, 300);
    let run = |p: SimdPath| {
        let params = DemParams { simd_path: Some(p), dt_s: Some(2e-5), ..DemParams::default() };
        let mut sim = Simulation::new(&model, &params).unwrap();
        let mut rng = Pcg64::seed_from_u64(3);
        for k in 0..model.balls.len() {
            let v = [rng.random_range(-0.5..0.5), rng.random_range(-0.5..0.5)];
            sim.set_velocity(k, v, rng.random_range(-50.0..50.0));
        }
        sim.set_wall_velocity(0, [0.0, 0.05]).unwrap();
        sim.set_wall_velocity(1, [0.0, -0.05]).unwrap();
        for _ in 0..3000 {
            sim.step().unwrap();
        }
        let formed = sim.contacts().iter().filter(|c| c.origin == u32::MAX && c.state.fn_n != 0.0).count();
        (sim.digest(), sim.energy().slip_j.to_bits(), sim.counters().contact_searches, formed)
    };
    let (_, slip, searches, formed) = same_on_every_path("contacts forming and slipping", run);
    assert!(searches > 3, "the contact search ran during the run ({searches})");
    // measured: 19 of the contacts the model did not have carry force at the last step
    assert!(formed > 10, "contacts formed and carry force ({formed})");
    assert!(f64::from_bits(slip) > 0.0, "contacts slipped");
}

/// The loose packing of [`loose_packing`] against walls with friction 0.4 (shear springs of
/// 5e4 N/m), with three supports (ball 0 held in x, y and rotation, ball 1 in y only, ball 2 in
/// rotation only), energy tracked, the bottom wall pushed inwards and sliding sideways: the wall
/// contacts stick and slip, the held degrees of freedom stay at their initial values exactly, and
/// every path gives the same bits (state, wall shear forces, every energy term).
#[test]
fn every_path_gives_the_same_bits_with_wall_friction_and_supports() {
    let mut model = loose_packing(5, 300);
    for w in &mut model.walls {
        (w.friction, w.ks_n_per_m) = (0.4, 5e4);
    }
    model.fixed = vec![
        BallFix { ball: 0, x: true, y: true, rotation: true },
        BallFix { ball: 1, x: false, y: true, rotation: false },
        BallFix { ball: 2, x: false, y: false, rotation: true },
    ];
    let run = |p: SimdPath| {
        let params = DemParams { simd_path: Some(p), dt_s: Some(2e-5), ..DemParams::default() };
        let mut sim = Simulation::new(&model, &params).unwrap();
        let mut rng = Pcg64::seed_from_u64(9);
        for k in 0..model.balls.len() {
            let v = [rng.random_range(-0.5..0.5), rng.random_range(-0.5..0.5)];
            sim.set_velocity(k, v, rng.random_range(-50.0..50.0));
        }
        sim.set_wall_velocity(0, [0.02, 0.05]).unwrap();
        sim.set_wall_velocity(1, [0.0, -0.05]).unwrap();
        for _ in 0..3000 {
            sim.step().unwrap();
        }
        sim.update_strain_energy();
        let e = sim.energy();
        let energy = [e.strain_j, e.kinetic_j, e.damping_j, e.slip_j, e.break_j, e.wall_work_j].map(f64::to_bits);
        let shear: Vec<u64> = sim.wall_links().iter().map(|l| l.fs_n.to_bits()).collect();
        let held = [sim.position_m(0), [sim.position_m(1)[1], sim.rotation_rad(0)], [sim.rotation_rad(2), 0.0]];
        (sim.digest(), energy, shear, held.map(|h| h.map(f64::to_bits)))
    };
    let (_, energy, shear, held) = same_on_every_path("wall friction and supports", run);
    let b = &model.balls;
    assert_eq!(held[0], [b.x_m[0], b.y_m[0]].map(f64::to_bits), "ball 0 held at its place");
    assert_eq!(held[1], [b.y_m[1], 0.0].map(f64::to_bits), "ball 1 held in y, ball 0 in rotation");
    assert_eq!(held[2][0], 0.0f64.to_bits(), "ball 2 held in rotation");
    let sheared = shear.iter().filter(|&&s| f64::from_bits(s) != 0.0).count();
    assert!(sheared > 0, "wall contacts carry shear ({sheared})");
    assert!(f64::from_bits(energy[3]) > 0.0, "contacts slipped");
}

/// The CI IDT specimen (spec/scenes/idt/idt_ci_mix1_seed7.toml: 912 balls in five phases, curved
/// strips of segment walls) with strip friction 0.3, the twin check's two supports, the top strip
/// driven at 1 m/s (20 × the paper's rate, dynamic — to reach bond breaks within 6,000 steps),
/// energy tracked: the measurements (breaks in order with their loads, history, energies) and the
/// final state are the same bits on every path.
#[test]
fn every_path_gives_the_same_bits_on_the_ci_idt_with_friction_supports_and_breaks() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/spec/scenes/idt/idt_ci_mix1_seed7.toml");
    let mut scene: IdtScene = match AnyScene::from_file(std::path::Path::new(path)).unwrap() {
        AnyScene::Idt(s) => s,
        AnyScene::Box(_) => panic!("the CI IDT scene was read as a box scene"),
    };
    scene.idt.strip_friction = 0.3;
    scene.idt.rate_mm_per_s = 1000.0;
    scene.idt.allow_dynamic = true;
    let test = lab::IdtTest::from_scene(&scene).unwrap();
    let setup = lab::with_supports(&test.setup(|_| {}).unwrap());
    assert_eq!(setup.model.fixed.len(), 2);
    let mut protocol = setup.protocol.clone();
    protocol.termination.max_steps = 6000;
    protocol.termination.post_peak_fraction = None;
    let (breaks, _) = same_on_every_path("CI IDT", |p| {
        let params = DemParams { simd_path: Some(p), track_energy: true, ..setup.dem.clone() };
        let (mut m, sim) = Dem::new(params).run_with_state(&setup.model, &protocol, &mut lab::Quiet).unwrap();
        m.dem = None; // wall-clock timings
        let shear: Vec<u64> = sim.wall_links().iter().map(|l| l.fs_n.to_bits()).collect();
        (m.breaks.len(), (sim.digest(), shear, format!("{m:?}")))
    });
    assert!(breaks > 0, "bonds broke ({breaks})");
}

/// The law in the lanes against [`update_linear_bond`] itself (an independent expectation, not
/// one path against another): two balls of R = 10 mm on the x axis with one contact, `j` moving
/// along the tangent so that the shear increment is `Δδ_s = v·dt`, no damping, one step, on every
/// path. Seven cases: an intact bond, a tensile break, a shear break in compression (friction
/// cap) and in tension (both forces dropped), an unbonded contact slipping, one touching without
/// slip, and one separated. The stored shear force, the reported normal force and the bond flag
/// equal the function's bit for bit (the same operations on the same operands); the velocity and
/// spin change of ball 0 equal `F·dt/m` and `R·F_s·dt/I` to 1e-12 relative (one rounding of the
/// update, and of `F` recovered from it); a break is recorded with its mode.
#[test]
fn the_lanes_follow_update_linear_bond() {
    let law = ContactLaw {
        kn_n_per_m: 1e5,
        ks_n_per_m: 5e4,
        friction: 0.5,
        bond: Some(BondStrength { tensile_n: 10.0, shear_n: 0.3 }),
    };
    // (bonded, gap m, Δδ_s m, the expected event)
    let cases = [
        (true, -1e-5, 2e-6, ContactEvent::None),
        (true, 2e-4, 0.0, ContactEvent::TensileBreak),
        (true, -1e-5, 1.6e-5, ContactEvent::ShearBreak),
        (true, 5e-5, 1.6e-5, ContactEvent::ShearBreak),
        (false, -1e-5, 1.6e-5, ContactEvent::Slip),
        (false, -1e-5, 4e-6, ContactEvent::None),
        (false, 1e-5, 4e-6, ContactEvent::Separated),
    ];
    let r = 0.01;
    for (bonded, gap, ds, event) in cases {
        let model = Model {
            thickness_m: 1.0,
            balls: Balls { x_m: vec![0.0, 2.0 * r + gap], y_m: vec![0.0; 2], radius_m: vec![r; 2], group: vec![0; 2] },
            group_names: vec!["ball".into()],
            laws: vec![law],
            group_laws: vec![0],
            contacts: vec![BallContact { i: 0, j: 1, law: 0, bonded }],
            walls: vec![],
            wall_contacts: vec![],
            fixed: vec![],
        };
        let mut st = ContactState { fn_n: 0.0, fs_n: 0.0, bonded };
        let d = model.balls.x_m[1] - model.balls.x_m[0];
        assert_eq!(update_linear_bond(&law, &mut st, d - r - r, ds), event, "case {bonded} {gap} {ds}");
        for p in SimdPath::supported() {
            let params = DemParams { simd_path: Some(p), local_damping: 0.0, ..DemParams::default() };
            let mut sim = Simulation::new(&model, &params).unwrap();
            let dt = sim.dt_s();
            sim.set_velocity(1, [0.0, ds / dt], 0.0);
            // the increment the kernel sees: ((v_j − v_i)·t − 0)·dt with t = (0, 1)
            let ds_run = ds / dt * dt;
            let mut want = ContactState { fn_n: 0.0, fs_n: 0.0, bonded };
            update_linear_bond(&law, &mut want, d - r - r, ds_run);
            sim.step().unwrap();
            let what = format!("{} case bonded {bonded}, gap {gap:e}, Δδ_s {ds:e}", p.name());
            let c = sim.contacts()[0];
            assert_eq!(c.state.fs_n.to_bits(), want.fs_n.to_bits(), "{what}: F_s");
            assert_eq!(c.state.fn_n.to_bits(), want.fn_n.to_bits(), "{what}: F_n");
            assert_eq!(c.state.bonded, want.bonded, "{what}: bond");
            // applied force on ball 0 (the normal from 0 to 1 is +x, the tangent +y)
            let (m, inertia) = (sim.mass_kg(0), 0.5 * sim.mass_kg(0) * r * r);
            let (v, w) = sim.velocity(0);
            let close = |got: f64, want: f64, scale: f64| (got - want).abs() <= 1e-12 * scale;
            let scale = (want.fn_n.abs() + want.fs_n.abs()).max(1e-300) * dt / m;
            assert!(close(v[0], want.fn_n * dt / m, scale), "{what}: v_x {} vs {}", v[0], want.fn_n * dt / m);
            assert!(close(v[1], want.fs_n * dt / m, scale), "{what}: v_y {} vs {}", v[1], want.fs_n * dt / m);
            let ws = r * want.fs_n.abs().max(1e-300) * dt / inertia;
            assert!(close(w, r * want.fs_n * dt / inertia, ws), "{what}: ω {w} vs {}", r * want.fs_n * dt / inertia);
            let breaks = sim.take_breaks();
            let broke = matches!(event, ContactEvent::TensileBreak | ContactEvent::ShearBreak);
            assert_eq!(breaks.len(), broke as usize, "{what}: break records");
            if let Some(b) = breaks.first() {
                let mode = if event == ContactEvent::TensileBreak {
                    hcpdem::contact::BondCheck::TensileBreak
                } else {
                    hcpdem::contact::BondCheck::ShearBreak
                };
                assert_eq!((b.i, b.j, b.mode), (0, 1, mode), "{what}");
            }
        }
    }
}

/// `n` non-overlapping balls of radii 0.8, 1.0 and 1.2 × 5 mm dropped at random in a box
/// 0.3 × 0.2 m (300 balls fill about 40 %), four walls, no contacts.
fn loose_packing(seed: u64, n: usize) -> Model {
    let mut rng = Pcg64::seed_from_u64(seed);
    let (w, h) = (0.3, 0.2);
    let (mut x, mut y, mut r) = (Vec::new(), Vec::new(), Vec::new());
    while x.len() < n {
        let ri = 0.005 * [0.8, 1.0, 1.2][rng.random_range(0..3usize)];
        let (xi, yi) = (rng.random_range(ri..w - ri), rng.random_range(ri..h - ri));
        if (0..x.len()).all(|k| (x[k] - xi) * (x[k] - xi) + (y[k] - yi) * (y[k] - yi) > (r[k] + ri) * (r[k] + ri)) {
            x.push(xi);
            y.push(yi);
            r.push(ri);
        }
    }
    let law = ContactLaw { kn_n_per_m: 1e5, ks_n_per_m: 5e4, friction: 0.3, bond: None };
    let wall = |name: &str, point_m: [f64; 2], normal: [f64; 2]| Wall {
        name: name.into(),
        point_m,
        normal,
        kn_n_per_m: 1e5,
        segment_m: None,
        ks_n_per_m: 0.0,
        friction: 0.0,
    };
    Model {
        thickness_m: 1.0,
        balls: Balls { x_m: x, y_m: y, radius_m: r, group: vec![0; n] },
        group_names: vec!["ball".into()],
        laws: vec![law],
        group_laws: vec![0],
        contacts: vec![],
        walls: vec![
            wall("bottom", [0.0, 0.0], [0.0, 1.0]),
            wall("top", [0.0, h], [0.0, -1.0]),
            wall("left", [0.0, 0.0], [1.0, 0.0]),
            wall("right", [w, 0.0], [-1.0, 0.0]),
        ],
        wall_contacts: vec![],
        fixed: vec![],
    }
}

/// The model with its ball ids permuted by `perm` (new id of old ball `k` is `perm[k]`).
fn permuted(model: &Model, perm: &[u32]) -> Model {
    let n = model.balls.len();
    let mut inv = vec![0usize; n];
    for (k, &p) in perm.iter().enumerate() {
        inv[p as usize] = k;
    }
    let b = &model.balls;
    let pick = |v: &[f64]| inv.iter().map(|&k| v[k]).collect::<Vec<_>>();
    let mut out = model.clone();
    out.balls = Balls {
        x_m: pick(&b.x_m),
        y_m: pick(&b.y_m),
        radius_m: pick(&b.radius_m),
        group: inv.iter().map(|&k| b.group[k]).collect(),
    };
    out.contacts = model
        .contacts
        .iter()
        .map(|c| {
            let (i, j) = (perm[c.i as usize], perm[c.j as usize]);
            BallContact { i: i.min(j), j: i.max(j), ..*c }
        })
        .collect();
    out.wall_contacts = model.wall_contacts.iter().map(|w| WallContact { ball: perm[w.ball as usize], ..*w }).collect();
    out.wall_contacts.sort_unstable();
    out.fixed = model.fixed.iter().map(|f| BallFix { ball: perm[f.ball as usize], ..*f }).collect();
    out
}

/// The locality order is a property of the geometry, not of the ids: a lattice model with its
/// balls numbered at random runs to the same bits, ball for ball and contact for contact, as the
/// model in its own order (bonded 20×30 HCP box with finite strengths, walls with friction 0.5,
/// two supports, seeded velocities of 2e-3·R per critical step, the top wall pulled at that
/// speed, 400 steps, bonds breaking).
#[test]
fn the_ball_order_of_the_model_is_invisible() {
    let law = ContactLaw {
        kn_n_per_m: 1e5,
        ks_n_per_m: 1e5,
        friction: 0.5,
        bond: Some(BondStrength { tensile_n: 0.05, shear_n: 0.05 }),
    };
    let lattice = hcpdem::lattice::BoxLattice::new(hcpdem::lattice::LatticeKind::Hcp, 20, 30, 0.01).unwrap();
    let mut model = Model::from_box_lattice(&lattice, law, 1e5, 1.0).unwrap();
    model.fixed = vec![
        BallFix { ball: 3, x: true, y: true, rotation: true },
        BallFix { ball: 250, x: true, y: false, rotation: false },
    ];
    for w in &mut model.walls {
        (w.friction, w.ks_n_per_m) = (0.5, 1e5);
    }
    let n = model.balls.len();
    let mut perm: Vec<u32> = (0..n as u32).collect();
    let mut rng = Pcg64::seed_from_u64(11);
    for k in (1..n).rev() {
        perm.swap(k, rng.random_range(0..=k));
    }
    let shuffled = permuted(&model, &perm);
    let run = |m: &Model, id: &dyn Fn(usize) -> usize| {
        let mut sim = Simulation::new(m, &DemParams::default()).unwrap();
        let mut rng = Pcg64::seed_from_u64(5);
        let v = 2e-3 * 0.01 / sim.dt_crit_s();
        for k in 0..n {
            let (vx, vy, w) = (rng.random_range(-v..v), rng.random_range(-v..v), rng.random_range(-v..v) / 0.01);
            sim.set_velocity(id(k), [vx, vy], w);
        }
        sim.set_wall_velocity(1, [0.0, v]).unwrap();
        for _ in 0..400 {
            sim.step().unwrap();
        }
        sim
    };
    let a = run(&model, &|k| k);
    let b = run(&shuffled, &|k| perm[k] as usize);
    assert!(a.counters().tensile_breaks + a.counters().shear_breaks > 0, "bonds broke");
    for (k, &q) in perm.iter().enumerate() {
        let q = q as usize;
        assert_eq!(a.position_m(k).map(f64::to_bits), b.position_m(q).map(f64::to_bits), "ball {k}");
        let ((va, wa), (vb, wb)) = (a.velocity(k), b.velocity(q));
        assert_eq!((va.map(f64::to_bits), wa.to_bits()), (vb.map(f64::to_bits), wb.to_bits()), "ball {k}");
        assert_eq!(a.rotation_rad(k).to_bits(), b.rotation_rad(q).to_bits(), "ball {k}");
    }
    let key = |i: u32, j: u32| (i.min(j), i.max(j));
    let mut cb: Vec<_> = b
        .contacts()
        .iter()
        .map(|c| {
            let (i, j) = (perm.iter().position(|&p| p == c.i).unwrap(), perm.iter().position(|&p| p == c.j).unwrap());
            (key(i as u32, j as u32), c.state.fn_n.to_bits(), c.state.fs_n.to_bits(), c.state.bonded, c.origin)
        })
        .collect();
    cb.sort_unstable();
    let ca: Vec<_> = a
        .contacts()
        .iter()
        .map(|c| ((c.i, c.j), c.state.fn_n.to_bits(), c.state.fs_n.to_bits(), c.state.bonded, c.origin))
        .collect();
    assert_eq!(ca, cb);
    let walls = |s: &Simulation| s.walls().iter().map(|w| w.force_n.map(f64::to_bits)).collect::<Vec<_>>();
    assert_eq!(walls(&a), walls(&b));
    let breaks = |s: &Simulation, map: &dyn Fn(u32) -> u32| {
        let mut v: Vec<_> = s.breaks().iter().map(|r| (r.step, key(map(r.i), map(r.j)), r.fn_n.to_bits())).collect();
        v.sort_unstable();
        v
    };
    let back = |q: u32| perm.iter().position(|&p| p == q).unwrap() as u32;
    assert_eq!(breaks(&a, &|k| k), breaks(&b, &back));
}
