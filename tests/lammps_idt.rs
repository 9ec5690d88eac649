//! The IDT test's LAMMPS export (`export::lammps::idt_run`): the deck of the CI-size IDT holds
//! the model's balls, bonds, strips, rate and time step, and bad inputs are refused by name. No
//! LAMMPS needed (the cross-run is scripts/lammps-idt.sh).

use hcpdem::export::lammps;
use hcpdem::lab::{Drive, IdtSetup, IdtTest};
use hcpdem::model::Wall;
use hcpdem::scene::AnyScene;

fn ci_setup() -> (IdtTest, IdtSetup) {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/spec/scenes/idt/idt_ci_mix1_seed7.toml");
    let AnyScene::Idt(scene) = AnyScene::from_file(std::path::Path::new(path)).expect("scene") else {
        panic!("an IDT scene");
    };
    let test = IdtTest::from_scene(&scene).expect("test");
    let setup = test.setup(|_| {}).expect("setup");
    (test, setup)
}

/// Lines of `section` in a LAMMPS data file (from its header to the next blank line after rows).
fn section_rows<'a>(data: &'a str, section: &str) -> Vec<&'a str> {
    let mut lines = data.lines().skip_while(|l| !l.starts_with(section)).skip(1);
    let _ = lines.next(); // the blank line after the header
    lines.take_while(|l| !l.trim().is_empty()).collect()
}

fn number_after(input: &str, prefix: &str) -> f64 {
    let line = input.lines().find(|l| l.starts_with(prefix)).unwrap_or_else(|| panic!("no line {prefix}"));
    line[prefix.len()..].split_whitespace().next().and_then(|v| v.parse().ok()).expect(prefix)
}

/// The face of a `region ID block x0 x1 y0 y1 … rotate v_theta_ID px py …` towards the specimen,
/// rotated back into the lab frame: the segment the region stands for.
fn region_face(input: &str, id: &str) -> [[f64; 2]; 2] {
    let line = input.lines().find(|l| l.starts_with(&format!("region          {id} block"))).expect(id);
    let f: Vec<&str> = line.split_whitespace().collect();
    let num = |k: usize| f[k].parse::<f64>().expect("number");
    let (x0, x1, y0, y1) = (num(3), num(4), num(5), num(6));
    let r = f.iter().position(|&t| t == "rotate").expect("rotate");
    let (px, py) = (num(r + 2), num(r + 3));
    let theta = number_after(input, &format!("variable        theta_{id} equal"));
    // the face through the pivot is the one on y = py
    let y = if (y0 - py).abs() < (y1 - py).abs() { y0 } else { y1 };
    let rot = |x: f64| {
        let (dx, dy) = (x - px, y - py);
        [px + dx * theta.cos() - dy * theta.sin(), py + dx * theta.sin() + dy * theta.cos()]
    };
    [rot(x0), rot(x1)]
}

#[test]
fn lammps_idt_deck_holds_the_models_balls_bonds_strips_and_rate() {
    let (test, setup) = ci_setup();
    let (model, run) = lammps::idt_run(&setup, "idt.ci", &test.name, true).expect("run");
    let deck = lammps::deck(&model, &run).expect("deck");
    let (data, input) = (&deck.data, &deck.input);
    // counts: every ball an atom, every bonded contact a bond (912 and 2523 for this scene)
    let bonded = model.contacts.iter().filter(|c| c.bonded).count();
    assert_eq!((model.balls.len(), bonded), (912, 2523), "the CI IDT's size");
    assert!(data.contains(&format!("{} atoms\n", model.balls.len())) && data.contains(&format!("{bonded} bonds\n")));
    assert_eq!(section_rows(data, "Atoms").len(), model.balls.len());
    assert_eq!(section_rows(data, "Bonds").len(), bonded);
    assert_eq!((deck.info.balls, deck.info.bonds), (model.balls.len(), bonded));
    assert!(input.contains("bond_style      bpm/rotational break yes smooth no normalize no"));
    assert!(input.contains(&format!("variable        bonds_broken equal {bonded}-c_bonds_left/2")));
    // time step, damping, sampling: hcpdem's
    assert_eq!(number_after(input, "timestep"), setup.dt_s);
    assert!(
        input.contains(&format!("fix             damping all damping/cundall {0:e} {0:e}", setup.dem.local_damping))
    );
    let every = setup.protocol.sampling.every(setup.dt_s);
    assert!(input.contains(&format!("fix             curve all print {every} ")), "sample every {every} steps");
    // one density per phase (type = group + 1), as the DEM has them
    for (g, name) in model.group_names.iter().enumerate() {
        let rho = setup.dem.density_by_group_kg_per_m3[name];
        assert!(input.contains(&format!("variable        mass_{} atom {rho:e}*PI*radius*radius*", g + 1)), "{name}");
    }
    // the strips: each segment wall's region face is the model's (seated) segment, to rounding of
    // the printed 17 digits through one rotation (|x| ≤ 0.1 m: 1e-15 m is a few ulps)
    for (walls, name) in [(&setup.top_walls, "top_strip"), (&setup.bottom_walls, "bottom_strip")] {
        assert_eq!(walls.len(), test.idt.strip_segments as usize);
        for (k, &w) in walls.iter().enumerate() {
            let wall: &Wall = &model.walls[w as usize];
            let seg = wall.segment_m.expect("a segment");
            let face = region_face(input, &format!("{name}_{k}"));
            for (got, want) in face.iter().zip(&seg) {
                for c in 0..2 {
                    assert!((got[c] - want[c]).abs() < 1e-15, "{name}_{k}: face {face:?} against segment {seg:?}");
                }
            }
            assert!(input.contains(&format!(
                "fix             {name}_{k} all wall/gran/region granular hooke {:e} 0 tangential linear_nohistory 0 0 region {name}_{k} contacts",
                wall.kn_n_per_m
            )));
            let region =
                input.lines().find(|l| l.starts_with(&format!("region          {name}_{k} "))).expect("region");
            assert_eq!(
                region.contains(" move v_strip_dx v_strip_dy NULL "),
                name == "top_strip",
                "only the top strip moves"
            );
        }
    }
    // the strip velocity: −rate along y, as the protocol drives the top strip
    let Drive::Velocity { velocity_m_per_s } = setup.protocol.drives[setup.top_walls[0] as usize] else {
        panic!("the top strip moves at a constant velocity");
    };
    assert_eq!(velocity_m_per_s, [0.0, -test.rate_m_per_s()]);
    assert!(input.contains(&format!("variable        strip_dy equal {:e}*step*{:e}", velocity_m_per_s[1], setup.dt_s)));
    assert!(input.contains(&format!(
        "variable        strip_disp equal {:e}*step*{:e}",
        test.rate_m_per_s(),
        setup.dt_s
    )));
    // unbreakable: break no, and the bond forces dumped at each check for the break rules
    let (m2, r2) = lammps::idt_run(&setup, "idt.ci", &test.name, false).expect("run");
    let elastic = lammps::deck(&m2, &r2).expect("deck").input;
    assert!(elastic.contains("bpm/rotational break no "));
    let dump = format!("dump            bonds all local {} bonds.dump", every * lammps::IDT_CHECK_SAMPLES);
    assert!(elastic.contains(&dump) && !input.contains("dump "), "dumps only when bonds do not break");
}

#[test]
fn lammps_idt_export_refuses_what_it_cannot_map() {
    let (test, setup) = ci_setup();
    let err = |s: &IdtSetup| lammps::idt_run(s, "idt.ci", &test.name, true).unwrap_err().to_string();
    // a moving bottom strip
    let mut moving = setup.clone();
    for &w in &moving.bottom_walls {
        moving.protocol.drives[w as usize] = Drive::Velocity { velocity_m_per_s: [0.0, 0.05] };
    }
    let e = err(&moving);
    assert!(e.contains("bottom strip") && e.contains("fixed"), "{e}");
    // a ramp drive on a strip
    let mut ramp = setup.clone();
    ramp.protocol.drives[ramp.top_walls[0] as usize] =
        Drive::Ramp { displacement_m: [0.0, -1e-4], duration: hcpdem::lab::RampDuration::Steps(100) };
    let e = err(&ramp);
    assert!(e.contains("protocol.drives[") && e.contains("constant-velocity"), "{e}");
    // an infinite wall in a strip
    let mut line = setup.clone();
    line.model.walls[line.top_walls[0] as usize].segment_m = None;
    let e = err(&line);
    assert!(e.contains("infinite line") && e.contains("top_strip_0"), "{e}");
    // a wall that is not a strip's
    let mut extra = setup.clone();
    let mut wall = extra.model.walls[0].clone();
    wall.name = "side".into();
    extra.model.walls.push(wall);
    extra.protocol.drives.push(Drive::Fixed);
    let e = err(&extra);
    assert!(e.contains("side") && e.contains("not a loading strip"), "{e}");
    // a strip with two contact laws
    let mut laws = setup.clone();
    laws.model.walls[laws.top_walls[1] as usize].kn_n_per_m *= 2.0;
    let e = err(&laws);
    assert!(e.contains("top_strip_1") && e.contains("one law"), "{e}");
}
