//! The generated static cases of the suite (`static.*`): models built to catch the mistakes the
//! spec scenes cannot (all of thickness 1 m, one radius, strain 1e-4, bonded contacts and
//! axis-aligned walls), each with its expected values from a closed form where one exists and
//! from the static oracle otherwise. Which mistake each catches: `spec/cases-export.md`,
//! "The cases".

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use crate::contact::ContactLaw;
use crate::dynamics::DemParams;
use crate::error::{Error, Result};
use crate::lab::{BoxTest, Drive, Protocol};
use crate::lattice::LatticeKind;
use crate::model::{BallContact, Balls, Model, Wall, WallContact};
use crate::scene::{BondsSpec, ContactsSpec, DemTable, LatticeSpec, LoadKind, LoadSpec, Scene, StaticSpec, WallsSpec};
use crate::statics::RotationDofs;

use super::suite::{Origin, SuiteCase};

/// How a generated case's model differs from the box its scene describes.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Generated {
    /// The scene's box, balls, walls, wall normals and wall motions rotated by `angle_deg`
    /// anticlockwise about the origin: nothing is axis-aligned, every answer is the unrotated box's.
    Rotated {
        /// Rotation, degrees.
        angle_deg: f64,
    },
    /// An HCP parallelogram: each row shifted by `R` against the one below, so the left and right
    /// walls lie along the lattice's 60° lines (inward normals `(±√3/2, ∓1/2)`).
    Parallelogram,
    /// Three radii: the scene's HCP box (radius `R`) with small balls in a fixed irregular pattern
    /// of its triangular holes — of radius `(2/√3 − 1)·R` touching the hole's three balls, or
    /// `0.1·R` touching two of them — three groups with a law per pair (see `three_radii`). A
    /// big ball's neighbours have different radii, so the swap `R_i ↔ R_j` in the rotation term
    /// changes the answer.
    ThreeRadii,
    /// The scene's box with some contacts unbonded (compression-only, frictionless) and the side
    /// walls moved by `side_strain·W/2` each (positive: outward).
    Unilateral {
        /// Which contacts are unbonded.
        pattern: UnbondedPattern,
        /// Lateral nominal strain of the side walls' motion (positive: they move apart).
        side_strain: f64,
    },
}

/// Which contacts of a box lattice a [`Generated::Unilateral`] case leaves unbonded.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum UnbondedPattern {
    /// SCC: the vertical contact between rows 4 and 5 of columns 2, 5 and 7, and the horizontal
    /// contact between columns 4 and 5 of rows 1 and 6.
    SccColumnsAndRows,
    /// HCP: every horizontal contact of rows 3 and 4, and every contact between rows 6 and 7.
    HcpBands,
}

/// Everything a solver needs for a box case, from a scene or a generator.
#[derive(Debug, Clone, PartialEq)]
pub struct BoxSetup {
    /// The model.
    pub model: Model,
    /// The static oracle's protocol (prescribed final wall displacements).
    pub static_protocol: Protocol,
    /// An explicit code's protocol (ramps over several wave transits, then equilibrium).
    pub dynamic_protocol: Protocol,
    /// The settings hcpdem's DEM runs it with.
    pub dem: DemParams,
    /// Box width `W` (stress = force/(W·t)), m.
    pub width_m: f64,
    /// Box height `H` (the top wall moves by `strain·H`), m.
    pub height_m: f64,
    /// Nominal strain.
    pub strain: f64,
    /// Compression or tension.
    pub load: LoadKind,
    /// Rotations in the static solve.
    pub rotation: RotationDofs,
}

/// The box of `scene` as a [`BoxSetup`].
pub fn scene_setup(scene: &Scene) -> Result<BoxSetup> {
    let test = BoxTest::from_scene(scene);
    let (lattice, model) = test.build()?;
    Ok(BoxSetup {
        static_protocol: test.static_protocol(&lattice, &model),
        dynamic_protocol: test.dem_protocol(&lattice, &model)?,
        dem: test.dem.solver(),
        width_m: lattice.width_m,
        height_m: lattice.height_m,
        strain: test.strain,
        load: test.load,
        rotation: if test.always_rotate { RotationDofs::Always } else { RotationDofs::Auto },
        model,
    })
}

fn rotate(v: [f64; 2], (c, s): (f64, f64)) -> [f64; 2] {
    [c * v[0] - s * v[1], s * v[0] + c * v[1]]
}

fn rotate_protocol(p: &mut Protocol, cs: (f64, f64)) {
    for d in &mut p.drives {
        match d {
            Drive::Ramp { displacement_m, .. } => *displacement_m = rotate(*displacement_m, cs),
            Drive::Velocity { velocity_m_per_s } => *velocity_m_per_s = rotate(*velocity_m_per_s, cs),
            Drive::Fixed | Drive::Servo(_) => {}
        }
    }
    p.gauge.direction = rotate(p.gauge.direction, cs);
}

/// The top wall's displacement in both protocols set to `±strain·height_m` (the generated models'
/// heights differ from the scene's lattice), and the side walls (`left`, `right`) moved apart by
/// `side_strain·width_m/2` each with the top wall's ramp.
fn set_motion(setup: &mut BoxSetup, side_strain: f64) -> Result<()> {
    let m = &setup.model;
    let wall = |name: &str| m.wall_index(name).ok_or_else(|| Error::Invalid(format!("generated case: no {name} wall")));
    let (top, left, right) = (wall("top")?, wall("left")?, wall("right")?);
    let dy = setup.load.sign() * setup.strain * setup.height_m;
    let dx = 0.5 * side_strain * setup.width_m;
    for p in [&mut setup.static_protocol, &mut setup.dynamic_protocol] {
        let Drive::Ramp { duration, .. } = p.drives[top] else {
            return Err(Error::Invalid("generated case: the top wall is not ramped".into()));
        };
        p.drives[top] = Drive::Ramp { displacement_m: [0.0, dy], duration };
        if dx != 0.0 {
            p.drives[left] = Drive::Ramp { displacement_m: [-dx, 0.0], duration };
            p.drives[right] = Drive::Ramp { displacement_m: [dx, 0.0], duration };
        }
    }
    Ok(())
}

fn named_walls(bottom: f64, top: f64, left: ([f64; 2], [f64; 2]), right: ([f64; 2], [f64; 2]), kw: f64) -> Vec<Wall> {
    let wall = |name: &str, point_m: [f64; 2], normal: [f64; 2]| Wall {
        name: name.into(),
        point_m,
        normal,
        kn_n_per_m: kw,
        segment_m: None,
        ks_n_per_m: 0.0,
        friction: 0.0,
    };
    vec![
        wall("bottom", [0.0, bottom], [0.0, 1.0]),
        wall("top", [0.0, top], [0.0, -1.0]),
        wall("left", left.0, left.1),
        wall("right", right.0, right.1),
    ]
}

/// Every `(i, j)`, `i < j`, of balls that touch (`|x_j − x_i| = R_i + R_j` to 1e-9 relative),
/// sorted; and every `(wall, ball)` touching a wall line.
fn touching(balls: &Balls, walls: &[Wall]) -> (Vec<(u32, u32)>, Vec<WallContact>) {
    let n = balls.len();
    let mut pairs = Vec::new();
    for i in 0..n {
        for j in i + 1..n {
            let d = (balls.x_m[j] - balls.x_m[i]).hypot(balls.y_m[j] - balls.y_m[i]);
            let r = balls.radius_m[i] + balls.radius_m[j];
            if (d - r).abs() <= 1e-9 * r {
                pairs.push((i as u32, j as u32));
            }
        }
    }
    let mut wall_contacts = Vec::new();
    for (w, wall) in walls.iter().enumerate() {
        for k in 0..n {
            let g = (balls.x_m[k] - wall.point_m[0]) * wall.normal[0]
                + (balls.y_m[k] - wall.point_m[1]) * wall.normal[1]
                - balls.radius_m[k];
            if g.abs() <= 1e-9 * balls.radius_m[k] {
                wall_contacts.push(WallContact { wall: w as u32, ball: k as u32, bilateral: true });
            }
        }
    }
    (pairs, wall_contacts)
}

impl Generated {
    /// The case's [`BoxSetup`], from its base `scene`.
    pub fn setup(&self, scene: &Scene) -> Result<BoxSetup> {
        let mut setup = scene_setup(scene)?;
        match *self {
            Generated::Rotated { angle_deg } => {
                let a = angle_deg.to_radians();
                let cs = (a.cos(), a.sin());
                let m = &mut setup.model;
                for k in 0..m.balls.len() {
                    [m.balls.x_m[k], m.balls.y_m[k]] = rotate([m.balls.x_m[k], m.balls.y_m[k]], cs);
                }
                for w in &mut m.walls {
                    w.point_m = rotate(w.point_m, cs);
                    w.normal = rotate(w.normal, cs);
                }
                rotate_protocol(&mut setup.static_protocol, cs);
                rotate_protocol(&mut setup.dynamic_protocol, cs);
            }
            Generated::Parallelogram => {
                let l = &scene.lattice;
                let (r, cols, rows) = (l.radius_m, l.columns as usize, l.rows as usize);
                let dy = 3f64.sqrt() * r;
                let mut balls = Balls::default();
                for row in 0..rows {
                    for c in 0..cols {
                        balls.x_m.push(r + row as f64 * r + 2.0 * r * c as f64);
                        balls.y_m.push(r + row as f64 * dy);
                        balls.radius_m.push(r);
                        balls.group.push(0);
                    }
                }
                let height = 2.0 * r + (rows - 1) as f64 * dy;
                let (s3, half) = (3f64.sqrt() / 2.0, 0.5);
                // the left wall is tangent to the first ball of every row: through (0, 0) + offset
                let left = ([r - r * s3, r + r * half], [s3, -half]);
                let x_right = r + 2.0 * r * (cols - 1) as f64;
                let right = ([x_right + r * s3, r - r * half], [-s3, half]);
                let walls = named_walls(0.0, height, left, right, setup.model.walls[0].kn_n_per_m);
                let (pairs, wall_contacts) = touching(&balls, &walls);
                let m = &mut setup.model;
                m.contacts = pairs.iter().map(|&(i, j)| BallContact { i, j, law: 0, bonded: true }).collect();
                (m.balls, m.walls, m.wall_contacts) = (balls, walls, wall_contacts);
                (setup.width_m, setup.height_m) = (2.0 * r * cols as f64, height);
                set_motion(&mut setup, 0.0)?;
            }
            Generated::ThreeRadii => three_radii(&mut setup, scene)?,
            Generated::Unilateral { pattern, side_strain } => {
                let m = &mut setup.model;
                let cols = scene.lattice.columns;
                let at = |k: u32| (k / cols, k % cols);
                let mut free = m.laws[0];
                (free.friction, free.bond) = (0.0, None);
                m.laws.push(free);
                for c in &mut m.contacts {
                    let ((ri, ci), (rj, cj)) = (at(c.i), at(c.j));
                    let unbonded = match pattern {
                        UnbondedPattern::SccColumnsAndRows => {
                            (ci == cj && ri == 4 && rj == 5 && [2, 5, 7].contains(&ci))
                                || (ri == rj && ci == 4 && cj == 5 && [1, 6].contains(&ri))
                        }
                        UnbondedPattern::HcpBands => (ri == rj && (ri == 3 || ri == 4)) || (ri == 6 && rj == 7),
                    };
                    if unbonded {
                        (c.bonded, c.law) = (false, 1);
                    }
                }
                set_motion(&mut setup, side_strain)?;
            }
        }
        Ok(setup)
    }
}

/// Whether triangle `k` (in the order of [`triangles`]) of the three-radii box holds a small ball,
/// and which: a fixed irregular pattern, so that no mirror symmetry makes the rotations vanish.
fn hole_kind(k: usize) -> Option<u32> {
    match (k * 7 + (k / 5) * 3) % 5 {
        0 | 3 => Some(1),
        1 => Some(2),
        _ => None,
    }
}

/// Every triangle `(i, j, k)`, `i < j < k`, of mutually touching balls, sorted.
fn triangles(contacts: &[BallContact]) -> Vec<[u32; 3]> {
    let touch = |a: u32, b: u32| contacts.binary_search_by(|c| (c.i, c.j).cmp(&(a.min(b), a.max(b)))).is_ok();
    let mut out = Vec::new();
    for (x, c) in contacts.iter().enumerate() {
        for d in &contacts[x + 1..] {
            if d.i != c.i || d.j <= c.j {
                continue;
            }
            if touch(c.j, d.j) {
                out.push([c.i, c.j, d.j]);
            }
        }
    }
    out.sort_unstable();
    out
}

/// The HCP box of the scene (radius `R`) with small balls in some of its triangular holes: of
/// radius `(2/√3 − 1)·R` at the centroid (touching the three balls), or of radius `0.1·R`
/// touching the triangle's first two balls (on the third's side). Laws per pair of groups:
/// big–big the scene's, big–three-contact hole `2·k_n`, `0.5·k_s`, big–two-contact hole
/// `0.5·k_n`, `2·k_s`.
fn three_radii(setup: &mut BoxSetup, scene: &Scene) -> Result<()> {
    let r = scene.lattice.radius_m;
    let (r1, r2) = ((2.0 / 3f64.sqrt() - 1.0) * r, 0.1 * r);
    let m = &mut setup.model;
    let big = m.balls.len();
    for (k, [i, j, l]) in triangles(&m.contacts).into_iter().enumerate() {
        let p = |b: u32| [m.balls.x_m[b as usize], m.balls.y_m[b as usize]];
        let (pi, pj, pl) = (p(i), p(j), p(l));
        let (centre, radius, group) = match hole_kind(k) {
            None => continue,
            Some(1) => ([(pi[0] + pj[0] + pl[0]) / 3.0, (pi[1] + pj[1] + pl[1]) / 3.0], r1, 1),
            Some(_) => {
                let mid = [0.5 * (pi[0] + pj[0]), 0.5 * (pi[1] + pj[1])];
                let to = [pl[0] - mid[0], pl[1] - mid[1]];
                let len = to[0].hypot(to[1]);
                let h = ((r + r2) * (r + r2) - r * r).sqrt();
                ([mid[0] + h * to[0] / len, mid[1] + h * to[1] / len], r2, 2)
            }
        };
        m.balls.x_m.push(centre[0]);
        m.balls.y_m.push(centre[1]);
        m.balls.radius_m.push(radius);
        m.balls.group.push(group);
    }
    let (pairs, _) = touching(&m.balls, &m.walls);
    let base = m.laws[0];
    let hole3 = ContactLaw { kn_n_per_m: 2.0 * base.kn_n_per_m, ks_n_per_m: 0.5 * base.ks_n_per_m, ..base };
    let hole2 = ContactLaw { kn_n_per_m: 0.5 * base.kn_n_per_m, ks_n_per_m: 2.0 * base.ks_n_per_m, ..base };
    m.laws = vec![base, hole3, hole2];
    m.group_names = vec!["big".into(), "hole3".into(), "hole2".into()];
    // small balls never touch each other at the start; a contact that forms later takes the
    // big–big law
    m.group_laws = vec![0, 1, 2, 1, 0, 0, 2, 0, 0];
    let group = |b: u32| m.balls.group[b as usize];
    m.contacts = pairs.iter().map(|&(i, j)| BallContact { i, j, law: group(i).max(group(j)), bonded: true }).collect();
    debug_assert!(m.balls.len() > big);
    Ok(())
}

/// A base scene for a generated case.
#[allow(clippy::too_many_arguments)] // one scene, written out
fn scene(
    name: &str,
    kind: LatticeKind,
    (columns, rows): (u32, u32),
    thickness_m: f64,
    (kn_n_per_m, ks_n_per_m): (f64, f64),
    load: LoadKind,
    strain: f64,
    strength_n: Option<f64>,
) -> Scene {
    Scene {
        name: Some(name.into()),
        lattice: LatticeSpec { kind, columns, rows, radius_m: 0.01, thickness_m },
        contacts: ContactsSpec { kn_n_per_m, ks_n_per_m, friction: 0.5 },
        walls: WallsSpec { kn_n_per_m: Some(kn_n_per_m) },
        load: LoadSpec { kind: load, strain },
        bonds: strength_n.map(|s| BondsSpec { tensile_strength_n: s, shear_strength_n: s }),
        statics: StaticSpec::default(),
        dem: DemTable::default(),
    }
}

/// Closed forms of an SCC box with `k_s = 0`: each of the `C` columns is a chain of `R − 1` ball
/// springs and two wall springs in series, so `F = C·ε·H/((R − 1)/k_n + 2/k_w)`, the modulus
/// `F/(W·t·ε)`, and every vertical contact carries `F/C` (the first break, at `T`, is at the stress
/// `T·C/(W·t) = T/(2R·t)`).
struct SccColumns {
    force_n: f64,
    modulus_pa: f64,
    first_break_pa: Option<f64>,
}

fn scc_columns(s: &Scene, columns_carrying: u32) -> SccColumns {
    let l = &s.lattice;
    let (kn, kw) = (s.contacts.kn_n_per_m, s.wall_kn_n_per_m());
    let (w, h) = (2.0 * l.radius_m * l.columns as f64, 2.0 * l.radius_m * l.rows as f64);
    let column_force_n = s.load.strain * h / ((l.rows - 1) as f64 / kn + 2.0 / kw);
    let force_n = columns_carrying as f64 * column_force_n;
    SccColumns {
        force_n,
        modulus_pa: force_n / (w * l.thickness_m * s.load.strain),
        first_break_pa: s.bonds.as_ref().map(|b| b.tensile_strength_n / (2.0 * l.radius_m * l.thickness_m)),
    }
}

fn generated(id: &str, title: &str, base: Scene, how: Option<Generated>, what: &str) -> SuiteCase {
    SuiteCase {
        id: id.into(),
        title: title.into(),
        origin: Origin::Generated { what: what.into() },
        scene: base,
        stated: BTreeMap::new(),
        stated_source: BTreeMap::new(),
        generated: how,
    }
}

fn state(case: &mut SuiteCase, values: &[(&str, f64)], source: &str) {
    for &(name, v) in values {
        case.stated.insert(name.into(), v);
        case.stated_source.insert(name.into(), source.into());
    }
}

const SCC_CLOSED: &str = "closed form computed independently of hcpdem: with ks = 0 the columns of a square \
    lattice are independent chains of (rows − 1) ball springs and two wall springs in series, \
    F = C·ε·H/((rows − 1)/kn + 2/kw), modulus F/(W·t·ε), first break T/(2R·t)";

/// The generated cases, in suite order.
pub fn generated_cases() -> Result<Vec<SuiteCase>> {
    use LatticeKind::{Hcp, Scc};
    use LoadKind::{ConfinedCompression as Compression, ConfinedTension as Tension};
    let mut out = Vec::new();
    // thickness ≠ 1: a code that ignores t is off by the factor 1/t in every stress
    let s =
        scene("SCC 10 × 20, t = 0.063 m, bonded, tension", Scc, (10, 20), 0.063, (1e5, 0.0), Tension, 1e-4, Some(1.0));
    let closed = scc_columns(&s, 10);
    let mut c = generated(
        "static.scc_ks0_10x20_thickness_0.063_tension",
        "SCC 10 × 20, ks = 0, thickness 0.063 m (the paper's), bonded, confined tension",
        s,
        None,
        "thickness 0.063 m instead of 1 m",
    );
    let fb = closed.first_break_pa.unwrap_or(f64::NAN);
    let values = [
        ("apparent_modulus_pa", closed.modulus_pa),
        ("top_wall_force_n", closed.force_n),
        ("first_break_stress_pa", fb),
    ];
    state(&mut c, &values, SCC_CLOSED);
    out.push(c);
    // strains far from 1e-4: a static solve is linear (the modulus does not change), an explicit
    // code's tolerance grows with the strain
    for (strain, load, strength, tag) in
        [(1e-6, Compression, None, "1e-6_compression"), (1e-2, Tension, Some(40.0), "1e-2_tension")]
    {
        let load_name = if load == Tension { "confined tension" } else { "confined compression" };
        let title = format!("SCC 10 × 20, ks = 0, strain {strain:e}, {load_name}");
        let s = scene(&title, Scc, (10, 20), 1.0, (1e5, 0.0), load, strain, strength);
        let closed = scc_columns(&s, 10);
        let mut c = generated(&format!("static.scc_ks0_10x20_strain_{tag}"), &title, s, None, "strain far from 1e-4");
        let mut values = vec![("apparent_modulus_pa", closed.modulus_pa), ("top_wall_force_n", closed.force_n)];
        if let Some(fb) = closed.first_break_pa {
            values.push(("first_break_stress_pa", fb));
        }
        state(&mut c, &values, SCC_CLOSED);
        out.push(c);
    }
    // walls that are not axis-aligned
    let s = scene("HCP 5 × 10 rotated", Hcp, (5, 10), 1.0, (1e5, 1e5), Tension, 1e-4, Some(0.5));
    out.push(generated(
        "static.hcp_ks_eq_kn_5x10_rotated_27deg_tension",
        "HCP 5 × 10, ks = kn, bonded, box and walls rotated by 27°, confined tension",
        s,
        Some(Generated::Rotated { angle_deg: 27.0 }),
        "every wall normal and motion rotated by 27°",
    ));
    let s = scene("HCP parallelogram 6 × 8", Hcp, (6, 8), 1.0, (1e5, 1e5), Compression, 1e-4, None);
    out.push(generated(
        "static.hcp_ks_eq_kn_parallelogram_6x8",
        "HCP parallelogram 6 × 8, ks = kn, side walls along the 60° lattice lines, confined compression",
        s,
        Some(Generated::Parallelogram),
        "inclined side walls (inward normals (±√3/2, ∓1/2))",
    ));
    // three radii, per-pair laws, rotations that the swap R_i ↔ R_j changes
    let s = scene("three radii, HCP 6 × 8 with holes", Hcp, (6, 8), 1.0, (1e5, 1e5), Compression, 1e-4, None);
    out.push(generated(
        "static.three_radii_hcp_6x8_per_pair_laws",
        "three radii (R, 0.1547·R and 0.1·R in the triangular holes of an HCP 6 × 8 box), three groups, a law \
         per pair, confined compression",
        s,
        Some(Generated::ThreeRadii),
        "balls of three radii with per-pair laws",
    ));
    // unbonded contacts: compression-only
    let side = -1e-4;
    let s = scene("SCC 10 × 10 unilateral", Scc, (10, 10), 1.0, (1e5, 0.0), Tension, 1e-4, None);
    let closed = scc_columns(&s, 7);
    let mut c = generated(
        "static.unilateral_scc_ks0_10x10_tension",
        "SCC 10 × 10, ks = 0, 3 columns and 2 rows with an unbonded contact, top pulled up, sides pushed in",
        s,
        Some(Generated::Unilateral { pattern: UnbondedPattern::SccColumnsAndRows, side_strain: side }),
        "unbonded contacts: 3 open in tension, 2 closed in compression",
    );
    let source = "closed form computed independently of hcpdem: with ks = 0 the columns of a square lattice are \
        independent chains; the 3 columns with an unbonded contact open and carry nothing, the other 7 carry \
        ε·H/((rows − 1)/kn + 2/kw) each";
    state(&mut c, &[("apparent_modulus_pa", closed.modulus_pa), ("top_wall_force_n", closed.force_n)], source);
    out.push(c);
    let s = scene("HCP 8 × 8 unilateral", Hcp, (8, 8), 1.0, (1e5, 1e5), Compression, 1e-4, None);
    out.push(generated(
        "static.unilateral_hcp_ks_eq_kn_8x8_compression",
        "HCP 8 × 8, ks = kn, unbonded bands (horizontal contacts of rows 3–4, all of rows 6–7), top pushed \
         down, sides pulled apart by 3e-4",
        s,
        Some(Generated::Unilateral { pattern: UnbondedPattern::HcpBands, side_strain: 3e-4 }),
        "unbonded contacts that open (rows 3–4) and stay closed (rows 6–7)",
    ));
    Ok(out)
}
