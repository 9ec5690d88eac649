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
