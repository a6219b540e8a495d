//! Output files written whole or not at all: each is written under a temporary name beside
//! its final one (`NAME.partial`) and renamed when complete, so a reader (or a crashed run)
//! never sees half a file under the real name.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

/// The partial files and the directories made for them that are being written now, for
/// [`remove_unfinished`]: an interrupted run (SIGINT, SIGTERM) leaves none behind.
static UNFINISHED: Mutex<Vec<(PathBuf, bool)>> = Mutex::new(Vec::new());

/// Records `path` as being written (`dir`: a directory made for the output, removed if it is
/// left empty).
pub fn register_unfinished(path: &Path, dir: bool) {
    if let Ok(mut u) = UNFINISHED.lock() {
        u.push((path.to_path_buf(), dir));
    }
}

/// `path` is finished (or removed): no longer removed by [`remove_unfinished`].
pub fn unregister_unfinished(path: &Path) {
    if let Ok(mut u) = UNFINISHED.lock() {
        if let Some(i) = u.iter().rposition(|(p, _)| p == path) {
            u.remove(i);
        }
    }
}

/// Removes every partial file still being written, then the directories made for them that
/// are left empty: what a front end calls when the run is interrupted, before it exits.
pub fn remove_unfinished() {
    let Ok(mut u) = UNFINISHED.lock() else {
        return;
    };
    for (p, dir) in u.iter().rev() {
        let _ = if *dir {
            std::fs::remove_dir(p)
        } else {
            std::fs::remove_file(p)
        };
    }
    u.clear();
}

/// The temporary name a file is written under before it is renamed to `path`.
pub fn partial_name(path: &Path) -> PathBuf {
    let mut name = path.file_name().unwrap_or_default().to_os_string();
    name.push(".partial");
    path.with_file_name(name)
}

/// Writes `bytes` to `path` through a temporary file renamed when complete.
///
/// ```
/// let p = std::env::temp_dir().join(format!("auv-doc-{}.csv", std::process::id()));
/// auv_io::output::write_atomic(&p, "speed_mps,power_w\n0,20\n")?;
/// assert!(std::fs::read_to_string(&p)?.starts_with("speed_mps"));
/// assert!(!auv_io::output::partial_name(&p).exists());
/// # std::fs::remove_file(&p)?;
/// # Ok::<(), std::io::Error>(())
/// ```
pub fn write_atomic(path: &Path, bytes: impl AsRef<[u8]>) -> std::io::Result<()> {
    let tmp = partial_name(path);
    std::fs::write(&tmp, bytes).and_then(|_| std::fs::rename(&tmp, path))
}

/// A file being written under its temporary name; [`AtomicFile::commit`] renames it to its
/// final name. Dropped without a commit, the partial file is removed.
pub struct AtomicFile {
    writer: Option<std::io::BufWriter<std::fs::File>>,
    tmp: PathBuf,
    path: PathBuf,
}

impl AtomicFile {
    /// Starts writing `path` (as `path.partial`).
    pub fn create(path: &Path) -> std::io::Result<Self> {
        let tmp = partial_name(path);
        let f = std::fs::File::create(&tmp)?;
        register_unfinished(&tmp, false);
        Ok(Self {
            writer: Some(std::io::BufWriter::new(f)),
            tmp,
            path: path.to_path_buf(),
        })
    }

    /// Flushes and renames the file to its final name.
    pub fn commit(mut self) -> std::io::Result<()> {
        let w = self.writer.take().expect("committed once");
        let f = w.into_inner().map_err(|e| e.into_error())?;
        f.sync_all()?;
        drop(f);
        unregister_unfinished(&self.tmp);
        std::fs::rename(&self.tmp, &self.path)
    }
}

impl Write for AtomicFile {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        self.writer.as_mut().expect("not committed").write(buf)
    }
    fn flush(&mut self) -> std::io::Result<()> {
        self.writer.as_mut().expect("not committed").flush()
    }
}

impl Drop for AtomicFile {
    fn drop(&mut self) {
        if self.writer.take().is_some() {
            let _ = std::fs::remove_file(&self.tmp);
            unregister_unfinished(&self.tmp);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_file_appears_only_when_complete() {
        let dir = std::env::temp_dir().join(format!("auv-io-output-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join("a.csv");
        let mut f = AtomicFile::create(&p).unwrap();
        writeln!(f, "x,y").unwrap();
        f.flush().unwrap();
        assert!(!p.exists() && partial_name(&p).exists());
        f.commit().unwrap();
        assert_eq!(std::fs::read_to_string(&p).unwrap(), "x,y\n");
        assert!(!partial_name(&p).exists());
        // Abandoned: nothing under either name.
        let q = dir.join("b.csv");
        drop(AtomicFile::create(&q).unwrap());
        assert!(!q.exists() && !partial_name(&q).exists());
        write_atomic(&q, "z").unwrap();
        assert_eq!(std::fs::read_to_string(&q).unwrap(), "z");
    }
}
