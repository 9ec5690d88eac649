//! A fuzzed front end: mutations of the shipped scenes (`spec/scenes/*.toml`) and of mix files —
//! random TOML values, wrong types, boundary numbers (0, −0, subnormals, 1e308, NaN and infinities
//! as TOML spells them, huge integers), dropped and duplicated keys, raw text damage — through
//! `Scene::from_toml`, `Scene::build`, `Mix::from_toml`/`from_json` and the clump plan, and a
//! smaller number of runs of the `hcpdem` binary under a wall-clock and memory guard.
//!
//! What is asserted: no panic anywhere; an accepted scene builds or fails with a named error;
//! every run of the binary ends within its deadline with exit status 0 and output, or 1 and an
//! `error:` line — never 101 (panic), an abort or a signal.
//!
//! The newer commands (issue 16): mutated IDT scenes (every key of `[specimen]`, `[idt]`, `[dem]`,
//! `[check]`, and the mix files they name) through `IdtScene::from_toml` and
//! `IdtTest::from_scene`, and end to end through `hcpdem run`, `hcpdem idt --mix-file` and
//! `hcpdem export-lammps --idt`; mutated box scenes through `hcpdem export-lammps`. Every input
//! file is hashed before and after each run (it must not change), a quarter of the runs write
//! into their inputs' own directory (which must be refused), and every outcome must be clear:
//! exit 0 with output, 1 or 2 with an `error:` line, 3 with `NOT FINISHED`/`NOT CONVERGED`.
//! The fast run keeps the IDTs small (`bound_cost`: balls of at least 2 mm, at most 10,000
//! steps); the long run does not.
//!
//! Case counts in `cargo test` (seeded: a failure prints its seed and input): 3,000 scene
//! mutations, 1,500 mix mutations, 24 binary runs; 1,500 IDT scene mutations, 12 IDT runs of the
//! binary, 30 `export-lammps` runs. The long run on demand multiplies them: `scripts/fuzz-long.sh`
//! (or `HCPDEM_FUZZ_CASES=100000 cargo test --release fuzz -- --ignored`); `HCPDEM_FUZZ_SEED`
//! moves the seeds (and `HCPDEM_FUZZ_VERBOSE=1` prints each IDT run's outcome).

use std::io::Read as _;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use hcpdem::scene::Scene;
use hcpdem::specimen::{self, Mix, Volumetrics};
use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg64;
use toml::{Table, Value};

/// The shipped scenes, sorted by file name.
fn base_scenes() -> Vec<(String, String)> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("spec/scenes");
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    files.sort();
    files.into_iter().map(|p| (p.display().to_string(), std::fs::read_to_string(&p).unwrap())).collect()
}

const BASE_MIX: &str = "name = \"SMA\"\nsieves_mm = [12.5, 9.5, 4.75, 2.36, 0.075]\n\
                        passing_pct = [100, 90, 30, 22, 9]\nasphalt_pct = 6.2\n";

/// Number of cases: `default`, or `HCPDEM_FUZZ_CASES` for the long run.
fn cases(default: usize) -> usize {
    std::env::var("HCPDEM_FUZZ_CASES").ok().and_then(|v| v.parse().ok()).unwrap_or(default)
}

/// First seed: 0, or `HCPDEM_FUZZ_SEED` (to reproduce or extend a run).
fn first_seed() -> u64 {
    std::env::var("HCPDEM_FUZZ_SEED").ok().and_then(|v| v.parse().ok()).unwrap_or(0)
}

// ------------------------------------------------------------------ values and mutations

/// A number at a boundary: zeros, subnormals, the normal limits, huge and tiny, NaN, infinities.
fn boundary_float(rng: &mut Pcg64) -> f64 {
    const POOL: [f64; 20] = [
        0.0,
        -0.0,
        5e-324,
        2.2250738585072014e-308,
        1e-300,
        1e-200,
        1e-12,
        1e-9,
        -1.0,
        0.5,
        1.0,
        2.0,
        1e3,
        1e20,
        1e21,
        1e200,
        1e308,
        f64::MAX,
        f64::INFINITY,
        f64::NAN,
    ];
    let v = POOL[rng.random_range(0..POOL.len())];
    if rng.random_range(0..4) == 0 { -v } else { v }
}

/// An integer at a boundary (TOML integers are i64).
fn boundary_int(rng: &mut Pcg64) -> i64 {
    const POOL: [i64; 14] =
        [0, 1, 2, -1, 3, 100_000, 100_001, 20_000_000, 1 << 31, 1 << 32, 1 << 53, i64::MAX, i64::MIN, 4_294_967_297];
    POOL[rng.random_range(0..POOL.len())]
}

/// A random TOML value of any type (depth-limited).
fn random_value(rng: &mut Pcg64, depth: u32) -> Value {
    match rng.random_range(0..if depth > 1 { 6 } else { 8 }) {
        0 | 1 => Value::Float(boundary_float(rng)),
        2 => Value::Float(10f64.powf(rng.random_range(-320.0..320.0)) * if rng.random_bool(0.5) { 1.0 } else { -1.0 }),
        3 => Value::Integer(boundary_int(rng)),
        4 => Value::String(
            ["", "hcp", "scc", "top", "confined_tension", "x", "bottom", "ü", "nan"][rng.random_range(0..9)]
                .to_string(),
        ),
        5 => Value::Boolean(rng.random_bool(0.5)),
        6 => Value::Array((0..rng.random_range(0..4)).map(|_| random_value(rng, depth + 1)).collect()),
        _ => {
            let mut t = Table::new();
            for k in 0..rng.random_range(0..3) {
                t.insert(format!("k{k}"), random_value(rng, depth + 1));
            }
            Value::Table(t)
        }
    }
}

/// A value of the same type as `v`, at a boundary (numbers) or slightly off (others).
fn nearby_value(v: &Value, rng: &mut Pcg64) -> Value {
    match v {
        Value::Float(x) if rng.random_bool(0.5) => Value::Float(x * 10f64.powf(rng.random_range(-2.0..2.0))),
        Value::Float(_) => Value::Float(boundary_float(rng)),
        Value::Integer(i) if rng.random_bool(0.4) => {
            Value::Integer(rng.random_range(0..=i.unsigned_abs().clamp(1, 1 << 40) as i64 * 2))
        }
        Value::Integer(i) => match rng.random_range(0..3) {
            0 => Value::Integer(boundary_int(rng)),
            1 => Value::Integer(i.saturating_mul(rng.random_range(2..1000))),
            _ => Value::Float(*i as f64 + 0.5),
        },
        Value::Array(a) => {
            let mut a = a.clone();
            match rng.random_range(0..3) {
                0 if !a.is_empty() => {
                    a.remove(rng.random_range(0..a.len()));
                }
                1 if !a.is_empty() => {
                    let k = rng.random_range(0..a.len());
                    a[k] = nearby_value(&a[k].clone(), rng);
                }
                _ => a.push(random_value(rng, 2)),
            }
            Value::Array(a)
        }
        _ => random_value(rng, 1),
    }
}

/// Every key path of a table (tables recursed), in document order.
fn key_paths(t: &Table, prefix: &mut Vec<String>, out: &mut Vec<Vec<String>>) {
    for (k, v) in t {
        prefix.push(k.clone());
        out.push(prefix.clone());
        if let Value::Table(sub) = v {
            key_paths(sub, prefix, out);
        }
        prefix.pop();
    }
}

fn table_at<'a>(t: &'a mut Table, path: &[String]) -> Option<&'a mut Table> {
    let mut cur = t;
    for k in path {
        cur = cur.get_mut(k)?.as_table_mut()?;
    }
    Some(cur)
}

/// One structural mutation of a parsed document: replace a value (same type at a boundary, or
/// any type), drop a key, add a key (a typo of an existing one or a known key of another table),
/// or add a whole table.
fn mutate_table(t: &mut Table, rng: &mut Pcg64) {
    let mut paths = Vec::new();
    key_paths(t, &mut Vec::new(), &mut paths);
    if paths.is_empty() {
        t.insert("lattice".into(), random_value(rng, 0));
        return;
    }
    let path = paths[rng.random_range(0..paths.len())].clone();
    let (last, parent) = path.split_last().unwrap();
    let Some(table) = table_at(t, parent) else { return };
    match rng.random_range(0..10) {
        0..=3 => {
            let v = table[last].clone();
            table.insert(last.clone(), nearby_value(&v, rng));
        }
        4 | 5 => {
            table.insert(last.clone(), random_value(rng, 0));
        }
        6 => {
            table.remove(last);
        }
        7 => {
            let typo = format!("{last}{}", ["_", "s", "x", "2"][rng.random_range(0..4)]);
            let v = table[last].clone();
            table.insert(typo, v);
        }
        8 => {
            const KNOWN: [&str; 12] = [
                "dt_s",
                "ramp_steps",
                "max_steps",
                "servo_wall",
                "servo_stress_pa",
                "always_rotate",
                "tensile_strength_n",
                "shear_strength_n",
                "thickness_m",
                "ks_n_per_m",
                "friction",
                "history_every",
            ];
            table.insert(KNOWN[rng.random_range(0..KNOWN.len())].into(), random_value(rng, 1));
        }
        _ => {
            const TABLES: [&str; 6] = ["dem", "bonds", "static", "walls", "load", "dem.wall_velocity_m_per_s"];
            let name = TABLES[rng.random_range(0..TABLES.len())];
            let mut sub = Table::new();
            sub.insert(
                ["max_steps", "servo_wall", "top", "tensile_strength_n", "kn_n_per_m"][rng.random_range(0..5)].into(),
                random_value(rng, 1),
            );
            t.insert(name.split('.').next().unwrap().into(), Value::Table(sub));
        }
    }
}

/// One raw-text mutation: duplicate or drop a line, rewrite a number in a spelling TOML allows
/// (or does not), truncate, or insert a stray byte.
fn mutate_text(text: &str, rng: &mut Pcg64) -> String {
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    if lines.is_empty() {
        return "x".into();
    }
    let k = rng.random_range(0..lines.len());
    match rng.random_range(0..6) {
        0 => {
            let l = lines[k].clone();
            lines.insert(k, l); // a duplicated key or table header
        }
        1 => {
            lines.remove(k);
        }
        2 => {
            const SPELLINGS: [&str; 16] = [
                "nan",
                "+nan",
                "-nan",
                "inf",
                "+inf",
                "-inf",
                "-0.0",
                "1e400",
                "1e-400",
                "99999999999999999999",
                "-9223372036854775808",
                "0x7fffffff",
                "1_000_000",
                "4.9e-324",
                "1.7976931348623157e308",
                "0o777",
            ];
            if let Some(eq) = lines[k].find('=') {
                lines[k] = format!("{}= {}", &lines[k][..eq], SPELLINGS[rng.random_range(0..SPELLINGS.len())]);
            }
        }
        3 => {
            let cut = rng.random_range(0..text.len().max(1));
            return text.chars().take(cut).collect();
        }
        4 => {
            let l = &mut lines[k];
            let at = rng.random_range(0..=l.chars().count());
            let c = ['"', '[', ']', '=', '\u{0}', '#', 'ß', '\\'][rng.random_range(0..8)];
            *l = l.chars().take(at).chain(std::iter::once(c)).chain(l.chars().skip(at)).collect();
        }
        _ => {
            let other = rng.random_range(0..lines.len());
            lines.swap(k, other);
        }
    }
    lines.join("\n") + "\n"
}

/// A mutated scene text from `base`: 1–3 structural mutations, then sometimes a raw one.
fn mutated(base: &str, rng: &mut Pcg64) -> String {
    let mut text = match base.parse::<Table>() {
        Ok(mut t) => {
            for _ in 0..[1, 1, 1, 2, 3][rng.random_range(0..5)] {
                mutate_table(&mut t, rng);
            }
            toml::to_string(&t).unwrap_or_else(|_| base.to_string())
        }
        Err(_) => base.to_string(),
    };
    if rng.random_range(0..6) == 0 {
        text = mutate_text(&text, rng);
    }
    text
}

// ------------------------------------------------------------------ in-process checks

#[derive(Default, Debug)]
struct Tally {
    cases: usize,
    rejected: usize,
    accepted: usize,
    built: usize,
    build_errors: usize,
    too_large_to_build: usize,
    failures: Vec<String>,
}

/// Balls above which an accepted scene is not built in the fast run (the long run builds all).
fn build_limit() -> u64 {
    if std::env::var_os("HCPDEM_FUZZ_CASES").is_some() { u64::MAX } else { 50_000 }
}

fn check_scene(text: &str, seed: u64, t: &mut Tally) {
    t.cases += 1;
    let parsed = catch_unwind(AssertUnwindSafe(|| Scene::from_toml(text)));
    let scene = match parsed {
        Err(_) => return t.failures.push(format!("seed {seed}: Scene::from_toml panicked on:\n{text}")),
        Ok(Err(e)) => {
            let msg = e.to_string();
            if msg.is_empty() || msg.len() > 2000 {
                t.failures.push(format!("seed {seed}: unreadable error ({} bytes) for:\n{text}", msg.len()));
            }
            t.rejected += 1;
            return;
        }
        Ok(Ok(s)) => s,
    };
    t.accepted += 1;
    let balls = scene.lattice.columns as u64 * scene.lattice.rows as u64;
    if balls > build_limit() {
        t.too_large_to_build += 1;
        return;
    }
    match catch_unwind(AssertUnwindSafe(|| scene.build())) {
        Err(_) => t.failures.push(format!("seed {seed}: Scene::build panicked on:\n{text}")),
        Ok(Ok((lattice, model))) => {
            t.built += 1;
            if lattice.len() as u64 != balls || model.balls.len() as u64 != balls {
                t.failures.push(format!("seed {seed}: built {} balls for {balls}:\n{text}", lattice.len()));
            }
        }
        Ok(Err(_)) => t.build_errors += 1,
    }
}

fn fuzz_scenes(n: usize) -> Tally {
    let bases = base_scenes();
    let mut t = Tally::default();
    let s0 = first_seed();
    for k in 0..n as u64 {
        let seed = s0 + k;
        let mut rng = Pcg64::seed_from_u64(seed);
        let (_, base) = &bases[rng.random_range(0..bases.len())];
        let text = mutated(base, &mut rng);
        check_scene(&text, seed, &mut t);
    }
    t
}

fn check_mix(text: &str, json: bool, seed: u64, t: &mut Tally) {
    t.cases += 1;
    let parsed = catch_unwind(AssertUnwindSafe(|| if json { Mix::from_json(text) } else { Mix::from_toml(text) }));
    let mix = match parsed {
        Err(_) => return t.failures.push(format!("seed {seed}: mix parser panicked on:\n{text}")),
        Ok(Err(_)) => {
            t.rejected += 1;
            return;
        }
        Ok(Ok(m)) => m,
    };
    t.accepted += 1;
    // the clump plan of an accepted mix at every sieve as the cut-off: a plan or a named error,
    // quickly (the clump count is capped)
    let area = std::f64::consts::PI * 0.05 * 0.05;
    for (k, &cutoff) in mix.sieves_mm.iter().enumerate() {
        let start = Instant::now();
        let mut rng = Pcg64::seed_from_u64(seed ^ k as u64);
        let r = catch_unwind(AssertUnwindSafe(|| {
            specimen::plan_clumps(&mix, &Volumetrics::default(), cutoff, area, &[0.8, 0.7, 0.9], &mut rng)
        }));
        match r {
            Err(_) => t.failures.push(format!("seed {seed}: plan_clumps panicked at cut-off {cutoff} on:\n{text}")),
            Ok(Ok(_)) => t.built += 1,
            Ok(Err(_)) => t.build_errors += 1,
        }
        if start.elapsed() > Duration::from_secs(5) {
            t.failures.push(format!("seed {seed}: plan_clumps took {:?} on:\n{text}", start.elapsed()));
        }
    }
}

/// A random mix that is usually valid: 2–12 sieves log-uniform in 1 µm … 1 m, descending, and
/// percent passing descending from 100 — sizes far from any real gradation included.
fn random_mix(rng: &mut Pcg64) -> Table {
    let n = rng.random_range(2..=12);
    let mut sieves: Vec<f64> = (0..n).map(|_| 10f64.powf(rng.random_range(-3.0..3.0))).collect();
    sieves.sort_by(|a, b| b.total_cmp(a));
    let mut passing: Vec<f64> = (0..n).map(|k| if k == 0 { 100.0 } else { rng.random_range(0.0..100.0) }).collect();
    passing[1..].sort_by(|a, b| b.total_cmp(a));
    let mut t = Table::new();
    t.insert("name".into(), Value::String("random".into()));
    t.insert("sieves_mm".into(), Value::Array(sieves.into_iter().map(Value::Float).collect()));
    t.insert("passing_pct".into(), Value::Array(passing.into_iter().map(Value::Float).collect()));
    t.insert("asphalt_pct".into(), Value::Float(rng.random_range(0.0..30.0)));
    t
}

fn fuzz_mixes(n: usize) -> Tally {
    let mut t = Tally::default();
    let base: Table = BASE_MIX.parse().unwrap();
    let s0 = first_seed();
    for k in 0..n as u64 {
        let seed = s0 + k;
        let mut rng = Pcg64::seed_from_u64(seed.wrapping_add(1 << 40));
        let (mut m, mutations) = if rng.random_bool(0.4) {
            (random_mix(&mut rng), [0, 0, 1][rng.random_range(0..3)])
        } else {
            (base.clone(), [1, 1, 1, 2, 3][rng.random_range(0..5)])
        };
        for _ in 0..mutations {
            mutate_table(&mut m, &mut rng);
        }
        let json = rng.random_bool(0.3);
        let mut text = if json {
            // JSON has no NaN/inf: serde_json writes them as null
            serde_json::to_string(&m).unwrap_or_default()
        } else {
            toml::to_string(&m).unwrap_or_default()
        };
        if rng.random_range(0..4) == 0 {
            text = mutate_text(&text, &mut rng);
        }
        check_mix(&text, json, seed, &mut t);
    }
    t
}

fn assert_clean(what: &str, t: &Tally) {
    eprintln!("{what}: {t:?}", t = Tally { failures: Vec::new(), ..*t });
    assert!(t.failures.is_empty(), "{what}: {} failures, first:\n{}", t.failures.len(), t.failures[0]);
}

/// Thousands of mutated scenes: no panic, every rejection a readable error, every accepted scene
/// of up to 50,000 balls built (or refused with a named error).
#[test]
fn scene_mutations_never_panic() {
    let t = fuzz_scenes(cases(3000));
    assert_clean("scenes", &t);
    // the mutations reach both sides of the validation
    assert!(t.rejected > t.cases / 10 && t.accepted > t.cases / 10, "{t:?}");
}

/// Mutated mix files (TOML and JSON): no panic; every accepted mix plans its clumps at every
/// sieve or names the error, within 5 s.
#[test]
fn mix_mutations_never_panic() {
    let t = fuzz_mixes(cases(1500));
    assert_clean("mixes", &t);
    assert!(t.rejected > t.cases / 10 && t.accepted > t.cases / 20, "{t:?}");
}

#[test]
fn mix_files_reject_unknown_keys_and_wrong_lengths() {
    let e = Mix::from_toml(&format!("{BASE_MIX}binder_pct = 5\n")).unwrap_err().to_string();
    assert!(e.contains("binder_pct"), "{e}");
    let e = Mix::from_toml(&BASE_MIX.replace("[100, 90, 30, 22, 9]", "[100, 90, 30, 22]")).unwrap_err().to_string();
    assert!(e.contains("sieves_mm (5 entries)") && e.contains("passing_pct (4 entries)"), "{e}");
    let e = Mix::from_json(r#"{"name":"x","sieves_mm":[2,1],"passing_pct":[100,50],"asphalt_pct":5,"extra":1}"#)
        .unwrap_err()
        .to_string();
    assert!(e.contains("extra"), "{e}");
    let e = Mix::from_toml(&BASE_MIX.replace("12.5", "1e300")).unwrap_err().to_string();
    assert!(e.contains("sieves_mm[0]") && e.contains("1e300") && e.len() < 200, "{e}");
}

// ------------------------------------------------------------------ the binary

/// How a guarded run of the binary ended.
#[derive(Debug)]
struct Run {
    code: Option<i32>,
    stdout: String,
    stderr: String,
    seconds: f64,
    timed_out: bool,
}

/// Address-space limit of the binary's runs, KiB (4 GiB).
const MEMORY_LIMIT_KIB: u64 = 4 << 20;

/// Run `hcpdem ARGS` with `ulimit -v` and a deadline (killed past it).
fn run_guarded(args: &[&str], deadline: Duration) -> Run {
    let bin = env!("CARGO_BIN_EXE_hcpdem");
    let mut child = Command::new("sh")
        .arg("-c")
        .arg(format!("ulimit -v {MEMORY_LIMIT_KIB} && exec \"$0\" \"$@\""))
        .arg(bin)
        .args(args)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("spawn sh");
    // drain the pipes on threads so that a chatty child cannot block
    let mut out = child.stdout.take().unwrap();
    let mut err = child.stderr.take().unwrap();
    let t_out = std::thread::spawn(move || {
        let mut s = String::new();
        let _ = out.read_to_string(&mut s);
        s
    });
    let t_err = std::thread::spawn(move || {
        let mut s = String::new();
        let _ = err.read_to_string(&mut s);
        s
    });
    let start = Instant::now();
    let (status, timed_out) = loop {
        if let Some(st) = child.try_wait().unwrap() {
            break (st, false);
        }
        if start.elapsed() > deadline {
            let _ = child.kill();
            break (child.wait().unwrap(), true);
        }
        std::thread::sleep(Duration::from_millis(5));
    };
    Run {
        code: status.code(),
        stdout: t_out.join().unwrap(),
        stderr: t_err.join().unwrap(),
        seconds: start.elapsed().as_secs_f64(),
        timed_out,
    }
}

/// The promise for one run: within the deadline, exit 0 with output or exit 1 with an `error:`
/// line; `None` when kept, else what broke it.
fn broken_promise(r: &Run) -> Option<String> {
    if r.timed_out {
        return Some(format!("did not end within the deadline ({:.1} s)", r.seconds));
    }
    match r.code {
        Some(0) if !r.stdout.is_empty() => None,
        Some(0) => Some("exit 0 with no output".into()),
        Some(1) if r.stderr.contains("error:") && !r.stderr.contains("panicked") => None,
        Some(c) => Some(format!("exit status {c}; stderr: {}", r.stderr)),
        None => Some(format!("killed by a signal; stderr: {}", r.stderr)),
    }
}

fn scratch_dir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("hcpdem-fuzz-{tag}-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Mutated small scenes run end to end with the static solver, plus scenes whose size needs more
/// memory than the guard gives: each ends within 60 s with a result or a named error.
fn fuzz_binary(n: usize, solver: &str, deadline: Duration) -> Vec<String> {
    let dir = scratch_dir(solver);
    let bases: Vec<(String, String)> = base_scenes()
        .into_iter()
        .filter(|(p, _)| solver == "static" || p.contains("5x10") || p.contains("10x20"))
        .collect();
    let mut failures = Vec::new();
    let s0 = first_seed();
    for k in 0..n as u64 {
        let seed = s0 + k;
        let mut rng = Pcg64::seed_from_u64(seed.wrapping_add(2 << 40));
        let (_, base) = &bases[rng.random_range(0..bases.len())];
        let text = if k % 8 == 7 {
            // sizes the memory guard cannot hold: refused by the budget, not by the allocator
            let (c, r) = [(100_000, 200), (4_000, 5_000), (20_000, 1_000)][(k / 8) as usize % 3];
            base.replacen(&format!("columns = {}", column_of(base)), &format!("columns = {c}"), 1).replacen(
                &format!("rows = {}", row_of(base)),
                &format!("rows = {r}"),
                1,
            )
        } else {
            mutated(base, &mut rng)
        };
        let path = dir.join(format!("case{seed}.toml"));
        std::fs::write(&path, &text).unwrap();
        let r = run_guarded(&["run", path.to_str().unwrap(), "--solver", solver], deadline);
        if let Some(why) = broken_promise(&r) {
            failures.push(format!("seed {seed} (hcpdem run --solver {solver}): {why}\ninput:\n{text}"));
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
    failures
}

fn column_of(scene: &str) -> u32 {
    scene.parse::<Table>().unwrap()["lattice"]["columns"].as_integer().unwrap() as u32
}
fn row_of(scene: &str) -> u32 {
    scene.parse::<Table>().unwrap()["lattice"]["rows"].as_integer().unwrap() as u32
}

#[test]
fn binary_runs_end_with_a_result_or_a_named_error() {
    let failures = fuzz_binary(cases(24), "static", Duration::from_secs(60));
    assert!(failures.is_empty(), "{} of the runs broke the promise, first:\n{}", failures.len(), failures[0]);
}

/// The CLI commands of the specimen module keep the promise on bad arguments too.
#[test]
fn specimen_commands_refuse_bad_arguments() {
    let dir = scratch_dir("specimen");
    let mix = dir.join("mix.toml");
    std::fs::write(&mix, format!("{BASE_MIX}typo = 1\n")).unwrap();
    let mix_arg = mix.to_str().unwrap().to_string();
    let fine = dir.join("fine.toml");
    std::fs::write(
        &fine,
        "name = \"fine\"\nsieves_mm = [2.36, 1.18, 0.075]\npassing_pct = [100, 40, 5]\nasphalt_pct = 6\n",
    )
    .unwrap();
    let fine_arg = fine.to_str().unwrap().to_string();
    let dir_arg = dir.to_str().unwrap().to_string();
    for args in [
        vec!["search-bench", "--naive-balls", "0"],
        vec!["specimen", "--mix-file", &mix_arg],
        vec!["specimen", "--ball-radius-m", "1e-300"],
        vec!["specimen", "--ball-radius-m", "0.004"],
        vec!["specimen", "--cutoff-mm", "nan"],
        vec!["specimen", "--pebbles", "0"],
        vec!["specimen", "--out", "/dev/full"],
        vec!["specimen", "--out", &dir_arg, "--mix-file", &mix_arg],
        vec!["specimen", "--mix-file", &fine_arg, "--cutoff-mm", "1.18", "--pebbles", "1000"],
        vec!["templates", "--pebbles", "0"],
        vec!["templates", "--write", "/dev/full"],
    ] {
        let r = run_guarded(&args, Duration::from_secs(60));
        assert_eq!(r.code, Some(1), "hcpdem {args:?}: {r:?}");
        assert!(r.stderr.starts_with("error:") && !r.stderr.contains("panicked"), "hcpdem {args:?}: {r:?}");
    }
    let r = run_guarded(&["specimen", "--mix-file", &mix_arg], Duration::from_secs(60));
    assert!(r.stderr.contains("typo") && r.stderr.contains("mix.toml"), "{r:?}");
    let _ = std::fs::remove_dir_all(&dir);
}

// ------------------------------------------------------------------ long runs

/// The long run of the parsers: `HCPDEM_FUZZ_CASES` (default 100,000) of each, scenes built
/// whatever their size.
#[test]
#[ignore]
fn long_parser_fuzz() {
    let n = cases(100_000);
    assert_clean("scenes (long)", &fuzz_scenes(n));
    assert_clean("mixes (long)", &fuzz_mixes(n));
}

/// The long run of the binary: `HCPDEM_FUZZ_CASES / 100` static runs (deadline 60 s) and as many
/// DEM runs of mutated 5×10 and 10×20 scenes (deadline 300 s).
#[test]
#[ignore]
fn long_binary_fuzz() {
    let n = (cases(100_000) / 100).max(1);
    let mut failures = fuzz_binary(n, "static", Duration::from_secs(60));
    failures.extend(fuzz_binary(n, "dem", Duration::from_secs(300)));
    for f in &failures {
        eprintln!("---\n{f}");
    }
    assert!(failures.is_empty(), "{} runs broke the promise", failures.len());
}

// ------------------------------------------------------------------ the newer commands (issue 16)

/// The IDT scene the mutations start from: every key of `[specimen]`, `[idt]`, `[dem]` and
/// `[check]` present (so that each is mutated), at the tiny size the fast run affords.
const BASE_IDT: &str = r#"name = "fuzz"
[specimen]
mix = 1
seed = 7
ball_radius_m = 0.002
diameter_m = 0.1
thickness_m = 0.063
interface_rule = "table2"
[idt]
strip = "curved"
strip_width_m = 0.0127
strip_segments = 8
strip_friction = 0.0
strip_kn_n_per_m = 7.23e8
rate_mm_per_s = 50.0
stop_fraction_of_peak = 0.4
stop_hold_m = 1e-5
max_displacement_m = 2e-4
allow_dynamic = false
max_steps = 10000
history_every = 0
[dem]
local_damping = 0.7
dt_factor = 0.8
skin_fraction = 0.1
track_energy = false
[check]
rates_mm_per_s = [5.0]
strength_scale = 0.05
"#;

/// FNV-1a of a file's bytes (`0` when it cannot be read).
fn file_hash(p: &Path) -> u64 {
    std::fs::read(p).map_or(0, |bytes| {
        bytes.iter().fold(0xcbf2_9ce4_8422_2325u64, |h, &b| (h ^ b as u64).wrapping_mul(0x0100_0000_01b3))
    })
}

/// Keep a mutated IDT scene cheap to run in the fast fuzz (the long run keeps what the mutation
/// made): a valid radius below 2 mm becomes 2 mm (a missing one too: the default is the paper's
/// 88,489 balls), a valid diameter above 0.1 m becomes 0.1 m, and the step budget at most 10,000.
fn bound_cost(t: &mut Table) {
    if std::env::var_os("HCPDEM_FUZZ_CASES").is_some() {
        return;
    }
    if let Some(Value::Table(s)) = t.get_mut("specimen") {
        match s.get("ball_radius_m") {
            Some(Value::Float(r)) if r.is_finite() && *r > 0.0 && *r < 0.002 => {
                s.insert("ball_radius_m".into(), Value::Float(0.002));
            }
            None => {
                s.insert("ball_radius_m".into(), Value::Float(0.002));
            }
            _ => {}
        }
        if let Some(Value::Float(d)) = s.get("diameter_m")
            && d.is_finite()
            && *d > 0.1
        {
            s.insert("diameter_m".into(), Value::Float(0.1));
        }
    }
    if let Some(Value::Table(i)) = t.get_mut("idt") {
        match i.get("max_steps") {
            Some(Value::Integer(n)) if *n > 10_000 => {
                i.insert("max_steps".into(), Value::Integer(10_000));
            }
            None => {
                i.insert("max_steps".into(), Value::Integer(10_000));
            }
            _ => {}
        }
    }
}

/// A clear outcome: exit 0 with output, 1 or 2 with an `error:` line, or 3 with `NOT FINISHED` /
/// `NOT CONVERGED` first — within the deadline, never a panic or a signal. `None` when kept.
fn unclear_outcome(r: &Run) -> Option<String> {
    if r.timed_out {
        return Some(format!("did not end within the deadline ({:.1} s)", r.seconds));
    }
    if r.stderr.contains("panicked") {
        return Some(format!("panicked: {}", r.stderr));
    }
    match r.code {
        Some(0) if !r.stdout.is_empty() => None,
        Some(1 | 2) if r.stderr.starts_with("error:") => None,
        // the text report's first line, or (with --json) the error line, says so
        Some(3) if r.stdout.starts_with("NOT ") || r.stderr.starts_with("error: NOT ") => None,
        Some(c) => Some(format!("exit status {c}; stdout: {}; stderr: {}", r.stdout, r.stderr)),
        None => Some(format!("killed by a signal; stderr: {}", r.stderr)),
    }
}

/// Multiply one number of the document by `10^u`, `u` uniform in (−1.5, 1.5) (an integer: add
/// −2 … 2): a value near the valid one, so that most such scenes are accepted and run.
fn nudge_number(t: &mut Table, rng: &mut Pcg64) {
    let mut paths = Vec::new();
    key_paths(t, &mut Vec::new(), &mut paths);
    let numeric: Vec<Vec<String>> = paths
        .into_iter()
        .filter(|p| {
            let (last, parent) = p.split_last().unwrap();
            let mut cur: &Table = t;
            for k in parent {
                match cur.get(k).and_then(Value::as_table) {
                    Some(sub) => cur = sub,
                    None => return false,
                }
            }
            matches!(cur.get(last), Some(Value::Float(_) | Value::Integer(_)))
        })
        .collect();
    if numeric.is_empty() {
        return;
    }
    let path = &numeric[rng.random_range(0..numeric.len())];
    let (last, parent) = path.split_last().unwrap();
    let Some(table) = table_at(t, parent) else { return };
    let v = match table[last] {
        Value::Float(x) => Value::Float(x * 10f64.powf(rng.random_range(-1.5..1.5))),
        Value::Integer(i) => Value::Integer(i.saturating_add(rng.random_range(-2..=2))),
        ref other => other.clone(),
    };
    table.insert(last.clone(), v);
}

/// A mutated IDT scene (and, for one case in three, a mutated mix file it names) from `seed`;
/// `gentle`: mostly [`nudge_number`] (for the runs of the binary), else [`mutate_table`].
fn mutated_idt(seed: u64, dir: &Path, gentle: bool) -> (String, Option<(PathBuf, String)>) {
    let mut rng = Pcg64::seed_from_u64(seed.wrapping_add(3 << 40));
    let mut t: Table = BASE_IDT.parse().unwrap();
    let mix = rng.random_bool(1.0 / 3.0).then(|| {
        let mut m: Table = BASE_MIX.parse().unwrap();
        if rng.random_bool(0.5) {
            mutate_table(&mut m, &mut rng);
        }
        let path = dir.join(format!("mix{seed}.toml"));
        (path, toml::to_string(&m).unwrap_or_default())
    });
    if let (Some((path, _)), Some(Value::Table(s))) = (&mix, t.get_mut("specimen")) {
        s.remove("mix");
        s.insert("mix_file".into(), Value::String(path.file_name().unwrap().to_string_lossy().into_owned()));
    }
    for _ in 0..[1, 1, 2, 3][rng.random_range(0..4)] {
        if gentle && rng.random_bool(0.7) {
            nudge_number(&mut t, &mut rng);
        } else {
            mutate_table(&mut t, &mut rng);
        }
    }
    bound_cost(&mut t);
    let mut text = toml::to_string(&t).unwrap_or_else(|_| BASE_IDT.to_string());
    if rng.random_range(0..8) == 0 {
        text = mutate_text(&text, &mut rng);
    }
    (text, mix)
}

/// Mutated IDT scenes through the validation and the test's construction, in process: no
/// panic; every rejection a readable error naming a key.
#[test]
fn idt_scene_mutations_never_panic() {
    let dir = scratch_dir("idt-inproc");
    let (mut accepted, mut rejected, mut failures) = (0, 0, Vec::new());
    let s0 = first_seed();
    for k in 0..cases(1500) as u64 {
        let seed = s0 + k;
        let (text, mix) = mutated_idt(seed, &dir, false);
        if let Some((p, m)) = &mix {
            std::fs::write(p, m).unwrap();
        }
        let text = text.replace("mix_file = \"mix", &format!("mix_file = \"{}/mix", dir.display()));
        let outcome = catch_unwind(AssertUnwindSafe(|| {
            hcpdem::scene::IdtScene::from_toml(&text).and_then(|s| hcpdem::lab::IdtTest::from_scene(&s))
        }));
        match outcome {
            Err(_) => failures.push(format!("seed {seed}: panicked on:\n{text}")),
            Ok(Ok(_)) => accepted += 1,
            Ok(Err(e)) => {
                rejected += 1;
                let m = e.to_string();
                if m.is_empty() || m.len() > 2000 {
                    failures.push(format!("seed {seed}: unreadable error ({} bytes) for:\n{text}", m.len()));
                }
            }
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
    eprintln!("IDT scenes: {accepted} accepted, {rejected} rejected");
    assert!(failures.is_empty(), "{} failures, first:\n{}", failures.len(), failures[0]);
    assert!(accepted > 100 && rejected > 100, "{accepted} accepted, {rejected} rejected");
}

/// Mutated IDT scene files (some naming mutated mix files) run end to end through `hcpdem run`
/// and `hcpdem export-lammps --idt`, and mutated mix files through `hcpdem idt --mix-file`: a
/// clear outcome within the deadline, and no input file changed (each hashed before and
/// after); one case in four writes into the inputs' own directory, which must be refused.
fn fuzz_idt_binary(n: usize, deadline: Duration) -> Vec<String> {
    let dir = scratch_dir("idt-bin");
    let mut failures = Vec::new();
    let mut codes: std::collections::BTreeMap<String, usize> = std::collections::BTreeMap::new();
    let s0 = first_seed();
    for k in 0..n as u64 {
        let seed = s0 + k;
        let case = dir.join(format!("case{seed}"));
        std::fs::create_dir_all(&case).unwrap();
        let (text, mix) = mutated_idt(seed, &case, true);
        let scene = case.join("idt.toml");
        std::fs::write(&scene, &text).unwrap();
        let mut inputs = vec![scene.clone()];
        if let Some((p, m)) = &mix {
            std::fs::write(p, m).unwrap();
            inputs.push(p.clone());
        }
        let before: Vec<u64> = inputs.iter().map(|p| file_hash(p)).collect();
        let into_inputs = k % 4 == 3;
        let out = if into_inputs { case.clone() } else { dir.join(format!("out{seed}")) };
        let (scene_arg, out_arg) = (scene.to_str().unwrap().to_string(), out.to_str().unwrap().to_string());
        let mix_arg = mix.as_ref().map(|(p, _)| p.to_str().unwrap().to_string());
        let args: Vec<&str> = match k % 3 {
            0 => vec!["run", &scene_arg, "--solver", "dem", "--out", &out_arg],
            1 => vec!["export-lammps", "--idt", &scene_arg, "--out", &out_arg],
            _ => match &mix_arg {
                Some(m) => vec![
                    "idt",
                    "--mix-file",
                    m,
                    "--ball-radius-m",
                    "0.002",
                    "--max-displacement-m",
                    "2e-4",
                    "--max-steps",
                    "10000",
                    "--out",
                    &out_arg,
                ],
                None => vec!["run", &scene_arg, "--solver", "dem", "--json", "--out", &out_arg],
            },
        };
        let r = run_guarded(&args, deadline);
        *codes.entry(format!("{} exit {:?}", args[0], r.code)).or_default() += 1;
        if std::env::var_os("HCPDEM_FUZZ_VERBOSE").is_some() {
            eprintln!("seed {seed}: {} → {:?} {}", args[0], r.code, r.stderr.lines().next().unwrap_or(""));
        }
        let after: Vec<u64> = inputs.iter().map(|p| file_hash(p)).collect();
        let show = || format!("seed {seed} (hcpdem {}): ", args.join(" "));
        if let Some(why) = unclear_outcome(&r) {
            failures.push(format!("{}{why}\ninput:\n{text}", show()));
        }
        if before != after {
            failures.push(format!("{}an input file changed\ninput:\n{text}", show()));
        }
        if into_inputs && r.code == Some(0) {
            failures.push(format!("{}wrote into the directory of its inputs\ninput:\n{text}", show()));
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
    eprintln!("IDT binary runs: {codes:?}");
    failures
}

#[test]
fn idt_binary_runs_end_clearly_and_keep_their_inputs() {
    let failures = fuzz_idt_binary(cases(12), Duration::from_secs(120));
    assert!(failures.is_empty(), "{} of the runs broke the promise, first:\n{}", failures.len(), failures[0]);
}

/// Mutated box scenes through `hcpdem export-lammps` (no run: the deck is written or refused),
/// half of them into the scene's own directory (refused); the scene is never changed.
#[test]
fn export_lammps_mutations_end_clearly_and_keep_their_inputs() {
    let dir = scratch_dir("lammps");
    let bases: Vec<(String, String)> =
        base_scenes().into_iter().filter(|(p, _)| p.contains("5x10") || p.contains("10x20")).collect();
    let mut failures = Vec::new();
    let s0 = first_seed();
    for k in 0..cases(30) as u64 {
        let seed = s0 + k;
        let mut rng = Pcg64::seed_from_u64(seed.wrapping_add(4 << 40));
        let (_, base) = &bases[rng.random_range(0..bases.len())];
        let text = mutated(base, &mut rng);
        let case = dir.join(format!("case{seed}"));
        std::fs::create_dir_all(&case).unwrap();
        let scene = case.join("in.lammps");
        std::fs::write(&scene, &text).unwrap();
        let out = if k % 2 == 1 { case.clone() } else { dir.join(format!("deck{seed}")) };
        let before = file_hash(&scene);
        let r = run_guarded(
            &["export-lammps", scene.to_str().unwrap(), "--out", out.to_str().unwrap()],
            Duration::from_secs(60),
        );
        if let Some(why) = unclear_outcome(&r) {
            failures.push(format!("seed {seed}: {why}\ninput:\n{text}"));
        }
        if file_hash(&scene) != before {
            failures.push(format!("seed {seed}: the scene changed\ninput:\n{text}"));
        }
        if k % 2 == 1 && r.code == Some(0) {
            failures.push(format!("seed {seed}: the deck replaced the scene's directory\ninput:\n{text}"));
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
    assert!(failures.is_empty(), "{} failures, first:\n{}", failures.len(), failures[0]);
}

/// The long run of the newer commands: `HCPDEM_FUZZ_CASES / 100` mutated IDT scenes and mix
/// files through the binary, at whatever size and budget the mutation made (deadline 600 s).
#[test]
#[ignore]
fn long_idt_binary_fuzz() {
    let failures = fuzz_idt_binary((cases(100_000) / 100).max(1), Duration::from_secs(600));
    for f in &failures {
        eprintln!("---\n{f}");
    }
    assert!(failures.is_empty(), "{} runs broke the promise", failures.len());
}
