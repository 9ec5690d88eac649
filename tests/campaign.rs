//! Integration tests of the campaigns (`hcpdem::campaign`): the `idt --paper` campaign's resume
//! after an interrupted campaign, its failure bookkeeping and its JSON's fields; the scene twin
//! check; the strip-sensitivity sweep's validation. Every run is tiny (R = 2 mm, 493 balls for
//! Mix 1, 0.2 mm of strip travel: about 0.3 s each).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use hcpdem::Error;
use hcpdem::campaign::{self, PaperCampaign};
use hcpdem::lab::{self, IdtTest};
use hcpdem::scene::{IdtScene, IdtSpec};
use hcpdem::specimen::Calibration;

use crate::paper::tiny_scene;

fn tiny(calibrations: Vec<Calibration>, seeds: Vec<u64>, out: Option<PathBuf>, resume: bool) -> PaperCampaign {
    PaperCampaign { conditions: tiny_scene(), calibrations, mixes: vec![1], seeds, out, resume }
}

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("hcpdem-campaign-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Every file under `dir` (relative path → bytes).
fn tree(dir: &Path) -> BTreeMap<PathBuf, Vec<u8>> {
    fn walk(root: &Path, at: &Path, out: &mut BTreeMap<PathBuf, Vec<u8>>) {
        for e in std::fs::read_dir(at).unwrap().flatten() {
            let p = e.path();
            if p.is_dir() {
                walk(root, &p, out);
            } else {
                out.insert(p.strip_prefix(root).unwrap().to_path_buf(), std::fs::read(&p).unwrap());
            }
        }
    }
    let mut out = BTreeMap::new();
    walk(dir, dir, &mut out);
    out
}

/// A campaign interrupted after its first run (the log line of run 1 of 2 panics, as a SIGINT
/// would end the process there) leaves the earlier campaign whole and no staging directory; the
/// next campaign with `resume` reads the earlier run back (same numbers, no CPU time: it was not
/// run again), runs only the new seed, and its set holds both run directories, the read-back one
/// byte for byte.
#[test]
fn resume_after_an_interrupted_campaign() {
    let d = scratch("resume");
    let out = d.join("P");
    let first =
        campaign::run_paper(&tiny(vec![Calibration::Table2], vec![7], Some(out.clone()), false), &[], &mut |_| {})
            .unwrap();
    assert_eq!((first.runs.len(), first.reused), (1, 0));
    let before = tree(&out);
    assert!(before.contains_key(Path::new("table2/mix1_seed7/summary.json")), "{:?}", before.keys());
    assert!(before.contains_key(Path::new("paper.json")) && before.contains_key(Path::new("fig15c.svg")));

    // interrupted: a panic after the first run of a two-seed campaign
    let two = tiny(vec![Calibration::Table2], vec![7, 8], Some(out.clone()), false);
    let interrupted = std::panic::catch_unwind(|| {
        campaign::run_paper(&two, &[], &mut |line| {
            if line.starts_with("[1/2]") {
                panic!("interrupted");
            }
        })
    });
    assert!(interrupted.is_err());
    assert_eq!(tree(&out), before, "the earlier campaign is whole");
    let staging = std::fs::read_dir(&d).unwrap().flatten().filter(|e| e.file_name() != "P").count();
    assert_eq!(staging, 0, "no staging directory left beside P");

    // resumed: seed 7 read back, seed 8 run
    let mut ran = Vec::new();
    let resumed =
        campaign::run_paper_with(&PaperCampaign { resume: true, ..two }, &[], &mut |_| {}, &mut |c, mix, test| {
            ran.push(test.specimen.seed);
            lab::run_paper_test(c, mix, test, &mut lab::Quiet)
        })
        .unwrap();
    assert_eq!(ran, vec![8], "only the new seed runs");
    assert_eq!((resumed.runs.len(), resumed.reused), (2, 1));
    let (old, back) = (&first.runs[0], &resumed.runs[0]);
    assert_eq!(back.seed, 7);
    assert_eq!(back.cpu_s, None, "a run read back was not run: no CPU time");
    // summary.json holds every number at full precision (serde_json round-trips f64 exactly)
    assert_eq!(back.peak_force_n, old.peak_force_n);
    assert_eq!(back.displacement_at_peak_m, old.displacement_at_peak_m);
    assert_eq!((back.steps, back.balls, back.bonds_broken), (old.steps, old.balls, old.bonds_broken));
    // curve.csv holds the curve at 9 significant digits (CurvePoint::csv_row): equal within 5e-9
    assert_eq!(back.curve.len(), old.curve.len());
    for (a, b) in back.curve.iter().zip(&old.curve) {
        assert!((a[1] - b[1]).abs() <= 5e-9 * b[1].abs().max(1.0), "{a:?} against {b:?}");
    }
    let after = tree(&out);
    for (name, bytes) in &before {
        if name.starts_with("table2/mix1_seed7") {
            assert_eq!(after.get(name), Some(bytes), "{} carried byte for byte", name.display());
        }
    }
    assert!(after.contains_key(Path::new("table2/mix1_seed8/curve.csv")));
    // a run directory of another test is refused by name, not silently reused
    let other = PaperCampaign {
        conditions: IdtScene { idt: IdtSpec { rate_mm_per_s: 25.0, ..tiny_scene().idt }, ..tiny_scene() },
        ..tiny(vec![Calibration::Table2], vec![7], Some(out.clone()), true)
    };
    let e = campaign::run_paper(&other, &[], &mut |_| {}).unwrap_err().to_string();
    assert!(e.contains("mix1_seed7") && e.contains("rate"), "{e}");
    std::fs::remove_dir_all(&d).unwrap();
}

/// A run that stops with an error is recorded — laws, mix, seed and the error in the caller's
/// words — and left out of the statistics; the table says so under it; paper.json has exactly
/// the five fields, the failed run's four; when every run fails there is no table (an error).
#[test]
fn failed_runs_are_recorded_and_left_out() {
    let c = tiny(vec![Calibration::Exact], vec![7, 8], None, false);
    let failing = |seed: u64| Error::OutOfRange {
        field: "specimen.ball_radius_m".into(),
        value: seed as f64,
        allowed: "a stand-in failure".into(),
    };
    let mut lines = Vec::new();
    let words = [("specimen.ball_radius_m", "--ball-radius-m")];
    let report =
        campaign::run_paper_with(&c, &words, &mut |l| lines.push(l.to_string()), &mut |cal, mix, test: &IdtTest| {
            match test.specimen.seed {
                8 => Err(failing(8)),
                _ => lab::run_paper_test(cal, mix, test, &mut lab::Quiet),
            }
        })
        .unwrap();
    assert_eq!(report.runs.len(), 1);
    assert_eq!(
        report.stats.iter().map(|s| s.peak_force_n.n).sum::<usize>(),
        1,
        "the failed run is not in the statistics"
    );
    assert_eq!(report.failed_runs.len(), 1);
    let f = &report.failed_runs[0];
    assert_eq!((f.calibration.as_str(), f.mix, f.seed), ("exact", 1, 8));
    assert!(f.error.contains("--ball-radius-m") && !f.error.contains("specimen.ball_radius_m"), "{}", f.error);
    assert!(lines.iter().any(|l| l.starts_with("[2/2] exact laws, Mix 1, seed 8: FAILED: ")), "{lines:?}");
    assert!(report.text.contains("\n1 run(s) failed and are not in the statistics:\n"), "{}", report.text);
    assert!(report.text.contains(&format!("  exact laws, Mix 1, seed 8: {}\n", f.error)), "{}", report.text);

    let json = report.json().unwrap();
    let keys: Vec<&str> = json.as_object().unwrap().keys().map(String::as_str).collect();
    assert_eq!(keys, ["conditions", "exact_calibration", "failed_runs", "runs", "stats"]);
    let failed = json["failed_runs"][0].as_object().unwrap();
    assert_eq!(failed.keys().map(String::as_str).collect::<Vec<_>>(), ["calibration", "error", "mix", "seed"]);
    assert_eq!((json["failed_runs"][0]["seed"].as_u64(), json["failed_runs"][0]["mix"].as_u64()), (Some(8), Some(1)));
    assert_eq!(json["runs"][0]["seed"].as_u64(), Some(7));
    assert_eq!(json["runs"][0]["peak_force_n"].as_f64(), Some(report.runs[0].peak_force_n));
    assert_eq!(json["conditions"]["specimen"]["ball_radius_m"].as_f64(), Some(2e-3));
    assert_eq!(json["exact_calibration"].as_array().map(Vec::len), Some(4), "the exact laws ran: four phases");

    // every run failing: no table to write
    let e = campaign::run_paper_with(&c, &[], &mut |_| {}, &mut |_, _, t: &IdtTest| Err(failing(t.specimen.seed)))
        .unwrap_err()
        .to_string();
    assert!(e.contains("every run of the campaign failed (2 runs"), "{e}");
}

/// A campaign that cannot be run is refused before anything runs, naming the option.
#[test]
fn bad_campaigns_are_refused_by_name() {
    let base = tiny(vec![Calibration::Table2], vec![7], None, false);
    let refused = |c: PaperCampaign, words: &[&str]| {
        let e = campaign::run_paper_with(&c, &[], &mut |_| {}, &mut |_, _, _| panic!("nothing may run")).unwrap_err();
        let e = e.to_string();
        assert!(words.iter().all(|w| e.contains(w)), "{e}");
    };
    refused(PaperCampaign { seeds: vec![], ..base.clone() }, &["--seeds = 0", "1 to 1000"]);
    refused(PaperCampaign { seeds: (0..1001).collect(), ..base.clone() }, &["--seeds = 1001"]);
    refused(PaperCampaign { mixes: vec![1, 1], ..base.clone() }, &["--mixes", "Mix 1 is given twice"]);
    refused(PaperCampaign { mixes: vec![], ..base.clone() }, &["--mixes"]);
    refused(PaperCampaign { calibrations: vec![], ..base.clone() }, &["--laws"]);
    refused(PaperCampaign { resume: true, ..base }, &["--resume", "--out"]);
}

/// The strip sweep checks every width of both shapes before any run, naming the value and shape.
#[test]
fn strip_sensitivity_names_the_bad_width() {
    let e = campaign::strip_sensitivity_tests(&tiny_scene(), &[0.0127, 0.0999], "--strip-sensitivity").unwrap_err();
    assert!(e.to_string().contains("--strip-sensitivity (value 2, curved strip)"), "{e}");
    let tests = campaign::strip_sensitivity_tests(&tiny_scene(), &[0.0127, 0.02], "--strip-sensitivity").unwrap();
    let shapes: Vec<(&str, f64)> = tests.iter().map(|t| (t.idt.strip.name(), t.idt.strip_width_m)).collect();
    assert_eq!(shapes, [("curved", 0.0127), ("curved", 0.02), ("flat", 0.0127), ("flat", 0.02)]);
}

/// `check SCENE…` checks every scene whatever happened to the others: a good box scene passes,
/// a missing file is a failed check with its error in the JSON, in the order given.
#[test]
fn scene_checks_report_every_scene() {
    let good = Path::new(env!("CARGO_MANIFEST_DIR")).join("spec/scenes/sec2.1.3_hcp_ks0_5x10.toml");
    let missing = Path::new("/nonexistent/scene.toml");
    let checks = campaign::check_scenes(&[missing, &good]);
    assert_eq!(checks.len(), 2);
    assert!(!checks[0].pass && checks[0].text.starts_with("/nonexistent/scene.toml: ERROR "), "{}", checks[0].text);
    assert_eq!(checks[0].json["pass"], serde_json::json!(false));
    assert!(checks[0].json["error"].as_str().is_some_and(|e| !e.is_empty()));
    assert!(checks[1].pass, "{}", checks[1].text);
    assert!(checks[1].text.contains("PASS") && checks[1].json["pass"] == serde_json::json!(true), "{}", checks[1].text);
}
