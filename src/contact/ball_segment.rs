//! Ball–segment: a ball against a finite wall segment (loading strips). Only the gap and the
//! contact normal differ from a line; the spring law is [`super::ball_line`]'s. Signs:
//! [module docs](super).

use super::ball_line::ball_wall;

/// Gap (negative: overlap) and unit contact normal (pointing from the wall towards the ball) of a
/// ball of radius `r` centred at `x` against the finite segment `[a, b]` on the wall line through
/// `point` with inward normal `normal`.
///
/// A ball whose centre projects onto the segment's interior (end points included) on its inward
/// side gets the signed line distance `(x − p)·n − r` and the wall normal (the same bits as
/// [`ball_wall`]); a ball beyond an end point is measured against that point: gap `|x − e| − r`,
/// normal `(x − e)/|x − e|` (the end caps act as points). A segment is a thin two-sided plate: a
/// ball whose centre is behind it (it went around an end, as material does around the edge of a
/// loading strip) touches its back face, gap `|(x − p)·n| − r` with the normal reversed.
pub fn ball_segment(x: [f64; 2], r: f64, point: [f64; 2], normal: [f64; 2], segment: [[f64; 2]; 2]) -> (f64, [f64; 2]) {
    let [a, b] = segment;
    let e = [b[0] - a[0], b[1] - a[1]];
    let t = ((x[0] - a[0]) * e[0] + (x[1] - a[1]) * e[1]) / (e[0] * e[0] + e[1] * e[1]);
    if !(0.0..=1.0).contains(&t) {
        let c = if t < 0.0 { a } else { b };
        let d = [x[0] - c[0], x[1] - c[1]];
        let dist = (d[0] * d[0] + d[1] * d[1]).sqrt();
        if dist > 0.0 {
            return (dist - r, [d[0] / dist, d[1] / dist]);
        }
    }
    // the signed centre distance; `d − r` has the bits of `ball_wall`
    let d = (x[0] - point[0]) * normal[0] + (x[1] - point[1]) * normal[1];
    if d < 0.0 {
        return (-d - r, [-normal[0], -normal[1]]);
    }
    (d - r, normal)
}

/// Gap and unit contact normal of a ball against a wall: the line through `point` with inward
/// normal `normal` ([`ball_wall`]; an infinite line is one-sided — balls stay inside a box), or the
/// finite `segment` on that line ([`ball_segment`]).
#[inline]
pub fn wall_gap(
    x: [f64; 2],
    r: f64,
    point: [f64; 2],
    normal: [f64; 2],
    segment: Option<[[f64; 2]; 2]>,
) -> (f64, [f64; 2]) {
    match segment {
        Some(s) => ball_segment(x, r, point, normal, s),
        None => (ball_wall(x, r, point, normal), normal),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const SEG: [[f64; 2]; 2] = [[-1.0, 0.0], [1.0, 0.0]];

    #[test]
    fn interior_end_cap_and_back_face() {
        // above the interior: the line distance
        assert_eq!(ball_segment([0.5, 2.0], 0.5, [0.0, 0.0], [0.0, 1.0], SEG), (1.5, [0.0, 1.0]));
        // beyond the right end: measured against the end point (3-4-5 triangle)
        let (g, n) = ball_segment([4.0, 4.0], 1.0, [0.0, 0.0], [0.0, 1.0], SEG);
        assert!((g - 4.0).abs() < 1e-15 && (n[0] - 0.6).abs() < 1e-15 && (n[1] - 0.8).abs() < 1e-15);
        // behind the plate: the back face, normal reversed
        assert_eq!(ball_segment([0.0, -2.0], 0.5, [0.0, 0.0], [0.0, 1.0], SEG), (1.5, [0.0, -1.0]));
        // a line is one-sided
        assert_eq!(wall_gap([0.0, -2.0], 0.5, [0.0, 0.0], [0.0, 1.0], None), (-2.5, [0.0, 1.0]));
    }
}
