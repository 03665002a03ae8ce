// Knot dots and text labels: instanced quads in pixel space, anti-aliased.
//
// A dot is a disc whose coverage falls from 1 to 0 over one pixel at its rim; a label is a
// rectangle of the coverage atlas that src/render/text.rs rasterised on the CPU, tinted with its colour.

// Twin of `Dot` in src/render/records.rs.
struct Dot {
    centre: vec2<f32>,
    radius: f32,
    _pad: f32,
    colour: vec4<f32>,
}

// Twin of `Glyphs` in src/render/records.rs: one label's rectangle on the canvas and in the atlas.
struct Glyphs {
    rect: vec4<f32>,  // x0, y0, x1, y1 in pixels
    uv: vec4<f32>,    // u0, v0, u1, v1 in the atlas
    colour: vec4<f32>,
}

@group(0) @binding(1) var<storage, read> dots: array<Dot>;
@group(0) @binding(2) var<storage, read> labels: array<Glyphs>;
@group(0) @binding(3) var atlas: texture_2d<f32>;
@group(0) @binding(4) var atlas_sampler: sampler;

fn to_clip(p: vec2<f32>) -> vec4<f32> {
    return vec4<f32>(p.x / canvas.size.x * 2.0 - 1.0, 1.0 - p.y / canvas.size.y * 2.0, 0.0, 1.0);
}

// Corner `i` of a quad drawn as two triangles, in [0, 1]².
fn corner(i: u32) -> vec2<f32> {
    var xs = array<f32, 6>(0.0, 1.0, 0.0, 0.0, 1.0, 1.0);
    var ys = array<f32, 6>(0.0, 0.0, 1.0, 1.0, 0.0, 1.0);
    return vec2<f32>(xs[i], ys[i]);
}

struct DotOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) offset: vec2<f32>,  // from the centre, pixels
    @location(1) @interpolate(flat) radius: f32,
    @location(2) @interpolate(flat) colour: vec4<f32>,
}

@vertex
fn vs_dot(@builtin(vertex_index) i: u32, @builtin(instance_index) n: u32) -> DotOut {
    let d = dots[n];
    let half = d.radius + 1.5;
    let offset = (corner(i) * 2.0 - 1.0) * half;
    var out: DotOut;
    out.clip = to_clip(d.centre + offset);
    out.offset = offset;
    out.radius = d.radius;
    out.colour = d.colour;
    return out;
}

@fragment
fn fs_dot(in: DotOut) -> @location(0) vec4<f32> {
    let coverage = clamp(in.radius + 0.5 - length(in.offset), 0.0, 1.0);
    let alpha = in.colour.a * coverage;
    return vec4<f32>(in.colour.rgb * alpha, alpha);
}

struct TextOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) uv: vec2<f32>,
    @location(1) @interpolate(flat) colour: vec4<f32>,
}

@vertex
fn vs_text(@builtin(vertex_index) i: u32, @builtin(instance_index) n: u32) -> TextOut {
    let g = labels[n];
    let c = corner(i);
    var out: TextOut;
    out.clip = to_clip(mix(g.rect.xy, g.rect.zw, c));
    out.uv = mix(g.uv.xy, g.uv.zw, c);
    out.colour = g.colour;
    return out;
}

@fragment
fn fs_text(in: TextOut) -> @location(0) vec4<f32> {
    let alpha = in.colour.a * textureSample(atlas, atlas_sampler, in.uv).r;
    return vec4<f32>(in.colour.rgb * alpha, alpha);
}
