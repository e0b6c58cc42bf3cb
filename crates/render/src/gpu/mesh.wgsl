// Skinned meshes: linear blend skinning in the vertex shader (8 influences), two-sided Lambert
// with a headlight and a key light over ambient, shaded on sRGB-encoded colour like
// render::raster so the pictures match.

struct Draw {
    // xyz: world offset added to every skinned vertex (metres).
    offset: vec4<f32>,
    // rgb: base colour (linear); a: opacity.
    color: vec4<f32>,
    // x: 1 to use the per-vertex colours; y: 1 when the mesh is skinned.
    flags: vec4<u32>,
};

@group(1) @binding(0) var<uniform> draw: Draw;
// Skinning matrices (bind-pose world to posed world), one per joint.
@group(2) @binding(0) var<storage, read> skin: array<mat4x4<f32>>;

struct VertexIn {
    @location(0) position: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) joints0: vec4<u32>,
    @location(3) joints1: vec4<u32>,
    @location(4) weights0: vec4<f32>,
    @location(5) weights1: vec4<f32>,
    // sRGB-encoded RGBA8 as 0..1.
    @location(6) color: vec4<f32>,
};

struct VertexOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) world: vec3<f32>,
    @location(1) normal: vec3<f32>,
    // sRGB-encoded albedo.
    @location(2) albedo: vec3<f32>,
};

fn blend4(j: vec4<u32>, w: vec4<f32>) -> mat4x4<f32> {
    let n = arrayLength(&skin) - 1u;
    let k = min(j, vec4<u32>(n));
    return skin[k.x] * w.x + skin[k.y] * w.y + skin[k.z] * w.z + skin[k.w] * w.w;
}

@vertex
fn vs_main(v: VertexIn) -> VertexOut {
    var m = mat4x4<f32>(
        vec4<f32>(1.0, 0.0, 0.0, 0.0),
        vec4<f32>(0.0, 1.0, 0.0, 0.0),
        vec4<f32>(0.0, 0.0, 1.0, 0.0),
        vec4<f32>(0.0, 0.0, 0.0, 1.0),
    );
    if draw.flags.y != 0u {
        m = blend4(v.joints0, v.weights0) + blend4(v.joints1, v.weights1);
    }
    let world = (m * vec4<f32>(v.position, 1.0)).xyz + draw.offset.xyz;
    var out: VertexOut;
    out.clip = view.view_proj * vec4<f32>(world, 1.0);
    out.world = world;
    out.normal = (m * vec4<f32>(v.normal, 0.0)).xyz;
    if draw.flags.x != 0u {
        out.albedo = v.color.rgb;
    } else {
        out.albedo = linear_to_srgb(draw.color.rgb);
    }
    return out;
}

@fragment
fn fs_main(f: VertexOut) -> @location(0) vec4<f32> {
    var to_eye = -view.forward.xyz;
    if view.eye.w > 0.5 {
        to_eye = view.eye.xyz - f.world;
    }
    var n = f.normal;
    if dot(n, n) < 1e-12 {
        n = to_eye;
    }
    n = normalize(n);
    // Two-sided: light the side facing the camera.
    if dot(n, to_eye) < 0.0 {
        n = -n;
    }
    let light = view.viewport.z + view.head.w * max(dot(n, view.head.xyz), 0.0)
        + view.key.w * max(dot(n, view.key.xyz), 0.0);
    let shaded = clamp(f.albedo * light, vec3<f32>(0.0), vec3<f32>(1.0));
    return vec4<f32>(srgb_to_linear(shaded), draw.color.a);
}
