//! LAMMPS export: a data file and an input script (BPM package, `lammps[mpi]` wheel 2025) for a
//! [`Model`] and its wall motion, plus `case-info.json` for the post-processor
//! (`scripts/lammps_results.py`) that turns LAMMPS's output into a results file for
//! `hcpdem check --results`.
//!
//! # Mapping (every parameter)
//! | hcpdem | LAMMPS |
//! |---|---|
//! | ball centre, radius `R`, group `g` | `Atoms # bpm/sphere`: x y 0, diameter `2R`, type `g + 1` |
//! | disc mass `ρπR²t`, inertia `½mR²` | `set … mass v_mass` (atom-style `ρ·π·radius²·t`), `fix nve/bpm/sphere disc` |
//! | bonded contact, law `k_n`, `k_s` (rotation) | `bond_style bpm/rotational … normalize no`, `Kr = k_n`, `Ks = k_s`, `Kt = Kb = 0`, no bond damping |
//! | bonded contact with `k_s = 0` only | `bond_style harmonic`, `K = k_n/2` (LAMMPS's `E = K(r − r₀)²`), `r₀` = initial distance |
//! | bond strengths `T_f`, `S_f` | `Fcr = T_f`, `Fcs = S_f`, `Tct = Tcb` = 1e300 when bonds may break; else `break no` |
//! | unbonded contact, newly formed contacts | `pair_style granular`, `hooke k_n 0`, `tangential linear_history k_s 0 μ` (only when needed) |
//! | bilateral wall spring `k_w` (axis-aligned wall) | `fix spring/self k_w x` (or `y`) on the wall's balls + `fix addforce` `k_w·(d·m)·m·ramp(t)` |
//! | local damping α | `fix damping/cundall α α` (the same per-component rule) |
//! | time step | hcpdem's DEM step (`dt_factor · dt_crit`, Gershgorin bound) |
//! | ramp | the same half-cosine ramp over the same number of steps as `lab::run_dem` |
//! | equilibrium (harmonic) | `fix halt` when mean undamped unbalanced force (`fix store/force`) / (measured wall force per wall contact) < the scene's `unbalanced_ratio` |
//! | equilibrium (`bpm/rotational`) | the measured wall force changes by < [`BPM_SETTLED`] over one ramp length (an input-script loop) |
//!
//! # What differs (and what it means for the comparison)
//! - LAMMPS's BPM break rule is one combined criterion `F_r/F_rc + |F_s|/F_sc + |τ_b|/τ_bc +
//!   |τ_t|/τ_tc ≥ 1` (tension only in the first term), not PFC's separate tensile and shear tests;
//!   with `S_f` never reached the two agree. The box scenes run with `break no` (linear springs, as
//!   the static oracle) and the first-break stress is computed from the equilibrium bond forces
//!   with PFC's rule by the post-processor — the same linear scaling the oracle uses.
//! - The BPM shear angle is `acos` of a cosine: an undeformed bond carries a spurious shear force
//!   of about `Ks·r·1.5e-8` (1e-4 of a contact force at strain 1e-4).
//! - LAMMPS integrates with velocity Verlet, hcpdem with the staggered central difference. The
//!   force ratio is normalised differently (hcpdem: mean contact force; here: the mean wall-spring
//!   force on the driven wall, since LAMMPS cannot give a per-bond shear magnitude inside the
//!   script), and with BPM bonds the `acos` floor keeps it near 1e-4, so BPM runs stop on the wall
//!   force settling instead ([`BPM_SETTLED`]).
//! - Walls are the model's initial bilateral wall contacts (springs on the balls); a LAMMPS wall
//!   cannot be reached by a ball that did not touch it at the start (none does in a box scene).
//!   Compression-only platens and finite wall segments are refused in a box scene; an IDT's
//!   loading strips are exported by [`idt_run`] as moving granular walls (section "IDT test").
//! - A specimen ([`unloaded_run`]) is exported with LAMMPS's own breakage (`break yes`, the
//!   combined rule above) and `pair_style granular` for unbonded and broken contacts; a bond broken
//!   in LAMMPS restarts its shear history at zero, where PFC keeps the (capped) shear force.
//! - LAMMPS warns that `bpm/rotational` is "not intended for 2d use": in 2D it is exact for the
//!   in-plane terms used here (normal, shear, rotation about z), as the cross-run shows.
//!
//! # IDT test ([`idt_run`], `hcpdem export-lammps --idt SCENE.toml`)
//! The specimen's balls and bonds as above (`break yes` with the model's strengths, or
//! `break no` with `--unbreakable`), plus:
//!
//! | hcpdem ([`crate::lab::IdtTest::setup`]) | LAMMPS |
//! |---|---|
//! | density per phase `ρ_g` (aggregate, mastic, rubber) | `set type g+1 mass v_mass_g`, `ρ_g·π·radius²·t` |
//! | a strip: a polyline of segment walls `[a, b]`, seated (touching the outermost ball) | one `region block` per segment: `[m_x ± L/2] × [m_y, m_y ± 2R_max]` about the midpoint `m`, `rotate` by the segment's angle about `m`, `side out`: its face towards the specimen is the segment, the face's corners its end points |
//! | compression-only strip contact `F = k_n·max(−gap, 0)` along the ball–segment normal (end caps as points) | `fix wall/gran/region granular hooke k_n 0` per segment (no damping); the region's surface distance is the ball–segment distance on the specimen's side |
//! | frictionless strip (`strip_friction = 0`) | `tangential linear_nohistory 0 0`: no tangential force |
//! | strip friction μ, shear spring `k_s` | `tangential linear_history k_s 0 μ` |
//! | top strip at constant velocity `v` (position at step n: `−v·n·dt`), bottom fixed | the top strip's regions `move NULL v_strip_dy NULL`, `strip_dy = −v·step·dt` |
//! | the load `P = −Σ F_wall·d` of each strip (d: its gauge direction) | `fix … contacts` (per-atom force on each ball), `compute reduce sum`, `Σ F_ball·d` |
//! | curve samples every `n` steps (1 µm of travel) | `fix print n` → `curve.lammps.txt`: time, displacement, top and bottom load, bonds broken |
//! | stop post-peak (a bond broken, load < 0.4 peak) or at the displacement limit | the same tests every [`IDT_CHECK_SAMPLES`] samples between `run` chunks |
//! | ejected balls taken out of the run | `thermo_modify lost ignore` (balls leaving the data file's box are dropped) |
//!
//! Why regions and not rigid strip particles moved by `fix move`: a segment wall is a contact
//! with a line (the ball–segment distance), and a `wall/gran/region` block reproduces that
//! distance exactly, where a row of rigid particles would make the strip bumpy at the scale of
//! the contact overlaps (µm against mm particles). Why one block per segment and not a cylinder
//! of the specimen's radius: the strips are chords of that circle, inside it by up to the sagitta
//! `R(1 − cos(β/n))` (6.3 µm for the default 8 segments of a 12.7 mm strip on D = 100 mm), as much
//! as the contact overlaps before the first break. What differs:
//! - Breakage: LAMMPS's combined rule `F_r/T_f + |F_s|/S_f ≥ 1` (tension only in `F_r`) breaks a
//!   bond that is loaded in both tension and shear before PFC's separate tests `F_n ≥ T_f`,
//!   `|F_s| ≥ S_f` do, so the first break comes earlier and the peak is lower; LAMMPS does not
//!   report tensile and shear breaks apart.
//! - A broken bond restarts as a `pair granular` contact with zero shear history (PFC keeps its
//!   shear force, capped by Coulomb); newly formed contacts are the same in both.
//! - A block region has thickness `2R_max` behind its face: a ball that went around a strip's
//!   end is pushed off the block's end face, where hcpdem's segment is a two-sided plate of zero
//!   thickness. No ball goes around a strip before the peak.
//! - Integration: velocity Verlet against hcpdem's staggered central difference; the Cundall
//!   damping force uses the sign of a velocity half a step apart, which changes the strip's
//!   start-up rattle (the first 0.1 mm of the curve) by tens of percent, as damping 0.69 against
//!   0.7 does in hcpdem alone (docs/golden-review.md, the worked example).
//! - The stop rule is checked between chunks: LAMMPS runs up to [`IDT_CHECK_SAMPLES`] samples
//!   past hcpdem's stop, and its peak for the stop is that of the checks (the reported peak is the
//!   curve's).

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use serde::Serialize;

use crate::dynamics::Simulation;
use crate::error::{Error, Result};
use crate::lab;
use crate::model::Model;
use crate::scene::Scene;

mod idt;
pub use self::idt::{IDT_CHECK_SAMPLES, IdtLoad, StripExport, idt_run};

/// Which LAMMPS bond style carries the bonded contacts.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum BondStyle {
    /// `harmonic` when every law has `k_s = 0` and bonds do not break, else `bpm/rotational`.
    Auto,
    /// `bpm/rotational`: normal and shear springs with ball rotation.
    BpmRotational,
    /// `harmonic`: normal springs only.
    Harmonic,
}

impl BondStyle {
    /// LAMMPS's name.
    pub fn lammps_name(self) -> &'static str {
        match self {
            BondStyle::Harmonic => "harmonic",
            _ => "bpm/rotational",
        }
    }
}

/// Rigid wall motion and what is measured.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct WallLoad {
    /// Final rigid displacement of each wall, m (in the model's wall order).
    pub wall_displacement_m: Vec<[f64; 2]>,
    /// Steps of the half-cosine ramp to the final displacement.
    pub ramp_steps: u64,
    /// Index of the wall whose force is measured.
    pub measured_wall: usize,
    /// Nominal strain (apparent modulus = stress / strain).
    pub strain: f64,
    /// Area that turns the wall force into a stress, `W·t`, m².
    pub stress_area_m2: f64,
    /// Whether `first_break_stress_pa` is graded ([`crate::cases::first_break_graded`]); the
    /// post-processor computes it from the bond forces.
    pub first_break: bool,
}

/// What LAMMPS is asked to do.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LammpsRun {
    /// Case id written into the results file.
    pub case_id: String,
    /// Title (a comment in the files).
    pub title: String,
    /// The load; `None`: no walls driven, the script only checks that the model is stress-free.
    pub load: Option<WallLoad>,
    /// Ball density ρ, kg/m³.
    pub density_kg_per_m3: f64,
    /// Cundall local damping α.
    pub local_damping: f64,
    /// Time step, s.
    pub dt_s: f64,
    /// When the hold after the ramp ends.
    pub equilibrium: Equilibrium,
    /// Steps between two equilibrium checks.
    pub check_every: u64,
    /// Step budget of the whole run.
    pub max_steps: u64,
    /// Whether bonds break in LAMMPS (its combined criterion); `false`: linear springs.
    pub bonds_break: bool,
    /// The bond style (resolved: never [`BondStyle::Auto`]).
    pub bond_style: BondStyle,
    /// An IDT test's strips and stop rule ([`idt_run`]); `None` for box scenes and specimens.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub idt: Option<IdtLoad>,
}

/// When a loaded run has reached equilibrium.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Equilibrium {
    /// Mean undamped unbalanced force / (wall force per wall contact) below this (checked every
    /// `check_every` steps): hcpdem's criterion, used with harmonic bonds.
    ForceRatio(f64),
    /// The measured wall force changes by less than `rel_change` of itself over a window of
    /// `window_steps` steps (used with `bpm/rotational`, see [`BPM_SETTLED`]).
    WallForceSettled {
        /// Relative change allowed over a window.
        rel_change: f64,
        /// Window length, steps.
        window_steps: u64,
    },
}

/// Equilibrium of `bpm/rotational` runs: the wall force changes by less than 3e-5 over one ramp
/// length (10 P-wave transit times). The force-ratio criterion cannot be used: the BPM shear
/// angle's `acos` precision floor keeps the ratio at ~1.3e-4 on the 20×40 HCP `ks = kn` scene at
/// strain 1e-4, where the wall force (in hcpdem's DEM as in LAMMPS) is still creeping by 4e-4
/// towards equilibrium (measured, docs/lammps.md). On that creep the remaining error
/// is about a third of the last window's change.
pub const BPM_SETTLED: f64 = 3e-5;

/// Hold steps allowed after the ramp, in ramp lengths (hcpdem's DEM needs about one).
pub const MAX_HOLD_RAMPS: u64 = 20;

/// One LAMMPS bond type.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BondType {
    /// LAMMPS bond type (1-based).
    #[serde(rename = "type")]
    pub bond_type: u32,
    /// The model's law index.
    pub law: u32,
    /// Normal stiffness, N/m.
    pub kn_n_per_m: f64,
    /// Shear stiffness, N/m.
    pub ks_n_per_m: f64,
    /// Rest length of a harmonic bond type, m (`null` for BPM: each bond stores its own).
    pub r0_m: Option<f64>,
    /// Bond tensile strength, N (`null`: unbreakable).
    pub tensile_strength_n: Option<f64>,
    /// Bond shear strength, N (`null`: unbreakable).
    pub shear_strength_n: Option<f64>,
}

/// `case-info.json`: what the post-processor needs to turn LAMMPS's output into results.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DeckInfo {
    /// `hcpdem-lammps-case/1`.
    pub schema: String,
    /// Case id.
    pub case: String,
    /// Title.
    pub title: String,
    /// `bpm/rotational` or `harmonic`.
    pub bond_style: String,
    /// Whether a `pair_style granular` handles unbonded and new contacts.
    pub pair_granular: bool,
    /// Bond types.
    pub bond_types: Vec<BondType>,
    /// Balls.
    pub balls: usize,
    /// Bonds written.
    pub bonds: usize,
    /// The run settings.
    pub run: LammpsRun,
}

impl DeckInfo {
    fn new(
        model: &Model,
        run: LammpsRun,
        style: BondStyle,
        pair_granular: bool,
        types: Vec<BondType>,
        bonds: usize,
    ) -> Self {
        DeckInfo {
            schema: "hcpdem-lammps-case/1".into(),
            case: run.case_id.clone(),
            title: run.title.clone(),
            bond_style: style.lammps_name().into(),
            pair_granular,
            bond_types: types,
            balls: model.balls.len(),
            bonds,
            run,
        }
    }
}

/// A data file, an input script and the post-processor's info.
#[derive(Debug, Clone, PartialEq)]
pub struct LammpsDeck {
    /// `data.lammps`.
    pub data: String,
    /// `in.lammps`.
    pub input: String,
    /// `case-info.json`.
    pub info: DeckInfo,
}

/// Relative rounding of harmonic rest lengths into bond types: the residual prestress is
/// `k_n·2R·5e-13`, 1e-8 of a contact force at strain 1e-4.
const R0_SIGNIFICANT_DIGITS: usize = 12;

/// A critical force or torque that is never reached (LAMMPS divides by it).
const NEVER: f64 = 1e300;

/// The run of a box scene: the `[load]` ramp on the top wall with the scene's `[dem]` settings,
/// `case_id` in the results, bonds as linear springs (`break no`). Servo and prescribed-velocity
/// scenes are refused. Equilibrium: the scene's force ratio with harmonic bonds,
/// [`Equilibrium::WallForceSettled`] ([`BPM_SETTLED`] per ramp length) with `bpm/rotational`.
pub fn scene_run(scene: &Scene, case_id: &str, style: BondStyle) -> Result<(Model, LammpsRun)> {
    let p = &scene.dem;
    if p.servo_wall.is_some() || !p.wall_velocity_m_per_s.is_empty() {
        return Err(Error::Invalid(
            "export-lammps: servo walls and prescribed wall velocities are not exported (only the [load] ramp)".into(),
        ));
    }
    // the protocol of the experiment core: the same ramp as `hcpdem run --solver dem`
    let test = lab::BoxTest::from_scene(scene);
    let (lattice, model) = test.build()?;
    let protocol = test.dem_protocol(&lattice, &model)?;
    let sim = Simulation::new(&model, &p.solver())?;
    let top = model.wall_index("top").unwrap_or(1);
    let ramp_steps = match protocol.drives[top] {
        lab::Drive::Ramp { duration, .. } => duration.steps(sim.dt_s()),
        _ => 1,
    };
    // the budget hcpdem's own run would check (lab::run_dem), before any arithmetic on it
    crate::budget::check_steps(
        &format!("the ramp of the top wall (dt = {} s)", crate::error::num(sim.dt_s())),
        if ramp_steps == u64::MAX { f64::INFINITY } else { ramp_steps as f64 },
        p.max_steps,
        "dem.max_steps",
        "raise dem.max_steps, lower dem.ramp_transits or dem.ramp_steps, or use a larger dem.dt_s",
    )?;
    let load = WallLoad {
        wall_displacement_m: lab::static_displacements(&model, &protocol)?,
        ramp_steps,
        measured_wall: model.wall_index("top").unwrap_or(1),
        strain: scene.load.strain,
        stress_area_m2: lattice.width_m * scene.lattice.thickness_m,
        first_break: crate::cases::first_break_graded(scene),
    };
    let bond_style = resolve_style(&model, false, style)?;
    let equilibrium = if bond_style == BondStyle::BpmRotational {
        Equilibrium::WallForceSettled { rel_change: BPM_SETTLED, window_steps: ramp_steps }
    } else {
        Equilibrium::ForceRatio(p.unbalanced_ratio)
    };
    let run = LammpsRun {
        case_id: case_id.to_string(),
        title: scene.display_name(),
        load: Some(load),
        density_kg_per_m3: p.density_kg_per_m3,
        local_damping: p.local_damping,
        dt_s: sim.dt_s(),
        equilibrium,
        check_every: lab::CHECK_EVERY,
        max_steps: p.max_steps.min(ramp_steps.saturating_mul(1 + MAX_HOLD_RAMPS)),
        bonds_break: false,
        bond_style,
        idt: None,
    };
    Ok((model, run))
}

/// The run of a model with no load (a specimen before its test is attached): hcpdem's default
/// DEM settings, bonds breaking by LAMMPS's rule with the model's strengths (so `bpm/rotational`).
pub fn unloaded_run(model: &Model, case_id: &str, title: &str) -> Result<LammpsRun> {
    let p = crate::scene::DemTable::default();
    let sim = Simulation::new(model, &p.solver())?;
    Ok(LammpsRun {
        case_id: case_id.to_string(),
        title: title.to_string(),
        load: None,
        density_kg_per_m3: p.density_kg_per_m3,
        local_damping: p.local_damping,
        dt_s: sim.dt_s(),
        equilibrium: Equilibrium::ForceRatio(p.unbalanced_ratio),
        check_every: lab::CHECK_EVERY,
        max_steps: p.max_steps,
        bonds_break: true,
        bond_style: resolve_style(model, true, BondStyle::Auto)?,
        idt: None,
    })
}

/// Axis of an axis-aligned wall normal: `(0 for x | 1 for y, sign)`.
fn wall_axis(model: &Model, w: usize) -> Result<(usize, f64)> {
    let wall = &model.walls[w];
    if wall.segment_m.is_some() {
        return Err(Error::Invalid(format!(
            "export-lammps: walls[{w}] ({}) is a finite segment; only infinite walls are exported",
            wall.name
        )));
    }
    match wall.normal {
        [x, 0.0] if x.abs() == 1.0 => Ok((0, x)),
        [0.0, y] if y.abs() == 1.0 => Ok((1, y)),
        n => Err(Error::Invalid(format!(
            "export-lammps: walls[{w}] ({}) has normal {n:?}; only normals along ±x or ±y are exported",
            wall.name
        ))),
    }
}

fn resolve_style(model: &Model, bonds_break: bool, style: BondStyle) -> Result<BondStyle> {
    let shear = model.contacts.iter().filter(|c| c.bonded).any(|c| model.laws[c.law as usize].ks_n_per_m != 0.0);
    match style {
        BondStyle::Auto => Ok(if shear || bonds_break { BondStyle::BpmRotational } else { BondStyle::Harmonic }),
        BondStyle::Harmonic if shear => Err(Error::Invalid(
            "export-lammps: harmonic bonds carry no shear force, but a bonded law has ks > 0 (use bpm/rotational)"
                .into(),
        )),
        BondStyle::Harmonic if bonds_break => {
            Err(Error::Invalid("export-lammps: harmonic bonds cannot break; use bpm/rotational".into()))
        }
        s => Ok(s),
    }
}

fn round_sig(x: f64, digits: usize) -> f64 {
    format!("{x:.*e}", digits - 1).parse().unwrap_or(x)
}

/// Bond types and the type of every bonded contact (in contact order; unbonded: `None`).
fn bond_types(model: &Model, style: BondStyle) -> (Vec<BondType>, Vec<Option<u32>>) {
    let mut types: Vec<BondType> = Vec::new();
    let b = &model.balls;
    let of_contact = model
        .contacts
        .iter()
        .map(|c| {
            if !c.bonded {
                return None;
            }
            let r0 = (style == BondStyle::Harmonic).then(|| {
                let (i, j) = (c.i as usize, c.j as usize);
                round_sig((b.x_m[j] - b.x_m[i]).hypot(b.y_m[j] - b.y_m[i]), R0_SIGNIFICANT_DIGITS)
            });
            let known = types.iter().position(|t| t.law == c.law && t.r0_m == r0);
            Some(
                known.unwrap_or_else(|| {
                    let law = &model.laws[c.law as usize];
                    types.push(BondType {
                        bond_type: types.len() as u32 + 1,
                        law: c.law,
                        kn_n_per_m: law.kn_n_per_m,
                        ks_n_per_m: law.ks_n_per_m,
                        r0_m: r0,
                        tensile_strength_n: law.bond.map(|s| s.tensile_n),
                        shear_strength_n: law.bond.map(|s| s.shear_n),
                    });
                    types.len() - 1
                }) as u32
                    + 1,
            )
        })
        .collect();
    (types, of_contact)
}

/// Build the deck of `model` under `run`.
pub fn deck(model: &Model, run: &LammpsRun) -> Result<LammpsDeck> {
    let style = resolve_style(model, run.bonds_break, run.bond_style)?;
    if let Some(load) = &run.idt {
        return idt_deck(model, run, load, style);
    }
    for w in 0..model.walls.len() {
        wall_axis(model, w)?;
    }
    if let Some(wc) = model.wall_contacts.iter().find(|w| !w.bilateral) {
        return Err(Error::Invalid(format!(
            "export-lammps: the contact of ball {} with wall {} is compression-only; only bilateral wall springs \
             are exported (an IDT scene's loading strips: export-lammps --idt)",
            wc.ball, wc.wall
        )));
    }
    if let Some(load) = &run.load
        && (load.wall_displacement_m.len() != model.walls.len() || load.measured_wall >= model.walls.len())
    {
        return Err(Error::Invalid(format!(
            "export-lammps: {} wall displacements and measured wall {} for {} walls",
            load.wall_displacement_m.len(),
            load.measured_wall,
            model.walls.len()
        )));
    }
    let (types, of_contact) = bond_types(model, style);
    let pair_granular = run.bonds_break || model.contacts.iter().any(|c| !c.bonded);
    let data = data_file(model, run, &types, &of_contact, Particles::Spheres, None);
    let kind = ScriptKind { style, pair_granular, particles: Particles::Spheres, timed_steps: None };
    let input = input_script(model, run, &types, kind);
    let bonds = of_contact.iter().flatten().count();
    let info = DeckInfo::new(model, run.clone(), style, pair_granular, types, bonds);
    Ok(LammpsDeck { data, input, info })
}

/// The deck of an IDT run ([`idt_run`]): bonds breaking by LAMMPS's rule (or not), granular
/// contacts, the strips.
fn idt_deck(model: &Model, run: &LammpsRun, load: &IdtLoad, style: BondStyle) -> Result<LammpsDeck> {
    if style != BondStyle::BpmRotational {
        return Err(Error::Invalid("export-lammps --idt: the specimen's bonds need bpm/rotational".into()));
    }
    let (types, of_contact) = bond_types(model, style);
    idt::check_load(model, load, &types)?;
    let bonds = of_contact.iter().flatten().count();
    let data = data_file(model, run, &types, &of_contact, Particles::Spheres, None);
    let mut input = String::new();
    script_head(&mut input, model, run, "f f p", false);
    bond_section(&mut input, model, run, &types, style, true);
    idt::idt_script(&mut input, model, run, load, bonds);
    let info = DeckInfo::new(model, run.clone(), style, true, types, bonds);
    Ok(LammpsDeck { data, input, info })
}

/// How the balls are represented.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Particles {
    /// `atom_style bpm/sphere`: radius, rotation (every exported case).
    Spheres,
    /// `atom_style bond`: point masses (the harmonic timing deck).
    PointMasses,
}

/// Initial velocities: `(vx, vy, ω)` per ball, m/s and rad/s.
type Velocities<'a> = Option<(&'a [f64], &'a [f64], &'a [f64])>;

fn data_file(
    model: &Model,
    run: &LammpsRun,
    types: &[BondType],
    of_contact: &[Option<u32>],
    particles: Particles,
    velocities: Velocities,
) -> String {
    let b = &model.balls;
    let r_max = b.radius_m.iter().fold(0.0f64, |m, &r| m.max(r));
    let bound = |v: &[f64]| {
        let lo = v.iter().zip(&b.radius_m).fold(f64::INFINITY, |m, (x, r)| m.min(x - r));
        let hi = v.iter().zip(&b.radius_m).fold(f64::NEG_INFINITY, |m, (x, r)| m.max(x + r));
        let margin = 0.1 * (hi - lo) + 2.0 * r_max;
        (lo - margin, hi + margin)
    };
    let (xlo, xhi) = bound(&b.x_m);
    let (ylo, yhi) = bound(&b.y_m);
    let bonds = of_contact.iter().flatten().count();
    let mut s = String::new();
    let _ = writeln!(s, "LAMMPS data file: hcpdem case {} ({}), SI units\n", run.case_id, run.title);
    let _ = writeln!(
        s,
        "{} atoms\n{} atom types\n{bonds} bonds\n{} bond types\n",
        b.len(),
        model.group_names.len(),
        types.len()
    );
    let _ = writeln!(s, "{xlo:e} {xhi:e} xlo xhi\n{ylo:e} {yhi:e} ylo yhi\n{:e} {r_max:e} zlo zhi\n", -r_max);
    if particles == Particles::PointMasses {
        // one mass per type: the disc mass of the type's first ball
        let _ = writeln!(s, "Masses\n");
        for g in 0..model.group_names.len() {
            let r = (0..b.len()).find(|&k| b.group[k] as usize == g).map_or(0.0, |k| b.radius_m[k]);
            let mass = run.density_kg_per_m3 * std::f64::consts::PI * r * r * model.thickness_m;
            let _ = writeln!(s, "{} {mass:e}", g + 1);
        }
        let _ = writeln!(s, "\nAtoms # bond\n");
    } else {
        let _ = writeln!(s, "Atoms # bpm/sphere\n");
    }
    for k in 0..b.len() {
        if particles == Particles::PointMasses {
            let _ = writeln!(s, "{} 1 {} {:e} {:e} 0", k + 1, b.group[k] + 1, b.x_m[k], b.y_m[k]);
        } else {
            // id molecule type diameter density x y z (the density is overwritten by `set mass`)
            let _ = writeln!(
                s,
                "{} 1 {} {:e} {:e} {:e} {:e} 0",
                k + 1,
                b.group[k] + 1,
                2.0 * b.radius_m[k],
                run.density_kg_per_m3,
                b.x_m[k],
                b.y_m[k]
            );
        }
    }
    if let Some((vx, vy, omega)) = velocities {
        let _ = writeln!(s, "\nVelocities\n");
        for k in 0..b.len() {
            match particles {
                Particles::PointMasses => writeln!(s, "{} {:e} {:e} 0", k + 1, vx[k], vy[k]),
                Particles::Spheres => writeln!(s, "{} {:e} {:e} 0 0 0 {:e}", k + 1, vx[k], vy[k], omega[k]),
            }
            .unwrap_or(());
        }
    }
    let _ = writeln!(s, "\nBonds\n");
    let mut id = 0;
    for (c, t) in model.contacts.iter().zip(of_contact) {
        if let Some(t) = t {
            id += 1;
            let _ = writeln!(s, "{id} {t} {} {}", c.i + 1, c.j + 1);
        }
    }
    s
}

/// What the input script is for.
#[derive(Debug, Clone, Copy, PartialEq)]
struct ScriptKind {
    style: BondStyle,
    pair_granular: bool,
    particles: Particles,
    /// `Some(steps)`: a timing run of that many steps instead of the load protocol.
    timed_steps: Option<u64>,
}

fn input_script(model: &Model, run: &LammpsRun, types: &[BondType], kind: ScriptKind) -> String {
    let (style, pair_granular, point_masses) =
        (kind.style, kind.pair_granular, kind.particles == Particles::PointMasses);
    let b = &model.balls;
    let mut s = String::new();
    script_head(&mut s, model, run, "f f p", point_masses);
    if point_masses {
        w(&mut s, "# point masses: the disc mass rho*pi*R^2*t of each type is in the data file");
    } else {
        w(&mut s, "\n# disc mass m = rho*pi*R^2*t, inertia m*R^2/2 (fix nve/bpm/sphere disc)");
        let _ = writeln!(
            s,
            "variable        mass atom {:e}*PI*radius*radius*{:e}\nset             group all mass v_mass",
            run.density_kg_per_m3, model.thickness_m
        );
    }
    bond_section(&mut s, model, run, types, style, pair_granular);
    w(
        &mut s,
        if point_masses {
            "\nfix             integrate all nve"
        } else {
            "\nfix             integrate all nve/bpm/sphere disc"
        },
    );
    let walls = wall_fixes(model, run, &mut s);
    w(&mut s, "fix             plane all enforce2d");
    if kind.timed_steps.is_none() {
        w(&mut s, "\n# undamped unbalanced force (for the equilibrium test), then local damping");
        w(&mut s, "fix             unbalanced all store/force");
    }
    if point_masses {
        // damping/cundall needs rotational state; a viscous damping time of 1000 steps instead
        let r = b.radius_m.first().copied().unwrap_or(0.0);
        let mass = run.density_kg_per_m3 * std::f64::consts::PI * r * r * model.thickness_m;
        let _ = writeln!(s, "fix             damping all viscous {:e}", mass / (1000.0 * run.dt_s));
    } else {
        let _ = writeln!(s, "fix             damping all damping/cundall {0:e} {0:e}", run.local_damping);
    }
    let _ = writeln!(s, "timestep        {:e}", run.dt_s);
    match (&run.load, walls, kind.timed_steps) {
        (_, _, Some(steps)) => {
            w(&mut s, "\n# timing: nothing but the steps in the loop; LAMMPS prints the loop time and its CPU use");
            let _ =
                writeln!(s, "thermo          {steps}\nthermo_style    custom step pe ke cpu\nrun             {steps}");
        }
        (Some(load), Some(measured), None) => loaded_run(&mut s, run, load, &measured, style),
        _ => {
            w(&mut s, "\n# no load yet (the test's walls or platens are added by the experiment): check the model");
            w(&mut s, "# is stress-free and runs");
            w(&mut s, "thermo_style    custom step pe ke\nthermo_modify   norm no\nrun             0");
        }
    }
    s
}

/// Append `line` and a newline.
fn w(s: &mut String, line: &str) {
    s.push_str(line);
    s.push('\n');
}

/// The script's prologue: units, dimension, atom style, communication, neighbours, `read_data`.
fn script_head(s: &mut String, model: &Model, run: &LammpsRun, boundary: &str, point_masses: bool) {
    let b = &model.balls;
    let r_max = b.radius_m.iter().fold(0.0f64, |m, &r| m.max(r));
    let r_min = b.radius_m.iter().fold(f64::INFINITY, |m, &r| m.min(r));
    let _ = writeln!(s, "# hcpdem export-lammps: case {} ({})", run.case_id, run.title);
    w(s, "# Parameter mapping and semantic differences: hcpdem docs, module export::lammps. SI units.");
    let _ = writeln!(s, "units           si\ndimension       2\nboundary        {boundary}");
    w(s, if point_masses { "atom_style      bond" } else { "atom_style      bpm/sphere" });
    // bonds are computed with newton off (required by breaking BPM bonds); ghosts carry velocities
    w(s, "newton          on off");
    let _ = writeln!(s, "comm_modify     vel yes cutoff {:e}", 4.0 * r_max);
    let _ = writeln!(s, "neighbor        {:e} bin\nneigh_modify    every 1 delay 0 check yes", 0.1 * r_min);
    w(s, "processors      * * 1\nread_data       data.lammps");
}

/// The bond style and coefficients, and the pair style of unbonded contacts.
fn bond_section(
    s: &mut String,
    model: &Model,
    run: &LammpsRun,
    types: &[BondType],
    style: BondStyle,
    pair_granular: bool,
) {
    w(s, "\n# bonded contacts");
    match style {
        BondStyle::Harmonic => {
            w(s, "bond_style      harmonic");
            for t in types {
                let _ = writeln!(
                    s,
                    "bond_coeff      {} {:e} {:e}   # law {}: K = kn/2",
                    t.bond_type,
                    0.5 * t.kn_n_per_m,
                    t.r0_m.unwrap_or(0.0),
                    t.law
                );
            }
        }
        _ => {
            let brk = if run.bonds_break { "yes" } else { "no" };
            let _ = writeln!(s, "bond_style      bpm/rotational break {brk} smooth no normalize no");
            w(s, "#               type Kr Ks Kt Kb Fcr Fcs Tct Tcb gamma_n gamma_s gamma_r gamma_t");
            for t in types {
                let (fcr, fcs) = if run.bonds_break {
                    (t.tensile_strength_n.unwrap_or(NEVER), t.shear_strength_n.unwrap_or(NEVER))
                } else {
                    (NEVER, NEVER)
                };
                let _ = writeln!(
                    s,
                    "bond_coeff      {} {:e} {:e} 0 0 {fcr:e} {fcs:e} {NEVER:e} {NEVER:e} 0 0 0 0   # law {}",
                    t.bond_type, t.kn_n_per_m, t.ks_n_per_m, t.law
                );
            }
        }
    }
    if pair_granular {
        w(s, "\n# unbonded and newly formed contacts: linear spring, Coulomb friction (no bond)");
        w(s, "pair_style      granular\nspecial_bonds   lj 0 1 1 coul 1 1 1");
        let groups = model.group_names.len();
        for g1 in 0..groups {
            for g2 in g1..groups {
                let law = &model.laws[model.law_between(g1 as u32, g2 as u32) as usize];
                let _ = writeln!(
                    s,
                    "pair_coeff      {} {} hooke {:e} 0 tangential linear_history {:e} 0 {:e}",
                    g1 + 1,
                    g2 + 1,
                    law.kn_n_per_m,
                    law.ks_n_per_m,
                    law.friction
                );
            }
        }
    } else {
        w(s, "pair_style      none   # every contact is a bond that does not break");
    }
}

/// The measured wall's variables, for the results.
struct Measured {
    force_variable: String,
}

fn id_list(ids: &[u32]) -> Vec<String> {
    ids.chunks(40).map(|c| c.iter().map(|b| (b + 1).to_string()).collect::<Vec<_>>().join(" ")).collect()
}

/// Wall springs; returns the measured wall's force variable when there is a load.
fn wall_fixes(model: &Model, run: &LammpsRun, s: &mut String) -> Option<Measured> {
    if model.wall_contacts.is_empty() {
        return None;
    }
    let _ = writeln!(
        s,
        "\n# rigid walls: a bilateral normal spring k_w between each ball and its wall, along the normal m"
    );
    let _ = writeln!(s, "# (spring/self about the initial position + k_w*(d.m)*m as the wall's displacement d ramps)");
    if let Some(load) = &run.load {
        let _ = writeln!(
            s,
            "variable        ramp equal (step<{0})*0.5*(1.0-cos(PI*step/{0}))+(step>={0})",
            load.ramp_steps
        );
    }
    let mut measured = None;
    for (w, wall) in model.walls.iter().enumerate() {
        let ids: Vec<u32> = model.wall_contacts.iter().filter(|c| c.wall as usize == w).map(|c| c.ball).collect();
        if ids.is_empty() {
            continue;
        }
        let name = format!("wall_{}", wall.name);
        for chunk in id_list(&ids) {
            let _ = writeln!(s, "group           {name} id {chunk}");
        }
        let (axis, sign) = wall_axis(model, w).unwrap_or((1, 1.0));
        let dir = ["x", "y"][axis];
        let kw = wall.kn_n_per_m;
        let _ = writeln!(s, "fix             {name} {name} spring/self {kw:e} {dir}");
        let d = run.load.as_ref().map_or([0.0; 2], |l| l.wall_displacement_m[w]);
        let dm = d[axis] * sign;
        if dm != 0.0 {
            let push = kw * dm * sign;
            let (fx, fy) = if axis == 0 {
                (format!("v_push_{}", wall.name), "0.0".into())
            } else {
                ("0.0".into(), format!("v_push_{}", wall.name))
            };
            let _ = writeln!(s, "variable        push_{} equal {push:e}*v_ramp", wall.name);
            let _ = writeln!(s, "fix             push_{} {name} addforce {fx} {fy} 0.0", wall.name);
        }
        if run.load.as_ref().is_some_and(|l| l.measured_wall == w) {
            // force of the balls on the wall against its motion: s·Σ k_w·(d·m − u·m), s = sign(d·m)
            let against = if dm < 0.0 { -1.0 } else { 1.0 };
            let _ = writeln!(
                s,
                "compute         u_{0} {name} displace/atom\ncompute         su_{0} {name} reduce sum c_u_{0}[{1}]",
                wall.name,
                axis + 1
            );
            let _ = writeln!(
                s,
                "variable        wall_force equal {:e}*({:e}*{}*v_ramp-({sign:e})*c_su_{})",
                against * kw,
                dm,
                ids.len(),
                wall.name
            );
            let _ = writeln!(s, "variable        wall_contacts equal {}", ids.len());
            measured = Some(Measured { force_variable: "wall_force".into() });
        }
    }
    measured
}

fn loaded_run(s: &mut String, run: &LammpsRun, load: &WallLoad, measured: &Measured, style: BondStyle) {
    let f = &measured.force_variable;
    let _ = writeln!(s, "\n# equilibrium: mean |undamped unbalanced force| / (wall force per wall contact)");
    let _ = writeln!(
        s,
        "variable        fu atom sqrt(f_unbalanced[1]^2+f_unbalanced[2]^2)\ncompute         fu all reduce ave v_fu"
    );
    let _ = writeln!(s, "variable        ratio equal c_fu/((abs(v_{f})+1e-300)/v_wall_contacts)");
    let _ = writeln!(s, "variable        modulus equal v_{f}/{:e}/{:e}", load.stress_area_m2, load.strain);
    let every = (load.ramp_steps / 10).max(1);
    let _ = writeln!(
        s,
        "thermo          {every}\nthermo_style    custom step v_ramp v_{f} v_ratio\nthermo_modify   norm no"
    );
    let _ = writeln!(s, "\n# ramp, then hold until equilibrium (or the step budget is spent)");
    let _ = writeln!(s, "run             {}", load.ramp_steps);
    let hold = run.max_steps.saturating_sub(load.ramp_steps).max(1);
    match run.equilibrium {
        Equilibrium::ForceRatio(target) => {
            let _ =
                writeln!(s, "fix             halt all halt {} v_ratio < {target:e} error continue", run.check_every);
            let _ = writeln!(s, "run             {hold}\nunfix           halt");
            let _ = writeln!(s, "variable        converged equal v_ratio<{target:e}");
        }
        Equilibrium::WallForceSettled { rel_change, window_steps } => {
            let windows = (hold / window_steps.max(1)).max(1);
            let _ =
                writeln!(s, "# the wall force changes by less than {rel_change:e} of itself over {window_steps} steps");
            let _ = writeln!(s, "variable        converged equal 0\nvariable        fprev equal $(v_{f})");
            let _ = writeln!(s, "variable        window loop {windows}\nlabel           hold");
            let _ = writeln!(s, "run             {window_steps} pre no post no");
            let _ = writeln!(
                s,
                "if              \"$(abs(v_{f}-v_fprev)) < $({rel_change:e}*abs(v_{f}))\" then &\n                \"variable converged equal 1\" \"jump SELF held\""
            );
            let _ =
                writeln!(s, "variable        fprev equal $(v_{f})\nnext            window\njump            SELF hold");
            let _ = writeln!(s, "label           held\nvariable        window delete");
        }
    }
    let id = &run.case_id;
    let _ = writeln!(
        s,
        "\n# results for `hcpdem check --results` (scalars; scripts/lammps_results.py adds the bond forces)"
    );
    let _ = writeln!(
        s,
        "print           \"\"\"{{\"method\": \"dynamic\", \"solver\": \"LAMMPS {}\", \"results\": [\n\
         {{\"case\": \"{id}\", \"quantity\": \"top_wall_force_n\", \"value\": $(v_{f}:%.17g)}},\n\
         {{\"case\": \"{id}\", \"quantity\": \"apparent_modulus_pa\", \"value\": $(v_modulus:%.17g)}}],\n\
         \"run\": {{\"steps\": $(step), \"ramp_steps\": {}, \"unbalanced_ratio\": $(v_ratio:%.6e), \"converged\": $(v_converged)}}}}\"\"\" file results.json screen no",
        style.lammps_name(),
        load.ramp_steps
    );
    let forces = if style == BondStyle::Harmonic { "fx fy" } else { "b5 b6" };
    let _ = writeln!(s, "\n# bond forces (on the first atom of each bond) and positions, for the post-processor");
    let _ = writeln!(
        s,
        "compute         bforce all bond/local {forces}\ncompute         bpair all property/local batom1 batom2 btype"
    );
    let _ = writeln!(
        s,
        "dump            bonds all local 1 bonds.dump c_bpair[1] c_bpair[2] c_bpair[3] c_bforce[1] c_bforce[2]"
    );
    let _ =
        writeln!(s, "dump_modify     bonds format float %.17g\ndump            atoms all custom 1 atoms.dump id x y");
    let _ = writeln!(
        s,
        "dump_modify     atoms format float %.17g sort id\nrun             0\nundump          bonds\nundump          atoms"
    );
}

/// A timing deck of `hcpdem bench-dem`'s lattice ([`crate::dynamics::bench::lattice_model`]): the
/// same model, time step, damping and seeded initial velocities, stepped `steps` times with
/// nothing else in the loop (thermo output only at the start and the end). LAMMPS prints the
/// loop's wall time and its CPU use.
///
/// - [`BondStyle::BpmRotational`]: the same physics as `bench-dem` (normal + shear springs,
///   rotation, Cundall damping, the four walls' springs).
/// - [`BondStyle::Harmonic`]: normal springs only on point masses (`atom_style bond`, `fix nve`,
///   `K = k_n/2`), the walls' springs, and `fix viscous` damping (`damping/cundall` needs
///   rotational state): a code doing less physics, for scale.
pub fn bench_deck(balls: u32, steps: u64, style: BondStyle) -> Result<LammpsDeck> {
    crate::dynamics::bench::check_cost("--bench-steps", balls, steps)?;
    let mut model = crate::dynamics::bench::lattice_model(balls)?;
    let sim = crate::dynamics::bench::lattice_simulation(balls)?;
    let style = match style {
        BondStyle::Harmonic => {
            for law in &mut model.laws {
                law.ks_n_per_m = 0.0;
            }
            BondStyle::Harmonic
        }
        _ => BondStyle::BpmRotational,
    };
    let title = format!("bench-dem lattice, {} balls, {steps} steps, {}", model.balls.len(), style.lammps_name());
    let run = LammpsRun {
        max_steps: steps,
        bonds_break: false,
        bond_style: style,
        ..unloaded_run(&model, &format!("bench.{balls}"), &title)?
    };
    let (types, of_contact) = bond_types(&model, style);
    let st = sim.state_snapshot(); // the model's ball order
    let particles = if style == BondStyle::Harmonic { Particles::PointMasses } else { Particles::Spheres };
    let velocities = Some((&st.vx_m_per_s[..], &st.vy_m_per_s[..], &st.omega_rad_per_s[..]));
    let data = data_file(&model, &run, &types, &of_contact, particles, velocities);
    let kind = ScriptKind { style, pair_granular: false, particles, timed_steps: Some(steps) };
    let input = input_script(&model, &run, &types, kind);
    let bonds = of_contact.iter().flatten().count();
    let info = DeckInfo::new(&model, run, style, false, types, bonds);
    Ok(LammpsDeck { data, input, info })
}

/// The files of a deck, in the order [`write()`] writes them.
pub const DECK_FILES: [&str; 3] = ["data.lammps", "in.lammps", "case-info.json"];

/// Write `data.lammps`, `in.lammps` and `case-info.json` into `dir` as one atomic output set
/// ([`crate::fsio::OutputSet`]): a failure (a full disk, a kill) leaves an earlier deck in `dir`
/// whole, and a directory holding files hcpdem did not write (LAMMPS's own output, other files) is
/// refused. Returns the paths written.
pub fn write(deck: &LammpsDeck, dir: &Path) -> Result<Vec<PathBuf>> {
    let info = serde_json::to_string_pretty(&deck.info).map_err(|e| Error::Invalid(format!("case-info: {e}")))?;
    let mut set = crate::fsio::OutputSet::create(dir, &DECK_FILES)?;
    for (name, text) in DECK_FILES.iter().zip([&deck.data, &deck.input, &info]) {
        set.write(name, text.as_bytes())?;
    }
    set.commit()?;
    Ok(DECK_FILES.iter().map(|n| dir.join(n)).collect())
}
