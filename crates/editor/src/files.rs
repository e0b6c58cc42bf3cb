//! Files: the menu bar, file dialogs (run on their own thread so the window keeps drawing),
//! dropped files, recent files.

use super::document::Side;
use super::jobs::Job;
use super::state::TangentApp;
use std::path::{Path, PathBuf};
use tangent_core::io::builtin::{Kind, BUILTINS};
use tangent_core::retarget::scene::SceneSpec;
use tangent_core::rig::RestChoice;

/// Where the editor keeps its own files (recent files): `$TANGENT_CONFIG_DIR`, else
/// `$XDG_CONFIG_HOME/tangent`, else `~/.config/tangent`.
pub fn config_dir() -> Option<PathBuf> {
    if let Some(d) = std::env::var_os("TANGENT_CONFIG_DIR") {
        return Some(PathBuf::from(d));
    }
    if let Some(d) = std::env::var_os("XDG_CONFIG_HOME") {
        return Some(PathBuf::from(d).join("tangent"));
    }
    std::env::var_os("HOME").map(|h| PathBuf::from(h).join(".config").join("tangent"))
}

/// A session file (`.ron`; `*.tangent.ron` by convention).
pub fn is_session(p: &Path) -> bool {
    p.extension().is_some_and(|e| e.eq_ignore_ascii_case("ron"))
}

fn ext(p: &Path) -> String {
    p.extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase())
        .unwrap_or_default()
}

/// The kind of a `builtin:NAME`, if `p` names one.
fn builtin_kind(p: &Path) -> Option<Kind> {
    let s = p.to_string_lossy();
    let name = s.strip_prefix(tangent_core::io::builtin::PREFIX)?;
    BUILTINS.iter().find(|b| b.0 == name).map(|b| b.1)
}

/// Put opened files into a scene: a `.bvh` is the motion; of `.glb`/`.gltf` bodies the first of
/// two is the source and the second the target, and a single one replaces the body of
/// `single_body` (the view it was dropped on; the target when unknown).
pub fn assign(spec: &SceneSpec, paths: &[PathBuf], single_body: Side) -> Result<SceneSpec, String> {
    let mut out = spec.clone();
    let mut bodies = Vec::new();
    for p in paths {
        match ext(p).as_str() {
            "bvh" => out.motion = Some(p.clone()),
            "glb" | "gltf" => bodies.push(p.clone()),
            _ if builtin_kind(p) == Some(Kind::Motion) => out.motion = Some(p.clone()),
            _ if builtin_kind(p) == Some(Kind::Body) => bodies.push(p.clone()),
            _ => {
                return Err(format!(
                    "{}: not a file Tangent opens (bodies: .glb/.gltf, motions: .bvh or .glb, sessions: .ron)",
                    p.display()
                ))
            }
        }
    }
    match bodies.as_slice() {
        [] => {}
        [one] => match single_body {
            Side::Source => out.source = one.clone(),
            Side::Target => out.target = one.clone(),
        },
        [src, tgt] => {
            out.source = src.clone();
            out.target = tgt.clone();
        }
        // Source, a glTF motion, target (the command line's order).
        [src, motion, tgt] => {
            out.source = src.clone();
            out.motion = Some(motion.clone());
            out.target = tgt.clone();
        }
        _ => {
            return Err(
                "open at most three glTF files at once: source body, [motion,] target body".into(),
            )
        }
    }
    Ok(out)
}

/// The recent-files list, newest first, kept in `recent.txt` in the config folder.
#[derive(Clone, Debug, Default)]
pub struct Recent {
    pub paths: Vec<PathBuf>,
}

const RECENT_MAX: usize = 12;

impl Recent {
    pub fn load(dir: Option<&Path>) -> Recent {
        let paths = dir
            .and_then(|d| std::fs::read_to_string(d.join("recent.txt")).ok())
            .map(|t| {
                t.lines()
                    .filter(|l| !l.is_empty())
                    .map(PathBuf::from)
                    .collect()
            })
            .unwrap_or_default();
        Recent { paths }
    }

    /// Put `p` first (built-in names are not recorded); saves when `dir` is given. A failure
    /// to save is not worth an error: the list is a convenience.
    pub fn add(&mut self, p: &Path, dir: Option<&Path>) {
        if p.to_string_lossy().starts_with("builtin:") {
            return;
        }
        let p = std::fs::canonicalize(p).unwrap_or_else(|_| p.to_path_buf());
        self.paths.retain(|q| *q != p);
        self.paths.insert(0, p);
        self.paths.truncate(RECENT_MAX);
        if let Some(d) = dir {
            let text: String = self
                .paths
                .iter()
                .map(|p| format!("{}\n", p.display()))
                .collect();
            let _ = std::fs::create_dir_all(d);
            let _ = tangent_core::io::write_atomic(&d.join("recent.txt"), text.as_bytes());
        }
    }
}

/// What a file dialog was asked for, with the path the user chose (`None`: cancelled).
#[derive(Debug)]
pub enum DialogAnswer {
    OpenBody(Side, Option<PathBuf>),
    OpenMotion(Option<PathBuf>),
    OpenSession(Option<PathBuf>),
    SaveSession(Option<PathBuf>),
    Export(Option<PathBuf>),
    SaveMap(Side, Option<PathBuf>),
    LoadPreset(Option<PathBuf>),
    SavePreset(Option<PathBuf>),
}

/// Show a file dialog on its own thread (rfd blocks); the answer arrives through the app's
/// `dialog` job.
fn ask(
    app: &mut TangentApp,
    ctx: &egui::Context,
    make: impl FnOnce() -> DialogAnswer + Send + 'static,
) {
    if app.dialog.is_some() {
        app.info("a file dialog is already open");
        return;
    }
    let wake = ctx.clone();
    app.dialog = Some(Job::spawn(
        "file dialog",
        move || wake.request_repaint(),
        make,
    ));
}

fn open_dialog(title: &str, filters: &[(&str, &[&str])]) -> rfd::FileDialog {
    let mut d = rfd::FileDialog::new().set_title(title);
    for (name, exts) in filters {
        d = d.add_filter(*name, exts);
    }
    d
}

const BODY: (&str, &[&str]) = ("glTF body", &["glb", "gltf"]);
const MOTION: (&str, &[&str]) = ("Motion", &["bvh", "glb", "gltf"]);
const SESSION: (&str, &[&str]) = ("Tangent session", &["ron"]);
const MAP: (&str, &[&str]) = ("Bone map", &["ron", "json"]);

impl TangentApp {
    /// Ask where to save the bone map of `side`.
    pub fn dialog_save_map(&mut self, side: Side, ctx: &egui::Context) {
        ask(self, ctx, move || {
            DialogAnswer::SaveMap(
                side,
                open_dialog("Save bone map", &[MAP])
                    .set_file_name("bone_map.ron")
                    .save_file(),
            )
        });
    }
}

/// Act on a dialog's answer.
pub fn apply_dialog(app: &mut TangentApp, answer: DialogAnswer, ctx: &egui::Context) {
    match answer {
        DialogAnswer::OpenBody(side, Some(p)) => match assign(&app.spec, &[p.clone()], side) {
            Ok(spec) => {
                app.spec = spec;
                app.maps = Default::default();
                app.recent.add(&p, app.opts.config_dir.as_deref());
                app.start_load(ctx);
            }
            Err(e) => app.error(e),
        },
        DialogAnswer::OpenMotion(Some(p)) => {
            app.spec.motion = Some(p.clone());
            app.spec.animation = None;
            app.recent.add(&p, app.opts.config_dir.as_deref());
            app.start_load(ctx);
        }
        DialogAnswer::OpenSession(Some(p)) => app.load_session(&p, ctx),
        DialogAnswer::SaveSession(Some(p)) => app.save_session(&p),
        DialogAnswer::Export(Some(p)) => app.export_to(p, ctx),
        DialogAnswer::SaveMap(side, Some(p)) => super::maps_panel::save_map(app, side, &p),
        DialogAnswer::LoadPreset(Some(p)) => {
            match tangent_core::retarget::problem::RetargetSettings::load(&p) {
                Ok(s) => app.settings = s,
                Err(e) => app.error(e.to_string()),
            }
        }
        DialogAnswer::SavePreset(Some(p)) => match app.settings.save(&p) {
            Ok(()) => app.info(format!("saved settings {}", p.display())),
            Err(e) => app.error(e.to_string()),
        },
        _ => {} // cancelled
    }
}

/// File, Edit and View menus.
pub fn menu_bar(app: &mut TangentApp, ui: &mut egui::Ui) {
    let ctx = ui.ctx().clone();
    egui::MenuBar::new().ui(ui, |ui| {
        ui.menu_button("File", |ui| {
            if ui.button("Open source body…").clicked() {
                ask(app, &ctx, || {
                    DialogAnswer::OpenBody(
                        Side::Source,
                        open_dialog("Source body", &[BODY]).pick_file(),
                    )
                });
            }
            if ui.button("Open motion…").clicked() {
                ask(app, &ctx, || {
                    DialogAnswer::OpenMotion(
                        open_dialog("Motion for the source", &[MOTION]).pick_file(),
                    )
                });
            }
            if ui.button("Open target body…").clicked() {
                ask(app, &ctx, || {
                    DialogAnswer::OpenBody(
                        Side::Target,
                        open_dialog("Target body", &[BODY]).pick_file(),
                    )
                });
            }
            ui.menu_button("Open built-in", |ui| {
                for name in ["slim", "heavy", "child"] {
                    if ui.button(format!("{name} as target")).clicked() {
                        app.spec.target = format!("builtin:{name}").into();
                        app.maps = Default::default();
                        app.start_load(&ctx);
                    }
                }
                ui.separator();
                for name in ["clap", "hips", "cross", "head", "squat", "walk"] {
                    if ui.button(format!("{name} motion")).clicked() {
                        app.spec.motion = Some(format!("builtin:{name}").into());
                        app.spec.animation = None;
                        app.start_load(&ctx);
                    }
                }
            });
            ui.menu_button("Recent", |ui| {
                if app.recent.paths.is_empty() {
                    ui.weak("nothing yet");
                }
                let mut open = None;
                for p in &app.recent.paths {
                    let name = p
                        .file_name()
                        .map(|n| n.to_string_lossy().to_string())
                        .unwrap_or_default();
                    if ui
                        .button(name)
                        .on_hover_text(p.display().to_string())
                        .clicked()
                    {
                        open = Some(p.clone());
                    }
                }
                if let Some(p) = open {
                    app.open_files(&[p], &ctx);
                }
            });
            ui.separator();
            if ui.button("Open session…").clicked() {
                ask(app, &ctx, || {
                    DialogAnswer::OpenSession(open_dialog("Open session", &[SESSION]).pick_file())
                });
            }
            if ui.button("Save session…").clicked() {
                ask(app, &ctx, || {
                    DialogAnswer::SaveSession(
                        open_dialog("Save session", &[SESSION])
                            .set_file_name("scene.tangent.ron")
                            .save_file(),
                    )
                });
            }
            ui.separator();
            if ui
                .add_enabled(
                    app.doc.is_some() && app.solver.is_none(),
                    egui::Button::new("Export GLB…"),
                )
                .on_disabled_hover_text("wait for the solver to end (or Stop it)")
                .clicked()
            {
                let name = app
                    .doc
                    .as_ref()
                    .map(|d| export_name(&d.loaded.spec))
                    .unwrap_or_else(|| "retarget.glb".into());
                ask(app, &ctx, move || {
                    DialogAnswer::Export(
                        open_dialog("Export the target's motion", &[("GLB", &["glb"])])
                            .set_file_name(name)
                            .save_file(),
                    )
                });
            }
            ui.separator();
            if ui.button("Load settings preset…").clicked() {
                ask(app, &ctx, || {
                    DialogAnswer::LoadPreset(
                        open_dialog("Settings preset", &[("Preset", &["ron", "json"])]).pick_file(),
                    )
                });
            }
            if ui.button("Save settings preset…").clicked() {
                ask(app, &ctx, || {
                    DialogAnswer::SavePreset(
                        open_dialog("Settings preset", &[("Preset", &["ron", "json"])])
                            .set_file_name("settings.ron")
                            .save_file(),
                    )
                });
            }
            ui.separator();
            if ui.button("Quit").clicked() {
                ctx.send_viewport_cmd(egui::ViewportCommand::Close);
            }
        });
        ui.menu_button("Motion", |ui| {
            // The reference the motion's rotations are measured from (`rig::reference`).
            ui.label("Rest reference");
            let frame = app.playback.frame;
            let choices = [
                (
                    RestChoice::Auto,
                    "Built from the skeleton".to_string(),
                    "a T-pose from the skeleton and the clip's joint axes (the default)",
                ),
                (
                    RestChoice::AsIs,
                    "The rest pose as the file has it".to_string(),
                    "the BVH zero pose or the glTF bind pose, exactly",
                ),
                (
                    RestChoice::Frame(frame),
                    format!("This frame ({frame}) is a T- or A-pose"),
                    "for a take that starts in a clean T-pose",
                ),
            ];
            for (choice, label, hover) in choices {
                let current = match (app.spec.rest, choice) {
                    (RestChoice::Frame(_), RestChoice::Frame(_)) => true,
                    (a, b) => a == b,
                };
                if ui.radio(current, label).on_hover_text(hover).clicked()
                    && app.spec.rest != choice
                {
                    app.spec.rest = choice;
                    app.start_load(&ctx);
                    ui.close();
                }
            }
        });
        ui.menu_button("Edit", |ui| {
            if ui
                .add_enabled(
                    app.undo.can_undo(),
                    egui::Button::new("Undo").shortcut_text("Ctrl+Z"),
                )
                .clicked()
            {
                app.undo_settings();
            }
            if ui
                .add_enabled(
                    app.undo.can_redo(),
                    egui::Button::new("Redo").shortcut_text("Ctrl+Shift+Z"),
                )
                .clicked()
            {
                app.redo_settings();
            }
        });
        ui.menu_button("View", |ui| {
            super::viewport::overlay_toggles(app, ui);
            ui.separator();
            ui.checkbox(&mut app.link_cameras, "Link cameras");
            ui.checkbox(&mut app.overlays.follow, "Follow the body")
                .on_hover_text("the cameras keep the hips in view as the body travels");
            ui.checkbox(&mut app.show_maps, "Bone maps…");
        });
    });
}

/// A default export name: `<motion>_on_<target>.glb`.
pub fn export_name(spec: &SceneSpec) -> String {
    let stem = |p: &Path| {
        let s = p.to_string_lossy();
        let s = s.strip_prefix("builtin:").unwrap_or(&s).to_string();
        Path::new(&s)
            .file_stem()
            .map(|n| n.to_string_lossy().to_string())
            .unwrap_or(s)
    };
    let motion = spec.motion.as_deref().unwrap_or(&spec.source);
    format!("{}_on_{}.glb", stem(motion), stem(&spec.target))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spec() -> SceneSpec {
        SceneSpec {
            source: "builtin:slim".into(),
            motion: Some("builtin:clap".into()),
            target: "builtin:heavy".into(),
            ..Default::default()
        }
    }

    #[test]
    fn opened_files_find_their_place() {
        let s = assign(
            &spec(),
            &["a.glb".into(), "m.bvh".into(), "b.gltf".into()],
            Side::Target,
        )
        .unwrap();
        assert_eq!(s.source, PathBuf::from("a.glb"));
        assert_eq!(s.target, PathBuf::from("b.gltf"));
        assert_eq!(s.motion, Some(PathBuf::from("m.bvh")));
        let s = assign(&spec(), &["c.glb".into()], Side::Source).unwrap();
        assert_eq!(s.source, PathBuf::from("c.glb"));
        assert_eq!(s.target, PathBuf::from("builtin:heavy"));
        let s = assign(
            &spec(),
            &["builtin:walk".into(), "builtin:child".into()],
            Side::Target,
        )
        .unwrap();
        assert_eq!(s.motion, Some(PathBuf::from("builtin:walk")));
        assert_eq!(s.target, PathBuf::from("builtin:child"));
        let three: Vec<PathBuf> = vec!["a.glb".into(), "m.glb".into(), "b.glb".into()];
        let s = assign(&spec(), &three, Side::Target).unwrap();
        assert_eq!(s.source, PathBuf::from("a.glb"));
        assert_eq!(s.motion, Some(PathBuf::from("m.glb")));
        assert_eq!(s.target, PathBuf::from("b.glb"));
        let e = assign(&spec(), &["notes.txt".into()], Side::Target).unwrap_err();
        assert!(e.contains("notes.txt"), "{e}");
    }

    #[test]
    fn recent_files_are_newest_first_without_repeats() {
        let dir = tempfile::tempdir().unwrap();
        let mut r = Recent::default();
        for name in ["a.glb", "b.bvh", "a.glb"] {
            r.add(Path::new(name), Some(dir.path()));
        }
        r.add(Path::new("builtin:slim"), Some(dir.path()));
        let names: Vec<String> = Recent::load(Some(dir.path()))
            .paths
            .iter()
            .map(|p| p.file_name().unwrap().to_string_lossy().to_string())
            .collect();
        assert_eq!(names, ["a.glb", "b.bvh"]);
    }

    #[test]
    fn the_export_name_says_what_went_where() {
        assert_eq!(export_name(&spec()), "clap_on_heavy.glb");
    }
}
