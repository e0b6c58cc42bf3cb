//! Why the GPU renderer cannot draw, or cannot hand a picture back.

/// A wgpu failure, in words a user can act on.
#[derive(Debug, thiserror::Error)]
pub enum GpuError {
    /// No adapter can read storage buffers in vertex shaders (GPU skinning needs it).
    #[error("no wgpu adapter with vertex storage buffers (backends {backends})")]
    NoAdapter { backends: String },
    /// An adapter exists but will not give a device.
    #[error("cannot open {adapter} ({backend}): {message}")]
    NoDevice {
        adapter: String,
        backend: String,
        message: String,
    },
    /// The editor's adapter lacks what the renderer needs.
    #[error("the graphics adapter ({adapter}) has no storage buffers in vertex shaders: the 3D views are off")]
    NoVertexStorage { adapter: String },
    /// Copying a rendered picture back to the CPU failed.
    #[error("reading the view back: {0}")]
    Readback(String),
}
