//! Neutral case files, the results grader and the LAMMPS deck (issue 9 §2–3): the export
//! round-trips through the static oracle, a results file written by an independent program
//! (scripts/neutral_solve.py, pure Python) passes, deliberately wrong results fail with a readable
//! table, and the LAMMPS deck carries the documented parameter mapping.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::process::Command;

use hcpdem::cases::{self, Method, NeutralCase, Quantity, ResultRow, Results, SuiteCase, Verdict};
use hcpdem::export::lammps::{self, BondStyle};
use hcpdem::statics::{self, RotationDofs};

fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("hcpdem-cases-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

/// Cases small enough for a quick test, plus one bond case (the first-break quantity).
fn small_cases() -> Vec<SuiteCase> {
    cases::suite()
        .expect("suite")
        .into_iter()
        .filter(|c| {
            (c.scene.lattice.columns * c.scene.lattice.rows <= 800
                && c.id != "spec.static.scc_box.7x3.ks50000.kw1e+09.confined_tension")
                || c.id == "scene.sec2.3.3_bond_hcp_ks0_40x80"
        })
        .collect()
}

#[test]
fn suite_is_every_spec_scene_and_every_model_vector() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("spec/scenes");
    let on_disk: BTreeSet<String> = std::fs::read_dir(&dir)
        .expect("spec/scenes")
        .filter_map(|e| {
            let p = e.ok()?.path();
            if p.extension()? == "toml" { Some(p.file_stem()?.to_string_lossy().to_string()) } else { None }
        })
        .collect();
    let embedded: BTreeSet<String> = cases::SPEC_SCENES.iter().map(|(s, _)| s.to_string()).collect();
    assert_eq!(embedded, on_disk, "src/cases/suite.rs SPEC_SCENES must list exactly spec/scenes/*.toml");
    let doc: serde_json::Value = serde_json::from_str(cases::SPEC_CASES_JSON).expect("cases.json");
    let vectors = doc["cases"]
        .as_array()
        .expect("cases")
        .iter()
        .filter(|c| cases::MODEL_SOURCES.contains(&c["source"].as_str().unwrap_or_default()))
        .count();
    let suite = cases::suite().expect("suite");
    assert_eq!(suite.len(), on_disk.len() + vectors + cases::generated_cases().expect("generated").len());
    let ids: BTreeSet<&str> = suite.iter().map(|c| c.id.as_str()).collect();
    assert_eq!(ids.len(), suite.len(), "case ids are unique");
}

#[test]
fn stated_values_are_the_expected_values_and_the_oracle_agrees() {
    // the stated value (spec/cases.json, or a generated case's closed form) is what a results file
    // is graded against; the oracle meets it within 1e-8 (spec/cases.json's regression values are
    // stated to 1e-9; the closed forms agree to rounding)
    for case in cases::suite().expect("suite").iter().filter(|c| !c.stated.is_empty()) {
        let (neutral, _) = NeutralCase::of(case).expect("neutral case");
        let setup = case.setup().expect("setup");
        let (_, load_n) = cases::oracle_solve(&setup).expect("oracle");
        let modulus = load_n / (setup.width_m * setup.model.thickness_m) / setup.strain;
        let stated = case.stated["apparent_modulus_pa"];
        assert_eq!(neutral.expected.apparent_modulus_pa, stated, "{}", case.id);
        assert!((modulus / stated - 1.0).abs() < 1e-8, "{}: oracle {modulus} vs stated {stated}", case.id);
        assert_eq!(
            neutral.expected.first_break_stress_pa,
            case.stated.get("first_break_stress_pa").copied(),
            "{}",
            case.id
        );
        if let Some(fb) = case.stated.get("first_break_stress_pa") {
            // the oracle's own first break (proportional scaling) meets the closed form
            let (sol, _) = cases::oracle_solve(&setup).expect("oracle");
            let (factor, _) = hcpdem::lab::first_break(&setup.model, &sol.contact_fn_n, &sol.contact_fs_n).expect("fb");
            let stress = load_n / (setup.width_m * setup.model.thickness_m);
            // 1e-10: the 7 × 3 SCC vector has a wall/ball contrast of 1e4 (measured 1.3e-12)
            assert!((factor * stress / fb - 1.0).abs() < 1e-10, "{}: {} vs {fb}", case.id, factor * stress);
        }
    }
}

/// The generated cases do what their ids say: the rotated box answers exactly as the unrotated one
/// (the forces are frame-invariant), the unilateral SCC box opens the columns with an unbonded
/// contact (zero force in every contact of them) and keeps the unbonded row contacts closed in
/// compression (the closed form of a row: 2·e/(9/kn + 2/kw)), the thickness case is 1/t × the
/// same box at t = 1, and the three-radii case has three radii.
#[test]
fn generated_cases_are_what_they_say() {
    let get = |id: &str| cases::find(id).expect("suite").unwrap_or_else(|| panic!("no case {id}"));
    // rotation
    let rotated = get("static.hcp_ks_eq_kn_5x10_rotated_27deg_tension");
    let (r, _) = NeutralCase::of(&rotated).expect("rotated");
    let plain = cases::scene_setup(&rotated.scene).expect("plain");
    let (sol, load) = cases::oracle_solve(&plain).expect("oracle");
    assert!((r.expected.top_wall_force_n / load - 1.0).abs() < 1e-12, "{} vs {load}", r.expected.top_wall_force_n);
    let largest = sol.contact_fn_n.iter().chain(&sol.contact_fs_n).fold(0.0f64, |m, f| m.max(f.abs()));
    for k in 0..sol.contact_fn_n.len() {
        assert!((r.expected.contact_fn_n[k] - sol.contact_fn_n[k]).abs() < 1e-12 * largest, "contact {k}");
        assert!((r.expected.contact_fs_n[k] - sol.contact_fs_n[k]).abs() < 1e-12 * largest, "contact {k}");
    }
    assert!(r.walls.iter().all(|w| w.normal[0].abs() > 0.4), "no wall is axis-aligned");
    // compression-only contacts, against the closed form of each column and row
    let uni = get("static.unilateral_scc_ks0_10x10_tension");
    let (u, _) = NeutralCase::of(&uni).expect("unilateral");
    let (kn, kw, e) = (1e5, 1e5, 0.5 * 1e-4 * u.load.width_m);
    let column = 1e-4 * u.load.height_m / (9.0 / kn + 2.0 / kw);
    let row = -2.0 * e / (9.0 / kn + 2.0 / kw);
    for (k, c) in u.contacts.iter().enumerate() {
        let (ri, ci, cj) = (c.i / 10, c.i % 10, c.j % 10);
        let f = u.expected.contact_fn_n[k];
        let want = if ci == cj { if [2, 5, 7].contains(&ci) { 0.0 } else { column } } else { row };
        assert!((f - want).abs() < 1e-12 * column, "contact ({}, {}) row {ri}: {f} vs {want}", c.i, c.j);
    }
    assert_eq!(u.contacts.iter().filter(|c| !c.bonded).count(), 5);
    // thickness: the same box at t = 1 has 0.063 × the modulus
    let thick = get("static.scc_ks0_10x20_thickness_0.063_tension");
    let mut unit = thick.scene.clone();
    unit.lattice.thickness_m = 1.0;
    let (_, load1) = cases::oracle_solve(&cases::scene_setup(&unit).expect("t = 1")).expect("oracle");
    let (t, _) = NeutralCase::of(&thick).expect("thickness");
    assert!((t.expected.top_wall_force_n / load1 - 1.0).abs() < 1e-12);
    // three radii
    let (three, _) = NeutralCase::of(&get("static.three_radii_hcp_6x8_per_pair_laws")).expect("three radii");
    let mut radii = three.balls.radius_m.clone();
    radii.sort_by(f64::total_cmp);
    radii.dedup_by(|a, b| (*a - *b).abs() < 1e-15);
    assert_eq!(radii.len(), 3, "{radii:?}");
    let laws: BTreeSet<u64> = three.contacts.iter().map(|c| c.kn_n_per_m.to_bits()).collect();
    assert_eq!(laws.len(), 3);
}

#[test]
fn export_round_trips_through_the_oracle() {
    let dir = temp_dir("roundtrip");
    let small = small_cases();
    let index = cases::export(&dir, &small).expect("export");
    assert_eq!(index.cases.len(), small.len());
    for (entry, original) in index.cases.iter().zip(&small) {
        let case = NeutralCase::read(&dir.join(&entry.dir).join("case.json")).expect("read back");
        let model = case.to_model().expect("model");
        let built = original.setup().expect("setup").model;
        // the files hold shortest round-trip decimals: the CSV, read with Rust's exact parser, gives
        // back every bit; serde_json's default float parser may be one ulp off, so the JSON model is
        // compared to within 2 ulps (Python's json module and strtod are exact)
        let ulps = |a: f64, b: f64| (a - b).abs() <= 2.0 * f64::EPSILON * b.abs();
        let b = (&model.balls, &built.balls);
        for k in 0..built.balls.len() {
            assert!(ulps(b.0.x_m[k], b.1.x_m[k]) && ulps(b.0.y_m[k], b.1.y_m[k]), "{} ball {k}", case.id);
            assert!(ulps(b.0.radius_m[k], b.1.radius_m[k]), "{} ball {k}", case.id);
        }
        assert_eq!(
            (&model.contacts, &model.wall_contacts, &model.laws),
            (&built.contacts, &built.wall_contacts, &built.laws)
        );
        // and the oracle's solver gives the oracle's answer: 1e-12 covers the ulp of input
        // (amplified by the conditioning, ≤ 1e4 wall/ball contrast among these cases)
        let sol = if statics::has_unilateral(&model) {
            statics::solve_unilateral(&model, &case.load.wall_displacement_m, RotationDofs::Auto)
                .expect("solve")
                .solution
        } else {
            statics::solve(&model, &case.load.wall_displacement_m, RotationDofs::Auto, &[]).expect("solve")
        };
        // the balls' force on the measured wall, against its displacement d
        let w = case.load.measured_wall as usize;
        let (d, f) = (case.load.wall_displacement_m[w], sol.wall_force_n[w]);
        let unit = [d[0] / d[0].hypot(d[1]), d[1] / d[0].hypot(d[1])];
        let force = -(f[0] * unit[0] + f[1] * unit[1]);
        let modulus = force / (case.load.width_m * case.thickness_m) / case.load.strain;
        let e = &case.expected;
        assert!(
            (force / e.top_wall_force_n - 1.0).abs() < 1e-12,
            "{}: force {force} vs {}",
            case.id,
            e.top_wall_force_n
        );
        let largest = e.contact_fn_n.iter().chain(&e.contact_fs_n).fold(0.0f64, |m, f| m.max(f.abs()));
        for k in 0..model.contacts.len() {
            assert!((sol.contact_fn_n[k] - e.contact_fn_n[k]).abs() <= 1e-12 * largest, "{} contact {k}", case.id);
            assert!((sol.contact_fs_n[k] - e.contact_fs_n[k]).abs() <= 1e-12 * largest, "{} contact {k}", case.id);
        }
        // a modulus stated by spec/cases.json is met to that file's tolerance (≤ 1e-9 here)
        let tol = if e.source["apparent_modulus_pa"].starts_with("spec/cases.json") { 1e-9 } else { 1e-12 };
        assert!((modulus / e.apparent_modulus_pa - 1.0).abs() < tol, "{}: modulus {modulus}", case.id);
        // the CSV tables hold the model's numbers, bit for bit
        let balls = std::fs::read_to_string(dir.join(&entry.dir).join("balls.csv")).expect("balls.csv");
        let rows: Vec<&str> = balls.lines().skip(1).collect();
        assert_eq!(rows.len(), built.balls.len());
        for (k, row) in rows.iter().enumerate() {
            let f: Vec<&str> = row.split(',').collect();
            assert_eq!(f[1].parse::<f64>().expect("x"), built.balls.x_m[k]);
            assert_eq!(f[2].parse::<f64>().expect("y"), built.balls.y_m[k]);
            assert_eq!(f[3].parse::<f64>().expect("r"), built.balls.radius_m[k]);
        }
        let contacts = std::fs::read_to_string(dir.join(&entry.dir).join("contacts.csv")).expect("contacts.csv");
        assert_eq!(contacts.lines().count(), case.contacts.len() + 1);
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn neutral_input_errors_name_the_field() {
    let case = &cases::suite().expect("suite")[0];
    let (good, _) = NeutralCase::of(case).expect("neutral");
    let mut bad = good.clone();
    bad.contacts[3].j = 100_000;
    assert!(bad.to_model().unwrap_err().to_string().contains("contacts[3]"));
    let mut bad = good.clone();
    bad.balls.radius_m[7] = -1.0;
    assert!(bad.to_model().unwrap_err().to_string().contains("balls.radius_m[7]"));
    let mut bad = good.clone();
    bad.contacts[0].kn_n_per_m = f64::NAN;
    assert!(bad.to_model().unwrap_err().to_string().contains("contacts[0].kn_n_per_m"));
    let mut bad = good;
    bad.contacts.swap(0, 1);
    assert!(bad.to_model().unwrap_err().to_string().contains("sorted"));
}

fn python3() -> Option<&'static str> {
    Command::new("python3").arg("--version").output().ok().filter(|o| o.status.success()).map(|_| "python3")
}

/// Run scripts/neutral_solve.py on the exported cases `ids` with `flags`; `None` when python3 is
/// absent.
fn python_results(dir: &Path, ids: &[&str], flags: &[&str]) -> Option<Results> {
    let python = python3()?;
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("scripts/neutral_solve.py");
    let out = dir.join(format!("results{}.json", flags.join("")));
    let status = Command::new(python)
        .arg(&script)
        .arg("--out")
        .arg(&out)
        .args(flags)
        .args(ids.iter().map(|id| dir.join(id).join("case.json")))
        .output()
        .expect("run neutral_solve.py");
    assert!(status.status.success(), "neutral_solve.py failed: {}", String::from_utf8_lossy(&status.stderr));
    Some(cases::parse_results(&std::fs::read_to_string(out).expect("results")).expect("parse"))
}

const PY_CASES: [&str; 8] = [
    "scene.sec2.1.3_hcp_ks0_5x10",
    "scene.sec2.2.3_hcp_ks_eq_kn_5x10",
    // SCC with ks > 0: a force-free gear mode the other solver must deal with; first break in tension
    "spec.static.scc_box.7x3.ks50000.kw1e+09.confined_tension",
    "scene.sec2.1.3_scc_ks0_5x10",
    "static.hcp_ks_eq_kn_5x10_rotated_27deg_tension",
    "static.three_radii_hcp_6x8_per_pair_laws",
    "static.unilateral_scc_ks0_10x10_tension",
    "static.unilateral_hcp_ks_eq_kn_8x8_compression",
];

#[test]
fn results_of_an_independent_python_solver_pass() {
    let dir = temp_dir("python");
    let suite = cases::suite().expect("suite");
    let chosen: Vec<SuiteCase> = suite.iter().filter(|c| PY_CASES.contains(&c.id.as_str())).cloned().collect();
    cases::export(&dir, &chosen).expect("export");
    let Some(results) = python_results(&dir, &PY_CASES, &["--contacts"]) else {
        eprintln!("SKIPPED results_of_an_independent_python_solver_pass: no python3 on PATH");
        return;
    };
    assert_eq!(results.method, Method::Static);
    let grade = cases::grade(&results).expect("grade");
    assert!(grade.pass, "{grade}");
    assert_eq!(grade.verdict, cases::Overall::Incomplete, "a subset of the suite is incomplete");
    // 2 scalars per case, first break for the two bonded tension cases, and every contact force
    assert_eq!(grade.rows.len(), 2 * PY_CASES.len() + 2, "{grade}");
    assert_eq!(grade.contacts.len(), PY_CASES.len());
    assert_eq!(grade.not_run.len(), suite.len() + cases::DYNAMIC_CASES.len() - PY_CASES.len());
    // the two solvers agree far inside the static tolerance (measured ≤ 2e-12)
    assert!(grade.rows.iter().all(|r| r.error.is_some_and(|e| e.abs() < 1e-10)), "{grade}");
    for (wrong, id) in [
        ("--wrong-shear-sign", PY_CASES[1]),
        ("--missing-wall=left", PY_CASES[1]),
        ("--swap-radii", PY_CASES[5]),
        ("--unbonded-tension", PY_CASES[6]),
        ("--axis-walls", PY_CASES[4]),
        ("--combined-break", PY_CASES[4]),
    ] {
        let results = python_results(&dir, &[id], &[wrong]).expect("python3 ran above");
        let grade = cases::grade(&results).expect("grade");
        assert!(!grade.pass, "{wrong} must fail:\n{grade}");
        let text = grade.to_string();
        assert!(text.contains("FAIL — |error|") && text.contains(id), "{wrong}: unreadable:\n{text}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

fn row(case: &str, quantity: &str, value: f64) -> ResultRow {
    ResultRow { case: case.into(), quantity: quantity.into(), value }
}

#[test]
fn wrong_unknown_duplicate_and_missing_rows_fail_readably() {
    let id = "scene.sec2.3.3_bond_hcp_ks0_40x80";
    let case = cases::find(id).expect("suite").expect("case");
    let (neutral, _) = NeutralCase::of(&case).expect("neutral");
    let e = &neutral.expected;
    let c = &neutral.contacts[5];
    let results = Results {
        method: Method::Static,
        rows: vec![
            row(id, "apparent_modulus_pa", e.apparent_modulus_pa * 1.01),
            row(id, "top_wall_force_n", e.top_wall_force_n),
            row(id, "top_wall_force_n", e.top_wall_force_n),
            row(id, "young_pa", 1.0),
            row(id, &format!("contact.{}.{}.fn_n", c.i, c.j), e.contact_fn_n[5]),
            row(id, "contact.0.3199.fn_n", 0.0),
            row("scene.no_such_case", "apparent_modulus_pa", 1.0),
        ],
    };
    let grade = cases::grade(&results).expect("grade");
    assert!(!grade.pass);
    let verdict = |q: &str| grade.rows.iter().find(|r| r.quantity == q && r.case == id).map(|r| r.verdict);
    assert_eq!(verdict("apparent_modulus_pa"), Some(Verdict::Fail));
    assert_eq!(verdict("young_pa"), Some(Verdict::Unknown));
    assert_eq!(verdict("contact.0.3199.fn_n"), Some(Verdict::Unknown));
    assert_eq!(verdict("first_break_stress_pa"), Some(Verdict::Missing));
    assert!(grade.rows.iter().any(|r| r.verdict == Verdict::Duplicate));
    assert!(grade.rows.iter().any(|r| r.case == "scene.no_such_case" && r.verdict == Verdict::Unknown));
    assert_eq!(grade.contacts.len(), 1);
    assert_eq!((grade.contacts[0].graded, grade.contacts[0].failed), (1, 0));
    let text = grade.to_string();
    for needle in [
        "FAIL — |error| 1.000e-2 > tolerance 1.0e-6 (relative to the expected value)",
        "MISSING — required for this case but absent from the results",
        "UNKNOWN — `young_pa` is not a quantity of the results format",
        "UNKNOWN — no case `scene.no_such_case` in the suite",
        "DUPLICATE",
    ] {
        assert!(text.contains(needle), "missing `{needle}` in:\n{text}");
    }
    // an empty file never passes
    let empty = cases::grade(&Results { method: Method::Static, rows: vec![] }).expect("grade");
    assert!(!empty.pass);
}

#[test]
fn results_formats_parse_and_tolerances_follow_the_method() {
    let json = r#"{"method": "dynamic", "solver": "x", "results": [
        {"case": "scene.sec2.1.3_hcp_ks0_5x10", "quantity": "apparent_modulus_pa", "value": 87250.0},
        {"case": "scene.sec2.1.3_hcp_ks0_5x10", "quantity": "top_wall_force_n", "value": null}]}"#;
    let r = cases::parse_results(json).expect("json");
    assert_eq!(r.method, Method::Dynamic);
    assert!(r.rows[1].value.is_nan(), "null is not a number: graded as a failure");
    let csv = "# produced by a test\n# method: dynamic\ncase,quantity,value\nscene.sec2.1.3_hcp_ks0_5x10,apparent_modulus_pa,87250\n";
    let c = cases::parse_results(csv).expect("csv");
    assert_eq!((c.method, c.rows[0].value), (Method::Dynamic, 87250.0));
    assert!(cases::parse_results("a,b\n1,2\n").unwrap_err().to_string().contains("case,quantity,value"));
    assert!(cases::parse_results(r#"{"method": "exact", "results": []}"#).unwrap_err().to_string().contains("method"));
    // 87250 is 8.6e-5 below the oracle's 87257.53: inside the dynamic bound, outside the static one
    let g = cases::grade(&c).expect("grade");
    assert_eq!(g.rows[0].verdict, Verdict::Pass, "{g}");
    let g = cases::grade(&Results { method: Method::Static, rows: c.rows.clone() }).expect("grade");
    assert_eq!(g.rows[0].verdict, Verdict::Fail, "{g}");
    let q = Quantity::ApparentModulus;
    assert_eq!(cases::tolerance(&q, Method::Dynamic, 1e-4).rel, 1e-3);
    assert_eq!(cases::tolerance(&q, Method::Dynamic, 1e-3).rel, 1e-2, "grows with the strain (geometric nonlinearity)");
    assert_eq!(Quantity::parse("contact.3.17.fs_n"), Some(Quantity::ContactShear { i: 3, j: 17 }));
    assert_eq!(Quantity::parse("contact.3.17.fs"), None);
}

fn scene(stem: &str) -> hcpdem::scene::Scene {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("spec/scenes").join(format!("{stem}.toml"));
    hcpdem::scene::Scene::from_file(&path).expect("scene")
}

#[test]
fn lammps_deck_maps_every_parameter() {
    let s = scene("sec2.2.3_hcp_ks_eq_kn_5x10");
    let (model, run) = lammps::scene_run(&s, "scene.x", BondStyle::Auto).expect("run");
    assert_eq!(run.bond_style, BondStyle::BpmRotational, "ks > 0 needs rotation");
    let deck = lammps::deck(&model, &run).expect("deck");
    let input = &deck.input;
    for line in [
        "dimension       2",
        "atom_style      bpm/sphere",
        "bond_style      bpm/rotational break no smooth no normalize no",
        "bond_coeff      1 1e5 1e5 0 0 1e300 1e300 1e300 1e300 0 0 0 0",
        "fix             integrate all nve/bpm/sphere disc",
        "fix             plane all enforce2d",
        "fix             damping all damping/cundall 7e-1 7e-1",
        "fix             wall_top wall_top spring/self 1e5 y",
        "fix             wall_left wall_left spring/self 1e5 x",
        "variable        mass atom 2.65e3*PI*radius*radius*1e0",
    ] {
        assert!(input.lines().any(|l| l.starts_with(line)), "no `{line}` in\n{input}");
    }
    // every wall contact of the model is in its wall's group, and nothing else
    for (w, wall) in model.walls.iter().enumerate() {
        let mut want: Vec<u32> =
            model.wall_contacts.iter().filter(|c| c.wall as usize == w).map(|c| c.ball + 1).collect();
        let prefix = format!("group           wall_{} id ", wall.name);
        let mut got: Vec<u32> = input
            .lines()
            .filter_map(|l| l.strip_prefix(&prefix))
            .flat_map(|ids| ids.split(' ').map(|x| x.parse::<u32>().expect("id")))
            .collect();
        want.sort_unstable();
        got.sort_unstable();
        assert_eq!(got, want, "wall {}", wall.name);
    }
    // the top wall is pushed by k_w·(d·m) per ball along its normal: d = −strain·H (down), m = (0, −1)
    let d = -s.load.strain * (2.0 * 0.01 + 9.0 * 3f64.sqrt() * 0.01);
    let push: f64 = input
        .lines()
        .find_map(|l| l.strip_prefix("variable        push_top equal "))
        .and_then(|v| v.strip_suffix("*v_ramp"))
        .expect("push")
        .parse()
        .expect("number");
    assert!((push - 1e5 * d).abs() < 1e-12 * push.abs(), "push {push} vs {}", 1e5 * d);
    // the data file holds every ball at its exact position and every bonded contact
    let atoms: Vec<Vec<f64>> = deck
        .data
        .lines()
        .skip_while(|l| !l.starts_with("Atoms"))
        .skip(2)
        .take_while(|l| !l.is_empty())
        .map(|l| l.split(' ').map(|x| x.parse().expect("number")).collect())
        .collect();
    assert_eq!(atoms.len(), model.balls.len());
    for (k, a) in atoms.iter().enumerate() {
        assert_eq!((a[3], a[5], a[6]), (2.0 * model.balls.radius_m[k], model.balls.x_m[k], model.balls.y_m[k]));
    }
    assert!(deck.data.contains(&format!("{} bonds", model.contacts.len())));
    // the time step is hcpdem's DEM step
    let sim = hcpdem::dynamics::Simulation::new(&model, &s.dem.solver()).expect("sim");
    assert_eq!(run.dt_s, sim.dt_s());
}

#[test]
fn lammps_harmonic_bonds_carry_half_kn_and_refuse_shear() {
    let s = scene("sec2.1.3_hcp_ks0_5x10");
    let (model, run) = lammps::scene_run(&s, "scene.y", BondStyle::Auto).expect("run");
    assert_eq!(run.bond_style, BondStyle::Harmonic);
    assert_eq!(run.equilibrium, lammps::Equilibrium::ForceRatio(s.dem.unbalanced_ratio));
    let deck = lammps::deck(&model, &run).expect("deck");
    // E = K (r − r0)²  ⇒  K = kn/2; one type per rest length (all 2R here up to 12 digits)
    assert!(deck.input.contains("bond_coeff      1 5e4 2e-2"), "{}", deck.input);
    assert_eq!(deck.info.bond_types.len(), 1);
    let shear = scene("sec2.2.3_hcp_ks_eq_kn_5x10");
    let e = lammps::scene_run(&shear, "scene.z", BondStyle::Harmonic).unwrap_err().to_string();
    assert!(e.contains("harmonic") && e.contains("ks > 0"), "{e}");
    let (_, bpm) = lammps::scene_run(&shear, "scene.z", BondStyle::Auto).expect("bpm");
    assert!(matches!(bpm.equilibrium, lammps::Equilibrium::WallForceSettled { rel_change: lammps::BPM_SETTLED, .. }));
}

#[test]
fn lammps_specimen_deck_has_breaking_bonds_and_granular_contacts() {
    let spec = hcpdem::specimen::build(&hcpdem::specimen::SpecimenParams::table1(1, 7).expect("mix"), |_| {})
        .expect("specimen");
    let run = lammps::unloaded_run(&spec.model, "specimen.mix1.seed7", "test").expect("run");
    let deck = lammps::deck(&spec.model, &run).expect("deck");
    assert!(deck.input.contains("bond_style      bpm/rotational break yes smooth no normalize no"));
    assert!(deck.input.contains("pair_style      granular") && deck.input.contains("special_bonds   lj 0 1 1"));
    assert!(!deck.input.contains("spring/self"), "no walls yet");
    // one bond type per law of the bonded contacts, with the law's strengths as Fcr, Fcs
    for t in &deck.info.bond_types {
        let law = &spec.model.laws[t.law as usize];
        let bond = law.bond.expect("bonded laws have strengths");
        let line = format!(
            "bond_coeff      {} {:e} {:e} 0 0 {:e} {:e} 1e300 1e300 0 0 0 0",
            t.bond_type, law.kn_n_per_m, law.ks_n_per_m, bond.tensile_n, bond.shear_n
        );
        assert!(deck.input.contains(&line), "no `{line}`");
    }
    assert_eq!(deck.info.bonds, spec.model.contacts.iter().filter(|c| c.bonded).count());
    let groups = spec.model.group_names.len();
    assert_eq!(deck.input.matches("pair_coeff").count(), groups * (groups + 1) / 2);
}
