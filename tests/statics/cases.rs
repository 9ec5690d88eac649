//! Every vector of `spec/cases.json` checked against the crate. Dispatch is on `source`; an
//! unknown source, a missing input or an expected quantity the dispatcher does not produce is a
//! failure, so no vector is silently skipped. The expected values were computed independently
//! (python3 closed forms, see spec/cases.md) except the labelled `static:regression` vectors.

use std::collections::BTreeMap;

use hcpdem::calibrate::{self, Flavour, InterfaceRule, Macro, Plane};
use hcpdem::lattice::{LatticeKind, PeriodicLattice};
use hcpdem::scene::LoadKind;
use hcpdem::statics::homogenise;
use hcpdem::{Error, lab, theory};
use serde_json::Value;

use super::support::scene;

/// What a dispatcher computed for one expected quantity.
enum Actual {
    Num(f64),
    Vec(Vec<f64>),
    Mat(Vec<Vec<f64>>),
    Text(String),
    /// A bound: passes when the actual value is ≤ the expected maximum.
    AtMost(f64),
}

struct Inputs<'a> {
    id: &'a str,
    map: &'a serde_json::Map<String, Value>,
}

impl Inputs<'_> {
    fn num(&self, key: &str) -> f64 {
        self.map.get(key).and_then(Value::as_f64).unwrap_or_else(|| panic!("case {}: input `{key}` missing", self.id))
    }
    fn int(&self, key: &str) -> u32 {
        self.map.get(key).and_then(Value::as_u64).unwrap_or_else(|| panic!("case {}: input `{key}` missing", self.id))
            as u32
    }
    fn text(&self, key: &str) -> &str {
        self.map.get(key).and_then(Value::as_str).unwrap_or_else(|| panic!("case {}: input `{key}` missing", self.id))
    }
    fn lattice(&self) -> LatticeKind {
        serde_json::from_value(Value::String(self.text("lattice").into()))
            .unwrap_or_else(|e| panic!("case {}: lattice: {e}", self.id))
    }
    fn load(&self) -> LoadKind {
        serde_json::from_value(Value::String(self.text("load").into()))
            .unwrap_or_else(|e| panic!("case {}: load: {e}", self.id))
    }
    fn deg(&self, key: &str) -> f64 {
        self.num(key).to_radians()
    }
    fn macro_props(&self) -> Macro {
        Macro {
            young_pa: self.num("young_pa"),
            poisson: self.num("poisson"),
            tensile_strength_pa: self.num("tensile_strength_pa"),
            shear_strength_pa: self.num("shear_strength_pa"),
            friction: self.num("friction"),
            radius_m: self.num("radius_m"),
            thickness_m: self.num("thickness_m"),
        }
    }
    fn plane(&self) -> Plane {
        match self.text("plane") {
            "stress" => Plane::Stress,
            "strain" => Plane::Strain,
            other => panic!("case {}: unknown plane {other}", self.id),
        }
    }
    fn rule(&self) -> InterfaceRule {
        serde_json::from_value(Value::String(self.text("rule").into()))
            .unwrap_or_else(|e| panic!("case {}: rule: {e}", self.id))
    }
}

type Out = BTreeMap<&'static str, Actual>;

fn one(name: &'static str, v: f64) -> Out {
    BTreeMap::from([(name, Actual::Num(v))])
}

fn micro_out(m: &calibrate::Micro) -> Out {
    BTreeMap::from([
        ("kn_n_per_m", Actual::Num(m.kn_n_per_m)),
        ("ks_n_per_m", Actual::Num(m.ks_n_per_m)),
        ("tensile_n", Actual::Num(m.tensile_n)),
        ("shear_n", Actual::Num(m.shear_n)),
        ("achieved_young_pa", Actual::Num(m.achieved_young_pa)),
        ("achieved_poisson", Actual::Num(m.achieved_poisson)),
    ])
}

/// Compute every quantity the case's source defines.
fn dispatch(source: &str, p: &Inputs) -> Out {
    let knks = || (p.num("kn_n_per_m"), p.num("ks_n_per_m"));
    match source {
        "EQ05" => {
            one("modulus_pa", theory::eq05_modulus_from_unit(p.num("kn_n_per_m"), p.num("length_m"), p.num("area_m2")))
        }
        "EQ06" => one("modulus_pa", theory::eq06_scc_modulus_pa(p.num("kn_n_per_m"), p.num("thickness_m"))),
        "EQ10" => {
            one("force_n", theory::eq10_hcp_truss_force_n(p.num("kn_n_per_m"), p.num("delta_m"), p.deg("theta_deg")))
        }
        "EQ12" => one("modulus_pa", theory::eq12_hcp_modulus_pa(p.num("kn_n_per_m"), p.num("thickness_m"))),
        "EQ16" => {
            let (kn, ks) = knks();
            one("force_n", theory::eq16_hcp_bonded_force_n(kn, ks, p.num("delta_m"), p.deg("theta_deg")))
        }
        "EQ17" => {
            let (kn, ks) = knks();
            one("modulus_pa", theory::eq17_hcp_bonded_modulus_pa(kn, ks, p.num("thickness_m")))
        }
        "EQ19" => one(
            "tensile_strength_pa",
            theory::eq19_scc_tensile_strength_pa(p.num("tensile_force_n"), p.num("radius_m"), p.num("thickness_m")),
        ),
        "EQ20" => one("bond_force_as_printed", theory::eq20_hcp_bond_force_as_printed(p.num("tensile_stress_pa"))),
        "EQ21" => one(
            "tensile_strength_pa",
            theory::eq21_hcp_tensile_strength_pa(p.num("tensile_force_n"), p.num("radius_m"), p.num("thickness_m")),
        ),
        "EQ22" => one("k_n_per_m", theory::eq22_interface_series(p.num("k1_n_per_m"), p.num("k2_n_per_m"))),
        "EQ22T" => one("k_n_per_m", theory::eq22_interface_harmonic(p.num("k1_n_per_m"), p.num("k2_n_per_m"))),
        "EQ23" => {
            let (kn, ks) = knks();
            one("modulus_pa", theory::eq23_paper_anisotropy_pa(p.deg("phi_deg"), kn, ks, p.num("thickness_m")))
        }
        "T2NU" => one("poisson", theory::t2_poisson(p.num("young_pa"), p.num("shear_modulus_pa"))),
        "T2SIG" => one("tensile_strength_pa_m", theory::t2_tensile_strength(p.num("tf_n"), p.num("radius_m"))),
        "T2TAU" => one("shear_strength_pa_m", theory::t2_shear_strength(p.num("sf_n"), p.num("radius_m"))),
        "T2KSTAR" => one("kstar", theory::t2_stiffness_ratio(p.num("poisson"))),
        "T2KN" => one("kn_n_per_m", theory::t2_kn(p.num("young_pa"), p.num("kstar"), p.num("thickness_m"))),
        "T2KS" => one("ks_n_per_m", theory::t2_ks(p.num("kn_n_per_m"), p.num("kstar"))),
        "T2TF" => one("tf_n", theory::t2_tf(p.num("radius_m"), p.num("tensile_strength_pa"), p.num("thickness_m"))),
        "T2SF" => one("sf_n", theory::t2_sf(p.num("radius_m"), p.num("shear_strength_pa"), p.num("thickness_m"))),
        "exact:hcp_lame" => {
            let (kn, ks) = knks();
            let (l, m) = theory::hcp_lame_pa(kn, ks, p.num("thickness_m"));
            BTreeMap::from([("lambda_pa", Actual::Num(l)), ("mu_pa", Actual::Num(m))])
        }
        "exact:hcp_young" => {
            let (kn, ks) = knks();
            one("young_pa", theory::hcp_young_pa(kn, ks, p.num("thickness_m")))
        }
        "exact:hcp_poisson" => {
            let (kn, ks) = knks();
            one("poisson", theory::hcp_poisson(kn, ks))
        }
        "exact:hcp_constrained" => {
            let (kn, ks) = knks();
            one("constrained_modulus_pa", theory::hcp_constrained_modulus_pa(kn, ks, p.num("thickness_m")))
        }
        "exact:hcp_direction" | "exact:scc_direction" => {
            let (kn, ks) = knks();
            let kind = if source == "exact:hcp_direction" { LatticeKind::Hcp } else { LatticeKind::Scc };
            let c = theory::exact_stiffness(kind, kn, ks, p.num("thickness_m"));
            let phi = p.deg("phi_deg");
            BTreeMap::from([
                ("young_pa", Actual::Num(c.young_pa(phi))),
                ("poisson", Actual::Num(c.poisson(phi))),
                ("constrained_modulus_pa", Actual::Num(c.constrained_modulus_pa(phi))),
            ])
        }
        "exact:scc_stiffness" => {
            let (kn, ks) = knks();
            let c = theory::exact_stiffness(LatticeKind::Scc, kn, ks, p.num("thickness_m")).c;
            BTreeMap::from([
                ("c11_pa", Actual::Num(c[0][0])),
                ("c22_pa", Actual::Num(c[1][1])),
                ("c12_pa", Actual::Num(c[0][1])),
                ("c66_pa", Actual::Num(c[2][2])),
            ])
        }
        "exact:affine_bond_forces" => {
            let (kn, ks) = knks();
            let strain = [p.num("strain_xx"), p.num("strain_yy"), p.num("shear_strain_xy")];
            let f = theory::affine_bond_forces(p.lattice(), kn, ks, p.num("radius_m"), strain);
            let angles = match p.lattice() {
                LatticeKind::Hcp => vec![0.0, 60.0, 120.0],
                LatticeKind::Scc => vec![0.0, 90.0],
            };
            BTreeMap::from([
                ("bond_angles_deg", Actual::Vec(angles)),
                ("normal_force_n", Actual::Vec(f.iter().map(|x| x.0).collect())),
                ("shear_force_n", Actual::Vec(f.iter().map(|x| x.1).collect())),
            ])
        }
        "exact:confined_first_break" => {
            let (kn, ks) = knks();
            let s = theory::confined_first_break_stress_pa(
                p.lattice(),
                kn,
                ks,
                p.num("radius_m"),
                p.num("thickness_m"),
                p.num("tensile_strength_n"),
                p.num("shear_strength_n"),
            );
            one("stress_pa", s)
        }
        "exact:scc_box_modulus" => one(
            "modulus_pa",
            theory::scc_box_confined_modulus_pa(
                p.int("rows"),
                p.num("kn_n_per_m"),
                p.num("wall_kn_n_per_m"),
                p.num("thickness_m"),
            ),
        ),
        "static:scc_box" | "static:regression" => {
            let kind = if source == "static:scc_box" { LatticeKind::Scc } else { p.lattice() };
            let (kn, ks) = knks();
            let s = scene(
                kind,
                p.int("columns"),
                p.int("rows"),
                p.num("radius_m"),
                p.num("thickness_m"),
                kn,
                ks,
                p.num("wall_kn_n_per_m"),
                p.load(),
                p.num("strain"),
                Some((p.num("tensile_strength_n"), p.num("shear_strength_n"))),
            );
            s.validate().unwrap_or_else(|e| panic!("case {}: scene invalid: {e}", p.id));
            let (rep, _, sol) = lab::run_static(&s).unwrap_or_else(|e| panic!("case {}: solve failed: {e}", p.id));
            let mut out = BTreeMap::from([
                ("apparent_modulus_pa", Actual::Num(rep.apparent_modulus_pa)),
                ("relative_residual_max", Actual::AtMost(sol.relative_residual)),
            ]);
            if let Some(fb) = rep.first_break_stress_pa {
                out.insert("first_break_stress_pa", Actual::Num(fb));
            }
            out
        }
        "calibrate:exact" | "calibrate:paper" => {
            let flavour =
                if source == "calibrate:exact" { Flavour::Exact { plane: p.plane() } } else { Flavour::Paper };
            let m = calibrate::calibrate(p.lattice(), &p.macro_props(), flavour)
                .unwrap_or_else(|e| panic!("case {}: calibrate failed: {e}", p.id));
            micro_out(&m)
        }
        "calibrate:unreachable" => {
            match calibrate::calibrate(p.lattice(), &p.macro_props(), Flavour::Exact { plane: p.plane() }) {
                Err(Error::PoissonUnreachable { max, .. }) => BTreeMap::from([
                    ("error", Actual::Text("poisson_unreachable".into())),
                    ("max_poisson", Actual::Num(max)),
                ]),
                Err(e) => BTreeMap::from([("error", Actual::Text(format!("other error: {e}")))]),
                Ok(m) => BTreeMap::from([("error", Actual::Text(format!("no error: {m:?}")))]),
            }
        }
        "interface:rule" | "table2:interface" => {
            one("k_n_per_m", p.rule().combine(p.num("k1_n_per_m"), p.num("k2_n_per_m")))
        }
        "homogenise:periodic" => {
            let (kn, ks) = knks();
            let cell = PeriodicLattice::new(p.lattice(), p.int("columns"), p.int("rows"), p.num("radius_m"))
                .unwrap_or_else(|e| panic!("case {}: {e}", p.id));
            let h = homogenise(&cell, kn, ks, p.num("thickness_m")).unwrap_or_else(|e| panic!("case {}: {e}", p.id));
            BTreeMap::from([
                ("voigt_stiffness_pa", Actual::Mat(h.stiffness.c.iter().map(|r| r.to_vec()).collect())),
                ("max_fluctuation_over_r", Actual::Num(h.max_fluctuation_over_r)),
            ])
        }
        other => panic!("case {}: unknown source `{other}` (add a dispatcher; no vector may be skipped)", p.id),
    }
}

fn within(actual: f64, expected: f64, rel: f64, abs: f64, scale: f64) -> bool {
    (actual - expected).abs() <= abs.max(rel * scale) && actual.is_finite() == expected.is_finite()
}

fn as_vec(v: &Value) -> Option<Vec<f64>> {
    v.as_array()?.iter().map(Value::as_f64).collect()
}

/// Check one expected quantity; `Err` describes the mismatch.
fn compare(actual: &Actual, expected: &Value, rel: f64, abs: f64) -> Result<(), String> {
    let fail = || Err(format!("expected {expected}, got {}", describe(actual)));
    match actual {
        Actual::Num(a) => match expected.as_f64() {
            Some(e) if within(*a, e, rel, abs, e.abs()) => Ok(()),
            _ => fail(),
        },
        Actual::AtMost(a) => match expected.as_f64() {
            Some(e) if *a <= e => Ok(()),
            _ => fail(),
        },
        Actual::Text(a) => {
            if expected.as_str() == Some(a.as_str()) {
                Ok(())
            } else {
                fail()
            }
        }
        Actual::Vec(a) => match as_vec(expected) {
            Some(e) if e.len() == a.len() && a.iter().zip(&e).all(|(x, y)| within(*x, *y, rel, abs, y.abs())) => Ok(()),
            _ => fail(),
        },
        Actual::Mat(a) => {
            let e: Option<Vec<Vec<f64>>> = expected.as_array().and_then(|rows| rows.iter().map(as_vec).collect());
            let Some(e) = e else { return fail() };
            let scale = e.iter().flatten().fold(0.0f64, |m, v| m.max(v.abs()));
            let ok = e.len() == a.len()
                && a.iter().zip(&e).all(|(ra, re)| {
                    ra.len() == re.len() && ra.iter().zip(re).all(|(x, y)| within(*x, *y, rel, abs, scale))
                });
            if ok { Ok(()) } else { fail() }
        }
    }
}

fn describe(a: &Actual) -> String {
    match a {
        Actual::Num(x) | Actual::AtMost(x) => format!("{x:e}"),
        Actual::Vec(v) => format!("{v:?}"),
        Actual::Mat(m) => format!("{m:?}"),
        Actual::Text(s) => s.clone(),
    }
}

fn load_cases() -> Value {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/spec/cases.json");
    let text = std::fs::read_to_string(path).expect("spec/cases.json readable");
    serde_json::from_str(&text).expect("spec/cases.json is valid JSON")
}

#[test]
fn every_spec_case_holds() {
    let doc = load_cases();
    assert_eq!(doc["schema"], "hcpdem-cases/1");
    let cases = doc["cases"].as_array().expect("cases array");
    let mut failures = Vec::new();
    let mut ids = std::collections::BTreeSet::new();
    let mut sources = std::collections::BTreeSet::new();
    let mut checked = 0usize;
    for case in cases {
        let id = case["id"].as_str().expect("id");
        assert!(ids.insert(id.to_string()), "duplicate case id {id}");
        let source = case["source"].as_str().expect("source");
        sources.insert(source.to_string());
        assert!(case["note"].as_str().is_some_and(|n| !n.is_empty()), "case {id}: note missing");
        let tol = &case["tolerance"];
        assert!(tol["why"].as_str().is_some_and(|w| !w.is_empty()), "case {id}: tolerance without a reason");
        let rel = tol["rel"].as_f64().unwrap_or(0.0);
        let abs = tol["abs"].as_f64().unwrap_or(0.0);
        assert!(rel > 0.0 || abs > 0.0, "case {id}: no tolerance");
        let inputs = Inputs { id, map: case["inputs"].as_object().expect("inputs object") };
        let actual = dispatch(source, &inputs);
        let expected = case["expected"].as_object().expect("expected object");
        assert!(!expected.is_empty(), "case {id}: nothing expected");
        for (name, e) in expected {
            checked += 1;
            match actual.get(name.as_str()) {
                None => failures.push(format!("{id}: `{name}` is not produced by source {source}")),
                Some(a) => {
                    if let Err(msg) = compare(a, e, rel, abs) {
                        failures.push(format!("{id}: {name}: {msg} (rel {rel:e}, abs {abs:e})"));
                    }
                }
            }
        }
    }
    assert!(failures.is_empty(), "{} of {checked} checks failed:\n{}", failures.len(), failures.join("\n"));
    // every equation and Table 2 formula of the paper has at least one vector
    let required = [
        "EQ05",
        "EQ06",
        "EQ10",
        "EQ12",
        "EQ16",
        "EQ17",
        "EQ19",
        "EQ20",
        "EQ21",
        "EQ22",
        "EQ22T",
        "EQ23",
        "T2NU",
        "T2SIG",
        "T2TAU",
        "T2KSTAR",
        "T2KN",
        "T2KS",
        "T2TF",
        "T2SF",
        "exact:hcp_lame",
        "exact:hcp_young",
        "exact:hcp_poisson",
        "exact:hcp_constrained",
        "exact:hcp_direction",
        "exact:scc_stiffness",
        "exact:scc_direction",
        "exact:confined_first_break",
        "exact:scc_box_modulus",
        "static:scc_box",
        "static:regression",
        "calibrate:exact",
        "calibrate:paper",
        "calibrate:unreachable",
        "interface:rule",
        "table2:interface",
        "homogenise:periodic",
    ];
    for s in required {
        assert!(sources.contains(s), "no vector for source {s}");
    }
    assert!(checked > 300, "only {checked} checks: the file lost vectors");
}

#[test]
fn an_unknown_source_is_a_failure_not_a_skip() {
    let map = serde_json::Map::new();
    let p = Inputs { id: "synthetic", map: &map };
    let r = std::panic::catch_unwind(|| dispatch("EQ99", &p).len());
    assert!(r.is_err(), "an unknown source must fail");
}

#[test]
fn a_wrong_expected_value_is_caught() {
    // the comparison must be able to fail: 1 vs 1 + 2e-13 at rel 1e-13
    assert!(compare(&Actual::Num(1.0), &serde_json::json!(1.0 + 2e-13), 1e-13, 0.0).is_err());
    assert!(compare(&Actual::Num(1.0), &serde_json::json!(1.0 + 5e-14), 1e-13, 0.0).is_ok());
    assert!(compare(&Actual::AtMost(2e-12), &serde_json::json!(1e-12), 0.0, 0.0).is_err());
    assert!(compare(&Actual::Num(f64::NAN), &serde_json::json!(1.0), 1.0, 1.0).is_err());
}
