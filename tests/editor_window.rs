//! The real binary in a real window: start `tangent` under Xvfb on the built-in scene, wait
//! until it says it is ready, photograph the screen with ImageMagick's `import`, and check the
//! picture is not blank (the views drew bodies, the panels drew text).

use std::io::{BufRead, BufReader};
use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

fn have(cmd: &str) -> bool {
    Command::new("sh")
        .args(["-c", &format!("command -v {cmd}")])
        .stdout(Stdio::null())
        .status()
        .is_ok_and(|s| s.success())
}

/// Kills the process when dropped (a failing test leaves nothing running).
struct Killed(Child);

impl Drop for Killed {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

#[test]
fn the_editor_window_shows_the_scene_under_xvfb() {
    if !(have("Xvfb") && have("import")) {
        if std::env::var_os("CI").is_some() {
            panic!("CI is set but Xvfb or ImageMagick's import is missing");
        }
        eprintln!("skipped: Xvfb or import is not installed");
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let runtime = dir.path().join("xdg");
    std::fs::create_dir(&runtime).unwrap();
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        std::fs::set_permissions(&runtime, std::fs::Permissions::from_mode(0o700)).unwrap();
    }
    // A display number of our own.
    let display = format!(":{}", 90 + std::process::id() % 500);
    let mut xvfb = Killed(
        Command::new("Xvfb")
            .args([&display, "-screen", "0", "1280x720x24", "-nolisten", "tcp"])
            .stdout(Stdio::null())
            .stderr(Stdio::inherit())
            .spawn()
            .expect("start Xvfb"),
    );
    // Ready when its socket appears; an Xvfb that exits (the display is taken) fails here.
    let socket = format!("/tmp/.X11-unix/X{}", &display[1..]);
    let t0 = Instant::now();
    while !Path::new(&socket).exists() {
        if let Ok(Some(status)) = xvfb.0.try_wait() {
            panic!("Xvfb {display} exited: {status}");
        }
        assert!(
            t0.elapsed() < Duration::from_secs(20),
            "Xvfb {display} never started"
        );
        std::thread::sleep(Duration::from_millis(50));
    }
    let mut app = Killed(
        Command::new(env!("CARGO_BIN_EXE_tangent"))
            .args(["--quit-after", "120"])
            .env("DISPLAY", &display)
            .env("XDG_RUNTIME_DIR", &runtime)
            .env("TANGENT_CONFIG_DIR", dir.path().join("config"))
            .env_remove("WAYLAND_DISPLAY")
            .stdout(Stdio::piped())
            .stderr(Stdio::inherit())
            .spawn()
            .expect("start tangent"),
    );
    let stdout = app.0.stdout.take().unwrap();
    let (tx, rx) = std::sync::mpsc::channel();
    std::thread::spawn(move || {
        for line in BufReader::new(stdout).lines().map_while(Result::ok) {
            let _ = tx.send(line);
        }
    });
    let t0 = Instant::now();
    loop {
        match rx.recv_timeout(Duration::from_secs(1)) {
            Ok(line) if line == "ready" => break,
            Ok(_) => {}
            Err(_) => {
                if let Ok(Some(status)) = app.0.try_wait() {
                    panic!("tangent exited before it was ready: {status}");
                }
            }
        }
        assert!(
            t0.elapsed() < Duration::from_secs(300),
            "tangent never said ready"
        );
    }
    let shot = dir.path().join("screen.png");
    let status = Command::new("import")
        .args(["-display", &display, "-window", "root"])
        .arg(&shot)
        .status()
        .expect("run import");
    assert!(status.success(), "import failed");
    check_not_blank(&shot);
    assert!(
        app.0.try_wait().unwrap().is_none(),
        "the editor is still running"
    );
}

/// A screenshot of the editor has many colours and real contrast, and the two 3D views (the
/// middle of the window) differ from a flat background.
fn check_not_blank(path: &Path) {
    let img = image::open(path).expect("read the screenshot").to_rgb8();
    let (w, h) = img.dimensions();
    assert!(w >= 800 && h >= 480, "{w}×{h}");
    let mut colours = std::collections::HashSet::new();
    let (mut sum, mut sum2, mut n) = (0f64, 0f64, 0f64);
    for p in img.pixels() {
        colours.insert(p.0);
        let l = (p.0[0] as f64 + p.0[1] as f64 + p.0[2] as f64) / 3.0;
        sum += l;
        sum2 += l * l;
        n += 1.0;
    }
    let sd = (sum2 / n - (sum / n).powi(2)).max(0.0).sqrt();
    assert!(
        colours.len() > 200,
        "only {} colours: blank?",
        colours.len()
    );
    assert!(sd > 10.0, "luminance spread {sd:.1}: blank?");
    // The views: the body colours (bluish source, warm target) show up somewhere in the middle band.
    let band = (h / 4)..(3 * h / 4);
    let bodies = band
        .flat_map(|y| (0..w).map(move |x| (x, y)))
        .filter(|&(x, y)| {
            let [r, _, b] = img.get_pixel(x, y).0;
            let (r, b) = (r as i32, b as i32);
            (b > r + 25 && b > 110) || (r > b + 40 && r > 150)
        })
        .count();
    assert!(
        bodies > 2000,
        "only {bodies} body-coloured pixels in the views"
    );
}
