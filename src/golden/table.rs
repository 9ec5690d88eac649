//! CSV tables with a commented summary, and the golden-curve file written from one.

use std::collections::BTreeMap;
use std::path::Path;

use serde::Serialize;

use super::curve::{Curve, Interp, fixed_grid, is_count};
use super::number::{Rounding, Written, parse_written};
use crate::error::{Error, Result, check_positive};

/// Significant digits of every number in a golden file.
pub const SIGNIFICANT_DIGITS: usize = 9;

/// First line of a golden-curve file.
pub const FORMAT_LINE: &str = "# hcpdem golden curve, format 1";

/// Summary keys that describe the file rather than the run; they are shown, never compared.
pub const LAYOUT_KEYS: [&str; 3] = ["title", "x", "step"];

/// The largest curve file `golden diff` and `golden resample` read: 256 MiB
/// (a 10⁵-sample IDT curve is about 8 MiB; the default cap of other inputs is
/// [`crate::fsio::MAX_INPUT_BYTES`]).
pub const MAX_TABLE_BYTES: u64 = 256 << 20;

/// A summary value: a number or a text (written in double quotes).
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(untagged)]
pub enum Value {
    /// A finite number.
    Number(f64),
    /// A text, e.g. a digest or a break mode.
    Text(String),
}

impl Value {
    /// The value as written in a golden file.
    pub fn to_file_text(&self) -> String {
        match self {
            Value::Number(v) => format_number(*v),
            Value::Text(t) => format!("\"{t}\""),
        }
    }
}

impl std::fmt::Display for Value {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Value::Number(v) => write!(f, "{}", format_number(*v)),
            Value::Text(t) => write!(f, "{t}"),
        }
    }
}

/// A number at [`SIGNIFICANT_DIGITS`] significant digits (`{:.8e}`); an integer of magnitude
/// below 2^53 as an integer.
pub fn format_number(v: f64) -> String {
    if v.fract() == 0.0 && v.abs() < 9.007_199_254_740_992e15 {
        format!("{}", v as i64)
    } else {
        format!("{:.*e}", SIGNIFICANT_DIGITS - 1, v)
    }
}

/// A summary entry with the rounding bound its text gives it (0 for exact values and texts).
#[derive(Debug, Clone, PartialEq)]
pub struct Entry {
    /// Key.
    pub key: String,
    /// Value.
    pub value: Value,
    /// Rounding bound of a number, in its unit (see [`crate::golden`]'s "Stored precision").
    pub bound: f64,
}

/// A CSV table: the `# key = value` summary, the header and the cells (numbers are parsed when a
/// column is asked for, so an error names the column, the line and the cell).
///
/// Refused when parsing: a header column without a name or named twice, a summary key given
/// twice, a row whose cell count is not the header's.
#[derive(Debug, Clone, PartialEq)]
pub struct Table {
    /// Where the table came from (a path, or a name), for messages.
    pub source: String,
    /// The summary, in file order.
    pub meta: Vec<(String, Value)>,
    /// Column names.
    pub header: Vec<String>,
    /// The text the cells are slices of.
    text: String,
    /// `(start, length)` of every cell in `text`, row after row.
    cells: Vec<(u32, u32)>,
    /// Line number of every row.
    lines: Vec<u32>,
    /// The rounding bound of each summary number as parsed: `(key, value, bound)`; an entry of
    /// `meta` not found here (set by a caller) is exact.
    meta_bounds: Vec<(String, f64, f64)>,
    /// The table has a summary (a `# key = value` line other than the layout keys, or one set
    /// with [`Table::set_summary`]), possibly empty.
    has_summary: bool,
}

impl Table {
    /// Parse CSV text: `#` lines are comments (`# key = value` ones the summary), blank lines are
    /// skipped, the first other line is the header. Cells are comma-separated without quoting.
    pub fn parse(text: &str, source: &str) -> Result<Table> {
        Table::parse_owned(text.to_string(), source)
    }

    fn parse_owned(text: String, source: &str) -> Result<Table> {
        let bad = |line: usize, what: String| Error::Invalid(format!("{source}: line {line}: {what}"));
        if text.len() > u32::MAX as usize {
            return Err(Error::Invalid(format!("{source}: more than 4 GiB of text")));
        }
        let mut meta = Vec::new();
        let mut meta_written: Vec<(usize, Written)> = Vec::new();
        let mut meta_lines: BTreeMap<String, usize> = BTreeMap::new();
        let mut header: Option<Vec<String>> = None;
        let (mut cells, mut lines) = (Vec::new(), Vec::new());
        let mut offset = 0usize;
        for (k, raw) in text.split('\n').enumerate() {
            let start = offset;
            offset += raw.len() + 1;
            let line = raw.trim();
            if line.is_empty() {
                continue;
            }
            if let Some(comment) = line.strip_prefix('#') {
                if let Some((key, value)) = comment.split_once('=') {
                    let key = key.trim();
                    if !key.is_empty() && !key.contains(char::is_whitespace) {
                        if let Some(first) = meta_lines.insert(key.to_string(), k + 1) {
                            return Err(bad(
                                k + 1,
                                format!(
                                    "summary key `{}` given twice (first on line {first}); give each key once",
                                    shorten(key)
                                ),
                            ));
                        }
                        let value = value.trim();
                        let parsed = parse_value(value).map_err(|e| bad(k + 1, e))?;
                        if let (Value::Number(_), Some(w)) = (&parsed, parse_written(value)) {
                            meta_written.push((meta.len(), w));
                        }
                        meta.push((key.to_string(), parsed));
                    }
                }
                continue;
            }
            // cell boundaries within the raw line, each cell trimmed of blanks and quotes
            let lead = raw.len() - raw.trim_start().len();
            let mut row = Vec::new();
            let mut at = start + lead;
            for piece in line.split(',') {
                let body = piece.trim_start();
                let unquoted = body.trim_start_matches('"');
                let cell = piece.trim().trim_matches('"');
                let cell_start = at + (piece.len() - unquoted.len());
                row.push((cell_start as u32, cell.len() as u32));
                at += piece.len() + 1;
            }
            match &header {
                None => {
                    let names: Vec<String> = row.iter().map(|&(s, l)| slice(&text, s, l).to_string()).collect();
                    check_header(&names).map_err(|e| bad(k + 1, e))?;
                    header = Some(names);
                }
                Some(h) if row.len() != h.len() => {
                    return Err(bad(k + 1, format!("{} cells, the header has {}", row.len(), h.len())));
                }
                Some(_) => {
                    cells.extend(row);
                    lines.push((k + 1) as u32);
                }
            }
        }
        let header = header.ok_or_else(|| Error::Invalid(format!("{source}: no header line (only comments)")))?;
        let rounding = Rounding::of(meta_written.iter().map(|(_, w)| w));
        let meta_bounds = meta_written.iter().map(|(i, w)| (meta[*i].0.clone(), w.value, rounding.bound(w))).collect();
        let has_summary = meta.iter().any(|(k, _)| !LAYOUT_KEYS.contains(&k.as_str()));
        Ok(Table { source: source.to_string(), meta, header, text, cells, lines, meta_bounds, has_summary })
    }

    /// Read and parse a file: a regular file of at most [`MAX_TABLE_BYTES`] (a device, a FIFO or
    /// a larger file is refused before it is read).
    pub fn from_file(path: &Path) -> Result<Table> {
        Table::from_file_named(path, "curve")
    }

    /// [`Table::from_file`], the file named `what` in errors (`OLD`, `NEW`, `INPUT`).
    pub fn from_file_named(path: &Path, what: &str) -> Result<Table> {
        let text = crate::fsio::read_text_capped(path, MAX_TABLE_BYTES, what)?;
        // the cell index takes 8 bytes a cell: check that the machine has the memory first
        let cells = text.bytes().filter(|&b| b == b',' || b == b'\n').count() as u64 + 1;
        crate::budget::check_memory(
            &format!("reading {}", path.display()),
            (text.len() as u64).saturating_add(cells.saturating_mul(8)),
            &format!("the size of {what}"),
        )?;
        Table::parse_owned(text, &path.display().to_string())
    }

    /// Number of data rows.
    pub fn len(&self) -> usize {
        self.lines.len()
    }

    /// True without data rows.
    pub fn is_empty(&self) -> bool {
        self.lines.is_empty()
    }

    /// Index of column `name`, or an error listing the columns there are.
    pub fn index_of(&self, name: &str) -> Result<usize> {
        self.header.iter().position(|h| h == name).ok_or_else(|| {
            let mut shown: Vec<String> = self.header.iter().take(20).map(|h| shorten(h)).collect();
            if self.header.len() > 20 {
                shown.push(format!("… ({} columns)", self.header.len()));
            }
            Error::Invalid(format!("{}: no column `{}`; columns are {}", self.source, shorten(name), shown.join(", ")))
        })
    }

    /// The cell text of row `r`, column `c`.
    fn cell(&self, r: usize, c: usize) -> &str {
        let (s, l) = self.cells[r * self.header.len() + c];
        slice(&self.text, s, l)
    }

    fn written_column(&self, c: usize) -> Result<Vec<Written>> {
        let name = &self.header[c];
        (0..self.len())
            .map(|r| {
                parse_written(self.cell(r, c)).ok_or_else(|| {
                    Error::Invalid(format!(
                        "{}: line {}: column `{name}`: `{}` is not a finite number",
                        self.source,
                        self.lines[r],
                        shorten(self.cell(r, c))
                    ))
                })
            })
            .collect()
    }

    /// Column `name` as numbers; a cell that is not a finite number is an error naming it.
    pub fn column(&self, name: &str) -> Result<Vec<f64>> {
        Ok(self.written_column(self.index_of(name)?)?.iter().map(|w| w.value).collect())
    }

    /// Column `name` as numbers and the rounding bound of each (half a unit in its last stored
    /// digit, by the rules of [`crate::golden`]'s "Stored precision").
    pub fn column_with_bounds(&self, name: &str) -> Result<(Vec<f64>, Vec<f64>)> {
        self.column_at(self.index_of(name)?)
    }

    fn column_at(&self, c: usize) -> Result<(Vec<f64>, Vec<f64>)> {
        let written = self.written_column(c)?;
        let rounding = Rounding::of(written.iter());
        Ok(written.iter().map(|w| (w.value, rounding.bound(w))).unzip())
    }

    /// The curve `y(x)` of two columns (x must not decrease; see [`Curve::new`]).
    pub fn curve(&self, x: &str, y: &str) -> Result<Curve> {
        Curve::new(x, y, self.column(x)?, self.column(y)?).map_err(|e| Error::Invalid(format!("{}: {e}", self.source)))
    }

    /// The curve `y(x)` with the rounding bounds of its numbers and, for a golden file's declared
    /// x on its declared grid, the step: such x values are `k·step` exactly (bound 0), and the
    /// curve reaches one step past its ends (see [`Curve::declared_step`]).
    pub fn curve_with_bounds(&self, x: &str, y: &str) -> Result<Curve> {
        let (xc, yc) = (self.index_of(x)?, self.index_of(y)?);
        self.curve_at(xc, yc)
    }

    pub(crate) fn curve_at(&self, xc: usize, yc: usize) -> Result<Curve> {
        let (x_name, y_name) = (&self.header[xc], &self.header[yc]);
        let (mut xs, mut xb) = self.column_at(xc)?;
        let (ys, yb) = self.column_at(yc)?;
        let step = self.grid_step(x_name, &xs, &xb);
        if let Some(step) = step {
            for (x, b) in xs.iter_mut().zip(xb.iter_mut()) {
                *x = (*x / step).round() * step;
                *b = 0.0;
            }
        }
        let mut c = Curve::new(x_name, y_name, xs, ys)
            .and_then(|c| c.with_bounds(xb, yb))
            .map_err(|e| Error::Invalid(format!("{}: {e}", self.source)))?;
        c.declared_step = step;
        Ok(c)
    }

    /// The declared step when `x_name` is the declared x and every value is `k·step` within its
    /// rounding (a golden file's grid).
    fn grid_step(&self, x_name: &str, xs: &[f64], xb: &[f64]) -> Option<f64> {
        if self.declared_x() != Some(x_name) {
            return None;
        }
        let Some(Value::Number(step)) = self.meta_value("step") else { return None };
        let step = *step;
        let on_grid = |(x, b): (&f64, &f64)| {
            let k = (x / step).round();
            k.abs() < 9e15 && (x - k * step).abs() <= b + 4.0 * f64::EPSILON * x.abs()
        };
        (step.is_finite() && step > 0.0 && xs.iter().zip(xb).all(on_grid)).then_some(step)
    }

    /// Every column as a curve against column `x` (the source's order), for a resampling: one
    /// lookup per column.
    fn curves_against(&self, x: &str) -> Result<Vec<Curve>> {
        let xc = self.index_of(x)?;
        let xs = self.column_at(xc)?.0;
        (0..self.header.len())
            .filter(|&c| c != xc)
            .map(|c| {
                Curve::new(x, &self.header[c], xs.clone(), self.column_at(c)?.0)
                    .map_err(|e| Error::Invalid(format!("{}: {e}", self.source)))
            })
            .collect()
    }

    /// The summary value of `key`.
    pub fn meta_value(&self, key: &str) -> Option<&Value> {
        self.meta.iter().find(|(k, _)| k == key).map(|(_, v)| v)
    }

    /// The summary without the [`LAYOUT_KEYS`].
    pub fn summary(&self) -> Vec<(String, Value)> {
        self.meta.iter().filter(|(k, _)| !LAYOUT_KEYS.contains(&k.as_str())).cloned().collect()
    }

    /// [`Table::summary`] with each number's rounding bound (0 for an entry set by a caller, e.g.
    /// read from a `summary.json`, whose numbers are exact).
    pub fn summary_entries(&self) -> Vec<Entry> {
        self.summary()
            .into_iter()
            .map(|(key, value)| {
                let bound = match &value {
                    Value::Number(v) => self
                        .meta_bounds
                        .iter()
                        .find(|(k, parsed, _)| *k == key && parsed.to_bits() == v.to_bits())
                        .map_or(0.0, |(_, _, b)| *b),
                    Value::Text(_) => 0.0,
                };
                Entry { key, value, bound }
            })
            .collect()
    }

    /// True when the table has a summary, possibly empty: a `# key = value` line other than the
    /// layout keys, or one set with [`Table::set_summary`] (a run directory's `summary.json`).
    pub fn has_summary(&self) -> bool {
        self.has_summary || !self.summary().is_empty()
    }

    /// Replace the summary with exact `entries` (numbers read from JSON: bound 0) and mark the
    /// table as having one even when `entries` is empty. Layout keys already there (`title`, `x`,
    /// `step`) are kept unless `entries` gives them.
    pub fn set_summary(&mut self, entries: Vec<(String, Value)>) {
        let mut meta: Vec<(String, Value)> = self
            .meta
            .iter()
            .filter(|(k, _)| LAYOUT_KEYS.contains(&k.as_str()) && !entries.iter().any(|(e, _)| e == k))
            .cloned()
            .collect();
        meta.extend(entries);
        self.meta = meta;
        self.meta_bounds.clear();
        self.has_summary = true;
    }

    /// The x column a golden file declares (`# x = "…"`), if any.
    pub fn declared_x(&self) -> Option<&str> {
        match self.meta_value("x") {
            Some(Value::Text(t)) => Some(t),
            _ => None,
        }
    }
}

/// A user's text quoted in a message: at most 24 characters (any number `f64` can hold fits), then
/// `…` and the length.
pub(crate) fn shorten(text: &str) -> String {
    let n = text.chars().count();
    if n <= 24 {
        text.to_string()
    } else {
        format!("{}… ({n} characters)", text.chars().take(24).collect::<String>())
    }
}

fn slice(text: &str, start: u32, len: u32) -> &str {
    &text[start as usize..(start + len) as usize]
}

/// A header must name every column, each once.
fn check_header(names: &[String]) -> std::result::Result<(), String> {
    let mut seen: BTreeMap<&str, usize> = BTreeMap::new();
    for (k, name) in names.iter().enumerate() {
        if name.is_empty() {
            return Err(format!("header column {} has no name", k + 1));
        }
        if let Some(first) = seen.insert(name, k + 1) {
            return Err(format!(
                "column `{}` appears twice in the header (columns {first} and {})",
                shorten(name),
                k + 1
            ));
        }
    }
    Ok(())
}

fn parse_value(text: &str) -> std::result::Result<Value, String> {
    if let Some(inner) = text.strip_prefix('"') {
        return match inner.strip_suffix('"') {
            Some(t) => Ok(Value::Text(t.to_string())),
            None => Err(format!("unterminated text value {}", shorten(text))),
        };
    }
    match text.parse::<f64>() {
        Ok(v) if v.is_finite() => Ok(Value::Number(v)),
        _ => Ok(Value::Text(text.to_string())),
    }
}

/// A golden curve: every column of a table resampled at `x = k·step` (see the module doc), with a
/// summary.
#[derive(Debug, Clone, PartialEq)]
pub struct GoldenCurve {
    /// What the curve is (written as the `title` key).
    pub title: String,
    /// The x column.
    pub x_name: String,
    /// Grid step, in the unit of x.
    pub step: f64,
    /// The other columns, in the source's order.
    pub columns: Vec<String>,
    /// The grid.
    pub x: Vec<f64>,
    /// `values[c][k]`: column `c` at `x[k]`.
    pub values: Vec<Vec<f64>>,
    /// Summary entries (numbers and texts), in order.
    pub summary: Vec<(String, Value)>,
}

impl GoldenCurve {
    /// Resample every column of `table` against `x_name` at `x = k·step`; the summary starts
    /// empty. Errors name a bad step, a missing column or a decreasing x.
    pub fn resample(table: &Table, x_name: &str, step: f64, title: &str) -> Result<GoldenCurve> {
        check_positive("step", step)?;
        let curves = table.curves_against(x_name)?;
        let probe = match curves.first() {
            Some(c) => c.clone(),
            None => table.curve(x_name, x_name)?,
        };
        let (lo, hi) = probe.x_range();
        let x = fixed_grid(lo, hi, step)?;
        let mut values = Vec::with_capacity(curves.len());
        for curve in &curves {
            let interp = if is_count(&curve.y) { Interp::Previous } else { Interp::Linear };
            values.push(curve.resample(&x, interp).into_iter().map(|v| v.unwrap_or(f64::NAN)).collect());
        }
        Ok(GoldenCurve {
            title: title.to_string(),
            x_name: x_name.to_string(),
            step,
            columns: curves.iter().map(|c| c.y_name.clone()).collect(),
            x,
            values,
            summary: vec![],
        })
    }

    /// The file text (module doc).
    pub fn to_text(&self) -> String {
        let mut s = String::new();
        s.push_str(FORMAT_LINE);
        s.push('\n');
        s.push_str(
            "# Resampled at x = k·step (linear interpolation; integer columns step-wise), 9 significant digits.\n",
        );
        s.push_str("# Compare with `hcpdem golden diff OLD NEW`; accept with HCPDEM_BLESS=1 cargo test --release.\n");
        let layout = [
            ("title".to_string(), Value::Text(self.title.clone())),
            ("x".to_string(), Value::Text(self.x_name.clone())),
            ("step".to_string(), Value::Number(self.step)),
        ];
        for (k, v) in layout.iter().chain(&self.summary) {
            s.push_str(&format!("# {k} = {}\n", v.to_file_text()));
        }
        s.push_str(&self.x_name);
        for c in &self.columns {
            s.push(',');
            s.push_str(c);
        }
        s.push('\n');
        for (k, x) in self.x.iter().enumerate() {
            s.push_str(&format_number_fixed(*x));
            for col in &self.values {
                s.push(',');
                s.push_str(&format_number(col[k]));
            }
            s.push('\n');
        }
        s
    }
}

/// x values always in exponent form (a grid value that happens to be an integer stays aligned).
fn format_number_fixed(v: f64) -> String {
    format!("{:.*e}", SIGNIFICANT_DIGITS - 1, v)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parse_reads_meta_header_and_rows() {
        let t = Table::parse("# a = 1.5\n# d = \"00ff\"\n# plain comment\nx,y\n0,1\n1,2\n", "t").unwrap();
        assert_eq!(t.meta, vec![("a".into(), Value::Number(1.5)), ("d".into(), Value::Text("00ff".into()))]);
        assert_eq!(t.header, vec!["x", "y"]);
        assert_eq!(t.column("y").unwrap(), vec![1.0, 2.0]);
        assert!(t.has_summary());
        let plain = Table::parse(" x , \"y\" \r\n 0 , \" 1 \"\r\n", "p").unwrap();
        assert_eq!(plain.header, vec!["x", "y"]);
        assert_eq!(plain.column("y").unwrap_err().to_string(), "p: line 2: column `y`: ` 1 ` is not a finite number");
        assert!(!plain.has_summary());
    }

    #[test]
    fn errors_name_the_column_and_line() {
        let t = Table::parse("x,y\n0,1\n1,abc\n", "f.csv").unwrap();
        let e = t.column("y").unwrap_err().to_string();
        assert!(e.contains("f.csv: line 3: column `y`: `abc`"), "{e}");
        let e = t.column("z").unwrap_err().to_string();
        assert!(e.contains("no column `z`; columns are x, y"), "{e}");
        let e = Table::parse("x,y\n0\n", "g").unwrap_err().to_string();
        assert!(e.contains("g: line 2: 1 cells, the header has 2"), "{e}");
    }

    #[test]
    fn duplicates_are_refused() {
        let e = Table::parse("x,y,x\n0,1,2\n", "d").unwrap_err().to_string();
        assert_eq!(e, "d: line 1: column `x` appears twice in the header (columns 1 and 3)");
        let e = Table::parse("x,,y\n", "d").unwrap_err().to_string();
        assert!(e.contains("header column 2 has no name"), "{e}");
        let e = Table::parse("# peak = 1\n# peak = 2\nx,y\n", "d").unwrap_err().to_string();
        assert!(e.contains("line 2: summary key `peak` given twice (first on line 1)"), "{e}");
    }

    #[test]
    fn bounds_come_from_the_text() {
        let t = Table::parse("# p = 1.50000000e3\n# n = 7\nx,y,n\n1.0,1.48331588e2,3\n2.5,0,4\n", "b").unwrap();
        assert_eq!(t.column_with_bounds("y").unwrap(), (vec![148.331588, 0.0], vec![5e-7, 0.0]));
        assert_eq!(t.column_with_bounds("x").unwrap().1, vec![0.05, 0.05]);
        assert_eq!(t.column_with_bounds("n").unwrap().1, vec![0.0, 0.0]);
        let s = t.summary_entries();
        // the integer 7 in a file whose summary numbers have 9 digits: 7.00000000
        assert_eq!((s[0].bound, s[1].bound), (5e-6, 5e-9));
    }

    #[test]
    fn a_golden_grid_is_exact() {
        let t =
            Table::parse("# x = \"d\"\n# step = 1.00000000e-5\nd,f\n1.00000000e-5,1\n3.00000000e-5,2\n", "g").unwrap();
        let c = t.curve_with_bounds("d", "f").unwrap();
        assert_eq!(c.x, vec![1e-5, 3.0 * 1e-5]);
        assert_eq!(c.x_bound, vec![0.0, 0.0]);
        assert_eq!(c.declared_step, Some(1e-5));
        // off the grid: the text's own rounding
        let t = Table::parse("# x = \"d\"\n# step = 1.00000000e-5\nd,f\n1.5e-5,1\n", "g").unwrap();
        let c = t.curve_with_bounds("d", "f").unwrap();
        assert_eq!((c.x_bound[0], c.declared_step), (5e-7, None));
    }

    #[test]
    fn golden_text_round_trips_at_nine_digits() {
        let t = Table::parse("x,y,n\n0,0,0\n0.3,3.000000001,1\n1,10,2\n", "t").unwrap();
        let mut g = GoldenCurve::resample(&t, "x", 0.25, "test").unwrap();
        g.summary.push(("peak".into(), Value::Number(10.0)));
        let text = g.to_text();
        let back = Table::parse(&text, "back").unwrap();
        assert_eq!(back.declared_x(), Some("x"));
        assert_eq!(back.column("x").unwrap(), vec![0.0, 0.25, 0.5, 0.75, 1.0]);
        // y linear between (0.3, 3.000000001) and (1, 10): at 0.5, 3.000000001 + 0.2/0.7·(7 − 1e-9)
        let y = back.column("y").unwrap();
        let want = 3.000000001 + 0.2 / 0.7 * (10.0 - 3.000000001);
        assert!((y[2] - want).abs() <= 5e-9 * want, "{} vs {want}", y[2]);
        // the count column is a step function: the last sample at or before x
        assert_eq!(back.column("n").unwrap(), vec![0.0, 0.0, 1.0, 1.0, 2.0]);
        assert_eq!(back.summary(), vec![("peak".into(), Value::Number(10.0))]);
    }
}
