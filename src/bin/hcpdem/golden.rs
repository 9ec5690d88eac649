//! CLI of the golden curves: `hcpdem golden diff` (compare two curves, any code's, within
//! tolerances) and `hcpdem golden resample` (write a golden file from a curve).

use std::io::Write as _;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use clap::{Args, Subcommand, ValueEnum};

use hcpdem::fsio;
use hcpdem::golden::{self, DiffOptions, GoldenCurve, Grid, Table, Tolerance};

/// `hcpdem golden …`.
#[derive(Subcommand)]
pub enum GoldenCommand {
    /// Compare NEW against OLD (the reference): where the curves part, their peaks, which points
    /// moved and by how much, the summary numbers before and after. OLD and NEW are CSV files
    /// (golden files, `curve.csv` of `hcpdem idt`, or any code's curve with named columns) or
    /// `hcpdem idt --out` directories (curve.csv + summary.json). Exit status: 0 when they agree
    /// within the tolerances, 1 when they differ, 2 on an error.
    Diff(DiffArgs),
    /// Resample a curve at x = k·step into a golden file (INPUT as for `diff`; a directory's
    /// summary.json gives the summary entries).
    Resample(ResampleArgs),
}

/// The comparison grid.
#[derive(Clone, Copy, ValueEnum, PartialEq, Eq)]
pub enum GridArg {
    /// OLD's x values (and NEW's beyond OLD's range): NEW is resampled onto the golden's grid.
    Old,
    /// Every x value of either curve.
    Union,
}

/// `hcpdem golden diff`.
#[derive(Args)]
pub struct DiffArgs {
    /// The reference curve (a golden file, a CSV or an IDT output directory).
    pub old: PathBuf,
    /// The curve to check.
    pub new: PathBuf,
    /// Write the overlay (both curves, and their difference shaded on a second axis) as SVG.
    #[arg(long)]
    pub svg: Option<PathBuf>,
    /// x column (default: the golden's declared x, else strip_displacement_m, else the first).
    #[arg(long)]
    pub x: Option<String>,
    /// y columns, comma-separated (default: top_force_n when both have it, else OLD's second
    /// column).
    #[arg(long, value_delimiter = ',')]
    pub y: Vec<String>,
    /// Compare every column the two have in common.
    #[arg(long, conflicts_with = "y")]
    pub all: bool,
    /// Relative tolerance per point, of |old| (`|new − old| ≤ abs + rel·|old|`). The default 1e-9
    /// is exact agreement at a golden file's 9 digits.
    #[arg(long, default_value = "1e-9")]
    pub rel_tol: f64,
    /// Absolute tolerance per point, in the unit of y.
    #[arg(long, default_value_t = 0.0)]
    pub abs_tol: f64,
    /// Relative tolerance of the summary numbers (default: --rel-tol).
    #[arg(long)]
    pub summary_rel_tol: Option<f64>,
    /// Comparison grid.
    #[arg(long, value_enum, default_value = "old")]
    pub grid: GridArg,
    /// Fail on a changed state digest too (by default reported only).
    #[arg(long)]
    pub strict_digest: bool,
    /// Print the comparison as JSON.
    #[arg(long)]
    pub json: bool,
}

/// `hcpdem golden resample`.
#[derive(Args)]
pub struct ResampleArgs {
    /// A CSV file or an `hcpdem idt --out` directory.
    pub input: PathBuf,
    /// Grid step, in the unit of x (IDT: metres of strip travel).
    #[arg(long)]
    pub step: f64,
    /// x column (default as for `diff`).
    #[arg(long)]
    pub x: Option<String>,
    /// Title (default: the run's name, else the file name).
    #[arg(long)]
    pub title: Option<String>,
    /// Output file.
    #[arg(long)]
    pub out: PathBuf,
}

/// A curve table from a file or an IDT output directory (summary from its summary.json).
fn load(path: &Path) -> Result<Table> {
    if !path.is_dir() {
        return Ok(Table::from_file(path)?);
    }
    let mut table = Table::from_file(&path.join("curve.csv"))?;
    let summary = path.join("summary.json");
    if summary.exists() {
        let text = std::fs::read_to_string(&summary).with_context(|| format!("reading {}", summary.display()))?;
        let json: serde_json::Value =
            serde_json::from_str(&text).with_context(|| format!("parsing {}", summary.display()))?;
        table.meta = golden::idt_summary_entries(&json);
        if let Some(name) = json.get("name").and_then(|n| n.as_str()) {
            table.meta.insert(0, ("title".into(), golden::Value::Text(name.into())));
        }
    }
    table.source = path.display().to_string();
    Ok(table)
}

fn default_x(t: &Table) -> String {
    if let Some(x) = t.declared_x() {
        return x.to_string();
    }
    let idt = "strip_displacement_m";
    if t.header.iter().any(|h| h == idt) { idt.to_string() } else { t.header[0].clone() }
}

fn default_ys(old: &Table, new: &Table, x: &str, all: bool) -> Vec<String> {
    let common: Vec<String> = old.header.iter().filter(|h| *h != x && new.header.contains(h)).cloned().collect();
    if all {
        return common;
    }
    let force = "top_force_n".to_string();
    if common.contains(&force) {
        return vec![force];
    }
    old.header.iter().find(|h| *h != x).cloned().into_iter().collect()
}

fn diff(a: &DiffArgs) -> Result<bool> {
    if let Some(svg) = &a.svg {
        fsio::check_not_an_input("--svg", svg, &[&a.old, &a.new])?;
    }
    let (old, new) = (load(&a.old)?, load(&a.new)?);
    let x = a.x.clone().unwrap_or_else(|| default_x(&old));
    let ys = if a.y.is_empty() { default_ys(&old, &new, &x, a.all) } else { a.y.clone() };
    let opts = DiffOptions {
        tolerance: Tolerance { abs: a.abs_tol, rel: a.rel_tol },
        summary_rel: a.summary_rel_tol.unwrap_or(a.rel_tol),
        grid: match a.grid {
            GridArg::Old => Grid::Old,
            GridArg::Union => Grid::Union,
        },
        strict_digest: a.strict_digest,
    };
    let d = golden::diff_tables(&old, &new, &x, &ys, &opts)?;
    let mut out = std::io::stdout().lock();
    if a.json {
        writeln!(out, "{}", serde_json::to_string_pretty(&d)?)?;
    } else {
        write!(out, "{}", d.text())?;
    }
    if let Some(path) = &a.svg {
        let curve = d.curves.iter().find(|c| !c.same()).unwrap_or(&d.curves[0]);
        let svg = golden::overlay_svg(curve, &a.old.display().to_string(), &a.new.display().to_string())?;
        fsio::write_atomic(path, svg.as_bytes())?;
        eprintln!("wrote {}", path.display());
    }
    out.flush()?;
    Ok(d.same)
}

fn resample(a: &ResampleArgs) -> Result<()> {
    fsio::check_not_an_input("--out", &a.out, &[&a.input])?;
    let table = load(&a.input)?;
    let x = a.x.clone().unwrap_or_else(|| default_x(&table));
    let title = a.title.clone().unwrap_or_else(|| match table.meta_value("title") {
        Some(golden::Value::Text(t)) => t.clone(),
        _ => a.input.display().to_string(),
    });
    let mut g = GoldenCurve::resample(&table, &x, a.step, &title)?;
    g.summary = table.summary();
    fsio::write_atomic(&a.out, g.to_text().as_bytes())?;
    eprintln!("wrote {} ({} points every {} of {x})", a.out.display(), g.x.len(), a.step);
    Ok(())
}

/// Run a golden subcommand. `diff` exits with status 1 when the curves differ and 2 on an error
/// (so that a script can tell a difference from a failure to compare).
pub fn run(cmd: GoldenCommand) -> Result<()> {
    match cmd {
        GoldenCommand::Diff(a) => match diff(&a) {
            Ok(true) => Ok(()),
            Ok(false) => std::process::exit(1),
            Err(e) => {
                eprintln!("error: {e:#}");
                std::process::exit(2)
            }
        },
        GoldenCommand::Resample(a) => resample(&a),
    }
}
