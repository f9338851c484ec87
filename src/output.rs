//! Writing the output folder so that a run never leaves a half-written file behind, and
//! never a mixed folder.
//!
//! - Every file is first written in full to a temporary beside its target, created with
//!   a unique name and create-new semantics (the `tempfile` crate), so nothing planted
//!   at a fixed name is ever followed.
//! - Only when all are written are they moved into place (a rename is atomic on one file
//!   system). The files they replace are first moved aside; if any move fails, the new
//!   files are taken out again and the old ones put back: the folder is as it was, or
//!   wholly new.
//! - An exclusive lock on `.synth.lock` in the folder is held for the whole write, so
//!   two runs into one folder at once write one after the other, never into each other.
//!
//! Entry points: [`check_dir`], [`write_files`].

use std::io::{self, Write as _};
use std::path::{Path, PathBuf};

/// One output file: its name in the folder and its bytes.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct OutputFile {
    /// File name (no folders).
    pub name: String,
    /// Contents.
    pub bytes: Vec<u8>,
}

impl OutputFile {
    /// A file from text.
    pub fn text(name: impl Into<String>, text: impl Into<String>) -> OutputFile {
        OutputFile { name: name.into(), bytes: text.into().into_bytes() }
    }
}

/// The lock file's name in an output folder.
pub const LOCK_FILE: &str = ".synth.lock";

/// Checks before any work that `dir` can be an output folder: it is (or can be made) a
/// folder, and a file can be created in it.
pub fn check_dir(dir: &Path) -> io::Result<()> {
    if dir.exists() && !dir.is_dir() {
        return Err(io::Error::new(io::ErrorKind::AlreadyExists, "it exists and is not a folder"));
    }
    std::fs::create_dir_all(dir)?;
    let probe = tempfile::Builder::new().prefix(".synth-probe-").tempfile_in(dir)?;
    drop(probe);
    Ok(())
}

/// Writes every file into `dir` (created if need be), all or nothing.
pub fn write_files(dir: &Path, files: &[OutputFile]) -> io::Result<Vec<PathBuf>> {
    std::fs::create_dir_all(dir)?;
    for f in files {
        let bad = f.name.is_empty() || f.name.contains(['/', '\\']) || f.name == "." || f.name == "..";
        if bad {
            return Err(io::Error::new(
                io::ErrorKind::InvalidInput,
                format!("`{}` is not a file name", f.name),
            ));
        }
    }
    let lock =
        std::fs::OpenOptions::new().create(true).truncate(false).write(true).open(dir.join(LOCK_FILE))?;
    lock.lock()?;
    // 1. Every file in full, to temporaries (removed on drop if anything fails).
    let mut temps = Vec::with_capacity(files.len());
    for f in files {
        let mut t = tempfile::Builder::new()
            .prefix(&format!(".{}.", f.name))
            .suffix(".synth-partial")
            .tempfile_in(dir)?;
        t.write_all(&f.bytes)?;
        t.as_file().sync_data()?;
        temps.push((t, dir.join(&f.name)));
    }
    // 2. The old files aside, then the new ones in; on a failure, everything back.
    let mut aside: Vec<(PathBuf, PathBuf)> = Vec::new();
    let mut placed: Vec<PathBuf> = Vec::new();
    let mut result: io::Result<()> = Ok(());
    for (t, target) in temps {
        if target.is_dir() {
            result =
                Err(io::Error::new(io::ErrorKind::IsADirectory, format!("{} is a folder", target.display())));
            break;
        }
        if target.exists() {
            // A unique name reserved (create-new), then the old file moved over it.
            let keep_path = match tempfile::Builder::new().prefix(".synth-old-").tempfile_in(dir) {
                Ok(t) => match t.into_temp_path().keep() {
                    Ok(p) => p,
                    Err(e) => {
                        result = Err(e.error);
                        break;
                    }
                },
                Err(e) => {
                    result = Err(e);
                    break;
                }
            };
            if let Err(e) = std::fs::rename(&target, &keep_path) {
                let _ = std::fs::remove_file(&keep_path);
                result = Err(e);
                break;
            }
            aside.push((keep_path, target.clone()));
        }
        match t.persist(&target) {
            Ok(_) => placed.push(target),
            Err(e) => {
                result = Err(e.error);
                break;
            }
        }
    }
    if let Err(e) = result {
        for p in &placed {
            let _ = std::fs::remove_file(p);
        }
        for (keep, target) in &aside {
            let _ = std::fs::rename(keep, target);
        }
        return Err(e);
    }
    for (keep, _) in &aside {
        let _ = std::fs::remove_file(keep);
    }
    Ok(placed)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_failed_move_leaves_the_folder_as_it_was() {
        let dir = tempfile::tempdir().unwrap();
        std::fs::write(dir.path().join("a.txt"), "old a").unwrap();
        std::fs::create_dir(dir.path().join("c.txt")).unwrap();
        let files = [
            OutputFile::text("a.txt", "new a"),
            OutputFile::text("b.txt", "new b"),
            OutputFile::text("c.txt", "new c"),
        ];
        assert!(write_files(dir.path(), &files).is_err());
        assert_eq!(std::fs::read_to_string(dir.path().join("a.txt")).unwrap(), "old a");
        assert!(!dir.path().join("b.txt").exists());
        let left: Vec<String> = std::fs::read_dir(dir.path())
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .filter(|n| n != LOCK_FILE)
            .collect();
        let mut left = left;
        left.sort();
        assert_eq!(left, ["a.txt", "c.txt"], "temporaries left behind");
    }

    #[test]
    fn a_planted_symlink_is_not_followed() {
        let dir = tempfile::tempdir().unwrap();
        let victim = dir.path().join("victim");
        std::fs::write(&victim, "keep").unwrap();
        let out = dir.path().join("out");
        std::fs::create_dir(&out).unwrap();
        #[cfg(unix)]
        std::os::unix::fs::symlink(&victim, out.join(".report.md.synth-partial")).unwrap();
        write_files(&out, &[OutputFile::text("report.md", "new")]).unwrap();
        assert_eq!(std::fs::read_to_string(&victim).unwrap(), "keep");
        assert_eq!(std::fs::read_to_string(out.join("report.md")).unwrap(), "new");
    }
}
