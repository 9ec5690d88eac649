//! The golden-curve review machinery (`hcpdem::golden`, `tests/accept.rs`) on synthetic IDT-like
//! curves whose differences are planted, so every expectation is known in advance.

use std::path::PathBuf;

use hcpdem::golden::{self, Curve, DiffOptions, GoldenCurve, Grid, Interp, Table, Tolerance};

use crate::accept::{CurveCheck, Outcome, beside, compare_curve_at, compare_digest_at, compare_text_at};

/// Strip travel of the synthetic test, m: a rise to the peak at 3.0 mm, then a fall to 40% at
/// 3.5 mm, like the CI-size IDT of Mix 1 (peak ≈ 13 kN near 3.4 mm).
const PEAK_X_M: f64 = 3.0e-3;
const END_X_M: f64 = 3.5e-3;
const PEAK_N: f64 = 13_000.0;
/// Saw-tooth period of the bond breaks, m, and the relative drop at each.
const BREAK_PERIOD_M: f64 = 2.5e-4;
const DROP: f64 = 0.02;

/// An IDT-like zig-zag load: linear rise with a sharp 2% drop every 0.25 mm (a break) and a
/// linear recovery, then a linear post-peak fall.
fn idt_like(x: f64) -> f64 {
    if x <= PEAK_X_M {
        let phase = (x / BREAK_PERIOD_M).fract();
        PEAK_N * x / PEAK_X_M * (1.0 - DROP * (1.0 - phase))
    } else {
        let top = idt_like(PEAK_X_M);
        top * (1.0 - 0.6 * (x - PEAK_X_M) / (END_X_M - PEAK_X_M))
    }
}

/// A smooth load rising to the peak: `F = P(1 − (1 − x/x_p)²)`.
fn smooth(x: f64) -> f64 {
    PEAK_N * (1.0 - (1.0 - x / PEAK_X_M).powi(2))
}

/// Samples every `dx` metres of travel from `dx` to the end (like `curve.csv`, 1 µm).
fn sampled(dx: f64, f: impl Fn(f64) -> f64) -> Curve {
    let n = (END_X_M / dx).floor() as usize;
    let x: Vec<f64> = (1..=n).map(|k| k as f64 * dx).collect();
    let y = x.iter().map(|&v| f(v)).collect();
    Curve::new("strip_displacement_m", "top_force_n", x, y).unwrap()
}

fn csv(c: &Curve) -> String {
    let mut s = format!("{},{}\n", c.x_name, c.y_name);
    for (x, y) in c.x.iter().zip(&c.y) {
        s.push_str(&format!("{x:.8e},{y:.8e}\n"));
    }
    s
}

fn table(c: &Curve, name: &str) -> Table {
    Table::parse(&csv(c), name).unwrap()
}

fn opts(abs: f64, rel: f64) -> DiffOptions {
    DiffOptions { tolerance: Tolerance { abs, rel }, ..DiffOptions::default() }
}

/// A fresh scratch directory under the target's temp dir.
fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("hcpdem-golden-review-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// The planted perturbation: ×1.01 for x > x0. The report must name x0 as where the curves part
/// (the first 1 µm sample after it), the peak's change (+1% at the same x) and nothing before x0.
#[test]
fn planted_shift_is_found_where_it_starts() {
    let x0 = 1.5e-3;
    let old = sampled(1e-6, idt_like);
    let new = sampled(1e-6, |x| if x > x0 { 1.01 * idt_like(x) } else { idt_like(x) });
    let d = golden::diff_curves(&old, &new, Interp::Linear, &DiffOptions::default());
    let p = d.first_parting.expect("they part");
    assert!(p.at.x > x0 && p.at.x <= x0 + 1e-6 * (1.0 + 1e-9), "part at {}", p.at.x);
    assert!(p.last_agreeing_x.unwrap() <= x0);
    // every sample after x0 moved by 1% (all well above the 1e-9 tolerance), none before
    let after = old.x.iter().filter(|&&x| x > x0).count();
    assert_eq!(d.differing, after);
    assert_eq!(d.peak_old.x, d.peak_new.x);
    assert!((d.peak_new.y / d.peak_old.y - 1.01).abs() < 1e-12, "{} {}", d.peak_new.y, d.peak_old.y);
    let diff = golden::diff_tables(
        &table(&old, "old"),
        &table(&new, "new"),
        "strip_displacement_m",
        &["top_force_n".into()],
        &DiffOptions::default(),
    )
    .unwrap();
    assert!(!diff.same);
    let text = diff.text();
    eprintln!("{text}");
    assert!(text.contains("part at  x = 0.001501 (last agreeing x = 0.0015)"), "{text}");
    assert!(text.contains("(+1.000%)"), "the peak's +1% is shown: {text}");
    // the bins before x0 are clean, those after all moved
    assert!(text.contains(&format!("0/{}", d.bins[0].points)), "{text}");
}

#[test]
fn identical_curves_pass() {
    let c = sampled(1e-6, idt_like);
    let d = golden::diff_tables(
        &table(&c, "a"),
        &table(&c, "b"),
        "strip_displacement_m",
        &["top_force_n".into()],
        &DiffOptions::default(),
    )
    .unwrap();
    assert!(d.same);
    assert_eq!(d.curves[0].differing, 0);
    assert!(d.curves[0].largest.is_none());
    assert!(d.text().contains("SAME within tolerance"));
}

/// Another code's curve on another grid: a smooth load `F = P(1 − (1 − x/x_p)²)` sampled every
/// 0.7 µm is read at our 1 µm grid by linear interpolation, whose error is at most
/// `h²/8·|F''| = h²·P/(4x_p²)` (h = 0.7 µm). With that bound as the tolerance the curves agree,
/// the largest difference is of the bound's size (it is the interpolation that is measured), and a
/// 1e-4 shift (10× the bound) is caught.
#[test]
fn different_grids_are_resampled() {
    let (h_old, h_new) = (1e-6, 0.7e-6);
    let bound = h_new * h_new * PEAK_N / (4.0 * PEAK_X_M * PEAK_X_M);
    let old = sampled(h_old, smooth);
    // the other code's samples from 0 to the end, on its own grid
    let other = |f: &dyn Fn(f64) -> f64| {
        let x: Vec<f64> = (0..=(END_X_M / h_new).ceil() as usize).map(|k| k as f64 * h_new).collect();
        let y = x.iter().map(|&v| f(v)).collect();
        Curve::new("strip_displacement_m", "top_force_n", x, y).unwrap()
    };
    let new = other(&smooth);
    for grid in [Grid::Old, Grid::Union] {
        let o = DiffOptions { grid, ..opts(1.01 * bound, 0.0) };
        let d = golden::diff_curves(&old, &new, Interp::Linear, &o);
        // on the union grid the old curve is interpolated too (its own error, with h = 1 µm, is
        // about twice the bound): only the old grid measures the new curve's interpolation alone
        if grid == Grid::Old {
            assert!(
                d.same(),
                "{} points differ: {:?}",
                d.differing,
                d.points.iter().filter(|p| p.differs()).collect::<Vec<_>>()
            );
            let largest = d.largest.unwrap().abs_delta;
            assert!(largest > 0.5 * bound && largest <= 1.01 * bound, "largest {largest}, bound {bound}");
        } else {
            assert!(d.compared > old.x.len());
        }
    }
    let shifted = other(&|x| smooth(x) * (1.0 + 1e-4));
    let d = golden::diff_curves(&old, &shifted, Interp::Linear, &opts(1.01 * bound, 0.0));
    assert!(!d.same());
}

/// A uniform 1e-3 relative change and a 5 N offset against relative and absolute tolerances on
/// either side of them.
#[test]
fn tolerances_work() {
    let old = sampled(1e-6, idt_like);
    let scaled = sampled(1e-6, |x| 1.001 * idt_like(x));
    let shifted = sampled(1e-6, |x| idt_like(x) + 5.0);
    let same = |new: &Curve, o: DiffOptions| golden::diff_curves(&old, new, Interp::Linear, &o).same();
    assert!(same(&scaled, opts(0.0, 1.0001e-3)));
    assert!(!same(&scaled, opts(0.0, 0.9999e-3)));
    assert!(same(&shifted, opts(5.0 + 1e-9, 0.0)));
    assert!(!same(&shifted, opts(4.999, 0.0)));
    // abs and rel add up: 4 N + 1e-3 of ≥ 1000 N covers the 5 N offset only where |old| ≥ 1000 N
    let d = golden::diff_curves(&old, &shifted, Interp::Linear, &opts(4.0, 1e-3));
    let low = old.y.iter().filter(|&&y| 4.0 + 1e-3 * y.abs() < 5.0).count();
    assert_eq!(d.differing, low);
    // summary numbers use their own relative tolerance
    let o = vec![("peak_force_n".to_string(), golden::Value::Number(100.0))];
    let n = vec![("peak_force_n".to_string(), golden::Value::Number(101.0))];
    let within = DiffOptions { summary_rel: 0.011, ..DiffOptions::default() };
    assert!(!golden::diff_summaries(&o, &n, &within)[0].fails());
    assert!(golden::diff_summaries(&o, &n, &DiffOptions::default())[0].fails());
}

#[test]
fn overlay_svg_is_produced() {
    let old = sampled(1e-6, idt_like);
    let new = sampled(1e-6, |x| if x > 1.5e-3 { 1.01 * idt_like(x) } else { idt_like(x) });
    let d = golden::diff_curves(&old, &new, Interp::Linear, &DiffOptions::default());
    let svg = golden::overlay_svg(&d, "golden", "recomputed").unwrap();
    assert!(svg.starts_with("<svg"), "{}", &svg[..80]);
    for label in ["old: golden", "new: recomputed", "they part at x = 0.001501", "allowed band", "Δ = new − old"] {
        assert!(svg.contains(label), "missing {label}");
    }
}

/// The golden file itself: resampled at 10 µm, 9 digits, and the harness's whole flow — a
/// mismatch writes `NAME.new` and `NAME.diff.svg` and fails with the diff; a match removes them;
/// accepting rewrites the golden.
#[test]
fn harness_writes_new_and_svg_and_accepts() {
    let dir = scratch("curve");
    let path = dir.join("idt_like.csv");
    let make = |f: &dyn Fn(f64) -> f64| {
        let raw = table(&sampled(1e-6, f), "raw");
        let mut g = GoldenCurve::resample(&raw, "strip_displacement_m", 1e-5, "synthetic IDT").unwrap();
        let peak = g.values[0].iter().copied().fold(f64::NEG_INFINITY, f64::max);
        g.summary.push(("peak_force_n".into(), golden::Value::Number(peak)));
        g.summary.push(("final_state_digest".into(), golden::Value::Text("0123456789abcdef".into())));
        g.to_text()
    };
    let golden_text = make(&idt_like);
    let perturbed = make(&|x| if x > 1.5e-3 { 1.01 * idt_like(x) } else { idt_like(x) });
    // 350 points: x = 10 µm … 3.5 mm
    assert_eq!(Table::parse(&golden_text, "g").unwrap().len(), 350);
    std::fs::write(&path, &golden_text).unwrap();
    let check = CurveCheck { columns: vec![], options: opts(0.0, 1e-6) };

    let Outcome::Differs(message) = compare_curve_at(&path, &perturbed, &check, false) else { panic!("must differ") };
    eprintln!("{message}");
    assert!(message.contains("part at  x = 0.00151"), "{message}");
    assert!(message.contains("peak_force_n"), "{message}");
    assert!(beside(&path, ".new").exists() && beside(&path, ".diff.svg").exists());
    assert_eq!(std::fs::read_to_string(beside(&path, ".new")).unwrap(), perturbed);

    assert_eq!(compare_curve_at(&path, &golden_text, &check, false), Outcome::Same);
    assert!(!beside(&path, ".new").exists() && !beside(&path, ".diff.svg").exists());

    assert_eq!(compare_curve_at(&path, &perturbed, &check, true), Outcome::Accepted);
    assert_eq!(std::fs::read_to_string(&path).unwrap(), perturbed);
    let _ = std::fs::remove_dir_all(dir);
}

/// Text goldens and digests go through the same flow.
#[test]
fn harness_text_and_digest() {
    let dir = scratch("text");
    let path = dir.join("table.csv");
    std::fs::write(&path, "# case,value\na,1.000000000e0\n").unwrap();
    let Outcome::Differs(m) = compare_text_at(&path, "# case,value\na,1.000000100e0\n", false) else { panic!() };
    assert!(m.contains("field 2: Δ +1e-7"), "{m}");
    assert!(beside(&path, ".new").exists());
    assert_eq!(compare_text_at(&path, "# case,value\na,1.000000000e0\n", false), Outcome::Same);
    assert!(!beside(&path, ".new").exists());

    let digest = dir.join("state.digest");
    std::fs::write(&digest, "00000000000000ff\n").unwrap();
    assert_eq!(compare_digest_at(&digest, 0xff, false), Outcome::Same);
    let Outcome::Differs(m) = compare_digest_at(&digest, 0xfe, false) else { panic!() };
    assert!(m.contains("golden 00000000000000ff, now 00000000000000fe"), "{m}");
    assert_eq!(compare_digest_at(&digest, 0xfe, true), Outcome::Accepted);
    assert_eq!(std::fs::read_to_string(&digest).unwrap(), "00000000000000fe\n");
    let _ = std::fs::remove_dir_all(dir);
}

/// The CI-size IDT (`spec/scenes/idt/idt_ci_mix1_seed7.toml`: Mix 1, seed 7, R = 1.5 mm, 912
/// balls) at local damping 0.69 against 0.7: the
/// resampled golden files (10 µm of strip travel) differ, and the diff says where and by how much.
/// Ignored: two IDT runs (about 10 s each in release on the shared 2-core machine); the golden IDT
/// test itself, at the size CI recomputes, belongs to the IDT experiment.
#[test]
#[ignore = "two CI-size IDT runs, ~25 s"]
fn perturbed_idt_shows_a_readable_diff() {
    use hcpdem::lab::{self, IdtTest};
    use hcpdem::scene::AnyScene;
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/spec/scenes/idt/idt_ci_mix1_seed7.toml");
    let AnyScene::Idt(ci) = AnyScene::from_file(std::path::Path::new(path)).unwrap() else { panic!("an IDT scene") };
    let golden_of = |damping: f64| {
        let mut scene = ci.clone();
        scene.dem.local_damping = damping;
        let test = IdtTest::from_scene(&scene).unwrap();
        let run = lab::run_idt(&test, test.setup(|_| {}).unwrap(), &mut lab::Quiet).unwrap();
        golden::idt_golden(&run.curve, &run.summary, None, 1e-5).unwrap().to_text()
    };
    let dir = scratch("idt");
    let path = dir.join("ci_mix1_seed7.csv");
    std::fs::write(&path, golden_of(0.7)).unwrap();
    let check = CurveCheck {
        columns: vec![("top_force_n".into(), Tolerance { abs: 50.0, rel: 0.01 })],
        options: DiffOptions { summary_rel: 0.01, ..DiffOptions::default() },
    };
    let Outcome::Differs(message) = compare_curve_at(&path, &golden_of(0.69), &check, false) else {
        panic!("damping 0.69 against 0.7 must show")
    };
    eprintln!("{message}");
    assert!(message.contains("part at") && message.contains("local_damping"), "{message}");
    assert!(beside(&path, ".diff.svg").exists());
    let _ = std::fs::remove_dir_all(dir);
}

/// `hcpdem golden diff` on another code's curve (its own column names, a 0.7 µm grid, the smooth
/// load of `different_grids_are_resampled`, whose interpolation error is ~1e-8 of the load): exit
/// 1 with the parting named and the overlay written when a 1% shift is planted after 1.5 mm, 0 for
/// the same curve, 2 with the column named for a column that is not there. (On the saw-tooth
/// curve the other grid would also show each 2% drop, spread over one of its steps.)
#[test]
fn cli_golden_diff_exit_status() {
    let dir = scratch("cli");
    let write = |name: &str, dx: f64, f: &dyn Fn(f64) -> f64| {
        let c = sampled(dx, f);
        let mut s = String::from("u_m,P_n\n");
        for (x, y) in c.x.iter().zip(&c.y) {
            s.push_str(&format!("{x:.8e},{y:.8e}\n"));
        }
        let path = dir.join(name);
        std::fs::write(&path, s).unwrap();
        path
    };
    let ours = write("ours.csv", 1e-6, &smooth);
    let theirs = write("theirs.csv", 0.7e-6, &|x| if x > 1.5e-3 { 1.01 * smooth(x) } else { smooth(x) });
    let svg = dir.join("overlay.svg");
    let run = |args: &[&std::ffi::OsStr]| {
        std::process::Command::new(env!("CARGO_BIN_EXE_hcpdem")).args(args).output().unwrap()
    };
    let tol = ["--x", "u_m", "--y", "P_n", "--rel-tol", "2e-3"].map(std::ffi::OsStr::new);
    let mut args = vec![
        "golden".as_ref(),
        "diff".as_ref(),
        ours.as_os_str(),
        theirs.as_os_str(),
        "--svg".as_ref(),
        svg.as_os_str(),
    ];
    args.extend(tol);
    let out = run(&args);
    let text = String::from_utf8_lossy(&out.stdout);
    assert_eq!(out.status.code(), Some(1), "{text}");
    // their curve is interpolated between their samples either side of 1.5 mm, so it is partly
    // shifted already at our point x = 1.5 mm: that is where they part, after their last sample
    // before the shift (x = 2142 · 0.7 µm = 1.4994 mm)
    assert!(text.contains("part at  x = 0.0015 (last agreeing x = 0.0014994)"), "{text}");
    assert!(std::fs::read_to_string(&svg).unwrap().starts_with("<svg"));
    let mut same = vec!["golden".as_ref(), "diff".as_ref(), ours.as_os_str(), ours.as_os_str(), "--json".as_ref()];
    same.extend(tol);
    let out = run(&same);
    assert_eq!(out.status.code(), Some(0));
    let json: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(json["same"], serde_json::Value::Bool(true));
    let bad =
        ["golden", "diff", ours.to_str().unwrap(), theirs.to_str().unwrap(), "--y", "force"].map(std::ffi::OsStr::new);
    let out = run(&bad);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("y column `force`: neither OLD nor NEW has it; OLD (") && err.contains(") has u_m, P_n; NEW ("),
        "{err}"
    );
    let _ = std::fs::remove_dir_all(dir);
}

/// Columns are matched by name, never by position, and a column either side lacks, or the x
/// column as a y, is an error naming both column sets.
#[test]
fn columns_are_matched_by_name() {
    let old = Table::parse("x,y,n\n0,1.5,0\n1,2.5,1\n2,3.5,1\n", "OLD").unwrap();
    let reordered = Table::parse("n,x,y\n0,0,1.5\n1,1,2.5\n1,2,3.5\n", "NEW").unwrap();
    let swapped = Table::parse("x,n,y\n0,1.5,0\n1,2.5,1\n2,3.5,1\n", "NEW").unwrap();
    let ys = ["y".to_string(), "n".to_string()];
    assert!(golden::diff_tables(&old, &reordered, "x", &ys, &DiffOptions::default()).unwrap().same);
    let d = golden::diff_tables(&old, &swapped, "x", &ys, &DiffOptions::default()).unwrap();
    assert!(!d.same && !d.curves[0].same() && !d.curves[1].same(), "{}", d.text());
    let no_y = Table::parse("x,z\n0,1\n", "NEW").unwrap();
    let e = golden::diff_tables(&old, &no_y, "x", &ys, &DiffOptions::default()).unwrap_err().to_string();
    assert!(e.contains("y column `y`: NEW has no such column; OLD (OLD) has x, y, n; NEW (NEW) has x, z"), "{e}");
    let e = golden::diff_tables(&old, &old, "x", &["x".to_string()], &DiffOptions::default()).unwrap_err().to_string();
    assert!(e.contains("y column `x` is the x column"), "{e}");
    let e = golden::diff_tables(&old, &old, "x", &["y".into(), "y".into()], &DiffOptions::default()).unwrap_err();
    assert!(e.to_string().contains("given twice"), "{e}");
    // --all: a column only one side has is a difference, named
    let extra = Table::parse("x,y,n,m\n0,1.5,0,9\n1,2.5,1,9\n2,3.5,1,9\n", "NEW").unwrap();
    let d = golden::diff_all_columns(&old, &extra, "x", &DiffOptions::default()).unwrap();
    assert!(!d.same && d.columns_only_in_new == ["m"] && d.curves.iter().all(|c| c.same()), "{}", d.text());
    assert!(d.text().contains("columns only in NEW: m"), "{}", d.text());
}

/// A summary that is there but empty (`{}` in a summary.json) is not skipped: each entry of the
/// other side is missing from it. A table without any summary against one with: the same, with
/// the reason named; `summaries: false` compares the curves alone and says so.
#[test]
fn an_empty_or_absent_summary_is_a_difference() {
    let old = Table::parse("# peak = 1.5\n# mode = \"shear\"\nx,y\n0,1\n1,2\n", "OLD").unwrap();
    let mut empty = Table::parse("x,y\n0,1\n1,2\n", "NEW").unwrap();
    let bare = empty.clone();
    empty.set_summary(vec![]);
    for new in [&empty, &bare] {
        let d = golden::diff_tables(&old, new, "x", &["y".into()], &DiffOptions::default()).unwrap();
        assert!(
            !d.same && d.summary.len() == 2 && d.summary.iter().all(|r| r.fails() && r.new.is_none()),
            "{}",
            d.text()
        );
    }
    let d = golden::diff_tables(&old, &bare, "x", &["y".into()], &DiffOptions::default()).unwrap();
    assert!(d.text().contains("NEW (NEW) has no summary"), "{}", d.text());
    let curves_only = DiffOptions { summaries: false, ..DiffOptions::default() };
    let d = golden::diff_tables(&old, &bare, "x", &["y".into()], &curves_only).unwrap();
    assert!(d.same && !d.summary_compared && d.text().contains("summary not compared (--no-summary)"), "{}", d.text());
}

// ------------------------------------------------------------------ properties of the verdict
//
// 96 cases each in `cargo test` (3000 each pass: `PROPTEST_CASES=3000 cargo test --release
// golden_review::properties`). Both directions of `golden diff`'s verdict on random curves: the same data at any stored
// precision is SAME; one changed sample (of either curve, anywhere: the first and last point, a
// vertical drop, between the other curve's samples, before and after its range) beyond its
// allowed difference is DIFFERENT, within the tolerance it is SAME; and the same for a summary
// entry. Curves: 2–500 samples, x never decreasing with repeats (vertical drops), y over 24
// decades of both signs with exact zeros and repeated values, and a count column (integers,
// mostly rising, sometimes falling).

mod properties {
    use hcpdem::golden::{self, Check, DiffOptions, Grid, Table, TableDiff, Tolerance};
    use proptest::prelude::*;
    use rand::{RngExt, SeedableRng};
    use rand_pcg::Pcg64;

    /// A curve as columns: x, y and a count n.
    #[derive(Debug, Clone)]
    pub(super) struct Columns {
        pub x: Vec<f64>,
        pub y: Vec<f64>,
        pub n: Vec<i64>,
        /// x holds integers (written as integers: exact).
        pub integer_x: bool,
    }

    /// A random curve of `len` samples (see the section comment).
    pub(super) fn random_curve(seed: u64, len: usize, integer_x: bool) -> Columns {
        let mut rng = Pcg64::seed_from_u64(seed);
        let spacing = 10f64.powi(rng.random_range(-6..=3));
        let mut x =
            if integer_x { rng.random_range(-1000..1000) as f64 } else { rng.random_range(-1e3..1e3) * spacing };
        let (mut c, mut count) = (Columns { x: vec![], y: vec![], n: vec![], integer_x }, 0i64);
        for _ in 0..len {
            c.x.push(x);
            let y = match rng.random_range(0..10) {
                0 => 0.0,
                1 => c.y.last().copied().unwrap_or(1.0),
                _ => {
                    let sign = if rng.random_bool(0.3) { -1.0 } else { 1.0 };
                    sign * rng.random_range(1.0..10.0) * 10f64.powi(rng.random_range(-12..=12))
                }
            };
            c.y.push(y);
            count += if rng.random_bool(0.1) { -rng.random_range(0..3) } else { rng.random_range(0..4) };
            c.n.push(count);
            if !rng.random_bool(0.1) {
                x += if integer_x { rng.random_range(1..20) as f64 } else { spacing * rng.random_range(0.01..2.0) };
            }
        }
        c
    }

    /// The curve as CSV, x and y at `digits` significant digits (`{:.(d−1)e}`; integer x as
    /// integers), the count as integers.
    pub(super) fn text_of(c: &Columns, digits: usize) -> String {
        let mut s = String::from("x,y,n\n");
        for k in 0..c.x.len() {
            let x = if c.integer_x { format!("{}", c.x[k] as i64) } else { format!("{:.*e}", digits - 1, c.x[k]) };
            s.push_str(&format!("{x},{:.*e},{}\n", digits - 1, c.y[k], c.n[k]));
        }
        s
    }

    pub(super) fn diff(old: &str, new: &str, opts: &DiffOptions) -> TableDiff {
        let (o, n) = (Table::parse(old, "OLD").unwrap(), Table::parse(new, "NEW").unwrap());
        golden::diff_tables(&o, &n, "x", &["y".to_string(), "n".to_string()], opts).unwrap()
    }

    /// What a change of a sample at `x` in curve `c` (0: y, 1: n) of `d` must beat: 1% more
    /// than the tolerance at the largest magnitude there (and at the changed value), plus twice the largest precision, screen
    /// and reference range of the points there (the allowance is measured from the reference
    /// value on the sample's side, and of the two comparisons of a sample both curves have, the
    /// point kept is the one with the wider allowance), plus a few ulps.
    pub(super) fn threshold(d: &TableDiff, c: usize, x: f64, tol: Tolerance) -> f64 {
        let at: Vec<_> = d.curves[c].points.iter().filter(|p| p.x == x).collect();
        assert!(!at.is_empty(), "no point at x = {x}");
        let extra =
            at.iter().map(|p| p.precision + p.screen + p.reference.map_or(0.0, |(lo, hi)| hi - lo)).fold(0.0, f64::max);
        let magnitude = at
            .iter()
            .flat_map(|p| [p.old, p.new, p.reference.map(|r| r.0), p.reference.map(|r| r.1)])
            .flatten()
            .map(f64::abs)
            .fold(0.0, f64::max);
        // a change of OLD's sample away from zero grows the relative tolerance with it:
        // δ > rel·(|y| + δ) needs δ > rel·|y| / (1 − rel)
        1.01 * tol.allowed(magnitude) / (1.0 - tol.rel) + 2.0 * extra + 1e-14 * magnitude + 1e-300
    }

    fn tolerance(abs_exp: i32, rel_exp: i32, on: (bool, bool)) -> Tolerance {
        Tolerance {
            abs: if on.0 { 10f64.powi(abs_exp) } else { 0.0 },
            rel: if on.1 { 10f64.powi(rel_exp) } else { 0.0 },
        }
    }

    /// Samples a change can be put at: the first, the last, one in the middle, and a random one;
    /// with x rounded, not a middle sample of a vertical drop of three or more (which of them
    /// lies where within the rounding of x is not known: such a change is within precision).
    fn positions(c: &Columns, pick: usize) -> Vec<usize> {
        let len = c.x.len();
        let interior = |k: usize| k > 0 && k + 1 < len && c.x[k - 1] == c.x[k] && c.x[k] == c.x[k + 1];
        // with exact x, also the middle sample of a vertical drop of three or more, if any
        let middle = (0..len).find(|&k| interior(k)).filter(|_| c.integer_x);
        [0, len - 1, len / 2, pick % len].into_iter().chain(middle).filter(|&k| c.integer_x || !interior(k)).collect()
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(96))]

        /// The same curve re-rounded to any stored precision from 1 to 17 significant digits
        /// (x, y and the count) is SAME at the default tolerance 0, each way round, on either
        /// grid rule.
        #[test]
        fn a_rerounded_curve_is_the_same(seed in any::<u64>(), len in 2usize..500, digits in 1usize..=17, union in any::<bool>(), per in 2usize..5) {
            let c = random_curve(seed, len, false);
            let opts = DiffOptions { grid: if union { Grid::Union } else { Grid::Old }, ..DiffOptions::default() };
            let (full, rounded) = (text_of(&c, 17), text_of(&c, digits));
            for (a, b) in [(&full, &rounded), (&rounded, &full)] {
                let d = diff(a, b, &opts);
                prop_assert!(d.same, "seed {seed} len {len} digits {digits}:\n{}", d.text());
            }
            // on another grid: the rounded curve against its exact interpolation between its
            // samples (no screen: compared exactly), as a golden file against a finer run
            let fine = text_of(&refined(&c, per, false), 17);
            let strict = DiffOptions { screen_factor: 0.0, ..opts };
            let d = diff(&rounded, &fine, &strict);
            prop_assert!(d.same, "seed {seed} len {len} digits {digits} per {per}, against the finer curve:\n{}", d.text());
        }

        /// One sample of either curve changed beyond its allowed difference (tolerance +
        /// precision) is DIFFERENT, found at that x; changed by 99% of the tolerance it is SAME.
        /// Same x grid for both curves; integer x (exact) or x at 17 digits.
        #[test]
        fn one_changed_sample_is_found(
            seed in any::<u64>(), len in 2usize..500, pick in any::<usize>(), integer_x in any::<bool>(),
            change_old in any::<bool>(), column in 0usize..2, sign in any::<bool>(),
            abs_exp in -15i32..3, rel_exp in -12i32..-1, tol_on in any::<(bool, bool)>(),
        ) {
            let c = random_curve(seed, len, integer_x);
            let opts = DiffOptions { tolerance: tolerance(abs_exp, rel_exp, tol_on), ..DiffOptions::default() };
            let base = text_of(&c, 17);
            let d0 = diff(&base, &base, &opts);
            prop_assert!(d0.same);
            for k in positions(&c, pick) {
                let t = threshold(&d0, column, c.x[k], opts.tolerance);
                let mut changed = c.clone();
                let s = if sign { 1.0 } else { -1.0 };
                if column == 0 {
                    changed.y[k] += s * t;
                } else {
                    changed.n[k] += (s * (t.floor() + 1.0)) as i64;
                }
                let text = text_of(&changed, 17);
                let d = if change_old { diff(&text, &base, &opts) } else { diff(&base, &text, &opts) };
                prop_assert!(!d.same, "seed {seed}: sample {k} of {len} changed, column {column}:\n{}", d.text());
                let part = d.curves[column].first_parting.expect("a parting");
                prop_assert_eq!(part.at.x, c.x[k]);
                // within the tolerance (99% of it, away from zero so that |old| does not shrink)
                let t = opts.tolerance.allowed(c.y[k]);
                if column == 0 && t > 1e-12 * c.y[k].abs() {
                    let mut within = c.clone();
                    within.y[k] += 0.99 * t * if c.y[k] < 0.0 { -1.0 } else { 1.0 };
                    let d = diff(&base, &text_of(&within, 17), &opts);
                    prop_assert!(d.same, "seed {seed}: sample {k} moved within tolerance:\n{}", d.text());
                }
            }
        }

        /// Curves on different grids: OLD a random curve, NEW the same curve (OLD's samples, its
        /// linear interpolation between them and its extrapolation up to its reach past either
        /// end: SAME). One sample of NEW changed — before OLD's range, between its samples, at
        /// one of them, after its range — beyond that point's allowed difference (tolerance +
        /// precision, + the screen where OLD holds no value) is DIFFERENT; within the tolerance
        /// SAME. With the screen off (factor 0) the allowed difference is the tolerance and the
        /// precision everywhere.
        #[test]
        fn a_changed_sample_between_or_beyond_the_other_grid_is_found(
            seed in any::<u64>(), len in 2usize..200, per in 1usize..5, pick in any::<usize>(),
            screen in any::<bool>(), sign in any::<bool>(), abs_exp in -15i32..3, rel_exp in -12i32..-1,
            tol_on in any::<(bool, bool)>(),
        ) {
            let old = random_curve(seed, len, false);
            let new = refined(&old, per, true);
            let opts = DiffOptions {
                tolerance: tolerance(abs_exp, rel_exp, tol_on),
                screen_factor: if screen { golden::SCREEN_FACTOR } else { 0.0 },
                ..DiffOptions::default()
            };
            let (old_text, new_text) = (text_of(&old, 17), text_of(&new, 17));
            let d0 = diff(&old_text, &new_text, &opts);
            prop_assert!(d0.same, "seed {seed}: the refined curve\n{}", d0.text());
            let m = new.x.len();
            let between = (0..m).find(|&j| d0.curves[0].points.iter().any(|p| p.x == new.x[j] && p.check == Check::Screened && p.x > old.x[0] && p.x < old.x[old.x.len() - 1]));
            let picks = [Some(0), Some(m - 1), between, Some(pick % m)];
            for j in picks.into_iter().flatten().filter(|&j| {
                let interior = j > 0 && j + 1 < m && new.x[j - 1] == new.x[j] && new.x[j] == new.x[j + 1];
                !interior
            }) {
                let t = threshold(&d0, 0, new.x[j], opts.tolerance);
                let mut changed = new.clone();
                changed.y[j] += if sign { 1.0 } else { -1.0 } * t;
                let d = diff(&old_text, &text_of(&changed, 17), &opts);
                prop_assert!(!d.same, "seed {seed}: NEW sample {j} of {m} at x = {} changed:\n{}", new.x[j], d.text());
                prop_assert_eq!(d.curves[0].first_parting.expect("a parting").at.x, new.x[j]);
            }
        }

        /// Summary entries at 17 digits against the same re-rounded to any precision: SAME; one
        /// number changed beyond `summary_rel·|old|` + both rounding bounds, an entry dropped,
        /// or a side without any: DIFFERENT.
        #[test]
        fn summary_entries_are_compared_at_their_precision(
            seed in any::<u64>(), entries in 1usize..30, digits in 1usize..=17, pick in any::<usize>(),
            rel_exp in -12i32..-1, rel_on in any::<bool>(), sign in any::<bool>(),
        ) {
            let mut rng = Pcg64::seed_from_u64(seed);
            let values: Vec<f64> = (0..entries)
                .map(|_| match rng.random_range(0..6) {
                    0 => 0.0,
                    1 => rng.random_range(-1000..1000) as f64,
                    _ => rng.random_range(-10.0..10.0) * 10f64.powi(rng.random_range(-30..=30)),
                })
                .collect();
            let summary = |v: &[f64], d: usize, drop: Option<usize>| -> String {
                let mut s = String::from("# label = \"run\"\n");
                for (k, x) in v.iter().enumerate().filter(|(k, _)| Some(*k) != drop) {
                    let text = if x.fract() == 0.0 && x.abs() < 1e15 { format!("{}", *x as i64) } else { format!("{:.*e}", d - 1, x) };
                    s.push_str(&format!("# v{k} = {text}\n"));
                }
                s + "x,y,n\n0,1,0\n1,2,0\n"
            };
            let summary_rel = if rel_on { 10f64.powi(rel_exp) } else { 0.0 };
            let opts = DiffOptions { summary_rel, ..DiffOptions::default() };
            let full = summary(&values, 17, None);
            for (a, b) in [(full.clone(), summary(&values, digits, None)), (summary(&values, digits, None), full.clone())] {
                let d = diff(&a, &b, &opts);
                prop_assert!(d.same, "seed {seed} digits {digits}:\n{}", d.text());
            }
            let k = pick % entries;
            let mut changed = values.clone();
            // beyond the tolerance and both 17-digit bounds (≤ 1e-16 relative each)
            let step = summary_rel * values[k].abs() + 2e-15 * values[k].abs() + 1e-300;
            changed[k] += if sign { 1.0 } else { -1.0 } * (1.01 * step).max(if values[k].fract() == 0.0 { 1.0 } else { 0.0 });
            let d = diff(&full, &summary(&changed, 17, None), &opts);
            prop_assert!(!d.same, "seed {seed}: v{k} changed:\n{}", d.text());
            let key = format!("v{k}");
            prop_assert!(d.summary.iter().any(|r| r.key == key && r.fails()), "{}", d.text());
            let d = diff(&full, &summary(&values, 17, Some(k)), &opts);
            prop_assert!(!d.same, "seed {seed}: v{k} dropped");
            let bare = "x,y,n\n0,1,0\n1,2,0\n";
            let d = diff(&full, bare, &opts);
            prop_assert!(!d.same && d.summary.iter().filter(|r| r.fails()).count() == entries + 1, "{}", d.text());
        }
    }

    /// `old` with `per − 1` samples inserted between each two of its samples (its linear
    /// interpolation, computed as the comparison does) and, with `ends`, `per − 1` before and
    /// after its range within its reach (its extrapolation), x at 17 digits.
    pub(super) fn refined(old: &Columns, per: usize, ends: bool) -> Columns {
        let line = |x0: f64, x1: f64, y0: f64, y1: f64, q: f64| y0 + (y1 - y0) * ((q - x0) / (x1 - x0));
        let (x, y) = (&old.x, &old.y);
        let len = x.len();
        let mut c = Columns { x: vec![], y: vec![], n: vec![], integer_x: false };
        let push = |c: &mut Columns, xv: f64, yv: f64, n: i64| {
            // what the file will hold: the values at 17 digits
            c.x.push(format!("{xv:.16e}").parse().unwrap());
            c.y.push(yv);
            c.n.push(n);
        };
        // the end segments: from the end sample to the nearest sample at another x
        let first_other = x.iter().position(|&v| v > x[0]);
        let last_other = x.iter().rposition(|&v| v < x[len - 1]);
        let g0 = x.partition_point(|&v| v <= x[0]) - 1; // last sample at the first x
        let gn = x.partition_point(|&v| v < x[len - 1]); // first sample at the last x
        if let Some(o) = first_other.filter(|_| ends) {
            let h = x[o] - x[0];
            for k in (1..per).rev() {
                let q = x[0] - h * k as f64 / per as f64;
                let q: f64 = format!("{q:.16e}").parse().unwrap();
                let v = line(x[g0], x[o], y[g0], y[o], q);
                push(&mut c, q, if g0 == 0 { v } else { v - y[g0] + y[0] }, old.n[0]);
            }
        }
        for i in 0..len {
            push(&mut c, x[i], y[i], old.n[i]);
            if i + 1 < len && x[i + 1] > x[i] {
                for k in 1..per {
                    let q = x[i] + (x[i + 1] - x[i]) * k as f64 / per as f64;
                    let q: f64 = format!("{q:.16e}").parse().unwrap();
                    if q > x[i] && q < x[i + 1] {
                        push(&mut c, q, line(x[i], x[i + 1], y[i], y[i + 1], q), old.n[i]);
                    }
                }
            }
        }
        if let Some(o) = last_other.filter(|_| ends) {
            let h = x[len - 1] - x[o];
            for k in 1..per {
                let q = x[len - 1] + h * k as f64 / per as f64;
                let q: f64 = format!("{q:.16e}").parse().unwrap();
                let v = line(x[gn], x[o], y[gn], y[o], q);
                push(&mut c, q, if gn == len - 1 { v } else { v - y[gn] + y[len - 1] }, old.n[len - 1]);
            }
        }
        c
    }
}
