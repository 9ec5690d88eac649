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

/// The golden IDT curves: Mix `mix`, seed 7, at the CI size (`spec/scenes/idt/idt_ci_mix1_seed7.toml`
/// with the mix changed: R = 1.5 mm, the paper's strips, 50 mm/s, damping 0.7), run to the
/// post-peak stop and resampled every 10 µm of strip travel (9 significant digits) with the
/// summary numbers and the final state's digest.
fn idt_ci_golden(mix: u32) -> String {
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
    let digest = run.summary.final_state_digest.clone();
    hcpdem::golden::idt_golden(&run.curve, &run.summary, Some(&digest), 1e-5).expect("golden").to_text()
}

/// How closely a recomputed IDT golden must match: at the file's precision (the run is
/// deterministic and its arithmetic portable, so any change is a change of the code; a kernel that
/// reorders sums moves the post-peak curve, and that is a diff to review, not noise to hide).
fn idt_check() -> crate::accept::CurveCheck {
    crate::accept::CurveCheck { columns: Vec::new(), options: hcpdem::golden::DiffOptions::default() }
}

/// `golden/idt/ci_mix1_seed7.csv` (912 balls; about 6 s of CPU on a quiet core).
#[test]
fn idt_ci_mix1_seed7() {
    crate::accept::check_curve("idt/ci_mix1_seed7.csv", &idt_ci_golden(1), &idt_check());
}

/// `golden/idt/ci_mix2_seed7.csv`.
#[test]
fn idt_ci_mix2_seed7() {
    crate::accept::check_curve("idt/ci_mix2_seed7.csv", &idt_ci_golden(2), &idt_check());
}

/// `golden/idt/ci_mix3_seed7.csv`.
#[test]
fn idt_ci_mix3_seed7() {
    crate::accept::check_curve("idt/ci_mix3_seed7.csv", &idt_ci_golden(3), &idt_check());
}

/// The paper-size golden IDT curve of Mix `mix`, seed 7 (`hcpdem idt --mix M --seed 7`: the
/// paper's conditions, R = 0.476 mm, about 9,400 balls), resampled as the CI ones.
fn idt_paper_golden(mix: u32) -> String {
    use hcpdem::lab::{self, IdtTest};
    let test = IdtTest::table1(mix, 7).expect("the test");
    let run = lab::run_idt(&test, test.setup(|_| {}).expect("setup"), &mut lab::Quiet).expect("the run");
    let digest = run.summary.final_state_digest.clone();
    hcpdem::golden::idt_golden(&run.curve, &run.summary, Some(&digest), 1e-5).expect("golden").to_text()
}

/// `golden/idt/paper_mix1_seed7.csv`: a few CPU-minutes; `cargo test --release -- --ignored idt_paper`.
#[test]
#[ignore = "paper size: a few CPU-minutes per mix"]
fn idt_paper_mix1_seed7() {
    crate::accept::check_curve("idt/paper_mix1_seed7.csv", &idt_paper_golden(1), &idt_check());
}

/// `golden/idt/paper_mix2_seed7.csv`.
#[test]
#[ignore = "paper size: a few CPU-minutes per mix"]
fn idt_paper_mix2_seed7() {
    crate::accept::check_curve("idt/paper_mix2_seed7.csv", &idt_paper_golden(2), &idt_check());
}

/// `golden/idt/paper_mix3_seed7.csv`.
#[test]
#[ignore = "paper size: a few CPU-minutes per mix"]
fn idt_paper_mix3_seed7() {
    crate::accept::check_curve("idt/paper_mix3_seed7.csv", &idt_paper_golden(3), &idt_check());
}
