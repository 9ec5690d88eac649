//! Pebble penalty: the frictionless contact of the rigid-clump relaxation
//! (`specimen::clump_dem`), between pebbles of different clumps and between a pebble and the
//! circular container. Pebbles are circles `[x, y, r]` (m). Signs: [module docs](super).
//!
//! - pebble–pebble: overlap `δ = R_a + R_b − d ≥ 0`, magnitude `F = k_n·δ`, pushing the pebbles
//!   apart along `n` (from `a` to `b`): the force on `a` is `−F·n`, on `b` `+F·n`;
//! - pebble–container (a rigid circle of radius `R_c` about `c`): overlap `δ = |x − c| + R − R_c`,
//!   `F = k_wall·δ`, pushing the pebble back towards the centre.
//!
//! Penalty magnitudes are compression-positive (they only push); the module's tension-positive
//! contact force would be `−F`.

/// A pressed pebble contact.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PebblePush {
    /// Overlap `δ`, m (> 0).
    pub overlap_m: f64,
    /// Magnitude of the push `k·δ`, N (> 0).
    pub force_n: f64,
    /// Force on the first pebble (`a`, or the pebble against the container), N.
    pub on_first_n: [f64; 2],
}

/// Penalty contact of pebbles `a` and `b` (`[x, y, r]`), stiffness `kn_n_per_m`; `None` when they
/// do not overlap (`d ≥ R_a + R_b`). Coincident centres push along `+x`.
#[inline]
pub fn pebble_pair(a: [f64; 3], b: [f64; 3], kn_n_per_m: f64) -> Option<PebblePush> {
    let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
    let d2 = dx * dx + dy * dy;
    let rs = a[2] + b[2];
    if d2 >= rs * rs {
        return None;
    }
    let d = d2.sqrt();
    let overlap = rs - d;
    let (nx, ny) = if d > 0.0 { (dx / d, dy / d) } else { (1.0, 0.0) };
    let fmag = kn_n_per_m * overlap;
    Some(PebblePush { overlap_m: overlap, force_n: fmag, on_first_n: [-fmag * nx, -fmag * ny] })
}

/// Penalty contact of pebble `q` (`[x, y, r]`) with the container circle of radius `radius_m`
/// about `centre_m`, stiffness `kn_n_per_m`; `None` when the pebble is inside (or at the centre).
#[inline]
pub fn pebble_container(q: [f64; 3], centre_m: [f64; 2], radius_m: f64, kn_n_per_m: f64) -> Option<PebblePush> {
    let (dx, dy) = (q[0] - centre_m[0], q[1] - centre_m[1]);
    let d = (dx * dx + dy * dy).sqrt();
    let overlap = d + q[2] - radius_m;
    if !(overlap > 0.0 && d > 0.0) {
        return None;
    }
    let fmag = kn_n_per_m * overlap;
    Some(PebblePush { overlap_m: overlap, force_n: fmag, on_first_n: [-fmag * dx / d, -fmag * dy / d] })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pair_pushes_apart() {
        // centres 1.5 apart, radii 1: overlap 0.5, F = 2·0.5 = 1 N, on a towards −x
        let p = pebble_pair([0.0, 0.0, 1.0], [1.5, 0.0, 1.0], 2.0).unwrap();
        assert_eq!((p.overlap_m, p.force_n, p.on_first_n), (0.5, 1.0, [-1.0, -0.0]));
        assert!(pebble_pair([0.0, 0.0, 1.0], [2.0, 0.0, 1.0], 2.0).is_none());
    }

    #[test]
    fn container_pushes_inwards() {
        // pebble at (0, 4.5), r = 1, in a container of radius 5: overlap 0.5, pushed to −y
        let p = pebble_container([0.0, 4.5, 1.0], [0.0, 0.0], 5.0, 2.0).unwrap();
        assert_eq!((p.overlap_m, p.force_n, p.on_first_n), (0.5, 1.0, [-0.0, -1.0]));
        assert!(pebble_container([0.0, 3.0, 1.0], [0.0, 0.0], 5.0, 2.0).is_none());
    }
}
