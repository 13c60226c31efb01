//! The instanced layers (2-D lines, 2-D points, 3-D lines): a pipeline that draws one quad (a
//! 4-vertex triangle strip) per instance read from a growing buffer, and for the 2-D layers
//! the plot uniform beside it. One place for the setup that the line, point and surface
//! renderers share.

use std::marker::PhantomData;

use super::gpu_buffer::{GrowBuffer, UniformBlock};
use super::pipeline::{self, PipelineSpec};
use super::{PassFormat, PlotUniform, PlotView};

/// A pipeline drawing one quad per instance of `I` (vertex buffer 0, read with `attributes`),
/// blended; depth-tested against the pass's depth (never writing it) when `depth_test`.
pub(crate) fn quad_pipeline<I>(
    device: &wgpu::Device,
    format: PassFormat,
    label: &'static str,
    shader: &wgpu::ShaderModule,
    bind_group_layout: &wgpu::BindGroupLayout,
    attributes: &[wgpu::VertexAttribute],
    depth_test: bool,
) -> wgpu::RenderPipeline {
    pipeline::build(
        device,
        format,
        &PipelineSpec {
            label,
            shader,
            bind_group_layout,
            buffers: &[Some(wgpu::VertexBufferLayout {
                array_stride: std::mem::size_of::<I>() as u64,
                step_mode: wgpu::VertexStepMode::Instance,
                attributes,
            })],
            topology: wgpu::PrimitiveTopology::TriangleStrip,
            depth_test,
            depth_write: false,
            blend: true,
        },
    )
}

/// Records the draw of the first `count` instances of `I` in `instances` with `pipeline`
/// (binding `bind_group` to group 0 first, when given): one quad each.
pub(crate) fn draw_quads<I>(
    pass: &mut wgpu::RenderPass<'_>,
    pipeline: &wgpu::RenderPipeline,
    bind_group: Option<&wgpu::BindGroup>,
    instances: &GrowBuffer,
    count: u32,
) {
    pass.set_pipeline(pipeline);
    if let Some(bind_group) = bind_group {
        pass.set_bind_group(0, bind_group, &[]);
    }
    let bytes = u64::from(count) * std::mem::size_of::<I>() as u64;
    pass.set_vertex_buffer(0, instances.slice(bytes));
    pass.draw(0..4, 0..count);
}

/// A 2-D instanced layer in plot data coordinates: its quad pipeline, the plot uniform
/// (group 0, see [`PlotUniform`]) and the buffer of instances of `I`.
pub(crate) struct PlotLayer<I> {
    pipeline: wgpu::RenderPipeline,
    uniform: UniformBlock,
    pub instances: GrowBuffer,
    _instance: PhantomData<I>,
}

impl<I> PlotLayer<I> {
    /// The layer of the shader `wgsl`, all named after `name` (pipeline `name`, shader
    /// "`name`.wgsl", "`name` uniform layout", "`name` uniform"); its instance buffer is
    /// `instances_label`, of `usage`.
    pub fn new(
        device: &wgpu::Device,
        format: PassFormat,
        name: &'static str,
        wgsl: &'static str,
        attributes: &[wgpu::VertexAttribute],
        instances_label: &'static str,
        usage: wgpu::BufferUsages,
    ) -> Self {
        let layout = UniformBlock::layout(device, &format!("{name} uniform layout"));
        let shader = pipeline::shader(device, &format!("{name}.wgsl"), wgsl);
        let pipeline =
            quad_pipeline::<I>(device, format, name, &shader, &layout, attributes, false);
        Self {
            pipeline,
            uniform: UniformBlock::new(
                device,
                &layout,
                &format!("{name} uniform"),
                std::mem::size_of::<PlotUniform>() as u64,
            ),
            instances: GrowBuffer::new(device, instances_label, usage),
            _instance: PhantomData,
        }
    }

    /// Uploads the data → viewport map of `view` and returns it.
    pub fn write_view(&self, queue: &wgpu::Queue, view: &PlotView) -> PlotUniform {
        let uniform = PlotUniform::from_view(view);
        queue.write_buffer(&self.uniform.buffer, 0, bytemuck::bytes_of(&uniform));
        uniform
    }

    /// Records the draw of the first `count` instances (the caller has applied the viewport).
    pub fn paint(&self, pass: &mut wgpu::RenderPass<'_>, count: u32) {
        draw_quads::<I>(
            pass,
            &self.pipeline,
            Some(&self.uniform.bind_group),
            &self.instances,
            count,
        );
    }
}
