//! Integration tests: virtual asphalt specimens (issue 3).

use hcpdem::lattice::{DiscLattice, LatticeKind};
use hcpdem::specimen::{
    self, MASTIC, Mix, Pebble, PebbleSpec, Phase, SpecimenParams, TemplateDb, group_lattice, group_naive,
    group_narrowed, world_pebbles,
};
use proptest::prelude::*;
use rand::{RngExt, SeedableRng};

/// Random clumps (placement only, no expansion: the searches do not care about overlaps) of
/// `mix` at `scale` in a 100 mm disc, with `pebbles` per clump.
fn random_pebbles(seed: u64, mix: u32, scale: f64, pebbles: u32) -> (Vec<Pebble>, Vec<u32>) {
    let params = SpecimenParams::table1(mix, seed).unwrap();
    let db = TemplateDb::shipped().unwrap();
    let dec = specimen::decompose_all(&db, &PebbleSpec { max_pebbles: pebbles, ..PebbleSpec::default() }).unwrap();
    let areas: Vec<f64> = db.templates.iter().map(|t| t.area).collect();
    let area = std::f64::consts::PI * 0.05f64.powi(2);
    let plan =
        specimen::plan_clumps(&params.mix, &params.volumetrics, 2.36, area, &areas, &mut specimen::stream(seed, 0))
            .unwrap();
    let peb: Vec<Vec<Pebble>> = dec.iter().map(|d| d.pebbles.clone()).collect();
    let clumps =
        specimen::place(&plan, &db, &peb, scale, [0.05, 0.05], 0.05, 20_000, &mut specimen::stream(seed, 1)).unwrap();
    world_pebbles(&clumps)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(12))]
    /// The three searches give identical groupings on random specimens, over ball sizes from
    /// coarse (R = 1.5 mm, pebbles ≪ balls) to fine (R = 0.15 mm), with random extra pebbles that
    /// stick out of the disc, are smaller than a ball, or sit exactly on lattice sites.
    #[test]
    fn the_three_searches_agree(seed in 0u64..1_000_000, mix in 1u32..=3, radius_mm in 0.15f64..1.5, k in 1u32..30) {
        let (mut peb, mut own) = random_pebbles(seed, mix, 0.7, k);
        let lat = DiscLattice::new(LatticeKind::Hcp, radius_mm * 1e-3, [0.05, 0.05], 0.05).unwrap();
        let mut rng = rand_pcg::Pcg64::seed_from_u64(seed);
        let next = own.last().map_or(0, |c| c + 1);
        for e in 0..40u32 {
            let b = rng.random_range(0..lat.x_m.len());
            let (x, y, r) = match e % 4 {
                0 => (lat.x_m[b], lat.y_m[b], 2.0 * lat.radius_m * [1.0, 3f64.sqrt(), 2.0][e as usize % 3]),
                1 => (rng.random_range(-0.01..0.11), rng.random_range(-0.01..0.11), rng.random_range(1e-4..5e-3)),
                2 => (lat.x_m[b] + rng.random_range(-1e-4..1e-4), lat.y_m[b], 0.3 * lat.radius_m),
                _ => (lat.x_m[b], lat.y_m[b], 0.0),
            };
            peb.push(Pebble { x, y, r });
            own.push(next + e / 2);
        }
        let naive = group_naive(&lat, &peb, &own, None);
        let narrowed = group_narrowed(&lat, &peb, &own);
        let fast = group_lattice(&lat, &peb, &own);
        prop_assert_eq!(&naive.clump_of_ball, &narrowed.clump_of_ball);
        prop_assert_eq!(&naive.clump_of_ball, &fast.clump_of_ball);
        prop_assert_eq!(naive.steps, lat.x_m.len() as u64 * peb.len() as u64);
        prop_assert!(fast.steps < narrowed.steps, "{} vs {}", fast.steps, narrowed.steps);
        // some balls are aggregate, most are mastic (coarse content 31–46% at 70% size → ≤ 25%)
        let agg = naive.clump_of_ball.iter().filter(|&&c| c != MASTIC).count();
        prop_assert!(agg > 0 && agg < lat.x_m.len() / 2);
    }
}

fn build(mix: u32, seed: u64) -> specimen::Specimen {
    specimen::build(&SpecimenParams::table1(mix, seed).unwrap(), |_| {}).unwrap()
}

#[test]
fn every_mix_builds_to_spec() {
    for mix in 1..=3 {
        let s = build(mix, 7);
        let n = s.lattice.x_m.len();
        // the expansion ended at full size, below the paper's 0.1% overlap
        let last = s.expansion.last().unwrap();
        assert_eq!(last.scale, 1.0);
        assert!(s.expansion.iter().all(|e| e.relaxation.max_overlap_ratio < 1e-3));
        assert_eq!(s.expansion.len(), 10);
        // every clump inside the container
        for c in &s.clumps {
            for k in 0..c.pebbles.len() {
                let p = c.world_pebble(k, 1.0);
                let d = ((p.x - 0.05).powi(2) + (p.y - 0.05).powi(2)).sqrt();
                assert!(d + p.r <= 0.05 * (1.0 + 1e-3), "pebble outside the container by {:e} m", d + p.r - 0.05);
            }
        }
        // phases in the asked numbers: voids 4% and rubber by volume of all balls (±0.5 ball)
        let count = |p: Phase| s.phase.iter().filter(|&&x| x == p).count() as f64;
        assert!((count(Phase::Void) - 0.04 * n as f64).abs() <= 0.5);
        let rubber = s.params.volumetrics.rubber_volume_fraction(s.params.mix.asphalt_pct) * n as f64;
        assert!((count(Phase::Rubber) - rubber).abs() <= 0.5);
        // aggregate balls cover the coarse area target: ball area fraction vs clump area
        // fraction agree to the boundary-ball error (perimeter·R/area ≈ 10–15% at R = 0.48 mm)
        let target: f64 = s.plan.classes.iter().map(|c| c.achieved_area_m2).sum::<f64>() / s.plan.section_area_m2;
        let got = count(Phase::Aggregate) / n as f64;
        assert!((got / target - 1.0).abs() < 0.15, "mix {mix}: aggregate ball fraction {got} vs clump area {target}");
        // achieved gradation within 1.5% passing of the asked one at every sieve (half a clump
        // per class at most; the largest clump of mix 3 is ~5% of the coarse area)
        for r in &s.gradation {
            assert!((r.achieved_pct - r.asked_pct).abs() < 1.5, "mix {mix}: {r:?}");
        }
        // the model: voids removed, contacts sorted, each with its pair's law
        let m = &s.model;
        assert_eq!(m.balls.len(), n - count(Phase::Void) as usize);
        assert!(m.contacts.windows(2).all(|w| (w[0].i, w[0].j) < (w[1].i, w[1].j)));
        for c in &m.contacts {
            assert_eq!(c.law, m.law_between(m.balls.group[c.i as usize], m.balls.group[c.j as usize]));
        }
        assert!(s.searches.iter().all(|r| r.agrees));
    }
}

#[test]
fn same_seed_same_bits_other_seed_other_specimen() {
    let a = specimen::specimen_json(&build(2, 11));
    let b = specimen::specimen_json(&build(2, 11));
    let c = specimen::specimen_json(&build(2, 12));
    // the data files of an output set: timings split off (they are reported, never used)
    let strip = |mut j: specimen::SpecimenJson| {
        let timings = specimen::split_timings(&mut j);
        assert!(timings.search_seconds.iter().all(|(_, s)| s.is_some_and(|t| t >= 0.0)));
        serde_json::to_string(&j).unwrap() + &specimen::summary_text(&j)
    };
    let (a, b, c) = (strip(a), strip(b), strip(c));
    assert_eq!(a, b);
    assert_ne!(a, c);
}

#[test]
fn svg_has_every_ball_and_pebble() {
    let s = build(3, 5);
    let svg = specimen::svg_picture(&s);
    let circles = svg.matches("<circle").count();
    let pebbles: usize = s.clumps.iter().map(|c| c.pebbles.len()).sum();
    assert_eq!(circles, s.lattice.x_m.len() + pebbles + 2); // + the two container outlines
}

fn build_error(p: &SpecimenParams) -> String {
    match specimen::build(p, |_| {}) {
        Ok(_) => panic!("expected an error"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn bad_input_names_what_to_change() {
    assert!(SpecimenParams::table1(4, 1).unwrap_err().to_string().contains("--mix"));
    // voids + rubber beyond the mastic: mix 1 leaves ~75% mastic; 4% voids and 20% by mass of a
    // light rubber (G = 0.6) ask for 4% + 76%
    let mut p = SpecimenParams::table1(1, 1).unwrap();
    p.volumetrics.rubber_pct = 20.0;
    p.volumetrics.rubber_sg = 0.6;
    let e = build_error(&p);
    assert!(e.contains("air_voids_pct") && e.contains("rubber_pct"), "{e}");
    // a gradation that cannot fit: everything retained on 9.5 mm
    let mix = Mix {
        name: "boulders".into(),
        sieves_mm: vec![19.0, 9.5, 2.36],
        passing_pct: vec![100.0, 0.0, 0.0],
        asphalt_pct: 1.0,
    };
    let mut p = SpecimenParams::with_mix(mix, 1);
    p.placement_tries = 500;
    let e = build_error(&p);
    assert!(e.contains("cannot fit") && e.contains("coarse"), "{e}");
    // a cut-off that is not a sieve
    let mut p = SpecimenParams::table1(1, 1).unwrap();
    p.cutoff_mm = 3.0;
    assert!(build_error(&p).contains("cutoff_mm"));
}

#[test]
fn user_mix_file_round_trips() {
    let dir = std::env::temp_dir().join(format!("hcpdem-mix-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("mix.toml");
    std::fs::write(
        &path,
        "name = \"SMA\"\nsieves_mm = [12.5, 9.5, 4.75, 2.36, 0.075]\npassing_pct = [100, 90, 30, 22, 9]\nasphalt_pct = 6.2\n",
    )
    .unwrap();
    let mix = Mix::from_file(&path).unwrap();
    assert_eq!(mix.passing_pct, vec![100.0, 90.0, 30.0, 22.0, 9.0]);
    std::fs::write(&path, "name = \"bad\"\nsieves_mm = [12.5, 9.5]\npassing_pct = [100, 120]\nasphalt_pct = 6\n")
        .unwrap();
    assert!(Mix::from_file(&path).unwrap_err().to_string().contains("passing_pct[1]"));
}

/// FNV-1a over the bits of everything a specimen decides: clump poses, ball phases and clumps.
fn digest(s: &specimen::Specimen) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    let mut eat = |v: u64| {
        for b in v.to_le_bytes() {
            h = (h ^ b as u64).wrapping_mul(0x0000_0100_0000_01b3);
        }
    };
    for c in &s.clumps {
        eat(c.body.pos_m[0].to_bits());
        eat(c.body.pos_m[1].to_bits());
        eat(c.body.angle_rad.to_bits());
    }
    for (p, c) in s.phase.iter().zip(&s.clump_of_ball) {
        eat(*p as u64);
        eat(*c as u64);
    }
    h
}

/// Golden digest of `hcpdem specimen --mix 1 --seed 7`: any change to the templates, gradation,
/// placement, clump DEM, fill or phases changes it. Review the change, then accept with
/// `HCPDEM_BLESS=1 cargo test --release` (the one accept flow, `tests/accept.rs`).
#[test]
fn golden_digest_of_mix1_seed7() {
    crate::accept::check_digest("specimen/mix1_seed7.digest", digest(&build(1, 7)));
}
