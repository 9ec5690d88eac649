//! The IDT test as a LAMMPS deck ([`idt_run`], then [`super::deck`]): the specimen's balls and
//! bonds as the specimen export writes them, each loading strip's segment walls as moving
//! `fix wall/gran/region` walls, and the strip load and bond count written every sample.
//! Mapping and differences: the module docs of [`super`] (section "IDT test").

use std::fmt::Write as _;

use serde::Serialize;

use super::{BondStyle, BondType, Equilibrium, LammpsRun, resolve_style, w};
use crate::error::{Error, Result};
use crate::lab::{Drive, IdtSetup};
use crate::model::Model;

/// One loading strip: its segment walls, contact law and motion.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StripExport {
    /// `top_strip` or `bottom_strip` (LAMMPS ids are `<name>_<k>`).
    pub name: String,
    /// The model's walls of this strip, in order.
    pub walls: Vec<u32>,
    /// End points of each segment at the start (seated), m.
    pub segments_m: Vec<[[f64; 2]; 2]>,
    /// Inward normal of each segment (towards the specimen).
    pub normals: Vec<[f64; 2]>,
    /// Strip–ball normal stiffness, N/m (LAMMPS `hooke k_n`).
    pub kn_n_per_m: f64,
    /// Strip–ball shear stiffness, N/m (used only with `friction > 0`).
    pub ks_n_per_m: f64,
    /// Coulomb friction of the strip contacts.
    pub friction: f64,
    /// Constant velocity of the strip, m/s (zero: fixed).
    pub velocity_m_per_s: [f64; 2],
    /// Direction the strip's load is read along (the gauge direction of the top strip, the
    /// opposite for the bottom strip): load `= Σ F_ball·d`, positive in compression.
    pub load_direction: [f64; 2],
}

/// The IDT protocol as LAMMPS runs it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct IdtLoad {
    /// `[top, bottom]`.
    pub strips: Vec<StripExport>,
    /// Density of each LAMMPS atom type (group `g` is type `g + 1`), kg/m³.
    pub density_by_type_kg_per_m3: Vec<f64>,
    /// Steps between two curve samples (hcpdem's sampling of the test).
    pub sample_every: u64,
    /// Steps between two checks of the stop rule (a whole number of samples).
    pub check_every: u64,
    /// Stop when the top strip has moved this far, m.
    pub displacement_limit_m: f64,
    /// Post-peak stop: once a bond has broken and the load is below this fraction of the peak
    /// seen at the checks.
    pub post_peak_fraction: f64,
    /// Thickness of the block region that stands for a segment wall, m (behind its face).
    pub plate_thickness_m: f64,
    /// Specimen diameter, m (for `S_t = 2P/(πDt)`).
    pub diameter_m: f64,
}

/// Samples between two checks of the stop rule in LAMMPS (hcpdem checks every step; LAMMPS
/// checks between `run` chunks, so it runs up to this many samples past hcpdem's stop).
pub const IDT_CHECK_SAMPLES: u64 = 20;

/// The LAMMPS run of a set-up IDT test: its model (with the seated strips), the strips' drives,
/// hcpdem's time step, densities, local damping, sampling and stop rule. `bonds_break = false`
/// writes `break no` (linear bonds: the elastic mapping alone). Refused: a strip wall that is not
/// a finite segment, a drive other than fixed or constant velocity, a bottom strip that moves,
/// initial wall contacts (an IDT has none), a protocol without a displacement limit.
pub fn idt_run(setup: &IdtSetup, case_id: &str, title: &str, bonds_break: bool) -> Result<(Model, LammpsRun)> {
    let model = &setup.model;
    let p = &setup.protocol;
    p.check(model)?;
    if !model.wall_contacts.is_empty() {
        return Err(Error::Invalid(format!(
            "export-lammps --idt: the model has {} initial wall contacts; an IDT's strips have none (they are found \
             as the strips move)",
            model.wall_contacts.len()
        )));
    }
    let strip_walls: Vec<u32> = setup.top_walls.iter().chain(&setup.bottom_walls).copied().collect();
    if let Some(w) = (0..model.walls.len() as u32).find(|w| !strip_walls.contains(w)) {
        return Err(Error::Invalid(format!(
            "export-lammps --idt: walls[{w}] ({}) is not a loading strip's; only the two strips are exported",
            model.walls[w as usize].name
        )));
    }
    let gauge = p.gauge.direction;
    let strip = |name: &str, walls: &[u32], load_direction: [f64; 2]| -> Result<StripExport> {
        let first = walls
            .first()
            .map(|&w| &model.walls[w as usize])
            .ok_or_else(|| Error::Invalid(format!("export-lammps --idt: the {name} has no walls")))?;
        let mut velocity = None;
        let (mut segments, mut normals) = (Vec::new(), Vec::new());
        for &wi in walls {
            let wall = &model.walls[wi as usize];
            let seg = wall.segment_m.ok_or_else(|| {
                Error::Invalid(format!(
                    "export-lammps --idt: walls[{wi}] ({}) is an infinite line; a strip is made of finite segments",
                    wall.name
                ))
            })?;
            if (wall.kn_n_per_m, wall.ks_n_per_m, wall.friction) != (first.kn_n_per_m, first.ks_n_per_m, first.friction)
            {
                return Err(Error::Invalid(format!(
                    "export-lammps --idt: walls[{wi}] ({}) has another contact law than {}; a strip has one law",
                    wall.name, first.name
                )));
            }
            let v = match p.drives[wi as usize] {
                Drive::Fixed => [0.0, 0.0],
                Drive::Velocity { velocity_m_per_s } => velocity_m_per_s,
                other => {
                    return Err(Error::Invalid(format!(
                        "export-lammps --idt: protocol.drives[{wi}] ({}) is {other:?}; only fixed and \
                         constant-velocity strips are exported",
                        wall.name
                    )));
                }
            };
            if velocity.is_some_and(|u| u != v) {
                return Err(Error::Invalid(format!(
                    "export-lammps --idt: the {name}'s walls move at different velocities (walls[{wi}]: {v:?})"
                )));
            }
            velocity = Some(v);
            segments.push(seg);
            normals.push(wall.normal);
        }
        Ok(StripExport {
            name: name.to_string(),
            walls: walls.to_vec(),
            segments_m: segments,
            normals,
            kn_n_per_m: first.kn_n_per_m,
            ks_n_per_m: first.ks_n_per_m,
            friction: first.friction,
            velocity_m_per_s: velocity.unwrap_or([0.0; 2]),
            load_direction,
        })
    };
    let top = strip("top_strip", &setup.top_walls, gauge)?;
    let bottom = strip("bottom_strip", &setup.bottom_walls, [-gauge[0], -gauge[1]])?;
    if bottom.velocity_m_per_s != [0.0; 2] {
        return Err(Error::Invalid(format!(
            "export-lammps --idt: the bottom strip moves at {:?} m/s; it must be fixed (the load is read on the top \
             strip, the reaction on the bottom one)",
            bottom.velocity_m_per_s
        )));
    }
    let t = &p.termination;
    let limit = t
        .displacement_limit_m
        .ok_or_else(|| Error::Invalid("export-lammps --idt: protocol.termination needs a displacement limit".into()))?;
    let dem = &setup.dem;
    let density = |g: &String| dem.density_by_group_kg_per_m3.get(g).copied().unwrap_or(dem.density_kg_per_m3);
    let sample_every = p.sampling.every(setup.dt_s);
    let r_max = model.balls.radius_m.iter().fold(0.0f64, |m, &r| m.max(r));
    let load = IdtLoad {
        strips: vec![top, bottom],
        density_by_type_kg_per_m3: model.group_names.iter().map(density).collect(),
        sample_every,
        check_every: sample_every * IDT_CHECK_SAMPLES,
        displacement_limit_m: limit,
        post_peak_fraction: t.post_peak_fraction.unwrap_or(0.0),
        plate_thickness_m: 2.0 * r_max,
        diameter_m: setup.specimen.params.diameter_m,
    };
    let run = LammpsRun {
        case_id: case_id.to_string(),
        title: title.to_string(),
        load: None,
        density_kg_per_m3: dem.density_kg_per_m3,
        local_damping: dem.local_damping,
        dt_s: setup.dt_s,
        equilibrium: Equilibrium::ForceRatio(0.0),
        check_every: load.check_every,
        max_steps: t.max_steps,
        bonds_break,
        bond_style: resolve_style(model, true, BondStyle::BpmRotational)?,
        idt: Some(load),
    };
    Ok((model.clone(), run))
}

/// A segment `[a, b]` with inward normal `n` as a LAMMPS block region: the block
/// `[m_x − L/2, m_x + L/2] × [m_y, m_y ± h]` about the midpoint `m`, rotated by the segment's
/// angle about `m`, `side out` (the strip is the block; the balls are outside it). Its face
/// towards the specimen is the segment, its corners on that face are the segment's end points.
fn segment_region(s: &mut String, id: &str, seg: [[f64; 2]; 2], normal: [f64; 2], h: f64, moving: bool) {
    let [a, b] = seg;
    let m = [0.5 * (a[0] + b[0]), 0.5 * (a[1] + b[1])];
    let e = [b[0] - a[0], b[1] - a[1]];
    let len = e[0].hypot(e[1]);
    let theta = e[1].atan2(e[0]);
    // the block's +y side, rotated, is (−e_y, e_x)/L; the strip lies away from the specimen (−n)
    let up = -e[1] * -normal[0] + e[0] * -normal[1] > 0.0;
    let (ylo, yhi) = if up { (m[1], m[1] + h) } else { (m[1] - h, m[1]) };
    let _ = writeln!(s, "variable        theta_{id} equal {theta:e}");
    let moves = if moving { " move v_strip_dx v_strip_dy NULL" } else { "" };
    let _ = writeln!(
        s,
        "region          {id} block {:e} {:e} {ylo:e} {yhi:e} INF INF side out{moves} rotate v_theta_{id} {:e} {:e} 0 0 0 1 units box",
        m[0] - 0.5 * len,
        m[0] + 0.5 * len,
        m[0],
        m[1]
    );
}

/// The IDT part of the input script: masses per phase, integration, strips, damping, the
/// curve and the stop loop.
pub(super) fn idt_script(s: &mut String, model: &Model, run: &LammpsRun, load: &IdtLoad, bonds: usize) {
    w(s, "\n# disc mass m = rho_g*pi*R^2*t per phase g (type g+1), inertia m*R^2/2 (fix nve/bpm/sphere disc)");
    for (g, rho) in load.density_by_type_kg_per_m3.iter().enumerate() {
        let name = model.group_names.get(g).map_or("?", |n| n.as_str());
        let _ = writeln!(
            s,
            "variable        mass_{0} atom {rho:e}*PI*radius*radius*{1:e}   # {name}\nset             type {0} mass v_mass_{0}",
            g + 1,
            model.thickness_m
        );
    }
    w(s, "\nfix             integrate all nve/bpm/sphere disc");
    w(s, "fix             plane all enforce2d");
    let _ = writeln!(s, "timestep        {:e}", run.dt_s);
    let moving = load.strips.iter().find(|st| st.velocity_m_per_s != [0.0; 2]);
    let v = moving.map_or([0.0; 2], |st| st.velocity_m_per_s);
    w(s, "\n# loading strips: each segment wall is a block region (its face towards the specimen is the");
    w(s, "# segment, seated as hcpdem seats it), a compression-only linear spring k_n (granular hooke,");
    w(s, "# no damping); frictionless strips carry no tangential force. The moving strip's regions are");
    w(s, "# displaced by v*t (t = step*dt: the wall position of hcpdem's step).");
    let _ = writeln!(s, "variable        strip_dx equal {:e}*step*{:e}", v[0], run.dt_s);
    let _ = writeln!(s, "variable        strip_dy equal {:e}*step*{:e}", v[1], run.dt_s);
    let mut load_vars = Vec::new();
    for st in &load.strips {
        let tangential = if st.friction > 0.0 {
            format!("linear_history {:e} 0 {:e}", st.ks_n_per_m, st.friction)
        } else {
            "linear_nohistory 0 0".into()
        };
        let mut cols = Vec::new();
        for (k, (&seg, &n)) in st.segments_m.iter().zip(&st.normals).enumerate() {
            let id = format!("{}_{k}", st.name);
            segment_region(s, &id, seg, n, load.plate_thickness_m, st.velocity_m_per_s != [0.0; 2]);
            let _ = writeln!(
                s,
                "fix             {id} all wall/gran/region granular hooke {:e} 0 tangential {tangential} region {id} contacts",
                st.kn_n_per_m
            );
            cols.push(id);
        }
        // force on the balls from each segment (per-atom columns 2, 3 of `contacts`), summed
        let fx: Vec<String> = cols.iter().map(|c| format!("f_{c}[2]")).collect();
        let fy: Vec<String> = cols.iter().map(|c| format!("f_{c}[3]")).collect();
        let _ = writeln!(s, "compute         {}_fx all reduce sum {}", st.name, fx.join(" "));
        let _ = writeln!(s, "compute         {}_fy all reduce sum {}", st.name, fy.join(" "));
        let sum = |c: &str| (1..=cols.len()).map(|k| format!("c_{}_{c}[{k}]", st.name)).collect::<Vec<_>>().join("+");
        let [dx, dy] = st.load_direction;
        let _ = writeln!(s, "variable        {}_load equal ({dx:e})*({})+({dy:e})*({})", st.name, sum("fx"), sum("fy"));
        load_vars.push(format!("v_{}_load", st.name));
    }
    let speed = v[0].hypot(v[1]);
    let _ = writeln!(s, "variable        strip_disp equal {speed:e}*step*{:e}", run.dt_s);
    let _ = writeln!(s, "variable        sim_time equal step*{:e}", run.dt_s);
    w(s, "\n# bonds broken so far (LAMMPS's BPM rule when bonds break): the bonds at the start less those left");
    let _ = writeln!(
        s,
        "compute         nbond all nbond/atom\ncompute         bonds_left all reduce sum c_nbond\nvariable        bonds_broken equal {bonds}-c_bonds_left/2"
    );
    let _ = writeln!(s, "\nfix             damping all damping/cundall {0:e} {0:e}", run.local_damping);
    let (top, bottom) = (&load_vars[0], &load_vars[1]);
    let _ = writeln!(
        s,
        "\n# the curve: a sample every {} steps (hcpdem's sampling)\nfix             curve all print {} \"${{sim_time}} ${{strip_disp}} ${{{}}} ${{{}}} ${{bonds_broken}}\" file curve.lammps.txt screen no title \"# time_s strip_displacement_m top_force_n bottom_force_n bonds_broken\"",
        load.sample_every,
        load.sample_every,
        &top[2..],
        &bottom[2..]
    );
    if !run.bonds_break {
        let _ = writeln!(
            s,
            "\n# bonds unbreakable: every bond force (on the first atom) and every position at each check, so\n# that a break rule can be applied afterwards (scripts/lammps_idt_results.py)"
        );
        let _ = writeln!(
            s,
            "compute         bforce all bond/local b5 b6\ncompute         bpair all property/local batom1 batom2 btype"
        );
        let _ = writeln!(
            s,
            "dump            bonds all local {0} bonds.dump c_bpair[1] c_bpair[2] c_bpair[3] c_bforce[1] c_bforce[2]\ndump_modify     bonds format float %.10g\ndump            atoms all custom {0} atoms.dump id x y\ndump_modify     atoms format float %.17g sort id",
            load.check_every
        );
    }
    let _ = writeln!(
        s,
        "thermo          {}\nthermo_style    custom step v_strip_disp {top} {bottom} v_bonds_broken cpu\nthermo_modify   norm no lost ignore",
        load.check_every
    );
    let windows = run.max_steps.div_ceil(load.check_every).max(1);
    let _ = writeln!(
        s,
        "\n# run in chunks of {} steps; stop post-peak (a bond broken and the load below {} of the peak at the\n# checks), at the displacement limit {:e} m, or after {} steps",
        load.check_every, load.post_peak_fraction, load.displacement_limit_m, run.max_steps
    );
    let _ = writeln!(
        s,
        "variable        peak equal 0\nvariable        stop equal 0   # 0 max_steps, 1 post_peak, 2 displacement_limit\nrun             0 post no"
    );
    let _ = writeln!(s, "variable        chunk loop {windows}\nlabel           chunk");
    let _ = writeln!(s, "run             {} pre no post no", load.check_every);
    let _ = writeln!(s, "variable        peak equal $(ternary({top}>v_peak,{top},v_peak))");
    if load.post_peak_fraction > 0.0 {
        let _ = writeln!(
            s,
            "if              \"$(v_bonds_broken) > 0 && $({top}) < $({:e}*v_peak)\" then &\n                \"variable stop equal 1\" \"jump SELF done\"",
            load.post_peak_fraction
        );
    }
    let _ = writeln!(
        s,
        "if              \"$(v_strip_disp) >= {:e}\" then &\n                \"variable stop equal 2\" \"jump SELF done\"",
        load.displacement_limit_m
    );
    w(s, "next            chunk\njump            SELF chunk\nlabel           done\nvariable        chunk delete");
    let _ = writeln!(
        s,
        "print           \"\"\"{{\"steps\": $(step), \"stop\": $(v_stop), \"strip_displacement_m\": $(v_strip_disp:%.17g), \"bonds_broken\": $(v_bonds_broken), \"atoms\": $(atoms)}}\"\"\" file run.json screen no"
    );
}

/// Check a deck's IDT load against its model (the counts the script relies on).
pub(super) fn check_load(model: &Model, load: &IdtLoad, types: &[BondType]) -> Result<()> {
    if load.strips.len() != 2 {
        return Err(Error::Invalid(format!(
            "export-lammps --idt: {} strips (top and bottom expected)",
            load.strips.len()
        )));
    }
    if load.density_by_type_kg_per_m3.len() != model.group_names.len() {
        return Err(Error::Invalid(format!(
            "export-lammps --idt: {} densities for {} groups",
            load.density_by_type_kg_per_m3.len(),
            model.group_names.len()
        )));
    }
    if types.is_empty() {
        return Err(Error::Invalid("export-lammps --idt: the specimen has no bonds".into()));
    }
    Ok(())
}
