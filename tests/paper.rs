//! Integration tests: the paper's Section 4 table (statistics, read-back of runs, the Fig. 15c
//! bands), the exact calibration in the IDT's model, and the IDT trade-off sweep's rows. Every run
//! is tiny (R = 2 mm, 493 balls for Mix 1, 0.2 mm of strip travel: well under a second each); the
//! real runs are the commands `hcpdem idt --paper` and `hcpdem tradeoff --idt`.

use hcpdem::calibrate::{self, Flavour, Macro, Plane};
use hcpdem::lab::{self, IdtTradeoffPoint, IdtTradeoffRow, MeanSd, PaperRun};
use hcpdem::lattice::LatticeKind;
use hcpdem::scene::{IdtDemSpec, IdtScene, IdtSpec, SpecimenSpec};
use hcpdem::specimen::Calibration;

/// Mix 1 at R = 2 mm, the paper's strips and rate, 0.2 mm of strip travel (also the campaign
/// tests' conditions, tests/campaign.rs).
pub(crate) fn tiny_scene() -> IdtScene {
    IdtScene {
        name: None,
        specimen: SpecimenSpec { ball_radius_m: Some(2e-3), ..Default::default() },
        idt: IdtSpec { max_displacement_m: Some(2e-4), ..Default::default() },
        dem: IdtDemSpec::default(),
        check: Default::default(),
    }
}

fn curve_csv(run: &lab::IdtRun) -> String {
    let mut s = String::from(lab::CurvePoint::CSV_HEADER);
    for p in &run.curve {
        s.push('\n');
        s.push_str(&p.csv_row());
    }
    s
}

/// Two tiny runs (seeds 7 and 8): the table's mean is their mean, its sd `|a − b|/√2`, its errors
/// against the paper's Mix 1 peaks (6.25 kN lab, 6.21 kN DEM) follow, and S_t is `2P/(πDt)`; a
/// run read back from its output set is the same run, and another test's output set is refused.
#[test]
fn paper_table_statistics_on_two_tiny_runs() {
    let tests = lab::paper_tests(&tiny_scene(), &[Calibration::Table2], &[1], &[7, 8]).unwrap();
    assert_eq!(tests.len(), 2);
    let mut runs = Vec::new();
    let mut idt_runs = Vec::new();
    for (c, mix, test) in &tests {
        let (run, row) = lab::run_paper_test(*c, *mix, test, &mut lab::Quiet).unwrap();
        assert_eq!(row.peak_force_n, run.summary.peak_force_n);
        runs.push(row);
        idt_runs.push(run);
    }
    let (a, b) = (runs[0].peak_force_n, runs[1].peak_force_n);
    assert!(a > 0.0 && b > 0.0 && a != b, "two seeds, two specimens: {a} {b}");
    let stats = lab::paper_table(&runs).unwrap();
    assert_eq!(stats.len(), 1);
    let s = &stats[0];
    assert_eq!((s.mix, s.calibration, s.seeds.clone()), (1, Calibration::Table2, vec![7, 8]));
    // 1e-15: one rounding of a sum and a division
    let rel = |x: f64, y: f64| (x / y - 1.0).abs();
    assert!(rel(s.peak_force_n.mean, 0.5 * (a + b)) < 1e-15);
    assert!(rel(s.peak_force_n.sd, (a - b).abs() / 2f64.sqrt()) < 1e-12);
    assert!((s.error_vs_lab - (0.5 * (a + b) / 6250.0 - 1.0)).abs() < 1e-12);
    assert!((s.error_vs_paper_dem - (0.5 * (a + b) / 6210.0 - 1.0)).abs() < 1e-12);
    assert_eq!(s.peak_over_mix1, Some(1.0));
    let st = 2.0 * a / (std::f64::consts::PI * 0.1 * 0.063);
    assert!(rel(runs[0].indirect_tensile_strength_pa, st) < 1e-12);
    assert!(rel(lab::paper_st_pa(6250.0), 2.0 * 6250.0 / (std::f64::consts::PI * 0.1 * 0.063)) < 1e-15);
    // a mix the paper does not have is refused, naming the field
    let mut odd = runs[0].clone();
    odd.mix = 4;
    assert!(lab::paper_table(&[odd]).unwrap_err().to_string().contains("mix"));

    // the bands: both runs reach every grid point up to 0.2 mm; the mean at a point is the mean of
    // the two curves there (both sampled every 1 µm: the grid points are samples, no interpolation
    // error beyond the 9 digits of the CSV form not used here)
    let bands = lab::curve_bands(&runs, 2e-5).unwrap();
    assert_eq!(bands.len(), 1);
    let band = &bands[0];
    assert_eq!(band.runs, 2);
    assert!(band.displacement_m.len() >= 10 && band.count[..10].iter().all(|&c| c == 2));
    let svg = hcpdem::report::paper_curves_svg(&bands, &runs).unwrap();
    assert!(svg.starts_with("<svg") && svg.contains("<polygon") && svg.contains("Mix 1 lab peak 6.25 kN"));
    let text = hcpdem::report::paper_text(&stats, None);
    assert!(text.contains("table2") && text.contains("6.25"), "{text}");

    // read back from the output set of the first run
    let summary = serde_json::to_string_pretty(&idt_runs[0].summary).unwrap();
    let back =
        PaperRun::from_output_set(Calibration::Table2, 1, &tests[0].2, &summary, &curve_csv(&idt_runs[0])).unwrap();
    // JSON text and back: within 2 ulps (serde_json's parse of the shortest form)
    assert!(rel(back.peak_force_n, a) < 5e-16 && back.steps == runs[0].steps && back.seed == 7);
    assert_eq!(back.curve.len(), runs[0].curve.len());
    // the CSV keeps 9 significant digits
    let last = (back.curve.last().unwrap(), runs[0].curve.last().unwrap());
    assert!(rel(last.0[1], last.1[1]) < 1e-8);
    let e = PaperRun::from_output_set(Calibration::Table2, 1, &tests[1].2, &summary, &curve_csv(&idt_runs[0]))
        .unwrap_err()
        .to_string();
    assert!(e.contains("seed"), "{e}");
}

/// The exact calibration reaches the IDT's model: the aggregate law is `calibrate`'s exact
/// plane-stress flavour of Table 2's aggregate (E = 20 GPa, ν = 0.2, σ = 15.27 MPa, τ = 30.54 MPa,
/// μ = 1.07 at this R and t), the mastic's is the same at ν = 1/3 (its 0.5 clamped), and the
/// Table 2 option leaves the model as it was.
#[test]
fn exact_calibration_laws_in_the_idt_model() {
    let tests = lab::paper_tests(&tiny_scene(), &[Calibration::Table2, Calibration::Exact], &[1], &[7]).unwrap();
    let (r, t) = (2e-3, 0.063);
    let micro = |young_pa, poisson, sigma, tau, friction| {
        let m = Macro {
            young_pa,
            poisson,
            tensile_strength_pa: sigma,
            shear_strength_pa: tau,
            friction,
            radius_m: r,
            thickness_m: t,
        };
        calibrate::calibrate(LatticeKind::Hcp, &m, Flavour::Exact { plane: Plane::Stress }).unwrap()
    };
    let agg = micro(20e9, 0.2, 15.27e6, 30.54e6, 1.07);
    let mas = micro(300e6, 1.0 / 3.0, 7.04e6, 13.45e6, 0.58);
    let exact = tests[1].2.setup(|_| {}).unwrap();
    let laws = &exact.model.laws;
    // the model's law order: aggregate, mastic, interface, rubber, rubber–mastic, rubber–aggregate
    for (law, m) in [(&laws[0], &agg), (&laws[1], &mas)] {
        let b = law.bond.unwrap();
        assert_eq!(
            (law.kn_n_per_m, law.ks_n_per_m, b.tensile_n, b.shear_n),
            (m.kn_n_per_m, m.ks_n_per_m, m.tensile_n, m.shear_n)
        );
    }
    assert_eq!(laws[1].ks_n_per_m, 0.0);
    let table2 = tests[0].2.setup(|_| {}).unwrap();
    let printed = hcpdem::specimen::phase_laws(
        r,
        t,
        calibrate::InterfaceRule::Table2Harmonic,
        &hcpdem::specimen::RubberProps::default(),
    )
    .unwrap();
    assert_eq!(table2.model.laws[0], printed.aggregate);
    assert_eq!(table2.model.laws[2], printed.interface);
    // the specimens are the same balls and phases: only the laws differ
    assert_eq!(table2.model.balls, exact.model.balls);
}

/// The trade-off rows: one per point, the CSV has as many columns as its header, the slowest rate
/// is its own reference, a rate above the quasi-static limit (500 mm/s: v/c = 1.8e-3 > 1e-3) runs
/// and is flagged; a point repeated in another group is not run twice. The full grid spans the
/// asked ranges.
#[test]
fn idt_tradeoff_rows_and_grid() {
    let p = |varied: &str, rate: f64, alpha: f64| IdtTradeoffPoint {
        varied: varied.into(),
        mix: 1,
        seed: 7,
        ball_radius_m: 2e-3,
        rate_mm_per_s: rate,
        local_damping: alpha,
    };
    let points = [p("rate", 50.0, 0.7), p("rate", 500.0, 0.7), p("damping", 50.0, 0.7)];
    let mut ran = 0;
    let rows = lab::idt_tradeoff(&tiny_scene(), &points, &mut |_| ran += 1).unwrap();
    assert_eq!((rows.len(), ran), (3, 2));
    let columns = IdtTradeoffRow::CSV_HEADER.split(',').count();
    for r in &rows {
        assert_eq!(r.csv_row().split(',').count(), columns, "{}", r.csv_row());
        assert!(r.peak_force_n > 0.0 && r.steps > 0 && r.balls == 493);
    }
    assert_eq!((rows[0].peak_vs_reference, rows[0].reference.as_str()), (0.0, "rate 50 mm/s"));
    assert!(rows[0].quasi_static && !rows[1].quasi_static && rows[1].rate_over_wave_speed > 1e-3);
    assert!((rows[1].peak_vs_reference - (rows[1].peak_force_n / rows[0].peak_force_n - 1.0)).abs() < 1e-15);
    assert_eq!(rows[2].peak_force_n, rows[0].peak_force_n);
    assert!(hcpdem::report::idt_tradeoff_svg(&rows).unwrap().starts_with("<svg"));

    let grid = lab::idt_tradeoff_grid(false);
    let of = |k: &'static str| grid.iter().filter(move |g| g.varied == k);
    let mut rates: Vec<f64> = of("rate").map(|g| g.rate_mm_per_s).collect();
    rates.sort_by(f64::total_cmp);
    rates.dedup();
    assert!(rates.len() >= 5 && rates[0] <= 0.5 && *rates.last().unwrap() >= 500.0, "{rates:?}");
    let mut radii: Vec<f64> = of("radius").map(|g| g.ball_radius_m).collect();
    radii.sort_by(f64::total_cmp);
    radii.dedup();
    assert!(radii.len() >= 3 && radii[0] <= 0.476e-3 * (1.0 + 1e-12));
    assert!(of("damping").count() >= 3 && of("seed").count() >= 3);
    let floor = lab::seed_noise_floor(&rows);
    assert!(floor.is_empty(), "no seed rows here");
    let s = MeanSd::of(&[1.0, 3.0]);
    assert_eq!((s.mean, s.n), (2.0, 2));
}
