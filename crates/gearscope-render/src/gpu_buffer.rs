//! A GPU buffer that is reused across frames and grows (never shrinks) when data outgrows it.

use super::RenderError;

pub(crate) struct GrowBuffer {
    buffer: wgpu::Buffer,
    capacity_bytes: u64,
    usage: wgpu::BufferUsages,
    label: &'static str,
}

impl GrowBuffer {
    pub fn new(device: &wgpu::Device, label: &'static str, usage: wgpu::BufferUsages) -> Self {
        let usage = usage | wgpu::BufferUsages::COPY_DST;
        let capacity_bytes = 1024;
        let buffer = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some(label),
            size: capacity_bytes,
            usage,
            mapped_at_creation: false,
        });
        Self {
            buffer,
            capacity_bytes,
            usage,
            label,
        }
    }

    /// Makes room for `len_bytes`, reallocating to the next power of two when the buffer is
    /// too small (old contents are lost). Returns true when it reallocated: bind groups that
    /// reference the buffer must then be recreated.
    pub fn reserve(&mut self, device: &wgpu::Device, len_bytes: u64) -> Result<bool, RenderError> {
        if len_bytes <= self.capacity_bytes {
            return Ok(false);
        }
        let max = device.limits().max_buffer_size;
        let max_binding = if self.usage.contains(wgpu::BufferUsages::STORAGE) {
            device.limits().max_storage_buffer_binding_size.min(max)
        } else {
            max
        };
        if len_bytes > max_binding {
            return Err(RenderError::InvalidInput(format!(
                "{}: {len_bytes} bytes exceed the device's largest buffer ({max_binding} bytes)",
                self.label
            )));
        }
        let capacity_bytes = len_bytes.next_power_of_two().min(max_binding);
        self.buffer = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some(self.label),
            size: capacity_bytes,
            usage: self.usage,
            mapped_at_creation: false,
        });
        self.capacity_bytes = capacity_bytes;
        Ok(true)
    }

    /// Uploads `bytes` (a multiple of 4 bytes long) to the start of the buffer, growing it
    /// first if needed; returns whether it reallocated (see [`Self::reserve`]).
    pub fn write(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        bytes: &[u8],
    ) -> Result<bool, RenderError> {
        let reallocated = self.reserve(device, bytes.len() as u64)?;
        if !bytes.is_empty() {
            queue.write_buffer(&self.buffer, 0, bytes);
        }
        Ok(reallocated)
    }

    pub fn buffer(&self) -> &wgpu::Buffer {
        &self.buffer
    }

    /// The first `len_bytes` bytes, for `set_vertex_buffer` / `set_index_buffer`.
    pub fn slice(&self, len_bytes: u64) -> wgpu::BufferSlice<'_> {
        self.buffer.slice(..len_bytes.min(self.capacity_bytes))
    }
}

/// A small uniform buffer with its bind group (group 0, binding 0), visible to both stages.
pub(crate) struct UniformBlock {
    pub buffer: wgpu::Buffer,
    pub bind_group: wgpu::BindGroup,
}

impl UniformBlock {
    pub fn layout(device: &wgpu::Device, label: &str) -> wgpu::BindGroupLayout {
        device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some(label),
            entries: &[wgpu::BindGroupLayoutEntry {
                binding: 0,
                visibility: wgpu::ShaderStages::VERTEX_FRAGMENT,
                ty: wgpu::BindingType::Buffer {
                    ty: wgpu::BufferBindingType::Uniform,
                    has_dynamic_offset: false,
                    min_binding_size: None,
                },
                count: None,
            }],
        })
    }

    pub fn new(
        device: &wgpu::Device,
        layout: &wgpu::BindGroupLayout,
        label: &str,
        size_bytes: u64,
    ) -> Self {
        let buffer = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some(label),
            size: size_bytes,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some(label),
            layout,
            entries: &[wgpu::BindGroupEntry {
                binding: 0,
                resource: buffer.as_entire_binding(),
            }],
        });
        Self { buffer, bind_group }
    }
}
