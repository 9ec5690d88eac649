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
/// are left out (machine-dependent). Absent fields are skipped, and so are fields of another type
/// (see [`idt_summary_entries_checked`], which refuses them).
pub fn idt_summary_entries(summary: &Json) -> Vec<(String, Value)> {
    entries(summary, false).unwrap_or_default()
}

/// [`idt_summary_entries`] of a `summary.json` read from a file, strictly: the summary must be a
/// JSON object, and a reviewed field that is there must have its type — a number or a text
/// (`null`, as serde writes a NaN, is refused), `rate` an object, `first_break` an object or
/// `null` (no bond broke), `bonds_broken` an array of two counts, `bonds_broken_by_pair` an array
/// of objects with a text `phases`. Errors name the field.
pub fn idt_summary_entries_checked(summary: &Json) -> Result<Vec<(String, Value)>> {
    entries(summary, true)
}

fn kind(v: &Json) -> &'static str {
    match v {
        Json::Null => "null",
        Json::Bool(_) => "a boolean",
        Json::Number(_) => "a number",
        Json::String(_) => "a text",
        Json::Array(_) => "an array",
        Json::Object(_) => "an object",
    }
}

fn entries(summary: &Json, strict: bool) -> Result<Vec<(String, Value)>> {
    let bad = |field: &str, v: &Json, want: &str| {
        Error::Invalid(format!("summary.json: `{field}` is {}; {want} is expected", kind(v)))
    };
    if strict && !summary.is_object() {
        return Err(Error::Invalid(format!(
            "summary.json is {}, not a JSON object of the run's results (`{{}}` is an empty one)",
            kind(summary)
        )));
    }
    let mut out = Vec::new();
    let mut put = |key: String, field: &str, v: Option<&Json>| -> Result<()> {
        match v {
            None => {}
            Some(Json::Number(n)) => match n.as_f64() {
                Some(x) if x.is_finite() => out.push((key, Value::Number(x))),
                _ if strict => {
                    return Err(Error::Invalid(format!("summary.json: `{field}` = {n} is not a finite number")));
                }
                _ => out.push((key, Value::Number(f64::NAN))),
            },
            Some(Json::String(s)) => out.push((key, Value::Text(s.clone()))),
            Some(other) if strict => return Err(bad(field, other, "a number or a text")),
            Some(_) => {}
        }
        Ok(())
    };
    // an object field (`rate`, `first_break`): absent, or null where allowed, is no entries
    let object = |field: &str, null_ok: bool| -> Result<Option<&serde_json::Map<String, Json>>> {
        match summary.get(field) {
            None => Ok(None),
            Some(Json::Null) if null_ok => Ok(None),
            Some(Json::Object(m)) => Ok(Some(m)),
            Some(other) if strict => Err(bad(field, other, "an object")),
            Some(_) => Ok(None),
        }
    };
    for key in ["balls", "contacts", "ball_radius_m", "local_damping"] {
        put(key.into(), key, summary.get(key))?;
    }
    if let Some(rate) = object("rate", false)? {
        put("rate_m_per_s".into(), "rate.rate_m_per_s", rate.get("rate_m_per_s"))?;
    }
    for key in ["stop_fraction_of_peak", "stop_hold_m"] {
        put(key.into(), key, summary.get(key))?;
    }
    for key in ["peak_force_n", "displacement_at_peak_m", "indirect_tensile_strength_pa"] {
        put(key.into(), key, summary.get(key))?;
    }
    if let Some(fb) = object("first_break", true)? {
        for key in ["load_n", "displacement_m", "mode", "phases"] {
            put(format!("first_break_{key}"), &format!("first_break.{key}"), fb.get(key))?;
        }
    }
    match summary.get("bonds_broken") {
        Some(Json::Array(a)) if a.len() == 2 || !strict => {
            put("bonds_broken_tensile".into(), "bonds_broken[0]", a.first())?;
            put("bonds_broken_shear".into(), "bonds_broken[1]", a.get(1))?;
        }
        Some(other) if strict => return Err(bad("bonds_broken", other, "an array of two counts (tensile, shear)")),
        _ => {}
    }
    match summary.get("bonds_broken_by_pair") {
        Some(Json::Array(pairs)) => {
            for (k, p) in pairs.iter().enumerate() {
                match p.get("phases") {
                    Some(Json::String(name)) => {
                        put(
                            format!("bonds_broken_{name}_tensile"),
                            &format!("bonds_broken_by_pair[{k}].tensile"),
                            p.get("tensile"),
                        )?;
                        put(
                            format!("bonds_broken_{name}_shear"),
                            &format!("bonds_broken_by_pair[{k}].shear"),
                            p.get("shear"),
                        )?;
                    }
                    other if strict => {
                        return Err(bad(
                            &format!("bonds_broken_by_pair[{k}].phases"),
                            other.unwrap_or(&Json::Null),
                            "a text naming the phase pair",
                        ));
                    }
                    _ => {}
                }
            }
        }
        Some(other) if strict => return Err(bad("bonds_broken_by_pair", other, "an array")),
        _ => {}
    }
    for key in ["steps", "stop", "final_state_digest"] {
        put(key.into(), key, summary.get(key))?;
    }
    if strict && let Some(dup) = first_duplicate(&out) {
        return Err(Error::Invalid(format!(
            "summary.json: the entry `{dup}` arises twice (a phase pair listed twice?)"
        )));
    }
    Ok(out)
}

fn first_duplicate(entries: &[(String, Value)]) -> Option<String> {
    let mut seen = std::collections::BTreeSet::new();
    entries.iter().find(|(k, _)| !seen.insert(k.as_str())).map(|(k, _)| k.clone())
}

/// Parse JSON text, refusing a key given twice in one object (serde_json keeps the last one
/// silently). Errors name `source`, the key and the line.
pub fn parse_json_strict(text: &str, source: &str) -> Result<Json> {
    let mut de = serde_json::Deserializer::from_str(text);
    let v = <StrictJson as serde::Deserialize>::deserialize(&mut de)
        .and_then(|v| de.end().map(|()| v))
        .map_err(|e| Error::Invalid(format!("{source}: {e}")))?;
    Ok(v.0)
}

/// A JSON value whose objects have distinct keys.
struct StrictJson(Json);

impl<'de> serde::Deserialize<'de> for StrictJson {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        d.deserialize_any(StrictVisitor).map(StrictJson)
    }
}

struct StrictVisitor;

impl<'de> serde::de::Visitor<'de> for StrictVisitor {
    type Value = Json;

    fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        f.write_str("a JSON value")
    }
    fn visit_bool<E>(self, v: bool) -> std::result::Result<Json, E> {
        Ok(Json::Bool(v))
    }
    fn visit_i64<E>(self, v: i64) -> std::result::Result<Json, E> {
        Ok(Json::from(v))
    }
    fn visit_u64<E>(self, v: u64) -> std::result::Result<Json, E> {
        Ok(Json::from(v))
    }
    fn visit_f64<E>(self, v: f64) -> std::result::Result<Json, E> {
        Ok(serde_json::Number::from_f64(v).map_or(Json::Null, Json::Number))
    }
    fn visit_str<E>(self, v: &str) -> std::result::Result<Json, E> {
        Ok(Json::String(v.to_string()))
    }
    fn visit_string<E>(self, v: String) -> std::result::Result<Json, E> {
        Ok(Json::String(v))
    }
    fn visit_unit<E>(self) -> std::result::Result<Json, E> {
        Ok(Json::Null)
    }
    fn visit_none<E>(self) -> std::result::Result<Json, E> {
        Ok(Json::Null)
    }
    fn visit_seq<A: serde::de::SeqAccess<'de>>(self, mut seq: A) -> std::result::Result<Json, A::Error> {
        let mut out = Vec::new();
        while let Some(StrictJson(v)) = seq.next_element()? {
            out.push(v);
        }
        Ok(Json::Array(out))
    }
    fn visit_map<A: serde::de::MapAccess<'de>>(self, mut map: A) -> std::result::Result<Json, A::Error> {
        let mut out = serde_json::Map::new();
        while let Some(key) = map.next_key::<String>()? {
            if out.contains_key(&key) {
                return Err(serde::de::Error::custom(format!("key `{key}` given twice in one object")));
            }
            let StrictJson(v) = map.next_value()?;
            out.insert(key, v);
        }
        Ok(Json::Object(out))
    }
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
        assert_eq!(idt_summary_entries_checked(&json).unwrap(), keys);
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

    #[test]
    fn malformed_summaries_are_refused_by_field() {
        for (text, needle) in [
            ("[]", "summary.json is an array, not a JSON object"),
            ("null", "summary.json is null"),
            ("\"x\"", "summary.json is a text"),
            ("{\"peak_force_n\": null}", "`peak_force_n` is null; a number or a text is expected"),
            ("{\"balls\": [1]}", "`balls` is an array"),
            ("{\"rate\": 5}", "`rate` is a number; an object is expected"),
            ("{\"first_break\": {\"load_n\": true}}", "`first_break.load_n` is a boolean"),
            ("{\"bonds_broken\": [1]}", "`bonds_broken` is an array; an array of two counts"),
            ("{\"bonds_broken_by_pair\": [{\"tensile\": 1}]}", "`bonds_broken_by_pair[0].phases` is null"),
        ] {
            let json = parse_json_strict(text, "summary.json").unwrap();
            let e = idt_summary_entries_checked(&json).unwrap_err().to_string();
            assert!(e.contains(needle), "{text}: {e}");
        }
        // no bond broke: first_break is null, and an empty object has no entries
        let json = parse_json_strict("{\"first_break\": null}", "s").unwrap();
        assert!(idt_summary_entries_checked(&json).unwrap().is_empty());
    }

    #[test]
    fn duplicate_json_keys_are_refused() {
        let e = parse_json_strict("{\"a\": 1,\n \"b\": {\"v\": 1, \"v\": 2}}", "s.json").unwrap_err().to_string();
        assert!(e.contains("s.json: key `v` given twice in one object") && e.contains("line 2"), "{e}");
        assert!(parse_json_strict("{\"a\": 1} x", "s").is_err(), "trailing text");
        assert_eq!(parse_json_strict("{\"a\": [1, 2.5, \"t\", null]}", "s").unwrap()["a"][1], 2.5);
    }
}
