//! The suite: every spec scene (`spec/scenes/*.toml`), every model-based vector of
//! `spec/cases.json` (`static:scc_box`, `static:regression`) and the generated static cases
//! (`static.*`, [`super::generated`]), embedded in the crate so that the export and the checker
//! need no repository checkout.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};
use serde_json::Value;

use super::generated::{BoxSetup, Generated, generated_cases, scene_setup};
use crate::error::{Error, Result};
use crate::lattice::LatticeKind;
use crate::scene::{BondsSpec, ContactsSpec, LatticeSpec, LoadKind, LoadSpec, Scene, StaticSpec, WallsSpec};

/// The spec scenes, by file stem, in the order of the paper's Section 2 (sizes ascending).
/// `tests/cases.rs` checks that this list is exactly `spec/scenes/*.toml`.
pub const SPEC_SCENES: [(&str, &str); 18] = [
    ("sec2.1.3_hcp_ks0_5x10", include_str!("../../spec/scenes/sec2.1.3_hcp_ks0_5x10.toml")),
    ("sec2.1.3_hcp_ks0_10x20", include_str!("../../spec/scenes/sec2.1.3_hcp_ks0_10x20.toml")),
    ("sec2.1.3_hcp_ks0_20x40", include_str!("../../spec/scenes/sec2.1.3_hcp_ks0_20x40.toml")),
    ("sec2.1.3_hcp_ks0_40x80", include_str!("../../spec/scenes/sec2.1.3_hcp_ks0_40x80.toml")),
    ("sec2.1.3_hcp_ks0_60x120", include_str!("../../spec/scenes/sec2.1.3_hcp_ks0_60x120.toml")),
    ("sec2.1.3_scc_ks0_5x10", include_str!("../../spec/scenes/sec2.1.3_scc_ks0_5x10.toml")),
    ("sec2.1.3_scc_ks0_10x20", include_str!("../../spec/scenes/sec2.1.3_scc_ks0_10x20.toml")),
    ("sec2.1.3_scc_ks0_20x40", include_str!("../../spec/scenes/sec2.1.3_scc_ks0_20x40.toml")),
    ("sec2.1.3_scc_ks0_40x80", include_str!("../../spec/scenes/sec2.1.3_scc_ks0_40x80.toml")),
    ("sec2.1.3_scc_ks0_60x120", include_str!("../../spec/scenes/sec2.1.3_scc_ks0_60x120.toml")),
    ("sec2.2.3_hcp_ks_eq_kn_5x10", include_str!("../../spec/scenes/sec2.2.3_hcp_ks_eq_kn_5x10.toml")),
    ("sec2.2.3_hcp_ks_eq_kn_10x20", include_str!("../../spec/scenes/sec2.2.3_hcp_ks_eq_kn_10x20.toml")),
    ("sec2.2.3_hcp_ks_eq_kn_20x40", include_str!("../../spec/scenes/sec2.2.3_hcp_ks_eq_kn_20x40.toml")),
    ("sec2.2.3_hcp_ks_eq_kn_40x80", include_str!("../../spec/scenes/sec2.2.3_hcp_ks_eq_kn_40x80.toml")),
    ("sec2.2.3_hcp_ks_eq_kn_60x120", include_str!("../../spec/scenes/sec2.2.3_hcp_ks_eq_kn_60x120.toml")),
    ("sec2.3.3_bond_hcp_ks0_40x80", include_str!("../../spec/scenes/sec2.3.3_bond_hcp_ks0_40x80.toml")),
    ("sec2.3.3_bond_hcp_ks_eq_kn_40x80", include_str!("../../spec/scenes/sec2.3.3_bond_hcp_ks_eq_kn_40x80.toml")),
    ("sec2.3.3_bond_scc_ks0_40x80", include_str!("../../spec/scenes/sec2.3.3_bond_scc_ks0_40x80.toml")),
];

/// `spec/cases.json`, embedded.
pub const SPEC_CASES_JSON: &str = include_str!("../../spec/cases.json");

/// The `spec/cases.json` sources that describe a whole box model (the others are closed forms with
/// no model to export).
pub const MODEL_SOURCES: [&str; 2] = ["static:scc_box", "static:regression"];

/// Where a case comes from.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Origin {
    /// A scene file of `spec/scenes/`.
    SpecScene {
        /// Path in the repository.
        file: String,
    },
    /// A vector of `spec/cases.json`.
    SpecCase {
        /// Its `id` there.
        id: String,
        /// Its `source` there.
        source: String,
    },
    /// A generated static case (`src/cases/generated.rs`).
    Generated {
        /// What it varies (the mistake it is there to catch).
        what: String,
    },
}

/// One case of the suite: a confined box scene and the expected values stated outside the oracle.
#[derive(Debug, Clone, PartialEq)]
pub struct SuiteCase {
    /// Stable id: `scene.<file stem>` or `spec.<cases.json id>`.
    pub id: String,
    /// Human title.
    pub title: String,
    /// Where it comes from.
    pub origin: Origin,
    /// The experiment.
    pub scene: Scene,
    /// Expected values given by `spec/cases.json` (closed forms, or labelled regression values)
    /// or by a generated case's closed form, by quantity name; empty for a spec scene (its
    /// expected values are the static oracle's).
    pub stated: BTreeMap<String, f64>,
    /// Where each stated value comes from (generated cases; a `spec/cases.json` vector's source
    /// is its id and `source`).
    pub stated_source: BTreeMap<String, String>,
    /// How a generated case's model differs from `scene`'s box (`None`: the box itself).
    pub generated: Option<Generated>,
}

impl SuiteCase {
    /// The model, the protocols and the box dimensions of the case.
    pub fn setup(&self) -> Result<BoxSetup> {
        match &self.generated {
            None => scene_setup(&self.scene),
            Some(g) => g.setup(&self.scene),
        }
    }
}

/// The case id of a spec scene file stem.
pub fn scene_case_id(stem: &str) -> String {
    format!("scene.{stem}")
}

/// Every case of the suite: spec scenes first, then the `spec/cases.json` vectors in file order,
/// then the generated static cases.
pub fn suite() -> Result<Vec<SuiteCase>> {
    let mut out = Vec::with_capacity(SPEC_SCENES.len() + 16);
    for (stem, text) in SPEC_SCENES {
        let scene = Scene::from_toml(text).map_err(|e| Error::Scene(format!("spec/scenes/{stem}.toml: {e}")))?;
        out.push(SuiteCase {
            id: scene_case_id(stem),
            title: scene.display_name(),
            origin: Origin::SpecScene { file: format!("spec/scenes/{stem}.toml") },
            scene,
            stated: BTreeMap::new(),
            stated_source: BTreeMap::new(),
            generated: None,
        });
    }
    let doc: Value = serde_json::from_str(SPEC_CASES_JSON)
        .map_err(|e| Error::Invalid(format!("spec/cases.json does not parse: {e}")))?;
    let cases = doc.get("cases").and_then(Value::as_array).ok_or_else(|| bad("top level", "no `cases` array"))?;
    for case in cases {
        let source = case.get("source").and_then(Value::as_str).unwrap_or_default();
        if !MODEL_SOURCES.contains(&source) {
            continue;
        }
        out.push(spec_case(case, source)?);
    }
    out.extend(generated_cases()?);
    Ok(out)
}

/// The case of the suite called `id`.
pub fn find(id: &str) -> Result<Option<SuiteCase>> {
    Ok(suite()?.into_iter().find(|c| c.id == id))
}

fn bad(id: &str, what: &str) -> Error {
    Error::Invalid(format!("spec/cases.json, case {id}: {what}"))
}

fn spec_case(case: &Value, source: &str) -> Result<SuiteCase> {
    let id = case.get("id").and_then(Value::as_str).ok_or_else(|| bad("?", "no id"))?;
    let inputs = case.get("inputs").and_then(Value::as_object).ok_or_else(|| bad(id, "no inputs"))?;
    let num = |key: &str| inputs.get(key).and_then(Value::as_f64).ok_or_else(|| bad(id, &format!("input `{key}`")));
    let int = |key: &str| {
        inputs
            .get(key)
            .and_then(Value::as_u64)
            .and_then(|v| u32::try_from(v).ok())
            .ok_or_else(|| bad(id, &format!("input `{key}`")))
    };
    let text = |key: &str| inputs.get(key).and_then(Value::as_str).ok_or_else(|| bad(id, &format!("input `{key}`")));
    let kind = match source {
        "static:scc_box" => LatticeKind::Scc,
        _ => serde_json::from_value(Value::String(text("lattice")?.into())).map_err(|e| bad(id, &e.to_string()))?,
    };
    let load: LoadKind =
        serde_json::from_value(Value::String(text("load")?.into())).map_err(|e| bad(id, &e.to_string()))?;
    let scene = Scene {
        name: Some(format!("spec case {id}")),
        lattice: LatticeSpec {
            kind,
            columns: int("columns")?,
            rows: int("rows")?,
            radius_m: num("radius_m")?,
            thickness_m: num("thickness_m")?,
        },
        contacts: ContactsSpec { kn_n_per_m: num("kn_n_per_m")?, ks_n_per_m: num("ks_n_per_m")?, friction: 0.5 },
        walls: WallsSpec { kn_n_per_m: Some(num("wall_kn_n_per_m")?) },
        load: LoadSpec { kind: load, strain: num("strain")? },
        bonds: Some(BondsSpec {
            tensile_strength_n: num("tensile_strength_n")?,
            shear_strength_n: num("shear_strength_n")?,
        }),
        statics: StaticSpec::default(),
        dem: crate::scene::DemTable::default(),
    };
    scene.validate().map_err(|e| bad(id, &e.to_string()))?;
    let expected = case.get("expected").and_then(Value::as_object).ok_or_else(|| bad(id, "no expected"))?;
    // `relative_residual_max` bounds hcpdem's own residual; it is not a result of the model
    let stated = expected
        .iter()
        .filter(|(k, _)| !k.ends_with("_max"))
        .map(|(k, v)| v.as_f64().map(|x| (k.clone(), x)).ok_or_else(|| bad(id, &format!("expected `{k}`"))))
        .collect::<Result<BTreeMap<_, _>>>()?;
    Ok(SuiteCase {
        id: format!("spec.{id}"),
        title: format!("spec/cases.json {id}"),
        origin: Origin::SpecCase { id: id.to_string(), source: source.to_string() },
        scene,
        stated,
        stated_source: BTreeMap::new(),
        generated: None,
    })
}
