//! Plane-polygon geometry used by the templates: area, centroid, second moment, convex hull,
//! Feret widths, smallest enclosing circle, point-in-polygon and distance to the boundary.

use crate::portable;

/// A point, m (or dimensionless for unit templates).
pub type Point = [f64; 2];

/// Signed area (positive anticlockwise), shoelace formula.
pub fn signed_area(poly: &[Point]) -> f64 {
    let n = poly.len();
    let mut a = 0.0;
    for k in 0..n {
        let (p, q) = (poly[k], poly[(k + 1) % n]);
        a += p[0] * q[1] - q[0] * p[1];
    }
    0.5 * a
}

/// Area centroid of a simple polygon.
pub fn centroid(poly: &[Point]) -> Point {
    let n = poly.len();
    let (mut cx, mut cy, mut a) = (0.0, 0.0, 0.0);
    for k in 0..n {
        let (p, q) = (poly[k], poly[(k + 1) % n]);
        let c = p[0] * q[1] - q[0] * p[1];
        a += c;
        cx += (p[0] + q[0]) * c;
        cy += (p[1] + q[1]) * c;
    }
    [cx / (3.0 * a), cy / (3.0 * a)]
}

/// Polar second moment of area about the origin, `∫(x² + y²) dA` (anticlockwise polygon), m⁴.
pub fn polar_moment_about_origin(poly: &[Point]) -> f64 {
    let n = poly.len();
    let mut j = 0.0;
    for k in 0..n {
        let (p, q) = (poly[k], poly[(k + 1) % n]);
        let c = p[0] * q[1] - q[0] * p[1];
        j += c * (p[0] * p[0] + p[0] * q[0] + q[0] * q[0] + p[1] * p[1] + p[1] * q[1] + q[1] * q[1]);
    }
    j / 12.0
}

/// Perimeter.
pub fn perimeter(poly: &[Point]) -> f64 {
    let n = poly.len();
    (0..n).map(|k| dist(poly[k], poly[(k + 1) % n])).sum()
}

/// Euclidean distance.
pub fn dist(p: Point, q: Point) -> f64 {
    ((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2)).sqrt()
}

fn cross(o: Point, a: Point, b: Point) -> f64 {
    (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])
}

/// Convex hull, anticlockwise (Andrew's monotone chain).
pub fn convex_hull(points: &[Point]) -> Vec<Point> {
    let mut pts = points.to_vec();
    pts.sort_by(|a, b| a[0].total_cmp(&b[0]).then(a[1].total_cmp(&b[1])));
    pts.dedup();
    if pts.len() < 3 {
        return pts;
    }
    let mut hull: Vec<Point> = Vec::with_capacity(2 * pts.len());
    for pass in 0..2 {
        let start = hull.len();
        let iter: Box<dyn Iterator<Item = &Point>> =
            if pass == 0 { Box::new(pts.iter()) } else { Box::new(pts.iter().rev()) };
        for &p in iter {
            while hull.len() >= start + 2 && cross(hull[hull.len() - 2], hull[hull.len() - 1], p) <= 0.0 {
                hull.pop();
            }
            hull.push(p);
        }
        hull.pop();
    }
    hull
}

/// Smallest and largest caliper (Feret) widths of a convex polygon: `(min, max)`.
/// The minimum is attained with a caliper flush with a hull edge; the maximum is the diameter.
pub fn feret_widths(hull: &[Point]) -> (f64, f64) {
    let (min_w, _) = min_caliper(hull);
    let n = hull.len();
    let mut max_w: f64 = 0.0;
    for a in 0..n {
        for b in a + 1..n {
            max_w = max_w.max(dist(hull[a], hull[b]));
        }
    }
    (min_w, max_w)
}

/// Direction (radians) of the minimum caliper width's normal.
pub fn min_width_direction(hull: &[Point]) -> f64 {
    min_caliper(hull).1
}

/// The minimum caliper width of a convex hull (over its edges: the width perpendicular to an
/// edge is the largest distance of a vertex from that edge's line) and the direction of that
/// width's normal (radians); the first edge wins a tie.
fn min_caliper(hull: &[Point]) -> (f64, f64) {
    let n = hull.len();
    let (mut best, mut dir) = (f64::INFINITY, 0.0);
    for k in 0..n {
        let (p, q) = (hull[k], hull[(k + 1) % n]);
        let len = dist(p, q);
        if len == 0.0 {
            continue;
        }
        let w = hull.iter().map(|&r| cross(p, q, r).abs() / len).fold(0.0, f64::max);
        if w < best {
            best = w;
            dir = portable::atan2(q[1] - p[1], q[0] - p[0]) + std::f64::consts::FRAC_PI_2;
        }
    }
    (best, dir)
}

fn circle_two(a: Point, b: Point) -> (Point, f64) {
    let c = [0.5 * (a[0] + b[0]), 0.5 * (a[1] + b[1])];
    (c, dist(a, c))
}

fn circle_three(a: Point, b: Point, c: Point) -> Option<(Point, f64)> {
    let d = 2.0 * (a[0] * (b[1] - c[1]) + b[0] * (c[1] - a[1]) + c[0] * (a[1] - b[1]));
    if d.abs() < 1e-300 {
        return None;
    }
    let (a2, b2, c2) = (a[0] * a[0] + a[1] * a[1], b[0] * b[0] + b[1] * b[1], c[0] * c[0] + c[1] * c[1]);
    let ux = (a2 * (b[1] - c[1]) + b2 * (c[1] - a[1]) + c2 * (a[1] - b[1])) / d;
    let uy = (a2 * (c[0] - b[0]) + b2 * (a[0] - c[0]) + c2 * (b[0] - a[0])) / d;
    let o = [ux, uy];
    Some((o, dist(o, a)))
}

/// Smallest enclosing circle (incremental algorithm, deterministic order; O(n³) worst case, fine
/// for the few hundred points of an outline): `(centre, radius)`.
pub fn enclosing_circle(points: &[Point]) -> (Point, f64) {
    let inside = |c: Point, r: f64, p: Point| dist(c, p) <= r * (1.0 + 1e-12) + 1e-15;
    let mut c = points[0];
    let mut r = 0.0;
    for i in 1..points.len() {
        if inside(c, r, points[i]) {
            continue;
        }
        (c, r) = (points[i], 0.0);
        for j in 0..i {
            if inside(c, r, points[j]) {
                continue;
            }
            (c, r) = circle_two(points[i], points[j]);
            for k in 0..j {
                if !inside(c, r, points[k]) {
                    (c, r) = circle_three(points[i], points[j], points[k]).unwrap_or((c, r));
                }
            }
        }
    }
    (c, r)
}

/// Even–odd point-in-polygon test.
pub fn contains(poly: &[Point], p: Point) -> bool {
    let n = poly.len();
    let mut inside = false;
    let mut j = n - 1;
    for i in 0..n {
        let (a, b) = (poly[i], poly[j]);
        if (a[1] > p[1]) != (b[1] > p[1]) && p[0] < (b[0] - a[0]) * (p[1] - a[1]) / (b[1] - a[1]) + a[0] {
            inside = !inside;
        }
        j = i;
    }
    inside
}

/// Distance from `p` to the segment `ab`.
pub fn segment_distance(p: Point, a: Point, b: Point) -> f64 {
    let (abx, aby) = (b[0] - a[0], b[1] - a[1]);
    let len2 = abx * abx + aby * aby;
    let t = if len2 > 0.0 { (((p[0] - a[0]) * abx + (p[1] - a[1]) * aby) / len2).clamp(0.0, 1.0) } else { 0.0 };
    dist(p, [a[0] + t * abx, a[1] + t * aby])
}

/// Distance from `p` to the polygon's boundary.
pub fn boundary_distance(poly: &[Point], p: Point) -> f64 {
    let n = poly.len();
    (0..n).map(|k| segment_distance(p, poly[k], poly[(k + 1) % n])).fold(f64::INFINITY, f64::min)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rect(w: f64, h: f64) -> Vec<Point> {
        vec![[-w / 2.0, -h / 2.0], [w / 2.0, -h / 2.0], [w / 2.0, h / 2.0], [-w / 2.0, h / 2.0]]
    }

    #[test]
    fn rectangle_closed_forms() {
        // exact closed forms of a 3 × 2 rectangle; tolerance: rounding only
        let r = rect(3.0, 2.0);
        assert!((signed_area(&r) - 6.0).abs() < 1e-14);
        assert!(centroid(&r)[0].abs() < 1e-14 && centroid(&r)[1].abs() < 1e-14);
        assert!((polar_moment_about_origin(&r) - 6.0 * (9.0 + 4.0) / 12.0).abs() < 1e-13);
        let (wmin, wmax) = feret_widths(&convex_hull(&r));
        assert!((wmin - 2.0).abs() < 1e-14 && (wmax - 13f64.sqrt()).abs() < 1e-14);
        let (c, rad) = enclosing_circle(&r);
        assert!(dist(c, [0.0, 0.0]) < 1e-12 && (rad - 13f64.sqrt() / 2.0).abs() < 1e-12);
        assert!(contains(&r, [1.4, 0.9]) && !contains(&r, [1.6, 0.0]));
        assert!((boundary_distance(&r, [0.0, 0.0]) - 1.0).abs() < 1e-15);
    }
}
