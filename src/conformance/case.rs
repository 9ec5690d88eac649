//! The cases of the conformance suite: each a [`Model`], a protocol per [`Method`], the quantities
//! it is graded on with their expected values and where they come from.

use std::sync::OnceLock;

use super::check::read;
use super::solver::{Problem, Response, StaticOracle};
use crate::cases::{self, Method, NeutralCase, Origin, SuiteCase, Tolerance};
use crate::contact::{BondStrength, ContactLaw};
use crate::dynamics::DemParams;
use crate::error::{Error, Result};
use crate::exec::Executor;
use crate::lab::{self, BoxTest, IdtTest, Protocol, RampDuration, Sampling};
use crate::lattice::LatticeKind;
use crate::model::Model;
use crate::scene::{DemTable, IdtScene, LoadKind};

/// A graded quantity.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Quantity {
    /// Box: top-wall stress over the nominal strain, Pa ([`cases::Quantity::ApparentModulus`]).
    ApparentModulus,
    /// Box: the gauge (top-wall) load, N ([`cases::Quantity::TopWallForce`]).
    TopWallForce,
    /// Box: stress at the first bond break, Pa — measured when a bond broke during the run, else
    /// the final contact forces scaled to the first strength reached
    /// ([`cases::Quantity::FirstBreakStress`], [`lab::first_break`]).
    FirstBreakStress,
    /// Box: the normal and shear force of every initial contact, N, graded relative to the
    /// largest expected contact force ([`cases::Quantity::ContactNormal`]).
    ContactForces,
    /// IDT: the secant stiffness `P(δ½)/δ½` of the gauge curve at the case's `δ½`, N/m.
    SecantStiffness,
    /// IDT: the gauge load at the first bond break, N.
    FirstBreakLoad,
}

/// IDT quantities, static solvers: relative tolerance.
pub const IDT_STATIC_REL: f64 = 1e-6;

const WHY_IDT_STATIC: &str = "a static solver reads the IDT as the sequentially linear path of the same \
    linearised model (initial geometry and contact normals, unilateral strip contacts, supports): between events \
    everything is linear in δ and each event is the root of a linear function, so two implementations differ by \
    rounding only (the independent banded-Cholesky path of examples/oracle_in_a_test.rs agrees to 9.8e-13 on \
    the secant stiffness, measured); 1e-6 leaves room for an iterative solve and is far below what a modelling \
    error moves (ball j's rotation mis-signed in the shear term: +5.3e-2 on the stiffness, +2.4e-1 on the first \
    break)";
const WHY_IDT_DYNAMIC_STIFFNESS: &str = "the IDT twin check's bound (lab::IDT_TWIN_STIFFNESS_TOLERANCE): at \
    0.5 mm/s (v/c = 1.8e-6) a DEM differs from the linear path by its geometric nonlinearity at the loaded \
    balls (~the local strain, 1.6e-3) and the static path's linearised strip contacts; hcpdem's DEM meets it \
    with −0.16 % (tests/idt.rs)";
const WHY_IDT_DYNAMIC_FIRST_BREAK: &str = "the IDT twin check's bound (lab::IDT_TWIN_FIRST_BREAK_TOLERANCE): \
    one bond's force against its strength is sharper than a secant, so twice the stiffness bound; hcpdem's DEM \
    meets it with −0.34 % (tests/idt.rs)";

impl Quantity {
    /// Name in reports (the results-file name of [`cases`] for the box quantities).
    pub fn name(self) -> &'static str {
        match self {
            Quantity::ApparentModulus => "apparent_modulus_pa",
            Quantity::TopWallForce => "top_wall_force_n",
            Quantity::FirstBreakStress => "first_break_stress_pa",
            Quantity::ContactForces => "contact_forces_n",
            Quantity::SecantStiffness => "secant_stiffness_n_per_m",
            Quantity::FirstBreakLoad => "first_break_load_n",
        }
    }

    /// The tolerance for results of `method` on a case at nominal `strain`: [`cases::tolerance`]
    /// for the box quantities, the IDT twin check's bounds (dynamic) or [`IDT_STATIC_REL`]
    /// (static) for the IDT ones.
    pub fn tolerance(self, method: Method, strain: f64) -> Tolerance {
        let boxed = |q: cases::Quantity| cases::tolerance(&q, method, strain);
        let idt = |rel: f64, why: &'static str| Tolerance::relative(rel, cases::Scale::Value, why);
        match (self, method) {
            (Quantity::ApparentModulus, _) => boxed(cases::Quantity::ApparentModulus),
            (Quantity::TopWallForce, _) => boxed(cases::Quantity::TopWallForce),
            (Quantity::FirstBreakStress, _) => boxed(cases::Quantity::FirstBreakStress),
            (Quantity::ContactForces, _) => boxed(cases::Quantity::ContactNormal { i: 0, j: 1 }),
            (Quantity::SecantStiffness | Quantity::FirstBreakLoad, Method::Static) => {
                idt(IDT_STATIC_REL, WHY_IDT_STATIC)
            }
            (Quantity::SecantStiffness, Method::Dynamic) => {
                idt(lab::IDT_TWIN_STIFFNESS_TOLERANCE, WHY_IDT_DYNAMIC_STIFFNESS)
            }
            (Quantity::FirstBreakLoad, Method::Dynamic) => {
                idt(lab::IDT_TWIN_FIRST_BREAK_TOLERANCE, WHY_IDT_DYNAMIC_FIRST_BREAK)
            }
        }
    }
}

/// Where a case comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Family {
    /// A scene of `spec/scenes/` (the paper's Section 2 stiffness and bond tests).
    SpecScene,
    /// A model vector of `spec/cases.json`.
    SpecVector,
    /// A generated extreme (stiffness contrast, tiny and huge balls).
    Extreme,
    /// A generated static case of [`cases::suite`] (`static.*`: thickness, strain, radii,
    /// compression-only contacts, inclined walls).
    Generated,
    /// An indirect tensile test on a specimen.
    Idt,
}

/// How a case's quantities are read from a [`super::Response`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Geometry {
    /// A confined box: stress = gauge load/(width·t), modulus = stress/strain.
    Box {
        /// Box width `W`, m.
        width_m: f64,
        /// Box height `H`, m.
        height_m: f64,
        /// Nominal strain of the top-wall displacement.
        strain: f64,
        /// Compression or tension.
        load: LoadKind,
    },
    /// An IDT: the secant stiffness is read at `half_displacement_m` of the gauge curve.
    Idt {
        /// `δ½`, m: half the oracle's first-break displacement.
        half_displacement_m: f64,
    },
}

/// An expected value.
#[derive(Debug, Clone, PartialEq)]
pub struct Expected {
    /// The quantity.
    pub quantity: Quantity,
    /// Its value, in the quantity's unit.
    pub value: f64,
    /// Where the value comes from (a closed form, `spec/cases.json`, hcpdem's static oracle).
    pub source: String,
}

/// Expected forces of every initial contact, in the model's contact order.
#[derive(Debug, Clone, PartialEq)]
pub struct ExpectedContacts {
    /// Normal forces, N, tension positive.
    pub fn_n: Vec<f64>,
    /// Shear forces, N.
    pub fs_n: Vec<f64>,
    /// Where they come from.
    pub source: String,
}

/// One case of the suite.
#[derive(Debug, Clone, PartialEq)]
pub struct Case {
    /// Stable id (`scene.<stem>`, `spec.<cases.json id>`, `extreme.<name>`, `idt.<name>`).
    pub id: String,
    /// Human title.
    pub title: String,
    /// Where it comes from.
    pub family: Family,
    /// The model.
    pub model: Model,
    /// The protocol a static solver is given.
    pub static_protocol: Protocol,
    /// The protocol an explicit (dynamic) solver is given.
    pub dynamic_protocol: Protocol,
    /// The settings hcpdem's DEM runs it with (densities matter to other explicit codes).
    pub dem: DemParams,
    /// How the quantities are read.
    pub geometry: Geometry,
    /// Expected scalar quantities.
    pub expected: Vec<Expected>,
    /// Expected contact forces (box cases).
    pub contacts: Option<ExpectedContacts>,
    /// What the case exercises, and anything a solver must model for it.
    pub notes: String,
}

/// A case is *heavy* for an explicit code above this many balls.
pub const HEAVY_BALLS: usize = 800;
/// … or above this ratio of the stiffest to the softest spring (the DEM's time step is set by the
/// stiffest, its settling time by the softest).
pub const HEAVY_CONTRAST: f64 = 100.0;

impl Case {
    /// The protocol for `method`.
    pub fn protocol(&self, method: Method) -> &Protocol {
        match method {
            Method::Static => &self.static_protocol,
            Method::Dynamic => &self.dynamic_protocol,
        }
    }

    /// The problem a solver of `method` is given.
    pub fn problem(&self, method: Method) -> Problem<'_> {
        Problem { case_id: &self.id, model: &self.model, protocol: self.protocol(method), dem: &self.dem }
    }

    /// The nominal strain the box tolerances depend on (0 for an IDT).
    pub fn strain(&self) -> f64 {
        match self.geometry {
            Geometry::Box { strain, .. } => strain,
            Geometry::Idt { .. } => 0.0,
        }
    }

    /// Ratio of the stiffest to the softest normal spring (ball–ball laws and walls).
    pub fn stiffness_contrast(&self) -> f64 {
        let m = &self.model;
        let springs = m.laws.iter().map(|l| l.kn_n_per_m).chain(m.walls.iter().map(|w| w.kn_n_per_m));
        let (lo, hi) = springs.fold((f64::INFINITY, 0.0f64), |(lo, hi), k| (lo.min(k), hi.max(k)));
        hi / lo
    }

    /// Costly for an explicit code: an IDT, more than [`HEAVY_BALLS`] balls or a stiffness
    /// contrast above [`HEAVY_CONTRAST`]. [`crate::conformance_tests!`] can mark these `#[ignore]`.
    pub fn heavy(&self) -> bool {
        self.family == Family::Idt || self.model.balls.len() > HEAVY_BALLS || self.stiffness_contrast() > HEAVY_CONTRAST
    }
}

/// The generated extremes, by id.
pub const EXTREMES: [&str; 4] = [
    "extreme.scc_bimaterial_kn_contrast_1e4_10x20",
    "extreme.hcp_bimaterial_kn_contrast_1e4_10x20",
    "extreme.hcp_ks_eq_kn_radius_1e-6_5x10_tension",
    "extreme.hcp_ks_eq_kn_radius_1e3_5x10_tension",
];

/// The IDT case's id.
pub const IDT_CASE: &str = "idt.ci_mix1_seed7";

const IDT_SCENE: &str = include_str!("../../spec/scenes/idt/idt_ci_mix1_seed7.toml");

/// Every case id, in suite order: the spec scenes and `spec/cases.json` vectors of
/// [`cases::suite`], the generated [`EXTREMES`], the IDT. Cheap (builds no model).
pub fn ids() -> Result<Vec<String>> {
    let mut out: Vec<String> = cases::suite()?.into_iter().map(|c| c.id).collect();
    out.extend(EXTREMES.iter().map(|s| s.to_string()));
    out.push(IDT_CASE.to_string());
    Ok(out)
}

/// The case `id` (the IDT's specimen is built once per process and cloned).
pub fn case(id: &str) -> Result<Case> {
    if id == IDT_CASE {
        static IDT: OnceLock<Result<Case>> = OnceLock::new();
        return IDT.get_or_init(idt_case).clone();
    }
    if EXTREMES.contains(&id) {
        return extreme_case(id);
    }
    match cases::find(id)? {
        Some(c) => box_case(&c),
        None => Err(Error::Invalid(format!(
            "conformance: no case `{id}` (hcpdem::conformance::ids() lists {} cases)",
            ids()?.len()
        ))),
    }
}

/// Every case, in [`ids`] order.
pub fn suite() -> Result<Vec<Case>> {
    ids()?.iter().map(|id| case(id)).collect()
}

fn box_geometry(test: &BoxTest, width_m: f64, height_m: f64) -> Geometry {
    Geometry::Box { width_m, height_m, strain: test.strain, load: test.load }
}

/// A case of [`cases::suite`]: expected values from its neutral export (the `spec/cases.json`
/// value where that file states one, else the static oracle).
fn box_case(sc: &SuiteCase) -> Result<Case> {
    let setup = sc.setup()?;
    let (neutral, _) = NeutralCase::of(sc)?;
    let e = &neutral.expected;
    let source = |name: &str| e.source.get(name).cloned().unwrap_or_default();
    let mut expected = vec![
        Expected {
            quantity: Quantity::ApparentModulus,
            value: e.apparent_modulus_pa,
            source: source("apparent_modulus_pa"),
        },
        Expected { quantity: Quantity::TopWallForce, value: e.top_wall_force_n, source: source("top_wall_force_n") },
    ];
    if let Some(v) = e.first_break_stress_pa {
        expected.push(Expected {
            quantity: Quantity::FirstBreakStress,
            value: v,
            source: source("first_break_stress_pa"),
        });
    }
    let (family, notes) = match &sc.origin {
        Origin::SpecScene { .. } => (
            Family::SpecScene,
            "a spec scene (spec/scenes/): confined box, bilateral wall springs, bonded contacts".to_string(),
        ),
        Origin::SpecCase { .. } => (
            Family::SpecVector,
            "a model vector of spec/cases.json: confined box, bilateral wall springs, bonded contacts".to_string(),
        ),
        Origin::Generated { what } => (
            Family::Generated,
            format!(
                "a generated static case ({what}); unbonded contacts are compression-only and frictionless \
                 (spec/cases-export.md)"
            ),
        ),
    };
    Ok(Case {
        id: sc.id.clone(),
        title: sc.title.clone(),
        family,
        static_protocol: setup.static_protocol,
        dynamic_protocol: setup.dynamic_protocol,
        dem: setup.dem,
        geometry: Geometry::Box {
            width_m: setup.width_m,
            height_m: setup.height_m,
            strain: setup.strain,
            load: setup.load,
        },
        expected,
        contacts: Some(ExpectedContacts {
            fn_n: e.contact_fn_n.clone(),
            fs_n: e.contact_fs_n.clone(),
            source: source("contact_fn_n, contact_fs_n"),
        }),
        model: setup.model,
        notes,
    })
}

fn law(kn_n_per_m: f64, ks_n_per_m: f64, bond: Option<BondStrength>) -> ContactLaw {
    ContactLaw { kn_n_per_m, ks_n_per_m, friction: 0.5, bond }
}

fn box_test(kind: LatticeKind, columns: u32, rows: u32, radius_m: f64, law: ContactLaw, load: LoadKind) -> BoxTest {
    BoxTest {
        name: String::new(),
        kind,
        columns,
        rows,
        radius_m,
        thickness_m: 1.0,
        law,
        wall_kn_n_per_m: law.kn_n_per_m,
        load,
        strain: 1e-4,
        always_rotate: false,
        dem: DemTable::default(),
    }
}

/// A box case without expected values yet (filled from a closed form or a reference solve).
fn bare_box_case(id: &str, title: &str, test: &BoxTest, edit: impl FnOnce(f64, &mut Model)) -> Result<Case> {
    let (lattice, mut model) = test.build()?;
    edit(lattice.height_m, &mut model);
    Ok(Case {
        id: id.into(),
        title: title.into(),
        family: Family::Extreme,
        static_protocol: test.static_protocol(&lattice, &model),
        dynamic_protocol: test.dem_protocol(&lattice, &model)?,
        dem: test.dem.solver(),
        geometry: box_geometry(test, lattice.width_m, lattice.height_m),
        expected: Vec::new(),
        contacts: None,
        model,
        notes: String::new(),
    })
}

/// Two phases: the balls above mid-height get the `stiff` law; a contact takes the stiff law
/// only when both its balls are stiff (the interface contacts are soft).
fn bimaterial(height_m: f64, model: &mut Model, stiff: ContactLaw) {
    for k in 0..model.balls.len() {
        model.balls.group[k] = u32::from(model.balls.y_m[k] > 0.5 * height_m);
    }
    model.group_names = vec!["soft".into(), "stiff".into()];
    model.laws.push(stiff);
    model.group_laws = vec![0, 0, 0, 1];
    for c in &mut model.contacts {
        let (gi, gj) = (model.balls.group[c.i as usize], model.balls.group[c.j as usize]);
        c.law = model.group_laws[(gi * 2 + gj) as usize];
    }
}

/// The static oracle's readings of `case` (every quantity in `quantities`, and the contacts).
fn oracle_readings(case: &Case, quantities: &[Quantity]) -> Result<(Vec<f64>, Vec<f64>, Vec<f64>)> {
    let m = StaticOracle
        .run_problem(&case.problem(Method::Static))
        .map_err(|e| Error::Solve(format!("{}: {e}", case.id)))?;
    let response = Response::from(&m);
    let mut probe = case.clone();
    probe.expected = quantities.iter().map(|&q| Expected { quantity: q, value: 0.0, source: String::new() }).collect();
    let r = read(&probe, &response);
    let values = r.scalars.into_iter().map(|(_, v)| v.map_err(Error::Solve)).collect::<Result<Vec<f64>>>()?;
    let (fnn, fs) = r.contacts.map_err(Error::Solve)?;
    Ok((values, fnn, fs))
}

const ORACLE: &str = "hcpdem static oracle (exec::LinearStatic)";

fn extreme_case(id: &str) -> Result<Case> {
    let strong = |t: f64| Some(BondStrength { tensile_n: t, shear_n: t });
    match id {
        "extreme.scc_bimaterial_kn_contrast_1e4_10x20" => {
            let (kn_soft, kn_stiff) = (1e5, 1e9);
            let test = box_test(LatticeKind::Scc, 10, 20, 0.01, law(kn_soft, 0.0, None), LoadKind::ConfinedCompression);
            let mut c = bare_box_case(id, "SCC 10 × 20, ks = 0, upper half 1e4 × stiffer", &test, |h, m| {
                bimaterial(h, m, law(kn_stiff, 0.0, None))
            })?;
            let Geometry::Box { width_m, height_m, strain, .. } = c.geometry else { unreachable!("a box") };
            // Springs in series: with ks = 0 the balls of a square lattice move only vertically,
            // so each of the 10 columns is one chain — 10 soft springs (rows 0–9 and the
            // interface, whose law is the soft one), 9 stiff ones and two wall springs kw = 1e5.
            let compliance = 10.0 / kn_soft + 9.0 / kn_stiff + 2.0 / test.wall_kn_n_per_m;
            let column_n = strain * height_m / compliance;
            let force = 10.0 * column_n;
            let closed = "closed form: 10 columns of springs in series, F = 10·ε·H/(10/kn_soft + 9/kn_stiff + 2/kw)";
            c.expected = vec![
                Expected {
                    quantity: Quantity::ApparentModulus,
                    value: force / (width_m * strain),
                    source: closed.into(),
                },
                Expected { quantity: Quantity::TopWallForce, value: force, source: closed.into() },
            ];
            let b = &c.model.balls;
            let vertical = |i: usize, j: usize| (b.y_m[j] - b.y_m[i]).abs() > (b.x_m[j] - b.x_m[i]).abs();
            let fn_n = c
                .model
                .contacts
                .iter()
                .map(|k| if vertical(k.i as usize, k.j as usize) { -column_n } else { 0.0 })
                .collect();
            c.contacts = Some(ExpectedContacts {
                fn_n,
                fs_n: vec![0.0; c.model.contacts.len()],
                source: "closed form: every vertical contact carries its column's force (compression), every \
                         horizontal one nothing"
                    .into(),
            });
            c.notes = "stiffness contrast 1e4 between two phases of one lattice, against a closed form".into();
            Ok(c)
        }
        "extreme.hcp_bimaterial_kn_contrast_1e4_10x20" => {
            let test = box_test(LatticeKind::Hcp, 10, 20, 0.01, law(1e5, 1e5, None), LoadKind::ConfinedCompression);
            let mut c = bare_box_case(id, "HCP 10 × 20, ks = kn, upper half 1e4 × stiffer", &test, |h, m| {
                bimaterial(h, m, law(1e9, 1e9, None))
            })?;
            let qs = [Quantity::ApparentModulus, Quantity::TopWallForce];
            let (v, fn_n, fs_n) = oracle_readings(&c, &qs)?;
            c.expected =
                qs.iter().zip(v).map(|(&q, value)| Expected { quantity: q, value, source: ORACLE.into() }).collect();
            c.contacts = Some(ExpectedContacts { fn_n, fs_n, source: ORACLE.into() });
            c.notes = "stiffness contrast 1e4 between two phases, with shear springs and rotations".into();
            Ok(c)
        }
        "extreme.hcp_ks_eq_kn_radius_1e-6_5x10_tension" | "extreme.hcp_ks_eq_kn_radius_1e3_5x10_tension" => {
            let radius_m = if id.contains("1e-6") { 1e-6 } else { 1e3 };
            let (r0, t0) = (0.01, 0.5);
            let make = |r: f64| {
                box_test(LatticeKind::Hcp, 5, 10, r, law(1e5, 1e5, strong(t0 * r / r0)), LoadKind::ConfinedTension)
            };
            let title = format!("HCP 5 × 10, ks = kn, R = {radius_m:e} m, bonded, confined tension");
            let mut c = bare_box_case(id, &title, &make(radius_m), |_, _| {})?;
            let reference = bare_box_case(id, &title, &make(r0), |_, _| {})?;
            let qs = [Quantity::ApparentModulus, Quantity::TopWallForce, Quantity::FirstBreakStress];
            let (v, fn_n, fs_n) = oracle_readings(&reference, &qs)?;
            let s = radius_m / r0;
            let source = format!(
                "{ORACLE} on the same box at R = {r0} m (strengths {t0} N), scaled: the lattice has no length scale, \
                 so forces scale with R and the modulus and the strength (bond strengths ∝ R) do not"
            );
            let scale = [1.0, s, 1.0];
            c.expected = qs
                .iter()
                .zip(v)
                .zip(scale)
                .map(|((&q, value), f)| Expected { quantity: q, value: value * f, source: source.clone() })
                .collect();
            c.contacts = Some(ExpectedContacts {
                fn_n: fn_n.iter().map(|f| f * s).collect(),
                fs_n: fs_n.iter().map(|f| f * s).collect(),
                source,
            });
            c.notes = format!("ball radius {radius_m:e} m: positions and forces {s:e} × those of the R = 0.01 m box");
            Ok(c)
        }
        _ => Err(Error::Invalid(format!("conformance: no extreme case `{id}`"))),
    }
}

/// The CI-size IDT (spec/scenes/idt/idt_ci_mix1_seed7.toml), strengths × its `[check]
/// strength_scale`, supports of [`lab::idt_supports`]; expected values from the static path of
/// the IDT twin check ([`lab::idt_static`], the [`crate::exec::SequentiallyLinear`] executor).
fn idt_case() -> Result<Case> {
    let scene = IdtScene::from_toml(IDT_SCENE)?;
    let test = IdtTest::from_scene(&scene)?;
    let mut setup = lab::with_supports(&test.setup(|_| {})?);
    let scale = scene.check.strength_scale;
    for law in &mut setup.model.laws {
        if let Some(b) = law.bond.as_mut() {
            b.tensile_n *= scale;
            b.shear_n *= scale;
        }
    }
    let path = lab::idt_static(&setup, true, 100_000)?;
    let fb = *path.breaks.first().ok_or_else(|| {
        Error::Invalid(format!("{IDT_CASE}: the static path reached no bond break ({:?})", path.stop))
    })?;
    let half = 0.5 * fb.displacement_m;
    let stiffness = path.load_at(half) / half;
    let v = scene.check.rates_mm_per_s.iter().copied().fold(f64::INFINITY, f64::min) * 1e-3;
    let mut protocol = setup.protocol.clone();
    for &w in &setup.top_walls {
        protocol.drives[w as usize] = lab::Drive::Velocity { velocity_m_per_s: [0.0, -v] };
    }
    let limit = 3.0 * fb.displacement_m;
    protocol.termination.first_break = true;
    protocol.termination.post_peak_fraction = None;
    protocol.termination.displacement_limit_m = Some(limit);
    protocol.termination.max_steps = (limit / (v * setup.dt_s)).ceil() as u64 + 1000;
    protocol.sampling = Sampling::Over { duration: RampDuration::Seconds(fb.displacement_m / v), samples: 4000 };
    let (bi, bj) = {
        let c = setup.model.contacts[fb.contact as usize];
        (c.i, c.j)
    };
    let source = "hcpdem static path of the IDT twin check (lab::idt_static, strengths × 0.05)";
    Ok(Case {
        id: IDT_CASE.into(),
        title: format!("{} (strengths × {scale}), to the first break", test.name),
        family: Family::Idt,
        static_protocol: protocol.clone(),
        dynamic_protocol: protocol,
        dem: setup.dem.clone(),
        geometry: Geometry::Idt { half_displacement_m: half },
        expected: vec![
            Expected { quantity: Quantity::SecantStiffness, value: stiffness, source: source.into() },
            Expected { quantity: Quantity::FirstBreakLoad, value: fb.load_n, source: source.into() },
        ],
        contacts: None,
        notes: format!(
            "{} balls of six phases (stiffness contrast {:.0}), two curved strips of 8 frictionless segment walls \
             each (no initial wall contacts: a ball touches a strip when its gap reaches 0), two x-supports; the \
             top strip moves down at {} mm/s. A static solver reads this as the path of the linearised model up \
             to the first break (contacts may form with balls within displacement_limit + 2R of a strip; a seated \
             contact with gap ≤ 1e-9 R is closed at the start). The oracle's first break is bond ({bi}, {bj}) at \
             δ = {:e} m; δ½ = {half:e} m",
            setup.model.balls.len(),
            setup.model.laws.iter().map(|l| l.kn_n_per_m).fold(0.0, f64::max)
                / setup.model.laws.iter().map(|l| l.kn_n_per_m).fold(f64::INFINITY, f64::min),
            v * 1e3,
            fb.displacement_m
        ),
        model: setup.model,
    })
}
