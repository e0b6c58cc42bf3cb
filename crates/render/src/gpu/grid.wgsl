// The ground grid at y = 0: one quad, lines computed per pixel (about one pixel wide,
// antialiased) and faded towards the edge. Drawn after opaque meshes, depth-tested, blended.

struct GridOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) xz: vec2<f32>,
};

@vertex
fn vs_main(@builtin(vertex_index) corner: u32) -> GridOut {
    var xs = array<f32, 6>(-1.0, 1.0, 1.0, -1.0, 1.0, -1.0);
    var zs = array<f32, 6>(-1.0, -1.0, 1.0, -1.0, 1.0, 1.0);
    let xz = view.grid.xz + vec2<f32>(xs[corner], zs[corner]) * view.grid.w;
    var out: GridOut;
    out.clip = view.view_proj * vec4<f32>(xz.x, 0.0, xz.y, 1.0);
    out.xz = xz;
    return out;
}

@fragment
fn fs_main(f: GridOut) -> @location(0) vec4<f32> {
    let cell = f.xz / view.grid.y;
    let dist = abs(fract(cell - 0.5) - 0.5) / max(fwidth(cell), vec2<f32>(1e-6));
    let line = 1.0 - min(min(dist.x, dist.y), 1.0);
    let r = length(f.xz - view.grid.xz) / view.grid.w;
    let fade = 1.0 - smoothstep(0.6, 1.0, r);
    return vec4<f32>(srgb_to_linear(view.grid_color.rgb), line * fade * view.grid_color.a);
}
