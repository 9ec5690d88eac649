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
//!   as integers. The file does not repeat this in a key: every number's text states its own
//!   precision (below), and a key would change the text of every shipped golden file.
//! - **Summary keys** `title`, `x` and `step` describe the file ([`LAYOUT_KEYS`]) and are not
//!   compared; every other key is.
//! - Refused when read: a header column without a name or named twice, a summary key given twice,
//!   a row whose cell count is not the header's; a file that is not a regular file or is larger
//!   than [`MAX_TABLE_BYTES`] (256 MiB) is not read at all.
//!
//! # Comparison ([`diff_tables`], `hcpdem golden diff OLD NEW`)
//!
//! The review guide with worked examples is `docs/golden-review.md`; this is the method.
//!
//! **Stored precision.** Each number's decimal text bounds the value it was rounded from: half a
//! unit in its last stored digit (the rules, per column, in the `number` module: integer columns
//! are exact, `%.Nf` columns are rounded at their last decimal, any other column holds as many
//! significant digits as its longest non-integer cell — `%g` and shortest forms drop trailing
//! zeros). A golden file's x values on its declared grid are `k·step` exactly. A `summary.json`
//! of a run directory is exact (shortest round-trip numbers). Two values agree when the ranges
//! `value ± bound` of the two sides, plus a few ulps of floating-point slack for the
//! interpolation, come within the tolerance ([`Tolerance`]: `abs + rel·|old|`, by default 0).
//!
//! **Every sample, both directions.** Each sample of OLD is compared with NEW's linear
//! interpolation at its x (step-wise for count columns), and each sample of NEW with OLD's. The
//! rounding of x is carried into y: the other curve is evaluated over the window of abscissae
//! the sample's x may stand for (its own bound, widened to a fixed point by the bounds of the
//! other curve's samples there), so a sample at a vertical drop, or at a steep rise, is compared
//! with every value the other curve takes in that window. With exact x, the samples of a
//! vertical drop are matched rank by rank (its first with the other's left limit, its last with
//! its value). A sample both curves have is reported once, the weaker of its two checks.
//!
//! **Where OLD holds no value.** A golden file resampled every 10 µm says nothing about what the
//! run did between its grid points: a bit-identical re-run's 1 µm samples stray from the
//! golden's linear interpolation by up to 1,750 N (`golden diff golden/idt/ci_mix2_seed7.csv
//! RUN --all`: a dip of `bottom_force_n` that lasts 2 µm at 1.19 mm, invisible at 10 µm). So
//! under [`Grid::Old`] (the default) NEW's samples between OLD's samples, and NEW's samples past
//! OLD's ends within its reach (a golden file's step, else its end spacing; extrapolated along
//! the end segment), are *screened*: compared with OLD's interpolation widened by
//! [`DiffOptions::screen_factor`] (16) × OLD's largest leave-one-out error (how far one of its own
//! samples lies from the line through its two neighbours; for a count column, its largest jump).
//! The verdict line counts the screened samples, and each curve's report states the screen's
//! width and where it comes from. [`Grid::Union`] (or a screen factor of 0) compares those
//! samples exactly: for two curves that resolve each other. Samples beyond the other curve's
//! reach are differences (a longer or shorter run).
//!
//! **Why a re-run cannot fail.** OLD's samples are compared with NEW's interpolation by the rule
//! the golden was resampled with, at the same x (`k·step` exactly): the values differ only by
//! the rounding of the two files, which the bounds cover, and by floating-point slack, which the
//! ulps cover. NEW's samples at OLD's x are the same comparison. The screen is the one part that
//! is not exact: a re-run passes it when no sample strays from the golden's interpolation by
//! more than 16 times the golden's own leave-one-out error. On the shipped goldens a re-run
//! strays at most 6.1 times (Mix 2's `bottom_force_n`; 0.7–2.0 times for the other force
//! columns, the paper-size Mix 1 included; the counts 1.0 times, their largest jump), so the
//! screen has a margin of 2.6 or more there (`docs/golden-review.md` has the commands).
//!
//! **Why a change cannot be missed.** A sample changed by more than the tolerance plus both
//! sides' precision differs wherever the other curve has a sample at its x or resolves it
//! (both curves on one grid, [`Grid::Union`], a screen factor of 0), including the first and
//! last sample, the samples of a vertical drop and samples within the reach past the other's
//! ends: it is compared directly with the other curve there, and the other curve did not
//! change. Between a coarser OLD's samples the threshold is the screen as well (a 1e7 N spike
//! in a 13 kN curve is caught; a 1 kN one there is not). A change of OLD's sample is always
//! compared exactly. With x rounded, the middle samples of a vertical drop of three or more may
//! trade places within the rounding, so a change among them is within precision.
//!
//! **Peaks and summaries.** A curve's peak is one of its samples, compared like all of them;
//! [`CurveDiff::peak_old`] and `peak_new` are reported. Summary numbers are compared with their
//! bounds and `summary_rel·|old|`; texts must match, except keys ending in `digest` (bit-for-bit
//! state digests), which are reported and fail only with [`DiffOptions::strict_digest`]. When
//! either side has a summary, a key only one side has is a difference, so an empty summary (a
//! `summary.json` of `{}`) or a table without one shows every entry of the other as changed
//! ([`DiffOptions::summaries`] off compares the curves alone). A `summary.json` that is not a JSON
//! object, repeats a key, or holds a reviewed field of the wrong type is an error
//! ([`idt_summary_entries_checked`], [`parse_json_strict`]). A y column that either table lacks,
//! or that is the x column, is an error naming both column sets.
//!
//! **Cost.** Parsing is linear in the file; each comparison is `O(n log n)` in the samples
//! (binary searches and block maxima over the other curve); a column lookup is one map lookup,
//! so a table of 100,001 columns is compared with `--all` in seconds. The overlay reduces each
//! series to four points per pixel column and draws in scaled coordinates, so its output is
//! bounded and a curve spanning `[0, 1.7e308]` draws like any other.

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
