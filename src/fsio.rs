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
//!   Because the whole directory is replaced, an existing `DIR` must be empty or an earlier output
//!   set holding nothing but its own files: the marker file [`MARKER`] lists the files hcpdem wrote
//!   there, and a directory that holds a file it does not list (`--out .`, a directory of other
//!   results, a file added after the run, a directory without the marker) is refused, never
//!   emptied. Stale staging directories of processes that no longer run (a `SIGKILL`ed run) are
//!   removed when the next set of the same directory is created (Linux).
//! - [`Guard`]: every path a command reads and every path it writes, compared once before anything
//!   is written (see "The input/output guard" below). [`check_not_an_input`] and [`check_outside`]
//!   are its two rules for a single output.
//! - [`read_text`] / [`read_bytes`]: inputs are read only from regular files (a device such as
//!   `/dev/zero`, a pipe or a directory is refused before a byte is read) and only up to
//!   [`MAX_INPUT_BYTES`] (64 MiB; a larger file is refused with its size); every error names what
//!   the file is (`the scene file`, `--mix-file`) and its path.
//!
//! # The input/output guard
//! A command registers what it will read and write in a [`Guard`] and calls [`Guard::check`]
//! before it writes anything (and, for long runs, before it computes anything):
//! - [`Guard::input`]: a file the command reads — the files named on the command line *and* the
//!   files named inside them (a scene's `specimen.mix_file`), each under the key the user gave
//!   (`--mix-file`, `specimen.mix_file in scene.toml`);
//! - [`Guard::input_dir`]: a directory the command reads files from (`golden diff A B` with IDT
//!   output directories), with the files it reads there;
//! - [`Guard::carried_input`]: a file inside an output set that the command reads in full before the
//!   commit and carries into the new set (`idt --paper --resume` reusing its runs);
//! - [`Guard::output_file`] / [`Guard::output_set`]: a file written atomically, a directory
//!   replaced as an [`OutputSet`].
//!
//! Every path is resolved (made absolute, symbolic links followed, `.` and `..` removed; for a path
//! that does not exist yet, its longest existing ancestor is resolved and the rest appended), and
//! files are also compared by device and inode (hard links). [`Guard::check`] refuses:
//! - an output file that is an input (same resolved path or same inode) or an input directory;
//! - an output set whose directory is an input, holds an input, or lies inside an output set;
//! - an output file inside an output set (the set replaces the directory; the file would be
//!   lost, or make the directory foreign), and two outputs that are the same path;
//! - an existing output-set directory that [`OutputSet`] would refuse (files hcpdem did not
//!   write), so that the refusal comes before the run.
//!
//! Each error names both keys and both paths as given. How a command adopts it:
//! ```no_run
//! # use std::path::Path;
//! # fn main() -> hcpdem::error::Result<()> {
//! use hcpdem::fsio::{Guard, OutputSet};
//! let (old, new, svg) = (Path::new("A"), Path::new("B"), Path::new("B/overlay.svg"));
//! let mut guard = Guard::new();
//! guard.input_dir("OLD", old, &["curve.csv", "summary.json"]).input_dir("NEW", new, &["curve.csv", "summary.json"]);
//! guard.output_file("--svg", svg);
//! guard.check()?; // before anything is written
//! # Ok(()) }
//! ```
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
    /// The set's declared files (its kind: a set replaces only an earlier set of the same kind).
    kind: String,
    done: bool,
}

/// The kind of a set declaring the files `names`: them sorted, space-separated.
fn kind_of(names: &[&str]) -> String {
    let mut n: Vec<&str> = names.to_vec();
    n.sort_unstable();
    n.join(" ")
}

impl OutputSet {
    /// Start a set that will replace the directory `dir` (created if missing, its parent too),
    /// and that will hold the files `names` (others may be added; the [`MARKER`] lists every file
    /// written). `names` is the set's kind: an existing `dir` that is neither empty nor an earlier
    /// output set of the same kind holding only its own files (an IDT output directory given to
    /// `specimen --out`, a box tradeoff given to `tradeoff --idt`) is refused here, before any
    /// work.
    pub fn create(dir: &Path, names: &[&str]) -> Result<Self> {
        Self::create_of_kind(dir, &kind_of(names), names)
    }

    /// [`OutputSet::create`] for a set whose files vary from run to run (an export of a chosen
    /// list of cases): `kind` names it (e.g. `hcpdem cases export`), and an existing `dir` is
    /// replaced only when it is empty or an earlier set of that kind holding only its own files.
    /// `names` are the files known in advance (others may be added).
    pub fn create_of_kind(dir: &Path, kind: &str, names: &[&str]) -> Result<Self> {
        let _ = names;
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
        let kind = kind.to_string();
        if target.is_dir() {
            check_replaceable(&target, Some(&kind))?;
        }
        let parent = parent_of(&target);
        fs::create_dir_all(&parent).map_err(|e| Error::io("creating directory", &parent, &e))?;
        remove_stale_siblings(&target);
        let staging = sibling(&target, "staging");
        fs::create_dir(&staging).map_err(|e| Error::io("creating directory", &staging, &e))?;
        Ok(OutputSet { target, staging, kind, done: false })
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
        let mut manifest =
            format!("# files of this output set, written by hcpdem (see hcpdem::fsio)\n{KIND_LINE}{}\n", self.kind);
        for name in list_files(&self.staging)? {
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
                check_replaceable(&self.target, Some(&self.kind))?;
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

/// The line of a [`MARKER`] that names the set's kind (its declared files).
const KIND_LINE: &str = "# set: ";

/// What an earlier output set in `dir` says of itself (its [`MARKER`]): the files it wrote and
/// its kind (`None` for a marker of the earlier form without one); `None` when `dir` holds no
/// marker.
fn marker(dir: &Path) -> Result<Option<(Vec<String>, Option<String>)>> {
    let path = dir.join(MARKER);
    match fs::read_to_string(&path) {
        Ok(text) => {
            let kind = text.lines().find_map(|l| l.strip_prefix(KIND_LINE)).map(str::to_string);
            let files = text.lines().filter(|l| !l.starts_with('#') && !l.is_empty()).map(str::to_string).collect();
            Ok(Some((files, kind)))
        }
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(None),
        Err(e) => Err(Error::io("reading", &path, &e)),
    }
}

/// The files an earlier output set in `dir` says it wrote.
#[cfg(test)]
fn manifest(dir: &Path) -> Result<Option<Vec<String>>> {
    Ok(marker(dir)?.map(|(files, _)| files))
}

/// An existing directory may be replaced by an output set when it is empty or an earlier output
/// set that holds only the files its [`MARKER`] lists (every file, in subdirectories too; a
/// listed directory — the form of earlier markers — covers what is below it): anything else is a
/// file hcpdem did not write there, and the directory is refused (never emptied).
fn check_replaceable(dir: &Path, kind: Option<&str>) -> Result<()> {
    let existing = list_files(dir)?;
    if existing.is_empty() {
        return Ok(());
    }
    let refuse = |why: String| Error::Io {
        op: "replacing the output set".into(),
        path: dir.display().to_string(),
        message: format!(
            "{why}; an output set replaces its directory as a whole, so give a new or empty directory (or one \
             written before by hcpdem and left as it was)"
        ),
    };
    let Some((listed, theirs)) = marker(dir)? else {
        return Err(refuse(format!(
            "the directory holds `{}` and no {MARKER} marker: hcpdem did not write it",
            existing[0]
        )));
    };
    if let (Some(ours), Some(theirs)) = (kind, &theirs)
        && ours != theirs
    {
        return Err(refuse(format!(
            "the directory holds the output of another command (its files: {}), not of this one ({})",
            theirs.replace(' ', ", "),
            ours.replace(' ', ", ")
        )));
    }
    let covered = |f: &str| {
        f == MARKER
            || listed.iter().any(|l| f == l || (f.starts_with(l.as_str()) && f.as_bytes().get(l.len()) == Some(&b'/')))
    };
    match existing.iter().find(|f| !covered(f)) {
        None => Ok(()),
        Some(foreign) => Err(refuse(format!(
            "the directory holds `{foreign}`, which its {MARKER} marker does not list: hcpdem did not write it"
        ))),
    }
}

/// Remove the stale siblings `.NAME.hcpdem-staging-PID-N` / `-old-PID-N` of `target` left by
/// processes that no longer run (a `SIGKILL`ed run; Linux: `kill(PID, 0)` fails with `ESRCH`).
/// Errors are ignored: a stale directory is only clutter.
fn remove_stale_siblings(target: &Path) {
    #[cfg(target_os = "linux")]
    {
        let Some(name) = target.file_name().map(|n| n.to_string_lossy().into_owned()) else { return };
        let Ok(entries) = fs::read_dir(parent_of(target)) else { return };
        for entry in entries.flatten() {
            let file = entry.file_name().to_string_lossy().into_owned();
            let Some(rest) =
                ["staging", "old"].iter().find_map(|tag| file.strip_prefix(&format!(".{name}.hcpdem-{tag}-")))
            else {
                continue;
            };
            let Some(pid) = rest.split('-').next().and_then(|p| p.parse::<libc::pid_t>().ok()) else { continue };
            if pid <= 0 || pid as u32 == std::process::id() {
                continue;
            }
            // SAFETY: kill with signal 0 only checks whether the process exists.
            let gone = unsafe { libc::kill(pid, 0) } != 0
                && std::io::Error::last_os_error().raw_os_error() == Some(libc::ESRCH);
            if gone {
                let _ = fs::remove_dir_all(entry.path());
            }
        }
    }
    #[cfg(not(target_os = "linux"))]
    let _ = target;
}

fn not_a_directory(dir: &Path) -> Error {
    Error::Io {
        op: "writing the output set into".into(),
        path: dir.display().to_string(),
        message: "it exists and is not a directory".into(),
    }
}

/// Every file under `dir`, as paths relative to it with `/` between components, sorted; a
/// directory is entered, not listed (symbolic links are listed, not followed).
fn list_files(dir: &Path) -> Result<Vec<String>> {
    let mut files = Vec::new();
    let mut stack = vec![(dir.to_path_buf(), String::new())];
    while let Some((d, prefix)) = stack.pop() {
        for entry in fs::read_dir(&d).map_err(|e| Error::io("listing", &d, &e))? {
            let entry = entry.map_err(|e| Error::io("listing", &d, &e))?;
            let name = format!("{prefix}{}", entry.file_name().to_string_lossy());
            let kind = entry.file_type().map_err(|e| Error::io("inspecting", &entry.path(), &e))?;
            if kind.is_dir() {
                stack.push((entry.path(), format!("{name}/")));
            } else {
                files.push(name);
            }
        }
    }
    files.sort();
    Ok(files)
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

// ------------------------------------------------------------------ reading inputs

/// Largest input file [`read_text`] and [`read_bytes`] accept: 64 MiB (a scene or mix file is a
/// few KiB, an IDT curve of 10⁵ samples about 8 MiB, a results file of every neutral case about
/// 20 MiB). A larger file is refused with its size before it is read.
pub const MAX_INPUT_BYTES: u64 = 64 << 20;

/// Read the input `path` (`what` it is, e.g. `the scene file`, `--mix-file`) as bytes: only a
/// regular file (a device such as `/dev/zero`, a pipe or a directory is refused before a byte is
/// read), of at most [`MAX_INPUT_BYTES`] (checked on its size and again while reading, so a file
/// that grows is cut off, never read without end). Every error names `what` and the path.
pub fn read_bytes(path: &Path, what: &str) -> Result<Vec<u8>> {
    read_capped(path, what, MAX_INPUT_BYTES)
}

/// [`read_bytes`] as UTF-8 text; invalid UTF-8 is an error naming the byte offset.
pub fn read_text(path: &Path, what: &str) -> Result<String> {
    let bytes = read_bytes(path, what)?;
    String::from_utf8(bytes).map_err(|e| Error::Io {
        op: format!("reading {what}"),
        path: path.display().to_string(),
        message: format!("not UTF-8 text (invalid byte at offset {})", e.utf8_error().valid_up_to()),
    })
}

/// [`read_bytes`] with the cap `max_bytes`.
pub fn read_capped(path: &Path, what: &str, max_bytes: u64) -> Result<Vec<u8>> {
    use std::io::Read as _;
    let op = format!("reading {what}");
    let err = |message: String| Error::Io { op: op.clone(), path: path.display().to_string(), message };
    let meta = fs::metadata(path).map_err(|e| Error::io(&op, path, &e))?;
    if meta.is_dir() {
        return Err(err("not a regular file (a directory): give a file".into()));
    }
    if !meta.is_file() {
        return Err(err("not a regular file (a device, pipe or socket): give a file, it is read whole".into()));
    }
    let too_big = |size: u64| {
        err(format!(
            "the file has {} ({size} bytes) (at least), larger than the {} ({max_bytes} bytes) an input may have",
            crate::budget::Bytes(size),
            crate::budget::Bytes(max_bytes)
        ))
    };
    if meta.len() > max_bytes {
        return Err(too_big(meta.len()));
    }
    let file = File::open(path).map_err(|e| Error::io(&op, path, &e))?;
    // the file opened may not be the one inspected (replaced in between): inspect it again
    let opened = file.metadata().map_err(|e| Error::io(&op, path, &e))?;
    if !opened.is_file() {
        return Err(err("not a regular file (a device, pipe or socket): give a file, it is read whole".into()));
    }
    let mut bytes = Vec::with_capacity(opened.len().min(max_bytes) as usize);
    file.take(max_bytes + 1).read_to_end(&mut bytes).map_err(|e| Error::io(&op, path, &e))?;
    if bytes.len() as u64 > max_bytes {
        return Err(too_big(bytes.len() as u64));
    }
    Ok(bytes)
}

// ------------------------------------------------------------------ the input/output guard

/// `path` made absolute, with symbolic links followed and `.`/`..` removed; for a path that does
/// not exist (yet), its longest existing ancestor resolved and the rest appended. `None` only
/// when the working directory cannot be read.
pub fn resolve(path: &Path) -> Option<PathBuf> {
    use std::path::Component;
    let absolute = if path.is_absolute() { path.to_path_buf() } else { std::env::current_dir().ok()?.join(path) };
    if let Ok(real) = fs::canonicalize(&absolute) {
        return Some(real);
    }
    // the longest existing ancestor, then the remaining components lexically (none of them
    // exists, so none is a link)
    let components: Vec<Component> = absolute.components().collect();
    for split in (0..components.len()).rev() {
        let head: PathBuf = components[..split].iter().collect();
        let Ok(mut real) = fs::canonicalize(if head.as_os_str().is_empty() { Path::new("/") } else { &head }) else {
            continue;
        };
        for c in &components[split..] {
            match c {
                Component::ParentDir => {
                    real.pop();
                }
                Component::CurDir => {}
                other => real.push(other.as_os_str()),
            }
        }
        return Some(real);
    }
    Some(absolute)
}

/// A path registered with a [`Guard`].
#[derive(Debug, Clone)]
struct Entry {
    /// The option or key that named it (`--out`, `specimen.mix_file in idt.toml`).
    key: String,
    /// As given.
    shown: PathBuf,
    /// Resolved ([`resolve`]).
    real: Option<PathBuf>,
    /// An output set's kind, when the command gave its files ([`Guard::output_set_of`]).
    kind: Option<String>,
}

impl Entry {
    fn new(key: &str, path: &Path) -> Self {
        Entry { key: key.to_string(), shown: path.to_path_buf(), real: resolve(path), kind: None }
    }
    fn describe(&self) -> String {
        let key = if self.key.is_empty() { String::new() } else { format!("{} ", self.key) };
        match &self.real {
            Some(r) if r.as_path() != self.shown.as_path() => {
                format!("{key}{} (= {})", self.shown.display(), r.display())
            }
            _ => format!("{key}{}", self.shown.display()),
        }
    }
    /// Same file: same resolved path, or same device and inode.
    fn same_as(&self, other: &Entry) -> bool {
        matches!((&self.real, &other.real), (Some(a), Some(b)) if a == b) || same_inode(&self.shown, &other.shown)
    }
    /// Inside (or equal to) the directory `dir`.
    fn within(&self, dir: &Entry) -> bool {
        matches!((&self.real, &dir.real), (Some(a), Some(d)) if a.starts_with(d))
    }
}

fn same_inode(a: &Path, b: &Path) -> bool {
    #[cfg(unix)]
    {
        use std::os::unix::fs::MetadataExt;
        if let (Ok(ma), Ok(mb)) = (fs::metadata(a), fs::metadata(b)) {
            return ma.dev() == mb.dev() && ma.ino() == mb.ino();
        }
    }
    let _ = (a, b);
    false
}

/// Every path a command reads and writes, checked once by [`Guard::check`] before anything is
/// written (the rules: module docs, "The input/output guard").
#[derive(Debug, Clone, Default)]
pub struct Guard {
    inputs: Vec<Entry>,
    input_dirs: Vec<Entry>,
    carried: Vec<Entry>,
    files: Vec<Entry>,
    sets: Vec<Entry>,
}

impl Guard {
    /// An empty guard.
    pub fn new() -> Self {
        Guard::default()
    }

    /// A file the command reads, named by `key` (`--mix-file`, `SCENE`, `specimen.mix_file in
    /// idt.toml`).
    pub fn input(&mut self, key: &str, path: &Path) -> &mut Self {
        self.inputs.push(Entry::new(key, path));
        self
    }

    /// A directory the command reads, and the files `files` it reads in it (each also an input).
    pub fn input_dir(&mut self, key: &str, dir: &Path, files: &[&str]) -> &mut Self {
        self.input_dirs.push(Entry::new(key, dir));
        for f in files {
            self.inputs.push(Entry::new(&format!("{key} ({f})"), &dir.join(f)));
        }
        self
    }

    /// A file inside an output set that the command reads in full before the set's commit and
    /// carries into the new set (so the set may replace it); it must not be an output file.
    pub fn carried_input(&mut self, key: &str, path: &Path) -> &mut Self {
        self.carried.push(Entry::new(key, path));
        self
    }

    /// A file the command writes (atomically), named by `key` (`--history`).
    pub fn output_file(&mut self, key: &str, path: &Path) -> &mut Self {
        self.files.push(Entry::new(key, path));
        self
    }

    /// A directory the command replaces as an [`OutputSet`], named by `key` (`--out`).
    pub fn output_set(&mut self, key: &str, dir: &Path) -> &mut Self {
        self.sets.push(Entry::new(key, dir));
        self
    }

    /// [`Guard::output_set`] of an [`OutputSet`] that will be created with the files `names`:
    /// the check also refuses an earlier set of another kind in `dir`, as [`OutputSet::create`]
    /// will (so that a command that creates its set after a long run refuses before it).
    pub fn output_set_of(&mut self, key: &str, dir: &Path, names: &[&str]) -> &mut Self {
        let mut e = Entry::new(key, dir);
        e.kind = Some(kind_of(names));
        self.sets.push(e);
        self
    }

    /// Check every rule (module docs); the first violation is an error naming both keys and
    /// both paths. Call it before anything is written.
    pub fn check(&self) -> Result<()> {
        let refuse = |what: String| Err(Error::Invalid(what));
        for out in &self.files {
            for input in self.inputs.iter().chain(&self.carried) {
                if out.same_as(input) {
                    return refuse(format!(
                        "{} is the input {}: writing it would destroy the input; choose another path",
                        out.describe(),
                        input.describe()
                    ));
                }
            }
            for dir in &self.input_dirs {
                if out.same_as(dir) {
                    return refuse(format!(
                        "{} is the input directory {}; choose another path",
                        out.describe(),
                        dir.describe()
                    ));
                }
            }
            for set in &self.sets {
                if out.within(set) {
                    return refuse(format!(
                        "{} lies inside {}, which is replaced as a whole: the file would be lost with it; choose a \
                         path outside it",
                        out.describe(),
                        set.describe()
                    ));
                }
            }
        }
        for (k, set) in self.sets.iter().enumerate() {
            for input in self.inputs.iter().chain(&self.input_dirs) {
                if input.within(set) || input.same_as(set) {
                    return refuse(format!(
                        "{} holds the input {}: the output directory is replaced as a whole, which would destroy \
                         the input; choose another directory",
                        set.describe(),
                        input.describe()
                    ));
                }
            }
            for other in &self.sets[..k] {
                if set.within(other) || other.within(set) {
                    return refuse(format!(
                        "{} and {} overlap: each is replaced as a whole; choose separate directories",
                        other.describe(),
                        set.describe()
                    ));
                }
            }
            if let Some(real) = &set.real
                && real.is_dir()
            {
                check_replaceable(real, set.kind.as_deref()).map_err(|e| match e {
                    Error::Io { path, message, .. } => {
                        Error::Io { op: format!("{}: replacing", set.key), path, message }
                    }
                    other => other,
                })?;
            }
        }
        for (k, out) in self.files.iter().enumerate() {
            if let Some(other) = self.files[..k].iter().find(|o| o.same_as(out)) {
                return refuse(format!("{} and {} are the same file", other.describe(), out.describe()));
            }
        }
        Ok(())
    }
}

/// Refuse an `output` (named by `output_key`, e.g. `--history`) that is one of `inputs`: the
/// same path, or another name of the same file (a [`Guard`] with one output file).
pub fn check_not_an_input(output_key: &str, output: &Path, inputs: &[&Path]) -> Result<()> {
    let mut g = Guard::new();
    for input in inputs {
        g.input("", input);
    }
    g.output_file(output_key, output);
    g.check()
}

/// Refuse an output directory `dir` (named by `output_key`, e.g. `--out`) that is one of
/// `inputs` or holds one of them: an [`OutputSet`] replaces the whole directory (the path rules
/// of a [`Guard`] with one output set; the directory's contents are checked by
/// [`OutputSet::create`]).
pub fn check_outside(output_key: &str, dir: &Path, inputs: &[&Path]) -> Result<()> {
    let d = Entry::new(output_key, dir);
    for input in inputs {
        let i = Entry::new("", input);
        if i.within(&d) || i.same_as(&d) {
            return Err(Error::Invalid(format!(
                "{} holds the input {}: the output directory is replaced as a whole, which would destroy the input; \
                 choose another directory",
                d.describe(),
                i.describe()
            )));
        }
    }
    Ok(())
}

/// Whether two paths name the same file (same resolved path, or same device and inode).
pub fn same_file(a: &Path, b: &Path) -> bool {
    Entry::new("", a).same_as(&Entry::new("", b))
}

/// [`read_text`] with the cap `max_bytes` (the golden commands read curves of up to
/// [`crate::golden::MAX_TABLE_BYTES`]).
pub fn read_text_capped(path: &Path, max_bytes: u64, what: &str) -> Result<String> {
    let bytes = read_capped(path, what, max_bytes)?;
    String::from_utf8(bytes).map_err(|e| Error::Io {
        op: format!("reading {what}"),
        path: path.display().to_string(),
        message: format!("not UTF-8 text (invalid byte at offset {})", e.utf8_error().valid_up_to()),
    })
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
        let mut s = OutputSet::create(&out, &["a.json", "b.txt"]).unwrap();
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

    #[test]
    fn a_set_refuses_files_it_did_not_write() {
        let d = scratch("manifest");
        let out = d.join("results");
        let mut s = OutputSet::create(&out, &["a.json"]).unwrap();
        s.write("a.json", b"A1").unwrap();
        s.commit().unwrap();
        // a set of another kind (another command's output) is refused
        let e = OutputSet::create(&out, &["b.csv", "b.svg"]).unwrap_err().to_string();
        assert!(e.contains("another command") && e.contains("a.json") && e.contains("b.csv, b.svg"), "{e}");
        let mut g = Guard::new();
        g.output_set_of("--out", &out, &["b.csv"]);
        assert!(g.check().unwrap_err().to_string().contains("another command"));
        // a file added after the run is not the set's: refused, and kept
        fs::write(out.join("notes.txt"), b"mine").unwrap();
        let e = OutputSet::create(&out, &["a.json"]).unwrap_err().to_string();
        assert!(e.contains("notes.txt") && e.contains("does not list"), "{e}");
        assert_eq!(fs::read(out.join("notes.txt")).unwrap(), b"mine");
        fs::remove_file(out.join("notes.txt")).unwrap();
        // a directory without the marker holding a file of the same name: not written by hcpdem
        let plain = d.join("plain");
        fs::create_dir(&plain).unwrap();
        fs::write(plain.join("a.json"), b"user's").unwrap();
        let e = OutputSet::create(&plain, &["a.json"]).unwrap_err().to_string();
        assert!(e.contains("a.json") && e.contains("no .hcpdem-output-set marker"), "{e}");
        assert_eq!(fs::read(plain.join("a.json")).unwrap(), b"user's");
        // a file added inside a subdirectory of the set (a campaign's run directory) is refused too
        let mut s = OutputSet::create(&out, &["a.json"]).unwrap();
        s.write("a.json", b"A1").unwrap();
        fs::create_dir(s.path("runs")).unwrap();
        fs::write(s.path("runs/r1.csv"), b"r1").unwrap();
        s.commit().unwrap();
        assert_eq!(manifest(&out).unwrap().unwrap(), vec!["a.json", "runs/r1.csv"]);
        fs::write(out.join("runs/notes.txt"), b"mine").unwrap();
        let e = OutputSet::create(&out, &["a.json"]).unwrap_err().to_string();
        assert!(e.contains("runs/notes.txt"), "{e}");
        fs::remove_file(out.join("runs/notes.txt")).unwrap();
        // a marker of the earlier form (top-level names only) covers its directories
        fs::write(out.join(MARKER), "# files\na.json\nruns\n").unwrap();
        assert!(check_replaceable(&out, Some("a.json")).is_ok());
        // the earlier set is still replaceable
        let mut s = OutputSet::create(&out, &["a.json"]).unwrap();
        s.write("a.json", b"A2").unwrap();
        s.commit().unwrap();
        assert_eq!(fs::read(out.join("a.json")).unwrap(), b"A2");
        fs::remove_dir_all(&d).unwrap();
    }

    #[cfg(target_os = "linux")]
    #[test]
    fn stale_staging_of_a_dead_process_is_removed() {
        let d = scratch("stale");
        let out = d.join("results");
        // pid 2^22 + 1 is above Linux's pid_max limit (4194304): no such process
        let stale = d.join(".results.hcpdem-staging-4194305-0");
        fs::create_dir(&stale).unwrap();
        fs::write(stale.join("x"), b"x").unwrap();
        let alive = d.join(format!(".results.hcpdem-staging-{}-999", std::process::id()));
        fs::create_dir(&alive).unwrap();
        let s = OutputSet::create(&out, &["a"]).unwrap();
        drop(s);
        assert!(!stale.exists(), "the dead process's staging is removed");
        assert!(alive.exists(), "a live process's staging is left alone");
        fs::remove_dir_all(&d).unwrap();
    }

    #[cfg(unix)]
    #[test]
    fn inputs_are_regular_files_of_bounded_size() {
        let e = read_text(Path::new("/dev/zero"), "the mix file").unwrap_err().to_string();
        assert!(e.contains("the mix file") && e.contains("/dev/zero") && e.contains("not a regular file"), "{e}");
        let d = scratch("read");
        let e = read_text(&d, "the scene file").unwrap_err().to_string();
        assert!(e.contains("directory"), "{e}");
        let big = d.join("big.csv");
        fs::write(&big, vec![b'1'; 1000]).unwrap();
        let e = read_capped(&big, "the curve", 999).unwrap_err().to_string();
        assert!(e.contains("1000 B") && e.contains("999 B"), "{e}");
        assert_eq!(read_capped(&big, "the curve", 1000).unwrap().len(), 1000);
        fs::write(&big, b"ok\xff").unwrap();
        let e = read_text(&big, "the curve").unwrap_err().to_string();
        assert!(e.contains("UTF-8") && e.contains("offset 2"), "{e}");
        let e = read_text(&d.join("missing.toml"), "--mix-file").unwrap_err().to_string();
        assert!(e.contains("--mix-file") && e.contains("missing.toml"), "{e}");
        #[cfg(target_os = "linux")]
        {
            // a named pipe is refused without blocking on it
            let fifo = d.join("fifo");
            let c = std::ffi::CString::new(fifo.to_str().unwrap()).unwrap();
            // SAFETY: a valid NUL-terminated path.
            assert_eq!(unsafe { libc::mkfifo(c.as_ptr(), 0o600) }, 0);
            assert!(read_text(&fifo, "the scene file").unwrap_err().to_string().contains("not a regular file"));
        }
        fs::remove_dir_all(&d).unwrap();
    }

    #[test]
    fn the_guard_compares_every_input_with_every_output() {
        let d = scratch("guard");
        let run = d.join("D");
        fs::create_dir(&run).unwrap();
        let summary = run.join("summary.json");
        fs::write(&summary, b"{}").unwrap();
        let scene = d.join("scene.toml");
        fs::write(&scene, b"x").unwrap();
        // an input inside the output set (idt --mix-file D/summary.json --out D)
        let mut g = Guard::new();
        g.input("--mix-file", &summary).output_set("--out", &run);
        let e = g.check().unwrap_err().to_string();
        assert!(e.contains("--out") && e.contains("--mix-file") && e.contains("summary.json"), "{e}");
        // the same through a link and through `..`
        #[cfg(unix)]
        {
            let link = d.join("link");
            std::os::unix::fs::symlink(&run, &link).unwrap();
            let mut g = Guard::new();
            g.input("--mix-file", &d.join("link/summary.json")).output_set("--out", &d.join("x/../D"));
            assert!(g.check().is_err());
            let mut g = Guard::new();
            g.input("--mix-file", &summary).output_set("--out", &link);
            assert!(g.check().is_err());
        }
        // an output file that is an input, or an input directory
        let mut g = Guard::new();
        g.input_dir("NEW", &run, &["summary.json"]).output_file("--svg", &summary);
        assert!(g.check().unwrap_err().to_string().contains("--svg"));
        let mut g = Guard::new();
        g.input_dir("NEW", &run, &[]).output_file("--svg", &run);
        assert!(g.check().is_err());
        // an output file inside an output set, two outputs the same, nested sets
        let mut g = Guard::new();
        g.output_file("--history", &d.join("out/h.csv")).output_set("--out", &d.join("out"));
        assert!(g.check().unwrap_err().to_string().contains("inside"));
        let mut g = Guard::new();
        g.output_file("--history", &d.join("h.csv")).output_file("--contact-forces", &d.join("./h.csv"));
        assert!(g.check().unwrap_err().to_string().contains("same file"));
        let mut g = Guard::new();
        g.output_set("--out", &d.join("a")).output_set("--plots", &d.join("a/b"));
        assert!(g.check().unwrap_err().to_string().contains("overlap"));
        // a directory of other files is refused by the guard, before any run
        let mut g = Guard::new();
        g.input("SCENE", &scene).output_set("--out", &run);
        assert!(g.check().unwrap_err().to_string().contains("summary.json"));
        // a carried input may lie inside the set, but is not an output file
        let mut g = Guard::new();
        g.carried_input("--resume", &summary).output_set("--out", &d.join("P"));
        assert!(g.check().is_ok());
        g.output_file("--json-out", &summary);
        assert!(g.check().is_err());
        // disjoint paths pass
        let mut g = Guard::new();
        g.input("SCENE", &scene).output_set("--out", &d.join("new")).output_file("--history", &d.join("h.csv"));
        assert!(g.check().is_ok(), "{:?}", g.check());
        fs::remove_dir_all(&d).unwrap();
    }

    #[test]
    fn resolve_handles_missing_tails() {
        let d = scratch("resolve");
        let real = fs::canonicalize(&d).unwrap();
        assert_eq!(resolve(&d.join("a/b/../c")).unwrap(), real.join("a/c"));
        assert_eq!(resolve(&d.join("./x")).unwrap(), real.join("x"));
        fs::remove_dir_all(&d).unwrap();
    }
}
