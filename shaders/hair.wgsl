// The perspective hair renderer: a backdrop (background and head), then the ribbons, in one pass
// with a depth buffer (the PNG path's has one sample a pixel; an app's may be multisampled).
//
// `vs_backdrop`/`fs_backdrop` draw one full-screen triangle, shaded per sample: a vertical
// gradient, and the head, a sphere ray-traced where the view ray meets it, writing its depth so
// that the hair behind it is hidden and the hair in front of it is not. In a pass of one sample a
// pixel its silhouette is antialiased analytically (`viewport.z`: the width of the box filter, in
// pixels, 0 in multisampled passes, whose samples make the edge).
//
// `vs_hair`/`fs_hair` draw the ribbons of src/gpu/ribbons/ (their vertex buffer and strip indices).
// Hair is far thinner than a pixel, and a ribbon that thin would break into dots under the samples.
// The vertex shader widens every ribbon to at least `light.w` pixels about its centre and passes
// coverage = true width / drawn width as alpha: the standard trick, so a thin strand stays
// continuous and is as faint as it is thin, one pixel wide with its coverage as its alpha. Nothing
// else antialiases it in the PNG path's single-sample pass, and the picture is measured as close
// to a 16×-supersampled one as 4× multisampling's (docs/BENCHMARKS.md, at a third of the time):
// under 100 000 overlapping strands the coverage is what matters, not their edges. (A box filter
// across the strand, computed from the distance to the centre line, was tried and measured worse:
// its fringe writes depth, and hides the strands drawn after it.) The host draws strands back to
// front, so blending composes them in order; the depth buffer still hides what the head covers,
// and a strand behind one drawn before it.
//
// Shading is Kajiya–Kay, from the tangent alone: diffuse sin(T, L), and two specular lobes
// sin(T', H)^p = sqrt(1 − (T'·H)²)^p about tangents T' shifted along the ribbon's normal
// (Scheuermann's two highlights: a bright one of the light's colour and a broader one tinted by
// the hair). The colour runs from the root to the tip by u (or is the groom's own, `colours`, clamped
// to [0, 1], its opacity scaling the alpha); the style's strands vary a little each; the head
// shadows the light; roots and strands near the scalp are darker, as the hair around them hides
// them from the light.

// Twin of `Frame` in src/hair/records.rs.
struct Frame {
    view_proj: mat4x4<f32>,
    inv_view_proj: mat4x4<f32>,
    eye: vec4<f32>,         // xyz: the eye; w: the world size of a pixel at view depth 1
    light: vec4<f32>,       // xyz: unit direction towards the light; w: narrowest ribbon drawn, pixels
    root: vec4<f32>,        // rgb: the colour at the root; a: the primary highlight's strength
    tip: vec4<f32>,         // rgb: the colour at the tip; a: the secondary highlight's strength
    sky_top: vec4<f32>,     // rgb: the background at the top
    sky_bottom: vec4<f32>,  // rgb: the background at the bottom
    head: vec4<f32>,        // xyz: the head's centre; w: its radius, 0 for none
    skin: vec4<f32>,        // rgb: the head's colour
    viewport: vec4<f32>,    // xy: the target's size in pixels; z: the head's edge filter, pixels (0: none);
                            // w: 1 where the strands have their own colours (`colours`)
}

@group(0) @binding(0) var<uniform> frame: Frame;

// The strands' own colours where the groom has them (`viewport.w` = 1): its colour curves
// tessellated with the strands, one `Vertex` record (value, derivative) per strand vertex, so
// vertex k's colour is `colours[2k]`: linear RGB and opacity, interpolated by the strand's basis
// like its width (a USD stage's displayColor and displayOpacity). Without them, a buffer the
// shader does not read.
@group(0) @binding(1) var<storage, read> colours: array<vec4<f32>>;

// ---------------------------------------------------------------------------------------------
// The backdrop
// ---------------------------------------------------------------------------------------------

@vertex
fn vs_backdrop(@builtin(vertex_index) i: u32) -> @builtin(position) vec4<f32> {
    // One triangle that covers the viewport.
    let x = f32(i32(i & 1u) * 4 - 1);
    let y = f32(i32(i >> 1u) * 4 - 1);
    return vec4<f32>(x, y, 1.0, 1.0);
}

struct BackdropOut {
    @location(0) colour: vec4<f32>,
    @builtin(frag_depth) depth: f32,
}

@fragment
fn fs_backdrop(@builtin(position) pos: vec4<f32>, @builtin(sample_index) sample: u32) -> BackdropOut {
    // `sample_index` makes this run once per sample, at the sample's position: the head's
    // silhouette is antialiased by the multisampling like any triangle's edge.
    let p = pos.xy + vec2<f32>(0.0 * f32(sample));
    let ndc = vec2<f32>(p.x / frame.viewport.x * 2.0 - 1.0, 1.0 - p.y / frame.viewport.y * 2.0);
    let far = frame.inv_view_proj * vec4<f32>(ndc, 1.0, 1.0);
    let dir = normalize(far.xyz / far.w - frame.eye.xyz);
    var out: BackdropOut;
    let g = p.y / frame.viewport.y;
    let sky = mix(frame.sky_top.rgb, frame.sky_bottom.rgb, g);
    out.colour = vec4<f32>(sky, 1.0);
    out.depth = 1.0;
    let r = frame.head.w;
    let oc = frame.eye.xyz - frame.head.xyz;
    let b = dot(oc, dir);
    if (r > 0.0 && b < 0.0) {
        // The ray's closest approach to the centre, and how far along the ray it is.
        let closest = sqrt(max(dot(oc, oc) - b * b, 0.0));
        let band = frame.viewport.z * frame.eye.w * -b;  // the filter's width there, world
        var cover = select(0.0, 1.0, closest < r);
        if (band > 0.0) {
            cover = clamp(0.5 + (r - closest) / band, 0.0, 1.0);
        }
        if (cover > 0.0) {
            // Where the ray meets the sphere, or, just outside it, the silhouette point nearest
            // the ray (shaded as the edge it filters).
            let disc = r * r - closest * closest;
            var hit = frame.head.xyz + r * normalize(oc + -b * dir);
            if (disc > 0.0) {
                hit = frame.eye.xyz + (-b - sqrt(disc)) * dir;
            }
            let c = skin_colour(normalize(hit - frame.head.xyz), -dir);
            out.colour = vec4<f32>(mix(sky, c, cover), 1.0);
            if (cover >= 0.5) {
                let clip = frame.view_proj * vec4<f32>(hit, 1.0);
                out.depth = clip.z / clip.w;
            }
        }
    }
    return out;
}

// ---------------------------------------------------------------------------------------------
// The hair
// ---------------------------------------------------------------------------------------------

// The attributes of `RibbonVertex` in src/gpu/ribbons/mod.rs (its `LAYOUT`).
struct RibbonIn {
    @location(0) position: vec4<f32>,  // the edge; w = u
    @location(1) tangent: vec4<f32>,   // the unit tangent; w = the signed half width
    @location(2) side: vec3<f32>,
    @location(3) strand: u32,
}

struct HairOut {
    @builtin(position) clip: vec4<f32>,
    // The shaded colour times true width / drawn width, premultiplied.
    @location(0) colour: vec4<f32>,
}

@vertex
fn vs_hair(in: RibbonIn, @builtin(vertex_index) index: u32) -> HairOut {
    // Which edge this is comes from the record's parity, not the sign of its half width, which is
    // lost where the width is 0.
    let edge = select(-1.0, 1.0, (index & 1u) == 1u);
    let half = abs(in.tangent.w);
    let centre = in.position.xyz - in.tangent.w * in.side;
    let c = frame.view_proj * vec4<f32>(centre, 1.0);
    let pixel = frame.eye.w * max(c.w, 1e-6);  // a pixel's size at the centre, world
    let drawn = max(half, 0.5 * frame.light.w * pixel);
    let p = centre + edge * drawn * in.side;
    var out: HairOut;
    out.clip = frame.view_proj * vec4<f32>(p, 1.0);
    // Shaded here, per vertex: across the strand (a pixel or two) nothing the shading depends on
    // changes, and along it the vertices are a few pixels apart, so interpolating the colour
    // costs nothing visible and spares every fragment the lighting (and the rasteriser the
    // attributes it would need).
    var alpha = select(1.0, half / drawn, drawn > 0.0);
    // Ribbon records 2k and 2k + 1 are strand vertex k's edges.
    var own = vec4<f32>(-1.0);
    if (frame.viewport.w > 0.5) {
        own = clamp(colours[2u * (index / 2u)], vec4<f32>(0.0), vec4<f32>(1.0));
        alpha *= own.a;
    }
    let colour = shade(p, in.tangent.xyz, in.position.w, in.strand, own.rgb);
    out.colour = vec4<f32>(colour * alpha, alpha);
    return out;
}

// A thin strand's vertex (src/hair/lines.rs): the tessellated vertex itself, and its strand.
struct LineIn {
    @location(0) position: vec4<f32>,  // the centre; w = the width
    @location(1) tangent: vec4<f32>,   // the derivative; w = u
    @location(2) strand: u32,          // its strand's place in the drawing order
}

@vertex
fn vs_hair_line(in: LineIn, @builtin(vertex_index) index: u32) -> HairOut {
    let c = frame.view_proj * vec4<f32>(in.position.xyz, 1.0);
    let pixel = frame.eye.w * max(c.w, 1e-6);  // a pixel's size at the centre, world
    // Where the derivative vanishes (a repeated knot) there is no tangent: any direction.
    let dl = length(in.tangent.xyz);
    let t = select(vec3<f32>(0.0, 1.0, 0.0), in.tangent.xyz / dl, dl > 1e-30);
    // The line covers one pixel per step along its major axis on screen; the strand covers its
    // width in pixels times its screen length per step there (1 to √2): that fraction is the
    // alpha. The screen direction is the tangent's, a pixel's length along it projected.
    let ahead = frame.view_proj * vec4<f32>(in.position.xyz + t * pixel, 1.0);
    let d = (ahead.xy / max(ahead.w, 1e-6) - c.xy / max(c.w, 1e-6)) * frame.viewport.xy;
    let major = max(abs(d.x), abs(d.y));
    let per_step = select(1.0, length(d) / major, major > 0.0);
    var alpha = min(abs(in.position.w) / pixel * per_step, 1.0);
    var own = vec4<f32>(-1.0);
    if (frame.viewport.w > 0.5) {
        // The colours are tessellated vertices too: vertex k's colour is its position.
        own = clamp(colours[2u * index], vec4<f32>(0.0), vec4<f32>(1.0));
        alpha *= own.a;
    }
    var out: HairOut;
    out.clip = c;
    let colour = shade(in.position.xyz, t, in.tangent.w, in.strand, own.rgb);
    out.colour = vec4<f32>(colour * alpha, alpha);
    return out;
}

// Three numbers in [0, 1) from a strand's index (PCG's output permutation).
fn hash3(n: u32) -> vec3<f32> {
    var s = n * 747796405u + 2891336453u;
    var out: vec3<f32>;
    for (var i = 0u; i < 3u; i++) {
        let w = ((s >> ((s >> 28u) + 4u)) ^ s) * 277803737u;
        out[i] = f32((w >> 22u) ^ w) / 4294967296.0;
        s = s * 747796405u + 2891336453u;
    }
    return out;
}

// sin of the angle between unit vectors a and b.
fn sin_between(a: vec3<f32>, b: vec3<f32>) -> f32 {
    let c = dot(a, b);
    return sqrt(max(1.0 - c * c, 0.0));
}

// How much of the light reaches p past the head: 1 in the open, falling softly to 0.2 in its shadow.
fn head_shadow(p: vec3<f32>) -> f32 {
    let r = frame.head.w;
    if (r <= 0.0) {
        return 1.0;
    }
    let oc = p - frame.head.xyz;
    let b = dot(oc, frame.light.xyz);
    if (b >= 0.0) {
        return 1.0;  // the head is behind p, seen from the light
    }
    let closest = sqrt(max(dot(oc, oc) - b * b, 0.0));
    return mix(0.2, 1.0, smoothstep(0.85 * r, 1.1 * r, closest));
}

// The strand's colour at the world point p, of unit tangent t, curve parameter u: its own
// colour `own` where it has one (its components not negative), else the style's root to tip.
fn shade(p: vec3<f32>, tangent: vec3<f32>, u: f32, strand: u32, own: vec3<f32>) -> vec3<f32> {
    let t = normalize(tangent);
    let v = normalize(frame.eye.xyz - p);
    let l = frame.light.xyz;
    // The ribbon's normal: the view made perpendicular to the tangent.
    let n = normalize(v - t * dot(t, v) + vec3<f32>(0.0, 1e-7, 0.0));
    let rnd = hash3(strand);
    var base = mix(frame.root.rgb, frame.tip.rgb, smoothstep(0.0, 1.0, u));
    // Strands differ, and more of them are darker than lighter: the layers beneath show through.
    base *= 0.5 + 0.8 * rnd.x * rnd.x + 0.2 * rnd.x;
    if (own.r >= 0.0) {
        base = own;  // the file's colour, as it says
    }
    let diffuse = sin_between(t, l);
    let h = normalize(l + v);
    // Highlights about tangents tilted towards the root and the tip, jittered per strand.
    let t1 = normalize(t + n * (0.1 + 0.1 * (rnd.y - 0.5)));
    let t2 = normalize(t - n * (0.2 + 0.1 * (rnd.z - 0.5)));
    let primary = pow(sin_between(t1, h), 80.0) * frame.root.a;
    let secondary = pow(sin_between(t2, h), 16.0) * frame.tip.a;
    var occlusion = mix(0.3, 1.0, smoothstep(0.0, 0.5, u));
    if (frame.head.w > 0.0) {
        let above = length(p - frame.head.xyz) / frame.head.w - 1.0;
        occlusion *= mix(0.45, 1.0, smoothstep(0.0, 0.12, above));
    }
    let light = head_shadow(p);
    return occlusion * (base * (0.12 + 0.85 * diffuse * light)
        + light * (primary * vec3<f32>(1.0, 0.96, 0.9) + secondary * base * 2.0));
}

@fragment
fn fs_hair(in: HairOut) -> @location(0) vec4<f32> {
    return in.colour;  // premultiplied
}

// ---------------------------------------------------------------------------------------------
// Occluders: meshes that hide the hair behind them (a USD stage's head), opaque and lit simply
// like the ray-traced head, drawn after the backdrop and before the hair, with depth.
// ---------------------------------------------------------------------------------------------

// Twin of `MeshVertex` in src/hair/records.rs.
struct MeshIn {
    @location(0) position: vec4<f32>,  // xyz: world; w: 1
    @location(1) normal: vec4<f32>,    // xyz: the face's normal; w: 0
}

struct MeshOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) world: vec3<f32>,
    @location(1) @interpolate(flat) normal: vec3<f32>,
}

@vertex
fn vs_mesh(in: MeshIn) -> MeshOut {
    var out: MeshOut;
    out.clip = frame.view_proj * vec4<f32>(in.position.xyz, 1.0);
    out.world = in.position.xyz;
    out.normal = in.normal.xyz;
    return out;
}

// What hides the hair (the procedural head, a file's meshes), lit simply: diffuse and a rim, for
// normal `n` and the direction `v` towards the eye.
fn skin_colour(n: vec3<f32>, v: vec3<f32>) -> vec3<f32> {
    let lit = max(dot(n, frame.light.xyz), 0.0);
    let rim = pow(1.0 - max(dot(n, v), 0.0), 3.0);
    return frame.skin.rgb * (0.25 + 0.75 * lit) + 0.08 * rim;
}

@fragment
fn fs_mesh(in: MeshOut) -> @location(0) vec4<f32> {
    let v = normalize(frame.eye.xyz - in.world);
    var n = normalize(in.normal + vec3<f32>(0.0, 1e-7, 0.0));
    if (dot(n, v) < 0.0) {
        n = -n;  // two-sided: a file's winding is not trusted
    }
    return vec4<f32>(skin_colour(n, v), 1.0);
}
