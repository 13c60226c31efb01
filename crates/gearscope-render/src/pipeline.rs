//! Shared render-pipeline construction (one place for blend, MSAA and depth settings).

use super::PassFormat;

pub(crate) struct PipelineSpec<'a> {
    pub label: &'static str,
    pub shader: &'a wgpu::ShaderModule,
    pub bind_group_layout: &'a wgpu::BindGroupLayout,
    pub buffers: &'a [Option<wgpu::VertexBufferLayout<'a>>],
    pub topology: wgpu::PrimitiveTopology,
    /// Depth-tested 3-D geometry; false for 2-D layers drawn in painter's order.
    pub depth_test: bool,
    pub depth_write: bool,
    /// Premultiplied-alpha blending; false for opaque geometry (cheaper per sample).
    pub blend: bool,
}

pub(crate) fn shader(device: &wgpu::Device, label: &str, wgsl: &'static str) -> wgpu::ShaderModule {
    device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some(label),
        source: wgpu::ShaderSource::Wgsl(wgsl.into()),
    })
}

/// Builds a pipeline with entry points `vs_main`/`fs_main`, premultiplied-alpha blending and
/// the MSAA/depth configuration of `format`. No culling: 2-D quads may be mirrored and the
/// waterfall surface is seen from both sides.
pub(crate) fn build(
    device: &wgpu::Device,
    format: PassFormat,
    spec: &PipelineSpec<'_>,
) -> wgpu::RenderPipeline {
    let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
        label: Some(spec.label),
        bind_group_layouts: &[Some(spec.bind_group_layout)],
        immediate_size: 0,
    });
    device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
        label: Some(spec.label),
        layout: Some(&layout),
        vertex: wgpu::VertexState {
            module: spec.shader,
            entry_point: Some("vs_main"),
            compilation_options: Default::default(),
            buffers: spec.buffers,
        },
        primitive: wgpu::PrimitiveState {
            topology: spec.topology,
            ..Default::default()
        },
        depth_stencil: format.depth_state(spec.depth_test, spec.depth_write),
        multisample: format.multisample(),
        fragment: Some(wgpu::FragmentState {
            module: spec.shader,
            entry_point: Some("fs_main"),
            compilation_options: Default::default(),
            targets: &[Some(wgpu::ColorTargetState {
                format: format.color,
                blend: spec
                    .blend
                    .then_some(wgpu::BlendState::PREMULTIPLIED_ALPHA_BLENDING),
                write_mask: wgpu::ColorWrites::ALL,
            })],
        }),
        multiview_mask: None,
        cache: None,
    })
}
