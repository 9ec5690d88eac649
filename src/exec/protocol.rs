//! Protocols: how each wall moves and when a run ends.
//!
//! A [`Protocol`] is one [`Drive`] per wall of the [`Model`] (in the model's wall order), a
//! [`LoadGauge`] that says which walls' force is "the load" and along which direction it is read,
//! and a [`Termination`]. The static oracle reads the drives as prescribed displacements (the
//! final displacement of a ramp, or the direction of a constant velocity); the DEM runs them in
//! time.

use serde::Serialize;

use crate::dynamics::Servo;
use crate::error::{Error, Result};
use crate::model::Model;

/// Steps between two equilibrium checks once every ramp has ended.
pub const CHECK_EVERY: u64 = 20;

/// How long a displacement ramp lasts.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum RampDuration {
    /// A fixed number of DEM steps (≥ 1).
    Steps(u64),
    /// A duration in seconds, turned into `max(1, ⌈duration/dt⌉)` steps once the time step is known.
    Seconds(f64),
}

impl RampDuration {
    /// The ramp's length in steps for a time step `dt_s`.
    pub fn steps(self, dt_s: f64) -> u64 {
        match self {
            RampDuration::Steps(n) => n.max(1),
            RampDuration::Seconds(s) => ((s / dt_s).ceil() as u64).max(1),
        }
    }
}

/// How one wall moves.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Drive {
    /// Held at its initial position.
    Fixed,
    /// Moved from rest to `displacement_m` (m, from its initial position) along the half-cosine
    /// ramp [`ramp_fraction`] (zero velocity at both ends), then held there.
    Ramp {
        /// Final displacement, m.
        displacement_m: [f64; 2],
        /// Ramp length.
        duration: RampDuration,
    },
    /// Moved at a constant velocity, m/s, from the first step.
    Velocity {
        /// Velocity, m/s.
        velocity_m_per_s: [f64; 2],
    },
    /// Its normal velocity controlled to hold a normal stress (PFC's servo, see [`Servo`]).
    Servo(Servo),
}

/// The half-cosine ramp: the fraction of the target displacement at `step` of `ramp_steps`,
/// `(1 − cos(π·step/ramp_steps))/2`, and 1 from `ramp_steps` on. The cosine is
/// [`crate::portable::cos`], so a ramped run has the same bits on every machine.
pub fn ramp_fraction(step: u64, ramp_steps: u64) -> f64 {
    if step >= ramp_steps {
        1.0
    } else {
        0.5 * (1.0 - crate::portable::cos(std::f64::consts::PI * step as f64 / ramp_steps as f64))
    }
}

/// Which walls' force is the measured load, and the direction it is read along.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LoadGauge {
    /// Name in reports (`top wall`, `top strip`).
    pub name: String,
    /// Walls (indices into [`Model::walls`]) whose forces are summed.
    pub walls: Vec<u32>,
    /// Unit direction of the gauge walls' motion. The load is `−Σ_w F_w·d` with `F_w` the force
    /// the balls exert on wall `w`: **positive when the specimen resists the motion** (compression
    /// of a platen pushed in, tension of a wall pulled out). The gauge displacement is the mean of
    /// `(p_w − p_w,0)·d` over the gauge walls.
    pub direction: [f64; 2],
}

/// When a run ends. The DEM stops at the first criterion met; the static oracle uses only
/// [`Termination::post_peak_fraction`] and [`Termination::displacement_limit_m`] in its
/// sequentially linear analysis.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Termination {
    /// Stop when PFC's mean force ratio (mean |unbalanced force| / mean |contact force|) is below
    /// this, checked every [`CHECK_EVERY`] steps once every ramp has ended.
    pub equilibrium_ratio: Option<f64>,
    /// With a servo drive, the equilibrium stop also needs `|σ − σ*| ≤ servo_tolerance·|σ*|`.
    pub servo_tolerance: Option<f64>,
    /// Stop when the gauge displacement reaches this, m (> 0).
    pub displacement_limit_m: Option<f64>,
    /// Stop once a bond has broken and the load has fallen below this fraction of its peak
    /// (0 < fraction < 1): the post-peak stop of a strength test.
    pub post_peak_fraction: Option<f64>,
    /// … with the load averaged over this much gauge travel, m (≥ 0; 0: the load of the step).
    /// A local failure at a loading platen can drop the load for a few µm of travel before it
    /// rises again to the real peak; averaged over a window much longer than such a dip, the
    /// load falls below the fraction only once the specimen has failed.
    pub post_peak_hold_m: f64,
    /// Stop at the step of the first bond break (the elastic limit of a twin check).
    pub first_break: bool,
    /// Give up after this many steps (reported as not converged).
    pub max_steps: u64,
}

impl Termination {
    /// Stop at equilibrium only (mean force ratio below `ratio`), giving up after `max_steps`:
    /// the termination of a box test. The static oracle ignores it and solves once.
    pub fn equilibrium(ratio: f64, max_steps: u64) -> Self {
        Termination {
            equilibrium_ratio: Some(ratio),
            servo_tolerance: None,
            displacement_limit_m: None,
            post_peak_fraction: None,
            post_peak_hold_m: 0.0,
            first_break: false,
            max_steps,
        }
    }
}

/// A complete protocol.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Protocol {
    /// One drive per wall of the model, in the model's order.
    pub drives: Vec<Drive>,
    /// The measured load.
    pub gauge: LoadGauge,
    /// When to stop.
    pub termination: Termination,
    /// DEM history sample interval.
    pub sampling: Sampling,
}

/// How often the DEM records a history sample.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Sampling {
    /// Every `n` steps (≥ 1).
    Every(u64),
    /// `max(1, ⌊steps(duration)/samples⌋)` steps apart: about `samples` samples over `duration`
    /// (known in steps once the time step is).
    Over {
        /// The reference duration.
        duration: RampDuration,
        /// Samples over it (≥ 1).
        samples: u64,
    },
}

impl Sampling {
    /// The interval in steps for a time step `dt_s`.
    pub fn every(self, dt_s: f64) -> u64 {
        match self {
            Sampling::Every(n) => n.max(1),
            Sampling::Over { duration, samples } => (duration.steps(dt_s) / samples.max(1)).max(1),
        }
    }
}

impl Protocol {
    /// Check the protocol against the model it will drive; errors name the field.
    pub fn check(&self, model: &Model) -> Result<()> {
        let nw = model.walls.len();
        if self.drives.len() != nw {
            return Err(Error::Invalid(format!(
                "protocol.drives has {} entries for a model with {nw} walls (one drive per wall)",
                self.drives.len()
            )));
        }
        if self.gauge.walls.iter().any(|&w| w as usize >= nw) || self.gauge.walls.is_empty() {
            return Err(Error::Invalid(format!(
                "protocol.gauge.walls = {:?}: must name at least one of the model's {nw} walls",
                self.gauge.walls
            )));
        }
        let d = self.gauge.direction;
        let n2 = d[0] * d[0] + d[1] * d[1];
        if (n2 - 1.0).abs() > 1e-12 || n2.is_nan() {
            return Err(Error::OutOfRange {
                field: "protocol.gauge.direction".into(),
                value: n2.sqrt(),
                allowed: "a unit vector".into(),
            });
        }
        let t = &self.termination;
        if t.max_steps == 0 {
            return Err(Error::OutOfRange { field: "max_steps".into(), value: 0.0, allowed: "≥ 1".into() });
        }
        if let Some(r) = t.equilibrium_ratio
            && !(r.is_finite() && r > 0.0)
        {
            return Err(Error::OutOfRange { field: "unbalanced_ratio".into(), value: r, allowed: "> 0".into() });
        }
        if let Some(f) = t.post_peak_fraction
            && !(f.is_finite() && f > 0.0 && f < 1.0)
        {
            return Err(Error::OutOfRange {
                field: "stop_fraction_of_peak".into(),
                value: f,
                allowed: "0 < fraction < 1".into(),
            });
        }
        if !(t.post_peak_hold_m.is_finite() && t.post_peak_hold_m >= 0.0) {
            return Err(Error::OutOfRange {
                field: "stop_hold_m".into(),
                value: t.post_peak_hold_m,
                allowed: "a finite value ≥ 0".into(),
            });
        }
        if let Some(x) = t.displacement_limit_m
            && !(x.is_finite() && x > 0.0)
        {
            return Err(Error::OutOfRange {
                field: "max_displacement_m".into(),
                value: x,
                allowed: "a finite value > 0".into(),
            });
        }
        if t.equilibrium_ratio.is_none()
            && t.post_peak_fraction.is_none()
            && t.displacement_limit_m.is_none()
            && !t.first_break
        {
            return Err(Error::Invalid(
                "protocol.termination: give an equilibrium ratio, a post-peak fraction or a displacement limit \
                 (max_steps alone is a budget, not a result)"
                    .into(),
            ));
        }
        if matches!(self.sampling, Sampling::Every(0) | Sampling::Over { samples: 0, .. }) {
            return Err(Error::OutOfRange { field: "history_every".into(), value: 0.0, allowed: "≥ 1".into() });
        }
        for (w, d) in self.drives.iter().enumerate() {
            let finite = match d {
                Drive::Fixed => true,
                Drive::Ramp { displacement_m, duration } => {
                    displacement_m.iter().all(|v| v.is_finite())
                        && match duration {
                            RampDuration::Steps(n) => *n >= 1,
                            RampDuration::Seconds(s) => s.is_finite() && *s > 0.0,
                        }
                }
                Drive::Velocity { velocity_m_per_s } => velocity_m_per_s.iter().all(|v| v.is_finite()),
                Drive::Servo(_) => true,
            };
            if !finite {
                return Err(Error::Invalid(format!(
                    "the drive of wall '{}' has a non-finite displacement, velocity or duration ({d:?}): the inputs \
                     that set it (a strain, a rate, a ramp length) are out of range",
                    model.walls[w].name
                )));
            }
        }
        if self.drives.iter().filter(|d| matches!(d, Drive::Servo(_))).count() > 1 {
            return Err(Error::Invalid("protocol: at most one servo drive".into()));
        }
        Ok(())
    }

    /// The servo drive and its wall, if any.
    pub fn servo(&self) -> Option<(usize, Servo)> {
        self.drives.iter().enumerate().find_map(|(w, d)| if let Drive::Servo(s) = d { Some((w, *s)) } else { None })
    }
}
