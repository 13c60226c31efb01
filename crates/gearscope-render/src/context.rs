//! Instance, adapter, device and queue.

use super::RenderError;

/// The GPU objects every renderer needs. Prefers a hardware adapter and falls back to a
/// software one (lavapipe/llvmpipe), so figures render on machines without a GPU.
pub struct GpuContext {
    pub instance: wgpu::Instance,
    pub adapter: wgpu::Adapter,
    pub device: wgpu::Device,
    pub queue: wgpu::Queue,
}

impl GpuContext {
    /// Headless context (offscreen rendering). Honours `WGPU_BACKEND` (e.g. `gl`, `vulkan`)
    /// and the other `WGPU_*` instance variables.
    pub fn new_headless() -> Result<Self, RenderError> {
        let instance =
            wgpu::Instance::new(wgpu::InstanceDescriptor::new_without_display_handle_from_env());
        pollster::block_on(Self::from_instance(instance, None))
    }

    /// Context on a given instance; pass the window's surface so that the adapter can
    /// present to it (a GL window needs an instance created with the display handle).
    pub async fn from_instance(
        instance: wgpu::Instance,
        compatible_surface: Option<&wgpu::Surface<'_>>,
    ) -> Result<Self, RenderError> {
        let adapter = Self::pick_adapter(&instance, compatible_surface).await?;
        let info = adapter.get_info();
        // The adapter's own limits: large point clouds need big buffers, and a software
        // adapter may offer less than the WebGPU defaults (GL), so ask for what it has.
        let desc = wgpu::DeviceDescriptor {
            label: Some("gearscope"),
            required_features: wgpu::Features::empty(),
            required_limits: adapter.limits(),
            ..Default::default()
        };
        let (device, queue) =
            adapter
                .request_device(&desc)
                .await
                .map_err(|source| RenderError::RequestDevice {
                    adapter: format!("{} ({:?})", info.name, info.backend),
                    source,
                })?;
        Ok(Self {
            instance,
            adapter,
            device,
            queue,
        })
    }

    async fn pick_adapter(
        instance: &wgpu::Instance,
        compatible_surface: Option<&wgpu::Surface<'_>>,
    ) -> Result<wgpu::Adapter, RenderError> {
        // 1. Best adapter by power preference (a hardware GPU when present; wgpu also
        //    returns a Cpu-type adapter here when it is the only one).
        let mut opts = wgpu::RequestAdapterOptions {
            power_preference: wgpu::PowerPreference::HighPerformance,
            force_fallback_adapter: false,
            compatible_surface,
            apply_limit_buckets: false,
        };
        if let Ok(a) = instance.request_adapter(&opts).await {
            return Ok(a);
        }
        // 2. Explicit software fallback.
        opts.force_fallback_adapter = true;
        if let Ok(a) = instance.request_adapter(&opts).await {
            return Ok(a);
        }
        // 3. Anything enumerable at all (e.g. an adapter wgpu did not rank).
        let backends = wgpu::Backends::all().with_env();
        let mut all = instance.enumerate_adapters(backends).await;
        if let Some(surface) = compatible_surface {
            all.retain(|a| a.is_surface_supported(surface));
        }
        all.sort_by_key(|a| match a.get_info().device_type {
            wgpu::DeviceType::DiscreteGpu => 0,
            wgpu::DeviceType::IntegratedGpu => 1,
            wgpu::DeviceType::VirtualGpu => 2,
            wgpu::DeviceType::Cpu => 3,
            wgpu::DeviceType::Other => 4,
        });
        all.into_iter()
            .next()
            .ok_or_else(|| RenderError::NoAdapter {
                tried: format!("{backends:?}"),
            })
    }

    /// One line for figure metadata, e.g. `llvmpipe (LLVM 15.0.6, 256 bits) [Vulkan, Cpu,
    /// driver llvmpipe Mesa 22.3.6]`.
    pub fn adapter_info(&self) -> String {
        let i = self.adapter.get_info();
        let driver = [i.driver.as_str(), i.driver_info.as_str()]
            .iter()
            .filter(|s| !s.is_empty())
            .copied()
            .collect::<Vec<_>>()
            .join(" ");
        if driver.is_empty() {
            format!("{} [{:?}, {:?}]", i.name, i.backend, i.device_type)
        } else {
            format!(
                "{} [{:?}, {:?}, driver {}]",
                i.name, i.backend, i.device_type, driver
            )
        }
    }

    /// Whether this is a software (CPU) adapter: callers may lower the sample count or the
    /// point budget there.
    pub fn is_software(&self) -> bool {
        self.adapter.get_info().device_type == wgpu::DeviceType::Cpu
    }

    /// MSAA samples worth their cost here: 4 on a GPU; 1 on a software adapter, which shades
    /// every sample (on lavapipe 4× MSAA roughly doubles the frame time) while
    /// lines, points, gear outlines and text are anti-aliased analytically anyway; only the
    /// waterfall's silhouette and filled-polygon edges without outline get jaggier.
    pub fn recommended_sample_count(&self) -> u32 {
        if self.is_software() {
            1
        } else {
            4
        }
    }

    /// The largest MSAA sample count ≤ `wanted` that both `color` and the depth format
    /// support as render attachments on this adapter.
    pub fn supported_sample_count(
        &self,
        color: wgpu::TextureFormat,
        depth: Option<wgpu::TextureFormat>,
        wanted: u32,
    ) -> u32 {
        let ok = |n: u32| {
            let c = self
                .adapter
                .get_texture_format_features(color)
                .flags
                .sample_count_supported(n);
            let d = depth.is_none_or(|d| {
                self.adapter
                    .get_texture_format_features(d)
                    .flags
                    .sample_count_supported(n)
            });
            c && d
        };
        [16, 8, 4, 2]
            .into_iter()
            .find(|&n| n <= wanted && ok(n))
            .unwrap_or(1)
    }
}
