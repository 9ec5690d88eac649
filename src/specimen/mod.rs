//! Virtual asphalt specimens (issue 3): aggregate templates, gradation, placement, expansion, HCP fill, grouping, phases.
