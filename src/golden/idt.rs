//! The golden file of an IDT run: its `curve.csv` resampled at fixed strip displacements, with the
//! summary numbers a reviewer compares.

use serde_json::Value as Json;

use super::table::{GoldenCurve, Table, Value};
use crate::error::{Error, Result};
use crate::lab::{CurvePoint, IdtSummary};

/// The summary entries of an IDT golden, from `summary.json` as JSON (the same function reads a
/// run in memory and a run's output directory): the configuration (`balls`, `contacts`,
/// `ball_radius_m`, `local_damping`, `rate_m_per_s`, `stop_fraction_of_peak`, `stop_hold_m`), the results (`peak_force_n`,
/// `displacement_at_peak_m`, `indirect_tensile_strength_pa`, `first_break_*`, `bonds_broken_*` in
/// total and by phase pair, `steps`, `stop`) and `final_state_digest` when the JSON has it. Timings
/// are left out (machine-dependent). Absent fields are skipped.
pub fn idt_summary_entries(summary: &Json) -> Vec<(String, Value)> {
    let mut out = Vec::new();
    let mut put = |key: String, v: Option<&Json>| match v {
        Some(Json::Number(n)) => out.push((key, Value::Number(n.as_f64().unwrap_or(f64::NAN)))),
        Some(Json::String(s)) => out.push((key, Value::Text(s.clone()))),
        _ => {}
    };
    for key in ["balls", "contacts", "ball_radius_m", "local_damping"] {
        put(key.into(), summary.get(key));
    }
    put("rate_m_per_s".into(), summary.pointer("/rate/rate_m_per_s"));
    for key in ["stop_fraction_of_peak", "stop_hold_m"] {
        put(key.into(), summary.get(key));
    }
    for key in ["peak_force_n", "displacement_at_peak_m", "indirect_tensile_strength_pa"] {
        put(key.into(), summary.get(key));
    }
    for key in ["load_n", "displacement_m", "mode", "phases"] {
        put(format!("first_break_{key}"), summary.pointer(&format!("/first_break/{key}")));
    }
    put("bonds_broken_tensile".into(), summary.pointer("/bonds_broken/0"));
    put("bonds_broken_shear".into(), summary.pointer("/bonds_broken/1"));
    if let Some(Json::Array(pairs)) = summary.get("bonds_broken_by_pair") {
        for p in pairs {
            if let Some(Json::String(name)) = p.get("phases") {
                put(format!("bonds_broken_{name}_tensile"), p.get("tensile"));
                put(format!("bonds_broken_{name}_shear"), p.get("shear"));
            }
        }
    }
    for key in ["steps", "stop", "final_state_digest"] {
        put(key.into(), summary.get(key));
    }
    out
}

/// The golden curve of an IDT run: `curve` (as `curve.csv` has it) resampled against
/// `strip_displacement_m` every `step_m`, with [`idt_summary_entries`] of `summary` and, when
/// given, `final_state_digest` (the DEM state's digest, hex). Built from the CSV text so that a
/// golden made in memory and one made from a run's directory are the same bytes.
pub fn idt_golden(
    curve: &[CurvePoint],
    summary: &IdtSummary,
    final_state_digest: Option<&str>,
    step_m: f64,
) -> Result<GoldenCurve> {
    let mut csv = String::from(CurvePoint::CSV_HEADER);
    csv.push('\n');
    for p in curve {
        csv.push_str(&p.csv_row());
        csv.push('\n');
    }
    let table = Table::parse(&csv, "curve.csv")?;
    let mut json = serde_json::to_value(summary).map_err(|e| Error::Invalid(format!("summary to JSON: {e}")))?;
    if let (Some(d), Json::Object(map)) = (final_state_digest, &mut json) {
        map.insert("final_state_digest".into(), Json::String(d.to_string()));
    }
    let mut g = GoldenCurve::resample(&table, "strip_displacement_m", step_m, &summary.name)?;
    g.summary = idt_summary_entries(&json);
    Ok(g)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn summary_entries_pick_the_reviewed_numbers_and_skip_timings() {
        let json = serde_json::json!({
            "name": "IDT", "balls": 912, "local_damping": 0.7, "rate": { "rate_m_per_s": 0.05 },
            "peak_force_n": 13363.45, "first_break": { "load_n": 6730.7, "mode": "shear_break" },
            "bonds_broken": [50, 23],
            "bonds_broken_by_pair": [{ "phases": "aggregate-mastic", "tensile": 32, "shear": 12 }],
            "stop": "post_peak", "timing": { "wall_s": 9.9 }, "final_state_digest": "00ff"
        });
        let keys: Vec<(String, Value)> = idt_summary_entries(&json);
        let want = [
            ("balls", Value::Number(912.0)),
            ("local_damping", Value::Number(0.7)),
            ("rate_m_per_s", Value::Number(0.05)),
            ("peak_force_n", Value::Number(13363.45)),
            ("first_break_load_n", Value::Number(6730.7)),
            ("first_break_mode", Value::Text("shear_break".into())),
            ("bonds_broken_tensile", Value::Number(50.0)),
            ("bonds_broken_shear", Value::Number(23.0)),
            ("bonds_broken_aggregate-mastic_tensile", Value::Number(32.0)),
            ("bonds_broken_aggregate-mastic_shear", Value::Number(12.0)),
            ("stop", Value::Text("post_peak".into())),
            ("final_state_digest", Value::Text("00ff".into())),
        ];
        let want: Vec<(String, Value)> = want.into_iter().map(|(k, v)| (k.to_string(), v)).collect();
        assert_eq!(keys, want);
    }
}
