//! The zoo of wrong implementations: a list of deliberate defects ("mutants"), each run through
//! the suite, and the table of the cases that kill each one. A verifier that passes a wrong
//! implementation is worse than none; this table is the evidence that the suite does not
//! (`spec/cases-export.md`, "What the suite catches").
//!
//! The runner is generic: a mutant is anything with a name and a description, and the caller's
//! closure runs it and returns a [`Grade`] (results-file path) or a
//! [`Report`] (in-process path), from which [`Killed::of_grade`] and
//! [`Killed::of_report`] read which cases failed.

use std::fmt;

use crate::cases::{Grade, Verdict};

use super::Report;

/// The worst failure a mutant caused: where, and by how many tolerances.
#[derive(Debug, Clone, PartialEq)]
pub struct Worst {
    /// Case id.
    pub case: String,
    /// Quantity.
    pub quantity: String,
    /// `|error|` (relative, as graded).
    pub error: f64,
    /// The tolerance it exceeded.
    pub tolerance: f64,
}

/// Which cases failed for one mutant.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Killed {
    /// Case ids with at least one failing quantity, in suite order.
    pub by: Vec<String>,
    /// The largest `|error|/tolerance` among the failures (`None`: a case failed for another
    /// reason, such as a solver error or a missing quantity).
    pub worst: Option<Worst>,
}

impl Killed {
    /// The cases a results-file grading failed (a row outside tolerance, missing, unknown or a
    /// failing contact force).
    pub fn of_grade(grade: &Grade) -> Self {
        let mut out = Killed::default();
        let mut note = |case: &str, quantity: &str, error: Option<f64>, tolerance: Option<f64>| {
            if !out.by.iter().any(|c| c == case) {
                out.by.push(case.to_string());
            }
            if let (Some(e), Some(t)) = (error, tolerance) {
                let e = if e.is_finite() { e.abs() } else { f64::INFINITY };
                if out.worst.as_ref().is_none_or(|w| e / t > w.error / w.tolerance) {
                    out.worst = Some(Worst { case: case.into(), quantity: quantity.into(), error: e, tolerance: t });
                }
            }
        };
        for r in grade.rows.iter().filter(|r| r.verdict != Verdict::Pass) {
            note(&r.case, &r.quantity, r.error, r.tolerance);
        }
        for c in grade.contacts.iter().filter(|c| c.failed > 0) {
            let (q, w) = c.worst.clone().unwrap_or_default();
            note(&c.case, &q, Some(w), Some(c.tolerance));
        }
        out
    }

    /// The cases an in-process conformance run failed.
    pub fn of_report(report: &Report) -> Self {
        let mut out = Killed::default();
        for c in report.cases.iter().filter(|c| !c.pass()) {
            out.by.push(c.case.clone());
            for k in c.checks.iter().filter(|k| !k.pass) {
                let Some(e) = k.error else { continue };
                let e = if e.is_finite() { e.abs() } else { f64::INFINITY };
                if out.worst.as_ref().is_none_or(|w| e / k.tolerance.rel > w.error / w.tolerance) {
                    out.worst = Some(Worst {
                        case: c.case.clone(),
                        quantity: k.quantity.name().into(),
                        error: e,
                        tolerance: k.tolerance.rel,
                    });
                }
            }
        }
        out
    }
}

/// One row of the kill table.
#[derive(Debug, Clone, PartialEq)]
pub struct KillRow {
    /// The mutant's name.
    pub mutant: String,
    /// What it gets wrong.
    pub defect: String,
    /// Which cases killed it.
    pub killed: Killed,
}

/// The kill table of a zoo run over `cases` cases.
#[derive(Debug, Clone, PartialEq)]
pub struct KillTable {
    /// How many cases each mutant was run on.
    pub cases: usize,
    /// One row per mutant, in the zoo's order.
    pub rows: Vec<KillRow>,
}

impl KillTable {
    /// Run every mutant (`name`, `defect`, value) with `run` and collect the table.
    pub fn run<M: Copy, E>(
        cases: usize,
        mutants: &[(&str, &str, M)],
        mut run: impl FnMut(M) -> Result<Killed, E>,
    ) -> Result<Self, E> {
        let mut rows = Vec::with_capacity(mutants.len());
        for &(name, defect, m) in mutants {
            rows.push(KillRow { mutant: name.into(), defect: defect.into(), killed: run(m)? });
        }
        Ok(KillTable { cases, rows })
    }

    /// The mutants no case killed (a gap of the suite).
    pub fn survivors(&self) -> Vec<&str> {
        self.rows.iter().filter(|r| r.killed.by.is_empty()).map(|r| r.mutant.as_str()).collect()
    }
}

impl fmt::Display for KillTable {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(f, "| mutant | defect | killed by (of {} cases) | worst |error| / tolerance |", self.cases)?;
        writeln!(f, "|---|---|---|---|")?;
        for r in &self.rows {
            let by = if r.killed.by.is_empty() {
                "**SURVIVES**".to_string()
            } else {
                format!("{}: {}", r.killed.by.len(), r.killed.by.join(", "))
            };
            let worst = r.killed.worst.as_ref().map_or_else(
                || "-".to_string(),
                |w| format!("{:.3e} / {:.0e} ({} of {})", w.error, w.tolerance, w.quantity, w.case),
            );
            writeln!(f, "| {} | {} | {by} | {worst} |", r.mutant, r.defect)?;
        }
        Ok(())
    }
}
