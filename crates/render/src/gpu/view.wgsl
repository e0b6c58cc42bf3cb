// Shared by every pipeline of the scene renderer: the view uniform (group 0) and sRGB helpers.
// World space is metres, Y up; clip depth runs 0 (near) to 1 (far).

struct View {
    view_proj: mat4x4<f32>,
    // xyz: eye (world); w: 1 for perspective, 0 for orthographic.
    eye: vec4<f32>,
    // xyz: unit view direction (eye towards target).
    forward: vec4<f32>,
    // xyz: unit direction towards the headlight; w: its weight.
    head: vec4<f32>,
    // xyz: unit direction towards the key light; w: its weight.
    key: vec4<f32>,
    // x, y: target size in pixels; z: ambient light.
    viewport: vec4<f32>,
    // x, z: grid centre (world); y: spacing; w: half the grid's side (metres).
    grid: vec4<f32>,
    // rgb: grid colour (sRGB-encoded 0..1); a: its opacity.
    grid_color: vec4<f32>,
    // rgb: background at the top and the bottom row (sRGB-encoded 0..1).
    background_top: vec4<f32>,
    background_bottom: vec4<f32>,
};

@group(0) @binding(0) var<uniform> view: View;

fn srgb_to_linear(c: vec3<f32>) -> vec3<f32> {
    let lo = c / 12.92;
    let hi = pow((c + 0.055) / 1.055, vec3<f32>(2.4));
    return select(hi, lo, c <= vec3<f32>(0.04045));
}

fn linear_to_srgb(c: vec3<f32>) -> vec3<f32> {
    let lo = c * 12.92;
    let hi = 1.055 * pow(c, vec3<f32>(1.0 / 2.4)) - 0.055;
    return select(hi, lo, c <= vec3<f32>(0.0031308));
}
