//! Reading results files (`spec/cases-export.md`, "Results files"): JSON, the long CSV form
//! (`case,quantity,value`) and the compact contact-force CSV (`case,i,j,fn_n,fs_n`), each plain or
//! gzip-compressed, read with a size cap and refused when not a regular file. Anything ambiguous
//! is an error naming the line or the key: a JSON object with a key twice (serde_json would keep
//! the last one silently), a second `# method:` line, files that state different methods.

use std::collections::BTreeSet;
use std::fmt;
use std::io::Read as _;
use std::path::Path;

use serde::de::{self, DeserializeSeed, MapAccess, SeqAccess, Visitor};
use serde_json::Value;

use super::grade::{Method, ResultRow, Results};
use crate::error::{Error, Result};

/// The largest results file read, bytes, after decompression (256 MiB). The results of every
/// case of the suite with every contact force take about 10 MiB as JSON; a larger input is
/// refused with this number rather than read without limit.
pub const RESULTS_MAX_BYTES: u64 = 256 << 20;

/// The header of the long CSV form.
pub const CSV_HEADER: &str = "case,quantity,value";
/// The header of the compact contact-force CSV form.
pub const CONTACT_CSV_HEADER: &str = "case,i,j,fn_n,fs_n";

/// Read the file `path` whole, at most `max_bytes` (decompressed when it starts with the gzip
/// magic bytes `1f 8b`), refusing anything that is not a regular file (a device such as
/// `/dev/zero`, a pipe, a directory) before opening it, so that neither blocks nor runs forever.
pub fn read_capped(path: &Path, max_bytes: u64) -> Result<Vec<u8>> {
    let what = |message: String| Error::Io { op: "reading".into(), path: path.display().to_string(), message };
    let raw = crate::fsio::read_capped(path, "the results file", max_bytes)?;
    if !raw.starts_with(&[0x1f, 0x8b]) {
        return Ok(raw);
    }
    let mut text = Vec::new();
    flate2::read::MultiGzDecoder::new(raw.as_slice())
        .take(max_bytes + 1)
        .read_to_end(&mut text)
        .map_err(|e| what(format!("gzip data that does not decompress: {e}")))?;
    if text.len() as u64 > max_bytes {
        return Err(what(format!("decompresses to more than the limit of {max_bytes} bytes")));
    }
    Ok(text)
}

/// A parsed results file and whether it stated its method (`"method"` or `# method:`).
struct Parsed {
    results: Results,
    stated: bool,
}

/// Parse a results file: JSON when the first non-blank character is `{`, else CSV (the long form
/// or the compact contact-force form, told apart by the header). See `spec/cases-export.md`.
pub fn parse_results(text: &str) -> Result<Results> {
    parse(text).map(|p| p.results)
}

fn parse(text: &str) -> Result<Parsed> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    if text.trim_start().starts_with('{') { parse_json(text) } else { parse_csv(text) }
}

/// Read and merge the results files `paths` (each JSON or CSV, plain or gzip): the rows of all
/// files in order. Files that state a method must agree; a file that states none takes the
/// others' (`static` when none does). A row given in two files is a duplicate, graded as one.
pub fn read_results(paths: &[&Path]) -> Result<Results> {
    if paths.is_empty() {
        return Err(Error::Invalid("results: no file given".into()));
    }
    let mut rows = Vec::new();
    let mut method: Option<(Method, &Path)> = None;
    for &path in paths {
        let bytes = read_capped(path, RESULTS_MAX_BYTES)?;
        let text = String::from_utf8(bytes).map_err(|e| Error::Io {
            op: "reading".into(),
            path: path.display().to_string(),
            message: format!("not UTF-8 text (byte {}): a results file is JSON or CSV", e.utf8_error().valid_up_to()),
        })?;
        let parsed = parse(&text).map_err(|e| e.in_file(path))?;
        if parsed.stated {
            match method {
                Some((m, first)) if m != parsed.results.method => {
                    return Err(Error::Invalid(format!(
                        "results: {} states method `{}` but {} states `{}`: one grading has one method",
                        path.display(),
                        parsed.results.method.name(),
                        first.display(),
                        m.name()
                    )));
                }
                Some(_) => {}
                None => method = Some((parsed.results.method, path)),
            }
        }
        rows.extend(parsed.results.rows);
    }
    Ok(Results { method: method.map_or(Method::Static, |(m, _)| m), rows })
}

fn parse_method(s: &str, place: &str) -> Result<Method> {
    match s.trim() {
        "static" => Ok(Method::Static),
        "dynamic" => Ok(Method::Dynamic),
        other => Err(Error::Invalid(format!("results: {place}: method `{other}`: allowed `static` or `dynamic`"))),
    }
}

/// A JSON value read by serde_json, except that an object holding the same key twice is an error
/// naming the key and where it is (serde_json's own `Value` keeps the last one silently).
struct Strict<'p>(&'p str);

impl<'de> DeserializeSeed<'de> for Strict<'_> {
    type Value = Value;
    fn deserialize<D: de::Deserializer<'de>>(self, d: D) -> std::result::Result<Value, D::Error> {
        d.deserialize_any(self)
    }
}

impl<'de> Visitor<'de> for Strict<'_> {
    type Value = Value;
    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("a JSON value")
    }
    fn visit_bool<E>(self, v: bool) -> std::result::Result<Value, E> {
        Ok(Value::Bool(v))
    }
    fn visit_i64<E>(self, v: i64) -> std::result::Result<Value, E> {
        Ok(Value::from(v))
    }
    fn visit_u64<E>(self, v: u64) -> std::result::Result<Value, E> {
        Ok(Value::from(v))
    }
    fn visit_f64<E>(self, v: f64) -> std::result::Result<Value, E> {
        Ok(Value::from(v))
    }
    fn visit_str<E>(self, v: &str) -> std::result::Result<Value, E> {
        Ok(Value::String(v.to_string()))
    }
    fn visit_string<E>(self, v: String) -> std::result::Result<Value, E> {
        Ok(Value::String(v))
    }
    fn visit_unit<E>(self) -> std::result::Result<Value, E> {
        Ok(Value::Null)
    }
    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> std::result::Result<Value, A::Error> {
        let mut out = Vec::new();
        while let Some(v) = seq.next_element_seed(Strict(&format!("{}[{}]", self.0, out.len())))? {
            out.push(v);
        }
        Ok(Value::Array(out))
    }
    fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> std::result::Result<Value, A::Error> {
        let mut out = serde_json::Map::new();
        let mut seen = BTreeSet::new();
        while let Some(key) = map.next_key::<String>()? {
            if !seen.insert(key.clone()) {
                let place = if self.0.is_empty() { "the top-level object" } else { self.0 };
                return Err(de::Error::custom(format!(
                    "duplicate key `{key}` in {place}: a key may appear once in an object"
                )));
            }
            let path = if self.0.is_empty() { key.clone() } else { format!("{}.{key}", self.0) };
            let value = map.next_value_seed(Strict(&path))?;
            out.insert(key, value);
        }
        Ok(Value::Object(out))
    }
}

/// The keys a row of a JSON results file may hold.
const ROW_KEYS: [&str; 3] = ["case", "quantity", "value"];

fn parse_json(text: &str) -> Result<Parsed> {
    let mut de = serde_json::Deserializer::from_str(text);
    let doc = Strict("")
        .deserialize(&mut de)
        .and_then(|v| de.end().map(|()| v))
        .map_err(|e| Error::Invalid(format!("results: not valid JSON: {e}")))?;
    let (method, stated) = match doc.get("method") {
        None => (Method::Static, false),
        Some(Value::String(s)) => (parse_method(s, "`method`")?, true),
        Some(other) => return Err(Error::Invalid(format!("results: `method` must be a string, got {other}"))),
    };
    let list = doc
        .get("results")
        .and_then(Value::as_array)
        .ok_or_else(|| Error::Invalid("results: no `results` array at the top level".into()))?;
    let rows = list
        .iter()
        .enumerate()
        .map(|(k, r)| {
            let Some(obj) = r.as_object() else {
                return Err(Error::Invalid(format!("results[{k}]: a row must be an object, got {r}")));
            };
            if let Some(extra) = obj.keys().find(|key| !ROW_KEYS.contains(&key.as_str())) {
                return Err(Error::Invalid(format!(
                    "results[{k}]: unknown key `{extra}` (a row holds `case`, `quantity` and `value`)"
                )));
            }
            let text = |key: &str| {
                r.get(key)
                    .and_then(Value::as_str)
                    .map(str::to_string)
                    .ok_or_else(|| Error::Invalid(format!("results[{k}]: `{key}` must be a string (row: {r})")))
            };
            let value = match r.get("value") {
                Some(Value::Number(n)) => n.as_f64().unwrap_or(f64::NAN),
                Some(_) => f64::NAN,
                None => return Err(Error::Invalid(format!("results[{k}]: no `value` (row: {r})"))),
            };
            Ok(ResultRow { case: text("case")?, quantity: text("quantity")?, value })
        })
        .collect::<Result<Vec<_>>>()?;
    Ok(Parsed { results: Results { method, rows }, stated })
}

/// Which CSV form a header announces.
#[derive(Clone, Copy, PartialEq)]
enum Form {
    Long,
    Contacts,
}

/// A CSV number: Rust's exact parser (`nan`, `inf` parse too and then fail the grading as not
/// finite); anything else is NaN (graded as "not a finite number").
fn number(field: &str) -> f64 {
    field.parse().unwrap_or(f64::NAN)
}

fn parse_csv(text: &str) -> Result<Parsed> {
    let mut method: Option<(Method, usize)> = None;
    let mut form: Option<Form> = None;
    let mut rows = Vec::new();
    for (k, line) in text.lines().enumerate() {
        let number_of_line = k + 1;
        let line = line.trim();
        if line.is_empty() {
            continue;
        }
        if let Some(comment) = line.strip_prefix('#') {
            if let Some(m) = comment.trim().strip_prefix("method:") {
                if let Some((_, first)) = method {
                    return Err(Error::Invalid(format!(
                        "results: line {number_of_line}: a second `# method:` line (the first is line {first}): \
                         state the method once"
                    )));
                }
                method = Some((parse_method(m, &format!("line {number_of_line}"))?, number_of_line));
            }
            continue;
        }
        let fields: Vec<&str> = line.split(',').map(str::trim).collect();
        let Some(form) = form else {
            form = Some(match line.replace(' ', "").as_str() {
                CSV_HEADER => Form::Long,
                CONTACT_CSV_HEADER => Form::Contacts,
                _ => {
                    return Err(Error::Invalid(format!(
                        "results: line {number_of_line}: expected the CSV header `{CSV_HEADER}` (or \
                         `{CONTACT_CSV_HEADER}` for contact forces), got `{line}`"
                    )));
                }
            });
            continue;
        };
        match (form, &fields[..]) {
            (Form::Long, [case, quantity, value]) => {
                rows.push(ResultRow { case: (*case).into(), quantity: (*quantity).into(), value: number(value) });
            }
            (Form::Contacts, [case, i, j, fn_n, fs_n]) => {
                let id = |s: &str, name: &str| {
                    s.parse::<u32>().map_err(|_| {
                        Error::Invalid(format!(
                            "results: line {number_of_line}: `{name}` = `{s}` is not a ball id (0-based, 0 ≤ id < 2³²)"
                        ))
                    })
                };
                let (i, j) = (id(i, "i")?, id(j, "j")?);
                for (kind, v) in [("fn_n", fn_n), ("fs_n", fs_n)] {
                    rows.push(ResultRow {
                        case: (*case).into(),
                        quantity: format!("contact.{i}.{j}.{kind}"),
                        value: number(v),
                    });
                }
            }
            (_, f) => {
                let want = if form == Form::Long { 3 } else { 5 };
                return Err(Error::Invalid(format!(
                    "results: line {number_of_line}: expected {want} fields, got {} in `{line}`",
                    f.len()
                )));
            }
        }
    }
    if form.is_none() {
        return Err(Error::Invalid(format!("results: empty (no `{CSV_HEADER}` or `{CONTACT_CSV_HEADER}` header)")));
    }
    let stated = method.is_some();
    Ok(Parsed { results: Results { method: method.map_or(Method::Static, |(m, _)| m), rows }, stated })
}
