//! The wgpu device and queue the renderer draws with: created headless (CLI, tests) or taken
//! from the editor's window (eframe's `RenderState`).

/// A wgpu device and its queue, plus the adapter's name for messages.
pub struct GpuContext {
    pub device: wgpu::Device,
    pub queue: wgpu::Queue,
    /// The adapter's name as the driver reports it (e.g. "llvmpipe (LLVM 19.1.7, 256 bits)").
    pub adapter_name: String,
    /// Samples per pixel of the [`super::ViewTarget`]s and [`super::SceneRenderer`]s made from
    /// here: 4 (MSAA, resolved into the shown texture) or 1. Set it before making them.
    pub msaa_samples: u32,
}

impl GpuContext {
    /// Headless: no surface. Prefers a CPU (software) adapter such as lavapipe, because its
    /// pictures do not depend on the machine's GPU; falls back to any other adapter that can
    /// read storage buffers in vertex shaders (GPU skinning needs it). `Err` says why there is
    /// none. Backends come from `WGPU_BACKEND` when it is set (default: Vulkan, Metal, DX12).
    pub fn headless() -> Result<GpuContext, super::GpuError> {
        let mut desc = wgpu::InstanceDescriptor::new_without_display_handle_from_env();
        desc.backends = wgpu::Backends::from_env().unwrap_or(wgpu::Backends::PRIMARY);
        let backends = desc.backends;
        let instance = wgpu::Instance::new(desc);
        let mut adapters: Vec<wgpu::Adapter> =
            pollster::block_on(instance.enumerate_adapters(backends))
                .into_iter()
                .filter(|a| {
                    a.get_downlevel_capabilities()
                        .flags
                        .contains(wgpu::DownlevelFlags::VERTEX_STORAGE)
                })
                .collect();
        if adapters.is_empty() {
            return Err(super::GpuError::NoAdapter {
                backends: format!("{backends:?}"),
            });
        }
        adapters.sort_by_key(|a| match a.get_info().device_type {
            wgpu::DeviceType::Cpu => 0,
            wgpu::DeviceType::DiscreteGpu => 1,
            wgpu::DeviceType::IntegratedGpu => 2,
            _ => 3,
        });
        let adapter = adapters.swap_remove(0);
        let info = adapter.get_info();
        let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
            label: Some("tangent headless device"),
            required_limits: wgpu::Limits::default(),
            ..Default::default()
        }))
        .map_err(|e| super::GpuError::NoDevice {
            adapter: info.name.clone(),
            backend: format!("{:?}", info.backend),
            message: e.to_string(),
        })?;
        // Pictures are few: antialias them even on a software rasteriser.
        Ok(GpuContext::new(device, queue, info.name).with_msaa_samples(4))
    }

    /// From an existing device and queue (the editor passes eframe's
    /// `RenderState::device`, `queue` and `adapter.get_info().name`). Draws with 4× MSAA,
    /// except on a software rasteriser recognised by its name (lavapipe's "llvmpipe",
    /// SwiftShader, WARP), where MSAA about doubles the frame time and 1 sample is used.
    pub fn new(device: wgpu::Device, queue: wgpu::Queue, adapter_name: String) -> GpuContext {
        let software = [
            "llvmpipe",
            "softpipe",
            "swiftshader",
            "warp",
            "basic render",
        ]
        .iter()
        .any(|s| adapter_name.to_lowercase().contains(s));
        GpuContext {
            device,
            queue,
            adapter_name,
            msaa_samples: if software { 1 } else { 4 },
        }
    }

    /// The same context drawing with `samples` per pixel (4 for MSAA, anything else: 1).
    pub fn with_msaa_samples(mut self, samples: u32) -> GpuContext {
        self.msaa_samples = if samples == 4 { 4 } else { 1 };
        self
    }
}
