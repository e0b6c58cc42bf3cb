//! Outputs that cannot destroy anything.
//!
//! - [`Outputs`] checks every output path of a command before any work starts: against every
//!   input, every other output and the built-in assets, and that its folder exists;
//! - [`write_atomic`] replaces only a regular file (never a device, a FIFO, a folder or a
//!   symbolic link), through a temporary file created exclusively (`O_EXCL`, a random name)
//!   beside it, synced, then renamed into place. The temporary file is removed on every
//!   failure, and on SIGINT, SIGTERM or SIGHUP ([`super::cleanup`]).

use super::{builtin, FileError, FileErrorKind};
use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

/// Set by the authoring tool, which rebuilds the built-in motions in `assets/`: every other
/// command refuses to write there.
static ASSETS_WRITABLE: AtomicBool = AtomicBool::new(false);

/// Let this process write into the built-in assets folder (`tangent author` only).
pub fn allow_writing_assets() {
    ASSETS_WRITABLE.store(true, Ordering::Relaxed);
}

/// The files one command reads and writes. [`Outputs::check`] runs before any work, so a bad
/// output path fails the command before it has spent minutes or written half its files.
#[derive(Clone, Debug, Default)]
pub struct Outputs {
    inputs: Vec<PathBuf>,
    outputs: Vec<(&'static str, PathBuf)>,
}

impl Outputs {
    pub fn new() -> Self {
        Outputs::default()
    }

    /// A file the command reads (`builtin:NAME` is resolved to its file), with the files a
    /// `.gltf` names (its buffers and images), which are inputs too.
    pub fn input(&mut self, path: &Path) -> &mut Self {
        // Resolved in `check`, so that building the list reads nothing.
        self.inputs.push(path.to_path_buf());
        self
    }

    /// Every input of `other` as an input here too.
    pub fn inputs_from(&mut self, other: &Outputs) -> &mut Self {
        self.inputs.extend(other.inputs.iter().cloned());
        self
    }

    /// A file the command writes, given by `flag` (`--out`, `--report`).
    pub fn output(&mut self, flag: &'static str, path: &Path) -> &mut Self {
        self.outputs.push((flag, path.to_path_buf()));
        self
    }

    /// Every output is writable ([`check_output`]), is none of the inputs, and is given once.
    pub fn check(&self) -> Result<(), FileError> {
        let mut inputs = Vec::with_capacity(self.inputs.len());
        for path in &self.inputs {
            let p = builtin::resolve(path).unwrap_or_else(|_| path.to_path_buf());
            inputs.extend(gltf_uris(&p));
            inputs.push(p);
        }
        for (i, (flag, out)) in self.outputs.iter().enumerate() {
            check_output(out)?;
            for input in &inputs {
                if same_file(out, input) {
                    return Err(FileError::new(
                        out,
                        FileErrorKind::WouldOverwriteInput {
                            input: input.clone(),
                        },
                    ));
                }
            }
            for (other_flag, other) in &self.outputs[..i] {
                if same_file(out, other) {
                    return Err(FileError::new(
                        out,
                        FileErrorKind::OutputGivenTwice {
                            first: other_flag,
                            second: flag,
                        },
                    ));
                }
            }
        }
        Ok(())
    }
}

/// The files beside a `.gltf` that its buffers and images name (not data URIs); nothing for
/// another file or one that cannot be read as JSON (loading it will say why).
fn gltf_uris(path: &Path) -> Vec<PathBuf> {
    let is_gltf = path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("gltf"));
    if !is_gltf {
        return Vec::new();
    }
    let Ok(text) = super::read::read_text_bounded(path, crate::limits::FILE_BYTES) else {
        return Vec::new();
    };
    let Ok(json) = serde_json::from_str::<serde_json::Value>(&text) else {
        return Vec::new();
    };
    let dir = folder_of(path);
    ["buffers", "images"]
        .iter()
        .filter_map(|k| json.get(k).and_then(|v| v.as_array()))
        .flatten()
        .filter_map(|b| b.get("uri").and_then(|u| u.as_str()))
        .filter(|u| !u.starts_with("data:"))
        .map(|u| dir.join(super::gltf_import::percent_decode(u)))
        .collect()
}

/// An error when `out` names the same file as one of `inputs`: inputs are never overwritten.
pub fn refuse_overwriting_inputs(out: &Path, inputs: &[&Path]) -> Result<(), FileError> {
    let mut o = Outputs::new();
    for i in inputs {
        o.input(i);
    }
    o.output("the output", out).check()
}

/// `path` can be written: it has a file name, its folder exists, it is not inside the built-in
/// assets, and it is absent or a regular file (not a link, a device, a FIFO or a folder).
pub fn check_output(path: &Path) -> Result<(), FileError> {
    if path.file_name().is_none() {
        return Err(FileError::new(path, FileErrorKind::NoFileName));
    }
    let dir = folder_of(path);
    match fs::metadata(&dir) {
        Ok(m) if m.is_dir() => {}
        _ => {
            return Err(FileError::new(
                path,
                FileErrorKind::NoSuchFolder { folder: dir },
            ))
        }
    }
    match fs::symlink_metadata(path) {
        Ok(m) if !m.file_type().is_file() => {
            return Err(FileError::new(path, FileErrorKind::WouldReplaceNonRegular))
        }
        _ => {}
    }
    if !ASSETS_WRITABLE.load(Ordering::Relaxed) {
        let assets = builtin::assets_dir();
        if let (Ok(a), Ok(d)) = (fs::canonicalize(&assets), fs::canonicalize(&dir)) {
            if d.starts_with(&a) {
                return Err(FileError::new(
                    path,
                    FileErrorKind::WouldOverwriteBuiltin { assets: a },
                ));
            }
        }
    }
    Ok(())
}

/// Write `bytes` to `path` so that nothing is lost on failure: checked by [`check_output`],
/// written to an exclusively created temporary file in the same folder, synced, and renamed
/// over `path`. On any failure the temporary file is removed and `path` is as it was.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), FileError> {
    check_output(path)?;
    let dir = folder_of(path);
    let name = path.file_name().unwrap_or_default().to_string_lossy();
    let io = |tmp: &Path, e: std::io::Error| {
        FileError::new(
            path,
            FileErrorKind::Write {
                tmp: tmp.to_path_buf(),
                error: Arc::new(e),
            },
        )
    };
    let prefix = format!(".{name}.");
    let mut builder = tempfile::Builder::new();
    builder.prefix(&prefix).suffix(".tmp");
    // The mode a plain write would give (0666 less the umask), or the replaced file's own:
    // tempfile's default, 0600, would hide an export from everyone else.
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        let mode = fs::metadata(path)
            .map(|m| m.permissions().mode() & 0o7777)
            .unwrap_or(0o666);
        builder.permissions(fs::Permissions::from_mode(mode));
    }
    let mut tmp = builder.tempfile_in(&dir).map_err(|e| io(&dir, e))?;
    #[cfg(unix)]
    let _pending = super::cleanup::Pending::new(tmp.path());
    tmp.write_all(bytes).map_err(|e| io(tmp.path(), e))?;
    tmp.as_file().sync_all().map_err(|e| io(tmp.path(), e))?;
    // Checked again just before the rename: the path may have been replaced meanwhile.
    check_output(path)?;
    let tmp_path = tmp.path().to_path_buf();
    tmp.persist(path).map_err(|e| {
        FileError::new(
            path,
            FileErrorKind::Rename {
                tmp: tmp_path,
                error: Arc::new(e.error),
            },
        )
    })?;
    Ok(())
}

/// The folder a path's file is in (`.` for a bare name).
fn folder_of(path: &Path) -> PathBuf {
    path.parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."))
        .to_path_buf()
}

/// Whether `a` and `b` name the same file: equal after canonicalisation (for a path that does
/// not exist yet, its parent canonicalised plus its name), or the same inode.
pub fn same_file(a: &Path, b: &Path) -> bool {
    if let (Ok(ma), Ok(mb)) = (fs::metadata(a), fs::metadata(b)) {
        #[cfg(unix)]
        {
            use std::os::unix::fs::MetadataExt;
            if ma.dev() == mb.dev() && ma.ino() == mb.ino() {
                return true;
            }
        }
        #[cfg(not(unix))]
        let _ = (ma, mb);
    }
    normalized(a) == normalized(b)
}

fn normalized(p: &Path) -> PathBuf {
    if let Ok(c) = fs::canonicalize(p) {
        return c;
    }
    let abs = if p.is_absolute() {
        p.to_path_buf()
    } else {
        std::env::current_dir()
            .map(|d| d.join(p))
            .unwrap_or_else(|_| p.to_path_buf())
    };
    match (abs.parent(), abs.file_name()) {
        (Some(parent), Some(name)) => fs::canonicalize(parent)
            .map(|c| c.join(name))
            .unwrap_or(abs.clone()),
        _ => abs,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn replaces_a_regular_file_and_nothing_else() {
        let dir = tempfile::tempdir().unwrap();
        let f = dir.path().join("a.json");
        write_atomic(&f, b"one").unwrap();
        write_atomic(&f, b"two").unwrap();
        assert_eq!(fs::read(&f).unwrap(), b"two");
        // A folder, a link, a missing folder.
        let sub = dir.path().join("sub");
        fs::create_dir(&sub).unwrap();
        assert!(matches!(
            write_atomic(&sub, b"x").unwrap_err().kind,
            FileErrorKind::WouldReplaceNonRegular
        ));
        #[cfg(unix)]
        {
            let link = dir.path().join("link.json");
            std::os::unix::fs::symlink(&f, &link).unwrap();
            assert!(matches!(
                write_atomic(&link, b"x").unwrap_err().kind,
                FileErrorKind::WouldReplaceNonRegular
            ));
            assert_eq!(fs::read(&f).unwrap(), b"two");
            assert!(matches!(
                write_atomic(Path::new("/dev/null"), b"x").unwrap_err().kind,
                FileErrorKind::WouldReplaceNonRegular
            ));
        }
        let missing = dir.path().join("no/such/x.json");
        assert!(matches!(
            write_atomic(&missing, b"x").unwrap_err().kind,
            FileErrorKind::NoSuchFolder { .. }
        ));
        // No temporary file is left behind.
        let left: Vec<_> = fs::read_dir(dir.path())
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .filter(|n| n.ends_with(".tmp"))
            .collect();
        assert!(left.is_empty(), "{left:?}");
    }

    #[test]
    fn outputs_are_checked_against_inputs_each_other_and_the_assets() {
        let dir = tempfile::tempdir().unwrap();
        let input = dir.path().join("in.glb");
        fs::write(&input, b"glTF").unwrap();
        let out = dir.path().join("out.glb");
        let e = Outputs::new()
            .input(&input)
            .output("--out", &out)
            .output("--report", &input)
            .check()
            .unwrap_err();
        assert!(
            matches!(e.kind, FileErrorKind::WouldOverwriteInput { .. }),
            "{e}"
        );
        let e = Outputs::new()
            .output("--out", &out)
            .output("--report", &dir.path().join(".").join("out.glb"))
            .check()
            .unwrap_err();
        assert!(
            e.to_string().contains("--out") && e.to_string().contains("--report"),
            "{e}"
        );
        let asset = builtin::assets_dir().join("characters").join("x.glb");
        let e = check_output(&asset).unwrap_err();
        assert!(
            matches!(e.kind, FileErrorKind::WouldOverwriteBuiltin { .. }),
            "{e}"
        );
    }
}
