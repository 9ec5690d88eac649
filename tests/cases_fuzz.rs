//! Hostile results files through `check --results` (issue 15 §2, issue 16): ambiguous files are
//! errors naming the line or key, incomplete files fail with their own exit status, the compact
//! and gzip forms grade exactly like the long form, reads are capped and refuse non-regular files,
//! mutated files never panic, and no input file changes.

use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::process::Command;

use hcpdem::cases::{self, GradeOptions, Method, NeutralCase, Overall, ResultRow, Results, Verdict};

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("hcpdem-cases-fuzz-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).expect("scratch dir");
    d
}

const ID: &str = "scene.sec2.2.3_hcp_ks_eq_kn_5x10";

/// The oracle's own answers for `ID`: scalars and every contact force.
fn exact_rows() -> (NeutralCase, Vec<ResultRow>) {
    let (n, _) = NeutralCase::of(&cases::find(ID).expect("suite").expect("case")).expect("neutral");
    let e = &n.expected;
    let row = |q: String, value: f64| ResultRow { case: ID.into(), quantity: q, value };
    let mut rows = vec![
        row("apparent_modulus_pa".into(), e.apparent_modulus_pa),
        row("top_wall_force_n".into(), e.top_wall_force_n),
    ];
    for (k, c) in n.contacts.iter().enumerate() {
        rows.push(row(format!("contact.{}.{}.fn_n", c.i, c.j), e.contact_fn_n[k]));
        rows.push(row(format!("contact.{}.{}.fs_n", c.i, c.j), e.contact_fs_n[k]));
    }
    (n, rows)
}

fn subset() -> GradeOptions {
    GradeOptions { cases: Some(vec![ID.into()]), allow_incomplete: false }
}

#[test]
fn duplicate_keys_and_repeated_method_lines_are_errors_naming_them() {
    let rows = r#"[{"case": "a", "quantity": "top_wall_force_n", "value": 1, "value": 2}]"#;
    for (text, needle) in [
        (
            r#"{"method": "static", "method": "dynamic", "results": []}"#.to_string(),
            "duplicate key `method` in the top-level object",
        ),
        (format!(r#"{{"results": {rows}}}"#), "duplicate key `value` in results[0]"),
        (r#"{"results": [], "results": []}"#.into(), "duplicate key `results`"),
        (r#"{"results": [{"case": "a", "quantity": "q", "value": 1, "unit": "N"}]}"#.into(), "unknown key `unit`"),
        (
            "# method: static\ncase,quantity,value\n# method: static\n".into(),
            "line 3: a second `# method:` line (the first is line 1)",
        ),
        ("# method: dynamic\n# method: static\ncase,quantity,value\n".into(), "line 2"),
        ("case,quantity,value\na,b\n".into(), "line 2: expected 3 fields"),
        ("case,i,j,fn_n,fs_n\na,1,x,0,0\n".into(), "line 2: `j` = `x` is not a ball id"),
        ("nonsense\n".into(), "line 1: expected the CSV header"),
        ("{".into(), "not valid JSON"),
    ] {
        let e = cases::parse_results(&text).expect_err(&text).to_string();
        assert!(e.contains(needle), "{text:?}: `{e}` lacks `{needle}`");
    }
    // one statement of the method is fine, in either form
    assert_eq!(cases::parse_results("# method: dynamic\ncase,quantity,value\n").unwrap().method, Method::Dynamic);
}

#[test]
fn compact_gzip_and_long_forms_grade_alike() {
    let (n, rows) = exact_rows();
    let d = scratch("forms");
    let mut long = String::from("# method: static\ncase,quantity,value\n");
    for r in &rows {
        long.push_str(&format!("{},{},{:e}\n", r.case, r.quantity, r.value));
    }
    let mut compact = String::from("case,i,j,fn_n,fs_n\n");
    for (k, c) in n.contacts.iter().enumerate() {
        compact.push_str(&format!(
            "{ID},{},{},{:e},{:e}\n",
            c.i, c.j, n.expected.contact_fn_n[k], n.expected.contact_fs_n[k]
        ));
    }
    let scalars = format!(
        "case,quantity,value\n{ID},apparent_modulus_pa,{:e}\n{ID},top_wall_force_n,{:e}\n",
        n.expected.apparent_modulus_pa, n.expected.top_wall_force_n
    );
    std::fs::write(d.join("long.csv"), &long).unwrap();
    std::fs::write(d.join("scalars.csv"), &scalars).unwrap();
    std::fs::write(d.join("contacts.csv"), &compact).unwrap();
    let mut gz = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::default());
    gz.write_all(long.as_bytes()).unwrap();
    std::fs::write(d.join("long.csv.gz"), gz.finish().unwrap()).unwrap();
    let grade = |paths: &[&str]| {
        let p: Vec<PathBuf> = paths.iter().map(|f| d.join(f)).collect();
        let refs: Vec<&Path> = p.iter().map(PathBuf::as_path).collect();
        cases::grade_with(&cases::read_results(&refs).expect("read"), &subset()).expect("grade")
    };
    let a = grade(&["long.csv"]);
    assert_eq!(a.verdict, Overall::Pass, "{a}");
    assert_eq!(a.contacts[0].graded, 2 * n.contacts.len());
    for other in [grade(&["long.csv.gz"]), grade(&["scalars.csv", "contacts.csv"])] {
        assert_eq!((&other.rows, &other.contacts, other.verdict), (&a.rows, &a.contacts, a.verdict));
    }
    // one wrong contact in the compact form fails exactly like the long form
    let worse = compact
        .lines()
        .enumerate()
        .map(|(k, l)| {
            if k == 3 {
                let mut f: Vec<String> = l.split(',').map(String::from).collect();
                f[4] = "1e3".into();
                f.join(",")
            } else {
                l.to_string()
            }
        })
        .collect::<Vec<_>>()
        .join("\n");
    std::fs::write(d.join("worse.csv"), worse).unwrap();
    let g = grade(&["scalars.csv", "worse.csv"]);
    assert_eq!((g.verdict, g.contacts[0].failed), (Overall::Fail, 1), "{g}");
    // the same contact in two files is a duplicate
    let g = grade(&["long.csv", "contacts.csv"]);
    assert!(g.rows.iter().any(|r| r.verdict == Verdict::Duplicate), "{g}");
    // files that state different methods cannot be graded as one
    std::fs::write(d.join("dyn.csv"), "# method: dynamic\ncase,quantity,value\n").unwrap();
    let e = cases::read_results(&[&d.join("long.csv"), &d.join("dyn.csv")]).unwrap_err().to_string();
    assert!(e.contains("states method `dynamic`") && e.contains("long.csv"), "{e}");
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn reads_are_capped_and_refuse_non_regular_files() {
    let d = scratch("caps");
    #[cfg(unix)]
    for dev in ["/dev/zero", "/dev/null"] {
        let e = cases::read_results(&[Path::new(dev)]).unwrap_err().to_string();
        assert!(e.contains(dev) && e.contains("not a regular file"), "{e}");
    }
    let e = cases::read_results(&[&d]).unwrap_err().to_string();
    assert!(e.contains("not a regular file"), "{e}");
    std::fs::write(d.join("big"), vec![b'x'; 5000]).unwrap();
    let e = cases::read_capped(&d.join("big"), 4096).unwrap_err().to_string();
    assert!(e.contains("5000 bytes") && e.contains("4096"), "{e}");
    // a gzip bomb: 10 MB of zeros in ~10 kB decompresses past the cap and is refused
    let mut gz = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::best());
    gz.write_all(&vec![0u8; 10 << 20]).unwrap();
    std::fs::write(d.join("bomb.gz"), gz.finish().unwrap()).unwrap();
    let e = cases::read_capped(&d.join("bomb.gz"), 1 << 20).unwrap_err().to_string();
    assert!(e.contains("decompresses to more than"), "{e}");
    std::fs::write(d.join("latin1.csv"), b"case,quantity,value\n\xe9,q,1\n").unwrap();
    let e = cases::read_results(&[&d.join("latin1.csv")]).unwrap_err().to_string();
    assert!(e.contains("not UTF-8"), "{e}");
    let _ = std::fs::remove_dir_all(&d);
}

/// Deterministic mutations of a valid results file (truncations, byte changes, duplicated and
/// dropped lines): each is an error or a grade, never a panic, and the file is never written.
#[test]
fn mutated_results_files_never_panic_nor_change() {
    let (_, rows) = exact_rows();
    let mut text = String::from("{\"method\": \"static\", \"results\": [\n");
    for (k, r) in rows.iter().take(12).enumerate() {
        text.push_str(&format!(
            "{}{{\"case\": \"{}\", \"quantity\": \"{}\", \"value\": {:e}}}\n",
            if k > 0 { "," } else { "" },
            r.case,
            r.quantity,
            r.value
        ));
    }
    text.push_str("]}\n");
    let d = scratch("mutate");
    let path = d.join("r.json");
    let mut seed = 0x9e37_79b9_7f4a_7c15u64;
    let mut next = || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        seed
    };
    let bytes = text.as_bytes();
    let (mut errors, mut graded) = (0, 0);
    for _ in 0..150 {
        let mut m = bytes.to_vec();
        match next() % 4 {
            0 => m.truncate((next() as usize) % m.len()),
            1 => {
                let at = (next() as usize) % m.len();
                m[at] = b"{}[],:\"0e-.x\n"[(next() % 13) as usize];
            }
            2 => {
                let lines: Vec<&[u8]> = bytes.split(|&b| b == b'\n').collect();
                let k = (next() as usize) % lines.len();
                m = [bytes, b"\n", lines[k]].concat();
            }
            _ => m = m.iter().copied().filter(|_| next() % 50 != 0).collect(),
        }
        std::fs::write(&path, &m).unwrap();
        match cases::read_results(&[&path]).and_then(|r| cases::grade_with(&r, &subset())) {
            Ok(g) => {
                graded += 1;
                let _ = g.to_string();
            }
            Err(e) => {
                errors += 1;
                assert!(!e.to_string().is_empty());
            }
        }
        assert_eq!(std::fs::read(&path).unwrap(), m, "the input changed");
    }
    assert!(errors > 0 && graded > 0, "{errors} errors, {graded} graded");
    let _ = std::fs::remove_dir_all(&d);
}

/// The CLI: an incomplete file prints every missing case and exits 4; `--allow-incomplete` and
/// `--cases` accept a subset on purpose; a failure exits 1; values at the tolerance boundary print
/// with 17 significant digits.
#[test]
fn check_results_exit_statuses_and_boundary_digits() {
    let (n, rows) = exact_rows();
    let d = scratch("cli");
    let write = |name: &str, rows: &[ResultRow]| {
        let json = serde_json::json!({"method": "static", "results": rows});
        let p = d.join(name);
        std::fs::write(&p, json.to_string()).unwrap();
        p
    };
    let good = write("good.json", &rows[..2]);
    let exe = env!("CARGO_BIN_EXE_hcpdem");
    let run = |args: &[&str]| {
        let o = Command::new(exe).arg("check").args(args).output().expect("run hcpdem");
        (o.status.code(), String::from_utf8_lossy(&o.stdout).to_string() + &String::from_utf8_lossy(&o.stderr))
    };
    let g = good.to_str().unwrap();
    let (code, text) = run(&["--results", g]);
    assert_eq!(code, Some(4), "{text}");
    let suite = cases::suite().unwrap();
    for c in suite.iter().filter(|c| c.id != ID) {
        assert!(text.contains(&format!("not in the results: {}", c.id)), "{} not named:\n{text}", c.id);
    }
    assert!(text.contains("INCOMPLETE") && !text.contains("\nPASS"), "{text}");
    let (code, text) = run(&["--results", g, "--allow-incomplete"]);
    assert_eq!(code, Some(0), "{text}");
    let (code, text) = run(&["--results", g, "--cases", ID]);
    assert_eq!(code, Some(0), "{text}");
    let (code, _) = run(&["--results", g, "--cases", "scene.sec2.2.3_*"]);
    assert_eq!(code, Some(4), "the pattern requires the other HCP ks = kn scenes too");
    let (code, text) = run(&["--results", g, "--require-all", "--allow-incomplete"]);
    assert_eq!(code, Some(2), "a usage error: {text}");
    // just outside the tolerance: a failure, printed with the digits that show why
    let mut edge = rows[..2].to_vec();
    let e = n.expected.apparent_modulus_pa;
    edge[0].value = e * (1.0 + 1.000_000_1e-6);
    let p = write("edge.json", &edge);
    let (code, text) = run(&["--results", p.to_str().unwrap(), "--cases", ID]);
    assert_eq!(code, Some(1), "{text}");
    assert!(
        text.contains("at the tolerance boundary: |error| = 1.00000") && text.contains("> tolerance 1e-6"),
        "{text}"
    );
    let _ = Results { method: Method::Static, rows: Vec::new() };
    let _ = std::fs::remove_dir_all(&d);
}

/// `cases export` replaces its directory as a whole: an existing export is replaced, a directory
/// holding anything else is refused untouched, and a failing export leaves the old one whole.
#[test]
fn export_is_one_atomic_set() {
    let d = scratch("export");
    let out = d.join("cx");
    let few: Vec<cases::SuiteCase> = cases::suite().unwrap().into_iter().filter(|c| c.id.ends_with("_5x10")).collect();
    cases::export(&out, &few).expect("first export");
    cases::export(&out, &few[..1]).expect("an earlier export is replaced");
    let names: Vec<String> =
        std::fs::read_dir(&out).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into()).collect();
    assert_eq!(names.len(), 3, "index.json, one case and the set marker: {names:?}");
    let foreign = d.join("mine");
    std::fs::create_dir_all(&foreign).unwrap();
    std::fs::write(foreign.join("notes.txt"), b"keep").unwrap();
    let e = cases::export(&foreign, &few).unwrap_err().to_string();
    assert!(e.contains("notes.txt"), "{e}");
    assert_eq!(std::fs::read(foreign.join("notes.txt")).unwrap(), b"keep");
    assert_eq!(std::fs::read_dir(&foreign).unwrap().count(), 1);
    // a case that cannot be built fails the export after others were staged: the old set stays
    let mut broken = few.clone();
    broken[1].scene.lattice.radius_m = -1.0;
    let before = std::fs::read(out.join("index.json")).unwrap();
    assert!(cases::export(&out, &broken).is_err());
    assert_eq!(std::fs::read(out.join("index.json")).unwrap(), before);
    let stale = std::fs::read_dir(&d)
        .unwrap()
        .filter(|e| e.as_ref().unwrap().file_name().to_string_lossy().contains("staging"))
        .count();
    assert_eq!(stale, 0, "no staging directory left");
    let _ = std::fs::remove_dir_all(&d);
}
