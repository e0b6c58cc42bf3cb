//! Files: the menu bar, file dialogs (run on their own thread so the window keeps drawing),
//! where opened files go in the scene, recent files.

use super::command::Command;
use super::document::Side;
use super::error::EditorError;
use super::jobs::{Jobs, Outcome, Wake};
use super::maps_panel::MapsWindow;
use super::state::{same_rest_kind, EditorState};
use std::path::{Path, PathBuf};
use tangent_core::io::builtin::{Kind, BUILTINS};
use tangent_core::io::conventions::Units;
use tangent_core::retarget::scene::SceneSpec;
use tangent_core::rig::RestChoice;

/// Where the editor keeps its own files (recent files): `$TANGENT_CONFIG_DIR`, else the
/// platform's config folder for Tangent (`~/.config/tangent` on Linux,
/// `~/Library/Application Support/Tangent` on macOS, `%APPDATA%\Tangent\config` on
/// Windows).
pub fn config_dir() -> Option<PathBuf> {
    if let Some(d) = std::env::var_os("TANGENT_CONFIG_DIR") {
        return Some(PathBuf::from(d));
    }
    directories::ProjectDirs::from("", "", "Tangent").map(|d| d.config_dir().to_path_buf())
}

/// A session file (`.ron`; `*.tangent.ron` by convention).
pub fn is_session(p: &Path) -> bool {
    p.extension().is_some_and(|e| e.eq_ignore_ascii_case("ron"))
}

/// A batch's summary (`summary.json`, or a shard's `summary.shard-I-of-N.json`), or a folder
/// that holds one: opened, it is the review queue.
pub fn is_batch_summary(p: &Path) -> bool {
    if p.is_dir() {
        return p.join("summary.json").is_file();
    }
    ext(p) == "json"
        && p.file_name()
            .is_some_and(|n| n.to_string_lossy().starts_with("summary"))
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

/// Put opened files into a scene: a `.bvh` is the motion; of `.glb`/`.gltf`/`.vrm` bodies the first of
/// two is the source and the second the target, and a single one replaces the body of
/// `single_body` (the view it was dropped on; the target when unknown).
pub fn assign(
    spec: &SceneSpec,
    paths: &[PathBuf],
    single_body: Side,
) -> Result<SceneSpec, EditorError> {
    let mut out = spec.clone();
    let mut bodies = Vec::new();
    for p in paths {
        match ext(p).as_str() {
            "bvh" => out.motion = Some(p.clone()),
            "glb" | "gltf" | "vrm" => bodies.push(p.clone()),
            _ if builtin_kind(p) == Some(Kind::Motion) => out.motion = Some(p.clone()),
            _ if builtin_kind(p) == Some(Kind::Body) => bodies.push(p.clone()),
            _ => return Err(EditorError::NotOpenable { path: p.clone() }),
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
        _ => return Err(EditorError::TooManyBodies),
    }
    // Units given for one file are not another's.
    if out.motion != spec.motion {
        out.motion_units = None;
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

/// The file dialog: at most one open, on its own thread (rfd blocks); the path chosen comes
/// back as a command.
pub struct Dialogs {
    jobs: Jobs<(), Option<Command>>,
}

impl Dialogs {
    pub fn new(wake: Wake) -> Self {
        Dialogs {
            jobs: Jobs::new(wake),
        }
    }

    pub fn is_open(&self) -> bool {
        self.jobs.is_running(())
    }

    /// Show a dialog; `make` runs it and says what to do with the answer (`None`: cancelled).
    fn ask(&mut self, make: impl FnOnce() -> Option<Command> + Send + 'static) {
        if !self.is_open() {
            self.jobs.start((), "file dialog", make);
        }
    }

    /// The answer, once the dialog closed with one.
    pub fn poll(&mut self) -> Vec<Command> {
        self.jobs
            .poll()
            .into_iter()
            .filter_map(|o| match o {
                Outcome::Done((), command) => command,
                Outcome::Lost((), _) => Some(Command::ShowError(EditorError::NoDialog)),
            })
            .collect()
    }

    /// Ask where to save the bone map of `side`.
    pub fn save_map(&mut self, side: Side) {
        self.ask(move || {
            open_dialog("Save bone map", &[MAP])
                .set_file_name("bone_map.ron")
                .save_file()
                .map(|p| Command::SaveMap(side, p))
        });
    }
}

fn open_dialog(title: &str, filters: &[(&str, &[&str])]) -> rfd::FileDialog {
    let mut d = rfd::FileDialog::new().set_title(title);
    for (name, exts) in filters {
        d = d.add_filter(*name, exts);
    }
    d
}

const BODY: (&str, &[&str]) = ("glTF or VRM body", &["glb", "gltf", "vrm"]);
const MOTION: (&str, &[&str]) = ("Motion", &["bvh", "glb", "gltf", "vrm"]);
const SESSION: (&str, &[&str]) = ("Tangent session", &["ron"]);
const MAP: (&str, &[&str]) = ("Bone map", &["ron", "json"]);
const PRESET: (&str, &[&str]) = ("Preset", &["ron", "json"]);

/// A menu entry that opens a dialog; disabled while another dialog is open.
fn dialog_button(ui: &mut egui::Ui, dialogs: &Dialogs, label: &str) -> bool {
    ui.add_enabled(!dialogs.is_open(), egui::Button::new(label))
        .on_disabled_hover_text("a file dialog is open")
        .clicked()
}

/// File, Motion, Edit and View menus.
pub fn menu_bar(
    state: &EditorState,
    ui: &mut egui::Ui,
    maps: &mut MapsWindow,
    dialogs: &mut Dialogs,
    out: &mut Vec<Command>,
) {
    egui::MenuBar::new().ui(ui, |ui| {
        ui.menu_button("File", |ui| file_menu(state, ui, dialogs, out));
        ui.menu_button("Motion", |ui| {
            // The reference the motion's rotations are measured from (`rig::reference`).
            ui.label("Rest reference");
            let frame = state.playback().frame;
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
            let rest = state.spec().rest;
            for (choice, label, hover) in choices {
                if ui
                    .radio(same_rest_kind(rest, choice), label)
                    .on_hover_text(hover)
                    .clicked()
                    && rest != choice
                {
                    out.push(Command::SetRest(choice));
                    ui.close();
                }
            }
            // The BVH's length unit, where the one decided from its skeleton is wrong.
            ui.separator();
            ui.label("Units of the motion file");
            let spec = state.spec();
            let bvh = spec.motion.as_deref().is_some_and(|m| ext(m) == "bvh");
            let units = spec.motion_units;
            let mut choices = vec![(None, "Decided from the skeleton".to_string())];
            choices.extend(Units::ALL.map(|u| (Some(u), u.name().to_string())));
            for (choice, label) in choices {
                let radio = ui
                    .add_enabled(bvh, egui::RadioButton::new(units == choice, label))
                    .on_hover_text("the unit is the one that makes the skeleton a person's size; `tangent inspect` says which and why")
                    .on_disabled_hover_text("a BVH motion has units to give; a glTF is metres");
                if radio.clicked() && units != choice {
                    out.push(Command::SetMotionUnits(choice));
                    ui.close();
                }
            }
        });
        ui.menu_button("Edit", |ui| {
            let undo = egui::Button::new("Undo").shortcut_text("Ctrl+Z");
            if ui.add_enabled(state.can_undo(), undo).clicked() {
                out.push(Command::Undo);
            }
            let redo = egui::Button::new("Redo").shortcut_text("Ctrl+Shift+Z");
            if ui.add_enabled(state.can_redo(), redo).clicked() {
                out.push(Command::Redo);
            }
        });
        ui.menu_button("View", |ui| {
            super::viewport::overlay_toggles(state, ui, out);
            ui.separator();
            let mut link = state.link_cameras();
            if ui.checkbox(&mut link, "Link cameras").changed() {
                out.push(Command::LinkCameras(link));
            }
            let mut overlays = state.view().overlays.clone();
            if ui
                .checkbox(&mut overlays.follow, "Follow the body")
                .on_hover_text("the cameras keep the hips in view as the body travels")
                .changed()
            {
                out.push(Command::SetOverlays(overlays));
            }
            ui.checkbox(&mut maps.open, "Bone maps…");
        });
    });
}

fn file_menu(
    state: &EditorState,
    ui: &mut egui::Ui,
    dialogs: &mut Dialogs,
    out: &mut Vec<Command>,
) {
    if dialog_button(ui, dialogs, "Open source body…") {
        dialogs.ask(|| {
            open_dialog("Source body", &[BODY])
                .pick_file()
                .map(|p| Command::OpenBody(Side::Source, p))
        });
    }
    if dialog_button(ui, dialogs, "Open motion…") {
        dialogs.ask(|| {
            open_dialog("Motion for the source", &[MOTION])
                .pick_file()
                .map(Command::OpenMotion)
        });
    }
    if dialog_button(ui, dialogs, "Open target body…") {
        dialogs.ask(|| {
            open_dialog("Target body", &[BODY])
                .pick_file()
                .map(|p| Command::OpenBody(Side::Target, p))
        });
    }
    ui.menu_button("Open built-in", |ui| {
        for name in ["slim", "heavy", "child"] {
            if ui.button(format!("{name} as target")).clicked() {
                out.push(Command::OpenBody(
                    Side::Target,
                    format!("builtin:{name}").into(),
                ));
            }
        }
        ui.separator();
        for name in ["clap", "hips", "cross", "head", "squat", "walk"] {
            if ui.button(format!("{name} motion")).clicked() {
                out.push(Command::OpenMotion(format!("builtin:{name}").into()));
            }
        }
    });
    ui.menu_button("Recent", |ui| {
        let recent = &state.recent().paths;
        if recent.is_empty() {
            ui.weak("nothing yet");
        }
        for p in recent {
            let name = p
                .file_name()
                .map(|n| n.to_string_lossy().to_string())
                .unwrap_or_default();
            if ui
                .button(name)
                .on_hover_text(p.display().to_string())
                .clicked()
            {
                out.push(Command::Open {
                    paths: vec![p.clone()],
                    single_body: Side::Target,
                });
            }
        }
    });
    ui.separator();
    if dialog_button(ui, dialogs, "Open batch…") {
        dialogs.ask(|| {
            open_dialog(
                "A batch's summary (tangent batch)",
                &[("Batch summary", &["json"])],
            )
            .pick_file()
            .map(Command::OpenBatch)
        });
    }
    if dialog_button(ui, dialogs, "Open session…") {
        dialogs.ask(|| {
            open_dialog("Open session", &[SESSION])
                .pick_file()
                .map(Command::LoadSession)
        });
    }
    if dialog_button(ui, dialogs, "Save session…") {
        dialogs.ask(|| {
            open_dialog("Save session", &[SESSION])
                .set_file_name("scene.tangent.ron")
                .save_file()
                .map(Command::SaveSession)
        });
    }
    ui.separator();
    let can_export = state.doc().is_some() && state.solver().is_none() && !dialogs.is_open();
    if ui
        .add_enabled(can_export, egui::Button::new("Export GLB…"))
        .on_disabled_hover_text("wait for the solver to end (or Stop it)")
        .clicked()
    {
        let name = state
            .doc()
            .map(|d| export_name(&d.loaded.spec))
            .unwrap_or_else(|| "retarget.glb".into());
        dialogs.ask(move || {
            open_dialog("Export the target's motion", &[("GLB", &["glb"])])
                .set_file_name(name)
                .save_file()
                .map(Command::Export)
        });
    }
    ui.separator();
    if dialog_button(ui, dialogs, "Load settings preset…") {
        dialogs.ask(|| {
            open_dialog("Settings preset", &[PRESET])
                .pick_file()
                .map(Command::LoadPreset)
        });
    }
    if dialog_button(ui, dialogs, "Save settings preset…") {
        dialogs.ask(|| {
            open_dialog("Settings preset", &[PRESET])
                .set_file_name("settings.ron")
                .save_file()
                .map(Command::SavePreset)
        });
    }
    ui.separator();
    if ui.button("Quit").clicked() {
        ui.ctx().send_viewport_cmd(egui::ViewportCommand::Close);
    }
}

/// A file's name without its folders (built-in names as they are).
pub fn short_name(p: &Path) -> String {
    let s = p.to_string_lossy();
    if s.starts_with("builtin:") {
        return s.to_string();
    }
    p.file_name()
        .map_or_else(|| s.to_string(), |n| n.to_string_lossy().to_string())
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
        assert!(
            matches!(&e, EditorError::NotOpenable { path } if path.ends_with("notes.txt")),
            "{e}"
        );
        assert!(e.to_string().contains("notes.txt"), "{e}");
        let four: Vec<PathBuf> = ["a.glb", "b.glb", "c.glb", "d.glb"]
            .map(Into::into)
            .to_vec();
        assert!(matches!(
            assign(&spec(), &four, Side::Target),
            Err(EditorError::TooManyBodies)
        ));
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
