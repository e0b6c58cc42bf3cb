//! What can go wrong in the editor. The core's errors arrive typed and stay typed up to the
//! status line, which shows them; the editor adds the few of its own.

use std::path::PathBuf;
use tangent_core::io::FileError;
use tangent_core::retarget::problem::ProblemError;
use tangent_core::retarget::scene::SceneError;
use tangent_render::gpu::GpuError;

/// An error the editor shows (or, for [`EditorError::NoWindow`], the command prints).
#[derive(Debug, thiserror::Error)]
pub enum EditorError {
    #[error(
        "cannot open the editor window: {0}. The editor needs a display and a Vulkan, Metal or DX12 device (on Linux without a GPU: `apt-get install mesa-vulkan-drivers`); `tangent demo` and the other commands run without one"
    )]
    NoWindow(String),
    /// A session, preset, bone map or export could not be read or written.
    #[error(transparent)]
    File(#[from] FileError),
    /// The scene's files did not make a scene.
    #[error(transparent)]
    Scene(#[from] SceneError),
    /// The scene gives the solver nothing to solve.
    #[error(transparent)]
    Problem(#[from] ProblemError),
    /// The 3D views cannot draw.
    #[error(transparent)]
    Gpu(#[from] GpuError),
    #[error("no wgpu device: the 3D views are off (start with the wgpu renderer)")]
    NoWgpu,
    #[error(
        "{}: not a file Tangent opens (bodies: .glb/.gltf, motions: .bvh or .glb, sessions: .ron)",
        path.display()
    )]
    NotOpenable { path: PathBuf },
    #[error("open at most three glTF files at once: source body, [motion,] target body")]
    TooManyBodies,
    #[error("nothing to export: no scene is open")]
    NothingToExport,
    #[error("the file dialog could not open")]
    NoDialog,
    /// Background work whose thread ended without a result (it panicked).
    #[error("{what} stopped unexpectedly (a bug: please report it)")]
    Lost { what: String },
}
