//! The comparison as text a reviewer reads: a few lines per curve and a table of what moved.

use std::fmt::Write as _;

use super::diff::{Check, Checked, CurveDiff, PointDelta, Screen, SummaryDelta, SummaryStatus, TableDiff, Tolerance};
use super::table::{Value, shorten};

/// Width of the `|Δ| along x` strip, characters.
const PROFILE_WIDTH: usize = 60;

/// A number for reading: 5 significant digits, plain between 1e-3 and 1e6, else with an exponent
/// (`1.7e308`, never 309 digits); `∞`, `−∞` and `NaN` as such (a difference can overflow).
pub(crate) fn num(v: f64) -> String {
    let a = v.abs();
    if v.is_nan() {
        "NaN".into()
    } else if v.is_infinite() {
        if v > 0.0 { "∞".into() } else { "−∞".into() }
    } else if v == 0.0 {
        "0".into()
    } else if (1e-3..1e6).contains(&a) {
        let decimals = (4 - a.log10().floor() as i32).max(0) as usize;
        let s = format!("{v:.decimals$}");
        if s.contains('.') { s.trim_end_matches('0').trim_end_matches('.').to_string() } else { s }
    } else {
        let s = format!("{v:.4e}");
        let (mantissa, exponent) = s.split_once('e').unwrap_or((&s, "0"));
        let mantissa =
            if mantissa.contains('.') { mantissa.trim_end_matches('0').trim_end_matches('.') } else { mantissa };
        format!("{mantissa}e{exponent}")
    }
}

/// A tolerance: `0`, or the shortest exponent form (`1e-2`, `5e1`).
fn tol(v: f64) -> String {
    if v == 0.0 { "0".into() } else { format!("{v:e}") }
}

fn signed(v: f64) -> String {
    if v > 0.0 { format!("+{}", num(v)) } else { num(v).replacen('-', "−", 1) }
}

/// `Δ` with its relative size when `old` is not zero: `+6.2 (+0.121%)`.
fn delta_text(old: f64, new: f64) -> String {
    let d = new - old;
    if old != 0.0 { format!("{} ({}%)", signed(d), signed_pct(d / old.abs())) } else { signed(d) }
}

fn signed_pct(r: f64) -> String {
    let p = 100.0 * r;
    let s = if p.abs() >= 1e5 || !p.is_finite() {
        num(p)
    } else if p.abs() >= 0.1 {
        format!("{p:.3}")
    } else {
        format!("{p:.2e}")
    };
    if p > 0.0 { format!("+{s}") } else { s.replacen('-', "−", 1) }
}

fn opt(v: Option<f64>) -> String {
    v.map(num).unwrap_or_else(|| "—".into())
}

/// `|Δ|` along x in one line: `·` where every point agrees, a block whose height is the largest
/// `|Δ|` in that slice against the largest overall, `×` where one curve only covers the slice.
fn profile(points: &[PointDelta]) -> String {
    const BLOCKS: [char; 8] = ['▁', '▂', '▃', '▄', '▅', '▆', '▇', '█'];
    let (lo, hi) = (points[0].x, points[points.len() - 1].x);
    let width = PROFILE_WIDTH.min(points.len());
    let mut cells = vec![(false, false, 0.0f64, false); width]; // (seen, differs, max |Δ|, one-sided)
    for p in points {
        let c = ((super::diff::fraction(lo, hi, p.x) * width as f64) as usize).min(width - 1);
        let cell = &mut cells[c];
        cell.0 = true;
        cell.1 |= p.differs();
        match p.delta() {
            Some(d) if p.differs() => cell.2 = cell.2.max(d.abs()),
            Some(_) => {}
            None => cell.3 = true,
        }
    }
    let top = cells.iter().map(|c| c.2).fold(0.0, f64::max);
    cells
        .iter()
        .map(|&(seen, differs, m, one_sided)| match (seen, differs) {
            (false, _) => ' ',
            (true, false) => '·',
            _ if one_sided && m == 0.0 => '×',
            _ => BLOCKS[(((m / top) * 8.0).ceil() as usize).clamp(1, 8) - 1],
        })
        .collect()
}

/// What one curve's samples were compared with: `exact` with the other's interpolation, the
/// screened ones within the other's screen, the one-sided ones not at all.
fn checked_text(c: Checked, other: &str, screen: &Screen) -> String {
    let mut parts = vec![format!("{} compared exactly", c.exact)];
    if c.screened > 0 {
        parts.push(format!(
            "{} screened within ±{} of {other}'s interpolation ({} × {}, {other}'s largest leave-one-out error{})",
            c.screened,
            num(screen.allowance),
            num(screen.factor),
            num(screen.leave_one_out),
            screen.at_x.map(|x| format!(", at x = {}", num(x))).unwrap_or_default()
        ));
    }
    if c.one_sided > 0 {
        parts.push(format!("{} beyond {other}'s reach", c.one_sided));
    }
    parts.join("; ")
}

fn curve_text(s: &mut String, d: &CurveDiff, default: Tolerance) {
    let _ = writeln!(s);
    if d.tolerance != default {
        let _ = writeln!(
            s,
            "{}: tolerance |new − old| ≤ {} + {}·|old|",
            shorten(&d.y_name),
            tol(d.tolerance.abs),
            tol(d.tolerance.rel)
        );
    }
    if d.same() {
        let _ = writeln!(s, "{} against {}: all {} points agree", shorten(&d.y_name), shorten(&d.x_name), d.compared);
    } else {
        let (y, x) = (shorten(&d.y_name), shorten(&d.x_name));
        let _ = writeln!(s, "{y} against {x}: {} of {} points differ", d.differing, d.compared);
    }
    let _ = writeln!(
        s,
        "  old      {} samples, x {} … {}: {}",
        d.old_samples,
        num(d.old_range.0),
        num(d.old_range.1),
        checked_text(d.old_checked, "NEW", &d.screen_new)
    );
    let _ = writeln!(
        s,
        "  new      {} samples, x {} … {}: {}",
        d.new_samples,
        num(d.new_range.0),
        num(d.new_range.1),
        checked_text(d.new_checked, "OLD", &d.screen_old)
    );
    let largest = |l: &super::diff::Largest| {
        let (o, n) = (l.at.old.unwrap_or(0.0), l.at.new.unwrap_or(0.0));
        format!(
            "|Δ| = {} at x = {}: old {}, new {} (allowed {})",
            num(l.abs_delta),
            num(l.at.x),
            num(o),
            num(n),
            num(l.at.allowed)
        )
    };
    if d.same() {
        let _ = writeln!(
            s,
            "  largest  {}",
            d.largest.as_ref().map_or_else(|| "|Δ| = 0 at every point compared exactly".into(), largest)
        );
        if let Some(l) = &d.largest_screened {
            let _ = writeln!(s, "  screened {}", largest(l));
        }
        return;
    }
    if let Some(p) = d.first_parting {
        let since = p.last_agreeing_x.map(|x| format!(" (last agreeing x = {})", num(x))).unwrap_or_default();
        let how = match p.at.check {
            Check::Screened => ", screened",
            _ => "",
        };
        let values = match (p.at.old, p.at.new) {
            (Some(o), Some(n)) => {
                format!("old {}, new {}, Δ {} (allowed {}{how})", num(o), num(n), delta_text(o, n), num(p.at.allowed))
            }
            (o, n) => format!("old {}, new {} (one curve only)", opt(o), opt(n)),
        };
        let _ = writeln!(s, "  part at  x = {}{since}: {values}", num(p.at.x));
    }
    let (po, pn) = (d.peak_old, d.peak_new);
    let _ = writeln!(
        s,
        "  peak     old {} at x = {}  →  new {} at x = {}:  Δ {}, Δx {}",
        num(po.y),
        num(po.x),
        num(pn.y),
        num(pn.x),
        delta_text(po.y, pn.y),
        signed(pn.x - po.x)
    );
    if let Some(l) = &d.largest {
        let _ = writeln!(s, "  largest  {}", largest(l));
    }
    if let Some(l) = &d.largest_screened {
        let _ = writeln!(s, "  screened {}", largest(l));
    }
    let (lo, hi) = (d.points[0].x, d.points[d.points.len() - 1].x);
    let _ = writeln!(s, "  |Δ| along x  {} {} {}", num(lo), profile(&d.points), num(hi));
    let _ = writeln!(
        s,
        "  {:>12} {:>12} {:>9} {:>12} {:>12} {:>12}",
        "x from", "x to", "differ", "max |Δ|", "at x", "mean Δ"
    );
    for b in &d.bins {
        let (m, at) = b.max_abs_delta.map(|(m, x)| (num(m), num(x))).unwrap_or(("—".into(), "—".into()));
        let _ = writeln!(
            s,
            "  {:>12} {:>12} {:>9} {:>12} {:>12} {:>12}",
            num(b.x_from),
            num(b.x_to),
            format!("{}/{}", b.differing, b.points),
            m,
            at,
            b.mean_delta.map(signed).unwrap_or_else(|| "—".into())
        );
    }
}

fn value_text(v: &Option<Value>) -> String {
    match v {
        Some(Value::Number(x)) => num(*x),
        Some(Value::Text(t)) => shorten(t),
        None => "(absent)".into(),
    }
}

fn summary_text(s: &mut String, rows: &[SummaryDelta], note: Option<&str>) {
    if rows.is_empty() && note.is_none() {
        return;
    }
    let _ = writeln!(s);
    if let Some(note) = note {
        let _ = writeln!(s, "summary: {note}");
    }
    if rows.is_empty() {
        return;
    }
    let shown: Vec<&SummaryDelta> = rows.iter().filter(|r| r.status != SummaryStatus::Same).collect();
    if shown.is_empty() {
        let _ = writeln!(s, "summary: all {} entries equal at the stored precision", rows.len());
        return;
    }
    let _ = writeln!(s, "summary: {} of {} entries differ", shown.len(), rows.len());
    let w = shown.iter().map(|r| shorten(&r.key).chars().count()).max().unwrap_or(3).max(3);
    let _ = writeln!(s, "  {:<w$} {:>18} {:>18}  {:<24} verdict", "key", "old", "new", "Δ");
    for r in shown {
        let delta = match (&r.old, &r.new) {
            (Some(Value::Number(o)), Some(Value::Number(n))) => delta_text(*o, *n),
            _ => String::new(),
        };
        let verdict = match r.status {
            SummaryStatus::Same => "same",
            SummaryStatus::Within => "within tolerance",
            SummaryStatus::Changed if r.old.is_none() || r.new.is_none() => "CHANGED (one side only)",
            SummaryStatus::Changed => "CHANGED",
            SummaryStatus::DigestChanged => "state not bit-identical (reported only)",
        };
        let _ = writeln!(
            s,
            "  {:<w$} {:>18} {:>18}  {:<24} {verdict}",
            shorten(&r.key),
            value_text(&r.old),
            value_text(&r.new),
            delta
        );
    }
    let same = rows.iter().filter(|r| r.status == SummaryStatus::Same).count();
    if same > 0 {
        let _ = writeln!(s, "  ({same} other entries equal at the stored precision)");
    }
}

impl TableDiff {
    /// The comparison as text: the verdict, then per curve how each curve's samples were
    /// compared, where the curves part, their peaks before and after, the largest change and a
    /// ten-row table of where the points moved, then the summary entries that differ.
    pub fn text(&self) -> String {
        let mut s = String::new();
        let bad_curves = self.curves.iter().filter(|c| !c.same()).count();
        let bad_summary = self.summary.iter().filter(|r| r.fails()).count();
        let one_sided = self.columns_only_in_old.len() + self.columns_only_in_new.len();
        let screened: usize = self.curves.iter().map(|c| c.old_checked.screened + c.new_checked.screened).sum();
        let verdict = if self.same {
            let mut v = "SAME within tolerance".to_string();
            if screened > 0 {
                let _ = write!(v, "; {screened} samples only screened (where the other curve holds no value)");
            }
            if !self.summary_compared {
                let _ = write!(v, "; summary {}", self.summary_note.as_deref().unwrap_or("not compared"));
            }
            v
        } else {
            let mut v = format!(
                "DIFFERENT: {bad_curves} of {} curves, {bad_summary} summary entries beyond tolerance",
                self.curves.len()
            );
            if one_sided > 0 {
                let _ = write!(v, ", {one_sided} columns in one table only");
            }
            v
        };
        let _ = writeln!(s, "golden diff: {verdict}");
        let _ = writeln!(s, "  old  {}", self.old);
        let _ = writeln!(s, "  new  {}", self.new);
        let t = self.options.tolerance;
        let _ = writeln!(
            s,
            "  tolerance  |new − old| ≤ {} + {}·|old| per point beyond both sides' stored precision; summary numbers {} relative",
            tol(t.abs),
            tol(t.rel),
            tol(self.options.summary_rel)
        );
        for (side, cols) in [("OLD", &self.columns_only_in_old), ("NEW", &self.columns_only_in_new)] {
            if !cols.is_empty() {
                let shown: Vec<String> = cols.iter().take(20).map(|c| shorten(c)).collect();
                let more = if cols.len() > 20 { format!(", … ({} in all)", cols.len()) } else { String::new() };
                let _ = writeln!(s, "  columns only in {side}: {}{more}", shown.join(", "));
            }
        }
        for c in &self.curves {
            curve_text(&mut s, c, t);
        }
        let note = if self.summary_compared { self.summary_note.as_deref() } else { None };
        summary_text(&mut s, &self.summary, note);
        s
    }
}

/// A line diff of two text files for a reviewer: each changed line, and for CSV lines the fields
/// that changed with their relative change; at most `max_lines` changed lines, then a count.
pub fn text_diff(old: &str, new: &str, max_lines: usize) -> String {
    let (a, b): (Vec<&str>, Vec<&str>) = (old.lines().collect(), new.lines().collect());
    let mut s = String::new();
    let mut changed = 0;
    for k in 0..a.len().max(b.len()) {
        let (la, lb) = (a.get(k).copied(), b.get(k).copied());
        if la == lb {
            continue;
        }
        changed += 1;
        if changed > max_lines {
            continue;
        }
        let _ = writeln!(s, "line {}:", k + 1);
        let _ = writeln!(s, "  old  {}", la.unwrap_or("(none)"));
        let _ = writeln!(s, "  new  {}", lb.unwrap_or("(none)"));
        if let (Some(la), Some(lb)) = (la, lb) {
            let fields = field_changes(la, lb);
            if !fields.is_empty() {
                let _ = writeln!(s, "       {fields}");
            }
        }
    }
    if changed > max_lines {
        let _ = writeln!(s, "… and {} more changed lines", changed - max_lines);
    }
    if a.len() != b.len() {
        let _ = writeln!(s, "line count: old {}, new {}", a.len(), b.len());
    }
    s
}

/// `field 3: 1.2 → 1.3 (+8.33%)` for every numeric field of two CSV lines that changed.
fn field_changes(a: &str, b: &str) -> String {
    let (fa, fb): (Vec<&str>, Vec<&str>) = (a.split(',').collect(), b.split(',').collect());
    if fa.len() != fb.len() || fa.len() < 2 {
        return String::new();
    }
    let mut out = Vec::new();
    for (k, (x, y)) in fa.iter().zip(&fb).enumerate() {
        if x == y {
            continue;
        }
        match (x.trim().parse::<f64>(), y.trim().parse::<f64>()) {
            (Ok(o), Ok(n)) => out.push(format!("field {}: Δ {}", k + 1, delta_text(o, n))),
            _ => out.push(format!("field {}: {x} → {y}", k + 1)),
        }
    }
    out.join("; ")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_read_well() {
        assert_eq!(num(13363.45151), "13363");
        assert_eq!(num(0.0034006145), "0.0034006");
        assert_eq!(num(1.5), "1.5");
        assert_eq!(num(2.0e-6), "2e-6");
        assert_eq!(num(-1.2345678e7), "-1.2346e7");
        assert_eq!(num(-73.34), "-73.34");
        assert_eq!(signed(-73.34), "−73.34");
        assert_eq!(delta_text(100.0, 101.0), "+1 (+1.000%)");
    }

    #[test]
    fn text_diff_names_the_changed_field() {
        let d = text_diff("# h\na,1.0,2.0\nb,3,4\n", "# h\na,1.0,2.2\nb,3,4\n", 10);
        assert!(d.contains("line 2:"), "{d}");
        assert!(d.contains("field 3: Δ +0.2 (+10.000%)"), "{d}");
        assert!(!d.contains("line 3"), "{d}");
        let many: String = (0..30).map(|k| format!("{k}\n")).collect();
        let d = text_diff(&many, &many.replace('1', "7"), 3);
        assert!(d.contains("… and"), "{d}");
    }
}
