//! The paper's Section 4 as one campaign (`hcpdem idt --paper`): every calibration × mix × seed
//! of [`crate::lab::paper_tests`] run, read back from an earlier campaign (`--resume`) or
//! recorded as failed; the mean ± sd table, the Fig. 15c bands and one IDT output set per run,
//! all written as one [`OutputSet`] committed after the last run.

use std::path::{Path, PathBuf};

use serde::Serialize;

use super::idt_set::{json_pretty, write_idt_outputs};
use crate::error::{Error, Result};
use crate::fsio::{self, Guard, OutputSet};
use crate::lab::{self, IdtRun, IdtTest, PaperRun, PaperStat};
use crate::report;
use crate::scene::IdtScene;
use crate::specimen::{self, Calibration, ExactPhase};

/// The CI-size ball radius of `--paper --quick`, m (the IDT scene spec/scenes/idt/idt_ci_mix1_seed7.toml).
pub const QUICK_RADIUS_M: f64 = 1.5e-3;

/// Resampling step of the Fig. 15c curves, m.
pub const BAND_STEP_M: f64 = 2e-5;

/// The campaign's own files (beside one directory per calibration of run directories).
pub const PAPER_FILES: [&str; 4] = ["paper_runs.csv", "paper.txt", "paper.json", "fig15c.svg"];

/// The files of an IDT run directory that `--resume` reads back (and carries into the new set).
pub const RUN_FILES: [&str; 2] = ["summary.json", "curve.csv"];

/// Most seeds of a campaign (`--seeds`): 1000 (3 mixes × 2 calibrations × 1000 seeds is 6000
/// IDTs, days of CPU at the CI size).
pub const MAX_SEEDS: u64 = 1000;

/// What a campaign runs and where it writes.
#[derive(Debug, Clone, PartialEq)]
pub struct PaperCampaign {
    /// The test's conditions: every run is this scene with its mix and seed replaced.
    pub conditions: IdtScene,
    /// The laws, in the order run.
    pub calibrations: Vec<Calibration>,
    /// Table 1 mixes (each at most once).
    pub mixes: Vec<u32>,
    /// The seeds of every mix (1 to [`MAX_SEEDS`] of them).
    pub seeds: Vec<u64>,
    /// The output directory (`--out`): `None` writes nothing.
    pub out: Option<PathBuf>,
    /// Reuse the runs already in `out` (`LAWS/mixM_seedS/`, as `hcpdem idt --out` writes them)
    /// when their summary is of the same test (`--resume`).
    pub resume: bool,
}

/// A run that stopped with an error (a ball ejected, an instability): reported and left out of
/// the statistics. Serialized with its fields in this (alphabetical) order, as in `paper.json`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FailedRun {
    /// The laws' name ([`Calibration::name`]).
    pub calibration: String,
    /// The error, in the caller's words.
    pub error: String,
    /// Table 1 mix.
    pub mix: u32,
    /// Seed.
    pub seed: u64,
}

/// The outcome of a campaign: what `paper.json` holds, and the text table.
#[derive(Debug, Clone, PartialEq)]
pub struct PaperReport {
    /// The conditions ([`PaperCampaign::conditions`]).
    pub conditions: IdtScene,
    /// Mean ± sd per calibration and mix ([`lab::paper_table`]).
    pub stats: Vec<PaperStat>,
    /// Every run that finished (run now or read back), in campaign order.
    pub runs: Vec<PaperRun>,
    /// Every run that failed, in campaign order.
    pub failed_runs: Vec<FailedRun>,
    /// The exact calibration's micro-parameters per phase (when the exact laws ran).
    pub exact_calibration: Option<[ExactPhase; 4]>,
    /// Runs read back from the earlier campaign (`--resume`).
    pub reused: usize,
    /// The table of `paper.txt` (and of the command's standard output), with the failed runs.
    pub text: String,
}

impl PaperReport {
    /// `paper.json` (and `idt --paper --json`): `conditions`, `stats`, `runs`, `failed_runs`,
    /// `exact_calibration`.
    pub fn json(&self) -> Result<serde_json::Value> {
        let value =
            |v: serde_json::Result<serde_json::Value>| v.map_err(|e| Error::Invalid(format!("paper.json: {e}")));
        Ok(serde_json::json!({
            "conditions": value(serde_json::to_value(&self.conditions))?,
            "stats": value(serde_json::to_value(&self.stats))?,
            "runs": value(serde_json::to_value(&self.runs))?,
            "failed_runs": value(serde_json::to_value(&self.failed_runs))?,
            "exact_calibration": value(serde_json::to_value(self.exact_calibration))?,
        }))
    }
}

/// The directory of one run inside the campaign's set: `LAWS/mixM_seedS`.
pub fn run_dir(calibration: Calibration, mix: u32, test: &IdtTest) -> PathBuf {
    Path::new(calibration.name()).join(format!("mix{mix}_seed{}", test.specimen.seed))
}

/// A run read back from the earlier campaign's directory `dir` (`None`: not there), and the
/// bytes of every file of that directory, to carry into the new set.
type ReadBack = Option<(PaperRun, Vec<(String, Vec<u8>)>)>;

fn read_back(c: Calibration, mix: u32, test: &IdtTest, dir: &Path) -> Result<ReadBack> {
    let (summary, curve) = (dir.join(RUN_FILES[0]), dir.join(RUN_FILES[1]));
    if !summary.is_file() || !curve.is_file() {
        return Ok(None);
    }
    let text = |p: &Path| fsio::read_text(p, "--resume");
    let run = PaperRun::from_output_set(c, mix, test, &text(&summary)?, &text(&curve)?).map_err(|e| e.in_file(dir))?;
    let mut files = Vec::new();
    let listing = |e: std::io::Error| Error::io("listing", dir, &e);
    for entry in std::fs::read_dir(dir).map_err(listing)? {
        let path = entry.map_err(listing)?.path();
        if path.is_file() {
            let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
            files.push((name, fsio::read_bytes(&path, "--resume")?));
        }
    }
    files.sort();
    Ok(Some((run, files)))
}

impl PaperCampaign {
    /// Check the campaign before anything runs: 1 to [`MAX_SEEDS`] seeds, at least one law and
    /// one mix, no mix given twice, `resume` only with an output directory.
    pub fn check(&self) -> Result<()> {
        let n = self.seeds.len() as u64;
        if !(1..=MAX_SEEDS).contains(&n) {
            return Err(Error::Invalid(format!("--seeds = {n}: give 1 to {MAX_SEEDS} seeds")));
        }
        if self.calibrations.is_empty() {
            return Err(Error::Invalid("--laws: give at least one calibration".into()));
        }
        if self.mixes.is_empty() {
            return Err(Error::Invalid("--mixes: give at least one mix".into()));
        }
        let twice = self.mixes.iter().enumerate().find_map(|(k, m)| self.mixes[..k].contains(m).then_some(m));
        if let Some(m) = twice {
            return Err(Error::Invalid(format!(
                "--mixes: Mix {m} is given twice (each mix's runs would be counted twice)"
            )));
        }
        if self.resume && self.out.is_none() {
            return Err(Error::Invalid("--resume reads the runs of --out: give --out".into()));
        }
        Ok(())
    }
}

/// Run the campaign: every test of [`lab::paper_tests`] in order — read back from `out` under
/// `resume` when its run directory is there and of the same test, else run — a failed run
/// recorded (its error in the words of `words`, see [`Error::renamed`]) and left out of the
/// statistics. With `out`, every file (the tables, the figure and one IDT output set per run) is
/// written into one [`OutputSet`], committed after the last run: a failed or interrupted campaign
/// leaves an earlier one whole. `log` receives one line per run and one for the files written.
pub fn run_paper(campaign: &PaperCampaign, words: &[(&str, &str)], log: &mut dyn FnMut(&str)) -> Result<PaperReport> {
    run_paper_with(campaign, words, log, &mut |c, mix, test| lab::run_paper_test(c, mix, test, &mut lab::Quiet))
}

/// How [`run_paper_with`] runs one test (by default [`lab::run_paper_test`]).
pub type PaperRunner<'a> = dyn FnMut(Calibration, u32, &IdtTest) -> Result<(IdtRun, PaperRun)> + 'a;

/// [`run_paper`] with the runs made by `run` (a test of the bookkeeping runs a failing or
/// counting runner; every other step is the campaign's).
pub fn run_paper_with(
    campaign: &PaperCampaign,
    words: &[(&str, &str)],
    log: &mut dyn FnMut(&str),
    run: &mut PaperRunner<'_>,
) -> Result<PaperReport> {
    campaign.check()?;
    let base = &campaign.conditions;
    let tests = lab::paper_tests(base, &campaign.calibrations, &campaign.mixes, &campaign.seeds)?;
    let out = campaign.out.as_deref();
    // the output set, checked and opened before the first run: the runs' directories are written
    // into its staging directory, and the earlier campaign is replaced only by a complete one
    let mut guard = Guard::new();
    if let Some(dir) = out {
        guard.output_set_of("--out", dir, &PAPER_FILES);
        if campaign.resume {
            for (c, mix, test) in &tests {
                for f in RUN_FILES {
                    guard.carried_input("--resume", &dir.join(run_dir(*c, *mix, test)).join(f));
                }
            }
        }
    }
    guard.check()?;
    let mut set = out.map(|dir| OutputSet::create(dir, &PAPER_FILES)).transpose()?;
    let mut runs = Vec::with_capacity(tests.len());
    let mut failed = Vec::new();
    let mut reused = 0;
    for (k, (c, mix, test)) in tests.iter().enumerate() {
        let rel = run_dir(*c, *mix, test);
        let label = format!("[{}/{}] {} laws, Mix {mix}, seed {}", k + 1, tests.len(), c.name(), test.specimen.seed);
        let read = match out {
            Some(d) if campaign.resume => read_back(*c, *mix, test, &d.join(&rel))?,
            _ => None,
        };
        let row = match read {
            Some((r, files)) => {
                log(&format!("{label}: read back from {}", out.map_or(rel.clone(), |d| d.join(&rel)).display()));
                if let Some(set) = &set {
                    let to = set.staging_dir().join(&rel);
                    std::fs::create_dir_all(&to).map_err(|e| Error::io("creating", &to, &e))?;
                    for (name, bytes) in &files {
                        fsio::write_file(&to.join(name), bytes)?;
                    }
                }
                reused += 1;
                r
            }
            None => match run(*c, *mix, test) {
                Ok((run, row)) => {
                    if let Some(set) = &set {
                        write_idt_outputs(&run, &set.staging_dir().join(&rel))?;
                    }
                    row
                }
                Err(e) => {
                    let e = e.renamed(words);
                    log(&format!("{label}: FAILED: {e}"));
                    failed.push(FailedRun {
                        calibration: c.name().to_string(),
                        error: e.to_string(),
                        mix: *mix,
                        seed: test.specimen.seed,
                    });
                    continue;
                }
            },
        };
        log(&format!(
            "{label}: peak {:.4} kN at {:.4} mm, {} balls, {} steps, {:.1} s wall{}",
            row.peak_force_n * 1e-3,
            row.displacement_at_peak_m * 1e3,
            row.balls,
            row.steps,
            row.wall_s,
            row.cpu_s.map_or(String::new(), |c| format!(", {c:.1} s CPU"))
        ));
        runs.push(row);
    }
    if runs.is_empty() {
        return Err(Error::Invalid(format!(
            "every run of the campaign failed ({} runs; see above): no table to write",
            failed.len()
        )));
    }
    let stats = lab::paper_table(&runs)?;
    let exact_calibration = if campaign.calibrations.contains(&Calibration::Exact) {
        let s = &tests[0].2.specimen;
        Some(specimen::exact_phase_micro(s.ball_radius_m, s.thickness_m, s.interface_rule, &s.rubber)?)
    } else {
        None
    };
    let mut text = report::paper_text(&stats, exact_calibration.as_ref().map(|e| e.as_slice()));
    text.push_str(&failed_text(&failed));
    let report =
        PaperReport { conditions: base.clone(), stats, runs, failed_runs: failed, exact_calibration, reused, text };
    if let (Some(mut set), Some(dir)) = (set.take(), out) {
        let mut csv = String::from(lab::PAPER_RUN_CSV_HEADER);
        csv.push('\n');
        for r in &report.runs {
            csv.push_str(&r.csv_row());
            csv.push('\n');
        }
        let bands = lab::curve_bands(&report.runs, BAND_STEP_M)?;
        set.write("paper_runs.csv", csv.as_bytes())?;
        set.write("paper.txt", report.text.as_bytes())?;
        set.write("paper.json", (json_pretty(&report.json()?)? + "\n").as_bytes())?;
        set.write("fig15c.svg", report::paper_curves_svg(&bands, &report.runs)?.as_bytes())?;
        set.commit()?;
        log(&format!(
            "wrote paper_runs.csv, paper.txt, paper.json, fig15c.svg and one IDT output set per run in {}",
            dir.display()
        ));
    }
    Ok(report)
}

/// The failed runs' lines under the table (empty when none failed).
fn failed_text(failed: &[FailedRun]) -> String {
    if failed.is_empty() {
        return String::new();
    }
    let mut text = format!("\n{} run(s) failed and are not in the statistics:\n", failed.len());
    for f in failed {
        text.push_str(&format!("  {} laws, Mix {}, seed {}: {}\n", f.calibration, f.mix, f.seed, f.error));
    }
    text
}
