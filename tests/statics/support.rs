//! Shared builders for the statics tests.

use hcpdem::contact::{BondStrength, ContactLaw};
use hcpdem::lattice::{BoxLattice, LatticeKind};
use hcpdem::model::Model;
use hcpdem::scene::{BondsSpec, ContactsSpec, LatticeSpec, LoadKind, LoadSpec, Scene, StaticSpec, WallsSpec};

/// A confined box scene with explicit wall stiffness and optional bonds.
#[allow(clippy::too_many_arguments)]
pub fn scene(
    kind: LatticeKind,
    columns: u32,
    rows: u32,
    radius_m: f64,
    thickness_m: f64,
    kn: f64,
    ks: f64,
    wall_kn: f64,
    load: LoadKind,
    strain: f64,
    bonds: Option<(f64, f64)>,
) -> Scene {
    Scene {
        name: None,
        lattice: LatticeSpec { kind, columns, rows, radius_m, thickness_m },
        contacts: ContactsSpec { kn_n_per_m: kn, ks_n_per_m: ks, friction: 0.5 },
        walls: WallsSpec { kn_n_per_m: Some(wall_kn) },
        load: LoadSpec { kind: load, strain },
        bonds: bonds.map(|(t, s)| BondsSpec { tensile_strength_n: t, shear_strength_n: s }),
        statics: StaticSpec::default(),
        dem: Default::default(),
    }
}

/// A law without bond.
pub fn law(kn: f64, ks: f64) -> ContactLaw {
    ContactLaw { kn_n_per_m: kn, ks_n_per_m: ks, friction: 0.5, bond: None }
}

/// A law with a bond.
pub fn bonded_law(kn: f64, ks: f64, tensile_n: f64, shear_n: f64) -> ContactLaw {
    ContactLaw { kn_n_per_m: kn, ks_n_per_m: ks, friction: 0.5, bond: Some(BondStrength { tensile_n, shear_n }) }
}

/// Wall displacements of a confined test (bottom, top, left, right): top moved by `dy_m`.
pub fn top_moved(dy_m: f64) -> Vec<[f64; 2]> {
    vec![[0.0, 0.0], [0.0, dy_m], [0.0, 0.0], [0.0, 0.0]]
}

/// A box model whose balls with centre `y < split_y` use law 0 (`lower`) and the others law 1
/// (`upper`); a contact across the split uses `across`.
pub fn two_region_model(
    lattice: &BoxLattice,
    lower: ContactLaw,
    upper: ContactLaw,
    across: ContactLaw,
    wall_kn: f64,
    split_y_m: f64,
) -> Model {
    let mut model = Model::from_box_lattice(lattice, lower, wall_kn, 1.0).expect("valid model");
    model.group_names = vec!["lower".into(), "upper".into()];
    model.laws = vec![lower, upper, across];
    model.group_laws = vec![0, 2, 2, 1];
    for b in 0..model.balls.len() {
        model.balls.group[b] = u32::from(model.balls.y_m[b] >= split_y_m);
    }
    for c in model.contacts.iter_mut() {
        let (gi, gj) = (model.balls.group[c.i as usize], model.balls.group[c.j as usize]);
        c.law = model.group_laws[(gi * 2 + gj) as usize];
    }
    model
}

/// Pinned rotations the static solve needs for `kind` (the SCC gear mode).
pub fn pins(kind: LatticeKind) -> &'static [u32] {
    if kind == LatticeKind::Scc { &[0] } else { &[] }
}
