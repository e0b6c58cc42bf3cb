// A vertical background gradient over the whole target (one triangle), interpolated on
// sRGB-encoded colour like render::raster.

struct BackgroundOut {
    @builtin(position) clip: vec4<f32>,
    // 0 at the top row, 1 at the bottom.
    @location(0) t: f32,
};

@vertex
fn vs_main(@builtin(vertex_index) corner: u32) -> BackgroundOut {
    let uv = vec2<f32>(f32((corner << 1u) & 2u), f32(corner & 2u));
    var out: BackgroundOut;
    out.clip = vec4<f32>(uv.x * 2.0 - 1.0, 1.0 - uv.y * 2.0, 1.0, 1.0);
    out.t = uv.y;
    return out;
}

@fragment
fn fs_main(f: BackgroundOut) -> @location(0) vec4<f32> {
    let c = mix(view.background_top.rgb, view.background_bottom.rgb, clamp(f.t, 0.0, 1.0));
    return vec4<f32>(srgb_to_linear(c), 1.0);
}
