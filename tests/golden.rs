//! Golden reference curves: recomputed and compared with the committed files in `golden/`.
//!
//! The files are text at 9 significant digits, compared exactly. A mismatch fails with the changed
//! lines and fields and writes `NAME.new` beside the golden; accept with
//! `HCPDEM_BLESS=1 cargo test --release` (the one accept flow, `tests/accept.rs`) and commit the
//! rewritten file with a message that says why the numbers moved. The review machinery for curves
//! (resampling, tolerances, readable diff, overlay SVG) is tested in `golden_review`.

use hcpdem::{lab, report};

use crate::accept::check_text;

/// The static oracle's confined modulus against model size, for every series of the paper's
/// Figs. 6 and 8 (and the larger sizes of the finite-size law).
#[test]
fn static_modulus_vs_size() {
    let v = lab::validate(true).expect("validate");
    let text = report::golden_modulus_vs_size_csv(&v);
    check_text("static_modulus_vs_size.csv", &text);
}

/// Every row of the validation table (values only, no timings).
#[test]
fn validation_values() {
    let v = lab::validate(false).expect("validate");
    let text = report::golden_validation_csv(&v);
    check_text("validation.csv", &text);
}

/// A run of an IDT golden scene: the golden file's text and the run's output directory as
/// `hcpdem idt --out` writes it (`curve.csv`, `summary.json`).
struct IdtRerun {
    golden: String,
    curve_csv: String,
    summary_json: String,
}

/// The golden file and output files of a finished IDT run.
fn idt_rerun(run: &hcpdem::lab::IdtRun) -> IdtRerun {
    let digest = run.summary.final_state_digest.clone();
    let golden = hcpdem::golden::idt_golden(&run.curve, &run.summary, Some(&digest), 1e-5).expect("golden").to_text();
    let mut curve_csv = String::from(hcpdem::lab::CurvePoint::CSV_HEADER);
    curve_csv.push('\n');
    for p in &run.curve {
        curve_csv.push_str(&p.csv_row());
        curve_csv.push('\n');
    }
    let summary_json = serde_json::to_string_pretty(&run.summary).expect("summary JSON") + "\n";
    IdtRerun { golden, curve_csv, summary_json }
}

/// The golden IDT curves: Mix `mix`, seed 7, at the CI size (`spec/scenes/idt/idt_ci_mix1_seed7.toml`
/// with the mix changed: R = 1.5 mm, the paper's strips, 50 mm/s, damping 0.7), run to the
/// post-peak stop and resampled every 10 µm of strip travel (9 significant digits) with the
/// summary numbers and the final state's digest.
fn idt_ci_golden(mix: u32) -> IdtRerun {
    use hcpdem::lab::{self, IdtTest};
    use hcpdem::scene::AnyScene;
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/spec/scenes/idt/idt_ci_mix1_seed7.toml");
    let AnyScene::Idt(mut scene) = AnyScene::from_file(std::path::Path::new(path)).expect("the CI scene") else {
        panic!("{path}: an IDT scene")
    };
    scene.specimen.mix = mix;
    scene.name = Some(format!("IDT CI Mix {mix} seed 7 R1.5mm"));
    let test = IdtTest::from_scene(&scene).expect("the test");
    let run = lab::run_idt(&test, test.setup(|_| {}).expect("setup"), &mut lab::Quiet).expect("the run");
    idt_rerun(&run)
}

/// How closely a recomputed IDT golden must match: at the file's precision (the run is
/// deterministic and its arithmetic portable, so any change is a change of the code; a kernel that
/// reorders sums moves the post-peak curve, and that is a diff to review, not noise to hide).
fn idt_check() -> crate::accept::CurveCheck {
    crate::accept::CurveCheck { columns: Vec::new(), options: hcpdem::golden::DiffOptions::default() }
}

/// The documented review flow on a bit-identical re-run: `hcpdem golden diff golden/NAME DIR
/// --all`, DIR the run's output directory (every sample of its 1 µm `curve.csv` and its full-
/// precision `summary.json` against the 9-digit golden file) is SAME, exit status 0, at the
/// default tolerance. (Before the comparison knew each side's precision, the same run was
/// "DIFFERENT: 135 of 360 points" for Mix 1.)
fn rerun_is_the_same(name: &str, run: &IdtRerun) {
    let dir =
        std::env::temp_dir().join(format!("hcpdem-golden-rerun-{}-{}", std::process::id(), name.replace('/', "-")));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("curve.csv"), &run.curve_csv).unwrap();
    std::fs::write(dir.join("summary.json"), &run.summary_json).unwrap();
    let golden = crate::accept::golden_path(name);
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_hcpdem"))
        .args(["golden", "diff"])
        .arg(&golden)
        .arg(&dir)
        .arg("--all")
        .output()
        .expect("run hcpdem golden diff");
    let text = String::from_utf8_lossy(&out.stdout);
    assert_eq!(out.status.code(), Some(0), "{}\n{text}{}", golden.display(), String::from_utf8_lossy(&out.stderr));
    assert!(text.starts_with("golden diff: SAME within tolerance"), "{text}");
    assert!(text.contains("summary: all") && text.contains("entries equal at the stored precision"), "{text}");
    let _ = std::fs::remove_dir_all(dir);
}

/// `golden/idt/ci_mix1_seed7.csv` (912 balls; about 6 s of CPU on a quiet core), and the run's
/// output directory diffed against it.
#[test]
fn idt_ci_mix1_seed7() {
    let run = idt_ci_golden(1);
    crate::accept::check_curve("idt/ci_mix1_seed7.csv", &run.golden, &idt_check());
    rerun_is_the_same("idt/ci_mix1_seed7.csv", &run);
}

/// `golden/idt/ci_mix2_seed7.csv`.
#[test]
fn idt_ci_mix2_seed7() {
    let run = idt_ci_golden(2);
    crate::accept::check_curve("idt/ci_mix2_seed7.csv", &run.golden, &idt_check());
    rerun_is_the_same("idt/ci_mix2_seed7.csv", &run);
}

/// `golden/idt/ci_mix3_seed7.csv`.
#[test]
fn idt_ci_mix3_seed7() {
    let run = idt_ci_golden(3);
    crate::accept::check_curve("idt/ci_mix3_seed7.csv", &run.golden, &idt_check());
    rerun_is_the_same("idt/ci_mix3_seed7.csv", &run);
}

/// The paper-size golden IDT curve of Mix `mix`, seed 7 (`hcpdem idt --mix M --seed 7`: the
/// paper's conditions, R = 0.476 mm, about 9,400 balls), resampled as the CI ones.
fn idt_paper_golden(mix: u32) -> IdtRerun {
    use hcpdem::lab::{self, IdtTest};
    let test = IdtTest::table1(mix, 7).expect("the test");
    let run = lab::run_idt(&test, test.setup(|_| {}).expect("setup"), &mut lab::Quiet).expect("the run");
    idt_rerun(&run)
}

/// `golden/idt/paper_mix1_seed7.csv`: a few CPU-minutes; `cargo test --release -- --ignored idt_paper`.
#[test]
#[ignore = "paper size: a few CPU-minutes per mix"]
fn idt_paper_mix1_seed7() {
    let run = idt_paper_golden(1);
    crate::accept::check_curve("idt/paper_mix1_seed7.csv", &run.golden, &idt_check());
    rerun_is_the_same("idt/paper_mix1_seed7.csv", &run);
}

/// `golden/idt/paper_mix2_seed7.csv`.
#[test]
#[ignore = "paper size: a few CPU-minutes per mix"]
fn idt_paper_mix2_seed7() {
    let run = idt_paper_golden(2);
    crate::accept::check_curve("idt/paper_mix2_seed7.csv", &run.golden, &idt_check());
    rerun_is_the_same("idt/paper_mix2_seed7.csv", &run);
}

/// `golden/idt/paper_mix3_seed7.csv`.
#[test]
#[ignore = "paper size: a few CPU-minutes per mix"]
fn idt_paper_mix3_seed7() {
    let run = idt_paper_golden(3);
    crate::accept::check_curve("idt/paper_mix3_seed7.csv", &run.golden, &idt_check());
    rerun_is_the_same("idt/paper_mix3_seed7.csv", &run);
}
