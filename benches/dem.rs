//! Criterion benches: the DEM step on a 100,000-ball bonded HCP lattice (normal + shear springs
//! with rotation), single-threaded. Throughput is reported in balls (ball-steps per second).
use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use hcpdem::dynamics::bench::lattice_simulation;

fn bench_step(c: &mut Criterion) {
    let mut sim = lattice_simulation(100_000).expect("bench lattice");
    let mut group = c.benchmark_group("dem");
    group.throughput(Throughput::Elements(sim.ball_count() as u64));
    group.sample_size(20);
    group.bench_function("step_hcp_bonded_100k", |b| b.iter(|| sim.step().expect("stable")));
    group.finish();
}

criterion_group!(benches, bench_step);
criterion_main!(benches);
