//! The explicit, deterministic DEM solver (issue 4): PFC-style integration, contact-bond law, local damping, walls.
