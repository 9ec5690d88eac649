//! Output files that are never lost or half-written: checked writes, atomic single files,
//! atomic output sets, and the refusal of an output that is one of the inputs.
//!
//! Every function reports an [`Error::Io`] naming the operation and the path; the binary turns
//! it into a non-zero exit status.
//!
//! # What is guaranteed (Linux, a local file system such as ext4, xfs, btrfs or tmpfs)
//! - [`write_file`]: create/truncate, write, flush, `fsync`; any failure (a full disk, `/dev/full`,
//!   a read-only or missing directory) is an error with the path. The file may be left partly
//!   written: use it for devices and streams (`/dev/stdout`), the atomic forms for data.
//! - [`write_atomic`] and [`AtomicFile`]: the data go to a temporary file in the target's own
//!   directory (`.NAME.hcpdem-tmp-PID-N`), which is `fsync`ed, then `rename`d over the target, and
//!   the directory is `fsync`ed. `rename` within one file system is atomic: a reader (or a crash)
//!   sees the whole old file or the whole new one, never a mix; after the call returns the new file
//!   survives a power cut. A failure removes the temporary file and leaves the old one untouched.
//!   A target that exists and is not a regular file (a device such as `/dev/full` or `/dev/null`,
//!   a pipe) is written directly with [`write_file`]: renaming over it would replace the device. A
//!   symbolic link is followed: the file it points to is replaced, the link kept.
//! - [`OutputSet`]: every file of a set is written into a temporary sibling directory
//!   (`.DIR.hcpdem-staging-PID-N`) and `fsync`ed; [`OutputSet::commit`] then swaps the directory
//!   in. When `DIR` exists, the swap is `renameat2(RENAME_EXCHANGE)`: one atomic step, after which
//!   the old set (now under the staging name) is removed. Where the file system does not support
//!   the exchange, two renames are used (`DIR` → `.DIR.hcpdem-old-PID-N`, staging → `DIR`); a
//!   crash between them leaves `DIR` absent and the complete old set under the `-old` name, still
//!   never a mix. A run that fails before `commit` (an error, a panic, a kill) leaves `DIR` exactly
//!   as it was; its staging directory is removed on error and panic (not on `SIGKILL`: a stale
//!   `.DIR.hcpdem-staging-*` may then remain beside it, and can be deleted).
//!   Because the whole directory is replaced, an existing `DIR` must be an earlier output set
//!   (it holds the marker file [`MARKER`], which lists the set's files), be empty, or hold only
//!   files of the new set; one that holds anything else (`--out .`, a directory of other results)
//!   is refused, never emptied.
//! - [`check_not_an_input`]: an output path that is one of the inputs — the same path, or another
//!   name of the same file (hard link, symbolic link, `./x` against `x`; same device and inode) — is
//!   refused before anything is written.
//!
//! Elsewhere (other Unix systems) the same steps run without the exchange and the directory
//! `fsync`; on Windows `rename` over an existing file is not guaranteed atomic.

use std::fs::{self, File};
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

use crate::error::{Error, Result};

/// A process-unique suffix for temporary names.
fn unique() -> String {
    static COUNTER: AtomicU64 = AtomicU64::new(0);
    format!("{}-{}", std::process::id(), COUNTER.fetch_add(1, Ordering::Relaxed))
}

/// The directory holding `path` (`.` for a bare file name).
fn parent_of(path: &Path) -> PathBuf {
    match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    }
}

/// A sibling of `path` named `.NAME.hcpdem-TAG-PID-N`.
fn sibling(path: &Path, tag: &str) -> PathBuf {
    let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_else(|| "out".into());
    parent_of(path).join(format!(".{name}.hcpdem-{tag}-{}", unique()))
}

/// `fsync` a directory so that a rename in it is durable (Linux; a no-op elsewhere).
fn sync_dir(dir: &Path) -> Result<()> {
    if cfg!(target_os = "linux") {
        File::open(dir).and_then(|d| d.sync_all()).map_err(|e| Error::io("syncing directory", dir, &e))?;
    }
    Ok(())
}

/// Write `bytes` to `path` directly (create or truncate, write, flush, `fsync`), every error
/// naming the path. Not atomic: see the module docs.
pub fn write_file(path: &Path, bytes: &[u8]) -> Result<()> {
    let mut f = File::create(path).map_err(|e| Error::io("creating", path, &e))?;
    f.write_all(bytes).map_err(|e| Error::io("writing", path, &e))?;
    f.flush().map_err(|e| Error::io("writing", path, &e))?;
    sync_file(&f, path)
}

/// `fsync` a file; devices and pipes that cannot be synced (`EINVAL`) are not an error.
fn sync_file(f: &File, path: &Path) -> Result<()> {
    match f.sync_all() {
        Ok(()) => Ok(()),
        Err(e) if e.kind() == std::io::ErrorKind::InvalidInput => Ok(()),
        Err(e) => Err(Error::io("syncing", path, &e)),
    }
}

/// Where an atomic write of `path` goes: `Some(real path)` for a regular file or a new name,
/// `None` for an existing non-regular file (written directly).
fn atomic_target(path: &Path) -> Result<Option<PathBuf>> {
    match fs::metadata(path) {
        Ok(m) if m.is_file() => Ok(Some(fs::canonicalize(path).map_err(|e| Error::io("resolving", path, &e))?)),
        Ok(m) if m.is_dir() => Err(Error::Io {
            op: "writing".into(),
            path: path.display().to_string(),
            message: "it is a directory; give a file name".into(),
        }),
        Ok(_) => Ok(None),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(Some(path.to_path_buf())),
        Err(e) => Err(Error::io("inspecting", path, &e)),
    }
}

/// Write `bytes` to `path` atomically (temporary file, `fsync`, rename, directory `fsync`).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    let mut f = AtomicFile::create(path)?;
    f.write_all(bytes).map_err(|e| Error::io("writing", f.temp_path(), &e))?;
    f.commit()
}

/// A file written through a temporary sibling and renamed into place by [`AtomicFile::commit`];
/// dropped without a commit, it removes the temporary file and leaves the target untouched.
/// Implements [`Write`] (buffered); write errors surface at the latest in `commit`.
#[derive(Debug)]
pub struct AtomicFile {
    out: Option<BufWriter<File>>,
    /// The file written to (the temporary file, or the target itself when it is a device).
    temp: PathBuf,
    /// `None` when writing directly to a device or pipe.
    target: Option<PathBuf>,
    shown: PathBuf,
    failed: Option<String>,
}

impl AtomicFile {
    /// Start writing `path`.
    pub fn create(path: &Path) -> Result<Self> {
        let target = atomic_target(path)?;
        let temp = match &target {
            Some(t) => sibling(t, "tmp"),
            None => path.to_path_buf(),
        };
        let file = fs::OpenOptions::new()
            .write(true)
            .create(true)
            .truncate(target.is_none())
            .create_new(target.is_some())
            .open(&temp)
            .map_err(|e| Error::io("creating", if target.is_some() { &temp } else { path }, &e))?;
        Ok(AtomicFile { out: Some(BufWriter::new(file)), temp, target, shown: path.to_path_buf(), failed: None })
    }

    /// The file the bytes go to now.
    pub fn temp_path(&self) -> &Path {
        &self.temp
    }

    /// Flush, `fsync` and rename into place; every failure names the path (and removes the
    /// temporary file).
    pub fn commit(mut self) -> Result<()> {
        let out = self.out.take().ok_or_else(|| Error::Invalid("an AtomicFile is committed once".into()))?;
        if let Some(msg) = self.failed.take() {
            return Err(Error::Io { op: "writing".into(), path: self.shown.display().to_string(), message: msg });
        }
        let file = out.into_inner().map_err(|e| Error::io("writing", &self.shown, e.error()))?;
        sync_file(&file, &self.shown)?;
        drop(file);
        if let Some(target) = &self.target {
            let dir = parent_of(target);
            rename(&self.temp, target)?;
            self.target = None; // renamed: nothing left to clean up
            sync_dir(&dir)?;
        }
        Ok(())
    }
}

impl Write for AtomicFile {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        let out = self.out.as_mut().ok_or_else(|| std::io::Error::other("already committed"))?;
        out.write(buf).inspect_err(|e| self.failed = Some(e.to_string()))
    }
    fn flush(&mut self) -> std::io::Result<()> {
        let out = self.out.as_mut().ok_or_else(|| std::io::Error::other("already committed"))?;
        out.flush().inspect_err(|e| self.failed = Some(e.to_string()))
    }
}

impl Drop for AtomicFile {
    fn drop(&mut self) {
        if self.target.is_some() {
            drop(self.out.take());
            let _ = fs::remove_file(&self.temp);
        }
    }
}

/// A set of output files replaced as a whole (see the module docs): write each file with
/// [`OutputSet::write`] (or into [`OutputSet::path`]), then [`OutputSet::commit`]. Dropped
/// without a commit, the staging directory is removed and the target left as it was.
#[derive(Debug)]
pub struct OutputSet {
    target: PathBuf,
    staging: PathBuf,
    done: bool,
}

impl OutputSet {
    /// Start a set that will replace the directory `dir` (created if missing, its parent too),
    /// and that will hold the files `names` (others may be added). An existing `dir` that is not
    /// an earlier output set and holds a file not in `names` is refused here, before any work.
    pub fn create(dir: &Path, names: &[&str]) -> Result<Self> {
        let target = match fs::symlink_metadata(dir) {
            Ok(m) if m.file_type().is_symlink() || m.is_dir() => {
                let real = fs::canonicalize(dir).map_err(|e| Error::io("resolving", dir, &e))?;
                if !real.is_dir() {
                    return Err(not_a_directory(dir));
                }
                real
            }
            Ok(_) => return Err(not_a_directory(dir)),
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => dir.to_path_buf(),
            Err(e) => return Err(Error::io("inspecting", dir, &e)),
        };
        if target.is_dir() {
            check_replaceable(&target, &names.iter().map(|n| n.to_string()).collect::<Vec<_>>())?;
        }
        let parent = parent_of(&target);
        fs::create_dir_all(&parent).map_err(|e| Error::io("creating directory", &parent, &e))?;
        let staging = sibling(&target, "staging");
        fs::create_dir(&staging).map_err(|e| Error::io("creating directory", &staging, &e))?;
        Ok(OutputSet { target, staging, done: false })
    }

    /// Where the file `name` of the set is written before the commit (for writers that take a
    /// path); [`OutputSet::commit`] syncs every file found there.
    pub fn path(&self, name: &str) -> PathBuf {
        self.staging.join(name)
    }

    /// Write the file `name` of the set (checked, synced).
    pub fn write(&mut self, name: &str, bytes: &[u8]) -> Result<()> {
        let p = self.path(name);
        write_file(&p, bytes)
    }

    /// The staging directory itself, for writers that fill a directory (e.g.
    /// `report::validation_plots`): every file left in it at the commit is part of the set.
    pub fn staging_dir(&self) -> &Path {
        &self.staging
    }

    /// The directory that will be replaced.
    pub fn target(&self) -> &Path {
        &self.target
    }

    /// Swap the new set in; afterwards the target holds exactly the files written and the
    /// [`MARKER`].
    pub fn commit(mut self) -> Result<()> {
        let mut manifest = String::from("# files of this output set, written by hcpdem (see hcpdem::fsio)\n");
        for name in list_names(&self.staging)? {
            manifest.push_str(&name);
            manifest.push('\n');
        }
        fs::write(self.staging.join(MARKER), manifest)
            .map_err(|e| Error::io("writing", &self.staging.join(MARKER), &e))?;
        let staged = list_names(&self.staging)?;
        for name in &staged {
            let p = self.staging.join(name);
            let f = File::open(&p).map_err(|e| Error::io("opening", &p, &e))?;
            sync_file(&f, &p)?;
        }
        sync_dir(&self.staging)?;
        match fs::symlink_metadata(&self.target) {
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
                rename(&self.staging, &self.target)?;
            }
            Err(e) => return Err(Error::io("inspecting", &self.target, &e)),
            Ok(_) => {
                check_replaceable(&self.target, &staged)?;
                if !exchange(&self.staging, &self.target)? {
                    let old = sibling(&self.target, "old");
                    rename(&self.target, &old)?;
                    rename(&self.staging, &self.target)?;
                    self.staging = old;
                }
                // the staging name now holds the old set
                fs::remove_dir_all(&self.staging).map_err(|e| Error::io("removing the old set", &self.staging, &e))?;
            }
        }
        self.done = true;
        sync_dir(&parent_of(&self.target))
    }
}

impl Drop for OutputSet {
    fn drop(&mut self) {
        if !self.done {
            let _ = fs::remove_dir_all(&self.staging);
        }
    }
}

/// The file that marks a directory as an output set (a list of its files): a set replaces such a
/// directory whatever files it holds.
pub const MARKER: &str = ".hcpdem-output-set";

/// An existing directory may be replaced by a set of files `names` when it is an earlier output
/// set (holds the [`MARKER`]) or holds nothing but files of `names`.
fn check_replaceable(dir: &Path, names: &[String]) -> Result<()> {
    let existing = list_names(dir)?;
    if existing.iter().any(|n| n == MARKER) {
        return Ok(());
    }
    match existing.iter().find(|n| !names.contains(n)) {
        None => Ok(()),
        Some(foreign) => Err(Error::Io {
            op: "replacing the output set".into(),
            path: dir.display().to_string(),
            message: format!(
                "the directory holds `{foreign}`, which is not a file of this set; it is replaced as a whole, so \
                 give a new or empty directory (or one written before by the same command)"
            ),
        }),
    }
}

fn not_a_directory(dir: &Path) -> Error {
    Error::Io {
        op: "writing the output set into".into(),
        path: dir.display().to_string(),
        message: "it exists and is not a directory".into(),
    }
}

fn list_names(dir: &Path) -> Result<Vec<String>> {
    let mut names = Vec::new();
    for entry in fs::read_dir(dir).map_err(|e| Error::io("listing", dir, &e))? {
        let entry = entry.map_err(|e| Error::io("listing", dir, &e))?;
        names.push(entry.file_name().to_string_lossy().into_owned());
    }
    names.sort();
    Ok(names)
}

fn rename(from: &Path, to: &Path) -> Result<()> {
    fs::rename(from, to).map_err(|e| Error::io(&format!("renaming {} to", from.display()), to, &e))
}

/// Atomically exchange two directories (Linux `renameat2(RENAME_EXCHANGE)`). `Ok(false)` where
/// the system or the file system cannot (then the caller renames twice).
#[cfg(target_os = "linux")]
fn exchange(a: &Path, b: &Path) -> Result<bool> {
    use std::ffi::CString;
    use std::os::unix::ffi::OsStrExt;
    let c = |p: &Path| {
        CString::new(p.as_os_str().as_bytes()).map_err(|_| Error::Io {
            op: "renaming".into(),
            path: p.display().to_string(),
            message: "the path contains a NUL byte".into(),
        })
    };
    let (ca, cb) = (c(a)?, c(b)?);
    const RENAME_EXCHANGE: libc::c_uint = 2;
    // SAFETY: both arguments are valid NUL-terminated paths that outlive the call; the syscall
    // reads them and touches no memory of ours.
    let rc = unsafe {
        libc::syscall(libc::SYS_renameat2, libc::AT_FDCWD, ca.as_ptr(), libc::AT_FDCWD, cb.as_ptr(), RENAME_EXCHANGE)
    };
    if rc == 0 {
        return Ok(true);
    }
    let e = std::io::Error::last_os_error();
    match e.raw_os_error() {
        Some(libc::EINVAL) | Some(libc::ENOSYS) | Some(libc::EOPNOTSUPP) => Ok(false),
        _ => Err(Error::io(&format!("exchanging {} with", a.display()), b, &e)),
    }
}

#[cfg(not(target_os = "linux"))]
fn exchange(_a: &Path, _b: &Path) -> Result<bool> {
    Ok(false)
}

/// Refuse an `output` (named by `output_key`, e.g. `--history`) that is one of `inputs`: the
/// same path, or another name of the same file (same device and inode where the output exists;
/// the same canonical path otherwise).
pub fn check_not_an_input(output_key: &str, output: &Path, inputs: &[&Path]) -> Result<()> {
    for input in inputs {
        if same_file(output, input) {
            return Err(Error::Invalid(format!(
                "{output_key} {} is the input {}: writing it would destroy the input; choose another path",
                output.display(),
                input.display()
            )));
        }
    }
    Ok(())
}

/// Refuse an output directory `dir` (named by `output_key`, e.g. `--out`) that is one of
/// `inputs` or holds one of them: an [`OutputSet`] replaces the whole directory.
pub fn check_outside(output_key: &str, dir: &Path, inputs: &[&Path]) -> Result<()> {
    let Some(d) = canonical_or_lexical(dir) else { return Ok(()) };
    for input in inputs {
        if let Some(i) = canonical_or_lexical(input)
            && i.starts_with(&d)
        {
            return Err(Error::Invalid(format!(
                "{output_key} {} holds the input {}: the output directory is replaced as a whole, which would \
                 destroy the input; choose another directory",
                dir.display(),
                input.display()
            )));
        }
    }
    Ok(())
}

/// Whether two paths name the same file.
pub fn same_file(a: &Path, b: &Path) -> bool {
    if let (Ok(ma), Ok(mb)) = (fs::metadata(a), fs::metadata(b)) {
        #[cfg(unix)]
        {
            use std::os::unix::fs::MetadataExt;
            return ma.dev() == mb.dev() && ma.ino() == mb.ino();
        }
        #[cfg(not(unix))]
        {
            let _ = (ma, mb);
        }
    }
    match (canonical_or_lexical(a), canonical_or_lexical(b)) {
        (Some(x), Some(y)) => x == y,
        _ => false,
    }
}

/// The canonical path, or for a file that does not exist yet its canonical parent joined with
/// its name.
fn canonical_or_lexical(p: &Path) -> Option<PathBuf> {
    fs::canonicalize(p).ok().or_else(|| Some(fs::canonicalize(parent_of(p)).ok()?.join(p.file_name()?)))
}

/// The largest input file [`read_text_capped`] reads for the golden commands (and the default for
/// other readers of curves and results): 256 MiB.
pub const MAX_INPUT_BYTES: u64 = 256 << 20;

/// Read the UTF-8 text of the input `path`, named `what` in errors (`OLD`, `--mix-file`, …).
///
/// Refused before anything is read: a path that is not a regular file once links are followed (a
/// device such as `/dev/zero`, a FIFO, a socket, a directory — such an input may never end), and
/// a file larger than `max_bytes`. The size is checked again while reading (at most
/// `max_bytes + 1` bytes are read), so a file that grows meanwhile is stopped at the cap.
pub fn read_text_capped(path: &Path, max_bytes: u64, what: &str) -> Result<String> {
    use std::io::Read as _;
    let refuse = |why: String| Error::Invalid(format!("{what} {}: {why}", path.display()));
    let not_regular = || {
        refuse(
            "not a regular file (devices, FIFOs, sockets and directories are not read: they may never end); \
             give a file"
                .into(),
        )
    };
    let meta = fs::metadata(path).map_err(|e| Error::io("reading", path, &e))?;
    if !meta.is_file() {
        return Err(not_regular());
    }
    let too_big = |len: u64| {
        refuse(format!(
            "{} is larger than the {} an input may have",
            crate::budget::Bytes(len),
            crate::budget::Bytes(max_bytes)
        ))
    };
    if meta.len() > max_bytes {
        return Err(too_big(meta.len()));
    }
    let file = File::open(path).map_err(|e| Error::io("reading", path, &e))?;
    // the file opened may not be the one inspected (replaced in between): inspect it again
    let opened = file.metadata().map_err(|e| Error::io("reading", path, &e))?;
    if !opened.is_file() {
        return Err(not_regular());
    }
    let mut bytes = Vec::with_capacity(opened.len().min(max_bytes) as usize);
    file.take(max_bytes.saturating_add(1)).read_to_end(&mut bytes).map_err(|e| Error::io("reading", path, &e))?;
    if bytes.len() as u64 > max_bytes {
        return Err(too_big(bytes.len() as u64));
    }
    String::from_utf8(bytes)
        .map_err(|e| refuse(format!("not UTF-8 text (invalid byte at offset {})", e.utf8_error().valid_up_to())))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("hcpdem-fsio-{name}-{}", unique()));
        let _ = fs::remove_dir_all(&d);
        fs::create_dir_all(&d).unwrap();
        d
    }

    #[cfg(target_os = "linux")]
    #[test]
    fn dev_full_is_an_error_naming_the_path() {
        for e in [
            write_file(Path::new("/dev/full"), b"x").unwrap_err(),
            write_atomic(Path::new("/dev/full"), b"x").unwrap_err(),
            {
                let mut f = AtomicFile::create(Path::new("/dev/full")).unwrap();
                let _ = writeln!(f, "{}", "a line of data ".repeat(1000));
                f.commit().unwrap_err()
            },
        ] {
            let text = e.to_string();
            assert!(text.contains("/dev/full") && text.contains("No space left"), "{text}");
        }
        // /dev/null stays a device and accepts everything
        write_atomic(Path::new("/dev/null"), b"x").unwrap();
        assert!(!fs::metadata("/dev/null").unwrap().is_file());
    }

    #[test]
    fn atomic_file_replaces_whole_or_not_at_all() {
        let d = scratch("atomic");
        let p = d.join("data.csv");
        write_atomic(&p, b"old\n").unwrap();
        {
            let mut f = AtomicFile::create(&p).unwrap();
            writeln!(f, "new, half").unwrap();
            // dropped without commit: a failed run
        }
        assert_eq!(fs::read(&p).unwrap(), b"old\n");
        let mut f = AtomicFile::create(&p).unwrap();
        writeln!(f, "new").unwrap();
        f.commit().unwrap();
        assert_eq!(fs::read(&p).unwrap(), b"new\n");
        assert_eq!(list_names(&d).unwrap(), vec!["data.csv"], "no temporary file left");
        // a missing directory names the path
        let e = write_atomic(&d.join("no/such/dir/x.csv"), b"x").unwrap_err().to_string();
        assert!(e.contains("no/such/dir"), "{e}");
        let e = write_atomic(&d, b"x").unwrap_err().to_string();
        assert!(e.contains("directory"), "{e}");
        fs::remove_dir_all(&d).unwrap();
    }

    #[test]
    fn an_interrupted_set_leaves_the_old_set() {
        let d = scratch("set");
        let out = d.join("results");
        let mut s = OutputSet::create(&out, &["a.json", "b.txt"]).unwrap();
        s.write("a.json", b"A1").unwrap();
        s.write("b.txt", b"B1").unwrap();
        s.commit().unwrap();
        // second run fails after one file
        {
            let mut s = OutputSet::create(&out, &["a.json", "b.txt"]).unwrap();
            s.write("a.json", b"A2").unwrap();
        }
        assert_eq!(fs::read(out.join("a.json")).unwrap(), b"A1");
        assert_eq!(fs::read(out.join("b.txt")).unwrap(), b"B1");
        assert_eq!(list_names(&d).unwrap(), vec!["results"], "no staging directory left");
        // a full run replaces the whole set (b.txt is not in it any more)
        let mut s = OutputSet::create(&out, &["a.json"]).unwrap();
        s.write("a.json", b"A3").unwrap();
        fs::write(s.path("c.svg"), b"C3").unwrap();
        s.commit().unwrap();
        assert_eq!(list_names(&out).unwrap(), vec![MARKER, "a.json", "c.svg"]);
        assert_eq!(fs::read(out.join("a.json")).unwrap(), b"A3");
        assert_eq!(list_names(&d).unwrap(), vec!["results"]);
        fs::remove_dir_all(&d).unwrap();
    }

    #[test]
    fn a_directory_with_other_files_is_refused_not_emptied() {
        let d = scratch("foreign");
        fs::write(d.join("precious.txt"), b"keep").unwrap();
        let e = OutputSet::create(&d, &["a.json"]).unwrap_err().to_string();
        assert!(e.contains("precious.txt") && e.contains(&d.display().to_string()), "{e}");
        // a file that appears while the set is written is caught at the commit
        fs::remove_file(d.join("precious.txt")).unwrap();
        let mut s = OutputSet::create(&d, &["a.json"]).unwrap();
        s.write("a.json", b"A").unwrap();
        fs::write(d.join("precious.txt"), b"keep").unwrap();
        let e = s.commit().unwrap_err().to_string();
        assert!(e.contains("precious.txt"), "{e}");
        assert_eq!(fs::read(d.join("precious.txt")).unwrap(), b"keep");
        assert!(!d.join("a.json").exists());
        let parent = d.parent().unwrap();
        let stale = list_names(parent).unwrap().into_iter().filter(|n| n.contains("hcpdem-staging")).count();
        assert_eq!(stale, 0);
        fs::remove_dir_all(&d).unwrap();
    }

    #[test]
    fn an_output_that_is_an_input_is_refused() {
        let d = scratch("same");
        let scene = d.join("scene.toml");
        fs::write(&scene, b"x").unwrap();
        let e = check_not_an_input("--history", &scene, &[&scene]).unwrap_err().to_string();
        assert!(e.contains("--history") && e.contains("scene.toml"), "{e}");
        // other names of the same file
        let dotted = d.join(".").join("scene.toml");
        assert!(check_not_an_input("--history", &dotted, &[&scene]).is_err());
        #[cfg(unix)]
        {
            let link = d.join("link.toml");
            std::os::unix::fs::symlink(&scene, &link).unwrap();
            assert!(check_not_an_input("--history", &link, &[&scene]).is_err());
            let hard = d.join("hard.toml");
            fs::hard_link(&scene, &hard).unwrap();
            assert!(check_not_an_input("--history", &hard, &[&scene]).is_err());
        }
        // a different or new file is fine
        assert!(check_not_an_input("--history", &d.join("history.csv"), &[&scene]).is_ok());
        // an output directory holding an input
        let e = check_outside("--out", &d, &[&scene]).unwrap_err().to_string();
        assert!(e.contains("--out") && e.contains("scene.toml"), "{e}");
        assert!(check_outside("--out", &d.join("results"), &[&scene]).is_ok());
        fs::remove_dir_all(&d).unwrap();
    }
}
