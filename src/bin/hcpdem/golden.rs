//! CLI of the golden curves: `hcpdem golden diff` (compare two curves, any code's, within
//! tolerances) and `hcpdem golden resample` (write a golden file from a curve).

use std::io::Write as _;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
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
    /// x column (default: OLD's declared x, else strip_displacement_m, else OLD's first column).
    #[arg(long)]
    pub x: Option<String>,
    /// y columns, comma-separated (default: top_force_n when either has it, else OLD's first
    /// column after x); each must be in both, and none may be the x column.
    #[arg(long, value_delimiter = ',')]
    pub y: Vec<String>,
    /// Compare every column the two have in common (a column only one has is a difference).
    #[arg(long, conflicts_with = "y")]
    pub all: bool,
    /// Relative tolerance per point, of |old|, on top of the two sides' stored precision
    /// (`|new − old| ≤ abs + rel·|old| + rounding`). The default 0: equal at the precision stored.
    #[arg(long, default_value_t = 0.0)]
    pub rel_tol: f64,
    /// Absolute tolerance per point, in the unit of y, on top of the stored precision.
    #[arg(long, default_value_t = 0.0)]
    pub abs_tol: f64,
    /// Relative tolerance of the summary numbers (default: --rel-tol), on top of their precision.
    #[arg(long)]
    pub summary_rel_tol: Option<f64>,
    /// How NEW's samples between OLD's are judged: `old` screens them (OLD holds no value there),
    /// `union` compares them exactly.
    #[arg(long, value_enum, default_value = "old")]
    pub grid: GridArg,
    /// The screen between OLD's samples: this many times OLD's largest leave-one-out error
    /// (0: compare there exactly too).
    #[arg(long, default_value_t = golden::SCREEN_FACTOR)]
    pub screen_factor: f64,
    /// Compare the curves only (by default a side without a summary lacks every entry of the
    /// other's, and they show as changed).
    #[arg(long)]
    pub no_summary: bool,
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
    /// Output file (never one of the files read: a directory input's curve.csv and summary.json).
    #[arg(long)]
    pub out: PathBuf,
}

/// The files an input names: itself, or for a directory its curve.csv and summary.json.
fn input_files(path: &Path) -> Vec<PathBuf> {
    if path.is_dir() { vec![path.join("curve.csv"), path.join("summary.json")] } else { vec![path.to_path_buf()] }
}

/// Refuse an output that is one of the files the inputs name (links followed), before anything
/// is read or written.
fn check_output(key: &str, out: &Path, inputs: &[&Path]) -> Result<()> {
    let files: Vec<PathBuf> = inputs.iter().flat_map(|p| input_files(p)).collect();
    let refs: Vec<&Path> = files.iter().map(PathBuf::as_path).collect();
    fsio::check_not_an_input(key, out, &refs)?;
    Ok(())
}

/// A curve table from a file or an IDT output directory (summary from its summary.json), `what`
/// naming it in errors. Every file read is a regular file of at most
/// [`golden::MAX_TABLE_BYTES`].
fn load(path: &Path, what: &str) -> Result<Table> {
    if !path.is_dir() {
        return Ok(Table::from_file_named(path, what)?);
    }
    let mut table = Table::from_file_named(&path.join("curve.csv"), what)?;
    let summary = path.join("summary.json");
    if summary.exists() {
        let text = fsio::read_text_capped(&summary, golden::MAX_TABLE_BYTES, what)?;
        let source = summary.display().to_string();
        let json = golden::parse_json_strict(&text, &source)?;
        let mut entries = golden::idt_summary_entries_checked(&json).with_context(|| source.clone())?;
        if let Some(name) = json.get("name").and_then(|n| n.as_str()) {
            entries.insert(0, ("title".into(), golden::Value::Text(name.into())));
        }
        table.set_summary(entries);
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

/// The x column: `--x`, else OLD's declared x (NEW must not declare another), else as
/// [`default_x`].
fn pick_x(a: Option<&String>, old: &Table, new: &Table) -> Result<String> {
    if let Some(x) = a {
        return Ok(x.clone());
    }
    if let (Some(o), Some(n)) = (old.declared_x(), new.declared_x())
        && o != n
    {
        bail!("OLD declares x = `{o}`, NEW declares x = `{n}`: give --x");
    }
    Ok(default_x(old))
}

/// The default y: `top_force_n` when either has it (then both must: the comparison says so),
/// else OLD's first column after x.
fn default_ys(old: &Table, new: &Table, x: &str) -> Vec<String> {
    let force = "top_force_n";
    if old.header.iter().chain(&new.header).any(|h| h == force) {
        return vec![force.to_string()];
    }
    old.header.iter().find(|h| *h != x).cloned().into_iter().collect()
}

fn diff(a: &DiffArgs) -> Result<bool> {
    if let Some(svg) = &a.svg {
        check_output("--svg", svg, &[&a.old, &a.new])?;
    }
    let (old, new) = (load(&a.old, "OLD")?, load(&a.new, "NEW")?);
    let x = pick_x(a.x.as_ref(), &old, &new)?;
    let opts = DiffOptions {
        tolerance: Tolerance { abs: a.abs_tol, rel: a.rel_tol },
        summary_rel: a.summary_rel_tol.unwrap_or(a.rel_tol),
        grid: match a.grid {
            GridArg::Old => Grid::Old,
            GridArg::Union => Grid::Union,
        },
        strict_digest: a.strict_digest,
        screen_factor: a.screen_factor,
        summaries: !a.no_summary,
    };
    let d = if a.all {
        golden::diff_all_columns(&old, &new, &x, &opts)?
    } else {
        let ys = if a.y.is_empty() { default_ys(&old, &new, &x) } else { a.y.clone() };
        if ys.is_empty() {
            bail!("OLD ({}) has no column besides x = `{x}`: nothing to compare", old.source);
        }
        golden::diff_tables(&old, &new, &x, &ys, &opts)?
    };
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
    check_output("--out", &a.out, &[&a.input])?;
    let table = load(&a.input, "INPUT")?;
    let x = a.x.clone().unwrap_or_else(|| default_x(&table));
    let title = a.title.clone().unwrap_or_else(|| match table.meta_value("title") {
        Some(golden::Value::Text(t)) => t.clone(),
        _ => a.input.display().to_string(),
    });
    let mut g = GoldenCurve::resample(&table, &x, a.step, &title)?;
    g.summary = table.summary();
    fsio::write_atomic(&a.out, g.to_text().as_bytes())?;
    eprintln!("wrote {} ({} points every {} of {x})", a.out.display(), g.x.len(), hcpdem::error::Num(a.step));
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
