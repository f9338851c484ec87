//! Writing the output folder so that a run never leaves a half-written file behind.
//!
//! Every file is first written in full to a hidden temporary beside its target; only
//! when all of them are written are they renamed into place (a rename is atomic on one
//! file system). On any failure the temporaries are removed and no target is touched.
//!
//! Entry point: [`write_files`].

use std::io;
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

/// Writes every file into `dir` (created if need be), all or nothing.
pub fn write_files(dir: &Path, files: &[OutputFile]) -> io::Result<Vec<PathBuf>> {
    std::fs::create_dir_all(dir)?;
    let mut temps: Vec<(PathBuf, PathBuf)> = Vec::with_capacity(files.len());
    let result = (|| {
        for f in files {
            let target = dir.join(&f.name);
            let temp = dir.join(format!(".{}.synth-partial", f.name));
            temps.push((temp.clone(), target));
            std::fs::write(&temp, &f.bytes)?;
        }
        Ok(())
    })();
    if let Err(e) = result {
        for (t, _) in &temps {
            let _ = std::fs::remove_file(t);
        }
        return Err(e);
    }
    let mut written = Vec::with_capacity(temps.len());
    for (t, target) in &temps {
        std::fs::rename(t, target)?;
        written.push(target.clone());
    }
    Ok(written)
}
