//! A saved session: the files of the scene, edited bone maps, settings, overlays and cameras.
//! RON on disk, written atomically.

use super::camera::OrbitCamera;
use super::overlays::Overlays;
use serde::{Deserialize, Serialize};
use std::path::Path;
use tangent_core::io::{FileError, FileErrorKind};
use tangent_core::limits;
use tangent_core::retarget::problem::RetargetSettings;
use tangent_core::retarget::scene::SceneSpec;
use tangent_core::retarget::settings_check::{count, real32, with_suggestion, SettingsError};
use tangent_core::rig::bone_map::BoneMapFile;

/// What the target view shows.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum TargetShow {
    /// The skeletal copy (before).
    #[default]
    Copy,
    /// The solved motion (after), when there is one.
    Solved,
}

/// Unknown fields are refused, so a settings preset or a bone map (also `.ron`) is not taken
/// for a session.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Session {
    pub scene: SceneSpec,
    /// Bone maps edited in the editor (joint names), replacing files and detection.
    pub source_map: Option<BoneMapFile>,
    pub target_map: Option<BoneMapFile>,
    pub settings: RetargetSettings,
    pub overlays: Overlays,
    pub cameras: [OrbitCamera; 2],
    pub link_cameras: bool,
    pub frame: usize,
    /// Playback speed and loop.
    pub speed: f32,
    pub looping: bool,
    /// The bone whose rays are shown when the rays are filtered to one bone.
    pub selected_bone: Option<tangent_core::rig::ProfileBone>,
}

impl Default for Session {
    fn default() -> Self {
        Session {
            scene: SceneSpec::default(),
            source_map: None,
            target_map: None,
            settings: RetargetSettings::default(),
            overlays: Overlays::default(),
            cameras: Default::default(),
            link_cameras: true,
            frame: 0,
            speed: 1.0,
            looping: true,
            selected_bone: None,
        }
    }
}

/// Largest camera target coordinate, yaw (radians) and distance in a session.
const CAMERA_RANGE: f64 = 1e6;
/// Largest camera pitch in a session, radians (the orbit holds it to ±1.45).
const CAMERA_PITCH: f64 = 1.57;

impl Session {
    /// Read a session and check it ([`Session::validate`]); errors name the file.
    pub fn load(path: &Path) -> Result<Session, FileError> {
        let text =
            tangent_core::io::read::read_text_bounded(path, tangent_core::limits::TEXT_FILE_BYTES)?;
        let session: Session = ron::from_str(&text).map_err(|e| {
            FileError::syntax(
                path,
                "not a Tangent session",
                with_suggestion(e.to_string()),
            )
        })?;
        session.validate().map_err(|error| {
            FileError::new(
                path,
                FileErrorKind::Invalid {
                    what: "bad session",
                    error,
                },
            )
        })?;
        Ok(session)
    }

    /// Every number in range: the settings ([`RetargetSettings::validate`], fields named
    /// `settings.…`), the playback speed in `(0, limits::PLAYBACK_SPEED]`, the frame in
    /// `0..=limits::FRAMES`, and the cameras finite (target and yaw within ±1e6, pitch within
    /// ±1.57 rad, distance in `(0, 1e6]` m).
    pub fn validate(&self) -> Result<(), SettingsError> {
        self.settings.validate().map_err(|e| e.within("settings"))?;
        real32(
            "speed",
            self.speed,
            0.0,
            true,
            limits::PLAYBACK_SPEED.into(),
        )?;
        count("frame", self.frame as u64, 0, limits::FRAMES as u64, true)?;
        for (k, c) in self.cameras.iter().enumerate() {
            let field = |name: &str| format!("cameras[{k}].{name}");
            for (axis, v) in ["x", "y", "z"].into_iter().zip(c.target.to_array()) {
                real32(
                    &field(&format!("target.{axis}")),
                    v,
                    -CAMERA_RANGE,
                    false,
                    CAMERA_RANGE,
                )?;
            }
            real32(&field("yaw"), c.yaw, -CAMERA_RANGE, false, CAMERA_RANGE)?;
            real32(&field("pitch"), c.pitch, -CAMERA_PITCH, false, CAMERA_PITCH)?;
            real32(&field("distance"), c.distance, 0.0, true, CAMERA_RANGE)?;
        }
        Ok(())
    }

    pub fn save(&self, path: &Path) -> Result<(), FileError> {
        let text = ron::ser::to_string_pretty(self, ron::ser::PrettyConfig::default())
            .map_err(|e| FileError::encode(path, "RON", e))?;
        tangent_core::io::write_atomic(path, text.as_bytes())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_session_round_trips() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("s.tangent.ron");
        let mut s = Session {
            scene: SceneSpec {
                source: "builtin:slim".into(),
                motion: Some("builtin:clap".into()),
                target: "builtin:heavy".into(),
                ..Default::default()
            },
            link_cameras: true,
            frame: 12,
            ..Default::default()
        };
        s.settings.weights.contact = 7.0;
        s.cameras[1].yaw = -0.4;
        s.save(&path).unwrap();
        assert_eq!(Session::load(&path).unwrap(), s);
    }

    #[test]
    fn a_settings_preset_is_not_a_session() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("preset.ron");
        RetargetSettings::default().save(&path).unwrap();
        assert!(Session::load(&path).is_err());
    }

    /// A session as saved, with `change` made to its text.
    fn load_changed(change: impl FnOnce(String) -> String) -> Result<Session, FileError> {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("hostile.tangent.ron");
        Session::default().save(&path).unwrap();
        let text = std::fs::read_to_string(&path).unwrap();
        std::fs::write(&path, change(text)).unwrap();
        Session::load(&path)
    }

    /// The hang: a session with `speed: 1e30` or `inf`.
    #[test]
    fn a_session_with_an_absurd_speed_is_refused() {
        for (speed, shown) in [
            ("1e30", "1e30"),
            ("inf", "inf"),
            ("NaN", "NaN"),
            ("0.0", "0.0"),
        ] {
            let e = load_changed(|t| t.replace("speed: 1.0", &format!("speed: {speed}")))
                .unwrap_err()
                .to_string();
            assert!(e.contains("hostile.tangent.ron"), "{e}");
            assert!(
                e.ends_with(&format!(
                    "bad session: speed is {shown}: allowed a number in (0, 16]"
                )),
                "{e}"
            );
        }
    }

    #[test]
    fn a_session_checks_its_settings_frame_and_cameras() {
        let e = load_changed(|t| t.replace("penetration: 200.0", "penetration: -1.0"))
            .unwrap_err()
            .to_string();
        assert!(
            e.ends_with(
                "bad session: settings.weights.penetration is -1.0: allowed a number in [0, 1000000]"
            ),
            "{e}"
        );
        let e = load_changed(|t| t.replace("frame: 0", "frame: 18446744073709551615"))
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("frame is 18446744073709551615: allowed 0..=1000000"),
            "{e}"
        );
        let e = load_changed(|t| t.replacen("distance: 3.6", "distance: inf", 1))
            .unwrap_err()
            .to_string();
        assert!(
            e.ends_with(
                "bad session: cameras[0].distance is inf: allowed a number in (0, 1000000]"
            ),
            "{e}"
        );
        // A misspelt settings field inside a session is named too.
        let e = load_changed(|t| t.replace("penetration: 200.0", "penetraton: 200.0"))
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("`penetraton`") && e.ends_with("(did you mean `penetration`?)"),
            "{e}"
        );
    }

    /// The editor, driven by commands with no window or GPU, opening a hostile session: the
    /// error is shown and the state stays usable (no hang, no scene load started).
    #[test]
    fn the_editor_refuses_a_hostile_session() {
        use crate::command::Command;
        use crate::state::{AppOptions, EditorState, Notice};
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("fast.tangent.ron");
        let text = ron::ser::to_string_pretty(&Session::default(), Default::default())
            .unwrap()
            .replace("speed: 1.0", "speed: 1e30");
        std::fs::write(&path, text).unwrap();
        let mut state = EditorState::new(
            AppOptions {
                config_dir: None,
                hide_timings: true,
                ..Default::default()
            },
            crate::jobs::no_wake(),
        );
        state.handle(Command::LoadSession(path.clone()));
        state.end_frame(false);
        let error = state
            .messages()
            .iter()
            .find_map(|m| match &m.notice {
                Notice::Error(e) => Some(e.to_string()),
                Notice::Info(_) => None,
            })
            .expect("an error is shown");
        assert!(
            error.contains("fast.tangent.ron") && error.contains("speed is 1e30"),
            "{error}"
        );
        assert!(!state.busy(), "nothing was started");
        // Playback at any speed returns at once.
        state.tick(0.25);
    }

    #[test]
    fn a_bad_session_names_the_file() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("bad.ron");
        std::fs::write(&path, "(scene: 3").unwrap();
        let e = Session::load(&path).unwrap_err().to_string();
        assert!(
            e.contains("bad.ron") && e.contains("not a Tangent session"),
            "{e}"
        );
    }
}
