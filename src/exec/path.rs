//! The sequentially linear path as an [`Executor`] (documented in the [`exec`](super) module docs,
//! "Sequentially linear"), and the one conversion of a [`Protocol`] into a [`PathSpec`].

use super::Executor;
use super::linear::static_displacements;
use super::measure::{BondBreak, ContactForces, Measurements, Observer, PathRun, Sample, StopReason};
use super::protocol::Protocol;
use crate::cases::Method;
use crate::contact::BondCheck;
use crate::error::{Error, Result};
use crate::model::Model;
use crate::statics::{self, PathEnd, PathResult, PathSpec, PathStop};

/// The static oracle's sequentially linear analysis ([`crate::statics::sequentially_linear`]) as
/// an [`Executor`]: the rate-free path of a bonded model with unilateral contacts through its
/// bond breaks, under the protocol's drives read as a displacement direction ([`path_spec`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SequentiallyLinear {
    /// Stop after this many events (the path's own budget; the protocol's `max_steps` is the
    /// DEM's).
    pub max_events: u64,
}

impl Default for SequentiallyLinear {
    /// An event budget of 100 000 (an IDT to its first break takes a few hundred).
    fn default() -> Self {
        SequentiallyLinear { max_events: 100_000 }
    }
}

impl SequentiallyLinear {
    /// The path with an event budget of `max_events`.
    pub fn new(max_events: u64) -> Self {
        SequentiallyLinear { max_events }
    }
}

/// The path the protocol asks for: the drives' displacements per unit gauge displacement `δ`
/// (the static reading of each drive, [`static_displacements`], over the gauge walls' mean
/// displacement along the gauge direction); the termination's first break (or else its post-peak
/// fraction, read without its hold) within its displacement limit; wall contacts may form with
/// every ball within `displacement_limit + 2·R_max` of a wall.
pub fn path_spec(model: &Model, protocol: &Protocol, max_events: u64) -> Result<PathSpec> {
    protocol.check(model)?;
    let disp = static_displacements(model, protocol)?;
    let g = &protocol.gauge;
    let along: Vec<f64> =
        g.walls.iter().map(|&w| disp[w as usize][0] * g.direction[0] + disp[w as usize][1] * g.direction[1]).collect();
    // the mean as the first value plus the mean deviation from it: exact when every gauge wall
    // moves alike (an IDT strip's eight segments), so that their direction per unit δ is exactly
    // the drive's direction
    let first = along.first().copied().unwrap_or(f64::NAN);
    let rate = first + along.iter().map(|a| a - first).sum::<f64>() / along.len() as f64;
    if !(rate.is_finite() && rate > 0.0) {
        return Err(Error::Invalid(format!(
            "protocol.gauge: the drives move the gauge walls by {rate} along the gauge direction (must be > 0)"
        )));
    }
    let t = &protocol.termination;
    let limit = t.displacement_limit_m.ok_or_else(|| {
        Error::Invalid("protocol.termination: the sequentially linear path needs displacement_limit_m".into())
    })?;
    let stop = match (t.first_break, t.post_peak_fraction) {
        (true, _) => PathStop::FirstBreak,
        (false, Some(f)) => PathStop::PostPeak(f),
        (false, None) => {
            return Err(Error::Invalid(
                "protocol.termination: the sequentially linear path stops at the first break or past the peak \
                 (give first_break or post_peak_fraction)"
                    .into(),
            ));
        }
    };
    let r_max = model.balls.radius_m.iter().copied().fold(0.0, f64::max);
    Ok(PathSpec {
        wall_direction: disp.iter().map(|d| [d[0] / rate, d[1] / rate]).collect(),
        gauge_walls: g.walls.clone(),
        gauge_direction: g.direction,
        candidate_gap_m: limit + 2.0 * r_max,
        stop,
        max_displacement_m: limit,
        max_events,
    })
}

fn stop_reason(end: PathEnd) -> StopReason {
    match end {
        PathEnd::FirstBreak => StopReason::FirstBreak,
        PathEnd::PostPeak => StopReason::PostPeak,
        PathEnd::DisplacementLimit => StopReason::DisplacementLimit,
        PathEnd::MaxEvents => StopReason::MaxSteps,
        PathEnd::NoEvent => StopReason::NoEvent,
    }
}

/// The path's measurements: the saw-tooth history (each event's load before and after it), the
/// breaks with the load at each, the contact forces at the end.
fn measurements(model: &Model, spec: &PathSpec, path: &PathResult, observer: &mut dyn Observer) -> Measurements {
    let breaks: Vec<BondBreak> = path
        .breaks
        .iter()
        .map(|b| {
            let c = model.contacts[b.contact as usize];
            BondBreak {
                step: b.index,
                time_s: None,
                contact: b.contact,
                i: c.i,
                j: c.j,
                groups: [model.balls.group[c.i as usize], model.balls.group[c.j as usize]],
                mode: b.mode,
                fn_n: b.fn_n,
                fs_n: b.fs_n,
                load_n: b.load_n,
                displacement_m: b.delta_m,
            }
        })
        .collect();
    let mut history = Vec::with_capacity(2 * path.points.len());
    let mut broken = [0u64; 2];
    let mut next_break = 0;
    for p in &path.points {
        let mut sample = Sample {
            step: p.index,
            time_s: 0.0,
            load_n: p.load_before_n,
            displacement_m: p.delta_m,
            walls: Vec::new(),
            bonds_broken: broken,
            unbalanced_ratio: 0.0,
            energy: None,
        };
        history.push(sample.clone());
        while next_break < breaks.len() && breaks[next_break].step <= p.index {
            let b = &breaks[next_break];
            observer.bond_break(b);
            broken[usize::from(b.mode != BondCheck::TensileBreak)] += 1;
            next_break += 1;
        }
        sample.load_n = p.load_n;
        sample.bonds_broken = broken;
        let fraction = (p.delta_m / spec.max_displacement_m).clamp(0.0, 1.0);
        observer.sample(&sample, fraction);
        history.push(sample);
    }
    let last = path.points.last();
    let peak_step = path
        .points
        .iter()
        .find(|p| {
            p.delta_m == path.peak_delta_m && (p.load_before_n == path.peak_load_n || p.load_n == path.peak_load_n)
        })
        .map_or(0, |p| p.index);
    let n = model.contacts.len();
    let events = path.points.len().saturating_sub(1) as u64;
    Measurements {
        solver: "sequentially_linear",
        stop: stop_reason(path.end),
        steps: events,
        time_s: 0.0,
        walls: Vec::new(),
        load_n: last.map_or(0.0, |p| p.load_n),
        displacement_m: last.map_or(0.0, |p| p.delta_m),
        peak_load_n: path.peak_load_n,
        peak_step,
        peak_displacement_m: path.peak_delta_m,
        final_ratio: 0.0,
        history,
        breaks,
        ejections: Vec::new(),
        contacts: ContactForces {
            i: model.contacts.iter().map(|c| c.i).collect(),
            j: model.contacts.iter().map(|c| c.j).collect(),
            origin: (0..n as u32).collect(),
            fn_n: path.contact_fn_n.clone(),
            fs_n: path.contact_fs_n.clone(),
            bonded: path.bonded.clone(),
        },
        energy: None,
        statics: None,
        path: Some(PathRun {
            end: path.end,
            events,
            tangent_stiffness_n_per_m: path.tangent_stiffness_n_per_m,
            factorisations: path.factorisations,
            max_pin_reaction_over_load: path.max_pin_reaction_over_load,
            end_pin_reaction_over_load: path.end_pin_reaction_over_load,
            candidates: path.candidates.len(),
            dofs: path.dofs,
            seconds: path.seconds,
        }),
        dem: None,
    }
}

impl Executor for SequentiallyLinear {
    fn name(&self) -> String {
        "hcpdem sequentially linear path".into()
    }
    fn method(&self) -> Method {
        Method::Static
    }
    fn run(&self, model: &Model, protocol: &Protocol, observer: &mut dyn Observer) -> Result<Measurements> {
        let spec = path_spec(model, protocol, self.max_events)?;
        let path = statics::sequentially_linear(model, &spec)?;
        Ok(measurements(model, &spec, &path, observer))
    }
}
