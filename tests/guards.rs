//! The reliability promises of the newer commands (issue 16), one test per example of the issue:
//! inputs are never overwritten (the input/output guard, `hcpdem::fsio::Guard`), every
//! multi-file output is one atomic set (checked with real failures: a file-size limit that makes
//! a write fail with `EFBIG`, a `SIGXFSZ` kill, a `SIGINT` mid-campaign — the old set must be
//! byte-identical afterwards), every accepted run has a pre-checked cost, degenerate inputs are
//! refused with the physical reason, the DEM reduces its step instead of failing, and errors are
//! in the user's words (conflicting options are usage errors, exit status 2).
//!
//! The runs are tiny (balls of R = 2 mm, 0.2 mm of strip travel: about a second each).

use std::collections::BTreeMap;
use std::io::Read as _;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::sync::OnceLock;
use std::time::{Duration, Instant};

use hcpdem::lab::{self, IdtTest};
use hcpdem::scene::IdtScene;

/// How a run of the binary ended.
#[derive(Debug)]
pub struct Out {
    pub code: Option<i32>,
    pub stdout: String,
    pub stderr: String,
    pub seconds: f64,
}

/// Run `cmd` (stdout and stderr captured) with a deadline of 120 s (killed past it: a failure).
fn finish(mut cmd: Command) -> Out {
    let mut child = cmd.stdin(Stdio::null()).stdout(Stdio::piped()).stderr(Stdio::piped()).spawn().expect("spawn");
    let (mut o, mut e) = (child.stdout.take().unwrap(), child.stderr.take().unwrap());
    let to = std::thread::spawn(move || {
        let mut s = String::new();
        let _ = o.read_to_string(&mut s);
        s
    });
    let te = std::thread::spawn(move || {
        let mut s = String::new();
        let _ = e.read_to_string(&mut s);
        s
    });
    let start = Instant::now();
    let status = loop {
        if let Some(st) = child.try_wait().unwrap() {
            break st;
        }
        if start.elapsed() > Duration::from_secs(120) {
            let _ = child.kill();
            panic!("{cmd:?} did not end within 120 s");
        }
        std::thread::sleep(Duration::from_millis(5));
    };
    Out {
        code: status.code(),
        stdout: to.join().unwrap(),
        stderr: te.join().unwrap(),
        seconds: start.elapsed().as_secs_f64(),
    }
}

fn bin() -> &'static str {
    env!("CARGO_BIN_EXE_hcpdem")
}

/// `hcpdem ARGS`.
pub fn hcpdem(args: &[&str]) -> Out {
    let mut c = Command::new(bin());
    c.args(args);
    finish(c)
}

/// `hcpdem ARGS` under `sh -c 'PRELUDE; exec hcpdem ARGS'` (a `ulimit`, a `trap`).
fn hcpdem_under(prelude: &str, args: &[&str]) -> Out {
    let mut c = Command::new("sh");
    c.arg("-c").arg(format!("{prelude}; exec \"$0\" \"$@\"")).arg(bin()).args(args);
    finish(c)
}

/// A fresh scratch directory.
pub fn scratch(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("hcpdem-guards-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Every file under `dir` (recursively, hidden ones too) with its bytes: equal trees are
/// byte-identical sets.
pub fn tree(dir: &Path) -> BTreeMap<PathBuf, Vec<u8>> {
    let mut out = BTreeMap::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                stack.push(p);
            } else {
                out.insert(p.strip_prefix(dir).unwrap().to_path_buf(), std::fs::read(&p).unwrap());
            }
        }
    }
    out
}

/// No staging or old-set sibling of `dir` left in its parent.
fn no_staging_left(dir: &Path) -> bool {
    let name = dir.file_name().unwrap().to_string_lossy().to_string();
    std::fs::read_dir(dir.parent().unwrap())
        .unwrap()
        .all(|e| !e.unwrap().file_name().to_string_lossy().starts_with(&format!(".{name}.hcpdem-")))
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// The tiny IDT every run here uses (R = 2 mm, 0.2 mm of travel).
const TINY: [&str; 4] = ["--ball-radius-m", "0.002", "--max-displacement-m", "2e-4"];

/// An IDT output directory written by `hcpdem idt --out` (made once).
fn idt_output() -> &'static Path {
    static DIR: OnceLock<PathBuf> = OnceLock::new();
    DIR.get_or_init(|| {
        let d = scratch("idt-output").join("D");
        let mut args = vec!["idt", "--out", s(&d)];
        args.extend(TINY);
        let r = hcpdem(&args);
        assert_eq!(r.code, Some(0), "{r:?}");
        d
    })
}

fn box_scene() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("spec/scenes/sec2.1.3_hcp_ks0_5x10.toml")
}

/// The refusal promise: exit 1, an `error:` line containing every one of `words`, no panic.
fn assert_refused(r: &Out, words: &[&str]) {
    assert_eq!(r.code, Some(1), "{r:?}");
    assert!(r.stderr.starts_with("error:") && !r.stderr.contains("panicked"), "{r:?}");
    for w in words {
        assert!(r.stderr.contains(w), "`{w}` not in: {}", r.stderr);
    }
}

// ------------------------------------------------------------------ inputs never overwritten

/// `idt --mix-file D/summary.json --out D`: the mix file lies inside the output set.
#[test]
fn idt_mix_file_inside_out_is_refused() {
    let d = idt_output();
    let before = tree(d);
    let r = hcpdem(&["idt", "--mix-file", s(&d.join("summary.json")), "--out", s(d)]);
    assert_refused(&r, &["--out", "--mix-file", "summary.json", "holds the input"]);
    assert!(r.seconds < 5.0, "refused before the run: {r:?}");
    // through a link to the directory, and a path with `..`
    let link = d.parent().unwrap().join("link-to-D");
    let _ = std::fs::remove_file(&link);
    std::os::unix::fs::symlink(d, &link).unwrap();
    let dotted = d.join("../D/summary.json");
    let r = hcpdem(&["idt", "--mix-file", s(&dotted), "--out", s(&link)]);
    assert_refused(&r, &["holds the input"]);
    assert_eq!(tree(d), before, "the output set is untouched");
}

/// A scene whose `specimen.mix_file` lies inside its `--out`.
#[test]
fn scene_mix_file_inside_out_is_refused() {
    let w = scratch("scene-mix");
    let out = w.join("out");
    std::fs::create_dir(&out).unwrap();
    let mix = out.join("mix.toml");
    let mix_text = "name = \"SMA\"\nsieves_mm = [12.5, 9.5, 4.75, 2.36, 0.075]\npassing_pct = [100, 90, 30, 22, 9]\nasphalt_pct = 6.2\n";
    std::fs::write(&mix, mix_text).unwrap();
    let scene = w.join("idt.toml");
    std::fs::write(&scene, "[specimen]\nmix_file = \"out/mix.toml\"\nball_radius_m = 0.002\n[idt]\n").unwrap();
    let r = hcpdem(&["run", s(&scene), "--solver", "dem", "--out", s(&out)]);
    assert_refused(&r, &["--out", "specimen.mix_file", "mix.toml", "holds the input"]);
    assert_eq!(std::fs::read_to_string(&mix).unwrap(), mix_text);
    // export-lammps --idt of the same scene
    let r = hcpdem(&["export-lammps", "--idt", s(&scene), "--out", s(&out)]);
    assert_refused(&r, &["specimen.mix_file", "holds the input"]);
    assert_eq!(std::fs::read_to_string(&mix).unwrap(), mix_text);
}

/// `export-lammps D/in.lammps --out D`: the scene would be replaced by the deck.
#[test]
fn export_lammps_scene_inside_out_is_refused() {
    let d = scratch("lammps-in").join("D");
    std::fs::create_dir_all(&d).unwrap();
    let scene = d.join("in.lammps");
    std::fs::copy(box_scene(), &scene).unwrap();
    let before = std::fs::read(&scene).unwrap();
    let r = hcpdem(&["export-lammps", s(&scene), "--out", s(&d)]);
    assert_refused(&r, &["SCENE", "--out", "in.lammps", "holds the input"]);
    assert_eq!(std::fs::read(&scene).unwrap(), before);
    assert_eq!(tree(&d).len(), 1, "nothing written beside it");
    // an output file that is the scene (run --contact-forces SCENE)
    let r = hcpdem(&["run", s(&scene), "--contact-forces", s(&scene)]);
    assert_refused(&r, &["--contact-forces", "is the input"]);
    assert_eq!(std::fs::read(&scene).unwrap(), before);
}

// ------------------------------------------------------------------ atomic sets

fn paper_args<'a>(out: &'a str, radius: &'a str, seeds: &'a str) -> Vec<&'a str> {
    vec![
        "idt",
        "--paper",
        "--quick",
        "--seeds",
        seeds,
        "--mixes",
        "1",
        "--laws",
        "table2",
        "--ball-radius-m",
        radius,
        "--max-displacement-m",
        "2e-4",
        "--out",
        out,
    ]
}

/// A failed `idt --paper … --out P` (a write that fails: the file-size limit makes it `EFBIG`)
/// leaves the old campaign byte-identical, with no partial file and no staging directory.
#[test]
fn failed_paper_campaign_leaves_the_old_set() {
    let p = scratch("paper-fail").join("P");
    let r = hcpdem(&paper_args(s(&p), "0.002", "1"));
    assert_eq!(r.code, Some(0), "{r:?}");
    let before = tree(&p);
    assert!(
        before.keys().any(|k| k.ends_with("fig15c.svg")) && before.keys().any(|k| k.ends_with("mix1_seed7/curve.csv"))
    );
    // every file is limited to a few KiB: the first large file of the new set fails to write
    let r = hcpdem_under("trap '' XFSZ; ulimit -f 4", &paper_args(s(&p), "0.002", "1"));
    assert_refused(&r, &["File too large"]);
    assert_eq!(tree(&p), before, "the old campaign is whole");
    assert!(no_staging_left(&p));
}

/// `SIGINT` in the middle of a campaign of another radius: the old campaign stays whole (no
/// paper.json of one radius beside run directories of another).
#[test]
fn interrupted_paper_campaign_leaves_the_old_set() {
    let p = scratch("paper-int").join("P");
    let r = hcpdem(&paper_args(s(&p), "0.002", "1"));
    assert_eq!(r.code, Some(0), "{r:?}");
    let before = tree(&p);
    let mut child = Command::new(bin())
        .args(paper_args(s(&p), "0.0022", "3"))
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    // wait until the first run of the new campaign is in its staging directory, then interrupt
    let parent = p.parent().unwrap().to_path_buf();
    let start = Instant::now();
    let staged_run = || {
        std::fs::read_dir(&parent).unwrap().flatten().any(|e| {
            e.file_name().to_string_lossy().starts_with(".P.hcpdem-staging-")
                && e.path().join("table2/mix1_seed7/summary.json").exists()
        })
    };
    while !staged_run() {
        assert!(start.elapsed() < Duration::from_secs(60), "the campaign never staged its first run");
        assert!(child.try_wait().unwrap().is_none(), "the campaign ended before it could be interrupted");
        std::thread::sleep(Duration::from_millis(2));
    }
    // SAFETY: signalling our own child.
    assert_eq!(unsafe { libc::kill(child.id() as libc::pid_t, libc::SIGINT) }, 0);
    let status = child.wait().unwrap();
    assert!(status.code().is_none(), "the campaign was interrupted: {status:?}");
    assert_eq!(tree(&p), before, "the old campaign is whole");
    let summary = String::from_utf8(before[Path::new("table2/mix1_seed7/summary.json")].clone()).unwrap();
    assert!(summary.contains("\"ball_radius_m\": 0.002,"), "{summary}");
    // the next campaign removes the interrupted one's staging directory
    let r = hcpdem(&paper_args(s(&p), "0.002", "1"));
    assert_eq!(r.code, Some(0), "{r:?}");
    assert!(no_staging_left(&p));
}

/// `export-lammps` on a "full disk" (a write fails with `EFBIG`, or `SIGXFSZ` kills the run
/// mid-write) leaves the old deck whole: never a truncated data.lammps beside the old in.lammps.
#[test]
fn export_lammps_on_a_full_disk_leaves_the_old_deck() {
    let l = scratch("lammps-full").join("L");
    let r = hcpdem(&["export-lammps", s(&box_scene()), "--out", s(&l)]);
    assert_eq!(r.code, Some(0), "{r:?}");
    let before = tree(&l);
    let bigger = Path::new(env!("CARGO_MANIFEST_DIR")).join("spec/scenes/sec2.1.3_hcp_ks0_20x40.toml");
    let r = hcpdem_under("trap '' XFSZ; ulimit -f 4", &["export-lammps", s(&bigger), "--out", s(&l)]);
    assert_refused(&r, &["File too large"]);
    assert_eq!(tree(&l), before);
    assert!(no_staging_left(&l));
    let r = hcpdem_under("ulimit -f 4", &["export-lammps", s(&bigger), "--out", s(&l)]);
    assert_eq!(r.code, None, "killed by SIGXFSZ mid-write: {r:?}");
    assert_eq!(tree(&l), before);
    // a deck directory LAMMPS has run in holds files hcpdem did not write: refused, kept
    std::fs::write(l.join("log.lammps"), b"LAMMPS output").unwrap();
    let r = hcpdem(&["export-lammps", s(&box_scene()), "--out", s(&l)]);
    assert_refused(&r, &["log.lammps", "hcpdem did not write"]);
    assert_eq!(std::fs::read(l.join("log.lammps")).unwrap(), b"LAMMPS output");
}

// ------------------------------------------------------------------ bounded costs

/// `idt --rate-mm-per-s 1e-6` (about 1e14 steps at the paper's size) is refused with the
/// estimate; a budget given with `--max-steps` accepts its cost (and ends NOT FINISHED, exit 3).
#[test]
fn idt_slow_rate_is_refused_with_the_estimate() {
    let r = hcpdem(&["idt", "--rate-mm-per-s", "1e-6"]);
    assert_refused(&r, &["needs about 9.577e13 steps", "1e9", "--rate-mm-per-s", "--max-steps"]);
    let r = hcpdem(&["idt", "--rate-mm-per-s", "1e-6", "--ball-radius-m", "0.002", "--max-steps", "300"]);
    assert_eq!(r.code, Some(3), "{r:?}");
    assert!(r.stdout.starts_with("NOT FINISHED") && r.stdout.contains("after 300 steps"), "{r:?}");
}

/// `/dev/zero` (or a pipe, a directory, a file over the cap) as a scene or a mix file is refused
/// before a byte is read.
#[test]
fn non_regular_and_huge_inputs_are_refused() {
    let w = scratch("dev-zero");
    let scene = w.join("idt.toml");
    std::fs::write(&scene, "[specimen]\nmix_file = \"/dev/zero\"\n[idt]\n").unwrap();
    let huge = w.join("huge.toml");
    std::fs::File::create(&huge).unwrap().set_len(65 << 20).unwrap(); // sparse: nothing to read
    let out = w.join("out");
    for (args, words) in [
        (vec!["idt", "--mix-file", "/dev/zero"], vec!["the mix file", "/dev/zero", "not a regular file"]),
        (vec!["specimen", "--mix-file", "/dev/zero"], vec!["/dev/zero", "not a regular file"]),
        (vec!["run", "/dev/zero"], vec!["the scene file", "not a regular file"]),
        (vec!["export-lammps", "/dev/zero", "--out", s(&out)], vec!["not a regular file"]),
        (vec!["export-lammps", "--idt", "/dev/zero", "--out", s(&out)], vec!["not a regular file"]),
        (vec!["run", s(&scene), "--solver", "dem"], vec!["the mix file", "/dev/zero"]),
        (vec!["run", s(&w)], vec!["directory"]),
        (vec!["run", s(&huge)], vec!["65.00 MiB", "64.00 MiB"]),
    ] {
        let r = hcpdem(&args);
        assert_refused(&r, &words);
        assert!(r.seconds < 10.0, "{args:?}: {r:?}");
    }
    assert!(!out.exists());
    // `check` reports every scene's outcome on stdout and fails
    let r = hcpdem(&["check", "/dev/zero"]);
    assert!(
        r.code == Some(1) && r.stdout.contains("/dev/zero: ERROR") && r.stdout.contains("not a regular file"),
        "{r:?}"
    );
}

/// `idt.rate_mm_per_s = 1e300` with `--allow-dynamic`: the strip would move 5e290 m in one step.
#[test]
fn rate_beyond_the_skin_per_step_is_refused() {
    let mut args = vec!["idt", "--rate-mm-per-s", "1e300", "--allow-dynamic"];
    args.extend(TINY);
    let r = hcpdem(&args);
    assert_refused(&r, &["--rate-mm-per-s", "1e300", "skin", "beyond the displacement limit in one step"]);
}

/// `idt.strip_kn_n_per_m = 1e-300`: its force scale underflows into subnormal numbers.
#[test]
fn strip_stiffness_underflow_is_refused() {
    let w = scratch("strip-kn");
    let scene = w.join("idt.toml");
    std::fs::write(&scene, "[specimen]\nball_radius_m = 0.002\n[idt]\nstrip_kn_n_per_m = 1e-300\n").unwrap();
    let r = hcpdem(&["run", s(&scene), "--solver", "dem"]);
    assert_refused(&r, &["idt.strip_kn_n_per_m", "1e-300", "subnormal"]);
}

/// `--sla-rates -5`, `0`, `1e300` (and a bad second rate) are refused before any run.
#[test]
fn sweep_rates_are_checked_before_any_run() {
    for (rates, words) in [
        ("-5", vec!["--sla-rates (value 1)", "-5", "> 0"]),
        ("0", vec!["--sla-rates (value 1)", "> 0"]),
        ("1e300", vec!["--sla-rates (value 1)", "1e300", "quasi-static"]),
        ("5,-5", vec!["--sla-rates (value 2)"]),
    ] {
        let r = hcpdem(&["idt", "--ball-radius-m", "0.002", "--sla-rates", rates]);
        assert_refused(&r, &words);
        assert!(r.seconds < 10.0, "checked before the static path and the DEM runs: {r:?}");
    }
    let r = hcpdem(&["idt", "--ball-radius-m", "0.002", "--twin-rates", "5,inf"]);
    assert_refused(&r, &["--twin-rates (value 2)"]);
    let r = hcpdem(&["idt", "--ball-radius-m", "0.002", "--strip-sensitivity", "0.0127,0.0999"]);
    assert_refused(&r, &["--strip-sensitivity (value 2, curved strip)", "compression"]);
}

/// A curved strip 99.9 mm wide on a 100 mm disc (its first break at 4,556 % of the peak before):
/// refused with the physical reason; Hondros' factor on both sides of the limit.
#[test]
fn curved_strip_wider_than_the_disc_allows_is_refused() {
    let r = hcpdem(&["idt", "--ball-radius-m", "0.002", "--strip-width-m", "0.0999"]);
    assert_refused(&r, &["--strip-width-m", "0.0999", "centre is in compression", "--strip flat"]);
    let scene = |shape: &str, w: f64| {
        IdtScene::from_toml(&format!(
            "[specimen]\nball_radius_m = 0.002\n[idt]\nstrip = \"{shape}\"\nstrip_width_m = {w:e}\n"
        ))
        .unwrap()
    };
    let widest = lab::max_curved_strip_width_m(0.1);
    // the limit: factor 0.9 (bisection to 1e-12 of D), 0.2893·D; ASTM's 12.7 mm gives 0.981
    assert!((lab::curved_strip_centre_factor(widest, 0.1) - 0.9).abs() < 1e-9);
    assert!((widest / 0.1 - 0.2893).abs() < 1e-4, "{widest}");
    assert!((lab::curved_strip_centre_factor(0.0127, 0.1) - 0.9811).abs() < 1e-4);
    assert!(lab::curved_strip_centre_factor(0.0999, 0.1) < 0.0);
    assert!(IdtTest::from_scene(&scene("curved", 0.0254)).is_ok());
    assert!(IdtTest::from_scene(&scene("curved", widest * 0.999)).is_ok());
    let e = IdtTest::from_scene(&scene("curved", widest * 1.001)).unwrap_err().to_string();
    assert!(e.contains("idt.strip_width_m") && e.contains("Hondros"), "{e}");
    // flat platens wider than the contact are a standard test; narrower than a ball is a point load
    assert!(IdtTest::from_scene(&scene("flat", 0.0999)).is_ok());
    let e = IdtTest::from_scene(&scene("flat", 0.0035)).unwrap_err().to_string();
    assert!(e.contains("one ball diameter") && e.contains("specimen.ball_radius_m"), "{e}");
}

/// `--seeds 18446744073709551615` (the seed range overflowed: no run, an empty table, exit 0).
#[test]
fn paper_seed_count_out_of_range_is_refused() {
    for n in ["18446744073709551615", "0", "1001"] {
        let r = hcpdem(&["idt", "--paper", "--seeds", n]);
        assert_refused(&r, &["--seeds", n, "1 to 1000"]);
    }
    let r = hcpdem(&["idt", "--paper", "--mixes", "1,1"]);
    assert_refused(&r, &["--mixes", "twice"]);
}

/// `[dem] dt_s = 1e-300` wrapped the step budget to 99 steps, and `export-lammps --idt` wrote
/// `run 18446744073709551596`: now both refuse with the estimate, as does a box scene.
#[test]
fn tiny_time_step_is_refused_not_wrapped() {
    let w = scratch("tiny-dt");
    let idt = w.join("idt.toml");
    std::fs::write(&idt, "[specimen]\nball_radius_m = 0.002\n[idt]\n[dem]\ndt_s = 1e-300\n").unwrap();
    let r = hcpdem(&["run", s(&idt), "--solver", "dem"]);
    assert_refused(&r, &["needs about 2.2e299 steps", "idt.max_steps"]);
    let r = hcpdem(&["export-lammps", "--idt", s(&idt), "--out", s(&w.join("L"))]);
    assert_refused(&r, &["needs about 2.2e299 steps"]);
    assert!(!w.join("L").exists());
    let bx = w.join("box.toml");
    std::fs::write(&bx, std::fs::read_to_string(box_scene()).unwrap() + "\n[dem]\ndt_s = 1e-300\n").unwrap();
    for args in [vec!["export-lammps", s(&bx), "--out", s(&w.join("L"))], vec!["run", s(&bx), "--solver", "dem"]] {
        let r = hcpdem(&args);
        assert_refused(&r, &["steps", "max_steps"]);
    }
    // a deck that is written has every `run` count within LAMMPS's 64-bit signed range
    let r = hcpdem(&["export-lammps", s(&box_scene()), "--out", s(&w.join("L"))]);
    assert_eq!(r.code, Some(0), "{r:?}");
    let input = std::fs::read_to_string(w.join("L/in.lammps")).unwrap();
    for line in input.lines().filter(|l| l.starts_with("run ")) {
        let n: u64 = line.split_whitespace().nth(1).unwrap().parse().unwrap();
        assert!(n < 1 << 40, "{line}");
    }
}

/// `calibrate --young-pa 1e120` printed T_f = 0, E = 0, ν = NaN: now refused naming the flag,
/// and every modulus in the accepted range calibrates to itself.
#[test]
fn calibrate_out_of_scale_modulus_is_refused() {
    let r = hcpdem(&["calibrate", "--young-pa", "1e120"]);
    assert_refused(&r, &["--young-pa", "1e120", "1e15"]);
    assert!(!r.stderr.contains("NaN"));
    use hcpdem::calibrate::{Flavour, Macro, Plane, calibrate};
    for e in [1e-3, 1.0, 3e8, 2e10, 1e15] {
        let m = Macro {
            young_pa: e,
            poisson: 0.2,
            tensile_strength_pa: 1e-3f64.max(e * 1e-3),
            shear_strength_pa: 1e-3f64.max(e * 2e-3),
            friction: 0.5,
            radius_m: 1e-3,
            thickness_m: 0.05,
        };
        let micro = calibrate(hcpdem::lattice::LatticeKind::Hcp, &m, Flavour::Exact { plane: Plane::Stress }).unwrap();
        // exact theory inverted: the lattice's modulus is the asked one to rounding (1e-12)
        assert!((micro.achieved_young_pa / e - 1.0).abs() < 1e-12, "{e}: {micro:?}");
        assert!((micro.achieved_poisson - 0.2).abs() < 1e-12 && micro.tensile_n > 0.0, "{e}: {micro:?}");
    }
}

// ------------------------------------------------------------------ the user's words

/// Errors name the flag given (`--ball-radius-m`, `--strip-width-m`), never an option the command
/// lacks (`--cutoff-mm`) or an internal name (`walls[0].normal ('top_strip_0')`); a scene file's
/// errors name its keys.
#[test]
fn idt_errors_name_the_users_flags_and_keys() {
    let r = hcpdem(&["idt", "--ball-radius-m", "0.003"]);
    assert_refused(&r, &["--ball-radius-m", "0.003", "2.36 mm"]);
    assert!(!r.stderr.contains("cutoff"), "{r:?}");
    let r = hcpdem(&["idt", "--strip-width-m", "1e-300"]);
    assert_refused(&r, &["--strip-width-m", "1e-300", "one ball diameter", "--ball-radius-m"]);
    assert!(!r.stderr.contains("walls[") && !r.stderr.contains("top_strip"), "{r:?}");
    let r = hcpdem(&["idt", "--rate-mm-per-s", "500"]);
    assert_refused(&r, &["--rate-mm-per-s", "quasi-static", "--allow-dynamic"]);
    assert!(!r.stderr.contains("idt.allow_dynamic"), "{r:?}");
    let w = scratch("words");
    let scene = w.join("idt.toml");
    std::fs::write(&scene, "[specimen]\nball_radius_m = 0.003\n[idt]\n").unwrap();
    let r = hcpdem(&["run", s(&scene), "--solver", "dem"]);
    assert_refused(&r, &["specimen.ball_radius_m"]);
    assert!(!r.stderr.contains("--ball-radius-m"), "{r:?}");
    let r = hcpdem(&["specimen", "--ball-radius-m", "0.003"]);
    assert_refused(&r, &["--cutoff-mm", "--ball-radius-m"]);
}

/// Conflicting modes are usage errors (exit status 2), not silently ignored.
#[test]
fn conflicting_options_are_usage_errors() {
    let scene = box_scene();
    let idt = Path::new(env!("CARGO_MANIFEST_DIR")).join("spec/scenes/idt/idt_ci_mix1_seed7.toml");
    let w = scratch("usage");
    let (o, h) = (w.join("o"), w.join("h.csv"));
    let cases: Vec<Vec<&str>> = vec![
        vec!["idt", "--twin-rates", "5", "--sla-rates", "5"],
        vec!["idt", "--twin-rates", "5", "--strip-sensitivity", "0.01"],
        vec!["idt", "--sla-rates", "5", "--strip-sensitivity", "0.01"],
        vec!["idt", "--paper", "--twin-rates", "5"],
        vec!["idt", "--paper", "--seed", "3"],
        vec!["idt", "--paper", "--mix", "2"],
        vec!["idt", "--paper", "--mix-file", "m.toml"],
        vec!["idt", "--mix", "2", "--mix-file", "m.toml"],
        vec!["idt", "--profile", "--sla-rates", "5"],
        vec!["idt", "--profile", "--twin-rates", "5"],
        vec!["idt", "--profile", "--strip-sensitivity", "0.01"],
        vec!["idt", "--profile", "--paper"],
        vec!["idt", "--allow-unconverged", "--paper"],
        vec!["idt", "--twin-rates", "5", "--out", "x"],
        vec!["idt", "--strip-sensitivity", "0.01", "--out", "x"],
        vec!["idt", "--strip-sensitivity", "0.01", "--strip-width-m", "0.02"],
        vec!["idt", "--twin-strength-scale", "2"],
        vec!["idt", "--sla-rates", "5", "--twin-strength-scale", "2"],
        vec!["idt", "--seeds", "3"],
        vec!["idt", "--seeds", "3", "--seed", "5"],
        vec!["idt", "--resume", "--out", "x"],
        vec!["export-lammps", "--mix", "2", "--bench-balls", "10", "--out", "x"],
        vec!["export-lammps", "--unbreakable", "--bench-balls", "10", "--out", "x"],
        vec!["export-lammps", "--bench-steps", "5", "--specimen", "--out", "x"],
        vec!["export-lammps", "--idt", "a.toml", "--specimen", "--out", "x"],
        vec!["run", s(&scene), "--out", s(&o)],
        vec!["run", s(&scene), "--history", s(&h)],
        vec!["run", s(&idt), "--solver", "dem", "--history", s(&h)],
        vec!["run", s(&idt), "--solver", "dem", "--contact-forces", s(&h)],
    ];
    for args in cases {
        let r = hcpdem(&args);
        assert_eq!(r.code, Some(2), "hcpdem {args:?}: {r:?}");
        assert!(r.stderr.starts_with("error:"), "{args:?}: {r:?}");
    }
    assert!(!o.exists() && !h.exists() && !Path::new("x").exists());
}

/// Numbers in messages are readable: `1e300`, never 300 digits; derived quantities to 4 digits;
/// never `NaNe0`.
#[test]
fn numbers_in_messages_are_readable() {
    let w = scratch("numbers");
    let scene = w.join("idt.toml");
    std::fs::write(
        &scene,
        "[specimen]\nball_radius_m = 0.002\n[idt]\nstrip_kn_n_per_m = 1e20\nmax_displacement_m = 1e-300\n",
    )
    .unwrap();
    for args in [
        vec!["idt", "--rate-mm-per-s", "1e300", "--allow-dynamic"],
        vec!["idt", "--strip-width-m", "1e300"],
        vec!["idt", "--rate-mm-per-s", "1.7976931348623157e308", "--allow-dynamic"],
        vec!["calibrate", "--young-pa", "1e300"],
        vec!["calibrate", "--radius-m", "5e-324"],
        vec!["run", s(&scene), "--solver", "dem"],
    ] {
        let r = hcpdem(&args);
        assert_eq!(r.code, Some(1), "{args:?}: {r:?}");
        let longest = r.stderr.split(|c: char| !c.is_ascii_digit()).map(str::len).max().unwrap_or(0);
        assert!(longest <= 17, "{args:?}: a {longest}-digit number in {}", r.stderr);
        assert!(!r.stderr.contains("NaNe") && !r.stderr.contains("inf "), "{args:?}: {}", r.stderr);
    }
}

// ------------------------------------------------------------------ the DEM's own step

/// A mastic-only disc at 500 mm/s stopped with "time step > critical after new contacts formed":
/// now the step is reduced to the run's fraction of the new critical step, the run completes,
/// the reduction is reported (summary, JSON, text), and the same input gives the same bits.
#[test]
fn mastic_only_disc_at_500_mm_per_s_reduces_its_step() {
    let w = scratch("mastic");
    let mix = w.join("fine.toml");
    std::fs::write(
        &mix,
        "name = \"fine\"\nsieves_mm = [2.36, 1.18, 0.075]\npassing_pct = [100, 40, 5]\nasphalt_pct = 6\n",
    )
    .unwrap();
    let scene = IdtScene::from_toml(&format!(
        "[specimen]\nmix_file = \"{}\"\nball_radius_m = 0.002\n[idt]\nrate_mm_per_s = 500.0\nallow_dynamic = true\n",
        mix.display()
    ))
    .unwrap();
    let test = IdtTest::from_scene(&scene).unwrap();
    let run = || lab::run_idt(&test, test.setup(|_| {}).unwrap(), &mut lab::Quiet).unwrap();
    let (a, b) = (run(), run());
    let s = &a.summary;
    assert!(s.dt_reductions >= 1, "{s:?}");
    let dt0 = s.initial_dt_s.unwrap();
    assert!(s.dt_s < dt0, "{s:?}");
    // the run's fraction of the critical step is kept (0.8 = dem.dt_factor) to rounding
    assert!((s.dt_s / s.dt_crit_s - 0.8).abs() < 1e-12, "{s:?}");
    assert!(s.stop != "max_steps", "the budget is stretched with the step: {}", s.stop);
    assert_eq!(a.summary.final_state_digest, b.summary.final_state_digest, "deterministic");
    assert_eq!(a.summary.dt_s.to_bits(), b.summary.dt_s.to_bits());
    let json = serde_json::to_value(s).unwrap();
    assert_eq!(json["dt_reductions"], serde_json::json!(s.dt_reductions));
    let text = hcpdem::report::idt_text(s);
    assert!(text.contains("time step        reduced"), "{text}");
    // every quantity consistent: a first break never above the largest load, no −0
    if let Some(fb) = &s.first_break {
        assert!(fb.load_n <= s.peak_force_any_step_n, "{s:?}");
    }
    assert!(!text.contains("-0.000000e0"), "{text}");
    let line = text.lines().find(|l| l.starts_with("first break")).unwrap();
    let pct: f64 = line.split('(').nth(1).unwrap().split('%').next().unwrap().parse().unwrap();
    assert!(pct <= 100.0, "{line}");
    // a run that never meets the condition reports nothing (its JSON has no such key)
    let plain = IdtScene::from_toml("[specimen]\nball_radius_m = 0.002\n[idt]\nmax_displacement_m = 2e-4\n").unwrap();
    let t = IdtTest::from_scene(&plain).unwrap();
    let r = lab::run_idt(&t, t.setup(|_| {}).unwrap(), &mut lab::Quiet).unwrap();
    assert_eq!(r.summary.dt_reductions, 0);
    let json = serde_json::to_value(&r.summary).unwrap();
    assert!(json.get("dt_reductions").is_none() && json.get("initial_dt_s").is_none(), "{json}");
}

/// A seated strip touches the specimen without overlapping it (the test starts at zero load):
/// at R = 2 mm the bottom strip of the default 8 segments overlapped a ball by 2.5e-7 m (a 180 N
/// preload), a single-segment strip by 1.6 mm; both are now moved clear (1e-9 R).
#[test]
fn seated_strips_never_start_overlapping() {
    for (segments, width) in [(8, 0.0127), (1, 0.025)] {
        let scene = IdtScene::from_toml(&format!(
            "[specimen]\nball_radius_m = 0.002\n[idt]\nstrip_segments = {segments}\nstrip_width_m = {width}\n"
        ))
        .unwrap();
        let setup = IdtTest::from_scene(&scene).unwrap().setup(|_| {}).unwrap();
        let b = &setup.model.balls;
        for &w in setup.top_walls.iter().chain(&setup.bottom_walls) {
            let wall = &setup.model.walls[w as usize];
            let gap = (0..b.len())
                .map(|k| {
                    hcpdem::dynamics::wall_gap(
                        [b.x_m[k], b.y_m[k]],
                        b.radius_m[k],
                        wall.point_m,
                        wall.normal,
                        wall.segment_m,
                    )
                    .0
                })
                .fold(f64::INFINITY, f64::min);
            assert!(
                gap >= -1e-9 * 0.002,
                "{segments} segments, {width} m: wall {} overlaps by {:e} m",
                wall.name,
                -gap
            );
        }
    }
}
