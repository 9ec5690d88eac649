//! The linear static solve as an [`Executor`] (documented in the [`exec`](super) module docs,
//! "Linear static").

use super::Executor;
use super::dem::{gauge_displacement, gauge_load};
use super::measure::{ContactForces, Measurements, Observer, Sample, StaticCost, StopReason, WallSample};
use super::protocol::{Drive, Protocol};
use crate::cases::Method;
use crate::error::{Error, Result};
use crate::model::Model;
use crate::statics::{self, RotationDofs, StaticSolution};

/// The static oracle's linear small-strain solve ([`crate::statics::solve`]) as an [`Executor`]:
/// the drives read as prescribed wall displacements ([`static_displacements`]). A model with
/// compression-only contacts (unbonded ball–ball contacts, unilateral wall contacts) is solved by
/// the active-set iteration [`crate::statics::solve_unilateral`] over the same linear solves.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct LinearStatic {
    /// Whether each ball gets a rotation unknown.
    pub rotation: RotationDofs,
}

impl Default for LinearStatic {
    /// Rotations modelled when some contact has `k_s > 0` ([`RotationDofs::Auto`]).
    fn default() -> Self {
        LinearStatic { rotation: RotationDofs::Auto }
    }
}

impl LinearStatic {
    /// The linear solve with `rotation`.
    pub fn new(rotation: RotationDofs) -> Self {
        LinearStatic { rotation }
    }

    /// [`Executor::run`], returning the full solution as well (displacements, every contact
    /// force). One history sample: the solution.
    pub fn run_with_solution(
        &self,
        model: &Model,
        protocol: &Protocol,
        observer: &mut dyn Observer,
    ) -> Result<(Measurements, StaticSolution)> {
        protocol.check(model)?;
        let disp = static_displacements(model, protocol)?;
        // force-free counter-rotating (gear) modes are found and pinned by the solver itself
        let sol = if statics::has_unilateral(model) {
            statics::solve_unilateral(model, &disp, self.rotation)?.solution
        } else {
            statics::solve(model, &disp, self.rotation, &[])?
        };
        let walls: Vec<WallSample> = disp
            .iter()
            .zip(&sol.wall_force_n)
            .map(|(d, f)| WallSample { displacement_m: *d, velocity_m_per_s: [0.0; 2], force_n: *f })
            .collect();
        let load = gauge_load(protocol, |w| sol.wall_force_n[w]);
        let gauge_disp = gauge_displacement(protocol, |w| disp[w]);
        let n = model.contacts.len();
        let contacts = ContactForces {
            i: model.contacts.iter().map(|c| c.i).collect(),
            j: model.contacts.iter().map(|c| c.j).collect(),
            origin: (0..n as u32).collect(),
            fn_n: sol.contact_fn_n.clone(),
            fs_n: sol.contact_fs_n.clone(),
            bonded: model.contacts.iter().map(|c| c.bonded).collect(),
        };
        let s = Sample {
            step: 1,
            time_s: 0.0,
            load_n: load,
            displacement_m: gauge_disp,
            walls: walls.clone(),
            bonds_broken: [0, 0],
            unbalanced_ratio: 0.0,
            energy: None,
        };
        observer.sample(&s, 1.0);
        let m = Measurements {
            solver: "static",
            stop: StopReason::Solved,
            steps: 1,
            time_s: 0.0,
            walls,
            load_n: load,
            displacement_m: gauge_disp,
            peak_load_n: load,
            peak_step: 1,
            peak_displacement_m: gauge_disp,
            final_ratio: 0.0,
            history: vec![s],
            breaks: Vec::new(),
            ejections: Vec::new(),
            contacts,
            energy: None,
            statics: Some(StaticCost::of(&sol)),
            path: None,
            dem: None,
        };
        Ok((m, sol))
    }
}

impl Executor for LinearStatic {
    fn name(&self) -> String {
        "hcpdem linear static solve".into()
    }
    fn method(&self) -> Method {
        Method::Static
    }
    fn run(&self, model: &Model, protocol: &Protocol, observer: &mut dyn Observer) -> Result<Measurements> {
        Ok(self.run_with_solution(model, protocol, observer)?.0)
    }
}

/// The wall displacements the static oracle prescribes for `protocol` (see the [`exec`](super)
/// module docs): a ramp's final displacement, a velocity's displacement in one second, zero for a
/// fixed wall; a servo drive is refused.
pub fn static_displacements(model: &Model, protocol: &Protocol) -> Result<Vec<[f64; 2]>> {
    protocol
        .drives
        .iter()
        .enumerate()
        .map(|(w, d)| match d {
            Drive::Fixed => Ok([0.0, 0.0]),
            Drive::Ramp { displacement_m, .. } => Ok(*displacement_m),
            Drive::Velocity { velocity_m_per_s } => Ok(*velocity_m_per_s),
            Drive::Servo(_) => Err(Error::Invalid(format!(
                "the static oracle cannot hold a stress: wall '{}' has a servo drive (run it with the DEM)",
                model.walls[w].name
            ))),
        })
        .collect()
}
