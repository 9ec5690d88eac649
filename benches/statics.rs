//! Criterion benches of the static oracle vs lattice size: assembly (`statics::assemble`), sparse
//! Cholesky factorisation (`statics::factor`) and the whole solve (`statics::solve`: assembly,
//! factorisation, triangular solves, contact forces and residual), on confined HCP boxes with
//! ks = kn (3 DOFs per ball). Short runs:
//! `cargo bench --bench statics -- --warm-up-time 1 --measurement-time 3`.
use std::hint::black_box;

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use hcpdem::contact::ContactLaw;
use hcpdem::lattice::{BoxLattice, LatticeKind};
use hcpdem::model::Model;
use hcpdem::statics::{self, RotationDofs};

const SIZES: [(u32, u32); 4] = [(20, 40), (60, 120), (100, 200), (200, 400)];

fn model(columns: u32, rows: u32) -> (Model, Vec<[f64; 2]>) {
    let lattice = BoxLattice::new(LatticeKind::Hcp, columns, rows, 0.01).expect("lattice");
    let law = ContactLaw { kn_n_per_m: 1e5, ks_n_per_m: 1e5, friction: 0.5, bond: None };
    let model = Model::from_box_lattice(&lattice, law, 1e5, 1.0).expect("model");
    let disp = vec![[0.0, 0.0], [0.0, -1e-4 * lattice.height_m], [0.0, 0.0], [0.0, 0.0]];
    (model, disp)
}

fn bench_statics(c: &mut Criterion) {
    let mut group = c.benchmark_group("static_hcp_ks_eq_kn");
    for (columns, rows) in SIZES {
        let (m, disp) = model(columns, rows);
        let label = format!("{columns}x{rows}");
        if columns >= 100 {
            group.sample_size(10);
        } else {
            group.sample_size(20);
        }
        group.bench_with_input(BenchmarkId::new("assemble", &label), &(), |b, _| {
            b.iter(|| statics::assemble(black_box(&m), &disp, RotationDofs::Auto, &[]).expect("assemble"))
        });
        let asm = statics::assemble(&m, &disp, RotationDofs::Auto, &[]).expect("assemble");
        group.bench_with_input(BenchmarkId::new("factor", &label), &(), |b, _| {
            b.iter(|| statics::factor(black_box(&asm)).expect("factor"))
        });
        group.bench_with_input(BenchmarkId::new("solve", &label), &(), |b, _| {
            b.iter(|| statics::solve(black_box(&m), &disp, RotationDofs::Auto, &[]).expect("solve"))
        });
    }
    group.finish();
}

criterion_group!(benches, bench_statics);
criterion_main!(benches);
