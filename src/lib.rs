//! # hcpdem
//!
//! A reference implementation of two-dimensional discrete element models of granular materials on
//! the hexagonal close-packed (triangular) ball lattice, after Zhou et al., *Materials* 2023, 16,
//! 3073: the paper's micro-parameter equations and the exact lattice theory they should agree with
//! ([`theory`], [`calibrate`]), regular lattices ([`lattice`]), the model both solvers consume
//! ([`model`], [`contact`]), two oracles ([`statics`], [`dynamics`]) run through one executor
//! interface ([`exec`]), experiments ([`lab`])
//! described by scene files ([`scene`]), asphalt specimens ([`specimen`]), reported by
//! [`report`]; golden curves and their review diffs ([`golden`]); and the oracle for other implementations ([`conformance`] for a Rust crate's
//! `cargo test`, [`cases`] for any language, [`export`] for LAMMPS).
//!
//! Every claim of the paper and its status is in `spec/equations.md`.
//!
//! # Two oracles
//! Both solve the same [`Model`](model::Model) — balls, contacts with their law
//! $(k_n, k_s, \mu)$ and bond strengths $(T_f, S_f)$, walls and their springs, supports — and
//! return the same [`Measurements`](lab::Measurements), so a disagreement between them is physics
//! (nonlinearity, inertia, breakage), never bookkeeping:
//! - the **static oracle** ([`statics`]): the linear small-strain stiffness $K u = f$ of the
//!   lattice — every contact a normal spring on $\delta_n = (u_j - u_i)\cdot n$ and a shear
//!   spring on $\delta_s = (u_j - u_i)\cdot t - (R_i\omega_i + R_j\omega_j)$ — factored by a
//!   sparse Cholesky: exact for its model up to rounding. Its sequentially linear path
//!   ([`statics::sequentially_linear`]) follows a bonded model with unilateral contacts through
//!   its bond breaks, rate-free.
//! - the **explicit DEM** ([`dynamics`]): PFC's linear contact-bond law integrated in time with
//!   local damping — geometrically nonlinear, rate-dependent, breaking bonds as they reach a
//!   strength.
//!
//! The twin checks hold them to each other ([`lab::twin_check`]: 0.1 % on every spec scene;
//! [`lab::idt_twin`]: 0.5 % stiffness and 1 % first break on an IDT), and both are checked against
//! closed forms: the paper's Eq. (17), $E = \frac{3\sqrt3}{4}k_n + \frac{\sqrt3}{4}k_s$ (per unit
//! thickness), is the infinite HCP lattice's constrained modulus, which a finite confined box
//! approaches from below as it grows ([`theory::eq17_hcp_bonded_modulus_pa`]).
//!
//! # The experiment core
//! An experiment ([`lab::BoxTest`], [`lab::IdtTest`]) builds a [`Model`](model::Model) and a
//! [`Protocol`](exec::Protocol) — one [`Drive`](exec::Drive) per wall, a
//! [`LoadGauge`](exec::LoadGauge), a [`Termination`](exec::Termination) —; an
//! [`Executor`](exec::Executor) runs it ([`exec::LinearStatic`], [`exec::SequentiallyLinear`],
//! [`exec::Dem`]); reports read the experiment, the model and the
//! [`Measurements`](exec::Measurements). The paper's Sec. 2.2.3 box, both ways:
//!
//! ```
//! use hcpdem::exec::{Dem, Executor, LinearStatic};
//! use hcpdem::lab::{self, BoxTest};
//! use hcpdem::scene::Scene;
//!
//! let scene = Scene::from_toml(
//!     "[lattice]\nkind = \"hcp\"\ncolumns = 5\nrows = 10\nradius_m = 0.01\n\
//!      [contacts]\nkn_n_per_m = 1.0e5\nks_n_per_m = 1.0e5\n\
//!      [load]\nkind = \"confined_compression\"\nstrain = 1.0e-4\n",
//! )?;
//! let test = BoxTest::from_scene(&scene);
//! let (lattice, model) = test.build()?; // 50 balls, 4 walls, bonded contacts
//! let static_protocol = test.static_protocol(&lattice, &model);
//! let linear = LinearStatic::default().run(&model, &static_protocol, &mut lab::Quiet)?;
//! let dem_protocol = test.dem_protocol(&lattice, &model)?; // the same wall displacement, ramped in time
//! let dem = Dem::new(test.dem.solver()).run(&model, &dem_protocol, &mut lab::Quiet)?;
//!
//! // the twins agree
//! assert!(dem.converged());
//! assert!((dem.load_n / linear.load_n - 1.0).abs() < lab::TWIN_TOLERANCE);
//! // the 5 × 10 box is much softer than the infinite lattice (1.116e5 Pa against 1.732e5 Pa)
//! let modulus = linear.load_n / (lattice.width_m * model.thickness_m) / test.strain;
//! let infinite = test.theory().exact_constrained_modulus_pa;
//! assert!((0.6..0.7).contains(&(modulus / infinite)));
//! # Ok::<(), hcpdem::Error>(())
//! ```
//!
//! # The oracle for other implementations
//! [`conformance`]: implement [`exec::Executor`] and
//! [`conformance_tests!`] runs the suite (every spec scene, the bond tests, generated extremes, the
//! model vectors of `spec/cases.json`, an IDT) as `#[test]`s of your crate. `examples/` holds the
//! three uses: `oracle_in_a_test.rs` (an independent solver that passes and its wrong variants
//! that fail), `golden_diff.rs` (reviewing a change to the golden numbers) and
//! `search_benchmark.rs` (the grouping searches at the paper's scale).
//!
//! Math in these docs is KaTeX: `RUSTDOCFLAGS="--html-in-header katex-header.html" cargo doc
//! --no-deps` renders it locally (docs.rs does it by `[package.metadata.docs.rs]`).
#![warn(missing_docs)]

pub mod budget;
pub mod calibrate;
pub mod campaign;
pub mod cases;
pub mod conformance;
pub mod contact;
pub mod dynamics;
pub mod error;
pub mod exec;
pub mod export;
pub mod fsio;
pub mod golden;
pub mod grade;
pub mod lab;
pub mod lattice;
pub mod model;
pub mod portable;
pub mod report;
pub mod scene;
pub mod specimen;
pub mod statics;
pub mod theory;

pub use error::{Error, Result};
