//! Phases of the HCP balls (aggregate, mastic, rubber, void) and the contact law of every pair
//! of phases, and the [`Model`] the experiments consume.

use rand::RngExt;
use rand_pcg::Pcg64;
use serde::{Deserialize, Serialize};

use super::search::MASTIC;
use crate::calibrate::{self, Flavour, InterfaceRule, Macro, TABLE2, table2_radius_times_thickness_m2};
use crate::contact::{BondStrength, ContactLaw};
use crate::error::{Error, Result, check_positive};
use crate::lattice::{DiscLattice, LatticeKind};
use crate::model::{BallContact, Balls, Model};
use crate::theory;

/// The phase of a ball.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, PartialOrd, Ord)]
#[serde(rename_all = "lowercase")]
pub enum Phase {
    /// Coarse aggregate (centre inside a clump).
    Aggregate,
    /// Asphalt mastic (binder + fines).
    Mastic,
    /// Crumb rubber (chosen from the mastic).
    Rubber,
    /// Air void (chosen from the mastic; removed from the model).
    Void,
}

impl Phase {
    /// Lower-case name.
    pub fn name(self) -> &'static str {
        match self {
            Phase::Aggregate => "aggregate",
            Phase::Mastic => "mastic",
            Phase::Rubber => "rubber",
            Phase::Void => "void",
        }
    }
}

/// Assign phases: aggregate where grouped into a clump, else mastic; then `n_rubber` and
/// `n_void` mastic balls chosen at random (partial Fisher–Yates over the mastic ids in order).
pub fn assign_phases(clump_of_ball: &[u32], n_rubber: usize, n_void: usize, rng: &mut Pcg64) -> Result<Vec<Phase>> {
    let mut phase: Vec<Phase> =
        clump_of_ball.iter().map(|&c| if c == MASTIC { Phase::Mastic } else { Phase::Aggregate }).collect();
    let mut mastic: Vec<u32> = (0..phase.len() as u32).filter(|&b| phase[b as usize] == Phase::Mastic).collect();
    if n_rubber + n_void > mastic.len() {
        return Err(Error::Invalid(format!(
            "rubber ({n_rubber} balls) and air voids ({n_void} balls) exceed the mastic ({} balls): lower \
             volumetrics.rubber_pct or volumetrics.air_voids_pct, or lower the coarse aggregate content",
            mastic.len()
        )));
    }
    for k in 0..n_rubber + n_void {
        let pick = rng.random_range(k..mastic.len());
        mastic.swap(k, pick);
        phase[mastic[k] as usize] = if k < n_rubber { Phase::Rubber } else { Phase::Void };
    }
    Ok(phase)
}

/// Rubber macro-properties (the paper gives none; typical crumb-rubber values).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct RubberProps {
    /// Young's modulus, Pa (default 10 MPa).
    pub young_pa: f64,
    /// Poisson's ratio (default 0.45).
    pub poisson: f64,
    /// Tensile strength, Pa (default 5 MPa).
    pub tensile_strength_pa: f64,
    /// Shear strength, Pa (default 5 MPa).
    pub shear_strength_pa: f64,
    /// Friction (default 0.58, as the mastic).
    pub friction: f64,
}

impl Default for RubberProps {
    fn default() -> Self {
        RubberProps { young_pa: 10e6, poisson: 0.45, tensile_strength_pa: 5e6, shear_strength_pa: 5e6, friction: 0.58 }
    }
}

/// The contact laws of the phase pairs.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PhaseLaws {
    /// Interface rule used for the mixed pairs.
    pub rule: InterfaceRule,
    /// Aggregate–aggregate (Table 2 "Aggregate").
    pub aggregate: ContactLaw,
    /// Mastic–mastic (Table 2 "Mastic").
    pub mastic: ContactLaw,
    /// Aggregate–mastic (Table 2 "Interface": stiffness by `rule`, printed strengths and friction).
    pub interface: ContactLaw,
    /// Rubber–rubber (paper flavour of [`calibrate::calibrate`] from [`RubberProps`]).
    pub rubber: ContactLaw,
    /// Rubber–mastic (stiffness by `rule`, the weaker bond, the lower friction).
    pub rubber_mastic: ContactLaw,
    /// Rubber–aggregate (likewise).
    pub rubber_aggregate: ContactLaw,
}

/// `rule` on two springs; two zero springs (two phases with `ks = 0`) combine to zero, not 0/0.
fn combine(rule: InterfaceRule, k1_n_per_m: f64, k2_n_per_m: f64) -> f64 {
    if k1_n_per_m == 0.0 && k2_n_per_m == 0.0 { 0.0 } else { rule.combine(k1_n_per_m, k2_n_per_m) }
}

fn mixed(rule: InterfaceRule, a: &ContactLaw, b: &ContactLaw) -> ContactLaw {
    let bond = match (a.bond, b.bond) {
        (Some(x), Some(y)) => {
            Some(BondStrength { tensile_n: x.tensile_n.min(y.tensile_n), shear_n: x.shear_n.min(y.shear_n) })
        }
        _ => None,
    };
    ContactLaw {
        kn_n_per_m: combine(rule, a.kn_n_per_m, b.kn_n_per_m),
        ks_n_per_m: combine(rule, a.ks_n_per_m, b.ks_n_per_m),
        friction: a.friction.min(b.friction),
        bond,
    }
}

/// Laws for balls of `radius_m` and a specimen of `thickness_m`: stiffnesses as printed in Table 2
/// (they do not depend on `R`), strengths from the printed σ, τ with `T_f = 2√3Rσt/3`,
/// `S_f = Rτt/2` (these reproduce Table 2's forces at its `R·t = 3.0e-5 m²`).
pub fn phase_laws(radius_m: f64, thickness_m: f64, rule: InterfaceRule, rubber: &RubberProps) -> Result<PhaseLaws> {
    check_positive("ball_radius_m", radius_m)?;
    check_positive("thickness_m", thickness_m)?;
    let table = |m: &calibrate::Table2Material, kn: f64, ks: f64| ContactLaw {
        kn_n_per_m: kn,
        ks_n_per_m: ks,
        friction: m.friction,
        bond: Some(BondStrength {
            tensile_n: theory::t2_tf(radius_m, m.tensile_strength_pa, thickness_m),
            shear_n: theory::t2_sf(radius_m, m.shear_strength_pa, thickness_m),
        }),
    };
    let (agg, mas, int) = (&TABLE2[0], &TABLE2[1], &TABLE2[2]);
    let aggregate = table(agg, agg.kn_n_per_m, agg.ks_n_per_m);
    let mastic = table(mas, mas.kn_n_per_m, mas.ks_n_per_m);
    let interface =
        table(int, rule.combine(agg.kn_n_per_m, mas.kn_n_per_m), rule.combine(agg.ks_n_per_m, mas.ks_n_per_m));
    let m = calibrate::calibrate(
        LatticeKind::Hcp,
        &Macro {
            young_pa: rubber.young_pa,
            poisson: rubber.poisson,
            tensile_strength_pa: rubber.tensile_strength_pa,
            shear_strength_pa: rubber.shear_strength_pa,
            friction: rubber.friction,
            radius_m,
            thickness_m,
        },
        Flavour::Paper,
    )?;
    let rubber_law = law_of(&m);
    Ok(PhaseLaws {
        rule,
        aggregate,
        mastic,
        interface,
        rubber: rubber_law,
        rubber_mastic: mixed(rule, &rubber_law, &mastic),
        rubber_aggregate: mixed(rule, &rubber_law, &aggregate),
    })
}

/// How the contact laws of the phases are derived from Table 2.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum Calibration {
    /// Table 2 as printed (the default): its `kn`, `ks` (independent of `R`), strengths from its
    /// σ, τ by T2TF/T2SF at the ball radius, the interface by the specimen's interface rule.
    #[default]
    Table2,
    /// The exact calibration of the same macro-properties ([`calibrate::calibrate`],
    /// [`Flavour::Exact`], plane stress) for aggregate and mastic from Table 2's E, ν, σ, τ and
    /// friction, ν clamped to the HCP lattice's reachable maximum 1/3 where higher (the mastic's
    /// 0.5, the rubber's 0.45); the interface's springs from the two by the interface rule and its
    /// strengths from Table 2's interface σ, τ by the exact first-break response of those springs
    /// ([`exact_phase_micro`]). Rubber likewise from [`RubberProps`].
    Exact,
}

impl Calibration {
    /// `table2` or `exact`.
    pub fn name(self) -> &'static str {
        match self {
            Calibration::Table2 => "table2",
            Calibration::Exact => "exact",
        }
    }

    /// Whether this is the default (for `skip_serializing_if`: files written before the option
    /// existed keep their bytes).
    pub fn is_table2(&self) -> bool {
        *self == Calibration::Table2
    }
}

/// The largest Poisson's ratio the bonded HCP lattice reaches (`ks = 0`):
/// `ν = (kn − ks)/(3kn + ks) ≤ 1/3` (spec/equations.md#T2KSTAR).
pub const HCP_MAX_POISSON: f64 = 1.0 / 3.0;

/// One phase of the exact calibration: what was asked, what was used and what came out.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ExactPhase {
    /// `aggregate`, `mastic`, `interface` or `rubber`.
    pub name: &'static str,
    /// Poisson's ratio asked (Table 2; `NaN` for the interface, which Table 2 gives none).
    pub poisson_asked: f64,
    /// Poisson's ratio calibrated for (the asked one clamped to [`HCP_MAX_POISSON`]; for the
    /// interface the lattice's ν with its springs).
    pub poisson_used: f64,
    /// Whether the asked ratio was clamped.
    pub clamped: bool,
    /// The micro-parameters and what the lattice does with them.
    pub micro: calibrate::Micro,
}

/// The exact calibration of Table 2's macro-properties at ball radius `radius_m` and thickness
/// `thickness_m` ([`Calibration::Exact`]): aggregate, mastic, the interface (springs by `rule`
/// from the two, strengths from Table 2's interface σ, τ) and the rubber.
pub fn exact_phase_micro(
    radius_m: f64,
    thickness_m: f64,
    rule: InterfaceRule,
    rubber: &RubberProps,
) -> Result<[ExactPhase; 4]> {
    let exact = Flavour::Exact { plane: calibrate::Plane::Stress };
    let phase = |name: &'static str, young_pa: f64, nu: f64, sigma: f64, tau: f64, friction: f64| {
        let used = nu.min(HCP_MAX_POISSON);
        let m = Macro {
            young_pa,
            poisson: used,
            tensile_strength_pa: sigma,
            shear_strength_pa: tau,
            friction,
            radius_m,
            thickness_m,
        };
        calibrate::calibrate(LatticeKind::Hcp, &m, exact).map(|micro| ExactPhase {
            name,
            poisson_asked: nu,
            poisson_used: used,
            clamped: used < nu,
            micro,
        })
    };
    let (agg, mas, int) = (&TABLE2[0], &TABLE2[1], &TABLE2[2]);
    let aggregate =
        phase("aggregate", agg.young_pa, agg.poisson, agg.tensile_strength_pa, agg.shear_strength_pa, agg.friction)?;
    let mastic =
        phase("mastic", mas.young_pa, mas.poisson, mas.tensile_strength_pa, mas.shear_strength_pa, mas.friction)?;
    let (a, m) = (&aggregate.micro, &mastic.micro);
    let (kn, ks) = (combine(rule, a.kn_n_per_m, m.kn_n_per_m), combine(rule, a.ks_n_per_m, m.ks_n_per_m));
    // the interface's strengths: Table 2's σ, τ at the first break of a lattice of its springs,
    // as `calibrate` does for a phase with E and ν (uniaxial tension and pure shear, worst direction)
    let response = |stress: [f64; 3]| {
        calibrate::worst_bond_response(LatticeKind::Hcp, kn, ks, radius_m, thickness_m, stress, None)
    };
    let (fn_per_pa, _, _) = response([1.0, 0.0, 0.0])?;
    let (_, fs_per_pa, _) = response([0.0, 0.0, 1.0])?;
    let shear_n = if fs_per_pa > 0.0 { int.shear_strength_pa * fs_per_pa } else { f64::MAX };
    let micro = calibrate::achieved(
        LatticeKind::Hcp,
        kn,
        ks,
        int.tensile_strength_pa * fn_per_pa,
        shear_n,
        int.friction,
        radius_m,
        thickness_m,
    )?;
    let interface = ExactPhase {
        name: "interface",
        poisson_asked: f64::NAN,
        poisson_used: micro.achieved_poisson,
        clamped: false,
        micro,
    };
    let rubber = phase(
        "rubber",
        rubber.young_pa,
        rubber.poisson,
        rubber.tensile_strength_pa,
        rubber.shear_strength_pa,
        rubber.friction,
    )?;
    Ok([aggregate, mastic, interface, rubber])
}

fn law_of(m: &calibrate::Micro) -> ContactLaw {
    ContactLaw {
        kn_n_per_m: m.kn_n_per_m,
        ks_n_per_m: m.ks_n_per_m,
        friction: m.friction,
        bond: Some(BondStrength { tensile_n: m.tensile_n, shear_n: m.shear_n }),
    }
}

/// [`phase_laws`] with the choice of [`Calibration`] (`Table2` is [`phase_laws`], bit for bit).
pub fn phase_laws_calibrated(
    radius_m: f64,
    thickness_m: f64,
    rule: InterfaceRule,
    rubber: &RubberProps,
    calibration: Calibration,
) -> Result<PhaseLaws> {
    match calibration {
        Calibration::Table2 => phase_laws(radius_m, thickness_m, rule, rubber),
        Calibration::Exact => {
            check_positive("ball_radius_m", radius_m)?;
            check_positive("thickness_m", thickness_m)?;
            let [aggregate, mastic, interface, rubber] =
                exact_phase_micro(radius_m, thickness_m, rule, rubber)?.map(|p| law_of(&p.micro));
            Ok(PhaseLaws {
                rule,
                aggregate,
                mastic,
                interface,
                rubber,
                rubber_mastic: mixed(rule, &rubber, &mastic),
                rubber_aggregate: mixed(rule, &rubber, &aggregate),
            })
        }
    }
}

/// Table 2's `R·t` divided by the paper's thickness: the ball radius its strength rows imply, m.
pub fn table2_ball_radius_m() -> f64 {
    table2_radius_times_thickness_m2().0 / calibrate::PAPER_THICKNESS_M
}

/// The type of an initial ball–ball contact.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, PartialOrd, Ord)]
#[serde(rename_all = "snake_case")]
pub enum ContactType {
    /// Both balls in the same clump.
    AggregateIntra,
    /// Aggregate balls of two different clumps (aggregate law).
    AggregateInter,
    /// Mastic–mastic.
    Mastic,
    /// Aggregate–mastic interface.
    Interface,
    /// Rubber–rubber.
    Rubber,
    /// Rubber–mastic.
    RubberMastic,
    /// Rubber–aggregate.
    RubberAggregate,
}

impl ContactType {
    /// All types in a fixed order.
    pub const ALL: [ContactType; 7] = [
        ContactType::AggregateIntra,
        ContactType::AggregateInter,
        ContactType::Mastic,
        ContactType::Interface,
        ContactType::Rubber,
        ContactType::RubberMastic,
        ContactType::RubberAggregate,
    ];
}

/// Type of the contact between balls `a` and `b` (`None` when one is a void).
pub fn contact_type(pa: Phase, pb: Phase, ca: u32, cb: u32) -> Option<ContactType> {
    use Phase::*;
    Some(match (pa.min(pb), pa.max(pb)) {
        (_, Void) => return None,
        (Aggregate, Aggregate) if ca == cb => ContactType::AggregateIntra,
        (Aggregate, Aggregate) => ContactType::AggregateInter,
        (Aggregate, Mastic) => ContactType::Interface,
        (Aggregate, Rubber) => ContactType::RubberAggregate,
        (Mastic, Mastic) => ContactType::Mastic,
        (Mastic, Rubber) => ContactType::RubberMastic,
        (Rubber, Rubber) => ContactType::Rubber,
        _ => unreachable!("pairs are ordered"),
    })
}

/// Build the [`Model`]: void balls are removed (ids renumbered in order), groups `aggregate`,
/// `mastic`, `rubber`, every lattice contact bonded with its pair's law; no walls (the experiment
/// adds its platens). Returns the model and, for each lattice ball, its model id (`u32::MAX` for
/// voids).
pub fn build_model(lat: &DiscLattice, phase: &[Phase], laws: &PhaseLaws, thickness_m: f64) -> (Model, Vec<u32>) {
    let mut new_id = vec![u32::MAX; phase.len()];
    let mut balls = Balls::default();
    for (b, &p) in phase.iter().enumerate() {
        let g = match p {
            Phase::Aggregate => 0,
            Phase::Mastic => 1,
            Phase::Rubber => 2,
            Phase::Void => continue,
        };
        new_id[b] = balls.x_m.len() as u32;
        balls.x_m.push(lat.x_m[b]);
        balls.y_m.push(lat.y_m[b]);
        balls.radius_m.push(lat.radius_m);
        balls.group.push(g);
    }
    // laws: 0 aggregate, 1 mastic, 2 interface, 3 rubber, 4 rubber–mastic, 5 rubber–aggregate
    let law_list =
        vec![laws.aggregate, laws.mastic, laws.interface, laws.rubber, laws.rubber_mastic, laws.rubber_aggregate];
    let group_laws = vec![0, 2, 5, 2, 1, 4, 5, 4, 3];
    let mut contacts = Vec::new();
    for &(a, b) in &lat.contacts {
        let (ia, ib) = (new_id[a as usize], new_id[b as usize]);
        if ia == u32::MAX || ib == u32::MAX {
            continue;
        }
        let law = group_laws[balls.group[ia as usize] as usize * 3 + balls.group[ib as usize] as usize];
        contacts.push(BallContact { i: ia.min(ib), j: ia.max(ib), law, bonded: law_list[law as usize].bond.is_some() });
    }
    contacts.sort_unstable();
    let model = Model {
        thickness_m,
        balls,
        group_names: vec!["aggregate".into(), "mastic".into(), "rubber".into()],
        laws: law_list,
        group_laws,
        contacts,
        walls: Vec::new(),
        wall_contacts: Vec::new(),
        fixed: Vec::new(),
    };
    (model, new_id)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    #[test]
    fn table2_harmonic_reproduces_the_printed_interface() {
        // Table 2 prints interface kn = 1.41e7, ks = 6.04e6 (3 significant digits → 0.5% tolerance)
        let l =
            phase_laws(table2_ball_radius_m(), 0.063, InterfaceRule::Table2Harmonic, &RubberProps::default()).unwrap();
        assert!((l.interface.kn_n_per_m / 1.41e7 - 1.0).abs() < 5e-3);
        assert!((l.interface.ks_n_per_m / 6.04e6 - 1.0).abs() < 5e-3);
        // the printed strengths come back at Table 2's R·t (0.1%: the table's rounding)
        let b = l.aggregate.bond.unwrap();
        assert!((b.tensile_n / 529.04 - 1.0).abs() < 1e-3 && (b.shear_n / 458.16 - 1.0).abs() < 1e-3);
        let s = phase_laws(table2_ball_radius_m(), 0.063, InterfaceRule::Eq22Series, &RubberProps::default()).unwrap();
        assert!((s.interface.kn_n_per_m / l.interface.kn_n_per_m - 0.5).abs() < 1e-12);
    }

    #[test]
    fn exact_calibration_meets_table2_macro_properties() {
        let (r, t) = (table2_ball_radius_m(), 0.063);
        let rule = InterfaceRule::Table2Harmonic;
        let rubber = RubberProps::default();
        // Table2 is phase_laws, bit for bit
        assert_eq!(phase_laws_calibrated(r, t, rule, &rubber, Calibration::Table2).unwrap(), {
            phase_laws(r, t, rule, &rubber).unwrap()
        });
        let l = phase_laws_calibrated(r, t, rule, &rubber, Calibration::Exact).unwrap();
        // the lattice's Young's modulus and Poisson's ratio from the springs (closed forms of
        // spec/equations.md §1, written out here): E = 2√3·kn(kn + ks)/(t(3kn + ks))
        let young = |c: &ContactLaw| {
            2.0 * 3f64.sqrt() * c.kn_n_per_m * (c.kn_n_per_m + c.ks_n_per_m) / (t * (3.0 * c.kn_n_per_m + c.ks_n_per_m))
        };
        let nu = |c: &ContactLaw| (c.kn_n_per_m - c.ks_n_per_m) / (3.0 * c.kn_n_per_m + c.ks_n_per_m);
        // 1e-12: a few roundings of the closed forms
        assert!((young(&l.aggregate) / 20e9 - 1.0).abs() < 1e-12 && (nu(&l.aggregate) - 0.2).abs() < 1e-12);
        // the mastic's ν = 0.5 is clamped to 1/3, which is ks = 0
        assert!((young(&l.mastic) / 300e6 - 1.0).abs() < 1e-12 && l.mastic.ks_n_per_m == 0.0);
        // interface springs: harmonic mean of the two (ks: of 3.03e8 and 0, so 0)
        let a = &l.aggregate;
        let m = &l.mastic;
        let kn = 2.0 * a.kn_n_per_m * m.kn_n_per_m / (a.kn_n_per_m + m.kn_n_per_m);
        assert!((l.interface.kn_n_per_m / kn - 1.0).abs() < 1e-12 && l.interface.ks_n_per_m == 0.0);
        // ks = 0: uniaxial tension along the rows breaks the 0° bonds first, at 2/3 of Eq. (21)
        // (FBUN), σ* = T_f/(√3·R·t), so T_f = √3·σ·R·t; no bond carries shear (S_f unbounded).
        // 1e-9: the 0.25° direction scan contains φ = 0 exactly; roundings only.
        for (law, sigma) in [(&l.mastic, 7.04e6), (&l.interface, 6.33e6)] {
            let b = law.bond.unwrap();
            assert!((b.tensile_n / (3f64.sqrt() * sigma * r * t) - 1.0).abs() < 1e-9, "{b:?}");
            assert_eq!(b.shear_n, f64::MAX);
        }
        // rubber and mastic both have ks = 0 (ν clamped): their pair's ks is 0, not 0/0
        for law in [l.aggregate, l.mastic, l.interface, l.rubber, l.rubber_mastic, l.rubber_aggregate] {
            assert!(law.kn_n_per_m > 0.0 && law.ks_n_per_m.is_finite() && law.ks_n_per_m >= 0.0, "{law:?}");
        }
        assert_eq!(l.rubber_mastic.ks_n_per_m, 0.0);
        let phases = exact_phase_micro(r, t, rule, &rubber).unwrap();
        let clamped: Vec<bool> = phases.iter().map(|p| p.clamped).collect();
        assert_eq!(clamped, [false, true, false, true]);
        // the aggregate's first break in its worst direction of uniaxial tension is its σ
        assert!((phases[0].micro.achieved_tensile_strength_pa / 15.27e6 - 1.0).abs() < 1e-9);
        assert_eq!(law_of(&phases[0].micro), l.aggregate);
    }

    #[test]
    fn phases_are_drawn_from_the_mastic_in_the_asked_numbers() {
        let groups: Vec<u32> = (0..1000).map(|b| if b % 3 == 0 { 7 } else { MASTIC }).collect();
        let mut rng = Pcg64::seed_from_u64(1);
        let p = assign_phases(&groups, 50, 40, &mut rng).unwrap();
        assert_eq!(p.iter().filter(|&&x| x == Phase::Rubber).count(), 50);
        assert_eq!(p.iter().filter(|&&x| x == Phase::Void).count(), 40);
        for (b, &x) in p.iter().enumerate() {
            assert_eq!(x == Phase::Aggregate, b % 3 == 0);
        }
        let e = assign_phases(&groups, 600, 100, &mut rng).unwrap_err();
        assert!(e.to_string().contains("rubber_pct") && e.to_string().contains("air_voids_pct"));
    }
}
