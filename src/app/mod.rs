//! The interactive visualizer (winit + egui + egui-wgpu): wires the simulation core and the
//! renderer together; neither knows of it.
