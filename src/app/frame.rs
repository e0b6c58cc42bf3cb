//! One displayed frame of one side (source or target): the pose, the posed sensors, and the
//! per-vertex colours of the heatmap and the penetration overlay. Built with the core's
//! functions when the frame, the clip or the overlays change, never per UI frame.

use super::document::Side;
use crate::perception::dmi::dmi_frame_into;
use crate::perception::heatmap::{sensor_contact_into, SkinSpread};
use crate::perception::measures::penetration::ArmParts;
use crate::perception::pairs::PairSet;
use crate::perception::sensors::SensorSet;
use crate::render::palette;
use crate::rig::{fk, Character, Clip};
use glam::{Affine3A, Mat3, Vec3};

/// What a view draws of one character at one frame. World space, metres, before the view's
/// floor offset.
#[derive(Clone, Debug, Default)]
pub struct SideFrame {
    /// Global joint transforms (joint → world).
    pub pose: Vec<Affine3A>,
    /// Posed sensor positions and frames (one per sensor; invalid ones are zero).
    pub sensors: Vec<Vec3>,
    pub sensor_frames: Vec<Mat3>,
    /// Per sensor, its contact strength `0..1` this frame (the heatmap's source values).
    pub sensor_contact: Vec<f32>,
    /// Per vertex (all meshes in order), RGBA; `None` when neither heatmap nor penetration is
    /// shown (the view then draws one colour).
    pub colors: Option<Vec<[u8; 4]>>,
    /// How many tested arm vertices are inside the body this frame.
    pub penetrating: usize,
}

/// Which per-vertex layers to paint.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Layers {
    pub heatmap: bool,
    pub penetration: bool,
}

/// Everything [`side_frame`] reads.
pub struct SideInput<'a> {
    pub side: Side,
    pub character: &'a Character,
    pub clip: &'a Clip,
    pub sensors: &'a SensorSet,
    pub pairs: &'a PairSet,
    pub spread: &'a SkinSpread,
    pub parts: &'a ArmParts,
    /// Contact radius (m) on this body.
    pub contact_radius: f32,
    pub base_color: [f32; 3],
}

/// Build one side's frame `frame` (clamped to the clip).
pub fn side_frame(input: &SideInput, frame: usize, layers: Layers) -> SideFrame {
    let c = input.character;
    let sk = &c.skeleton;
    let f = frame.min(input.clip.frame_count().saturating_sub(1));
    let mut pose = vec![Affine3A::IDENTITY; sk.len()];
    fk::global_pose_into(
        sk,
        input.clip.rotations_at(f),
        input.clip.translations_at(f),
        &mut pose,
    );
    let mut skin = vec![Affine3A::IDENTITY; sk.len()];
    fk::skin_matrices_into(sk, &pose, &mut skin);
    let n = input.sensors.len();
    let mut sensors = vec![Vec3::ZERO; n];
    let mut sensor_frames = vec![Mat3::IDENTITY; n];
    input
        .sensors
        .posed_into(&c.meshes, &skin, &mut sensors, &mut sensor_frames);
    let mut d = vec![Vec3::ZERO; input.pairs.len()];
    dmi_frame_into(&sensors, &sensor_frames, &input.pairs.pairs, &mut d);
    let mut sensor_contact = vec![0.0; n];
    sensor_contact_into(input.pairs, &d, input.contact_radius, &mut sensor_contact);

    let mut penetrating = 0;
    let colors = (layers.heatmap || layers.penetration).then(|| {
        let nv = c.vertex_count();
        let mut heat = vec![0.0; nv];
        if layers.heatmap && input.spread.vertex_count() == nv {
            input.spread.spread_into(&sensor_contact, &mut heat);
        }
        let inside: Vec<bool> = if layers.penetration {
            input.parts.penetrating_vertices(c, &pose).concat()
        } else {
            Vec::new()
        };
        penetrating = inside.iter().filter(|b| **b).count();
        (0..nv)
            .map(|v| {
                if inside.get(v).copied().unwrap_or(false) {
                    palette::PENETRATION
                } else {
                    palette::heat(input.base_color, heat[v])
                }
            })
            .collect()
    });
    SideFrame {
        pose,
        sensors,
        sensor_frames,
        sensor_contact,
        colors,
        penetrating,
    }
}
