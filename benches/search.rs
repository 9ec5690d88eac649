//! Criterion benches of the grouping searches at the paper's scale (88,489 balls, 142,266
//! pebbles; see `hcpdem::specimen::search_bench`). The naive method (every ball × every pebble,
//! 12.6e9 tests) runs on subsamples of 100, 200 and 400 balls: its cost is exactly
//! balls × pebbles tests, so the time per ball must be the same at every subsample size — compare
//! the three `naive_subsample/*` results (time ∝ balls) before extrapolating to 88,489 balls.
use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use std::hint::black_box;

use hcpdem::specimen::{group_lattice, group_naive, group_narrowed, paper_scale_input};

fn bench_search(c: &mut Criterion) {
    let (lat, pebbles, owner, _) = paper_scale_input(1, 7).expect("paper-scale specimen");
    let mut g = c.benchmark_group("grouping_paper_scale");
    g.sample_size(10);
    g.bench_function("lattice", |b| b.iter(|| black_box(group_lattice(&lat, &pebbles, &owner))));
    g.bench_function("narrowed", |b| b.iter(|| black_box(group_narrowed(&lat, &pebbles, &owner))));
    for m in [100usize, 200, 400] {
        let stride = lat.x_m.len().div_ceil(m);
        let subset: Vec<u32> = (0..lat.x_m.len() as u32).step_by(stride).collect();
        g.bench_with_input(BenchmarkId::new("naive_subsample", subset.len()), &subset, |b, s| {
            b.iter(|| black_box(group_naive(&lat, &pebbles, &owner, Some(s))))
        });
    }
    g.finish();
}

criterion_group!(benches, bench_search);
criterion_main!(benches);
