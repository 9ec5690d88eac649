//! Specimen output: the JSON document, a text summary and an SVG picture (the paper's Figs. 10
//! and 14: clumps after the expansion, and the HCP balls by phase).

use std::fmt::Write as _;

use serde::{Deserialize, Serialize};

use super::clump_dem::ExpansionRecord;
use super::gradation::{GradationRow, SizeClass};
use super::phases::{ContactType, Phase, PhaseLaws, contact_type};
use super::{SearchReport, Specimen};

/// One ball of the JSON document.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BallJson {
    /// Centre, m.
    pub x_m: f64,
    /// Centre, m.
    pub y_m: f64,
    /// Radius, m.
    pub radius_m: f64,
    /// Phase.
    pub phase: Phase,
    /// Clump id, or `null` for non-aggregate balls.
    pub clump: Option<u32>,
    /// Id in the model (`null` for voids, which the model omits).
    pub model_id: Option<u32>,
}

/// One clump of the JSON document.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ClumpJson {
    /// Template id.
    pub template: u32,
    /// Size class `[lower, upper]` mm.
    pub class_mm: [f64; 2],
    /// Breadth (sieve size), m.
    pub breadth_m: f64,
    /// Centroid, m.
    pub centroid_m: [f64; 2],
    /// Orientation, rad.
    pub angle_rad: f64,
    /// Pebbles `[x, y, r]` in the world frame, m.
    pub pebbles_m: Vec<[f64; 3]>,
    /// HCP balls grouped into it.
    pub balls: u32,
}

/// Contacts of one type: count and `(i, j)` pairs (lattice ball ids).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ContactsJson {
    /// Type.
    pub kind: ContactType,
    /// Count.
    pub count: u32,
    /// Pairs of lattice ball ids.
    pub pairs: Vec<[u32; 2]>,
}

/// The summary: counts, gradation, searches, expansion.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SummaryJson {
    /// Mix name.
    pub mix: String,
    /// Seed.
    pub seed: u64,
    /// Ball radius, m.
    pub ball_radius_m: f64,
    /// Balls per phase `(phase, count)`.
    pub balls_per_phase: Vec<(Phase, u32)>,
    /// Area fraction per phase (balls of the phase / all balls).
    pub area_fraction_per_phase: Vec<(Phase, f64)>,
    /// Clumps.
    pub clumps: u32,
    /// Pebbles.
    pub pebbles: u32,
    /// Mean pebble-decomposition area error over the templates used.
    pub mean_pebble_area_error: f64,
    /// Coarse classes.
    pub classes: Vec<SizeClass>,
    /// Achieved vs asked % passing.
    pub gradation: Vec<GradationRow>,
    /// The three searches.
    pub searches: Vec<SearchReport>,
    /// Expansion history.
    pub expansion: Vec<ExpansionRecord>,
    /// Contact counts per type.
    pub contacts_per_type: Vec<(ContactType, u32)>,
    /// Contact laws.
    pub laws: PhaseLaws,
}

/// The whole specimen document.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SpecimenJson {
    /// Summary.
    pub summary: SummaryJson,
    /// Balls (lattice order).
    pub balls: Vec<BallJson>,
    /// Clumps.
    pub clumps: Vec<ClumpJson>,
    /// Contacts by type.
    pub contacts: Vec<ContactsJson>,
}

/// The machine-dependent part of a specimen run: wall-clock seconds of each grouping search.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SpecimenTimings {
    /// `(method, seconds)` of each search, in the order of the summary's `searches`.
    pub search_seconds: Vec<(String, Option<f64>)>,
}

/// Move the timings out of `doc` (its searches' `seconds` become `None`, shown as `(timings)` in
/// the text summary), so that the data files of the same seed are byte-identical; the timings
/// are returned to be written apart (`timings.json`).
pub fn split_timings(doc: &mut SpecimenJson) -> SpecimenTimings {
    let search_seconds = doc.summary.searches.iter_mut().map(|s| (s.method.clone(), s.seconds.take())).collect();
    SpecimenTimings { search_seconds }
}

const PHASES: [Phase; 4] = [Phase::Aggregate, Phase::Mastic, Phase::Rubber, Phase::Void];

/// Build the JSON document of a specimen.
pub fn specimen_json(s: &Specimen) -> SpecimenJson {
    let lat = &s.lattice;
    let balls: Vec<BallJson> = (0..lat.x_m.len())
        .map(|b| BallJson {
            x_m: lat.x_m[b],
            y_m: lat.y_m[b],
            radius_m: lat.radius_m,
            phase: s.phase[b],
            clump: (s.phase[b] == Phase::Aggregate).then_some(s.clump_of_ball[b]),
            model_id: (s.model_id[b] != u32::MAX).then_some(s.model_id[b]),
        })
        .collect();
    let mut per_clump = vec![0u32; s.clumps.len()];
    for (b, &c) in s.clump_of_ball.iter().enumerate() {
        if s.phase[b] == Phase::Aggregate {
            per_clump[c as usize] += 1;
        }
    }
    let clumps: Vec<ClumpJson> = s
        .clumps
        .iter()
        .enumerate()
        .map(|(k, c)| {
            let class = &s.plan.classes[c.class as usize];
            ClumpJson {
                template: c.template,
                class_mm: [class.lower_mm, class.upper_mm],
                breadth_m: c.breadth_m,
                centroid_m: c.body.pos_m,
                angle_rad: c.body.angle_rad,
                pebbles_m: (0..c.pebbles.len())
                    .map(|q| {
                        let p = c.world_pebble(q, 1.0);
                        [p.x, p.y, p.r]
                    })
                    .collect(),
                balls: per_clump[k],
            }
        })
        .collect();
    let mut contacts: Vec<ContactsJson> =
        ContactType::ALL.iter().map(|&kind| ContactsJson { kind, count: 0, pairs: Vec::new() }).collect();
    for &(a, b) in &lat.contacts {
        let (a, b) = (a as usize, b as usize);
        if let Some(t) = contact_type(s.phase[a], s.phase[b], s.clump_of_ball[a], s.clump_of_ball[b]) {
            let slot = &mut contacts[ContactType::ALL.iter().position(|&x| x == t).unwrap_or(0)];
            slot.count += 1;
            slot.pairs.push([a as u32, b as u32]);
        }
    }
    let n = lat.x_m.len() as f64;
    let count = |p: Phase| s.phase.iter().filter(|&&x| x == p).count() as u32;
    let used: Vec<u32> = s.clumps.iter().map(|c| c.template).collect();
    let mean_err =
        used.iter().map(|&t| s.decompositions[t as usize].area_error()).sum::<f64>() / used.len().max(1) as f64;
    let summary = SummaryJson {
        mix: s.params.mix.name.clone(),
        seed: s.params.seed,
        ball_radius_m: lat.radius_m,
        balls_per_phase: PHASES.iter().map(|&p| (p, count(p))).collect(),
        area_fraction_per_phase: PHASES.iter().map(|&p| (p, count(p) as f64 / n)).collect(),
        clumps: s.clumps.len() as u32,
        pebbles: s.clumps.iter().map(|c| c.pebbles.len() as u32).sum(),
        mean_pebble_area_error: mean_err,
        classes: s.plan.classes.clone(),
        gradation: s.gradation.clone(),
        searches: s.searches.clone(),
        expansion: s.expansion.clone(),
        contacts_per_type: contacts.iter().map(|c| (c.kind, c.count)).collect(),
        laws: s.laws,
    };
    SpecimenJson { summary, balls, clumps, contacts }
}

/// A human-readable summary.
pub fn summary_text(j: &SpecimenJson) -> String {
    let s = &j.summary;
    let mut o = String::new();
    let _ = writeln!(
        o,
        "{} seed {}: {} balls of R = {:.4e} m, {} clumps, {} pebbles (mean pebble area error {:.2}%)",
        s.mix,
        s.seed,
        j.balls.len(),
        s.ball_radius_m,
        s.clumps,
        s.pebbles,
        100.0 * s.mean_pebble_area_error
    );
    let _ = writeln!(o, "\nphases:");
    for ((p, c), (_, f)) in s.balls_per_phase.iter().zip(&s.area_fraction_per_phase) {
        let _ = writeln!(o, "  {:<10} {:>7} balls  {:>6.2}%", p.name(), c, 100.0 * f);
    }
    let _ = writeln!(o, "\ncoarse classes (area target vs achieved):");
    for c in &s.classes {
        let _ = writeln!(
            o,
            "  {:>5.2}–{:<5.2} mm  mass {:>5.1}%  {:>4} clumps  area {:>8.2} / {:>8.2} mm²",
            c.lower_mm,
            c.upper_mm,
            100.0 * c.mass_fraction,
            c.clumps,
            c.achieved_area_m2 * 1e6,
            c.target_area_m2 * 1e6
        );
    }
    let _ = writeln!(o, "\ngradation (% passing):\n  {:>7} {:>7} {:>9}", "sieve", "asked", "achieved");
    for r in &s.gradation {
        let _ = writeln!(o, "  {:>7.3} {:>7.1} {:>9.2}", r.sieve_mm, r.asked_pct, r.achieved_pct);
    }
    let _ = writeln!(
        o,
        "\nexpansion (scale, DEM steps, overlap ratio before → after, paper's force estimate, estimate/exact):"
    );
    for e in &s.expansion {
        let r = &e.relaxation;
        let _ = writeln!(
            o,
            "  {:>2} {:.6} {:>7} {:>10.3e} → {:>9.3e}  est {:>9.3e}  {}",
            e.step,
            e.scale,
            r.steps,
            r.initial_max_overlap_ratio,
            r.max_overlap_ratio,
            r.estimated_max_overlap_ratio,
            // no overlap left at all: the ratio is undefined, say so instead of printing NaN
            if r.max_overlap_ratio > 0.0 {
                format!("×{:.3}", r.estimated_max_overlap_ratio / r.max_overlap_ratio)
            } else {
                "(no overlap)".to_string()
            }
        );
    }
    let _ = writeln!(o, "\ngrouping searches:");
    o.push_str(&search_table(&s.searches));
    let _ = writeln!(o, "\ncontacts:");
    for (t, c) in &s.contacts_per_type {
        let _ = writeln!(o, "  {:<18} {:>7}", serde_json::to_string(t).unwrap_or_default().trim_matches('"'), c);
    }
    o
}

/// The search table.
pub fn search_table(r: &[SearchReport]) -> String {
    let mut o = String::new();
    let _ = writeln!(
        o,
        "  {:<9} {:>8} {:>8} {:>16} {:>11} {:>9} {:>7}",
        "method", "balls", "pebbles", "steps", "seconds", "ran on", "agrees"
    );
    for s in r {
        let seconds = s.seconds.map_or_else(|| "(timings)".to_string(), |t| format!("{t:.5}"));
        let _ = writeln!(
            o,
            "  {:<9} {:>8} {:>8} {:>16} {:>11} {:>9} {:>7}",
            s.method, s.balls, s.pebbles, s.steps, seconds, s.balls_run, s.agrees
        );
    }
    o
}

fn clump_colour(c: u32) -> String {
    // earthy palette, spread by a multiplicative hash of the id
    const PAL: [(u8, u8, u8); 10] = [
        (196, 160, 110),
        (170, 130, 90),
        (210, 180, 140),
        (150, 120, 95),
        (185, 150, 120),
        (205, 133, 63),
        (160, 150, 130),
        (222, 196, 160),
        (139, 115, 85),
        (180, 170, 150),
    ];
    let (r, g, b) = PAL[(c.wrapping_mul(2_654_435_761) >> 28) as usize % PAL.len()];
    format!("rgb({r},{g},{b})")
}

/// An SVG picture: left, the clumps (pebbles) after the expansion in the container; right, the
/// HCP balls by phase (aggregate coloured per clump, mastic dark grey, rubber black, voids white).
pub fn svg_picture(s: &Specimen) -> String {
    let d = s.params.diameter_m;
    let px = 500.0;
    let k = px / d;
    let mut o = String::new();
    let _ = write!(
        o,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{}" height="{}" viewBox="0 0 {} {}">"#,
        2.0 * px + 60.0,
        px + 60.0,
        2.0 * px + 60.0,
        px + 60.0
    );
    let _ = write!(o, r#"<rect width="100%" height="100%" fill="white"/>"#);
    let y = |v: f64| 30.0 + px - v * k;
    // panel 1: clumps
    let _ = write!(
        o,
        r#"<text x="20" y="20" font-family="sans-serif" font-size="14">{} clumps after expansion</text>"#,
        s.params.mix.name
    );
    let _ = write!(
        o,
        r#"<circle cx="{:.2}" cy="{:.2}" r="{:.2}" fill="rgb(245,245,240)" stroke="black"/>"#,
        20.0 + 0.5 * px,
        y(0.5 * d),
        0.5 * px
    );
    for (ci, c) in s.clumps.iter().enumerate() {
        let col = clump_colour(ci as u32);
        for q in 0..c.pebbles.len() {
            let p = c.world_pebble(q, 1.0);
            let _ =
                write!(o, r#"<circle cx="{:.2}" cy="{:.2}" r="{:.2}" fill="{col}"/>"#, 20.0 + p.x * k, y(p.y), p.r * k);
        }
    }
    // panel 2: balls
    let x0 = 40.0 + px;
    let _ = write!(
        o,
        r#"<text x="{}" y="20" font-family="sans-serif" font-size="14">HCP balls: aggregate (per clump), mastic, rubber (black), voids (white)</text>"#,
        x0
    );
    let r = s.lattice.radius_m * k;
    for b in 0..s.lattice.x_m.len() {
        let fill = match s.phase[b] {
            Phase::Aggregate => clump_colour(s.clump_of_ball[b]),
            Phase::Mastic => "rgb(70,70,70)".to_string(),
            Phase::Rubber => "rgb(0,0,0)".to_string(),
            Phase::Void => "rgb(255,255,255)".to_string(),
        };
        let _ = write!(
            o,
            r#"<circle cx="{:.2}" cy="{:.2}" r="{:.2}" fill="{fill}"/>"#,
            x0 + s.lattice.x_m[b] * k,
            y(s.lattice.y_m[b]),
            r
        );
    }
    let _ = write!(
        o,
        r#"<circle cx="{:.2}" cy="{:.2}" r="{:.2}" fill="none" stroke="black"/>"#,
        x0 + 0.5 * px,
        y(0.5 * d),
        0.5 * px
    );
    o.push_str("</svg>\n");
    o
}
