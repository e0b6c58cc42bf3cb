//! Output paths that would destroy something: an input, another output, a built-in asset, a
//! device, a link planted where the temporary file goes. Each is refused before any work
//! starts, and the file it names is left exactly as it was.

use super::common::{copy_onto, fails_naming, strs, tangent};
use std::path::{Path, PathBuf};

/// A folder holding copies of the built-in slim and heavy bodies and the clap motion.
fn scene_dir() -> (tempfile::TempDir, PathBuf, PathBuf, PathBuf) {
    let dir = tempfile::tempdir().unwrap();
    let assets = tangent_core::io::builtin::assets_dir();
    let copy = |from: &str, to: &str| {
        let p = dir.path().join(to);
        std::fs::copy(assets.join(from), &p).unwrap();
        p
    };
    let source = copy("characters/slim.glb", "slim.glb");
    let target = copy("characters/heavy.glb", "heavy.glb");
    let motion = copy("motions/clap.glb", "clap.glb");
    (dir, source, target, motion)
}

/// `tangent ARGS` fails naming `file` and saying `what`, and every file in `kept` is unchanged.
fn refused_and_kept(args: &[&str], file: &str, what: &[&str], kept: &[&Path]) {
    let before: Vec<Vec<u8>> = kept.iter().map(|p| std::fs::read(p).unwrap()).collect();
    fails_naming(args, file, what);
    for (p, b) in kept.iter().zip(before) {
        assert_eq!(std::fs::read(p).unwrap(), b, "{} changed", p.display());
    }
}

fn s(p: &Path) -> String {
    p.display().to_string()
}

#[test]
fn no_output_may_name_an_input() {
    let (dir, source, target, motion) = scene_dir();
    let (src, tgt, mot) = (s(&source), s(&target), s(&motion));
    let out = s(&dir.path().join("out.glb"));
    let base = [
        "retarget", "--source", &src, "--motion", &mot, "--target", &tgt, "--mode", "copy",
    ];
    let with = |extra: &[&str]| -> Vec<String> {
        base.iter().chain(extra).map(|x| x.to_string()).collect()
    };
    let run = |extra: &[&str], file: &str, what: &[&str]| {
        let args = with(extra);
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        refused_and_kept(&args, file, what, &[&source, &target, &motion]);
    };
    // --report onto the target, --report equal to --out, --dump-problem onto the source.
    run(
        &["--out", &out, "--report", &tgt],
        "heavy.glb",
        &["refusing to overwrite input"],
    );
    run(
        &["--out", &out, "--report", &out],
        "out.glb",
        &["--out", "--report"],
    );
    run(
        &["--out", &out, "--dump-problem", &src],
        "slim.glb",
        &["refusing to overwrite input"],
    );
    assert!(
        !dir.path().join("out.glb").exists(),
        "the GLB was written before the refusal"
    );
    // A bone map given as both the target's map and the output.
    let map = dir.path().join("map.ron");
    let (o, _) = tangent(&["inspect", &tgt, "--write-map", &s(&map)]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let m = s(&map);
    let args = with(&["--target-map", &m, "--out", &m]);
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    refused_and_kept(&args, "map.ron", &["refusing to overwrite input"], &[&map]);
}

#[test]
fn every_command_checks_its_outputs_against_its_inputs() {
    let (_dir, source, target, motion) = scene_dir();
    let (src, tgt, mot) = (s(&source), s(&target), s(&motion));
    let kept = [source.as_path(), target.as_path(), motion.as_path()];
    refused_and_kept(
        &[
            "render", "--source", &src, "--motion", &mot, "--target", &tgt, "--out", &tgt,
        ],
        "heavy.glb",
        &["refusing to overwrite input"],
        &kept,
    );
    refused_and_kept(
        &[
            "analyze", "--source", &src, "--motion", &mot, "--target", &tgt, "--report", &src,
        ],
        "slim.glb",
        &["refusing to overwrite input"],
        &kept,
    );
    refused_and_kept(
        &["inspect", &tgt, "--write-map", &tgt],
        "heavy.glb",
        &["refusing to overwrite input"],
        &kept,
    );
    refused_and_kept(
        &["sensors", &tgt, "--png", &tgt],
        "heavy.glb",
        &["refusing to overwrite input"],
        &kept,
    );
}

#[test]
fn the_built_in_assets_are_never_written() {
    let assets = tangent_core::io::builtin::assets_dir();
    let slim = assets.join("characters/slim.glb");
    let new = assets.join("characters/new.glb");
    let out = s(&slim);
    refused_and_kept(
        &strs(&copy_onto("builtin:heavy", &out)),
        "slim.glb",
        &["refusing"],
        &[&slim],
    );
    fails_naming(
        &strs(&copy_onto("builtin:heavy", &s(&new))),
        "new.glb",
        &["built-in assets"],
    );
    assert!(!new.exists());
}

#[test]
fn devices_folders_and_links_are_never_replaced() {
    let dir = tempfile::tempdir().unwrap();
    let args = |out: &str| copy_onto("builtin:heavy", out);
    let fails = |out: &str, file: &str, what: &[&str]| {
        let a = args(out);
        let a = strs(&a);
        fails_naming(&a, file, what);
    };
    // /dev/full was replaced by a regular file.
    fails("/dev/full", "/dev/full", &["not a regular file"]);
    assert!(!std::fs::metadata("/dev/full").unwrap().is_file());
    // A folder, and a link to a file outside.
    let sub = dir.path().join("sub.glb");
    std::fs::create_dir(&sub).unwrap();
    fails(&s(&sub), "sub.glb", &["not a regular file"]);
    let outside = tempfile::tempdir().unwrap();
    let victim = outside.path().join("victim.glb");
    std::fs::write(&victim, b"keep").unwrap();
    let link = dir.path().join("link.glb");
    std::os::unix::fs::symlink(&victim, &link).unwrap();
    fails(&s(&link), "link.glb", &["not a regular file"]);
    assert_eq!(std::fs::read(&victim).unwrap(), b"keep");
    // A missing folder: refused before the work, not after it.
    let report = s(&dir.path().join("no/such/r.json"));
    let out = s(&dir.path().join("out.glb"));
    let mut a = args(&out);
    a.extend(["--report".to_string(), report]);
    let a = strs(&a);
    fails_naming(&a, "r.json", &["does not exist"]);
    assert!(
        !dir.path().join("out.glb").exists(),
        "the GLB was written before the refusal"
    );
}

#[test]
fn a_link_planted_at_the_old_temporary_name_changes_nothing() {
    // The temporary name used to be `.NAME.tmp-PID-0`, opened with create + truncate: a link
    // planted there sent the output outside the folder. The name is now random and created
    // exclusively, so planted links are never followed: plant one for every PID near ours.
    let dir = tempfile::tempdir().unwrap();
    let outside = tempfile::tempdir().unwrap();
    let victim = outside.path().join("victim");
    std::fs::write(&victim, b"keep").unwrap();
    let me = std::process::id();
    for pid in me..me + 200 {
        let _ =
            std::os::unix::fs::symlink(&victim, dir.path().join(format!(".out.glb.tmp-{pid}-0")));
    }
    let out = s(&dir.path().join("out.glb"));
    let (o, _) = tangent(&strs(&copy_onto("builtin:heavy", &out)));
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(std::fs::read(&victim).unwrap(), b"keep");
    assert!(std::fs::read(&out).unwrap().starts_with(b"glTF"));
    // And no temporary file is left.
    let left: Vec<String> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".tmp"))
        .collect();
    assert!(left.is_empty(), "{left:?}");
}

#[test]
fn the_files_a_gltf_names_are_inputs_too() {
    // `--out` onto the `.bin` the target `.gltf` reads was written, and broke the body.
    let dir = tempfile::tempdir().unwrap();
    let heavy = std::fs::read(tangent_core::io::builtin::assets_dir().join("characters/heavy.glb"))
        .unwrap();
    let (mut json, bin) = tangent_testkit::glb_split(&heavy);
    json["buffers"][0]["uri"] = serde_json::json!("heavy%20data.bin");
    let gltf = dir.path().join("heavy.gltf");
    std::fs::write(&gltf, serde_json::to_vec(&json).unwrap()).unwrap();
    let data = dir.path().join("heavy data.bin");
    std::fs::write(&data, &bin).unwrap();
    let out = s(&data);
    refused_and_kept(
        &strs(&copy_onto(&s(&gltf), &out)),
        "heavy data.bin",
        &["refusing to overwrite input"],
        &[&data, &gltf],
    );
}

#[test]
fn outputs_keep_the_mode_a_plain_write_would_give() {
    use std::os::unix::fs::PermissionsExt;
    // tempfile creates 0600: an export hidden from everyone else. New files get 0666 less the
    // umask; a replaced file keeps its mode.
    let umask = unsafe {
        let m = libc::umask(0o022);
        libc::umask(m);
        m
    } as u32;
    let dir = tempfile::tempdir().unwrap();
    let args = |out: &str| copy_onto("builtin:heavy", out);
    let new = dir.path().join("new.glb");
    let a = args(&s(&new));
    let (o, _) = tangent(&strs(&a));
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let mode = std::fs::metadata(&new).unwrap().permissions().mode() & 0o777;
    assert_eq!(mode, 0o666 & !umask, "{mode:o}");
    let old = dir.path().join("old.glb");
    std::fs::write(&old, b"x").unwrap();
    std::fs::set_permissions(&old, std::fs::Permissions::from_mode(0o640)).unwrap();
    let a = args(&s(&old));
    let (o, _) = tangent(&strs(&a));
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(
        std::fs::metadata(&old).unwrap().permissions().mode() & 0o777,
        0o640
    );
}

#[test]
fn a_signal_the_caller_ignores_stays_ignored() {
    // Under `nohup` SIGHUP is ignored; the cleanup handler replaced that, so a hang-up killed
    // the run. Start a solve with SIGHUP ignored, hang up while it runs: it finishes.
    use std::os::unix::process::CommandExt;
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("o.glb");
    let mut cmd = std::process::Command::new(env!("CARGO_BIN_EXE_tangent"));
    cmd.args([
        "retarget",
        "--source",
        "builtin:slim",
        "--motion",
        "builtin:clap",
        "--target",
        "builtin:heavy",
        "--out",
    ])
    .arg(&out)
    .stdout(std::process::Stdio::null())
    .stderr(std::process::Stdio::piped());
    unsafe {
        cmd.pre_exec(|| {
            libc::signal(libc::SIGHUP, libc::SIG_IGN);
            Ok(())
        });
    }
    let mut child = cmd.spawn().unwrap();
    std::thread::sleep(std::time::Duration::from_millis(700));
    assert!(
        child.try_wait().unwrap().is_none(),
        "the solve ended before the hang-up: the test proves nothing"
    );
    unsafe {
        libc::kill(child.id() as i32, libc::SIGHUP);
    }
    let o = child.wait_with_output().unwrap();
    assert!(
        o.status.success(),
        "{:?}: {}",
        o.status,
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(std::fs::read(&out).unwrap().starts_with(b"glTF"));
}
