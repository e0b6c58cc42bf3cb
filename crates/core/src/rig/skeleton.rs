//! The skeleton: joints in topological order with their rest transforms.

use super::transform::Transform;
use glam::{Affine3A, Vec3};
use serde::{Deserialize, Serialize};

/// Joints of a character. Parents come before children (`parents[j] < j`).
/// All transforms are in metres, Y up, after import.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Skeleton {
    /// Joint names; unnamed joints get `joint_<node index>` on import.
    pub names: Vec<String>,
    /// Parent joint of each joint; `None` for a root.
    pub parents: Vec<Option<usize>>,
    /// Rest transform of each joint relative to its parent (for a root: relative to the world,
    /// with every node above it in the file baked in).
    pub rest_local: Vec<Transform>,
    /// Inverse bind matrices: world (bind space of the meshes) to joint space at rest.
    pub inverse_bind: Vec<Affine3A>,
    /// Global rest transform of each joint (joint space to world), derived from `rest_local`.
    pub global_rest: Vec<Affine3A>,
    /// The file's own bone map, where it has one (a VRM's humanoid): taken instead of
    /// detecting one (`BoneMap::detect`).
    #[serde(default)]
    pub humanoid: Option<super::BoneMap>,
}

impl Skeleton {
    /// Build a skeleton from names, parents and rest locals; computes `global_rest` and sets the
    /// inverse bind matrices to the inverse of it (meshes bound in the rest pose).
    pub fn new(
        names: Vec<String>,
        parents: Vec<Option<usize>>,
        rest_local: Vec<Transform>,
    ) -> Self {
        let mut s = Skeleton {
            inverse_bind: vec![Affine3A::IDENTITY; names.len()],
            global_rest: vec![Affine3A::IDENTITY; names.len()],
            names,
            parents,
            rest_local,
            humanoid: None,
        };
        s.update_global_rest();
        s.inverse_bind = s.global_rest.iter().map(|g| g.inverse()).collect();
        s
    }

    pub fn len(&self) -> usize {
        self.names.len()
    }

    pub fn is_empty(&self) -> bool {
        self.names.is_empty()
    }

    /// Recompute `global_rest` from `rest_local`.
    pub fn update_global_rest(&mut self) {
        for j in 0..self.names.len() {
            let local = self.rest_local[j].to_affine();
            self.global_rest[j] = match self.parents[j] {
                Some(p) => self.global_rest[p] * local,
                None => local,
            };
        }
    }

    /// Index of the joint called `name`.
    pub fn find(&self, name: &str) -> Option<usize> {
        self.names.iter().position(|n| n == name)
    }

    /// Children of joint `j`, in index order.
    pub fn children(&self, j: usize) -> impl Iterator<Item = usize> + '_ {
        self.parents
            .iter()
            .enumerate()
            .filter(move |(_, p)| **p == Some(j))
            .map(|(c, _)| c)
    }

    /// World position of joint `j` at rest (metres).
    pub fn rest_position(&self, j: usize) -> Vec3 {
        self.global_rest[j].translation.into()
    }

    /// True when `a` is `b` or an ancestor of `b`.
    pub fn is_ancestor_or_self(&self, a: usize, b: usize) -> bool {
        let mut cur = Some(b);
        while let Some(c) = cur {
            if c == a {
                return true;
            }
            cur = self.parents[c];
        }
        false
    }

    /// Check the invariants every importer must uphold.
    pub fn validate(&self) -> Result<(), SkeletonError> {
        let n = self.names.len();
        if self.parents.len() != n
            || self.rest_local.len() != n
            || self.inverse_bind.len() != n
            || self.global_rest.len() != n
        {
            return Err(SkeletonError::Lengths);
        }
        for (j, p) in self.parents.iter().enumerate() {
            if let Some(p) = *p {
                if p >= j {
                    return Err(SkeletonError::NotTopological {
                        joint: j,
                        parent: p,
                    });
                }
            }
        }
        for (j, t) in self.rest_local.iter().enumerate() {
            if !(t.translation.is_finite() && t.rotation.is_finite() && t.scale.is_finite()) {
                return Err(SkeletonError::NonFiniteRest {
                    joint: self.names[j].clone(),
                });
            }
        }
        Ok(())
    }
}

/// A skeleton that breaks the invariants [`Skeleton::validate`] checks.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum SkeletonError {
    #[error("the skeleton's arrays have different lengths")]
    Lengths,
    #[error("joint {joint} has parent {parent}, not in topological order")]
    NotTopological { joint: usize, parent: usize },
    #[error("joint '{joint}' has a non-finite rest transform")]
    NonFiniteRest { joint: String },
}
