//! Hostile curve files through `hcpdem golden diff` and `hcpdem golden resample` (issue 16): inputs
//! that are devices, FIFOs, directories or too large; outputs that are one of the inputs (a
//! directory input's `curve.csv` and `summary.json` included, links followed); curves spanning
//! `[0, 1.7e308]` and tables of 100,001 columns; malformed `summary.json`; and seeded mutations
//! of a shipped golden file (boundary numbers, damaged cells, duplicated and dropped lines and
//! columns, raw text damage).
//!
//! What is asserted: every run of the binary ends within its deadline with exit status 0 or 1
//! (`diff`: same or different) or an `error:` line (2 for `diff`, 1 for `resample`) — never a
//! panic, a signal or a hang; no input file changes; no message, report or SVG label holds
//! `NaNe0`, `infe0` or a run of more than 30 digits (a number printed in full, or a user's text
//! quoted whole). In-process, mutated files through [`Table::parse`], the comparison, its text
//! and its overlay never panic. Case counts (seeded: a failure prints its seed): 250 mutations in
//! process, 16 through the binary.

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use hcpdem::golden::{self, DiffOptions, Table};
use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg64;

const GOLDEN: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/golden/idt/ci_mix1_seed7.csv");

/// A fresh scratch directory.
fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("hcpdem-golden-fuzz-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// One run of the binary.
struct Run {
    code: Option<i32>,
    stdout: String,
    stderr: String,
    seconds: f64,
}

/// `hcpdem ARGS`, killed past `deadline` (then `code` is `None`).
fn run(args: &[&std::ffi::OsStr], deadline: Duration) -> Run {
    let start = Instant::now();
    let mut child = Command::new(env!("CARGO_BIN_EXE_hcpdem"))
        .args(args)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("start hcpdem");
    // drain the pipes in threads so that a large output cannot block the child
    let mut out = child.stdout.take().unwrap();
    let mut err = child.stderr.take().unwrap();
    let t_out = std::thread::spawn(move || {
        let mut s = Vec::new();
        let _ = std::io::Read::read_to_end(&mut out, &mut s);
        s
    });
    let t_err = std::thread::spawn(move || {
        let mut s = Vec::new();
        let _ = std::io::Read::read_to_end(&mut err, &mut s);
        s
    });
    let code = loop {
        if let Some(status) = child.try_wait().unwrap() {
            break status.code();
        }
        if start.elapsed() > deadline {
            let _ = child.kill();
            let _ = child.wait();
            break None;
        }
        std::thread::sleep(Duration::from_millis(5));
    };
    let seconds = start.elapsed().as_secs_f64();
    let stdout = String::from_utf8_lossy(&t_out.join().unwrap()).into_owned();
    let stderr = String::from_utf8_lossy(&t_err.join().unwrap()).into_owned();
    Run { code, stdout, stderr, seconds }
}

fn os(args: &[&str]) -> Vec<std::ffi::OsString> {
    args.iter().map(Into::into).collect()
}

fn run_str(args: &[&str], deadline: Duration) -> Run {
    let a = os(args);
    run(&a.iter().map(|s| s.as_os_str()).collect::<Vec<_>>(), deadline)
}

/// `None` when `text` reads well: no `NaNe0`/`infe0` (a NaN or infinity forced into exponent
/// form), no run of more than 30 digits (`1e300` printed in full, a huge cell quoted whole).
fn unreadable(text: &str) -> Option<String> {
    for bad in ["NaNe", "infe", "NaN%", "inf%"] {
        if let Some(k) = text.find(bad) {
            return Some(format!("`{bad}` in …{}…", &text[k.saturating_sub(60)..(k + 20).min(text.len())]));
        }
    }
    let mut run = 0;
    for (k, c) in text.char_indices() {
        run = if c.is_ascii_digit() { run + 1 } else { 0 };
        if run > 30 {
            return Some(format!("a {run}-digit number at …{}…", &text[k.saturating_sub(60)..k]));
        }
    }
    None
}

/// The run ended in time with a verdict (0, 1) or, when `error_code`, a named error.
fn check_run(what: &str, r: &Run, allowed: &[i32]) {
    let Some(code) = r.code else { panic!("{what}: killed after {:.1} s (a hang)", r.seconds) };
    assert!(allowed.contains(&code), "{what}: exit {code}\nstdout {}\nstderr {}", r.stdout, r.stderr);
    assert!(!r.stderr.contains("panicked"), "{what}: a panic\n{}", r.stderr);
    if code == 2 || (code == 1 && r.stdout.is_empty()) {
        assert!(r.stderr.contains("error:"), "{what}: exit {code} without an error line\n{}", r.stderr);
    }
    for text in [&r.stdout, &r.stderr] {
        if let Some(why) = unreadable(text) {
            panic!("{what}: {why}");
        }
    }
}

/// Every file under `dir` (or `dir` itself) with its bytes.
fn snapshot(paths: &[&Path]) -> Vec<(PathBuf, Vec<u8>)> {
    let mut out = Vec::new();
    for p in paths {
        if p.is_dir() {
            let mut names: Vec<PathBuf> = std::fs::read_dir(p).unwrap().map(|e| e.unwrap().path()).collect();
            names.sort();
            out.extend(names.into_iter().filter(|n| n.is_file()).map(|n| {
                let b = std::fs::read(&n).unwrap();
                (n, b)
            }));
        } else if p.is_file() {
            out.push((p.to_path_buf(), std::fs::read(p).unwrap()));
        }
    }
    out
}

/// A run directory as `hcpdem idt --out` leaves it: the golden's rows as `curve.csv` and a
/// `summary.json` with the golden's numbers.
fn run_dir(dir: &Path) {
    std::fs::create_dir_all(dir).unwrap();
    let golden = std::fs::read_to_string(GOLDEN).unwrap();
    let csv: String = golden.lines().filter(|l| !l.starts_with('#')).map(|l| format!("{l}\n")).collect();
    std::fs::write(dir.join("curve.csv"), csv).unwrap();
    std::fs::write(dir.join("summary.json"), "{\"name\": \"a run\", \"peak_force_n\": 13348.6901, \"balls\": 912}\n")
        .unwrap();
}

const QUICK: Duration = Duration::from_secs(20);

/// `/dev/zero` (endless), a FIFO (would block), a directory without `curve.csv` and a file over
/// the 256 MiB cap (sparse: no disk used) are refused before they are read, with the reason.
#[test]
fn endless_and_oversized_inputs_are_refused() {
    let dir = scratch("inputs");
    let ok = dir.join("ok.csv");
    std::fs::write(&ok, "x,y\n0,1\n1,2\n").unwrap();
    let big = dir.join("big.csv");
    std::fs::File::create(&big).unwrap().set_len(golden::MAX_TABLE_BYTES + 1).unwrap();
    let fifo = dir.join("fifo.csv");
    let have_fifo = Command::new("mkfifo").arg(&fifo).status().is_ok_and(|s| s.success());
    let empty_dir = dir.join("no-curve");
    std::fs::create_dir_all(&empty_dir).unwrap();
    let mut cases: Vec<(&str, PathBuf)> = vec![
        ("not a regular file", PathBuf::from("/dev/zero")),
        ("larger than the 256.00 MiB", big.clone()),
        ("no-curve/curve.csv", empty_dir.clone()),
    ];
    if have_fifo {
        cases.push(("not a regular file", fifo.clone()));
    }
    let out = dir.join("out.csv");
    for (needle, input) in &cases {
        let i = input.to_str().unwrap();
        for (args, code) in [
            (vec!["golden", "diff", ok.to_str().unwrap(), i], 2),
            (vec!["golden", "diff", i, ok.to_str().unwrap()], 2),
            (vec!["golden", "resample", i, "--step", "0.5", "--out", out.to_str().unwrap()], 1),
        ] {
            let r = run_str(&args, QUICK);
            check_run(&format!("{args:?}"), &r, &[code]);
            assert!(r.stderr.contains(needle), "{args:?}: {}", r.stderr);
            assert!(r.seconds < 5.0, "{args:?}: {:.1} s", r.seconds);
        }
    }
    assert!(!out.exists());
    let _ = std::fs::remove_dir_all(dir);
}

/// No output of `golden diff --svg` or `golden resample --out` is one of the files read: the
/// file inputs, a directory input's `curve.csv` and `summary.json`, through a symbolic link or
/// `./` — each refused before anything is written, every input unchanged.
#[test]
fn outputs_never_overwrite_inputs() {
    let dir = scratch("guard");
    let d = dir.join("run");
    run_dir(&d);
    let other = dir.join("other.csv");
    std::fs::copy(GOLDEN, &other).unwrap();
    let link = dir.join("link.csv");
    #[cfg(unix)]
    std::os::unix::fs::symlink(d.join("curve.csv"), &link).unwrap();
    let before = snapshot(&[&d, &other]);
    let dotted = d.join(".").join("summary.json");
    let targets = [d.join("curve.csv"), d.join("summary.json"), dotted, link.clone(), other.clone()];
    let (ds, os_) = (d.to_str().unwrap(), other.to_str().unwrap());
    for t in &targets {
        if !t.exists() && !t.is_symlink() {
            continue;
        }
        let t = t.to_str().unwrap();
        let r = run_str(&["golden", "diff", os_, ds, "--svg", t], QUICK);
        check_run("diff --svg", &r, &[2]);
        assert!(r.stderr.contains("writing it would destroy the input"), "--svg {t}: {}", r.stderr);
        // `other` is an input of the diff only
        if t != os_ {
            let r = run_str(&["golden", "resample", ds, "--step", "1e-5", "--out", t], QUICK);
            check_run("resample --out", &r, &[1]);
            assert!(r.stderr.contains("writing it would destroy the input"), "--out {t}: {}", r.stderr);
        }
    }
    let r = run_str(&["golden", "resample", os_, "--step", "1e-5", "--out", os_], QUICK);
    check_run("resample --out self", &r, &[1]);
    let r = run_str(&["golden", "resample", ds, "--step", "1e-5", "--out", ds], QUICK);
    check_run("resample --out DIR", &r, &[1]);
    assert_eq!(snapshot(&[&d, &other]), before, "an input changed");
    // a fresh path is fine, and the inputs stay as they were
    let fresh = dir.join("fresh.csv");
    let r = run_str(&["golden", "resample", ds, "--step", "1e-5", "--out", fresh.to_str().unwrap()], QUICK);
    check_run("resample to a new file", &r, &[0]);
    assert_eq!(snapshot(&[&d, &other]), before, "an input changed");
    let _ = std::fs::remove_dir_all(dir);
}

/// A finite curve spanning `[0, 1.7e308]` (values near ±`f64::MAX`) diffs and draws its overlay
/// in well under a second (it never ended before), labels readable; a table of 100,001 columns
/// is read, compared column by column (`--all`) and resampled in seconds (its cost grew with the
/// square of the columns). Time limits are generous for the shared 2-core machine: the runs
/// take 0.05 s and about 2 s there.
#[test]
fn huge_ranges_and_wide_tables_cost_linear_time() {
    let dir = scratch("linear");
    let (a, b) = (dir.join("a.csv"), dir.join("b.csv"));
    std::fs::write(&a, "x,y\n0,0\n1.00000000e308,1.70000000e308\n1.70000000e308,-1.70000000e308\n").unwrap();
    std::fs::write(&b, "x,y\n0,0\n1.00000000e308,1.20000000e308\n1.70000000e308,-1.70000000e308\n").unwrap();
    let svg = dir.join("o.svg");
    let r =
        run_str(&["golden", "diff", a.to_str().unwrap(), b.to_str().unwrap(), "--svg", svg.to_str().unwrap()], QUICK);
    check_run("diff --svg of [0, 1.7e308]", &r, &[1]);
    assert!(r.seconds < 5.0, "{:.1} s", r.seconds);
    assert!(r.stdout.contains("old 1.7e308, new 1.2e308, Δ −5e307 (−29.412%)"), "{}", r.stdout);
    let text = std::fs::read_to_string(&svg).unwrap();
    assert!(text.len() < 200_000, "{} bytes", text.len());
    if let Some(why) = unreadable(&text) {
        panic!("SVG: {why}");
    }
    assert!(text.contains(">1.7e308<") || text.contains("1.7e308"), "ticks in data units");
    // 100,001 columns, 3 rows
    let wide = dir.join("wide.csv");
    let n = 100_001;
    let mut s = String::from("x");
    for k in 0..n {
        s.push_str(&format!(",c{k}"));
    }
    s.push('\n');
    for r in 0..3 {
        s.push_str(&r.to_string());
        for k in 0..n {
            s.push_str(&format!(",{}", r * k));
        }
        s.push('\n');
    }
    std::fs::write(&wide, s).unwrap();
    let w = wide.to_str().unwrap();
    let r = run_str(&["golden", "diff", w, w, "--all"], Duration::from_secs(60));
    check_run("diff --all of 100,001 columns", &r, &[0]);
    assert!(r.seconds < 20.0, "{:.1} s", r.seconds);
    assert_eq!(r.stdout.lines().filter(|l| l.contains(" against x: all 3 points agree")).count(), n);
    eprintln!("100,001 columns: diff --all {:.2} s ({} bytes of report)", r.seconds, r.stdout.len());
    let r = run_str(&["golden", "diff", w, w, "--y", "c100000"], QUICK);
    check_run("diff of the last of 100,001 columns", &r, &[0]);
    assert!(r.seconds < 5.0, "{:.1} s", r.seconds);
    let out = dir.join("wide-golden.csv");
    let r =
        run_str(&["golden", "resample", w, "--step", "0.5", "--out", out.to_str().unwrap()], Duration::from_secs(60));
    check_run("resample of 100,001 columns", &r, &[0]);
    assert!(r.seconds < 20.0, "{:.1} s", r.seconds);
    eprintln!("100,001 columns: resample {:.2} s", r.seconds);
    let _ = std::fs::remove_dir_all(dir);
}

/// `summary.json` that is not an object, holds a reviewed field of the wrong type, or a key
/// twice: an error naming it (exit 2). `{}`: an empty summary, so every golden entry is missing
/// (exit 1, each listed).
#[test]
fn malformed_summaries_are_errors_and_an_empty_one_differs() {
    let dir = scratch("summary");
    let d = dir.join("run");
    run_dir(&d);
    let ds = d.to_str().unwrap();
    for (json, needle) in [
        ("[]", "is an array, not a JSON object"),
        ("null", "is null, not a JSON object"),
        ("\"peak\"", "is a text, not a JSON object"),
        ("{\"peak_force_n\": 1, \"peak_force_n\": 2}", "key `peak_force_n` given twice"),
        ("{\"peak_force_n\": null}", "`peak_force_n` is null"),
        ("{\"rate\": [0.05]}", "`rate` is an array; an object is expected"),
        ("{\"bonds_broken\": {\"tensile\": 3}}", "`bonds_broken` is an object"),
        ("{", "EOF while parsing"),
    ] {
        std::fs::write(d.join("summary.json"), json).unwrap();
        let r = run_str(&["golden", "diff", GOLDEN, ds], QUICK);
        check_run(json, &r, &[2]);
        assert!(r.stderr.contains(needle) && r.stderr.contains("summary.json"), "{json}: {}", r.stderr);
    }
    std::fs::write(d.join("summary.json"), "{}").unwrap();
    let r = run_str(&["golden", "diff", GOLDEN, ds], QUICK);
    check_run("{}", &r, &[1]);
    assert!(r.stdout.contains("summary: 29 of 29 entries differ"), "{}", r.stdout);
    assert!(r.stdout.contains("peak_force_n") && r.stdout.contains("(absent)"), "{}", r.stdout);
    let r = run_str(&["golden", "diff", GOLDEN, ds, "--no-summary"], QUICK);
    check_run("{} --no-summary", &r, &[0]);
    assert!(r.stdout.contains("summary not compared (--no-summary)"), "{}", r.stdout);
    let _ = std::fs::remove_dir_all(dir);
}

// ------------------------------------------------------------------ mutations of a golden file

/// A cell value at a boundary or malformed.
fn odd_cell(rng: &mut Pcg64) -> String {
    const POOL: [&str; 22] = [
        "NaN",
        "nan",
        "inf",
        "-inf",
        "infinity",
        "1e308",
        "-1.7976931348623157e308",
        "1e309",
        "5e-324",
        "-0",
        "0",
        "",
        " ",
        "x",
        "1e",
        "1.2.3",
        "0x10",
        "1_000",
        "+.5",
        "9e99999999999999999999",
        "\"3\"",
        "1,5",
    ];
    match rng.random_range(0..4) {
        0 => "9".repeat(rng.random_range(20..400)),
        1 => format!("0.{}1", "0".repeat(rng.random_range(10..400))),
        _ => POOL[rng.random_range(0..POOL.len())].to_string(),
    }
}

/// One mutation of a golden file's text.
fn mutate(text: &str, rng: &mut Pcg64) -> String {
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    let n = lines.len();
    let k = rng.random_range(0..n);
    match rng.random_range(0..12) {
        // a cell replaced
        0..=3 => {
            let mut cells: Vec<String> = lines[k].split(',').map(str::to_string).collect();
            let c = rng.random_range(0..cells.len());
            cells[c] = odd_cell(rng);
            lines[k] = cells.join(",");
        }
        // a line duplicated (a summary key twice, a repeated x), dropped, or two swapped
        4 => lines.insert(k, lines[k].clone()),
        5 => {
            lines.remove(k);
        }
        6 => {
            let j = rng.random_range(0..n);
            lines.swap(k, j);
        }
        // the header damaged: a column duplicated or renamed
        7 => {
            if let Some(h) = lines.iter().position(|l| !l.starts_with('#')) {
                let mut cells: Vec<String> = lines[h].split(',').map(str::to_string).collect();
                let c = rng.random_range(0..cells.len());
                let d = rng.random_range(0..cells.len());
                cells[c] = if rng.random_bool(0.5) { cells[d].clone() } else { odd_cell(rng) };
                lines[h] = cells.join(",");
            }
        }
        // a summary value damaged
        8 => {
            if let Some(s) = lines.iter().position(|l| l.starts_with("# peak")) {
                lines[s] = format!("# peak_force_n = {}", odd_cell(rng));
            }
        }
        // the file truncated, or raw bytes
        9 => lines.truncate(k),
        10 => {
            let at = rng.random_range(0..=lines[k].len().min(1));
            lines[k].insert_str(at, "\u{feff}\r\t\0");
        }
        _ => {
            // every x of a stretch set to one value (a tall vertical drop)
            let x = lines[k].split(',').next().unwrap_or("0").to_string();
            for l in lines.iter_mut().skip(k).take(rng.random_range(1..50)) {
                if !l.starts_with('#')
                    && let Some((_, rest)) = l.split_once(',')
                {
                    *l = format!("{x},{rest}");
                }
            }
        }
    }
    let mut s = lines.join("\n");
    s.push('\n');
    s
}

/// Parse, compare (both ways, every column and the default one), write the text and the
/// overlay: an error or a verdict, never a panic; every message readable.
fn exercise(old: &str, new: &str, draw: bool) -> Result<(), String> {
    let (a, b) = match (Table::parse(old, "OLD"), Table::parse(new, "NEW")) {
        (Ok(a), Ok(b)) => (a, b),
        (Err(e), _) | (_, Err(e)) => return unreadable(&e.to_string()).map_or(Ok(()), Err),
    };
    let x = "strip_displacement_m";
    for (p, q) in [(&a, &b), (&b, &a)] {
        let diffs = [
            golden::diff_all_columns(p, q, x, &DiffOptions::default()),
            golden::diff_tables(p, q, x, &["top_force_n".to_string()], &DiffOptions::default()),
        ];
        for d in diffs {
            match d {
                Ok(d) => {
                    if let Some(why) = unreadable(&d.text()) {
                        return Err(why);
                    }
                    if draw {
                        let svg = golden::overlay_svg(&d.curves[0], "old", "new").map_err(|e| e.to_string())?;
                        if let Some(why) = unreadable(&svg) {
                            return Err(format!("SVG: {why}"));
                        }
                    }
                }
                Err(e) => {
                    if let Some(why) = unreadable(&e.to_string()) {
                        return Err(why);
                    }
                }
            }
        }
    }
    Ok(())
}

/// 250 seeded mutations of `golden/idt/ci_mix1_seed7.csv` against the file itself, in process
/// (every tenth also drawn as an overlay).
#[test]
fn mutated_golden_files_never_panic() {
    let golden_text = std::fs::read_to_string(GOLDEN).unwrap();
    let (mut errors, mut verdicts) = (0, 0);
    for seed in 0..250u64 {
        let mut rng = Pcg64::seed_from_u64(seed);
        let mut text = mutate(&golden_text, &mut rng);
        if rng.random_bool(0.3) {
            text = mutate(&text, &mut rng);
        }
        let result = catch_unwind(AssertUnwindSafe(|| exercise(&golden_text, &text, seed % 10 == 0)));
        match result {
            Ok(Ok(())) => {}
            Ok(Err(why)) => panic!("seed {seed}: {why}"),
            Err(_) => panic!("seed {seed}: a panic; the input:\n{}", &text[..text.len().min(3000)]),
        }
        match Table::parse(&text, "m") {
            Ok(_) => verdicts += 1,
            Err(_) => errors += 1,
        }
    }
    eprintln!("mutations: {verdicts} parsed, {errors} refused by the parser");
    assert!(verdicts > 50 && errors > 20, "the mutations reach both outcomes");
}

/// 16 of those mutations through the binary (`diff` both ways with `--all --svg`, `resample`),
/// the inputs unchanged.
#[test]
fn mutated_golden_files_through_the_binary() {
    let dir = scratch("binary");
    let golden_text = std::fs::read_to_string(GOLDEN).unwrap();
    let reference = dir.join("golden.csv");
    std::fs::write(&reference, &golden_text).unwrap();
    for seed in 0..16u64 {
        let mut rng = Pcg64::seed_from_u64(1000 + seed);
        let m = dir.join(format!("m{seed}.csv"));
        std::fs::write(&m, mutate(&golden_text, &mut rng)).unwrap();
        let before = snapshot(&[&reference, &m]);
        let (g, ms) = (reference.to_str().unwrap(), m.to_str().unwrap());
        let svg = dir.join("o.svg");
        for (old, new) in [(g, ms), (ms, g)] {
            let r = run_str(&["golden", "diff", old, new, "--all", "--svg", svg.to_str().unwrap()], QUICK);
            check_run(&format!("seed {seed} diff {old} {new}"), &r, &[0, 1, 2]);
        }
        let out = dir.join("out.csv");
        let r = run_str(&["golden", "resample", ms, "--step", "1e-5", "--out", out.to_str().unwrap()], QUICK);
        check_run(&format!("seed {seed} resample"), &r, &[0, 1]);
        assert_eq!(snapshot(&[&reference, &m]), before, "seed {seed}: an input changed");
    }
    let _ = std::fs::remove_dir_all(dir);
}
