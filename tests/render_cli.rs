//! `tangent render` draws with the GPU when there is an adapter (no fallback warning), one frame
//! of the default scene, not blank. Skips without an adapter, except under `CI`.

use tangent_testkit::gpu_context as context;

#[test]
fn cli_renders_one_frame_with_the_gpu() {
    if context().is_none() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("tmp.png");
    let run = std::process::Command::new(env!("CARGO_BIN_EXE_tangent"))
        .args([
            "render",
            "--source",
            "builtin:slim",
            "--motion",
            "builtin:clap",
            "--target",
            "builtin:heavy",
            "--frame",
            "10",
            "--out",
        ])
        .arg(&out)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&run.stderr);
    assert!(run.status.success(), "{err}");
    assert!(!err.contains("warning"), "fell back to the CPU: {err}");
    let img = image::open(&out).unwrap().into_rgb8();
    assert_eq!(img.dimensions(), (900, 520));
    // Not blank: the bodies are far brighter than the background's darkest.
    let bright = img
        .pixels()
        .filter(|p| p.0.iter().any(|&c| c > 120))
        .count();
    assert!(bright > 2000, "{bright} bright pixels");
}
