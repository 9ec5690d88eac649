//! Output sets written as a whole: every file goes into a temporary sibling directory, is flushed
//! and synced, and the directory is then swapped in with renames — a failed run leaves the previous
//! set intact, never a mix of old and new files.

use std::io::Write as _;
use std::path::Path;

use anyhow::{Context, Result, bail};

/// Write `files` (name, bytes) as the directory `dir`, replacing a previous set.
pub fn write_set(dir: &Path, files: &[(String, Vec<u8>)]) -> Result<()> {
    let parent = match dir.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => std::path::PathBuf::from("."),
    };
    let name = dir.file_name().with_context(|| format!("{}: not a directory name", dir.display()))?;
    std::fs::create_dir_all(&parent).with_context(|| format!("creating {}", parent.display()))?;
    if dir.exists() && !dir.is_dir() {
        bail!("{} exists and is not a directory", dir.display());
    }
    let tmp = parent.join(format!(".{}.tmp-{}", name.to_string_lossy(), std::process::id()));
    let old = parent.join(format!(".{}.old-{}", name.to_string_lossy(), std::process::id()));
    let _ = std::fs::remove_dir_all(&tmp);
    std::fs::create_dir(&tmp).with_context(|| format!("creating {}", tmp.display()))?;
    let written = (|| -> Result<()> {
        for (file, bytes) in files {
            let path = tmp.join(file);
            let mut f = std::fs::File::create(&path).with_context(|| format!("creating {}", path.display()))?;
            f.write_all(bytes).with_context(|| format!("writing {}", path.display()))?;
            f.flush().with_context(|| format!("flushing {}", path.display()))?;
            f.sync_all().with_context(|| format!("syncing {}", path.display()))?;
        }
        Ok(())
    })();
    if let Err(e) = written {
        let _ = std::fs::remove_dir_all(&tmp);
        return Err(e);
    }
    if dir.exists() {
        std::fs::rename(dir, &old).with_context(|| format!("moving the previous {} aside", dir.display()))?;
    }
    if let Err(e) = std::fs::rename(&tmp, dir) {
        // put the previous set back
        if old.exists() {
            let _ = std::fs::rename(&old, dir);
        }
        return Err(e).with_context(|| format!("moving the new set into {}", dir.display()));
    }
    if old.exists() {
        std::fs::remove_dir_all(&old).with_context(|| format!("removing the previous set {}", old.display()))?;
    }
    Ok(())
}
