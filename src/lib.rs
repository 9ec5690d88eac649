//! # hcpdem
//!
//! A reference implementation of two-dimensional discrete element models of granular materials on
//! the hexagonal close-packed (triangular) ball lattice, after Zhou et al., *Materials* 2023, 16,
//! 3073: the paper's micro-parameter equations and the exact lattice theory they should agree with
//! ([`theory`], [`calibrate`]), regular lattices ([`lattice`]), the model both solvers consume
//! ([`model`], [`contact`]), the static stiffness oracle ([`statics`]) and experiments
//! ([`lab`]) described by scene files ([`scene`]), reported by [`report`]; golden curves and
//! their review diffs in [`golden`].
//!
//! Every claim of the paper and its status is in `spec/equations.md`.
#![warn(missing_docs)]

pub mod budget;
pub mod calibrate;
pub mod cases;
pub mod contact;
pub mod dynamics;
pub mod error;
pub mod export;
pub mod fsio;
pub mod golden;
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
