//! The files of an IDT run and of the IDT sweeps, each written as one [`OutputSet`].

use std::path::Path;

use crate::error::Result;
use crate::fsio::OutputSet;
use crate::lab::{CurvePoint, IdtRun, IdtTradeoffRow, SlaRun};
use crate::report;

/// The files of an IDT output set (`idt --out`, `run idt.toml --out`, each run of `--paper`).
pub const IDT_FILES: [&str; 4] = ["curve.csv", "summary.json", "curve.svg", "cracks.svg"];

/// The files of `idt --sla-rates … --out`.
pub const SLA_FILES: [&str; 2] = ["sla.csv", "sla.svg"];

/// The files of `tradeoff --idt --out`.
pub const TRADEOFF_FILES: [&str; 3] = ["idt_tradeoff.csv", "idt_tradeoff.svg", "idt_tradeoff.txt"];

/// `curve.csv` of a run: [`CurvePoint::CSV_HEADER`] and one row per sample.
pub fn idt_curve_csv(run: &IdtRun) -> String {
    let mut s = String::from(CurvePoint::CSV_HEADER);
    s.push('\n');
    for p in &run.curve {
        s.push_str(&p.csv_row());
        s.push('\n');
    }
    s
}

/// Write curve.csv, summary.json, curve.svg and cracks.svg into `dir` as one set
/// ([`OutputSet`]): everything is written into a staging directory first and then swapped in, so
/// a failed run leaves the previous set intact.
pub fn write_idt_outputs(run: &IdtRun, dir: &Path) -> Result<()> {
    let mut set = OutputSet::create(dir, &IDT_FILES)?;
    set.write("curve.csv", idt_curve_csv(run).as_bytes())?;
    set.write("summary.json", (json_pretty(&run.summary)? + "\n").as_bytes())?;
    let svg = report::idt_curve_svg(std::slice::from_ref(&run.summary.name), &[&run.curve])?;
    set.write("curve.svg", svg.as_bytes())?;
    set.write("cracks.svg", report::cracks_svg(&run.setup, &run.measurements).as_bytes())?;
    set.commit()
}

/// Write sla.csv (every run's curve: run label, strip displacement m, load N) and sla.svg into
/// `dir` as one set.
pub fn write_sla_outputs(runs: &[SlaRun], dir: &Path) -> Result<()> {
    let mut csv = String::from("run,strip_displacement_m,load_n\n");
    for r in runs {
        for (d, p) in &r.curve() {
            csv.push_str(&format!("{},{:.8e},{:.8e}\n", r.label, d, p));
        }
    }
    let series: Vec<(String, Vec<(f64, f64)>)> =
        runs.iter().map(|r| (r.label.clone(), r.curve().iter().map(|&(d, p)| (d * 1e3, p * 1e-3)).collect())).collect();
    let svg =
        report::xy_svg("IDT: rate-free static path against the DEM", "strip displacement, mm", "load, kN", &series)?;
    let mut set = OutputSet::create(dir, &SLA_FILES)?;
    set.write("sla.csv", csv.as_bytes())?;
    set.write("sla.svg", svg.as_bytes())?;
    set.commit()
}

/// Write the rows of [`crate::lab::idt_tradeoff`] as idt_tradeoff.csv, .svg and .txt into the
/// open set `set` and commit it; returns the text table.
pub fn write_idt_tradeoff(mut set: OutputSet, rows: &[IdtTradeoffRow]) -> Result<String> {
    let mut csv = String::from(IdtTradeoffRow::CSV_HEADER);
    csv.push('\n');
    for r in rows {
        csv.push_str(&r.csv_row());
        csv.push('\n');
    }
    let text = report::idt_tradeoff_text(rows);
    set.write(TRADEOFF_FILES[0], csv.as_bytes())?;
    set.write(TRADEOFF_FILES[1], report::idt_tradeoff_svg(rows)?.as_bytes())?;
    set.write(TRADEOFF_FILES[2], text.as_bytes())?;
    set.commit()?;
    Ok(text)
}

/// `value` as pretty JSON (the writer's error as [`crate::Error::Invalid`]).
pub(super) fn json_pretty<T: serde::Serialize + ?Sized>(value: &T) -> Result<String> {
    serde_json::to_string_pretty(value).map_err(|e| crate::Error::Invalid(format!("writing JSON: {e}")))
}
