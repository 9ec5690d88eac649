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

fn mixed(rule: InterfaceRule, a: &ContactLaw, b: &ContactLaw) -> ContactLaw {
    let bond = match (a.bond, b.bond) {
        (Some(x), Some(y)) => {
            Some(BondStrength { tensile_n: x.tensile_n.min(y.tensile_n), shear_n: x.shear_n.min(y.shear_n) })
        }
        _ => None,
    };
    ContactLaw {
        kn_n_per_m: rule.combine(a.kn_n_per_m, b.kn_n_per_m),
        ks_n_per_m: rule.combine(a.ks_n_per_m, b.ks_n_per_m),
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
    let rubber_law = ContactLaw {
        kn_n_per_m: m.kn_n_per_m,
        ks_n_per_m: m.ks_n_per_m,
        friction: m.friction,
        bond: Some(BondStrength { tensile_n: m.tensile_n, shear_n: m.shear_n }),
    };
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
