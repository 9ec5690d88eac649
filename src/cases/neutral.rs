//! The neutral case format (`spec/cases-export.md`): a case as plain JSON (and CSV tables) that a
//! code in any language reads without TOML or Rust, with the oracle's expected values.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::generated::BoxSetup;
use super::grade::{Method, Quantity, Scale, tolerance};
use super::suite::{Origin, SuiteCase};
use crate::contact::{BondCheck, BondStrength, ContactLaw};
use crate::error::{Error, Result, check_positive};
use crate::fsio;
use crate::lab;
use crate::model::{BallContact, Balls, Model, Wall, WallContact, check_law};
use crate::scene::{LoadKind, Scene};
use crate::statics::{StaticSolution, has_unilateral, solve_unilateral};

/// Schema tag of a case file.
pub const CASE_SCHEMA: &str = "hcpdem-neutral-case/1";
/// Schema tag of the index file.
pub const INDEX_SCHEMA: &str = "hcpdem-neutral-index/1";

/// Balls as columns (index = ball id, 0-based).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct NeutralBalls {
    /// Centre x, m.
    pub x_m: Vec<f64>,
    /// Centre y, m.
    pub y_m: Vec<f64>,
    /// Radius, m.
    pub radius_m: Vec<f64>,
    /// Group index into `group_names`.
    pub group: Vec<u32>,
}

/// A ball–ball contact with its law written out (no law table to look up).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct NeutralContact {
    /// Lower ball id.
    pub i: u32,
    /// Higher ball id.
    pub j: u32,
    /// Normal stiffness, N/m.
    pub kn_n_per_m: f64,
    /// Shear stiffness, N/m.
    pub ks_n_per_m: f64,
    /// Coulomb friction of the unbonded contact.
    pub friction: f64,
    /// Bonded at the start (PFC contact bond: carries tension, no slip).
    pub bonded: bool,
    /// Bond tensile strength, N (`null`: unbreakable).
    pub tensile_strength_n: Option<f64>,
    /// Bond shear strength, N (`null`: unbreakable).
    pub shear_strength_n: Option<f64>,
}

/// A rigid frictionless straight wall.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct NeutralWall {
    /// Name (`bottom`, `top`, `left`, `right`).
    pub name: String,
    /// A point of the wall line at the start, m.
    pub point_m: [f64; 2],
    /// Inward unit normal.
    pub normal: [f64; 2],
    /// Wall–ball normal spring stiffness, N/m.
    pub kn_n_per_m: f64,
}

/// A ball–wall contact.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct NeutralWallContact {
    /// Wall index.
    pub wall: u32,
    /// Ball id.
    pub ball: u32,
    /// `true`: a linear spring about the initial geometry that carries tension (every box case).
    pub bilateral: bool,
}

/// The load: rigid wall displacements and how the response is measured.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct NeutralLoad {
    /// `confined_compression` or `confined_tension`.
    pub kind: LoadKind,
    /// Nominal strain `|Δ|/H`.
    pub strain: f64,
    /// Final rigid displacement of each wall, m (same order as `walls`).
    pub wall_displacement_m: Vec<[f64; 2]>,
    /// Index of the wall whose force is measured (the moving top wall).
    pub measured_wall: u32,
    /// Box width `W`, m (stress = force/(W·t)).
    pub width_m: f64,
    /// Box height `H`, m (the top wall moves by `strain·H`).
    pub height_m: f64,
}

/// The first bond to reach its strength under proportional loading.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct NeutralFirstBreak {
    /// Lower ball id.
    pub i: u32,
    /// Higher ball id.
    pub j: u32,
    /// `tensile_break` or `shear_break`.
    pub mode: BondCheck,
}

/// What the oracle says.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct NeutralExpected {
    /// Top-wall stress over strain, Pa.
    pub apparent_modulus_pa: f64,
    /// Force the balls exert on the measured wall against its motion, N (> 0 when resisting).
    pub top_wall_force_n: f64,
    /// Stress at which the first bond reaches a strength, scaling the solved forces linearly, Pa
    /// (only for cases with bonds that can break under this load).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub first_break_stress_pa: Option<f64>,
    /// The contact that breaks first (information, not graded).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub first_break: Option<NeutralFirstBreak>,
    /// Normal force of each contact at the imposed strain, N, tension positive.
    pub contact_fn_n: Vec<f64>,
    /// Shear force of each contact, N (sign convention in `spec/cases-export.md`).
    pub contact_fs_n: Vec<f64>,
    /// Where each expected scalar comes from.
    pub source: BTreeMap<String, String>,
}

/// One row of the tolerance table shipped with a case.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct NeutralTolerance {
    /// Quantity name (`contact.*` for every contact force).
    pub quantity: String,
    /// `static` or `dynamic`.
    pub method: Method,
    /// Relative tolerance: pass when `|got − expected| ≤ rel · scale`.
    pub rel: f64,
    /// What `rel` multiplies.
    pub scale: Scale,
    /// Why.
    pub why: String,
}

/// A case in the neutral format.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct NeutralCase {
    /// [`CASE_SCHEMA`].
    pub schema: String,
    /// Case id (what a results file names).
    pub id: String,
    /// Human title.
    pub title: String,
    /// Where it comes from.
    pub origin: Origin,
    /// Out-of-plane thickness `t`, m.
    pub thickness_m: f64,
    /// Balls.
    pub balls: NeutralBalls,
    /// Group names.
    pub group_names: Vec<String>,
    /// Ball–ball contacts, sorted by `(i, j)`.
    pub contacts: Vec<NeutralContact>,
    /// Walls.
    pub walls: Vec<NeutralWall>,
    /// Ball–wall contacts, sorted by `(wall, ball)`.
    pub wall_contacts: Vec<NeutralWallContact>,
    /// The load.
    pub load: NeutralLoad,
    /// Quantities a results file must give for this case.
    pub required: Vec<String>,
    /// The oracle's values.
    pub expected: NeutralExpected,
    /// Tolerances per quantity and method.
    pub tolerances: Vec<NeutralTolerance>,
}

/// Whether `first_break_stress_pa` is a graded quantity of a box scene: it has bonds and is pulled.
/// (In compression only a shear strength could be reached, and the spec scenes set it to 1e30 N
/// precisely so that it never is.)
pub fn first_break_graded(scene: &Scene) -> bool {
    scene.bonds.is_some() && scene.load.kind == LoadKind::ConfinedTension
}

const ORACLE: &str = "hcpdem static oracle (lab::run_static: linear small-strain stiffness solve, sparse Cholesky)";
const ORACLE_UNILATERAL: &str = "hcpdem static oracle (statics::solve_unilateral: the unbonded contacts compression-only \
    and frictionless, an active-set iteration of linear small-strain solves)";

/// The static oracle's answer for a box setup: the solution (every contact's forces, the wall
/// forces) and the gauge load, N. A model with compression-only contacts (unbonded ball–ball
/// contacts, unilateral wall contacts) is solved by [`crate::statics::solve_unilateral`], any
/// other by [`LinearStatic`](crate::exec::LinearStatic).
pub fn oracle_solve(setup: &BoxSetup) -> Result<(StaticSolution, f64)> {
    let model = &setup.model;
    let protocol = &setup.static_protocol;
    if !has_unilateral(model) {
        let (m, sol) =
            crate::exec::LinearStatic::new(setup.rotation).run_with_solution(model, protocol, &mut lab::Quiet)?;
        return Ok((sol, m.load_n));
    }
    protocol.check(model)?;
    let disp = lab::static_displacements(model, protocol)?;
    let sol = solve_unilateral(model, &disp, setup.rotation)?.solution;
    let d = protocol.gauge.direction;
    let mut sum = 0.0;
    for &w in &protocol.gauge.walls {
        let f = sol.wall_force_n[w as usize];
        sum += f[0] * d[0] + f[1] * d[1];
    }
    Ok((sol, -sum))
}

impl NeutralCase {
    /// Build the neutral case of a suite case: runs the static oracle.
    pub fn of(case: &SuiteCase) -> Result<(Self, StaticSolution)> {
        let setup = case.setup()?;
        let (sol, load_n) = oracle_solve(&setup)?;
        let model = &setup.model;
        let disp = lab::static_displacements(model, &setup.static_protocol)?;
        let measured_wall = model.wall_index("top").unwrap_or(1) as u32;
        let stress_pa = load_n / (setup.width_m * model.thickness_m);
        let oracle_first_break = lab::first_break(model, &sol.contact_fn_n, &sol.contact_fs_n);
        let oracle_label = if has_unilateral(model) { ORACLE_UNILATERAL } else { ORACLE };
        let mut source = BTreeMap::new();
        let mut pick = |name: &str, oracle: f64| match case.stated.get(name) {
            Some(&v) => {
                let label = match &case.origin {
                    Origin::SpecCase { id, source: src } => {
                        let how = if src == "static:regression" {
                            "regression value of hcpdem's static oracle, not an independent closed form"
                        } else {
                            "closed form computed independently of hcpdem"
                        };
                        format!("spec/cases.json {id} ({how})")
                    }
                    _ => case.stated_source.get(name).cloned().unwrap_or_else(|| "stated by the case".into()),
                };
                source.insert(name.to_string(), label);
                v
            }
            None => {
                source.insert(name.to_string(), oracle_label.to_string());
                oracle
            }
        };
        let apparent_modulus_pa = pick("apparent_modulus_pa", stress_pa / setup.strain);
        let top_wall_force_n = pick("top_wall_force_n", load_n);
        let first_break_stress_pa = if first_break_graded(&case.scene) {
            oracle_first_break.as_ref().map(|(factor, _)| pick("first_break_stress_pa", factor * stress_pa))
        } else {
            None
        };
        let first_break = first_break_stress_pa.and(oracle_first_break.as_ref()).map(|(_, b)| NeutralFirstBreak {
            i: b.i,
            j: b.j,
            mode: b.mode,
        });
        source.insert("contact_fn_n, contact_fs_n".into(), oracle_label.into());
        let mut required: Vec<Quantity> = vec![Quantity::ApparentModulus, Quantity::TopWallForce];
        if first_break_stress_pa.is_some() {
            required.push(Quantity::FirstBreakStress);
        }
        let strain = setup.strain;
        let tolerances = required
            .iter()
            .chain(&[Quantity::ContactNormal { i: 0, j: 0 }])
            .flat_map(|q| {
                [Method::Static, Method::Dynamic].map(|m| {
                    let t = tolerance(q, m, strain);
                    NeutralTolerance {
                        quantity: if q.is_contact() { "contact.*".into() } else { q.name() },
                        method: m,
                        rel: t.rel,
                        scale: t.scale,
                        why: t.why.to_string(),
                    }
                })
            })
            .collect();
        let neutral = NeutralCase {
            schema: CASE_SCHEMA.into(),
            id: case.id.clone(),
            title: case.title.clone(),
            origin: case.origin.clone(),
            thickness_m: model.thickness_m,
            balls: NeutralBalls {
                x_m: model.balls.x_m.clone(),
                y_m: model.balls.y_m.clone(),
                radius_m: model.balls.radius_m.clone(),
                group: model.balls.group.clone(),
            },
            group_names: model.group_names.clone(),
            contacts: model
                .contacts
                .iter()
                .map(|c| {
                    let law = &model.laws[c.law as usize];
                    NeutralContact {
                        i: c.i,
                        j: c.j,
                        kn_n_per_m: law.kn_n_per_m,
                        ks_n_per_m: law.ks_n_per_m,
                        friction: law.friction,
                        bonded: c.bonded,
                        tensile_strength_n: law.bond.map(|b| b.tensile_n),
                        shear_strength_n: law.bond.map(|b| b.shear_n),
                    }
                })
                .collect(),
            walls: model
                .walls
                .iter()
                .map(|w| NeutralWall {
                    name: w.name.clone(),
                    point_m: w.point_m,
                    normal: w.normal,
                    kn_n_per_m: w.kn_n_per_m,
                })
                .collect(),
            wall_contacts: model
                .wall_contacts
                .iter()
                .map(|w| NeutralWallContact { wall: w.wall, ball: w.ball, bilateral: w.bilateral })
                .collect(),
            load: NeutralLoad {
                kind: setup.load,
                strain,
                wall_displacement_m: disp,
                measured_wall,
                width_m: setup.width_m,
                height_m: setup.height_m,
            },
            required: required.iter().map(Quantity::name).collect(),
            expected: NeutralExpected {
                apparent_modulus_pa,
                top_wall_force_n,
                first_break_stress_pa,
                first_break,
                contact_fn_n: sol.contact_fn_n.clone(),
                contact_fs_n: sol.contact_fs_n.clone(),
                source,
            },
            tolerances,
        };
        Ok((neutral, sol))
    }

    /// The [`Model`] this case describes (laws rebuilt from the per-contact values, in order of
    /// first appearance). Every field is checked; an error names it.
    pub fn to_model(&self) -> Result<Model> {
        let b = &self.balls;
        let n = b.x_m.len();
        if b.y_m.len() != n || b.radius_m.len() != n || b.group.len() != n {
            return Err(Error::Invalid(format!(
                "case {}: balls.x_m, y_m, radius_m and group must have the same length ({n}, {}, {}, {})",
                self.id,
                b.y_m.len(),
                b.radius_m.len(),
                b.group.len()
            )));
        }
        check_positive("thickness_m", self.thickness_m)?;
        for k in 0..n {
            check_positive(&format!("balls.radius_m[{k}]"), b.radius_m[k])?;
            if !(b.x_m[k].is_finite() && b.y_m[k].is_finite()) {
                return Err(Error::Invalid(format!("case {}: balls[{k}] has a non-finite centre", self.id)));
            }
            if b.group[k] as usize >= self.group_names.len() {
                return Err(Error::Invalid(format!(
                    "case {}: balls.group[{k}] = {} but there are {} group_names",
                    self.id,
                    b.group[k],
                    self.group_names.len()
                )));
            }
        }
        let mut laws: Vec<ContactLaw> = Vec::new();
        let mut contacts = Vec::with_capacity(self.contacts.len());
        for (k, c) in self.contacts.iter().enumerate() {
            if c.i >= c.j || c.j as usize >= n {
                return Err(Error::Invalid(format!(
                    "case {}: contacts[{k}] = ({}, {}): need i < j < {n} (the number of balls)",
                    self.id, c.i, c.j
                )));
            }
            let bond = match (c.tensile_strength_n, c.shear_strength_n) {
                (Some(tensile_n), Some(shear_n)) => Some(BondStrength { tensile_n, shear_n }),
                (None, None) => None,
                _ => {
                    return Err(Error::Invalid(format!(
                        "case {}: contacts[{k}]: give both tensile_strength_n and shear_strength_n, or neither",
                        self.id
                    )));
                }
            };
            let law = ContactLaw { kn_n_per_m: c.kn_n_per_m, ks_n_per_m: c.ks_n_per_m, friction: c.friction, bond };
            check_law(&format!("contacts[{k}]"), &law)?;
            let index = laws.iter().position(|l| *l == law).unwrap_or_else(|| {
                laws.push(law);
                laws.len() - 1
            });
            contacts.push(BallContact { i: c.i, j: c.j, law: index as u32, bonded: c.bonded });
        }
        if contacts.windows(2).any(|w| (w[0].i, w[0].j) >= (w[1].i, w[1].j)) {
            return Err(Error::Invalid(format!("case {}: contacts must be sorted by (i, j) without repeats", self.id)));
        }
        if laws.is_empty() {
            return Err(Error::Invalid(format!("case {}: no contacts", self.id)));
        }
        let walls = self
            .walls
            .iter()
            .enumerate()
            .map(|(k, w)| {
                check_positive(&format!("walls[{k}].kn_n_per_m"), w.kn_n_per_m)?;
                Ok(Wall {
                    name: w.name.clone(),
                    point_m: w.point_m,
                    normal: w.normal,
                    kn_n_per_m: w.kn_n_per_m,
                    segment_m: None,
                    ks_n_per_m: 0.0,
                    friction: 0.0,
                })
            })
            .collect::<Result<Vec<_>>>()?;
        let wall_contacts = self
            .wall_contacts
            .iter()
            .enumerate()
            .map(|(k, w)| {
                if w.wall as usize >= walls.len() || w.ball as usize >= n {
                    return Err(Error::Invalid(format!(
                        "case {}: wall_contacts[{k}] = (wall {}, ball {}) is out of range",
                        self.id, w.wall, w.ball
                    )));
                }
                Ok(WallContact { wall: w.wall, ball: w.ball, bilateral: w.bilateral })
            })
            .collect::<Result<Vec<_>>>()?;
        let groups = self.group_names.len();
        // a contact that forms later takes the law of the first initial contact between its groups
        let mut group_laws = vec![0u32; groups * groups];
        for c in contacts.iter().rev() {
            let (gi, gj) = (b.group[c.i as usize] as usize, b.group[c.j as usize] as usize);
            group_laws[gi * groups + gj] = c.law;
            group_laws[gj * groups + gi] = c.law;
        }
        Ok(Model {
            thickness_m: self.thickness_m,
            balls: Balls {
                x_m: b.x_m.clone(),
                y_m: b.y_m.clone(),
                radius_m: b.radius_m.clone(),
                group: b.group.clone(),
            },
            group_names: self.group_names.clone(),
            laws,
            group_laws,
            contacts,
            walls,
            wall_contacts,
            fixed: Vec::new(),
        })
    }

    /// Read a case file (`case.json`).
    pub fn read(path: &Path) -> Result<Self> {
        let bytes = super::results::read_capped(path, super::results::RESULTS_MAX_BYTES)?;
        let text =
            String::from_utf8(bytes).map_err(|e| Error::Invalid(format!("{}: not UTF-8 text: {e}", path.display())))?;
        let case: NeutralCase = serde_json::from_str(&text)
            .map_err(|e| Error::Invalid(format!("{}: not a neutral case: {e}", path.display())))?;
        if case.schema != CASE_SCHEMA {
            return Err(Error::Invalid(format!(
                "{}: schema `{}`, expected `{CASE_SCHEMA}`",
                path.display(),
                case.schema
            )));
        }
        Ok(case)
    }

    /// Write `case.json` and the CSV tables into `dir` (created). Returns the files written.
    pub fn write(&self, dir: &Path) -> Result<Vec<PathBuf>> {
        std::fs::create_dir_all(dir).map_err(|e| io_error(dir, &e))?;
        let json = serde_json::to_string(self).map_err(|e| Error::Invalid(format!("serialising {}: {e}", self.id)))?;
        let mut files = vec![write_file(&dir.join("case.json"), json.as_bytes())?];
        let b = &self.balls;
        files.push(write_csv(&dir.join("balls.csv"), "id,x_m,y_m,radius_m,group", b.x_m.len(), |k| {
            format!("{k},{:e},{:e},{:e},{}", b.x_m[k], b.y_m[k], b.radius_m[k], b.group[k])
        })?);
        let opt = |v: Option<f64>| v.map_or(String::new(), |x| format!("{x:e}"));
        files.push(write_csv(
            &dir.join("contacts.csv"),
            "index,i,j,kn_n_per_m,ks_n_per_m,friction,bonded,tensile_strength_n,shear_strength_n",
            self.contacts.len(),
            |k| {
                let c = &self.contacts[k];
                format!(
                    "{k},{},{},{:e},{:e},{:e},{},{},{}",
                    c.i,
                    c.j,
                    c.kn_n_per_m,
                    c.ks_n_per_m,
                    c.friction,
                    c.bonded,
                    opt(c.tensile_strength_n),
                    opt(c.shear_strength_n)
                )
            },
        )?);
        let disp = &self.load.wall_displacement_m;
        files.push(write_csv(
            &dir.join("walls.csv"),
            "index,name,point_x_m,point_y_m,normal_x,normal_y,kn_n_per_m,displacement_x_m,displacement_y_m",
            self.walls.len(),
            |k| {
                let w = &self.walls[k];
                let d = disp.get(k).copied().unwrap_or([0.0; 2]);
                format!(
                    "{k},{},{:e},{:e},{:e},{:e},{:e},{:e},{:e}",
                    w.name, w.point_m[0], w.point_m[1], w.normal[0], w.normal[1], w.kn_n_per_m, d[0], d[1]
                )
            },
        )?);
        files.push(write_csv(&dir.join("wall_contacts.csv"), "wall,ball,bilateral", self.wall_contacts.len(), |k| {
            let w = &self.wall_contacts[k];
            format!("{},{},{}", w.wall, w.ball, w.bilateral)
        })?);
        let e = &self.expected;
        files.push(write_csv(
            &dir.join("expected_contact_forces.csv"),
            "index,i,j,fn_n,fs_n",
            self.contacts.len(),
            |k| {
                let c = &self.contacts[k];
                format!("{k},{},{},{:e},{:e}", c.i, c.j, e.contact_fn_n[k], e.contact_fs_n[k])
            },
        )?);
        Ok(files)
    }
}

fn io_error(path: &Path, e: &std::io::Error) -> Error {
    Error::Invalid(format!("{}: {e}", path.display()))
}

/// Write a file, checked and synced (inside an export's staging directory: the set is swapped in
/// whole by [`fsio::OutputSet::commit`]).
fn write_file(path: &Path, bytes: &[u8]) -> Result<PathBuf> {
    fsio::write_file(path, bytes)?;
    Ok(path.to_path_buf())
}

fn write_csv(path: &Path, header: &str, rows: usize, row: impl Fn(usize) -> String) -> Result<PathBuf> {
    let mut text = String::with_capacity(64 * (rows + 1));
    text.push_str(header);
    text.push('\n');
    for k in 0..rows {
        text.push_str(&row(k));
        text.push('\n');
    }
    write_file(path, text.as_bytes())
}

/// One entry of `index.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct IndexEntry {
    /// Case id.
    pub id: String,
    /// Title.
    pub title: String,
    /// Directory of the case, relative to the index.
    pub dir: String,
    /// Balls.
    pub balls: usize,
    /// Ball–ball contacts.
    pub contacts: usize,
    /// Whether any contact has `ks > 0` (then ball rotations must be modelled).
    pub needs_rotation: bool,
    /// Quantities a results file must give.
    pub required: Vec<String>,
}

/// `index.json`: the list of exported cases.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Index {
    /// [`INDEX_SCHEMA`].
    pub schema: String,
    /// Where the format is documented.
    pub documentation: String,
    /// The crate version that wrote the export.
    pub hcpdem_version: String,
    /// The cases.
    pub cases: Vec<IndexEntry>,
    /// Where the dynamic cases' format is documented (with dynamic cases only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub dynamic_documentation: Option<String>,
    /// The dynamic cases (spec/cases-dynamic.md), absent when the export has none.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub dynamic_cases: Vec<super::DynamicIndexEntry>,
}

/// The kind of the output set `hcpdem cases export` writes (see [`fsio::OutputSet::create_of_kind`]):
/// an export replaces only an earlier export, whatever cases either holds.
pub const EXPORT_KIND: &str = "hcpdem cases export";

/// Export every case of `cases` into `dir`: `index.json` and one directory per case, written as
/// one [`fsio::OutputSet`] (see [`export_all`]). Returns the index.
pub fn export(dir: &Path, cases: &[SuiteCase]) -> Result<Index> {
    export_all(dir, cases, &[])
}

/// Export the static `cases` and the dynamic cases `dynamic` (spec/cases-dynamic.md) into `dir`:
/// `index.json` (`cases`, and `dynamic_cases` when there are any) and one directory per case,
/// written as one [`fsio::OutputSet`]: everything goes to a staging directory beside `dir`, which
/// is swapped in only when every case is written, so an interrupted or failed export leaves the
/// old `dir` whole (never some cases without `index.json`). An existing `dir` that is neither
/// empty nor an earlier export holding only its own files is refused before anything is written.
/// Returns the index.
pub fn export_all(dir: &Path, cases: &[SuiteCase], dynamic: &[super::DynamicCase]) -> Result<Index> {
    let mut names: Vec<&str> = vec!["index.json"];
    names.extend(cases.iter().map(|c| c.id.as_str()));
    names.extend(dynamic.iter().map(|c| c.id.as_str()));
    let mut set = fsio::OutputSet::create_of_kind(dir, EXPORT_KIND, &names)?;
    let mut entries = Vec::with_capacity(cases.len());
    for case in cases {
        let (neutral, _) = NeutralCase::of(case)?;
        neutral.write(&set.path(&case.id))?;
        entries.push(IndexEntry {
            id: case.id.clone(),
            title: case.title.clone(),
            dir: case.id.clone(),
            balls: neutral.balls.x_m.len(),
            contacts: neutral.contacts.len(),
            needs_rotation: neutral.contacts.iter().any(|c| c.ks_n_per_m != 0.0),
            required: neutral.required.clone(),
        });
    }
    let dynamic_cases = dynamic
        .iter()
        .map(|case| super::dynamic::write_dynamic_case(&set.path(&case.id), case))
        .collect::<Result<_>>()?;
    let index = Index {
        schema: INDEX_SCHEMA.into(),
        documentation: "spec/cases-export.md (hcpdem repository)".into(),
        hcpdem_version: env!("CARGO_PKG_VERSION").into(),
        cases: entries,
        dynamic_documentation: (!dynamic.is_empty()).then(|| "spec/cases-dynamic.md (hcpdem repository)".into()),
        dynamic_cases,
    };
    let json = serde_json::to_string_pretty(&index).map_err(|e| Error::Invalid(format!("index: {e}")))?;
    set.write("index.json", json.as_bytes())?;
    set.commit()?;
    Ok(index)
}
