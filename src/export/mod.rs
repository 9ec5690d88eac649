//! Writers of a [`Model`](crate::model::Model) and its load for other codes, so a user can run a
//! case elsewhere (a cluster, another engine) and check it here: [`lammps`].

pub mod lammps;
