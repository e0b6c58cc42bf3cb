//! One displayed frame of one side (source or target): the pose, the posed sensors, and the
//! per-vertex colours of the heatmap and the penetration overlay. Built with the core's
//! functions on the frame worker (`worker`) when the frame, the clip or the overlays change; the
//! views draw the last finished one.

use super::document::Basis;
use super::document::Side;
use super::session::TargetShow;
use glam::{Affine3A, Mat3, Vec3};
use std::sync::Arc;
use tangent_core::perception::dmi::dmi_frame_into;
use tangent_core::perception::heatmap::{sensor_contact_into, SkinSpread};
use tangent_core::perception::measures::penetration::ArmParts;
use tangent_core::perception::pairs::PairSet;
use tangent_core::perception::sensors::SensorSet;
use tangent_core::retarget::scene::Scene;
use tangent_core::rig::{fk, Character, Clip};
use tangent_render::palette;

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
    /// The body's colour (sRGB-encoded), under the heatmap.
    pub base_color: [f32; 3],
}

/// What a displayed frame is built from: when none of it changed, the frame shown is still
/// right.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FrameKey {
    /// The load the frame belongs to.
    pub generation: u64,
    pub frame: usize,
    pub clip_version: u64,
    pub show: TargetShow,
    pub layers: Layers,
    pub perception: usize,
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

/// Everything both sides' frames are built from, shared with the frame worker.
#[derive(Clone)]
pub struct FrameInputs {
    pub scene: Arc<Scene>,
    pub basis: Basis,
    /// Source, target.
    pub spreads: [Arc<SkinSpread>; 2],
    pub parts: [Arc<ArmParts>; 2],
    pub contact_radii: [f32; 2],
    /// The target's clip when it shows the solution (else the copy).
    pub solved: Option<Arc<Clip>>,
    pub layers: Layers,
    pub frame: usize,
}

impl FrameInputs {
    /// The source's and the target's frame.
    pub fn build(&self) -> (SideFrame, SideFrame) {
        let s = &self.scene;
        let p = self.basis.seen();
        let source = SideInput {
            side: Side::Source,
            character: &s.source,
            clip: &s.source_clip,
            sensors: p.source_sensors,
            pairs: p.pairs,
            spread: &self.spreads[0],
            parts: &self.parts[0],
            contact_radius: self.contact_radii[0],
            base_color: palette::SOURCE,
        };
        let target = SideInput {
            side: Side::Target,
            character: &s.target,
            clip: self.solved.as_deref().unwrap_or(&s.copy),
            sensors: p.target_sensors,
            pairs: p.pairs,
            spread: &self.spreads[1],
            parts: &self.parts[1],
            contact_radius: self.contact_radii[1],
            base_color: if self.solved.is_some() {
                palette::SOLVED
            } else {
                palette::COPY
            },
        };
        (
            side_frame(&source, self.frame, self.layers),
            side_frame(&target, self.frame, self.layers),
        )
    }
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
        base_color: input.base_color,
    }
}
