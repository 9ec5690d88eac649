//! CSV tables with a commented summary, and the golden-curve file written from one.

use std::path::Path;

use serde::Serialize;

use super::curve::{Curve, Interp, fixed_grid, is_count};
use crate::error::{Error, Result, check_positive};

/// Significant digits of every number in a golden file.
pub const SIGNIFICANT_DIGITS: usize = 9;

/// First line of a golden-curve file.
pub const FORMAT_LINE: &str = "# hcpdem golden curve, format 1";

/// Summary keys that describe the file rather than the run; they are shown, never compared.
pub const LAYOUT_KEYS: [&str; 3] = ["title", "x", "step"];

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

/// A CSV table: the `# key = value` summary, the header and the cells (numbers are parsed when a
/// column is asked for, so an error names the column, the line and the cell).
#[derive(Debug, Clone, PartialEq)]
pub struct Table {
    /// Where the table came from (a path, or a name), for messages.
    pub source: String,
    /// The summary, in file order.
    pub meta: Vec<(String, Value)>,
    /// Column names.
    pub header: Vec<String>,
    rows: Vec<Vec<String>>,
    lines: Vec<usize>,
}

impl Table {
    /// Parse CSV text: `#` lines are comments (`# key = value` ones the summary), blank lines are
    /// skipped, the first other line is the header. Cells are comma-separated without quoting.
    pub fn parse(text: &str, source: &str) -> Result<Table> {
        let bad = |line: usize, what: String| Error::Invalid(format!("{source}: line {line}: {what}"));
        let mut meta = Vec::new();
        let mut header: Option<Vec<String>> = None;
        let (mut rows, mut lines) = (Vec::new(), Vec::new());
        for (k, raw) in text.lines().enumerate() {
            let line = raw.trim();
            if line.is_empty() {
                continue;
            }
            if let Some(comment) = line.strip_prefix('#') {
                if let Some((key, value)) = comment.split_once('=') {
                    let key = key.trim();
                    if !key.is_empty() && !key.contains(char::is_whitespace) {
                        meta.push((key.to_string(), parse_value(value.trim()).map_err(|e| bad(k + 1, e))?));
                    }
                }
                continue;
            }
            let cells: Vec<String> = line.split(',').map(|c| c.trim().trim_matches('"').to_string()).collect();
            match &header {
                None => header = Some(cells),
                Some(h) if cells.len() != h.len() => {
                    return Err(bad(k + 1, format!("{} cells, the header has {}", cells.len(), h.len())));
                }
                Some(_) => {
                    rows.push(cells);
                    lines.push(k + 1);
                }
            }
        }
        let header = header.ok_or_else(|| Error::Invalid(format!("{source}: no header line (only comments)")))?;
        Ok(Table { source: source.to_string(), meta, header, rows, lines })
    }

    /// Read and parse a file.
    pub fn from_file(path: &Path) -> Result<Table> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| Error::Invalid(format!("cannot read {}: {e}", path.display())))?;
        Table::parse(&text, &path.display().to_string())
    }

    /// Number of data rows.
    pub fn len(&self) -> usize {
        self.rows.len()
    }

    /// True without data rows.
    pub fn is_empty(&self) -> bool {
        self.rows.is_empty()
    }

    /// Index of column `name`, or an error listing the columns there are.
    pub fn index_of(&self, name: &str) -> Result<usize> {
        self.header.iter().position(|h| h == name).ok_or_else(|| {
            Error::Invalid(format!("{}: no column `{name}`; columns are {}", self.source, self.header.join(", ")))
        })
    }

    /// Column `name` as numbers; a cell that is not a finite number is an error naming it.
    pub fn column(&self, name: &str) -> Result<Vec<f64>> {
        let c = self.index_of(name)?;
        self.rows
            .iter()
            .zip(&self.lines)
            .map(|(row, line)| match row[c].parse::<f64>() {
                Ok(v) if v.is_finite() => Ok(v),
                _ => Err(Error::Invalid(format!(
                    "{}: line {line}: column `{name}`: `{}` is not a finite number",
                    self.source, row[c]
                ))),
            })
            .collect()
    }

    /// The curve `y(x)` of two columns (x must not decrease; see [`Curve::new`]).
    pub fn curve(&self, x: &str, y: &str) -> Result<Curve> {
        Curve::new(x, y, self.column(x)?, self.column(y)?).map_err(|e| Error::Invalid(format!("{}: {e}", self.source)))
    }

    /// The summary value of `key`.
    pub fn meta_value(&self, key: &str) -> Option<&Value> {
        self.meta.iter().find(|(k, _)| k == key).map(|(_, v)| v)
    }

    /// The summary without the [`LAYOUT_KEYS`].
    pub fn summary(&self) -> Vec<(String, Value)> {
        self.meta.iter().filter(|(k, _)| !LAYOUT_KEYS.contains(&k.as_str())).cloned().collect()
    }

    /// The x column a golden file declares (`# x = "…"`), if any.
    pub fn declared_x(&self) -> Option<&str> {
        match self.meta_value("x") {
            Some(Value::Text(t)) => Some(t),
            _ => None,
        }
    }
}

fn parse_value(text: &str) -> std::result::Result<Value, String> {
    if let Some(inner) = text.strip_prefix('"') {
        return match inner.strip_suffix('"') {
            Some(t) => Ok(Value::Text(t.to_string())),
            None => Err(format!("unterminated text value {text}")),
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
        let x_src = table.column(x_name)?;
        let columns: Vec<String> = table.header.iter().filter(|h| *h != x_name).cloned().collect();
        let first = columns.first().map(String::as_str).unwrap_or(x_name);
        let probe = table.curve(x_name, first)?;
        let (lo, hi) = probe.x_range();
        let x = fixed_grid(lo, hi, step)?;
        let mut values = Vec::with_capacity(columns.len());
        for name in &columns {
            let curve = Curve::new(x_name, name, x_src.clone(), table.column(name)?)?;
            let interp = if is_count(&curve.y) { Interp::Previous } else { Interp::Linear };
            values.push(curve.resample(&x, interp).into_iter().map(|v| v.unwrap_or(f64::NAN)).collect());
        }
        Ok(GoldenCurve {
            title: title.to_string(),
            x_name: x_name.to_string(),
            step,
            columns,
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
