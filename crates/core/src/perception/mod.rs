//! Perception: semantically consistent sensors on the skin, the dense mesh interaction (DMI)
//! field between them, the choice of sensor pairs, and the measures (METHOD.md §3, §4, §6).
//!
//! Data flows one way: [`sensors::SensorSet::build`] casts rays once in the rest pose;
//! [`sensors::SensorSet::posed_clip`] carries the sensors through a clip with skinning;
//! [`pairs::select_pairs`] picks the observed pairs on the source motion; [`dmi::dmi_field`]
//! expresses every pair in its observer's frame, per frame.

pub mod dmi;
pub mod heatmap;
pub mod measures;
pub mod pairs;
pub mod sensors;
pub mod settings;

pub use dmi::{dmi_field, dmi_frame_into, DmiField};
pub use pairs::{select_pairs, select_pairs_from, BodyPart, Pair, PairSet};
pub use sensors::{PosedSensors, Sensor, SensorSet};
pub use settings::{PairSettings, PartGroup, PerceptionSettings, SensorSettings};
