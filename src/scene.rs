//! Scene files: the TOML description of an experiment, with validation that names the bad key.
//!
//! ```toml
//! name = "hcp 40x80, ks = kn"     # optional
//! [lattice]
//! kind = "hcp"            # "hcp" | "scc"
//! columns = 40
//! rows = 80
//! radius_m = 0.01
//! thickness_m = 1.0       # default 1.0
//! [contacts]
//! kn_n_per_m = 1.0e5
//! ks_n_per_m = 1.0e5      # default 0
//! friction = 0.5          # default 0.5 (used only by unbonded contacts in the DEM)
//! [walls]
//! kn_n_per_m = 1.0e5      # wall–ball normal stiffness (default: the ball–ball kn); frictionless
//! [load]
//! kind = "confined_compression"   # or "confined_tension"
//! strain = 1.0e-4
//! [bonds]                 # optional: needed for first-break results
//! tensile_strength_n = 0.5
//! shear_strength_n = 1.0e30
//! [dem]                   # optional: the explicit solver's knobs, see `DemTable`
//! density_kg_per_m3 = 2650.0
//! local_damping = 0.7
//! # servo_wall = "top"            # hold a stress with this wall instead of the [load] ramp
//! # servo_stress_pa = 13.76       # target normal stress, compression positive
//! # [dem.wall_velocity_m_per_s]   # walls at a constant prescribed velocity, m/s
//! # right = [-1.0e-4, 0.0]
//! ```
//! Unknown keys are errors (a typo never silently falls back to a default).

use serde::{Deserialize, Serialize};

use crate::contact::{BondStrength, ContactLaw};
use crate::dynamics::DemParams;
use crate::error::{Error, Result, check_non_negative, check_positive, check_range};
use crate::lattice::{BoxLattice, LatticeKind};
use crate::model::Model;

/// `[lattice]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LatticeSpec {
    /// `"hcp"` or `"scc"`.
    pub kind: LatticeKind,
    /// Balls per row (1–100000).
    pub columns: u32,
    /// Rows (2–100000).
    pub rows: u32,
    /// Ball radius, m (1e-9 – 1e3).
    pub radius_m: f64,
    /// Out-of-plane thickness, m (default 1.0).
    #[serde(default = "one")]
    pub thickness_m: f64,
}

/// `[contacts]`: the ball–ball springs.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ContactsSpec {
    /// Normal stiffness, N/m (0 < kn ≤ 1e20).
    pub kn_n_per_m: f64,
    /// Shear stiffness, N/m (≥ 0, default 0).
    #[serde(default)]
    pub ks_n_per_m: f64,
    /// Friction coefficient of unbonded contacts (≥ 0, default 0.5).
    #[serde(default = "half")]
    pub friction: f64,
}

/// `[walls]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct WallsSpec {
    /// Wall–ball normal stiffness, N/m (default: `contacts.kn_n_per_m`).
    pub kn_n_per_m: Option<f64>,
}

/// The load case.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LoadKind {
    /// Bottom and side walls fixed, top wall moved down by `strain·H`.
    ConfinedCompression,
    /// Bottom and side walls fixed, top wall moved up by `strain·H` (wall contacts hold tension).
    ConfinedTension,
}

impl LoadKind {
    /// Name as in scene files.
    pub fn name(self) -> &'static str {
        match self {
            LoadKind::ConfinedCompression => "confined_compression",
            LoadKind::ConfinedTension => "confined_tension",
        }
    }
    /// +1 for tension (top wall moves up), −1 for compression.
    pub fn sign(self) -> f64 {
        match self {
            LoadKind::ConfinedCompression => -1.0,
            LoadKind::ConfinedTension => 1.0,
        }
    }
}

/// `[load]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LoadSpec {
    /// Load case.
    pub kind: LoadKind,
    /// Nominal strain of the top-wall displacement, `|Δ|/H` (0 < strain ≤ 0.1).
    pub strain: f64,
}

/// `[bonds]`: contact-bond strengths (forces).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BondsSpec {
    /// Tensile strength `T_f`, N (> 0).
    pub tensile_strength_n: f64,
    /// Shear strength `S_f`, N (> 0).
    pub shear_strength_n: f64,
}

/// `[static]`: options of the static oracle.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct StaticSpec {
    /// Model rotation DOFs even when `ks = 0` (default false: they are decoupled and dropped).
    #[serde(default)]
    pub always_rotate: bool,
}

/// A confined lattice experiment.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scene {
    /// Free-text name used in reports.
    #[serde(default)]
    pub name: Option<String>,
    /// `[lattice]`.
    pub lattice: LatticeSpec,
    /// `[contacts]`.
    pub contacts: ContactsSpec,
    /// `[walls]`.
    #[serde(default)]
    pub walls: WallsSpec,
    /// `[load]`.
    pub load: LoadSpec,
    /// `[bonds]`, optional.
    #[serde(default)]
    pub bonds: Option<BondsSpec>,
    /// `[static]`, optional.
    #[serde(default, rename = "static")]
    pub statics: StaticSpec,
    /// `[dem]`, optional: the explicit solver's settings and the quasi-static protocol's (every key
    /// has a documented default).
    #[serde(default)]
    pub dem: DemTable,
}

/// The `[dem]` table of a box scene: the solver's settings ([`DemParams`], split off by
/// [`DemTable::solver`]) and the quasi-static protocol's (ramp, equilibrium criterion, servo,
/// prescribed wall velocities), which [`crate::lab::BoxTest`] turns into a
/// [`crate::lab::Protocol`]. Every key is optional.
///
/// ```toml
/// [dem]
/// density_kg_per_m3 = 2650.0  # ball mass m = ρ·π·R²·t, rotational inertia ½·m·R²
/// local_damping = 0.7         # Cundall local damping α, 0 ≤ α < 1
/// dt_factor = 0.8             # dt = dt_factor · dt_crit (0 < dt_factor ≤ 1)
/// # dt_s = 1e-4               # fix the step instead (must be ≤ dt_crit)
/// ramp_transits = 10.0        # top wall ramp duration, in P-wave transit times H/c
/// # ramp_steps = 20000        # or fix the ramp length in steps
/// unbalanced_ratio = 1e-7     # stop holding when mean unbalanced / mean contact force < this
/// max_steps = 5000000         # give up (report "not converged") after this many steps
/// skin_fraction = 0.1         # Verlet skin of the contact search, × smallest radius
/// history_every = 0           # history sample interval in steps (0: about 400 samples per run)
/// # servo_wall = "top"        # hold a stress with this wall instead of the [load] ramp
/// # servo_stress_pa = 1.0e3   # its target normal stress, compression positive
/// servo_gain_factor = 0.5     # G = factor·A/(Σk_n·dt), 0 < factor ≤ 1
/// # servo_max_velocity_m_per_s = 1e-3  # velocity cap (default: as fast as the ramp would go)
/// servo_tolerance = 1e-4      # hold until |σ − σ*| ≤ tol·|σ*| and the force ratio is met
/// # [dem.wall_velocity_m_per_s]  # walls moving at a constant prescribed velocity
/// # left = [1e-4, 0.0]
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DemTable {
    /// Ball material density ρ, kg/m³ (default 2650, quartz-like; it sets only the time scale of a
    /// quasi-static run, never its equilibrium).
    pub density_kg_per_m3: f64,
    /// Local (Cundall) damping coefficient α, 0 ≤ α < 1 (default 0.7, the paper's value).
    pub local_damping: f64,
    /// Fixed time step, s; `None` (default): `dt_factor · dt_crit`.
    pub dt_s: Option<f64>,
    /// Fraction of the critical step used when `dt_s` is not given, 0 < f ≤ 1 (default 0.8).
    pub dt_factor: f64,
    /// Duration of the top-wall ramp in P-wave transit times `H/c`, `c = √(M/ρ_eff)` (default 10).
    pub ramp_transits: f64,
    /// Fixed ramp length in steps (overrides `ramp_transits`).
    pub ramp_steps: Option<u64>,
    /// Equilibrium criterion (PFC's "mean force ratio"): mean |unbalanced force| over balls /
    /// mean |contact force| over active contacts (default 1e-7).
    pub unbalanced_ratio: f64,
    /// Maximum number of steps of a run (default 5,000,000).
    pub max_steps: u64,
    /// Verlet skin of the contact search as a fraction of the smallest radius (default 0.1).
    pub skin_fraction: f64,
    /// History sample interval in steps (0, the default: about 400 samples over the run).
    pub history_every: u64,
    /// Name of the wall driven by the stress servo (`None`, the default: no servo, the `[load]`
    /// ramp drives the top wall). With a servo, `[load] strain` is not used: the strain is the
    /// result, and the other walls stay fixed unless they have a prescribed velocity.
    pub servo_wall: Option<String>,
    /// Target normal stress of the servo σ*, Pa, **compression positive** (tension negative; finite,
    /// ≠ 0; required with `servo_wall`).
    pub servo_stress_pa: Option<f64>,
    /// Relaxation factor of the servo gain `G = servo_gain_factor · A / (Σk_n · dt)` (m/s per Pa),
    /// `0 < f ≤ 1` (default 0.5); see [`crate::dynamics::Servo`] for why this is stable.
    pub servo_gain_factor: f64,
    /// Cap on the servo wall's speed, m/s (default: the estimate of the target displacement,
    /// `|σ*|/M · L`, covered in `ramp_transits` P-wave transit times `L/c`; `L` the specimen
    /// length along the wall normal, `M` the exact constrained modulus).
    pub servo_max_velocity_m_per_s: Option<f64>,
    /// The servo hold ends when `|σ − σ*| ≤ servo_tolerance·|σ*|` and the mean force ratio is below
    /// `unbalanced_ratio` (default 1e-4; `0 < tol < 1`).
    pub servo_tolerance: f64,
    /// Walls moving at a constant prescribed velocity, m/s, by name (default: none).
    pub wall_velocity_m_per_s: std::collections::BTreeMap<String, [f64; 2]>,
}

impl Default for DemTable {
    fn default() -> Self {
        let d = DemParams::default();
        DemTable {
            density_kg_per_m3: d.density_kg_per_m3,
            local_damping: d.local_damping,
            dt_s: d.dt_s,
            dt_factor: d.dt_factor,
            ramp_transits: 10.0,
            ramp_steps: None,
            unbalanced_ratio: 1e-7,
            max_steps: 5_000_000,
            skin_fraction: d.skin_fraction,
            history_every: 0,
            servo_wall: None,
            servo_stress_pa: None,
            servo_gain_factor: 0.5,
            servo_max_velocity_m_per_s: None,
            servo_tolerance: 1e-4,
            wall_velocity_m_per_s: std::collections::BTreeMap::new(),
        }
    }
}

impl DemTable {
    /// The solver's settings.
    pub fn solver(&self) -> DemParams {
        DemParams {
            density_kg_per_m3: self.density_kg_per_m3,
            local_damping: self.local_damping,
            dt_s: self.dt_s,
            dt_factor: self.dt_factor,
            skin_fraction: self.skin_fraction,
            ..DemParams::default()
        }
    }

    /// Check every value; the error names the `dem.*` key and its allowed range.
    pub fn validate(&self) -> Result<()> {
        self.solver().validate()?;
        check_range("dem.ramp_transits", self.ramp_transits, 1e-3, 1e6)?;
        if self.ramp_steps == Some(0) {
            return Err(Error::OutOfRange { field: "dem.ramp_steps".into(), value: 0.0, allowed: "≥ 1".into() });
        }
        check_range("dem.unbalanced_ratio", self.unbalanced_ratio, 1e-15, 1.0)?;
        if self.max_steps == 0 {
            return Err(Error::OutOfRange { field: "dem.max_steps".into(), value: 0.0, allowed: "≥ 1".into() });
        }
        if !(self.servo_gain_factor.is_finite() && self.servo_gain_factor > 0.0 && self.servo_gain_factor <= 1.0) {
            return Err(Error::OutOfRange {
                field: "dem.servo_gain_factor".into(),
                value: self.servo_gain_factor,
                allowed: "0 < servo_gain_factor ≤ 1 (the gain must be positive; above 1 it overshoots)".into(),
            });
        }
        if let Some(v) = self.servo_max_velocity_m_per_s {
            check_range("dem.servo_max_velocity_m_per_s", v, 1e-300, 1e12)?;
        }
        check_range("dem.servo_tolerance", self.servo_tolerance, 1e-15, 0.999)?;
        match (&self.servo_wall, self.servo_stress_pa) {
            (Some(_), None) => {
                return Err(Error::Scene("dem.servo_stress_pa is required when dem.servo_wall is given".into()));
            }
            (None, Some(_)) => {
                return Err(Error::Scene("dem.servo_stress_pa is given without dem.servo_wall".into()));
            }
            (Some(name), Some(sigma)) => {
                if !(sigma.is_finite() && sigma != 0.0 && sigma.abs() <= 1e15) {
                    return Err(Error::OutOfRange {
                        field: "dem.servo_stress_pa".into(),
                        value: sigma,
                        allowed: "finite, ≠ 0, |σ| ≤ 1e15 Pa (compression positive)".into(),
                    });
                }
                if self.wall_velocity_m_per_s.contains_key(name) {
                    return Err(Error::Scene(format!(
                        "dem.servo_wall = \"{name}\": that wall also has a prescribed velocity in \
                         dem.wall_velocity_m_per_s (a wall has one drive)"
                    )));
                }
            }
            (None, None) => {}
        }
        for (name, v) in &self.wall_velocity_m_per_s {
            for c in v {
                check_range(&format!("dem.wall_velocity_m_per_s.{name}"), *c, -1e12, 1e12)?;
            }
        }
        Ok(())
    }
}

/// The walls of a box scene, in the model's order.
pub const BOX_WALLS: [&str; 4] = ["bottom", "top", "left", "right"];

fn one() -> f64 {
    1.0
}
fn half() -> f64 {
    0.5
}

impl Scene {
    /// Parse and validate a scene from TOML text.
    pub fn from_toml(text: &str) -> Result<Self> {
        let scene: Scene = toml::from_str(text).map_err(|e| Error::Scene(e.to_string()))?;
        scene.validate()?;
        Ok(scene)
    }

    /// Read, parse and validate a scene file.
    pub fn from_file(path: &std::path::Path) -> Result<Self> {
        let text = crate::fsio::read_text(path, "the scene file")?;
        Self::from_toml(&text).map_err(|e| match e {
            Error::Scene(m) => Error::Scene(format!("{}: {m}", path.display())),
            other => other,
        })
    }

    /// Check every value against its physical range; the error names the key.
    pub fn validate(&self) -> Result<()> {
        let l = &self.lattice;
        check_range("lattice.radius_m", l.radius_m, 1e-9, 1e3)?;
        check_range("lattice.thickness_m", l.thickness_m, 1e-9, 1e3)?;
        check_range("contacts.kn_n_per_m", self.contacts.kn_n_per_m, f64::MIN_POSITIVE, 1e20)?;
        check_range("contacts.ks_n_per_m", self.contacts.ks_n_per_m, 0.0, 1e20)?;
        check_non_negative("contacts.friction", self.contacts.friction)?;
        if let Some(kw) = self.walls.kn_n_per_m {
            check_range("walls.kn_n_per_m", kw, f64::MIN_POSITIVE, 1e20)?;
        }
        check_range("load.strain", self.load.strain, f64::MIN_POSITIVE, 0.1)?;
        if let Some(b) = &self.bonds {
            check_positive("bonds.tensile_strength_n", b.tensile_strength_n)?;
            check_positive("bonds.shear_strength_n", b.shear_strength_n)?;
        }
        if l.kind == LatticeKind::Scc && self.contacts.ks_n_per_m == 0.0 && self.statics.always_rotate {
            return Err(Error::Scene(
                "static.always_rotate = true with contacts.ks_n_per_m = 0: nothing resists ball rotation".into(),
            ));
        }
        self.dem.validate()?;
        let names = BOX_WALLS.join(", ");
        if let Some(w) = &self.dem.servo_wall
            && !BOX_WALLS.contains(&w.as_str())
        {
            return Err(Error::Scene(format!("dem.servo_wall = \"{w}\": no such wall (the box has {names})")));
        }
        if let Some(w) = self.dem.wall_velocity_m_per_s.keys().find(|w| !BOX_WALLS.contains(&w.as_str())) {
            return Err(Error::Scene(format!("dem.wall_velocity_m_per_s.{w}: no such wall (the box has {names})")));
        }
        if self.dem.servo_wall.is_none() && self.dem.wall_velocity_m_per_s.contains_key("top") {
            return Err(Error::Scene(
                "dem.wall_velocity_m_per_s.top: the top wall is already driven by the [load] ramp".into(),
            ));
        }
        crate::lattice::check_dims(l.columns, l.rows, l.radius_m)
    }

    /// Wall stiffness in force (defaults to the ball–ball `kn`), N/m.
    pub fn wall_kn_n_per_m(&self) -> f64 {
        self.walls.kn_n_per_m.unwrap_or(self.contacts.kn_n_per_m)
    }

    /// The contact law of the scene.
    pub fn contact_law(&self) -> ContactLaw {
        ContactLaw {
            kn_n_per_m: self.contacts.kn_n_per_m,
            ks_n_per_m: self.contacts.ks_n_per_m,
            friction: self.contacts.friction,
            bond: self
                .bonds
                .as_ref()
                .map(|b| BondStrength { tensile_n: b.tensile_strength_n, shear_n: b.shear_strength_n }),
        }
    }

    /// Build the lattice and the model this scene describes.
    pub fn build(&self) -> Result<(BoxLattice, Model)> {
        let l = &self.lattice;
        let lattice = BoxLattice::new(l.kind, l.columns, l.rows, l.radius_m)?;
        let model = Model::from_box_lattice(&lattice, self.contact_law(), self.wall_kn_n_per_m(), l.thickness_m)?;
        Ok((lattice, model))
    }

    /// A display name: the `name` key or a generated one.
    pub fn display_name(&self) -> String {
        self.name.clone().unwrap_or_else(|| {
            format!(
                "{} {}x{} ks/kn={} {}",
                self.lattice.kind.name(),
                self.lattice.columns,
                self.lattice.rows,
                self.contacts.ks_n_per_m / self.contacts.kn_n_per_m,
                self.load.kind.name()
            )
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const OK: &str = r#"
[lattice]
kind = "hcp"
columns = 4
rows = 8
radius_m = 0.01
[contacts]
kn_n_per_m = 1.0e5
[load]
kind = "confined_compression"
strain = 1.0e-4
"#;

    #[test]
    fn defaults_apply() {
        let s = Scene::from_toml(OK).unwrap();
        assert_eq!(s.lattice.thickness_m, 1.0);
        assert_eq!(s.contacts.ks_n_per_m, 0.0);
        assert_eq!(s.wall_kn_n_per_m(), 1.0e5);
        assert!(s.bonds.is_none());
        assert_eq!(s.dem, DemTable::default());
    }

    #[test]
    fn errors_name_the_key() {
        let cases = [
            (OK.replace("radius_m = 0.01", "radius_m = -0.01"), "lattice.radius_m"),
            (OK.replace("strain = 1.0e-4", "strain = 0.5"), "load.strain"),
            (OK.replace("kn_n_per_m = 1.0e5", "kn_n_per_m = nan"), "contacts.kn_n_per_m"),
            (OK.replace("columns = 4", "columns = 0"), "lattice.columns"),
            (OK.replace("rows = 8", "rows = 1"), "lattice.rows"),
            (OK.replace("kind = \"hcp\"", "kind = \"fcc\""), "kind"),
            (OK.replace("radius_m = 0.01", "radius_m = 0.01\nradius = 2"), "radius"),
            (format!("{OK}[dem]\nlocal_damping = 1.5\n"), "dem.local_damping"),
            (format!("{OK}[dem]\ndamping = 0.5\n"), "damping"),
            (OK.replace("[load]\nkind = \"confined_compression\"\nstrain = 1.0e-4\n", ""), "load"),
        ];
        for (text, key) in cases {
            let e = Scene::from_toml(&text).unwrap_err().to_string();
            assert!(e.contains(key), "error for {key} was: {e}");
        }
    }
}

/// An IDT scene file (`hcpdem run idt.toml`): the specimen, the test and the DEM. Recognised by
/// its `[idt]` table; every key is optional and unknown keys are errors.
///
/// ```toml
/// name = "IDT Mix 1 seed 7"
/// [specimen]
/// mix = 1                      # Table 1 mix (1, 2, 3), or mix_file = "my_mix.toml"
/// seed = 7
/// # ball_radius_m = 4.76e-4    # default: Table 2's R·t / t
/// # diameter_m = 0.1
/// # thickness_m = 0.063
/// interface_rule = "table2"    # "table2" (harmonic mean, Table 2's values) or "eq22" (series)
/// [idt]
/// strip = "curved"             # ASTM D6931 strips, concave with the specimen's radius, or "flat"
/// strip_width_m = 0.0127
/// strip_segments = 8           # segments of the curved strip's polyline
/// strip_friction = 0.0         # Coulomb friction of the strip contacts (0: frictionless)
/// # strip_kn_n_per_m = 7.23e8  # default: the stiffest contact law's kn
/// rate_mm_per_s = 50.0         # top strip speed; the bottom strip is fixed
/// stop_fraction_of_peak = 0.4  # stop post-peak when the load falls below this fraction of the peak,
/// stop_hold_m = 1.0e-4         # averaged over this much strip travel (0: the load of the step)
/// # max_displacement_m = 0.003 # or when the strip has moved this far (default: 10% of D)
/// allow_dynamic = false        # accept a rate above the quasi-static limit (v/c > 1e-3)
/// # max_steps = 10000000       # step budget (default: from the displacement limit)
/// # history_every = 0          # curve sample interval in steps (0: every 1 µm of strip travel)
/// [dem]
/// local_damping = 0.7
/// dt_factor = 0.8
/// # [dem.density_by_group_kg_per_m3]   # default: aggregate G_sb·ρ_w, mastic from the mix, rubber G·ρ_w
/// # mastic = 2300.0
/// track_energy = false
/// [check]                      # what `hcpdem check` runs on this scene
/// rates_mm_per_s = [0.5, 5.0, 50.0]
/// strength_scale = 0.05
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct IdtScene {
    /// Free-text name.
    #[serde(default)]
    pub name: Option<String>,
    /// `[specimen]`.
    #[serde(default)]
    pub specimen: SpecimenSpec,
    /// `[idt]`.
    pub idt: IdtSpec,
    /// `[dem]`.
    #[serde(default)]
    pub dem: IdtDemSpec,
    /// `[check]`: the twin check `hcpdem check` runs on this scene.
    #[serde(default)]
    pub check: IdtCheckSpec,
}

/// `[check]` of an IDT scene: how `hcpdem check` compares the DEM with the static path.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct IdtCheckSpec {
    /// DEM rates, mm/s (the slowest is held to the tolerances; default 0.5, 5, 50).
    pub rates_mm_per_s: Vec<f64>,
    /// Factor on every bond strength (default 0.05: the first break within the small-strain range
    /// of the linear static path; see `lab::idt_twin`).
    pub strength_scale: f64,
}

impl Default for IdtCheckSpec {
    fn default() -> Self {
        IdtCheckSpec { rates_mm_per_s: vec![0.5, 5.0, 50.0], strength_scale: 0.05 }
    }
}

/// Interface rule as written in scene files.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum InterfaceRuleKey {
    /// Harmonic mean (reproduces Table 2).
    #[default]
    Table2,
    /// Paper Eq. (22) as printed (series).
    Eq22,
}

impl InterfaceRuleKey {
    /// The rule.
    pub fn rule(self) -> crate::calibrate::InterfaceRule {
        match self {
            InterfaceRuleKey::Table2 => crate::calibrate::InterfaceRule::Table2Harmonic,
            InterfaceRuleKey::Eq22 => crate::calibrate::InterfaceRule::Eq22Series,
        }
    }
}

/// `[specimen]` of an IDT scene.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SpecimenSpec {
    /// Table 1 mix (1–3; default 1).
    pub mix: u32,
    /// A mix file instead of `mix` (relative to the scene file).
    pub mix_file: Option<std::path::PathBuf>,
    /// RNG seed (default 7).
    pub seed: u64,
    /// Ball radius, m (default: Table 2's `R·t / t` = 4.76e-4 m).
    pub ball_radius_m: Option<f64>,
    /// Specimen diameter, m (default 0.1).
    pub diameter_m: f64,
    /// Specimen thickness, m (default 0.063).
    pub thickness_m: f64,
    /// Interface stiffness rule (default `table2`).
    pub interface_rule: InterfaceRuleKey,
}

impl Default for SpecimenSpec {
    fn default() -> Self {
        SpecimenSpec {
            mix: 1,
            mix_file: None,
            seed: 7,
            ball_radius_m: None,
            diameter_m: 0.1,
            thickness_m: 0.063,
            interface_rule: InterfaceRuleKey::Table2,
        }
    }
}

/// Loading strip shape.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum StripShape {
    /// ASTM D6931: concave with the specimen's radius (a polyline of segment walls).
    #[default]
    Curved,
    /// A flat platen of the strip's width.
    Flat,
}

impl StripShape {
    /// Name as in scene files.
    pub fn name(self) -> &'static str {
        match self {
            StripShape::Curved => "curved",
            StripShape::Flat => "flat",
        }
    }
}

/// `[idt]` of an IDT scene.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct IdtSpec {
    /// Strip shape (default curved).
    pub strip: StripShape,
    /// Strip width, m (default 0.0127, ASTM D6931).
    pub strip_width_m: f64,
    /// Segments of a curved strip (default 8).
    pub strip_segments: u32,
    /// Coulomb friction of the strip contacts (default 0).
    pub strip_friction: f64,
    /// Strip–ball normal stiffness, N/m (default: the stiffest contact law's `kn`).
    pub strip_kn_n_per_m: Option<f64>,
    /// Top strip speed, mm/s (default 50, the paper's "50 mm/s").
    pub rate_mm_per_s: f64,
    /// Post-peak stop: the load below this fraction of the peak (default 0.4).
    pub stop_fraction_of_peak: f64,
    /// … the load averaged over this much strip travel, m (default 1e-4: 0.1 mm, much longer than
    /// the few-µm load dips of a local failure under a strip, much shorter than the travel to the
    /// peak; 0: the load of each step).
    pub stop_hold_m: f64,
    /// Stop when the strip has moved this far, m (default 10% of the diameter).
    pub max_displacement_m: Option<f64>,
    /// Accept a rate above the quasi-static limit (default false).
    pub allow_dynamic: bool,
    /// Step budget (default: the displacement limit's steps plus 10%).
    pub max_steps: Option<u64>,
    /// Curve sample interval, steps (0, the default: every 1 µm of strip travel).
    pub history_every: u64,
}

impl Default for IdtSpec {
    fn default() -> Self {
        IdtSpec {
            strip: StripShape::Curved,
            strip_width_m: 0.0127,
            strip_segments: 8,
            strip_friction: 0.0,
            strip_kn_n_per_m: None,
            rate_mm_per_s: 50.0,
            stop_fraction_of_peak: 0.4,
            stop_hold_m: 1e-4,
            max_displacement_m: None,
            allow_dynamic: false,
            max_steps: None,
            history_every: 0,
        }
    }
}

/// `[dem]` of an IDT scene: the solver's settings, IDT defaults (no energy bookkeeping unless
/// asked; densities per phase from the mix unless given).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct IdtDemSpec {
    /// Densities by phase, kg/m³ (`aggregate`, `mastic`, `rubber`); missing ones are derived from
    /// the mix's volumetrics.
    pub density_by_group_kg_per_m3: std::collections::BTreeMap<String, f64>,
    /// Local damping α (default 0.7).
    pub local_damping: f64,
    /// Fixed time step, s (default: `dt_factor·dt_crit`).
    pub dt_s: Option<f64>,
    /// Fraction of the critical step (default 0.8).
    pub dt_factor: f64,
    /// Verlet skin, × smallest radius (default 0.1).
    pub skin_fraction: f64,
    /// Track the energy terms (default false).
    pub track_energy: bool,
    /// Measure where the step's time goes (default false).
    pub profile: bool,
}

impl Default for IdtDemSpec {
    fn default() -> Self {
        let d = DemParams::default();
        IdtDemSpec {
            density_by_group_kg_per_m3: Default::default(),
            local_damping: d.local_damping,
            dt_s: None,
            dt_factor: d.dt_factor,
            skin_fraction: d.skin_fraction,
            track_energy: false,
            profile: false,
        }
    }
}

impl IdtScene {
    /// Parse and validate an IDT scene from TOML text.
    pub fn from_toml(text: &str) -> Result<Self> {
        let scene: IdtScene = toml::from_str(text).map_err(|e| Error::Scene(e.to_string()))?;
        scene.validate()?;
        Ok(scene)
    }

    /// Check the values that do not need the specimen; the error names the key.
    pub fn validate(&self) -> Result<()> {
        let i = &self.idt;
        check_range("specimen.diameter_m", self.specimen.diameter_m, 1e-3, 10.0)?;
        check_range("specimen.thickness_m", self.specimen.thickness_m, 1e-6, 10.0)?;
        if let Some(r) = self.specimen.ball_radius_m {
            check_positive("specimen.ball_radius_m", r)?;
        }
        check_range("idt.strip_width_m", i.strip_width_m, 0.0, f64::MAX)?;
        if i.strip_width_m <= 0.0 || i.strip_width_m >= self.specimen.diameter_m {
            return Err(Error::OutOfRange {
                field: "idt.strip_width_m".into(),
                value: i.strip_width_m,
                allowed: format!("0 < width < the specimen diameter {} m", self.specimen.diameter_m),
            });
        }
        if !(1..=256).contains(&i.strip_segments) {
            return Err(Error::OutOfRange {
                field: "idt.strip_segments".into(),
                value: i.strip_segments as f64,
                allowed: "1 ≤ segments ≤ 256".into(),
            });
        }
        check_range("idt.strip_friction", i.strip_friction, 0.0, 10.0)?;
        if let Some(k) = i.strip_kn_n_per_m {
            check_range("idt.strip_kn_n_per_m", k, f64::MIN_POSITIVE, 1e20)?;
        }
        if !(i.rate_mm_per_s.is_finite() && i.rate_mm_per_s > 0.0) {
            return Err(Error::OutOfRange {
                field: "idt.rate_mm_per_s".into(),
                value: i.rate_mm_per_s,
                allowed: "a finite rate > 0 mm/s".into(),
            });
        }
        if !(i.stop_fraction_of_peak > 0.0 && i.stop_fraction_of_peak < 1.0) {
            return Err(Error::OutOfRange {
                field: "idt.stop_fraction_of_peak".into(),
                value: i.stop_fraction_of_peak,
                allowed: "0 < fraction < 1".into(),
            });
        }
        check_range("idt.stop_hold_m", i.stop_hold_m, 0.0, self.specimen.diameter_m)?;
        if let Some(x) = i.max_displacement_m {
            check_range("idt.max_displacement_m", x, 1e-12, self.specimen.diameter_m)?;
        }
        if i.max_steps == Some(0) {
            return Err(Error::OutOfRange { field: "idt.max_steps".into(), value: 0.0, allowed: "≥ 1".into() });
        }
        if self.check.rates_mm_per_s.is_empty() {
            return Err(Error::Scene("check.rates_mm_per_s: give at least one rate".into()));
        }
        for r in &self.check.rates_mm_per_s {
            if !(r.is_finite() && *r > 0.0) {
                return Err(Error::OutOfRange {
                    field: "check.rates_mm_per_s".into(),
                    value: *r,
                    allowed: "finite rates > 0 mm/s".into(),
                });
            }
        }
        check_range("check.strength_scale", self.check.strength_scale, 1e-6, 1e6)?;
        self.dem.solver().validate()
    }
}

impl IdtDemSpec {
    /// The solver's settings with the densities given here.
    pub fn solver(&self) -> DemParams {
        DemParams {
            density_kg_per_m3: DemParams::default().density_kg_per_m3,
            density_by_group_kg_per_m3: self.density_by_group_kg_per_m3.clone(),
            local_damping: self.local_damping,
            dt_s: self.dt_s,
            dt_factor: self.dt_factor,
            skin_fraction: self.skin_fraction,
            track_energy: self.track_energy,
            profile: self.profile,
            simd_path: None,
        }
    }
}

/// A scene file of either kind.
#[derive(Debug, Clone, PartialEq)]
pub enum AnyScene {
    /// A confined box test.
    Box(Scene),
    /// An IDT test.
    Idt(IdtScene),
}

impl AnyScene {
    /// Read, parse and validate a scene file; an `[idt]` table makes it an IDT scene.
    pub fn from_file(path: &std::path::Path) -> Result<Self> {
        let text = crate::fsio::read_text(path, "the scene file")?;
        let value: toml::Table = toml::from_str(&text).map_err(|e| Error::Scene(format!("{}: {e}", path.display())))?;
        let named = |e: Error| match e {
            Error::Scene(m) => Error::Scene(format!("{}: {m}", path.display())),
            other => other,
        };
        if value.contains_key("idt") {
            let mut s = IdtScene::from_toml(&text).map_err(named)?;
            if let Some(f) = &s.specimen.mix_file
                && f.is_relative()
                && let Some(dir) = path.parent()
            {
                s.specimen.mix_file = Some(dir.join(f));
            }
            Ok(AnyScene::Idt(s))
        } else {
            Ok(AnyScene::Box(Scene::from_toml(&text).map_err(named)?))
        }
    }
}
