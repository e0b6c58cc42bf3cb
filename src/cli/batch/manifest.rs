//! A batch's manifest: the source bodies, the motions and the target bodies, each a list of
//! files, folders, file-name wildcards or `builtin:` names, an optional settings preset and the
//! out folder. Read from RON (`docs/batch.md`), or made from the short flags.

use super::pattern;
use anyhow::{bail, Context};
use serde::Deserialize;
use std::collections::HashSet;
use std::path::{Path, PathBuf};
use tangent_core::io::builtin::{self, Kind};
use tangent_core::io::FileError;

/// Entries in one list of a manifest, files listed from one folder, and files after expanding
/// one list: far above a studio's library, low enough to refuse a runaway folder before
/// anything of that size is held. Raise them here, then rebuild.
pub const MAX_ENTRIES: usize = 100_000;

/// What a manifest file holds. Relative paths are relative to the manifest's folder.
#[derive(Clone, Debug, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Manifest {
    /// Bodies that wear each motion (`.glb`/`.gltf`, folders, wildcards, `builtin:NAME`).
    pub sources: Vec<PathBuf>,
    /// Motions (`.bvh`, `.glb`, `.gltf`; folders list those, not recursively).
    pub motions: Vec<PathBuf>,
    /// Bodies each motion is retargeted onto.
    pub targets: Vec<PathBuf>,
    /// A settings preset (the RON or JSON `tangent retarget --settings` reads).
    #[serde(default)]
    pub settings: Option<PathBuf>,
    /// The out folder (`--out` replaces it).
    #[serde(default)]
    pub out: Option<PathBuf>,
}

/// Which list an entry is in: what kind of file it must name.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Role {
    Source,
    Motion,
    Target,
}

impl Role {
    pub fn name(self) -> &'static str {
        match self {
            Role::Source => "sources",
            Role::Motion => "motions",
            Role::Target => "targets",
        }
    }

    /// The file extensions a folder or a wildcard picks for this list.
    fn extensions(self) -> &'static [&'static str] {
        match self {
            Role::Motion => &["bvh", "glb", "gltf", "vrm"],
            Role::Source | Role::Target => &["glb", "gltf", "vrm"],
        }
    }

    fn kind(self) -> Kind {
        match self {
            Role::Motion => Kind::Motion,
            Role::Source | Role::Target => Kind::Body,
        }
    }
}

impl Manifest {
    /// Read a manifest (RON, at most `TEXT_FILE_BYTES`); relative paths become relative to its
    /// folder. `Some(…)` around `settings` and `out` may be left out.
    pub fn load(path: &Path) -> anyhow::Result<Manifest> {
        let text =
            tangent_core::io::read::read_text_bounded(path, tangent_core::limits::TEXT_FILE_BYTES)?;
        let options = ron::Options::default()
            .with_default_extension(ron::extensions::Extensions::IMPLICIT_SOME);
        let mut m: Manifest = options
            .from_str(&text)
            .map_err(|e| FileError::syntax(path, "bad batch manifest", e))?;
        for (role, list) in [
            (Role::Source, &m.sources),
            (Role::Motion, &m.motions),
            (Role::Target, &m.targets),
        ] {
            if list.len() > MAX_ENTRIES {
                bail!(
                    "{}: `{}` has {} entries, over the limit of {MAX_ENTRIES} (src/cli/batch/manifest.rs)",
                    path.display(),
                    role.name(),
                    list.len()
                );
            }
        }
        let dir = path.parent().unwrap_or(Path::new(""));
        let rebase = |p: &mut PathBuf| {
            if !builtin::is_builtin(p) && p.is_relative() {
                *p = dir.join(&*p);
            }
        };
        for p in m
            .sources
            .iter_mut()
            .chain(&mut m.motions)
            .chain(&mut m.targets)
        {
            rebase(p);
        }
        if let Some(s) = &mut m.settings {
            rebase(s);
        }
        if let Some(o) = &mut m.out {
            rebase(o);
        }
        Ok(m)
    }
}

/// One list expanded to files, and the folders it listed (the out folder must be none of them:
/// its GLBs would become motions of the next run).
#[derive(Clone, Debug, Default)]
pub struct Expanded {
    pub files: Vec<PathBuf>,
    pub folders: Vec<PathBuf>,
}

/// Expand the entries of one list: a `builtin:` name as it is (checked to be the right kind), a
/// folder to its files of this list's kinds (sorted by name), a wildcard on the file name to
/// the matching files of those kinds, anything else as a file (a missing one fails its own
/// jobs). A file named twice (`builtin:clap` and `assets/motions/clap.glb`, or a folder and a
/// wildcard over it) is kept once, as first named. `what` names the manifest or the flag.
pub fn expand(entries: &[PathBuf], role: Role, what: &str) -> anyhow::Result<Expanded> {
    let mut out = Expanded::default();
    // The files already listed, by what they name (a built-in's file, canonical).
    let mut seen: HashSet<PathBuf> = HashSet::new();
    let mut push = |files: &mut Vec<PathBuf>, p: PathBuf| -> anyhow::Result<()> {
        let named = builtin::resolve(&p)
            .ok()
            .and_then(|r| r.canonicalize().ok())
            .unwrap_or_else(|| p.clone());
        if seen.insert(named) {
            if files.len() >= MAX_ENTRIES {
                bail!(
                    "{what}: `{}` expands to more than {MAX_ENTRIES} files (src/cli/batch/manifest.rs)",
                    role.name()
                );
            }
            files.push(p);
        }
        Ok(())
    };
    for entry in entries {
        let text = entry.to_string_lossy();
        if builtin::is_builtin(entry) {
            check_builtin(&text, role, what)?;
            push(&mut out.files, entry.clone())?;
            continue;
        }
        let name = entry
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        let folder_part = entry
            .parent()
            .filter(|p| !p.as_os_str().is_empty())
            .unwrap_or(Path::new("."));
        if pattern::has_wildcard(&folder_part.to_string_lossy()) {
            bail!(
                "{what}: `{}` entry {}: wildcards are only allowed in the file name, not in folders",
                role.name(),
                entry.display()
            );
        }
        let (folder, wanted) = if pattern::has_wildcard(&name) {
            (folder_part.to_path_buf(), Some(name))
        } else if entry.is_dir() {
            (entry.clone(), None)
        } else {
            push(&mut out.files, entry.clone())?;
            continue;
        };
        let listed = list_folder(&folder, role, wanted.as_deref())
            .with_context(|| format!("{what}: `{}` entry {}", role.name(), entry.display()))?;
        if listed.is_empty() {
            bail!(
                "{what}: `{}` entry {} names no {} file",
                role.name(),
                entry.display(),
                role.extensions()
                    .iter()
                    .map(|e| format!(".{e}"))
                    .collect::<Vec<_>>()
                    .join(", ")
            );
        }
        for f in listed {
            push(&mut out.files, f)?;
        }
        out.folders.push(folder);
    }
    Ok(out)
}

/// A `builtin:` name of the kind `role` takes.
fn check_builtin(text: &str, role: Role, what: &str) -> anyhow::Result<()> {
    let name = text.strip_prefix(builtin::PREFIX).unwrap_or(text);
    match builtin::BUILTINS.iter().find(|b| b.0 == name) {
        Some((_, kind, _, _)) if *kind == role.kind() => Ok(()),
        Some(_) => bail!(
            "{what}: `{}` lists {text}, which is a built-in {}",
            role.name(),
            if role.kind() == Kind::Body {
                "motion, not a body"
            } else {
                "body, not a motion"
            }
        ),
        None => {
            let known: Vec<String> = builtin::BUILTINS
                .iter()
                .filter(|b| b.1 == role.kind())
                .map(|b| format!("{}{}", builtin::PREFIX, b.0))
                .collect();
            bail!(
                "{what}: `{}` lists {text}, which is no built-in (known: {})",
                role.name(),
                known.join(", ")
            )
        }
    }
}

/// The regular files in `folder` (not below it) with one of `role`'s extensions whose names
/// match `wanted` (all when `None`), sorted by name; at most [`MAX_ENTRIES`] entries read.
fn list_folder(folder: &Path, role: Role, wanted: Option<&str>) -> anyhow::Result<Vec<PathBuf>> {
    let entries = std::fs::read_dir(folder)
        .map_err(|e| FileError::read(folder, e))
        .with_context(|| format!("cannot list the folder {}", folder.display()))?;
    let mut files = Vec::new();
    for (k, entry) in entries.enumerate() {
        if k >= MAX_ENTRIES {
            bail!(
                "{}: more than {MAX_ENTRIES} entries in the folder (src/cli/batch/manifest.rs)",
                folder.display()
            );
        }
        let entry = entry.map_err(|e| FileError::read(folder, e))?;
        let name = entry.file_name().to_string_lossy().into_owned();
        let ext = Path::new(&name)
            .extension()
            .map(|e| e.to_string_lossy().to_ascii_lowercase())
            .unwrap_or_default();
        if !role.extensions().contains(&ext.as_str()) || name.starts_with('.') {
            continue;
        }
        if wanted.is_some_and(|w| !pattern::matches(w, &name)) {
            continue;
        }
        // Following links, as a file argument would; folders, FIFOs and devices are passed over.
        if std::fs::metadata(entry.path()).is_ok_and(|m| m.is_file()) {
            files.push(entry.path());
        }
    }
    files.sort();
    Ok(files)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn names(e: &Expanded) -> Vec<String> {
        e.files
            .iter()
            .map(|p| p.file_name().unwrap().to_string_lossy().into_owned())
            .collect()
    }

    #[test]
    fn folders_list_motions_only_and_wildcards_match_names() {
        let dir = tempfile::tempdir().unwrap();
        for n in ["b.bvh", "a.glb", "contacts.json", "c.GLTF", ".hidden.bvh"] {
            std::fs::write(dir.path().join(n), b"x").unwrap();
        }
        std::fs::create_dir(dir.path().join("sub.bvh")).unwrap();
        let e = expand(&[dir.path().to_path_buf()], Role::Motion, "test").unwrap();
        assert_eq!(names(&e), ["a.glb", "b.bvh", "c.GLTF"]);
        let e = expand(&[dir.path().join("*.bvh")], Role::Motion, "test").unwrap();
        assert_eq!(e.files, [dir.path().join("b.bvh")]);
        // A file named by a folder and by a wildcard, once.
        let e = expand(
            &[dir.path().join("b.bvh"), dir.path().to_path_buf()],
            Role::Motion,
            "test",
        )
        .unwrap();
        assert_eq!(e.files.len(), 3);
        assert_eq!(e.files[0], dir.path().join("b.bvh"));
        // Bodies from the same folder: no BVH.
        let e = expand(&[dir.path().to_path_buf()], Role::Target, "test").unwrap();
        assert_eq!(e.files.len(), 2);
        let err = expand(&[dir.path().join("*.fbx")], Role::Motion, "test").unwrap_err();
        assert!(err.to_string().contains("names no .bvh"), "{err}");
    }

    #[test]
    fn builtin_names_are_checked_for_their_kind() {
        assert!(expand(&["builtin:heavy".into()], Role::Target, "t").is_ok());
        let clap = builtin::assets_dir().join("motions/clap.glb");
        let e = expand(&["builtin:clap".into(), clap], Role::Motion, "t").unwrap();
        assert_eq!(e.files, [PathBuf::from("builtin:clap")]);
        let e = expand(&["builtin:heavy".into()], Role::Motion, "t").unwrap_err();
        assert!(e.to_string().contains("body, not a motion"), "{e}");
        let e = expand(&["builtin:fat".into()], Role::Target, "t").unwrap_err();
        assert!(e.to_string().contains("builtin:child"), "{e}");
    }

    #[test]
    fn a_manifest_refuses_unknown_fields_and_takes_implicit_some() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("m.ron");
        std::fs::write(
            &p,
            r#"(sources: ["builtin:slim"], motions: ["clips/"], targets: ["builtin:heavy"], out: "out")"#,
        )
        .unwrap();
        let m = Manifest::load(&p).unwrap();
        assert_eq!(m.out, Some(dir.path().join("out")));
        assert_eq!(m.motions, [dir.path().join("clips/")]);
        assert_eq!(m.sources, [PathBuf::from("builtin:slim")]);
        std::fs::write(&p, r#"(sources: [], motions: [], targets: [], outt: "x")"#).unwrap();
        let e = Manifest::load(&p).unwrap_err().to_string();
        assert!(e.contains("m.ron") && e.contains("outt"), "{e}");
    }

    #[test]
    fn the_documented_example_parses_and_expands() {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/batch-example.ron");
        let m = Manifest::load(&path).unwrap();
        let motions = expand(&m.motions, Role::Motion, "example").unwrap();
        assert_eq!(names(&motions), ["clap.glb", "cross.glb", "builtin:walk"]);
        assert_eq!(
            expand(&m.targets, Role::Target, "example")
                .unwrap()
                .files
                .len(),
            2
        );
        assert_eq!(
            expand(&m.sources, Role::Source, "example")
                .unwrap()
                .files
                .len(),
            1
        );
        assert!(m.out.unwrap().ends_with("docs/../target/batch-example"));
        assert_eq!(m.settings, None);
    }
}
