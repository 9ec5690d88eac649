//! The dynamic cases (spec/cases-dynamic.md, issue 15 §3) on hcpdem's own DEM, their results
//! files through `check --results`'s grader, their export, and what they show about hcpdem's law.
//! The independent DEM and its wrong variants (the kill table) are `examples/dem_zoo.rs`.

use std::collections::BTreeMap;

use hcpdem::cases::{self, DynamicCase, Method, ResultRow, Results, Verdict};
use hcpdem::conformance::{self, DemOracle, StaticOracle};
use proptest::prelude::*;

mod dem {
    // The heavy case (the CI-size IDT, one run ≈ 6 CPU-s) is ignored here: `idt_case_through_export_and_check`
    // runs it once through the same grader and `check --results`. Run it here too with
    // `cargo test --release --test lib dynamic_cases::dem -- --ignored`.
    hcpdem::dynamic_conformance_tests!(hcpdem::conformance::DemOracle, heavy: #[ignore]);
}

/// The light dynamic cases (every one but [`cases::HEAVY_DYNAMIC_CASES`]).
fn light_suite() -> Vec<DynamicCase> {
    let ids = cases::DYNAMIC_CASES.iter().filter(|id| !cases::HEAVY_DYNAMIC_CASES.contains(id));
    ids.map(|id| cases::dynamic_case(id).expect("case")).collect()
}

fn temp_dir(name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("hcpdem-dyn-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

/// hcpdem's DEM on every dynamic case: the error of every graded row, relative to its scale
/// (printed with --nocapture; these are the figures of spec/cases-dynamic.md).
#[test]
fn hcpdem_errors_on_every_dynamic_case() {
    // the heavy IDT case: idt_case_through_export_and_check
    for case in light_suite() {
        let report = conformance::run_dynamic_case(&DemOracle, &case);
        for r in &report.rows {
            eprintln!(
                "{:<45} {:<24} error {:>10} tolerance {:.0e}",
                case.id,
                r.quantity,
                r.error.map_or("-".into(), |e| format!("{e:+.2e}")),
                r.tolerance.unwrap_or(f64::NAN)
            );
        }
        assert!(report.pass(), "{report}");
    }
}

/// The stored expected series of the box case are hcpdem's DEM output, bit for bit (the accept
/// flow: `HCPDEM_BLESS=1 cargo test --release --test lib dynamic_cases::box_regression`).
#[test]
fn box_regression_file_is_hcpdem_output() {
    let problem = cases::box_problem().expect("box problem");
    let run = conformance::run_hcpdem(&problem).expect("hcpdem DEM");
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(cases::BOX_REGRESSION_FILE);
    let text = cases::regression_csv(&run);
    if let crate::accept::Outcome::Differs(message) =
        crate::accept::compare_text_at(&path, &text, crate::accept::accepting())
    {
        panic!("{message}");
    }
}

/// The expected answer of `case` as results rows: every series sample and every read-off.
fn expected_rows(case: &DynamicCase) -> Vec<ResultRow> {
    let mut rows = Vec::new();
    for r in &case.problem.records {
        for (n, v) in r.steps.iter().zip(&case.expected.series[&r.name]) {
            rows.push(ResultRow { case: case.id.clone(), quantity: format!("{}@{n}", r.name), value: *v });
        }
    }
    for (q, v) in &case.expected.read_offs {
        rows.push(ResultRow { case: case.id.clone(), quantity: q.clone(), value: *v });
    }
    rows
}

fn json_of(rows: &[ResultRow]) -> String {
    serde_json::json!({"method": "dynamic", "results": rows}).to_string()
}

/// hcpdem's runs written as a JSON results file (and one case as CSV) pass `check --results`'s
/// grader; every dynamic case is graded and the static cases are listed as not in the results.
#[test]
fn results_files_of_hcpdem_runs_pass_the_grader() {
    let suite = light_suite();
    let mut rows = Vec::new();
    for case in &suite {
        let run = conformance::run_hcpdem(&case.problem).expect("run");
        rows.extend(case.rows_of(&run));
    }
    let results = cases::parse_results(&json_of(&rows)).expect("parse");
    assert_eq!(results.method, Method::Dynamic);
    let grade = cases::grade(&results).expect("grade");
    assert!(grade.pass, "{grade}");
    let heavy = cases::HEAVY_DYNAMIC_CASES.len();
    assert_eq!(grade.not_run.len(), cases::suite().expect("suite").len() + heavy, "{:?}", grade.not_run);
    assert!(
        grade
            .not_run
            .iter()
            .filter(|id| id.starts_with("dyn."))
            .all(|id| cases::HEAVY_DYNAMIC_CASES.contains(&id.as_str()))
    );
    // one summary row per series and one row per read-off, nothing else
    let want: usize = suite.iter().map(|c| c.problem.records.len() + c.read_offs.len()).sum();
    assert_eq!(grade.rows.len(), want, "{grade}");
    // CSV of one case
    let case = &suite[3];
    let mut csv = String::from("# method: dynamic\ncase,quantity,value\n");
    for r in rows.iter().filter(|r| r.case == case.id) {
        csv.push_str(&format!("{},{},{:e}\n", r.case, r.quantity, r.value));
    }
    let grade = cases::grade(&cases::parse_results(&csv).expect("csv")).expect("grade");
    assert!(grade.pass, "{grade}");
    assert_eq!(grade.not_run.len(), cases::suite().unwrap().len() + suite.len() - 1 + heavy);
}

fn grade_rows(rows: Vec<ResultRow>) -> cases::Grade {
    cases::grade(&Results { method: Method::Dynamic, rows }).expect("grade")
}

/// Wrong results fail, each with its own row: a sample off by twice its tolerance, a break one
/// step late, a missing sample, an unknown quantity, a duplicate.
#[test]
fn wrong_results_fail_with_a_readable_row() {
    let case = cases::dynamic_case("dyn.tension_break").unwrap();
    let exact = expected_rows(&case);
    assert!(grade_rows(exact.clone()).pass);
    let tol = case.tolerance("fn_n").unwrap();
    let mut rows = exact.clone();
    let k = rows.iter().position(|r| r.quantity == "fn_n@40").unwrap();
    rows[k].value += 2.0 * tol.tolerance * tol.scale;
    let g = grade_rows(rows);
    let text = g.to_string();
    assert!(!g.pass && text.contains("fn_n@40") && text.contains("1 outside tolerance"), "{text}");
    let mut rows = exact.clone();
    let k = rows.iter().position(|r| r.quantity == "tensile_break_time_s").unwrap();
    rows[k].value += case.problem.dt_s;
    let g = grade_rows(rows);
    assert!(g.rows.iter().any(|r| r.quantity == "tensile_break_time_s" && r.verdict == Verdict::Fail), "{g}");
    let mut rows = exact.clone();
    rows.retain(|r| r.quantity != "x0_m@7");
    let g = grade_rows(rows);
    assert!(
        g.rows.iter().any(|r| r.quantity == "x0_m@*" && r.verdict == Verdict::Missing && r.note.contains("steps 7")),
        "{g}"
    );
    for extra in ["fn_n@100000", "fn_n@3.5", "period_s"] {
        let mut rows = exact.clone();
        rows.push(ResultRow { case: case.id.clone(), quantity: extra.into(), value: 1.0 });
        let g = grade_rows(rows);
        assert!(g.rows.iter().any(|r| r.quantity == extra && r.verdict == Verdict::Unknown), "{extra}: {g}");
        assert!(!g.pass);
    }
    let mut rows = exact.clone();
    rows.push(rows[3].clone());
    let g = grade_rows(rows);
    assert!(g.rows.iter().any(|r| r.verdict == Verdict::Duplicate) && !g.pass, "{g}");
    let mut rows = exact;
    rows[5].value = f64::NAN;
    assert!(!grade_rows(rows).pass);
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// Both directions of the dynamic verdict, on any case and any single value (a series sample
    /// or a read-off): moved by less than its tolerance it passes, by more it fails.
    #[test]
    fn one_value_moved_passes_within_and_fails_beyond_its_tolerance(
        which in 0usize..cases::DYNAMIC_CASES.len(),
        pick in any::<prop::sample::Index>(),
        within in 0.0f64..0.99,
        beyond in 1.01f64..1e3,
        negative in any::<bool>(),
    ) {
        let case = cases::dynamic_case(cases::DYNAMIC_CASES[which]).unwrap();
        let exact = expected_rows(&case);
        let k = pick.index(exact.len());
        let name = exact[k].quantity.split('@').next().unwrap().to_string();
        let tol = case.tolerance(&name).unwrap();
        let sign = if negative { -1.0 } else { 1.0 };
        for (factor, pass) in [(within, true), (beyond, false)] {
            let mut rows = exact.clone();
            rows[k].value += sign * factor * tol.tolerance * tol.scale;
            let g = grade_rows(rows);
            prop_assert_eq!(g.pass, pass, "{} {} moved by {} × tolerance:\n{}", case.id, exact[k].quantity, factor, g);
        }
    }
}

/// The export: every dynamic case's case.json reads back as the case, index.json lists them next
/// to the static cases, and the CSV of expected series has one line per sample.
#[test]
fn dynamic_export_reads_back() {
    let dir = temp_dir("export");
    let statics: Vec<cases::SuiteCase> = cases::suite().unwrap().into_iter().take(1).collect();
    let suite = cases::dynamic_suite().unwrap();
    let entries = cases::export_all(&dir, &statics, &suite).expect("export").dynamic_cases;
    assert_eq!(entries.len(), suite.len());
    let index: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("index.json")).unwrap()).unwrap();
    assert_eq!(index["cases"].as_array().unwrap().len(), 1, "the static list is kept");
    assert_eq!(index["dynamic_cases"].as_array().unwrap().len(), suite.len());
    for (entry, case) in entries.iter().zip(&suite) {
        let back = DynamicCase::read(&dir.join(&entry.dir).join("case.json")).expect("read back");
        assert_eq!((&back.id, &back.required, back.problem.steps), (&case.id, &case.required, case.problem.steps));
        assert_eq!(back.problem.records, case.problem.records);
        for (name, values) in &case.expected.series {
            let got = &back.expected.series[name];
            // serde_json's default float parser may be one ulp off (Python's json and strtod are
            // exact); its `float_roundtrip` feature would be exact but moves the specimen digest
            // (the shipped template database is JSON), so it waits for its own commit
            assert!(values.iter().zip(got).all(|(a, b)| (a - b).abs() <= 2.0 * f64::EPSILON * a.abs()), "{name}");
        }
        // the optional keys of the IDT case (spec/cases-dynamic.md, Files) appear only where used:
        // the other cases' files are as they were before the keys existed
        let json = std::fs::read_to_string(dir.join(&entry.dir).join("case.json")).unwrap();
        let idt_keys =
            ["\"segment_m\"", "\"contact_detection\"", "\"velocity\"", "\"walls_load\"", "\"wall_displacement\""];
        assert_eq!(idt_keys.iter().any(|k| json.contains(k)), case.heavy, "{}", case.id);
        let csv = std::fs::read_to_string(dir.join(&entry.dir).join("expected_series.csv")).unwrap();
        let samples: usize = case.problem.records.iter().map(|r| r.steps.len()).sum();
        assert_eq!(csv.lines().count(), samples + 1, "{}", case.id);
    }
}

/// A solver that does not implement `run_dynamic` fails every dynamic case with a message that
/// says what to implement.
#[test]
fn a_solver_without_run_dynamic_fails_with_a_message() {
    let case = cases::dynamic_case("dyn.normal_period_pair").unwrap();
    let report = conformance::run_dynamic_case(&StaticOracle, &case);
    assert!(!report.pass());
    let text = report.to_string();
    assert!(text.contains("run_dynamic") && text.contains("spec/cases-dynamic.md"), "{text}");
}

/// What the cases pin about hcpdem's law, and what they leave alone. The shear increment uses
/// the radii as lever arms, `(R_i ω_i + R_j ω_j)`, not the distances to the contact point in the
/// middle of the gap, `R + g/2` (PFC): a rigid rotation of a pair with a gap `g` then loads the
/// shear spring by `k_s·g` per radian — not objective — which the dynamic cases avoid (their gaps
/// are zero wherever balls turn, or `|g|/R ≤ 3e-8`). Measured on a pair stretched by `g = 1e-6 m`
/// and turned 90°: hcpdem's `F_s` is the radius-lever closed form to rounding, `≈ k_s·g·π/2`.
#[test]
fn hcpdem_lever_arms_are_the_radii_a_gapped_rigid_rotation_shears() {
    let mut case = cases::dynamic_case("dyn.objectivity_rigid_rotation").unwrap();
    let g = 1e-6;
    let p = &mut case.problem;
    p.balls.x_m[1] += g;
    // no spin-up: the pair is only turned (about its new middle) and held
    let n1 = 100u64;
    let n2 = 10_000u64;
    let omega = 0.5 * std::f64::consts::PI / (n2 as f64 * p.dt_s);
    for m in &mut p.motions {
        match &mut m.kind {
            cases::MotionKind::Translate { omega_rad_per_s, .. } => *omega_rad_per_s = 0.0,
            cases::MotionKind::RotateAbout { centre_m, .. } => *centre_m = [0.01 + 0.5 * g, 0.0],
        }
    }
    let run = conformance::run_hcpdem(p).expect("run");
    let fs_end = *run.series["fs_n"].last().unwrap();
    let fn_end = *run.series["fn_n"].last().unwrap();
    let (ks, kn, r) = (5e5, 1e6, 0.01);
    let phi = omega * p.dt_s;
    let d = 2.0 * r + g;
    // radii as lever arms: each step of the rotation adds k_s·(d·sin φ − 2R·φ)
    let radii = n2 as f64 * ks * (d * phi.sin() - 2.0 * r * phi);
    // the contact point's distances R + g/2: k_s·(d·sin φ − d·φ), the chord error only
    let contact_point = n2 as f64 * ks * d * (phi.sin() - phi);
    eprintln!(
        "gapped pair turned 90°: F_n = {fn_end:.6e} N (k_n·g = {:.6e}), F_s = {fs_end:.9e} N; radius levers \
         {radii:.9e}, contact-point levers {contact_point:.3e}, k_s·g·π/2 = {:.6e}",
        kn * g,
        ks * g * 0.5 * std::f64::consts::PI
    );
    assert!((fs_end - radii).abs() < 1e-9 * radii.abs(), "{fs_end} vs {radii}");
    assert!((fn_end - kn * g).abs() < 1e-6 * kn * g);
    assert!(contact_point.abs() < 1e-3 * radii.abs());
    let _ = n1;
}

/// `Simulation::prescribe_motion` moves a ball by exactly `dt·v` per step and refuses a ball that
/// does not exist or a non-finite velocity; a free ball next to it is untouched.
#[test]
fn prescribed_motion_is_exact_and_checked() {
    let case = cases::dynamic_case("dyn.tension_break").unwrap();
    let model = conformance::model_of(&case.problem).unwrap();
    let params = hcpdem::dynamics::DemParams { dt_s: Some(case.problem.dt_s), ..Default::default() };
    let mut sim = hcpdem::dynamics::Simulation::new(&model, &params).unwrap();
    let x0 = sim.position_m(1);
    let v = [0.0095, -0.002];
    sim.prescribe_motion(1, Some((v, 3.0))).unwrap();
    for _ in 0..10 {
        sim.step().unwrap();
    }
    let x = sim.position_m(1);
    let want = [x0[0] + 10.0 * v[0] * sim.dt_s(), x0[1] + 10.0 * v[1] * sim.dt_s()];
    assert!((x[0] - want[0]).abs() < 1e-15 && (x[1] - want[1]).abs() < 1e-15, "{x:?} vs {want:?}");
    assert!((sim.rotation_rad(1) - 30.0 * sim.dt_s()).abs() < 1e-15);
    assert_eq!(sim.velocity(1), (v, 3.0));
    assert!(sim.position_m(0)[0] > 0.0, "the free ball is pulled along");
    assert!(sim.prescribe_motion(2, None).unwrap_err().to_string().contains("ball 2 does not exist"));
    assert!(sim.prescribe_motion(1, Some(([f64::NAN, 0.0], 0.0))).is_err());
    sim.prescribe_motion(1, None).unwrap();
    let before = sim.velocity(1).0;
    sim.step().unwrap();
    assert_ne!(sim.velocity(1).0, before, "free again: its velocity follows its force");
}

/// `hcpdem check --results` grades a dynamic results file and exits 1 when a value is wrong.
#[test]
fn check_results_cli_grades_dynamic_cases() {
    let dir = temp_dir("cli");
    std::fs::create_dir_all(&dir).unwrap();
    let case = cases::dynamic_case("dyn.shear_break_under_tension").unwrap();
    let rows = expected_rows(&case);
    let good = dir.join("good.json");
    std::fs::write(&good, json_of(&rows)).unwrap();
    let exe = env!("CARGO_BIN_EXE_hcpdem");
    // one case on purpose: the subset is named (an unnamed subset is INCOMPLETE, exit 4)
    let only = ["--cases", "dyn.shear_break_under_tension"];
    let out = std::process::Command::new(exe).args(["check", "--results"]).arg(&good).args(only).output().unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "{text}{}", String::from_utf8_lossy(&out.stderr));
    assert!(text.contains("shear_break_time_s") && text.contains("fs_n@*"), "{text}");
    let mut wrong = rows;
    let by: BTreeMap<&str, usize> = wrong.iter().enumerate().map(|(k, r)| (r.quantity.as_str(), k)).collect();
    let k = by["shear_break_time_s"];
    wrong[k].value = 101.0 * case.problem.dt_s; // the linear combined rule's step
    let bad = dir.join("bad.json");
    std::fs::write(&bad, json_of(&wrong)).unwrap();
    let out = std::process::Command::new(exe).args(["check", "--results"]).arg(&bad).args(only).output().unwrap();
    assert_eq!(out.status.code(), Some(1), "{}", String::from_utf8_lossy(&out.stdout));
}

/// An outsider's code: scripts/dyn_solve.py (pure Python, written from spec/cases-dynamic.md, reading
/// only the exported case.json files) passes every dynamic case through the results-file grader.
/// Skipped (with a message) when python3 is absent.
#[test]
fn results_of_an_independent_python_dem_pass() {
    let python = std::process::Command::new("python3").arg("--version").output().ok().filter(|o| o.status.success());
    if python.is_none() {
        eprintln!("SKIPPED results_of_an_independent_python_dem_pass: no python3 on PATH");
        return;
    }
    let dir = temp_dir("python");
    // the heavy IDT case is not for a pure-Python DEM (2e8 ball-steps; dyn_solve.py refuses it)
    let suite = light_suite();
    cases::export_all(&dir, &[], &suite).expect("export");
    let script = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scripts/dyn_solve.py");
    let out = dir.join("results.json");
    let run = std::process::Command::new("python3")
        .arg(&script)
        .arg("--out")
        .arg(&out)
        .args(suite.iter().map(|c| dir.join(&c.id).join("case.json")))
        .output()
        .expect("run dyn_solve.py");
    assert!(run.status.success(), "dyn_solve.py failed: {}", String::from_utf8_lossy(&run.stderr));
    let results = cases::parse_results(&std::fs::read_to_string(out).unwrap()).expect("parse");
    let grade = cases::grade(&results).expect("grade");
    assert!(grade.pass, "{grade}");
    let graded: std::collections::BTreeSet<&str> = grade.rows.iter().map(|r| r.case.as_str()).collect();
    assert_eq!(graded.len(), suite.len());
    // rounding only: the largest error of a series is 2.9e-9 of its scale (the damped disc's y)
    let worst = grade
        .rows
        .iter()
        .filter(|r| r.quantity.ends_with("@*"))
        .filter_map(|r| r.error)
        .fold(0.0f64, |m, e| m.max(e.abs()));
    eprintln!("dyn_solve.py: worst series error {worst:.2e} of the scale");
    assert!(worst < 1e-8, "{grade}");
}

/// Completeness by method: a `static` results file is required to report every static case and
/// no dynamic one (a static solver cannot run them); a `dynamic` file every case, dynamic ones
/// included — so a dynamic file that leaves out a dynamic case is incomplete.
#[test]
fn dynamic_cases_are_required_from_dynamic_results_only() {
    let case = cases::dynamic_case("dyn.tension_break").unwrap();
    let rows = expected_rows(&case);
    for (method, want_dynamic) in [(Method::Static, 0), (Method::Dynamic, cases::DYNAMIC_CASES.len())] {
        let results = Results { method, rows: rows.clone() };
        let grade = cases::grade(&results).unwrap();
        let dynamic_required = grade.required_cases.iter().filter(|id| id.starts_with("dyn.")).count();
        assert_eq!(dynamic_required, want_dynamic, "{method:?}");
        assert!(!grade.complete, "{method:?}: one case of the suite is not complete");
        assert_eq!(grade.verdict, cases::Overall::Incomplete, "{method:?}");
    }
    // named on purpose, the one case is complete
    let options = cases::GradeOptions { cases: Some(vec!["dyn.tension_break".into()]), allow_incomplete: false };
    let grade = cases::grade_with(&Results { method: Method::Dynamic, rows }, &options).unwrap();
    assert_eq!(grade.verdict, cases::Overall::Pass, "{grade}");
}

/// `a` and `b` alike, numbers within 2 ulps.
fn same_to_ulps(a: &serde_json::Value, b: &serde_json::Value) -> bool {
    use serde_json::Value;
    match (a, b) {
        (Value::Number(x), Value::Number(y)) => {
            let (x, y) = (x.as_f64().unwrap(), y.as_f64().unwrap());
            (x - y).abs() <= 2.0 * f64::EPSILON * y.abs()
        }
        (Value::Array(x), Value::Array(y)) => x.len() == y.len() && x.iter().zip(y).all(|(p, q)| same_to_ulps(p, q)),
        (Value::Object(x), Value::Object(y)) => {
            x.len() == y.len() && x.iter().all(|(k, v)| y.get(k).is_some_and(|w| same_to_ulps(v, w)))
        }
        _ => a == b,
    }
}

/// The CI-size IDT case (spec/cases-dynamic.md Sec. 9) on hcpdem's DEM — one run (≈ 6 CPU-s), used
/// three ways: (1) its series are the stored regression file, bit for bit (the accept flow:
/// `HCPDEM_BLESS=1 cargo test --release --test lib dynamic_cases::idt_case`, then rebuild: the file
/// is compiled in); (2) `hcpdem cases export` writes the case, whose case.json reads back as the
/// problem that was run (so the exported files alone are the run); (3) the run graded in-process
/// (`conformance::grade_run`, the grader of `dynamic_conformance_tests!`) and as a results file by
/// `hcpdem check --results` passes. (Before the file is blessed, (2) and (3) cannot build the case.)
#[test]
fn idt_case_through_export_and_check() {
    let problem = cases::idt_problem().expect("the IDT problem");
    let run = conformance::run_hcpdem(&problem).expect("hcpdem DEM");
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(cases::IDT_REGRESSION_FILE);
    let text = cases::regression_csv_of(&problem, &run);
    if let crate::accept::Outcome::Differs(message) =
        crate::accept::compare_text_at(&path, &text, crate::accept::accepting())
    {
        panic!("{message}");
    }
    let dir = temp_dir("idt-export");
    let exe = env!("CARGO_BIN_EXE_hcpdem");
    let out = std::process::Command::new(exe).args(["cases", "export", "--out"]).arg(&dir).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let case = DynamicCase::read(&dir.join(cases::IDT_CASE).join("case.json")).expect("read the exported case");
    assert!(case.heavy);
    // serde_json's default float parser may be one ulp off (see dynamic_export_reads_back): the
    // problem read back is the problem that was run to 2 ulps in every number — a rounding-level
    // change of the kind the band is measured on (`idt_rounding_spread`: ±1 ulp of every centre)
    let (a, b) = (serde_json::to_value(&case.problem).unwrap(), serde_json::to_value(&problem).unwrap());
    assert!(same_to_ulps(&a, &b), "the exported case.json reads back as the problem that was run");
    let rows = conformance::grade_run(&case, &run);
    let failing: Vec<_> = rows.iter().filter(|r| r.verdict != Verdict::Pass).collect();
    assert!(failing.is_empty() && !rows.is_empty(), "{failing:#?}");
    for r in &rows {
        eprintln!("{:<24} error {:>10}", r.quantity, r.error.map_or("-".into(), |e| format!("{e:+.2e}")));
    }
    let results = dir.join("results.json");
    std::fs::write(&results, json_of(&case.rows_of(&run))).unwrap();
    let out = std::process::Command::new(exe)
        .args(["check", "--results"])
        .arg(&results)
        .args(["--cases", cases::IDT_CASE])
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "{text}{}", String::from_utf8_lossy(&out.stderr));
    assert!(text.contains("peak_top_load_n") && text.contains("top_load_n@*"), "{text}");
    let _ = std::fs::remove_dir_all(dir);
}

/// The IDT problem under a rounding-level change that leaves its physics alone: `mirror` (x → −x:
/// another summation order and other signs), `shift` (every point moved by a few cm: other
/// rounding of every position), `ulp<seed>` (every ball centre ±1 ulp, signs from `seed`).
fn idt_perturbed(p: &cases::DynamicProblem, how: &str) -> cases::DynamicProblem {
    let mut q = p.clone();
    let b = &mut q.balls;
    match how {
        "mirror" => {
            b.x_m.iter_mut().for_each(|x| *x = -*x);
            for w in &mut q.walls {
                w.point_m[0] = -w.point_m[0];
                w.normal[0] = -w.normal[0];
                if let Some(s) = w.segment_m.as_mut() {
                    *s = [[-s[1][0], s[1][1]], [-s[0][0], s[0][1]]];
                }
            }
        }
        "shift" => {
            let d = [0.0371, 0.0213];
            b.x_m.iter_mut().for_each(|x| *x += d[0]);
            b.y_m.iter_mut().for_each(|y| *y += d[1]);
            for w in &mut q.walls {
                w.point_m = [w.point_m[0] + d[0], w.point_m[1] + d[1]];
                if let Some(s) = w.segment_m.as_mut() {
                    *s = [[s[0][0] + d[0], s[0][1] + d[1]], [s[1][0] + d[0], s[1][1] + d[1]]];
                }
            }
        }
        _ => {
            let mut state: u64 = how.trim_start_matches("ulp").parse::<u64>().unwrap() * 0x9E37_79B9_7F4A_7C15 + 1;
            let mut ulp = |v: &mut f64| {
                state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
                let bits = v.to_bits();
                *v = f64::from_bits(if (state >> 33) & 1 == 0 { bits + 1 } else { bits - 1 });
            };
            b.x_m.iter_mut().for_each(&mut ulp);
            b.y_m.iter_mut().for_each(&mut ulp);
        }
    }
    q
}

/// The evidence for the IDT case's tolerance band (spec/cases-dynamic.md Sec. 9): hcpdem's own curve
/// under rounding-level changes of the problem (`idt_perturbed`), against the case's expected
/// series — the largest `|Δload|/peak` before and after the peak, `|Δpeak|/peak`, and the whole
/// grade (every perturbed run must pass the case). About 6 CPU-s a run:
/// `cargo test --release --test lib dynamic_cases::idt_rounding_spread -- --ignored --nocapture`.
#[test]
#[ignore]
fn idt_rounding_spread() {
    let case = cases::dynamic_case(cases::IDT_CASE).expect("case");
    let steps = &case.record("top_load_n").unwrap().steps;
    let base = &case.expected.series["top_load_n"];
    let peak = case.expected.read_offs["peak_top_load_n"];
    let at_peak = base.iter().position(|&v| v == peak).unwrap();
    eprintln!("peak {peak:.6e} N at step {} of {}", steps[at_peak], case.problem.steps);
    let mut worst = [0.0f64; 4];
    let mut failed = Vec::new();
    for how in ["mirror", "shift", "ulp1", "ulp2", "ulp3"] {
        let run = conformance::run_hcpdem(&idt_perturbed(&case.problem, how)).expect("run");
        let top = &run.series["top_load_n"];
        let bottom = &run.series["bottom_load_n"];
        let dev = |s: &[f64], e: &[f64], r: std::ops::Range<usize>| {
            r.map(|k| (s[k] - e[k]).abs() / peak).fold(0.0f64, f64::max)
        };
        let n = top.len();
        let pre = dev(top, base, 0..at_peak + 1);
        let post = dev(top, base, at_peak + 1..n);
        let bot = dev(bottom, &case.expected.series["bottom_load_n"], 0..n);
        let got_peak = top.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let dpeak = (got_peak - peak).abs() / peak;
        let first = (0..n).find(|&k| (top[k] - base[k]).abs() > 1e-6 * peak).map_or(u64::MAX, |k| steps[k]);
        eprintln!(
            "{how:<7} top load to the peak {pre:.2e}, after {post:.2e}; bottom {bot:.2e}; peak {dpeak:.2e} \
             ({got_peak:.6e} N); first sample off by > 1e-6 of the peak at step {first}"
        );
        for (w, v) in worst.iter_mut().zip([pre, post, bot, dpeak]) {
            *w = w.max(v);
        }
        let rows = conformance::grade_run(&case, &run);
        failed.extend(rows.into_iter().filter(|r| r.verdict != Verdict::Pass).map(|r| format!("{how}: {r:?}")));
    }
    eprintln!(
        "worst: top load to the peak {:.2e}, after {:.2e}; bottom {:.2e}; peak {:.2e} (bands: curve {:.0e}, peak {:.0e})",
        worst[0],
        worst[1],
        worst[2],
        worst[3],
        cases::IDT_CURVE_REL,
        cases::IDT_PEAK_REL
    );
    assert!(failed.is_empty(), "a rounding-level change fails the case:\n{}", failed.join("\n"));
}

/// The IDT case kills the strip variants of the dynamic zoo (`conformance::StripMutant`), which
/// pass every other case (no other case has a segment wall: on those they are hcpdem's DEM).
/// The full kill: `cargo test --release --test lib dynamic_cases::idt_kills -- --ignored --nocapture`.
#[test]
#[ignore]
fn idt_kills_the_strip_variants() {
    let case = cases::dynamic_case(cases::IDT_CASE).expect("case");
    for d in conformance::StripDefect::ALL {
        let report = conformance::run_dynamic_case(&conformance::StripMutant(d), &case);
        eprintln!("{:<16} killed {:<5} worst |error|/tolerance {:.2e}", d.name(), !report.pass(), report.worst_ratio());
        assert!(!report.pass(), "{report}");
    }
}

/// The first `steps` steps of `case`: its series up to there, no read-off (a peak needs the whole
/// curve).
fn idt_prefix(case: &DynamicCase, steps: u64) -> DynamicCase {
    let mut c = case.clone();
    c.problem.steps = steps;
    for r in &mut c.problem.records {
        let keep = r.steps.iter().take_while(|&&n| n < steps).count();
        r.steps.truncate(keep);
        c.expected.series.get_mut(&r.name).unwrap().truncate(keep);
    }
    c.read_offs.clear();
    c.expected.read_offs.clear();
    c.required.retain(|q| q.ends_with("@*"));
    c
}

/// Within the CI budget, the kill on the first [`IDT_KILL_STEPS`] steps of the IDT case (0.6 CPU-s
/// a variant): the tension-carrying and the infinite strips leave the case's band there already.
/// Strip friction does not — it raises the load by 4.4 % of the peak at step 11,000 and 5.7 % at
/// step 60,000, against the band of 6 % up to the peak — and is killed by the whole case only (4.9×
/// its tolerance): `idt_kills_the_strip_variants`, ignored.
const IDT_KILL_STEPS: u64 = 20_000;

#[test]
fn idt_prefix_kills_the_strip_variants() {
    let case = idt_prefix(&cases::dynamic_case(cases::IDT_CASE).expect("case"), IDT_KILL_STEPS);
    for d in [conformance::StripDefect::TensionStrips, conformance::StripDefect::InfiniteStrips] {
        let report = conformance::run_dynamic_case(&conformance::StripMutant(d), &case);
        eprintln!("{:<16} killed {:<5} worst |error|/tolerance {:.2e}", d.name(), !report.pass(), report.worst_ratio());
        assert!(!report.pass(), "{report}");
    }
}
