//! Wrong loading strips: hcpdem's DEM with one defect in its segment walls, the dynamic zoo's
//! variants that only the IDT case (`dyn.idt_ci_mix1_seed7_regression`, `spec/cases-dynamic.md`
//! Sec. 9) can kill — no other case has a segment wall. Each runs a problem's [`model_of`] with the
//! defect through [`run_hcpdem_model`]; on a problem without segment walls it is hcpdem's DEM.

use super::dynamic::{model_of, run_hcpdem_model};
use crate::cases::{DynamicProblem, DynamicRun, Method};
use crate::exec::{Executor, Measurements, Observer, Protocol, SolveError};
use crate::model::Model;
use crate::model::WallContact;

/// One defect of the loading strips.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StripDefect {
    /// The strips pull in tension: every ball whose gap to a strip segment is below its radius at
    /// the start is tied to it by a bilateral spring `f = k_w·g` (a code that applies `k_w·g` to
    /// every ball its search found near a wall, without the `g < 0` test).
    TensionStrips,
    /// The strips have friction: μ = 0.5 and a shear spring `k_s = k_w/2` with Coulomb slip (the
    /// wall as ball `i` without rotation: hcpdem's frictional wall), where the case's strips are
    /// frictionless.
    StripFriction,
    /// The strips are infinite lines (the segments' lines, one-sided): a code without finite walls.
    InfiniteStrips,
}

impl StripDefect {
    /// Every defect.
    pub const ALL: [StripDefect; 3] =
        [StripDefect::TensionStrips, StripDefect::StripFriction, StripDefect::InfiniteStrips];

    /// Short name.
    pub fn name(self) -> &'static str {
        match self {
            StripDefect::TensionStrips => "tension_strips",
            StripDefect::StripFriction => "strip_friction",
            StripDefect::InfiniteStrips => "infinite_strips",
        }
    }
}

/// hcpdem's DEM with a [`StripDefect`] (a wrong implementation: it must fail the IDT case).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct StripMutant(pub StripDefect);

impl Executor for StripMutant {
    fn name(&self) -> String {
        format!("hcpdem DEM with {}", self.0.name())
    }
    fn method(&self) -> Method {
        Method::Dynamic
    }
    fn run(&self, _: &Model, _: &Protocol, _: &mut dyn Observer) -> crate::error::Result<Measurements> {
        Err(crate::error::Error::Invalid(format!("{} runs only dynamic cases", self.name())))
    }
    fn run_dynamic(&self, p: &DynamicProblem) -> Result<DynamicRun, SolveError> {
        let mut model = model_of(p)?;
        let segments: Vec<usize> = (0..model.walls.len()).filter(|&w| model.walls[w].segment_m.is_some()).collect();
        match self.0 {
            StripDefect::TensionStrips => {
                for &w in &segments {
                    let wall = &model.walls[w];
                    for k in 0..model.balls.len() {
                        let (x, r) = ([model.balls.x_m[k], model.balls.y_m[k]], model.balls.radius_m[k]);
                        let gap = crate::contact::wall_gap(x, r, wall.point_m, wall.normal, wall.segment_m).0;
                        if gap < r {
                            model.wall_contacts.push(WallContact { wall: w as u32, ball: k as u32, bilateral: true });
                        }
                    }
                }
                model.wall_contacts.sort_unstable();
            }
            StripDefect::StripFriction => {
                for &w in &segments {
                    let wall = &mut model.walls[w];
                    (wall.friction, wall.ks_n_per_m) = (0.5, 0.5 * wall.kn_n_per_m);
                }
            }
            StripDefect::InfiniteStrips => {
                for &w in &segments {
                    model.walls[w].segment_m = None;
                }
            }
        }
        Ok(run_hcpdem_model(p, &model)?)
    }
}
