//! Which overlays the 3D views draw; each is a toggle in the View menu and the side panel.

use serde::{Deserialize, Serialize};

/// How the skin is drawn.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum MeshStyle {
    Solid,
    SeeThrough,
    Hidden,
}

/// Which sensor rays to draw.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum RayFilter {
    All,
    /// Only the rays of the selected bone.
    SelectedBone,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Overlays {
    pub mesh: MeshStyle,
    pub skeleton: bool,
    pub sensors: bool,
    pub rays: bool,
    pub ray_filter: RayFilter,
    /// The pairs of the sensor under the pointer, with their distances.
    pub pairs: bool,
    /// Per-vertex contact strength from the DMI field.
    pub heatmap: bool,
    /// Penetrating arm vertices in red.
    pub penetration: bool,
    pub grid: bool,
    /// The camera follows the body's hips over the ground (for motions that travel).
    pub follow: bool,
}

impl Default for Overlays {
    fn default() -> Self {
        Overlays {
            mesh: MeshStyle::Solid,
            skeleton: false,
            sensors: false,
            rays: false,
            ray_filter: RayFilter::All,
            pairs: true,
            heatmap: true,
            penetration: true,
            grid: true,
            follow: false,
        }
    }
}
