//! A saved session: the files of the scene, edited bone maps, settings, overlays and cameras.
//! RON on disk, written atomically.

use super::camera::OrbitCamera;
use super::overlays::Overlays;
use serde::{Deserialize, Serialize};
use std::path::Path;
use tangent_core::io::FileError;
use tangent_core::retarget::problem::RetargetSettings;
use tangent_core::retarget::scene::SceneSpec;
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

impl Session {
    pub fn load(path: &Path) -> Result<Session, FileError> {
        let text = std::fs::read_to_string(path).map_err(|e| FileError::read(path, e))?;
        ron::from_str(&text).map_err(|e| FileError::syntax(path, "not a Tangent session", e))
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
