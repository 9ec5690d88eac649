//! The IDT's sensitivity to its loading strips (`hcpdem idt --strip-sensitivity`): the same test
//! with curved and with flat strips at each of a list of widths.

use crate::error::Result;
use crate::lab::{self, IdtSummary, IdtTest};
use crate::scene::{IdtScene, StripShape};

/// The tests of the sweep: `base` with curved strips at each of `widths_m`, then flat ones; every
/// width is checked (both shapes) before any run. A bad width is named as value `k + 1` of `key`
/// (the caller's name for the list, e.g. `--strip-sensitivity`) and the shape.
pub fn strip_sensitivity_tests(base: &IdtScene, widths_m: &[f64], key: &str) -> Result<Vec<IdtTest>> {
    let mut tests = Vec::with_capacity(2 * widths_m.len());
    for shape in [StripShape::Curved, StripShape::Flat] {
        for (k, &w) in widths_m.iter().enumerate() {
            let mut scene = base.clone();
            scene.idt.strip = shape;
            scene.idt.strip_width_m = w;
            let test = IdtTest::from_scene(&scene).map_err(|e| {
                e.renamed(&[("idt.strip_width_m", &format!("{key} (value {}, {} strip)", k + 1, shape.name()))])
            })?;
            tests.push(test);
        }
    }
    Ok(tests)
}

/// Run the sweep of [`strip_sensitivity_tests`]: one summary per test, curved strips first
/// ([`crate::report::strip_sensitivity_text`] prints them as a table).
pub fn strip_sensitivity(base: &IdtScene, widths_m: &[f64], key: &str) -> Result<Vec<IdtSummary>> {
    let tests = strip_sensitivity_tests(base, widths_m, key)?;
    let mut rows = Vec::with_capacity(tests.len());
    for test in &tests {
        let setup = test.setup(|_| {})?;
        rows.push(lab::run_idt(test, setup, &mut lab::Quiet)?.summary);
    }
    Ok(rows)
}
