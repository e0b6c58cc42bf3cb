// Line segments as screen-space quads, one instance per segment: `width` pixels wide, with
// square caps reaching `width / 2` past each end; a segment with a == b is a square point.
// Clipped against the near plane (clip z = 0) before expanding.

struct LineIn {
    @location(0) a: vec3<f32>,
    @location(1) width: f32,
    @location(2) b: vec3<f32>,
    // sRGB-encoded RGBA8 as 0..1.
    @location(3) color: vec4<f32>,
};

struct LineOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) color: vec4<f32>,
};

@vertex
fn vs_main(@builtin(vertex_index) corner: u32, l: LineIn) -> LineOut {
    var out: LineOut;
    out.color = vec4<f32>(srgb_to_linear(l.color.rgb), l.color.a);
    var ca = view.view_proj * vec4<f32>(l.a, 1.0);
    var cb = view.view_proj * vec4<f32>(l.b, 1.0);
    if ca.z < 0.0 && cb.z < 0.0 {
        // Wholly behind the near plane: a point outside the clip volume.
        out.clip = vec4<f32>(2.0, 2.0, 2.0, 1.0);
        return out;
    }
    if ca.z < 0.0 {
        ca = mix(ca, cb, ca.z / (ca.z - cb.z));
    } else if cb.z < 0.0 {
        cb = mix(cb, ca, cb.z / (cb.z - ca.z));
    }
    let half_px = 0.5 * view.viewport.xy;
    let d = cb.xy / cb.w * half_px - ca.xy / ca.w * half_px;
    var dir = vec2<f32>(1.0, 0.0);
    if dot(d, d) > 1e-8 {
        dir = normalize(d);
    }
    let side_dir = vec2<f32>(-dir.y, dir.x);
    // Quad corners as (end, side): two triangles.
    var ends = array<f32, 6>(0.0, 1.0, 1.0, 0.0, 1.0, 0.0);
    var sides = array<f32, 6>(-1.0, -1.0, 1.0, -1.0, 1.0, 1.0);
    let end = ends[corner];
    let c = select(ca, cb, end > 0.5);
    let offset_px = (dir * (end * 2.0 - 1.0) + side_dir * sides[corner]) * 0.5 * max(l.width, 1.0);
    out.clip = c + vec4<f32>(offset_px / half_px * c.w, 0.0, 0.0);
    return out;
}

@fragment
fn fs_main(f: LineOut) -> @location(0) vec4<f32> {
    return f.color;
}
