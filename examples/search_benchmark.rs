//! The grouping searches at the paper's scale: which aggregate (pebble) each of the 88,489 balls
//! of the paper's specimen falls in, among 142,266 pebbles, by the three methods of
//! `hcpdem::specimen` — the naive one (every ball against every pebble, timed on a subsample and
//! extrapolated linearly), the paper's narrowed search and the lattice search — and whether they
//! agree.
//!
//! ```sh
//! cargo run --release --example search_benchmark [NAIVE_BALLS]   # default 200 naive balls
//! cargo bench --bench search                                     # the same inputs under criterion
//! ```
//!
//! Timings are the machine's: run it on a quiet one (this project's numbers come from a shared
//! 2-core box and say so).

use hcpdem::specimen;

fn main() -> hcpdem::Result<()> {
    let naive_balls = match std::env::args().nth(1) {
        None => 200,
        Some(a) => {
            a.parse().map_err(|_| hcpdem::Error::Invalid(format!("NAIVE_BALLS = `{a}`: give a whole number ≥ 1")))?
        }
    };
    let b = specimen::search_bench(1, 7, naive_balls)?;
    println!("{} seed {}: R = {:.4e} m, {} clumps", b.mix, b.seed, b.ball_radius_m, b.clumps);
    println!(
        "{:<10} {:>8} {:>9} {:>16} {:>10} {:>9} {:>7}",
        "method", "balls", "pebbles", "steps", "seconds", "balls run", "agrees"
    );
    for r in &b.reports {
        let secs = r.seconds.map_or_else(|| "-".to_string(), |s| format!("{s:.3}"));
        println!(
            "{:<10} {:>8} {:>9} {:>16} {:>10} {:>9} {:>7}",
            r.method, r.balls, r.pebbles, r.steps, secs, r.balls_run, r.agrees
        );
    }
    for (balls, secs) in &b.naive_linearity {
        println!("naive on {balls} balls: {secs:.4} s = {:.3e} s per ball", secs / *balls as f64);
    }
    println!("the paper's estimate of its narrowed search: {} steps", b.paper_narrowed_steps);
    Ok(())
}
