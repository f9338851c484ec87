//! Writing the output folder so that a run never leaves a half-written file behind, and
//! never a mixed folder.
//!
//! - Every file is first written in full to a temporary beside its target, created with
//!   a unique name and create-new semantics (the `tempfile` crate), so nothing planted
//!   at a fixed name is ever followed. Its mode is 0666 less the umask, as for any file
//!   a program creates.
//! - Only when all are written are they moved into place (a rename is atomic on one file
//!   system). The files they replace are first moved aside; if any move fails, the new
//!   files are taken out again and the old ones put back: the folder is as it was, or
//!   wholly new.
//! - An exclusive lock on `.synth.lock` in the folder is held for the whole write, so
//!   two runs into one folder at once write one after the other, never into each other.
//!   The lock is opened without following a link: a planted link is refused.
//! - The folder is one run's files: a manifest per kind of job (`.synth-manifest-<job>`)
//!   lists what that job wrote, and a job's files that its last write no longer makes
//!   (`parts_a3.dxf` after a switch to A4, `<old name>.urdf` after a rename) are removed.
//!   Files synth did not write are never touched.
//! - Temporaries that a killed run left (`.*.synth-partial`, `.synth-old-*`,
//!   `.synth-probe-*`) are removed by the next write, under the lock.
//!
//! Entry points: [`check_dir`], [`write_files`], [`write_new_file`].

use std::collections::BTreeSet;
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

/// The prefix of the manifests' names: `.synth-manifest-<job>`.
pub const MANIFEST_PREFIX: &str = ".synth-manifest-";

/// Checks before any work that `dir` can be an output folder, without creating it: it
/// is a folder a file can be created in, or it does not exist yet and the nearest folder
/// above it that does is one.
pub fn check_dir(dir: &Path) -> io::Result<()> {
    let mut probe_in = dir.to_path_buf();
    loop {
        match std::fs::metadata(&probe_in) {
            Ok(m) if m.is_dir() => break,
            Ok(_) => {
                let what = if probe_in == dir { "it exists" } else { "a part of its path exists" };
                return Err(io::Error::new(
                    io::ErrorKind::AlreadyExists,
                    format!("{what} and is not a folder"),
                ));
            }
            Err(e) if e.kind() == io::ErrorKind::NotFound => {
                let parent = probe_in.parent().map(Path::to_path_buf).unwrap_or_default();
                probe_in = if parent.as_os_str().is_empty() { PathBuf::from(".") } else { parent };
            }
            Err(e) => return Err(e),
        }
    }
    let probe = tempfile::Builder::new().prefix(".synth-probe-").tempfile_in(&probe_in)?;
    drop(probe);
    Ok(())
}

/// A file name that is one plain name in the folder.
fn plain_name(name: &str) -> bool {
    !(name.is_empty() || name.contains(['/', '\\', '\n', '\0']) || name == "." || name == "..")
}

/// Whether a name is one of the temporaries a write makes (and a killed one leaves).
fn is_temporary(name: &str) -> bool {
    (name.starts_with('.') && name.ends_with(".synth-partial"))
        || name.starts_with(".synth-old-")
        || name.starts_with(".synth-probe-")
}

/// The names a manifest lists (one a line); an unreadable or odd manifest lists nothing.
fn read_manifest(path: &Path) -> BTreeSet<String> {
    let regular = std::fs::symlink_metadata(path).is_ok_and(|m| m.is_file() && m.len() < 1 << 20);
    if !regular {
        return BTreeSet::new();
    }
    std::fs::read_to_string(path)
        .map(|t| t.lines().filter(|l| plain_name(l) && !l.starts_with('.')).map(str::to_string).collect())
        .unwrap_or_default()
}

/// Opens the folder's lock file for writing, never through a link.
fn open_lock(dir: &Path) -> io::Result<std::fs::File> {
    let path = dir.join(LOCK_FILE);
    if let Ok(m) = std::fs::symlink_metadata(&path)
        && !m.is_file()
    {
        return Err(io::Error::new(
            io::ErrorKind::InvalidInput,
            format!("{} is not a plain file (a link?): remove it", path.display()),
        ));
    }
    let mut o = std::fs::OpenOptions::new();
    o.create(true).truncate(false).write(true);
    #[cfg(unix)]
    {
        use std::os::unix::fs::OpenOptionsExt as _;
        o.custom_flags(libc::O_NOFOLLOW);
    }
    o.open(&path)
}

/// A temporary in `dir` with the mode a new file gets (0666 less the umask).
fn temporary(dir: &Path, prefix: &str, suffix: &str) -> io::Result<tempfile::NamedTempFile> {
    let mut b = tempfile::Builder::new();
    b.prefix(prefix).suffix(suffix);
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt as _;
        b.permissions(std::fs::Permissions::from_mode(0o666));
    }
    b.tempfile_in(dir)
}

/// How many threads [`write_files`] syncs the files on.
const SYNC_THREADS: usize = 8;

/// Writes every file into `dir` (created if need be), all or nothing, as the files of
/// the job `job` (`run`, `sweep`, …): what that job wrote before and does not write now
/// is removed.
pub fn write_files(dir: &Path, files: &[OutputFile], job: &str) -> io::Result<Vec<PathBuf>> {
    std::fs::create_dir_all(dir)?;
    for f in files {
        if !plain_name(&f.name) || f.name.starts_with(MANIFEST_PREFIX) || f.name == LOCK_FILE {
            return Err(io::Error::new(
                io::ErrorKind::InvalidInput,
                format!("`{}` is not a file name", f.name),
            ));
        }
    }
    let lock = open_lock(dir)?;
    lock.lock()?;
    // 0. What a killed run left behind.
    if let Ok(entries) = std::fs::read_dir(dir) {
        for e in entries.flatten() {
            let name = e.file_name().to_string_lossy().into_owned();
            if is_temporary(&name) && e.file_type().is_ok_and(|t| t.is_file()) {
                let _ = std::fs::remove_file(e.path());
            }
        }
    }
    // 1. Every file in full, to temporaries (removed on drop if anything fails); the new
    //    manifest among them, so it is placed with the files it lists.
    let manifest_name = format!("{MANIFEST_PREFIX}{job}");
    let names: BTreeSet<String> = files.iter().map(|f| f.name.clone()).collect();
    let manifest =
        OutputFile::text(manifest_name.clone(), names.iter().map(|n| format!("{n}\n")).collect::<String>());
    let mut temps = Vec::with_capacity(files.len() + 1);
    for f in files.iter().chain(std::iter::once(&manifest)) {
        let mut t = temporary(dir, &format!(".{}.", f.name), ".synth-partial")?;
        t.write_all(&f.bytes)?;
        temps.push((t, dir.join(&f.name)));
    }
    // Each temporary on the disk before any is placed, so that a crash leaves either an
    // old file or a whole new one. The syncs wait on the disk, not the processors: a few
    // at a time. On a failure, the first in the files' order is returned.
    let syncs: Vec<io::Result<()>> = std::thread::scope(|scope| {
        let per = temps.len().div_ceil(SYNC_THREADS).max(1);
        let workers: Vec<_> = temps
            .chunks(per)
            .map(|chunk| scope.spawn(move || chunk.iter().map(|(t, _)| t.as_file().sync_data()).collect()))
            .collect();
        workers
            .into_iter()
            .flat_map(|w| {
                w.join().unwrap_or_else(|_| vec![Err(io::Error::other("a file's sync thread panicked"))])
            })
            .collect()
    });
    syncs.into_iter().collect::<io::Result<()>>()?;
    // What this job wrote last time, and what the other jobs' manifests keep.
    let old = read_manifest(&dir.join(&manifest_name));
    let mut kept_by_others = BTreeSet::new();
    if let Ok(entries) = std::fs::read_dir(dir) {
        for e in entries.flatten() {
            let name = e.file_name().to_string_lossy().into_owned();
            if name.starts_with(MANIFEST_PREFIX) && name != manifest_name {
                kept_by_others.extend(read_manifest(&e.path()));
            }
        }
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
            let keep_path = match temporary(dir, ".synth-old-", "") {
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
    // 3. This job's files of last time that it no longer writes (plain files only).
    for stale in old.difference(&names).filter(|n| !kept_by_others.contains(*n)) {
        let path = dir.join(stale);
        if std::fs::symlink_metadata(&path).is_ok_and(|m| m.is_file()) {
            let _ = std::fs::remove_file(&path);
        }
    }
    placed.retain(|p| p.file_name().is_none_or(|n| n != manifest_name.as_str()));
    Ok(placed)
}

/// Writes one file at `path` whole (a temporary, then a rename), with no lock and no
/// manifest: a design file `synth init` makes in the user's own folder. `replace`: an
/// existing file is overwritten; otherwise one that exists is an error.
pub fn write_new_file(path: &Path, bytes: &[u8], replace: bool) -> io::Result<()> {
    let dir = path.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
    let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    let mut t = temporary(dir, &format!(".{name}."), ".synth-partial")?;
    t.write_all(bytes)?;
    t.as_file().sync_data()?;
    if replace {
        t.persist(path).map_err(|e| e.error)?;
    } else {
        t.persist_noclobber(path).map_err(|e| e.error)?;
    }
    Ok(())
}

/// The text of a csv writer that wrote to memory.
pub fn csv_text(w: csv::Writer<Vec<u8>>) -> Result<String, csv::Error> {
    let bytes = w.into_inner().map_err(|e| csv::Error::from(e.into_error()))?;
    // Every field written was a Rust string, so the bytes are UTF-8.
    Ok(String::from_utf8_lossy(&bytes).into_owned())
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
        assert!(write_files(dir.path(), &files, "run").is_err());
        assert_eq!(std::fs::read_to_string(dir.path().join("a.txt")).unwrap(), "old a");
        assert!(!dir.path().join("b.txt").exists());
        let left: Vec<String> = std::fs::read_dir(dir.path())
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .filter(|n| n != LOCK_FILE && !n.starts_with(MANIFEST_PREFIX))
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
        write_files(&out, &[OutputFile::text("report.md", "new")], "run").unwrap();
        assert_eq!(std::fs::read_to_string(&victim).unwrap(), "keep");
        assert_eq!(std::fs::read_to_string(out.join("report.md")).unwrap(), "new");
    }
}
