//! Golden curves and their review: reading curves from CSV ([`Table`], [`Curve`]), resampling them
//! at fixed x and fixed precision into a golden file ([`GoldenCurve`], [`idt_golden`]), comparing
//! two curves within tolerances ([`diff_tables`]) and showing the result to a reviewer: a compact
//! text diff ([`TableDiff::text`]), an overlay SVG ([`overlay_svg`]) and, for golden files that
//! are plain text, a field-by-field line diff ([`text_diff`]).
//!
//! # The golden-curve file
//!
//! A CSV file whose first lines are comments. `# key = value` lines are the summary (numbers, or
//! text in double quotes); the first line that is not a comment is the header; then one row per
//! grid point:
//!
//! ```text
//! # hcpdem golden curve, format 1
//! # title = "IDT Mix#1 seed 7 curved strips 50 mm/s"
//! # x = "strip_displacement_m"
//! # step = 1.00000000e-5
//! # peak_force_n = 1.33634515e4
//! # final_state_digest = "9f0c…"
//! strip_displacement_m,time_s,top_force_n,bottom_force_n,tensile_broken,shear_broken
//! 1.00000000e-5,2.00000000e-4,…
//! ```
//!
//! - **Grid**: `x = k·step` for every integer `k` with the point inside the run's x range (no
//!   extrapolation); `k·step` is one product, not a running sum, so the grid is the same bits on
//!   every machine.
//! - **Resampling**: linear interpolation between the two samples around `x`; at a repeated x (a
//!   vertical drop) the later sample wins. Columns whose every value is an integer (bond counts)
//!   are step functions: they take the last sample at or before `x`.
//! - **Precision**: every number at [`SIGNIFICANT_DIGITS`] significant digits (`{:.8e}`), integers
//!   as integers.
//! - **Summary keys** `title`, `x` and `step` describe the file ([`LAYOUT_KEYS`]) and are not
//!   compared; every other key is.
//!
//! # Comparison
//!
//! Two curves are compared on a common grid (the old curve's x values, extended by the new
//! curve's beyond the old range, or the union of both), each evaluated by the same interpolation.
//! A point differs when `|new − old| > abs + rel·|old|` ([`Tolerance`]), or when only one curve
//! covers it — except just past the other curve's end, within that curve's sample spacing
//! there: there its data stop (two codes' grids rarely end at the same x), and the point is not
//! compared. Summary numbers differ when `|new − old| > summary_rel·|old|`; text must match,
//! except keys ending in `digest` (bit-for-bit state digests), which are reported and fail only
//! with [`DiffOptions::strict_digest`].

mod curve;
mod diff;
mod idt;
mod number;
mod overlay;
mod table;
mod text;

pub use self::curve::{Curve, Interp, fixed_grid, round_significant};
pub use self::diff::{
    Bin, Check, Checked, CurveDiff, DiffOptions, Grid, Largest, Parting, Peak, PointDelta, SCREEN_FACTOR, Screen, Side,
    SummaryDelta, SummaryStatus, TableDiff, Tolerance, diff_all_columns, diff_curves, diff_summaries,
    diff_summary_entries, diff_tables, diff_tables_with,
};
pub use self::idt::{idt_golden, idt_summary_entries, idt_summary_entries_checked, parse_json_strict};
pub use self::overlay::overlay_svg;
pub use self::table::{
    Entry, GoldenCurve, LAYOUT_KEYS, MAX_TABLE_BYTES, SIGNIFICANT_DIGITS, Table, Value, format_number,
};
pub use self::text::text_diff;
