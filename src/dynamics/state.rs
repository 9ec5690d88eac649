//! Ball state as a structure of arrays: what the hot loop streams through.

use serde::Serialize;

use crate::model::Model;

/// Constant per-ball properties.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Bodies {
    /// Radius, m.
    pub radius_m: Vec<f64>,
    /// Mass `m = ρ·π·R²·t`, kg.
    pub mass_kg: Vec<f64>,
    /// `1/m`, 1/kg.
    pub inv_mass: Vec<f64>,
    /// Rotational inertia of a disc `½·m·R²`, kg·m².
    pub inertia_kg_m2: Vec<f64>,
    /// `1/I`.
    pub inv_inertia: Vec<f64>,
    /// Group id (for the laws of contacts that form during a run).
    pub group: Vec<u32>,
}

impl Bodies {
    /// Discs of the model's thickness with the density of their group,
    /// `density_kg_per_m3[group]`, kg/m³.
    pub fn from_model(model: &Model, density_kg_per_m3: &[f64]) -> Self {
        let t = model.thickness_m;
        let radius_m = model.balls.radius_m.clone();
        let mass_kg: Vec<f64> = radius_m
            .iter()
            .zip(&model.balls.group)
            .map(|(r, &g)| density_kg_per_m3[g as usize] * std::f64::consts::PI * r * r * t)
            .collect();
        let inertia_kg_m2: Vec<f64> = mass_kg.iter().zip(&radius_m).map(|(m, r)| 0.5 * m * r * r).collect();
        Bodies {
            inv_mass: mass_kg.iter().map(|m| 1.0 / m).collect(),
            inv_inertia: inertia_kg_m2.iter().map(|i| 1.0 / i).collect(),
            mass_kg,
            inertia_kg_m2,
            radius_m,
            group: model.balls.group.clone(),
        }
    }
    /// The same bodies with ball `k` taken from `order[k]`.
    pub(crate) fn permuted(&self, order: &[u32]) -> Self {
        Bodies {
            radius_m: permute(&self.radius_m, order),
            mass_kg: permute(&self.mass_kg, order),
            inv_mass: permute(&self.inv_mass, order),
            inertia_kg_m2: permute(&self.inertia_kg_m2, order),
            inv_inertia: permute(&self.inv_inertia, order),
            group: permute(&self.group, order),
        }
    }
    /// Number of balls.
    pub fn len(&self) -> usize {
        self.radius_m.len()
    }
    /// True when there are no balls.
    pub fn is_empty(&self) -> bool {
        self.radius_m.is_empty()
    }
}

/// Kinematic state. Positions are at step `n`; velocities at `n − ½` before a step's integration
/// and at `n + ½` after it (PFC's staggered central difference). The force arrays are the step's
/// accumulators: zero between steps, the wall forces and then the contact forces during one.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct State {
    /// Centre x, m.
    pub x_m: Vec<f64>,
    /// Centre y, m.
    pub y_m: Vec<f64>,
    /// Velocity x, m/s.
    pub vx_m_per_s: Vec<f64>,
    /// Velocity y, m/s.
    pub vy_m_per_s: Vec<f64>,
    /// Angular velocity, rad/s (anticlockwise positive).
    pub omega_rad_per_s: Vec<f64>,
    /// Accumulated rotation, rad.
    pub rotation_rad: Vec<f64>,
    /// Force x accumulated on each ball during a step, N (before damping; zero between steps).
    pub fx_n: Vec<f64>,
    /// Force y, N.
    pub fy_n: Vec<f64>,
    /// Moment, N·m.
    pub moment_n_m: Vec<f64>,
}

impl State {
    /// At rest at the model's positions.
    pub fn at_rest(model: &Model) -> Self {
        let n = model.balls.len();
        State {
            x_m: model.balls.x_m.clone(),
            y_m: model.balls.y_m.clone(),
            vx_m_per_s: vec![0.0; n],
            vy_m_per_s: vec![0.0; n],
            omega_rad_per_s: vec![0.0; n],
            rotation_rad: vec![0.0; n],
            fx_n: vec![0.0; n],
            fy_n: vec![0.0; n],
            moment_n_m: vec![0.0; n],
        }
    }

    /// The same state with ball `k` taken from `order[k]`.
    pub(crate) fn permuted(&self, order: &[u32]) -> Self {
        State {
            x_m: permute(&self.x_m, order),
            y_m: permute(&self.y_m, order),
            vx_m_per_s: permute(&self.vx_m_per_s, order),
            vy_m_per_s: permute(&self.vy_m_per_s, order),
            omega_rad_per_s: permute(&self.omega_rad_per_s, order),
            rotation_rad: permute(&self.rotation_rad, order),
            fx_n: permute(&self.fx_n, order),
            fy_n: permute(&self.fy_n, order),
            moment_n_m: permute(&self.moment_n_m, order),
        }
    }
}

fn permute<T: Copy>(v: &[T], order: &[u32]) -> Vec<T> {
    order.iter().map(|&k| v[k as usize]).collect()
}
