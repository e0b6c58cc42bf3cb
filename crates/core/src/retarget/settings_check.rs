//! Ranges for every number of a settings preset, and the checks across fields (the sensor
//! density, the part groups), so that no preset, session or command-line flag can ask for a
//! hang, an allocation without bound or a solve that only looks converged.
//!
//! Every message names the field as a preset spells it (`weights.penetration`), the value and
//! what is allowed; counts bounded by [`crate::limits`] also say how to raise the limit.
//!
//! | field | allowed |
//! |---|---|
//! | `perception.sensors.bones` | at least one, none twice |
//! | `perception.sensors.l_count`, `phi_count` | `1..=limits::SENSOR_STEPS`, product `<= limits::SENSORS_PER_BONE` |
//! | `perception.sensors.crown` | `0..=64` |
//! | `perception.pairs.groups` | at least one; each with a target part, no observer–target pair twice; one group with sensors on both sides |
//! | `perception.pairs.targets_per_part` | `1..=limits::TARGETS_PER_PART` |
//! | `perception.pairs.nearest_share` | `[0, 1]` |
//! | `perception.contact_radius_arm_diameters` | `(0, 100]` |
//! | `weights.*` | `[0, 1e6]`, not all 0 |
//! | `solve.iterations` | `0..=limits::ITERATIONS` |
//! | `solve.tolerance` | `[0, 1]` |
//! | `solve.memory` | `1..=limits::LBFGS_MEMORY` |
//! | `solve.snapshot_every` | `0..=limits::ITERATIONS` |
//! | `solve.coarse_step` | `0..=16` |
//! | `solve.precondition_every` | `0..=limits::ITERATIONS` |
//! | `penetration_near_arm_radii` | `(0, 100]` |
//! | `foot_plant_speed` (m/s) | `[0, 100]` |
//! | `foot_plant_height` (m) | `[0, 10]` |
//! | `trust_deg` | `[0, 180]` |
//! | `trust_root_share` | `[0, 10]` |
//! | `do_no_harm.penetration_points` | `[0, 100]` |
//! | `do_no_harm.contact`, `skating_cm_s`, `floor_cm` | `[0, 1e6]` |
//! | `do_no_harm.pose_deg` | `[0, 180]` |
//! | `do_no_harm.jitter_ratio` | `[1, 1e6]` |
//! | `do_no_harm.window_s`, `ramp_s` (s) | `(0, 10]` |
//! | `do_no_harm.smooth_s`, `smooth_max_s` (s) | `[0, 1]` |
//! | `windows.whole_up_to` | `0..=limits::FRAMES` |
//! | `windows.frames` | `16..=limits::WINDOW_FRAMES` |
//! | `windows.overlap` | `0..=windows.frames / 2` |
//!
//! Non-finite numbers (NaN, infinities) are outside every range.

use super::do_no_harm::DoNoHarm;
use super::objective::Weights;
use super::problem::RetargetSettings;
use super::solver::SolveSettings;
use super::windows::WindowSettings;
use crate::limits;
use crate::perception::settings::{BodyPart, PairSettings, PerceptionSettings, SensorSettings};

/// Largest weight of a term.
pub const MAX_WEIGHT: f64 = 1e6;

/// What is wrong with a settings value. `field` is the path of the field in the preset.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum SettingsError {
    /// A number outside its range.
    #[error("{field} is {value}: allowed {allowed}")]
    OutOfRange {
        field: String,
        value: String,
        allowed: String,
    },
    /// A list that may not be empty.
    #[error("{field} is empty: {why}")]
    Empty { field: String, why: &'static str },
    /// A list that names something twice.
    #[error("{field} names {item} twice")]
    Duplicate { field: String, item: String },
    /// Fields that are each in range but together ask for nothing or for too much.
    #[error("{field}: {message}")]
    Combination { field: String, message: String },
}

impl SettingsError {
    /// The same error with `prefix.` before the field (`perception.` + `sensors.l_count`).
    pub fn within(self, prefix: &str) -> SettingsError {
        let p = |f: String| format!("{prefix}.{f}");
        match self {
            SettingsError::OutOfRange {
                field,
                value,
                allowed,
            } => SettingsError::OutOfRange {
                field: p(field),
                value,
                allowed,
            },
            SettingsError::Empty { field, why } => SettingsError::Empty {
                field: p(field),
                why,
            },
            SettingsError::Duplicate { field, item } => SettingsError::Duplicate {
                field: p(field),
                item,
            },
            SettingsError::Combination { field, message } => SettingsError::Combination {
                field: p(field),
                message,
            },
        }
    }

    /// The field at fault.
    pub fn field(&self) -> &str {
        match self {
            SettingsError::OutOfRange { field, .. }
            | SettingsError::Empty { field, .. }
            | SettingsError::Duplicate { field, .. }
            | SettingsError::Combination { field, .. } => field,
        }
    }
}

/// An integer within `lo..=hi`; `limit` adds how to raise a limit of [`crate::limits`].
pub fn count(field: &str, value: u64, lo: u64, hi: u64, limit: bool) -> Result<(), SettingsError> {
    if (lo..=hi).contains(&value) {
        return Ok(());
    }
    let mut allowed = format!("{lo}..={hi}");
    if limit {
        allowed = format!("{allowed} ({})", limits::HOW_TO_RAISE);
    }
    Err(SettingsError::OutOfRange {
        field: field.into(),
        value: value.to_string(),
        allowed,
    })
}

/// A finite number in `[lo, hi]`, or `(lo, hi]` when `open_below`.
pub fn real(
    field: &str,
    value: f64,
    lo: f64,
    open_below: bool,
    hi: f64,
) -> Result<(), SettingsError> {
    real_shown(field, value, format!("{value:?}"), lo, open_below, hi)
}

/// [`real`] for an `f32` field, its value shown as written.
pub fn real32(
    field: &str,
    value: f32,
    lo: f64,
    open_below: bool,
    hi: f64,
) -> Result<(), SettingsError> {
    real_shown(
        field,
        value.into(),
        format!("{value:?}"),
        lo,
        open_below,
        hi,
    )
}

fn real_shown(
    field: &str,
    value: f64,
    shown: String,
    lo: f64,
    open_below: bool,
    hi: f64,
) -> Result<(), SettingsError> {
    let above = if open_below { value > lo } else { value >= lo };
    if value.is_finite() && above && value <= hi {
        return Ok(());
    }
    Err(SettingsError::OutOfRange {
        field: field.into(),
        value: shown,
        allowed: format!(
            "a number in {}{lo}, {hi}]",
            if open_below { "(" } else { "[" }
        ),
    })
}

/// For a parser's message about an unknown field (serde_json's "unknown field `x`, expected
/// one of `a`, `b`", RON's "Unexpected field named `x` in `S`, expected one of `a`, …"), the
/// expected field nearest to the unknown one when it is near enough to be a misspelling.
pub fn nearest_field(message: &str) -> Option<&str> {
    let start = ["unknown field `", "field named `"]
        .iter()
        .find_map(|m| message.find(m).map(|k| k + m.len()))?;
    let found = message[start..].split('`').next()?;
    let (_, rest) = message[start + found.len()..].split_once("expected")?;
    let candidates = rest.split('`').skip(1).step_by(2);
    let (best, distance) = candidates
        .map(|c| (c, edit_distance(found, c)))
        .min_by_key(|(_, d)| *d)?;
    (distance > 0 && distance <= (found.chars().count() / 3).max(1)).then_some(best)
}

/// Levenshtein distance in characters.
fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut diagonal = row[0];
        row[0] = i + 1;
        for (j, cb) in b.iter().enumerate() {
            let above = row[j + 1];
            row[j + 1] = (above + 1)
                .min(row[j] + 1)
                .min(diagonal + usize::from(ca != *cb));
            diagonal = above;
        }
    }
    row[b.len()]
}

/// A parser's message with " (did you mean `x`?)" added when [`nearest_field`] finds one.
pub fn with_suggestion(message: String) -> String {
    match nearest_field(&message) {
        Some(near) => {
            let hint = format!(" (did you mean `{near}`?)");
            message + &hint
        }
        None => message,
    }
}

impl SensorSettings {
    /// Every field in range (fields named from `SensorSettings`: `l_count`).
    pub fn validate(&self) -> Result<(), SettingsError> {
        if self.bones.is_empty() {
            return Err(SettingsError::Empty {
                field: "bones".into(),
                why: "no bone would carry sensors (the paper's are the 18 body bones)",
            });
        }
        for (k, b) in self.bones.iter().enumerate() {
            if self.bones[..k].contains(b) {
                return Err(SettingsError::Duplicate {
                    field: "bones".into(),
                    item: b.name().into(),
                });
            }
        }
        let steps = limits::SENSOR_STEPS as u64;
        count("l_count", self.l_count.into(), 1, steps, true)?;
        count("phi_count", self.phi_count.into(), 1, steps, true)?;
        count("crown", self.crown.into(), 0, 64, false)?;
        let per_bone = self.per_bone();
        if per_bone > limits::SENSORS_PER_BONE {
            return Err(SettingsError::Combination {
                field: "l_count × phi_count".into(),
                message: format!(
                    "{} × {} = {per_bone} sensors per bone: allowed at most {} ({})",
                    self.l_count,
                    self.phi_count,
                    limits::SENSORS_PER_BONE,
                    limits::HOW_TO_RAISE
                ),
            });
        }
        Ok(())
    }
}

impl PairSettings {
    /// Every field in range (fields named from `PairSettings`: `targets_per_part`).
    pub fn validate(&self) -> Result<(), SettingsError> {
        if self.groups.is_empty() {
            return Err(SettingsError::Empty {
                field: "groups".into(),
                why: "no part would observe another, so there would be no pairs",
            });
        }
        let mut seen: Vec<(BodyPart, BodyPart)> = Vec::new();
        for (k, g) in self.groups.iter().enumerate() {
            if g.targets.is_empty() {
                return Err(SettingsError::Empty {
                    field: format!("groups[{k}].targets"),
                    why: "the group observes nothing",
                });
            }
            for &t in &g.targets {
                if seen.contains(&(g.observer, t)) {
                    return Err(SettingsError::Duplicate {
                        field: "groups".into(),
                        item: format!("{} observing {}", g.observer.name(), t.name()),
                    });
                }
                seen.push((g.observer, t));
            }
        }
        count(
            "targets_per_part",
            self.targets_per_part.into(),
            1,
            limits::TARGETS_PER_PART.into(),
            true,
        )?;
        real32("nearest_share", self.nearest_share, 0.0, false, 1.0)
    }
}

impl PerceptionSettings {
    /// Every field in range, and some group with sensors on its observer and a target.
    pub fn validate(&self) -> Result<(), SettingsError> {
        self.sensors.validate().map_err(|e| e.within("sensors"))?;
        self.pairs.validate().map_err(|e| e.within("pairs"))?;
        real32(
            "contact_radius_arm_diameters",
            self.contact_radius_arm_diameters,
            0.0,
            true,
            100.0,
        )?;
        let carries = |part: BodyPart| {
            self.sensors
                .bones
                .iter()
                .any(|b| BodyPart::of(*b) == Some(part))
        };
        let observed = self
            .pairs
            .groups
            .iter()
            .any(|g| carries(g.observer) && g.targets.iter().any(|t| carries(*t)));
        if !observed {
            return Err(SettingsError::Combination {
                field: "pairs.groups".into(),
                message: "no group has sensors both on its observer and on a target part \
                          (see sensors.bones), so there would be no pairs"
                    .into(),
            });
        }
        Ok(())
    }
}

impl Weights {
    /// Every weight finite in `[0, MAX_WEIGHT]`, and not all 0.
    pub fn validate(&self) -> Result<(), SettingsError> {
        let all = [
            ("dmi", self.dmi),
            ("end_effector", self.end_effector),
            ("closeness", self.closeness),
            ("contact", self.contact),
            ("penetration", self.penetration),
            ("smoothness", self.smoothness),
            ("foot", self.foot),
            ("trust", self.trust),
        ];
        for (name, w) in all {
            real(name, w, 0.0, false, MAX_WEIGHT)?;
        }
        if all.iter().all(|(_, w)| *w == 0.0) {
            return Err(SettingsError::Combination {
                field: "*".into(),
                message: "every weight is 0, so the solver would have nothing to minimise: \
                          give a term a weight above 0 (or retarget with --mode copy)"
                    .into(),
            });
        }
        Ok(())
    }
}

impl SolveSettings {
    /// Every field in range.
    pub fn validate(&self) -> Result<(), SettingsError> {
        let iterations = limits::ITERATIONS as u64;
        count("iterations", self.iterations as u64, 0, iterations, true)?;
        real("tolerance", self.tolerance, 0.0, false, 1.0)?;
        count(
            "memory",
            self.memory as u64,
            1,
            limits::LBFGS_MEMORY as u64,
            true,
        )?;
        count(
            "snapshot_every",
            self.snapshot_every as u64,
            0,
            iterations,
            false,
        )?;
        count("coarse_step", self.coarse_step as u64, 0, 16, false)?;
        count(
            "precondition_every",
            self.precondition_every as u64,
            0,
            iterations,
            false,
        )
    }
}

impl RetargetSettings {
    /// Every number in its range (the table in [`crate::retarget::settings_check`]); the
    /// error names the first field at fault.
    pub fn validate(&self) -> Result<(), SettingsError> {
        self.perception
            .validate()
            .map_err(|e| e.within("perception"))?;
        self.weights.validate().map_err(|e| e.within("weights"))?;
        self.solve.validate().map_err(|e| e.within("solve"))?;
        real(
            "penetration_near_arm_radii",
            self.penetration_near_arm_radii,
            0.0,
            true,
            100.0,
        )?;
        real("foot_plant_speed", self.foot_plant_speed, 0.0, false, 100.0)?;
        real(
            "foot_plant_height",
            self.foot_plant_height,
            0.0,
            false,
            10.0,
        )?;
        real("trust_deg", self.trust_deg, 0.0, false, 180.0)?;
        real("trust_root_share", self.trust_root_share, 0.0, false, 10.0)?;
        self.do_no_harm
            .validate()
            .map_err(|e| e.within("do_no_harm"))?;
        self.windows.validate().map_err(|e| e.within("windows"))
    }
}

impl WindowSettings {
    /// Window length bounded (it bounds a window's memory), the overlap at most half of it.
    pub fn validate(&self) -> Result<(), SettingsError> {
        count(
            "whole_up_to",
            self.whole_up_to as u64,
            0,
            limits::FRAMES as u64,
            true,
        )?;
        count(
            "frames",
            self.frames as u64,
            16,
            limits::WINDOW_FRAMES as u64,
            true,
        )?;
        count(
            "overlap",
            self.overlap as u64,
            0,
            self.frames as u64 / 2,
            false,
        )
    }
}

impl DoNoHarm {
    /// Every tolerance finite and in range.
    pub fn validate(&self) -> Result<(), SettingsError> {
        real32(
            "penetration_points",
            self.penetration_points,
            0.0,
            false,
            100.0,
        )?;
        real32("contact", self.contact, 0.0, false, 1e6)?;
        real32("pose_deg", self.pose_deg, 0.0, false, 180.0)?;
        real32("jitter_ratio", self.jitter_ratio, 1.0, false, 1e6)?;
        real32("skating_cm_s", self.skating_cm_s, 0.0, false, 1e6)?;
        real32("floor_cm", self.floor_cm, 0.0, false, 1e6)?;
        real32("window_s", self.window_s, 0.0, true, 10.0)?;
        real32("ramp_s", self.ramp_s, 0.0, true, 10.0)?;
        real32("smooth_s", self.smooth_s, 0.0, false, 1.0)?;
        real32("smooth_max_s", self.smooth_max_s, 0.0, false, 1.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::perception::settings::PartGroup;
    use crate::rig::ProfileBone;

    fn err(change: impl FnOnce(&mut RetargetSettings)) -> String {
        let mut s = RetargetSettings::default();
        change(&mut s);
        s.validate().expect_err("refused").to_string()
    }

    #[test]
    fn a_misspelt_field_gets_the_near_one() {
        let ron = ron::from_str::<RetargetSettings>("(weights: (penetraton: 1.0))")
            .unwrap_err()
            .to_string();
        assert_eq!(nearest_field(&ron), Some("penetration"), "{ron}");
        let json = serde_json::from_str::<RetargetSettings>(r#"{"perceptoin": {}}"#)
            .unwrap_err()
            .to_string();
        assert_eq!(nearest_field(&json), Some("perception"), "{json}");
        assert!(with_suggestion(json).ends_with(" (did you mean `perception`?)"));
        // Nothing near: no suggestion.
        let far = ron::from_str::<RetargetSettings>("(scene: ())")
            .unwrap_err()
            .to_string();
        assert_eq!(nearest_field(&far), None, "{far}");
        assert_eq!(edit_distance("kitten", "sitting"), 3);
    }

    #[test]
    fn the_defaults_are_valid() {
        RetargetSettings::default().validate().unwrap();
    }

    #[test]
    fn every_weight_is_finite_and_not_negative() {
        assert_eq!(
            err(|s| s.weights.penetration = -1.0),
            "weights.penetration is -1.0: allowed a number in [0, 1000000]"
        );
        assert_eq!(
            err(|s| s.weights.dmi = f64::NAN),
            "weights.dmi is NaN: allowed a number in [0, 1000000]"
        );
        assert_eq!(
            err(|s| s.weights.foot = f64::INFINITY),
            "weights.foot is inf: allowed a number in [0, 1000000]"
        );
        let e = err(|s| s.weights = Weights::NONE);
        assert!(e.starts_with("weights.*: every weight is 0"), "{e}");
    }

    #[test]
    fn sensor_counts_are_bounded_and_their_product_does_not_wrap() {
        assert_eq!(
            err(|s| s.perception.sensors.l_count = 0),
            format!(
                "perception.sensors.l_count is 0: allowed 1..=256 ({})",
                limits::HOW_TO_RAISE
            )
        );
        assert_eq!(
            err(|s| {
                s.perception.sensors.l_count = 100;
                s.perception.sensors.phi_count = 100;
            }),
            format!(
                "perception.sensors.l_count × phi_count: 100 × 100 = 10000 sensors per bone: \
                 allowed at most 256 ({})",
                limits::HOW_TO_RAISE
            )
        );
        // 65536² wraps to 0 in u32.
        let wide = SensorSettings {
            l_count: 65536,
            phi_count: 65536,
            ..Default::default()
        };
        assert_eq!(wide.per_bone(), 65536 * 65536);
        let e = wide.validate().unwrap_err().to_string();
        assert!(e.starts_with("l_count is 65536: allowed 1..=256"), "{e}");
    }

    #[test]
    fn lists_are_not_empty_and_name_nothing_twice() {
        let e = err(|s| s.perception.sensors.bones.clear());
        assert!(e.starts_with("perception.sensors.bones is empty"), "{e}");
        let e = err(|s| s.perception.sensors.bones.push(ProfileBone::Head));
        assert_eq!(e, "perception.sensors.bones names head twice");
        let e = err(|s| s.perception.pairs.groups.clear());
        assert!(e.starts_with("perception.pairs.groups is empty"), "{e}");
        let e = err(|s| {
            s.perception.pairs.groups.push(PartGroup {
                observer: BodyPart::LeftArm,
                targets: vec![BodyPart::Torso],
            })
        });
        assert_eq!(
            e,
            "perception.pairs.groups names left_arm observing torso twice"
        );
        let e = err(|s| s.perception.pairs.groups[1].targets.clear());
        assert!(
            e.starts_with("perception.pairs.groups[1].targets is empty"),
            "{e}"
        );
        // Sensors only on the legs, groups only of the arms: no pairs.
        let e = err(|s| {
            s.perception.sensors.bones = vec![ProfileBone::LeftThigh, ProfileBone::RightThigh];
            s.perception.pairs.groups.truncate(2);
        });
        assert!(
            e.starts_with("perception.pairs.groups: no group has sensors"),
            "{e}"
        );
    }

    #[test]
    fn pairs_solve_and_the_rest_have_ranges() {
        assert_eq!(
            err(|s| s.perception.pairs.targets_per_part = 0),
            format!(
                "perception.pairs.targets_per_part is 0: allowed 1..=1000 ({})",
                limits::HOW_TO_RAISE
            )
        );
        assert_eq!(
            err(|s| s.perception.pairs.nearest_share = 1.5),
            "perception.pairs.nearest_share is 1.5: allowed a number in [0, 1]"
        );
        assert_eq!(
            err(|s| s.perception.contact_radius_arm_diameters = 0.0),
            "perception.contact_radius_arm_diameters is 0.0: allowed a number in (0, 100]"
        );
        assert_eq!(
            err(|s| s.solve.memory = usize::MAX),
            format!(
                "solve.memory is 18446744073709551615: allowed 1..=256 ({})",
                limits::HOW_TO_RAISE
            )
        );
        assert_eq!(
            err(|s| s.solve.memory = 0),
            format!(
                "solve.memory is 0: allowed 1..=256 ({})",
                limits::HOW_TO_RAISE
            )
        );
        assert!(err(|s| s.solve.iterations = 1 << 40).starts_with("solve.iterations is"));
        // The trust region, the crown and the check after the solve.
        assert_eq!(
            err(|s| s.do_no_harm.smooth_s = f32::NAN),
            "do_no_harm.smooth_s is NaN: allowed a number in [0, 1]"
        );
        assert_eq!(
            err(|s| s.do_no_harm.smooth_max_s = f32::INFINITY),
            "do_no_harm.smooth_max_s is inf: allowed a number in [0, 1]"
        );
        assert_eq!(
            err(|s| s.do_no_harm.jitter_ratio = 0.5),
            "do_no_harm.jitter_ratio is 0.5: allowed a number in [1, 1000000]"
        );
        assert_eq!(
            err(|s| s.trust_deg = f64::INFINITY),
            "trust_deg is inf: allowed a number in [0, 180]"
        );
        assert_eq!(
            err(|s| s.windows.overlap = 121),
            "windows.overlap is 121: allowed 0..=120"
        );
        assert_eq!(
            err(|s| s.windows.frames = 8),
            format!(
                "windows.frames is 8: allowed 16..=2000 ({})",
                limits::HOW_TO_RAISE
            )
        );
        assert_eq!(
            err(|s| s.solve.coarse_step = 17),
            "solve.coarse_step is 17: allowed 0..=16"
        );
        assert_eq!(
            err(|s| s.perception.sensors.crown = 100),
            "perception.sensors.crown is 100: allowed 0..=64"
        );
        assert_eq!(
            err(|s| s.solve.tolerance = -1e-3),
            "solve.tolerance is -0.001: allowed a number in [0, 1]"
        );
        assert!(err(|s| s.solve.snapshot_every = usize::MAX).starts_with("solve.snapshot_every"));
        assert_eq!(
            err(|s| s.penetration_near_arm_radii = f64::NEG_INFINITY),
            "penetration_near_arm_radii is -inf: allowed a number in (0, 100]"
        );
        assert!(err(|s| s.foot_plant_speed = -0.1).starts_with("foot_plant_speed is -0.1"));
        assert!(err(|s| s.foot_plant_height = f64::NAN).starts_with("foot_plant_height is NaN"));
    }
}
