//! An animation clip, resampled to whole frames.

use glam::{Quat, Vec3};
use serde::{Deserialize, Serialize};

/// Per frame, the local transform of every joint of one skeleton.
/// Flat arrays indexed `frame * joint_count + joint`.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Clip {
    pub name: String,
    /// Frames per second.
    pub fps: f32,
    pub joint_count: usize,
    /// Local rotation of every joint, every frame (unit quaternions).
    pub rotations: Vec<Quat>,
    /// Local translation of every joint, every frame (metres); joints whose translation the
    /// file does not animate hold their rest translation.
    pub translations: Vec<Vec3>,
    /// Whether the file animates each joint's translation (the root's always counts).
    pub animated_translation: Vec<bool>,
}

impl Clip {
    pub fn frame_count(&self) -> usize {
        self.rotations
            .len()
            .checked_div(self.joint_count)
            .unwrap_or(0)
    }

    /// Length in seconds from the first to the last frame.
    pub fn duration(&self) -> f32 {
        (self.frame_count().saturating_sub(1)) as f32 / self.fps
    }

    pub fn rotations_at(&self, frame: usize) -> &[Quat] {
        &self.rotations[frame * self.joint_count..(frame + 1) * self.joint_count]
    }

    pub fn translations_at(&self, frame: usize) -> &[Vec3] {
        &self.translations[frame * self.joint_count..(frame + 1) * self.joint_count]
    }

    pub fn rotations_at_mut(&mut self, frame: usize) -> &mut [Quat] {
        &mut self.rotations[frame * self.joint_count..(frame + 1) * self.joint_count]
    }

    pub fn translations_at_mut(&mut self, frame: usize) -> &mut [Vec3] {
        &mut self.translations[frame * self.joint_count..(frame + 1) * self.joint_count]
    }

    /// Frames `range` of this clip as a clip of their own (a window of a long take); the
    /// range is held to the clip.
    pub fn window(&self, range: std::ops::Range<usize>) -> Clip {
        let n = self.joint_count;
        let end = range.end.min(self.frame_count());
        let start = range.start.min(end);
        Clip {
            name: self.name.clone(),
            fps: self.fps,
            joint_count: n,
            rotations: self.rotations[start * n..end * n].to_vec(),
            translations: self.translations[start * n..end * n].to_vec(),
            animated_translation: self.animated_translation.clone(),
        }
    }

    /// A clip of `frames` frames that holds the rest pose of `skeleton`.
    pub fn rest(skeleton: &super::Skeleton, frames: usize, fps: f32, name: &str) -> Clip {
        let n = skeleton.len();
        let mut rotations = Vec::with_capacity(frames * n);
        let mut translations = Vec::with_capacity(frames * n);
        for _ in 0..frames {
            rotations.extend(skeleton.rest_local.iter().map(|t| t.rotation));
            translations.extend(skeleton.rest_local.iter().map(|t| t.translation));
        }
        let animated_translation = (0..n).map(|j| skeleton.parents[j].is_none()).collect();
        Clip {
            name: name.to_string(),
            fps,
            joint_count: n,
            rotations,
            translations,
            animated_translation,
        }
    }

    /// This clip (on `from`) moved onto `onto`, joints matched by name: a joint `onto` has and
    /// `from` lacks holds its rest transform. For results made by other tools, whose files
    /// hold the same skeleton in another order.
    pub fn by_joint_name(&self, from: &super::Skeleton, onto: &super::Skeleton) -> Clip {
        let frames = self.frame_count();
        let mut out = Clip::rest(onto, frames, self.fps, &self.name);
        let source: Vec<Option<usize>> = onto.names.iter().map(|n| from.find(n)).collect();
        for f in 0..frames {
            let (r, t) = (self.rotations_at(f), self.translations_at(f));
            for (j, s) in source.iter().enumerate() {
                if let Some(s) = *s {
                    out.rotations_at_mut(f)[j] = r[s];
                    out.translations_at_mut(f)[j] = t[s];
                }
            }
        }
        for (j, s) in source.iter().enumerate() {
            if let Some(s) = *s {
                out.animated_translation[j] = self.animated_translation[s];
            }
        }
        out
    }

    /// Check the clip fits a skeleton of `joint_count` joints and holds only finite numbers.
    pub fn validate(&self, joint_count: usize) -> Result<(), ClipError> {
        if self.joint_count != joint_count {
            return Err(ClipError::JointCount {
                clip: self.joint_count,
                skeleton: joint_count,
            });
        }
        if !(self.fps.is_finite() && self.fps > 0.0) {
            return Err(ClipError::FrameRate(self.fps));
        }
        if self.rotations.len() != self.translations.len()
            || !self.rotations.len().is_multiple_of(joint_count.max(1))
            || self.animated_translation.len() != joint_count
        {
            return Err(ClipError::Lengths);
        }
        let frame = |i: usize| i / joint_count.max(1);
        if let Some(i) = self.rotations.iter().position(|q| !q.is_finite()) {
            return Err(ClipError::NonFiniteRotation { frame: frame(i) });
        }
        if let Some(i) = self.translations.iter().position(|t| !t.is_finite()) {
            return Err(ClipError::NonFiniteTranslation { frame: frame(i) });
        }
        Ok(())
    }
}

/// A clip that does not fit its skeleton or holds numbers that are not finite.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum ClipError {
    #[error("clip has {clip} joints, skeleton has {skeleton}")]
    JointCount { clip: usize, skeleton: usize },
    #[error("clip frame rate {0} is not positive")]
    FrameRate(f32),
    #[error("clip arrays have inconsistent lengths")]
    Lengths,
    #[error("non-finite rotation at frame {frame}")]
    NonFiniteRotation { frame: usize },
    #[error("non-finite translation at frame {frame}")]
    NonFiniteTranslation { frame: usize },
}
