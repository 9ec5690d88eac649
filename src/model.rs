//! The model both solvers consume: balls (structure of arrays), groups, contacts with their law,
//! walls and ball–wall contacts. Built from a lattice (here) or from a specimen.

use serde::{Deserialize, Serialize};

use crate::contact::{BondStrength, ContactLaw};
use crate::error::{Error, Result, check_non_negative, check_positive};
use crate::lattice::{BoxLattice, Side};

/// Balls as a structure of arrays (index = ball id).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Balls {
    /// Centre x, m.
    pub x_m: Vec<f64>,
    /// Centre y, m.
    pub y_m: Vec<f64>,
    /// Radius, m.
    pub radius_m: Vec<f64>,
    /// Group (phase) id, an index into [`Model::group_names`].
    pub group: Vec<u32>,
}

impl Balls {
    /// Number of balls.
    pub fn len(&self) -> usize {
        self.x_m.len()
    }
    /// True when there are no balls.
    pub fn is_empty(&self) -> bool {
        self.x_m.is_empty()
    }
}

/// A ball–ball contact present at the start, with the index of its law in [`Model::laws`] and its
/// bond state.
///
/// A bonded contact (PFC contact bond) carries tension and does not slip; it breaks when a force
/// exceeds its law's [`ContactLaw::bond`] strengths — never when the law has none (a *glued*
/// contact: the linear spring both oracles share). An unbonded contact is a frictional,
/// compression-only contact ([`crate::contact::update_linear_bond`]). Both solvers read this flag;
/// there is no solver-side override.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, PartialOrd, Ord)]
pub struct BallContact {
    /// Lower ball id.
    pub i: u32,
    /// Higher ball id.
    pub j: u32,
    /// Law index.
    pub law: u32,
    /// Bonded at the start (default `true`).
    #[serde(default = "yes")]
    pub bonded: bool,
}

fn yes() -> bool {
    true
}

/// A rigid straight wall: the line through `point_m` with inward unit normal `normal`
/// (pointing into the domain), or, when `segment_m` is given, the finite segment between its two
/// end points (which must lie on that line). Walls are frictionless unless `friction > 0` (then a
/// shear spring `ks_n_per_m` with Coulomb slip acts at compressive contacts; DEM only — the static
/// oracle's walls carry normal force).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Wall {
    /// Name used in reports (`bottom`, `top`, …).
    pub name: String,
    /// A point of the wall line at the start, m.
    pub point_m: [f64; 2],
    /// Inward unit normal.
    pub normal: [f64; 2],
    /// Wall–ball normal stiffness, N/m.
    pub kn_n_per_m: f64,
    /// Optional finite extent: the end points of the wall segment at the start, m (on the line
    /// through `point_m` ⟂ `normal`). `None` (the default, and what every box scene uses): an
    /// infinite line. The DEM measures a ball against the segment (end caps act as points); the
    /// static oracle uses only the line and the model's initial wall contacts.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub segment_m: Option<[[f64; 2]; 2]>,
    /// Wall–ball shear stiffness, N/m (default 0: a frictionless wall). Used only with
    /// `friction > 0`: an incremental shear spring at the contact point, capped by Coulomb slip.
    #[serde(default)]
    pub ks_n_per_m: f64,
    /// Coulomb friction coefficient of the wall–ball contacts (default 0: frictionless).
    #[serde(default)]
    pub friction: f64,
}

/// A ball–wall contact present at the start.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, PartialOrd, Ord)]
pub struct WallContact {
    /// Wall index into [`Model::walls`].
    pub wall: u32,
    /// Ball id.
    pub ball: u32,
    /// `true` (default, every box scene): a linear spring about the initial geometry that carries
    /// tension and never breaks (so a confined box can be pulled). `false`: a compression-only
    /// contact whose force is `k_n·min(gap, 0)` from the current geometry (loading platens).
    #[serde(default = "yes")]
    pub bilateral: bool,
}

/// Everything a solver needs to know about the bodies and their interactions.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Model {
    /// Out-of-plane thickness `t`, m: forces are per ball of thickness `t`; stresses are force /
    /// (length · t).
    pub thickness_m: f64,
    /// Balls.
    pub balls: Balls,
    /// Names of the groups (phases), indexed by [`Balls::group`].
    pub group_names: Vec<String>,
    /// Contact laws.
    pub laws: Vec<ContactLaw>,
    /// `group_laws[g1 · n_groups + g2]`: the law of a contact between groups `g1` and `g2`
    /// (symmetric), used for contacts that form during a run.
    pub group_laws: Vec<u32>,
    /// Ball–ball contacts at the start, sorted by `(i, j)`, `i < j`.
    pub contacts: Vec<BallContact>,
    /// Walls.
    pub walls: Vec<Wall>,
    /// Ball–wall contacts at the start, sorted by `(wall, ball)`.
    pub wall_contacts: Vec<WallContact>,
    /// Supports: ball degrees of freedom held fixed (default none). Both solvers hold them: the
    /// static oracle removes them from the unknowns, the DEM keeps them at rest.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub fixed: Vec<BallFix>,
}

/// A support: which degrees of freedom of a ball are held at their initial values.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct BallFix {
    /// Ball id.
    pub ball: u32,
    /// Hold `x`.
    pub x: bool,
    /// Hold `y`.
    pub y: bool,
    /// Hold the rotation.
    pub rotation: bool,
}

impl Model {
    /// Law index of a contact between groups `g1` and `g2`.
    pub fn law_between(&self, g1: u32, g2: u32) -> u32 {
        let n = self.group_names.len();
        self.group_laws[g1 as usize * n + g2 as usize]
    }

    /// True when any law has a non-zero shear stiffness, i.e. ball rotations are coupled to the
    /// translations and must be modelled.
    pub fn needs_rotation(&self) -> bool {
        self.laws.iter().any(|l| l.ks_n_per_m != 0.0)
    }

    /// Index of the wall called `name`.
    pub fn wall_index(&self, name: &str) -> Option<usize> {
        self.walls.iter().position(|w| w.name == name)
    }

    /// A single-group model of a box lattice with its four walls and every lattice and wall
    /// contact; `wall_kn_n_per_m` is the wall–ball normal stiffness. Every lattice contact is
    /// bonded (with `law`'s strengths, unbreakable when it has none) and every wall contact is
    /// bilateral: the linear lattice of the paper's Section 2 tests.
    pub fn from_box_lattice(
        lattice: &BoxLattice,
        law: ContactLaw,
        wall_kn_n_per_m: f64,
        thickness_m: f64,
    ) -> Result<Self> {
        check_law("contacts", &law)?;
        check_positive("walls.kn_n_per_m", wall_kn_n_per_m)?;
        check_positive("lattice.thickness_m", thickness_m)?;
        let n = lattice.len();
        let balls = Balls {
            x_m: lattice.x_m.clone(),
            y_m: lattice.y_m.clone(),
            radius_m: vec![lattice.radius_m; n],
            group: vec![0; n],
        };
        let (w, h) = (lattice.width_m, lattice.height_m);
        let walls = Side::ALL
            .iter()
            .map(|side| {
                let (name, point_m, normal) = match side {
                    Side::Bottom => ("bottom", [0.0, 0.0], [0.0, 1.0]),
                    Side::Top => ("top", [0.0, h], [0.0, -1.0]),
                    Side::Left => ("left", [0.0, 0.0], [1.0, 0.0]),
                    Side::Right => ("right", [w, 0.0], [-1.0, 0.0]),
                };
                Wall {
                    name: name.to_string(),
                    point_m,
                    normal,
                    kn_n_per_m: wall_kn_n_per_m,
                    segment_m: None,
                    ks_n_per_m: 0.0,
                    friction: 0.0,
                }
            })
            .collect();
        let mut wall_contacts: Vec<WallContact> = lattice
            .wall_contacts
            .iter()
            .map(|&(ball, side)| WallContact {
                wall: Side::ALL.iter().position(|s| *s == side).unwrap_or(0) as u32,
                ball,
                bilateral: true,
            })
            .collect();
        wall_contacts.sort_unstable();
        Ok(Model {
            thickness_m,
            balls,
            group_names: vec!["ball".to_string()],
            laws: vec![law],
            group_laws: vec![0],
            contacts: lattice.contacts.iter().map(|&(i, j)| BallContact { i, j, law: 0, bonded: true }).collect(),
            walls,
            wall_contacts,
            fixed: Vec::new(),
        })
    }
}

/// Validate a contact law; `prefix` names the scene table in errors.
pub fn check_law(prefix: &str, law: &ContactLaw) -> Result<()> {
    check_range_kn(&format!("{prefix}.kn_n_per_m"), law.kn_n_per_m)?;
    check_non_negative(&format!("{prefix}.ks_n_per_m"), law.ks_n_per_m)?;
    check_non_negative(&format!("{prefix}.friction"), law.friction)?;
    if let Some(BondStrength { tensile_n, shear_n }) = law.bond {
        check_positive("bonds.tensile_strength_n", tensile_n)?;
        check_positive("bonds.shear_strength_n", shear_n)?;
    }
    Ok(())
}

fn check_range_kn(field: &str, kn: f64) -> Result<()> {
    if kn.is_finite() && kn > 0.0 && kn <= 1e20 {
        Ok(())
    } else {
        Err(Error::OutOfRange { field: field.into(), value: kn, allowed: "0 < k_n ≤ 1e20 N/m".into() })
    }
}
