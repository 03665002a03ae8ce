//! The WGSL sources: each shader is `shaders/shared.wgsl` (the records and constants several shaders use) followed by its own file.
//!
//! WGSL has no includes, so the shared file is prepended here, at compile time. The tests below
//! parse every source with naga, validate it, and check each record shared between Rust and WGSL
//! (its size, alignment and every named member's offset) and each entry point's
//! `@workgroup_size` against its Rust twin: the only place where the two could drift apart
//! unnoticed.

/// `shaders/shared.wgsl` followed by `shaders/$file`.
macro_rules! wgsl {
    ($file:literal) => {
        concat!(
            include_str!("../shaders/shared.wgsl"),
            "\n",
            include_str!(concat!("../shaders/", $file))
        )
    };
}

/// Uniform and adaptive tessellation: `extend`, `main`, `count`, `write_adaptive`, `finish_adaptive`.
pub(crate) const TESSELLATE: &str = wgsl!("tessellate.wgsl");

/// The adaptive path's prefix sum: `scan_blocks`, `add_offsets`.
pub(crate) const SCAN: &str = wgsl!("scan.wgsl");

/// Ribbons around tessellated strands: `main`, `strands_from_offsets`.
pub(crate) const RIBBONS: &str = wgsl!("ribbons.wgsl");

/// The curve renderer's lines: `prep`, `vs_line`, `fs_line`.
#[cfg(feature = "render")]
pub(crate) const LINES: &str = wgsl!("lines.wgsl");

/// The curve renderer's knot dots and text: `vs_dot`, `fs_dot`, `vs_text`, `fs_text`.
#[cfg(feature = "render")]
pub(crate) const MARKS: &str = wgsl!("marks.wgsl");

/// The hair renderer: `vs_backdrop`, `fs_backdrop`, `vs_mesh`, `fs_mesh`, `vs_hair`, `fs_hair`.
#[cfg(feature = "hair")]
pub(crate) const HAIR: &str = wgsl!("hair.wgsl");

/// A shader module from one of the sources above.
pub(crate) fn module(
    device: &wgpu::Device,
    label: &str,
    source: &'static str,
) -> wgpu::ShaderModule {
    device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some(label),
        source: wgpu::ShaderSource::Wgsl(source.into()),
    })
}

#[cfg(test)]
mod twins {
    use super::*;
    use std::mem::{align_of, offset_of, size_of};

    /// Every source, by file name.
    fn sources() -> Vec<(&'static str, &'static str)> {
        #[cfg_attr(not(feature = "render"), allow(unused_mut))]
        let mut s = vec![
            ("tessellate.wgsl", TESSELLATE),
            ("scan.wgsl", SCAN),
            ("ribbons.wgsl", RIBBONS),
        ];
        #[cfg(feature = "render")]
        s.extend([("lines.wgsl", LINES), ("marks.wgsl", MARKS)]);
        #[cfg(feature = "hair")]
        s.push(("hair.wgsl", HAIR));
        s
    }

    fn parse(name: &str, src: &str) -> naga::Module {
        let module = naga::front::wgsl::parse_str(src)
            .unwrap_or_else(|e| panic!("{name}:\n{}", e.emit_to_string(src)));
        naga::valid::Validator::new(
            naga::valid::ValidationFlags::all(),
            naga::valid::Capabilities::default(),
        )
        .validate(&module)
        .unwrap_or_else(|e| panic!("{name}:\n{}", e.emit_to_string(src)));
        module
    }

    #[test]
    fn every_shader_validates_with_naga() {
        for (name, src) in sources() {
            parse(name, src);
        }
    }

    /// A WGSL struct as naga lays it out: size, alignment, and each member's name and offset.
    type Layout = (u32, u32, Vec<(String, u32)>);

    /// The layout of WGSL struct `wgsl` in `module`.
    fn layout(module: &naga::Module, wgsl: &str) -> Option<Layout> {
        let mut layouter = naga::proc::Layouter::default();
        layouter.update(module.to_ctx()).expect("layouts");
        module
            .types
            .iter()
            .find_map(|(handle, ty)| match &ty.inner {
                naga::TypeInner::Struct { members, span } if ty.name.as_deref() == Some(wgsl) => {
                    let members = members
                        .iter()
                        .map(|m| (m.name.clone().unwrap_or_default(), m.offset))
                        .collect();
                    Some((*span, layouter[handle].alignment * 1, members))
                }
                _ => None,
            })
    }

    /// Checks the Rust record `T` against WGSL struct `wgsl` in every source that declares it:
    /// the same size, an alignment that does not exceed Rust's (WGSL's may be stricter than
    /// `repr(C)`'s only where the size already pads for it), and each of `fields` (Rust name,
    /// WGSL name, Rust offset) at the same offset. Members whose name starts with `_` are padding
    /// and only counted in the size. Returns how many sources declare it.
    fn twin<T>(wgsl: &str, fields: &[(&str, &str, usize)]) -> usize {
        let mut found = 0;
        for (name, src) in sources() {
            let module = parse(name, src);
            let Some((size, align, members)) = layout(&module, wgsl) else {
                continue;
            };
            found += 1;
            assert_eq!(
                size as usize,
                size_of::<T>(),
                "{name}: struct {wgsl} is {size} bytes, its Rust twin {}",
                size_of::<T>()
            );
            assert_eq!(
                size as usize % align as usize,
                0,
                "{name}: struct {wgsl}'s size is not a multiple of its alignment"
            );
            assert!(
                align_of::<T>() <= align as usize,
                "{name}: struct {wgsl} aligns to {align}, its Rust twin to {}",
                align_of::<T>()
            );
            let named: Vec<&(String, u32)> = members
                .iter()
                .filter(|(m, _)| !m.starts_with('_'))
                .collect();
            assert_eq!(
                named.len(),
                fields.len(),
                "{name}: struct {wgsl} has members {named:?}, the Rust twin {fields:?}"
            );
            for ((member, offset), (rust, wgsl_name, rust_offset)) in named.iter().zip(fields) {
                assert_eq!(
                    member, wgsl_name,
                    "{name}: struct {wgsl}'s members are not in the Rust twin's order"
                );
                assert_eq!(
                    *offset as usize, *rust_offset,
                    "{name}: {wgsl}.{member} is at offset {offset}, its Rust twin `{rust}` at {rust_offset}"
                );
            }
        }
        found
    }

    /// `twin!(Rust, "Wgsl", field, rust_field => wgsl_field, …)`: fields in declaration order.
    macro_rules! twin {
        ($t:ty, $wgsl:literal, $($rust:ident $(=> $w:ident)?),* $(,)?) => {
            twin::<$t>($wgsl, &[$((stringify!($rust), twin!(@name $rust $($w)?), offset_of!($t, $rust))),*])
        };
        (@name $rust:ident) => { stringify!($rust) };
        (@name $rust:ident $w:ident) => { stringify!($w) };
    }

    /// The records several shaders declare (the vertex, the dispatch window, the adaptive status)
    /// match their Rust twins wherever they are declared.
    #[test]
    fn shared_records_match_their_wgsl_twins() {
        use crate::gpu::records::*;
        use crate::spline::Vertex;
        // The shared records are in every shader: each must still match in all of them.
        assert_eq!(twin!(Vertex, "Vertex", position, tangent), sources().len());
        assert!(
            twin!(
                DispatchParams,
                "DispatchParams",
                first_segment,
                segment_count,
                window_vertex,
                row_pitch
            ) >= 1
        );
        assert_eq!(
            twin!(
                StatusRecord,
                "AdaptiveStatus",
                needed,
                capacity,
                overflow,
                drawn_curves,
                drawn_vertices,
                curves,
                generation,
            ),
            sources().len()
        );
    }

    /// The tessellation pass's per-curve and per-basis records.
    #[test]
    fn tessellation_records_match_their_wgsl_twins() {
        use crate::gpu::records::*;
        let curve = twin!(
            CurveRecord,
            "CurveRecord",
            first_knot,
            knot_count,
            basis,
            ends,
            first_vertex,
            samples,
            segments,
            first_segment,
            first_point,
            point_count,
            limit,
            conditions,
        );
        assert_eq!(curve, 1);
        assert_eq!(
            twin!(BasisRecord, "BasisRecord", rows, pin_start, pin_end, step),
            1
        );
    }

    /// The adaptive run's records: its parameters, the scan's and the window plan's.
    #[test]
    fn adaptive_records_match_their_wgsl_twins() {
        use crate::gpu::records::*;
        assert_eq!(
            twin!(
                AdaptiveParams,
                "AdaptiveParams",
                max_samples,
                capacity,
                window_stride,
                flags
            ),
            1
        );
        assert_eq!(
            twin!(ScanParams, "ScanParams", length, groups_x, add_groups_x),
            1
        );
        assert_eq!(
            twin!(
                WindowPlanParams,
                "WindowPlanParams",
                segments,
                windows,
                stride,
                per_row
            ),
            1
        );
    }

    /// The ribbon passes' records: the vertex they write, the per-strand record, the view and
    /// the dispatch.
    #[test]
    fn ribbon_records_match_their_wgsl_twins() {
        use crate::gpu::records::*;
        assert_eq!(
            twin!(
                RibbonVertex,
                "RibbonVertex",
                position,
                tangent,
                side,
                strand
            ),
            1
        );
        assert_eq!(
            twin!(
                StrandRecord,
                "StrandRecord",
                first_vertex,
                vertex_count,
                first_index
            ),
            1
        );
        assert_eq!(
            twin!(
                RibbonView,
                "RibbonView",
                eye,
                oriented,
                uniform_count,
                capacity
            ),
            1
        );
        assert_eq!(
            twin!(
                RibbonDispatch,
                "RibbonDispatch",
                first_vertex,
                vertex_count,
                tess_base,
                ribbon_base,
                index_base,
                row_pitch
            ),
            1
        );
    }

    /// The indirect draw arguments the GPU writes, in wgpu's own layouts.
    #[test]
    fn indirect_draw_args_match_their_wgsl_twins() {
        assert_eq!(
            twin!(
                wgpu::util::DrawIndirectArgs,
                "DrawArgs",
                vertex_count,
                instance_count,
                first_vertex,
                first_instance
            ),
            sources().len()
        );
        assert_eq!(
            twin!(
                wgpu::util::DrawIndexedIndirectArgs,
                "DrawIndexedArgs",
                index_count,
                instance_count,
                first_index,
                base_vertex,
                first_instance
            ),
            sources().len()
        );
    }

    #[cfg(feature = "render")]
    #[test]
    fn render_records_match_their_wgsl_twins() {
        use crate::render::records::*;
        assert_eq!(twin!(Canvas, "Canvas", size), sources().len());
        assert_eq!(
            twin!(LineVertex, "LineVertex", pos, s, style, prev, next),
            1
        );
        assert_eq!(
            twin!(PrepCurve, "PrepCurve", curve, style, line_base, transform),
            1
        );
        assert_eq!(
            twin!(
                DrawArgs,
                "DrawArgs",
                vertex_count,
                instance_count,
                first_vertex,
                first_instance
            ),
            sources().len()
        );
        assert_eq!(twin!(StyleRecord, "Style", colour, dash, width), 1);
        assert_eq!(twin!(Dot, "Dot", centre, radius, colour), 1);
        assert_eq!(twin!(Glyphs, "Glyphs", rect, uv, colour), 1);
    }

    #[cfg(feature = "hair")]
    #[test]
    fn hair_records_match_their_wgsl_twins() {
        use crate::hair::records::Frame;
        assert_eq!(
            twin!(
                Frame,
                "Frame",
                view_proj,
                inv_view_proj,
                eye,
                light,
                root,
                tip,
                sky_top,
                sky_bottom,
                head,
                skin,
                viewport,
            ),
            1
        );
    }

    /// Each entry point's `@workgroup_size` is the Rust constant its dispatches are sized by.
    #[test]
    fn workgroup_sizes_match_their_rust_twins() {
        use crate::gpu::records::{
            EXTEND_WORKGROUP, PLAN_WORKGROUP, RIBBON_WORKGROUP, SCAN_THREADS, WORKGROUP,
        };
        let mut expected: Vec<(&str, &str, u32)> = vec![
            ("tessellate.wgsl", "extend", EXTEND_WORKGROUP),
            ("tessellate.wgsl", "main", WORKGROUP),
            ("tessellate.wgsl", "count", WORKGROUP),
            ("tessellate.wgsl", "plan_adaptive_windows", PLAN_WORKGROUP),
            ("tessellate.wgsl", "write_adaptive", WORKGROUP),
            ("tessellate.wgsl", "finish_adaptive", WORKGROUP),
            ("scan.wgsl", "scan_blocks", SCAN_THREADS),
            ("scan.wgsl", "add_offsets", SCAN_THREADS),
            ("ribbons.wgsl", "main", RIBBON_WORKGROUP),
            ("ribbons.wgsl", "strands_from_offsets", RIBBON_WORKGROUP),
        ];
        #[cfg(feature = "render")]
        expected.push(("lines.wgsl", "prep", crate::render::records::PREP_WORKGROUP));
        for (name, src) in sources() {
            let module = parse(name, src);
            for ep in module
                .entry_points
                .iter()
                .filter(|e| e.stage == naga::ShaderStage::Compute)
            {
                let Some(at) = expected
                    .iter()
                    .position(|(f, e, _)| *f == name && *e == ep.name)
                else {
                    panic!(
                        "{name}: compute entry point `{}` has no Rust twin here",
                        ep.name
                    );
                };
                let (_, _, size) = expected.remove(at);
                assert_eq!(
                    ep.workgroup_size,
                    [size, 1, 1],
                    "{name}: `{}`'s @workgroup_size",
                    ep.name
                );
            }
        }
        assert!(expected.is_empty(), "entry points not found: {expected:?}");
    }

    /// A `u32` constant (or an override's default) of `module`, by name.
    fn constant(module: &naga::Module, name: &str) -> Option<u32> {
        let literal = |h: naga::Handle<naga::Expression>| match module.global_expressions[h] {
            naga::Expression::Literal(naga::Literal::U32(v)) => Some(v),
            naga::Expression::Literal(naga::Literal::AbstractInt(v)) => u32::try_from(v).ok(),
            _ => None,
        };
        module
            .constants
            .iter()
            .find(|(_, c)| c.name.as_deref() == Some(name))
            .and_then(|(_, c)| literal(c.init))
            .or_else(|| {
                module
                    .overrides
                    .iter()
                    .find(|(_, o)| o.name.as_deref() == Some(name))
                    .and_then(|(_, o)| o.init.and_then(literal))
            })
    }

    /// The constants shared by name between Rust and WGSL have the same value wherever a shader
    /// declares them: the restart index, the search tables' block, the scan's threads and run,
    /// the lines' "no vertex".
    #[test]
    fn constants_match_their_rust_twins() {
        use crate::gpu::records::{NO_CONDITIONS, RESTART, SCAN_THREADS, SEARCH_BLOCK};
        #[cfg_attr(not(feature = "render"), allow(unused_mut))]
        let mut expected: Vec<(&str, u32, Option<&str>)> = vec![
            ("RESTART", RESTART, None),
            ("NO_CONDITIONS", NO_CONDITIONS, Some("tessellate.wgsl")),
            ("SEARCH_BLOCK", SEARCH_BLOCK as u32, None),
            ("THREADS", SCAN_THREADS, Some("scan.wgsl")),
            ("RUN", crate::gpu::pipelines::SCAN_RUN, Some("scan.wgsl")),
        ];
        #[cfg(feature = "render")]
        expected.push(("NONE", crate::render::records::NONE, Some("lines.wgsl")));
        for (name, value, only) in expected {
            for (file, src) in sources() {
                if only.is_some_and(|o| o != file) {
                    continue;
                }
                let module = parse(file, src);
                assert_eq!(
                    constant(&module, name),
                    Some(value),
                    "{file}: `{name}` is not its Rust twin's {value}"
                );
            }
        }
    }

    /// Every global a shader binds is where its named Rust twin (`src/gpu/bindings.rs`) binds it,
    /// every bound global has a twin, and no two globals of one shader (with the shared ones
    /// `shared.wgsl` gives every shader) share a binding.
    #[test]
    fn bindings_match_their_rust_twins() {
        let table = crate::gpu::bindings::table();
        // `shared.wgsl` declares these in every shader, used or not.
        let shared = [("tessellated", 16), ("canvas", 17)];
        for (file, src) in sources() {
            let module = parse(file, src);
            let mut seen = std::collections::HashMap::new();
            for (_, g) in module.global_variables.iter() {
                let (Some(name), Some(binding)) = (g.name.as_deref(), g.binding.as_ref()) else {
                    continue;
                };
                assert_eq!(binding.group, 0, "{file}: `{name}`");
                if let Some(other) = seen.insert(binding.binding, name) {
                    panic!(
                        "{file}: `{name}` and `{other}` share binding {}",
                        binding.binding
                    );
                }
                let twin = table
                    .iter()
                    .find(|(f, n, _)| *f == file && *n == name)
                    .map(|t| t.2)
                    .or_else(|| shared.iter().find(|s| s.0 == name).map(|s| s.1));
                assert_eq!(twin, Some(binding.binding), "{file}: `{name}`");
            }
            // Every twin names a global of its shader.
            for (f, n, _) in table.iter().filter(|t| t.0 == file) {
                assert!(
                    seen.values().any(|v| v == n),
                    "{f}: no global `{n}` for its Rust twin"
                );
            }
        }
    }

    /// The hair shader's vertex input is `RibbonVertex::ATTRIBUTES` location for location, and
    /// the attributes' offsets are the Rust record's fields.
    #[cfg(feature = "hair")]
    #[test]
    fn ribbon_vertex_input_matches_its_layout() {
        use crate::gpu::ribbons::RibbonVertex;
        let module = parse("hair.wgsl", HAIR);
        let ep = module
            .entry_points
            .iter()
            .find(|e| e.name == "vs_hair")
            .expect("vs_hair");
        let mut inputs = Vec::new();
        for arg in &ep.function.arguments {
            match &module.types[arg.ty].inner {
                naga::TypeInner::Struct { members, .. } => {
                    for m in members {
                        if let Some(naga::Binding::Location { location, .. }) = m.binding {
                            inputs.push((location, m.ty));
                        }
                    }
                }
                _ => {
                    if let Some(naga::Binding::Location { location, .. }) = arg.binding {
                        inputs.push((location, arg.ty));
                    }
                }
            }
        }
        let format = |ty: naga::Handle<naga::Type>| match module.types[ty].inner {
            naga::TypeInner::Vector { size, scalar } => match (size, scalar.kind, scalar.width) {
                (naga::VectorSize::Quad, naga::ScalarKind::Float, 4) => {
                    wgpu::VertexFormat::Float32x4
                }
                (naga::VectorSize::Tri, naga::ScalarKind::Float, 4) => {
                    wgpu::VertexFormat::Float32x3
                }
                other => panic!("{other:?}"),
            },
            naga::TypeInner::Scalar(naga::Scalar {
                kind: naga::ScalarKind::Uint,
                width: 4,
            }) => wgpu::VertexFormat::Uint32,
            ref other => panic!("{other:?}"),
        };
        inputs.sort_by_key(|(l, _)| *l);
        let attrs = RibbonVertex::ATTRIBUTES;
        assert_eq!(inputs.len(), attrs.len());
        for ((location, ty), a) in inputs.iter().zip(&attrs) {
            assert_eq!(*location, a.shader_location);
            assert_eq!(format(*ty), a.format, "location {location}");
        }
        let offsets = [
            offset_of!(RibbonVertex, position),
            offset_of!(RibbonVertex, tangent),
            offset_of!(RibbonVertex, side),
            offset_of!(RibbonVertex, strand),
        ];
        for (a, o) in attrs.iter().zip(offsets) {
            assert_eq!(a.offset as usize, o);
        }
        assert_eq!(
            RibbonVertex::LAYOUT.array_stride as usize,
            size_of::<RibbonVertex>()
        );
        assert_eq!(
            crate::Vertex::LAYOUT.array_stride as usize,
            size_of::<crate::Vertex>()
        );
        assert_eq!(
            crate::Vertex::ATTRIBUTES.map(|a| a.offset as usize),
            [
                offset_of!(crate::Vertex, position),
                offset_of!(crate::Vertex, tangent)
            ]
        );
    }

    /// The storage buffers each compute entry point binds stay within what
    /// [`crate::Tessellator::required_limits`] asks of a device.
    #[test]
    fn storage_bindings_fit_the_required_limits() {
        let max = crate::Tessellator::required_limits().max_storage_buffers_per_shader_stage;
        for (name, src) in sources() {
            let module = parse(name, src);
            let info = naga::valid::Validator::new(
                naga::valid::ValidationFlags::all(),
                naga::valid::Capabilities::default(),
            )
            .validate(&module)
            .expect("validates");
            for (n, ep) in module.entry_points.iter().enumerate() {
                let used = module
                    .global_variables
                    .iter()
                    .filter(|(h, g)| {
                        matches!(g.space, naga::AddressSpace::Storage { .. })
                            && !info.get_entry_point(n)[*h].is_empty()
                    })
                    .count() as u32;
                assert!(
                    used <= max,
                    "{name}: `{}` binds {used} storage buffers, more than the {max} required",
                    ep.name
                );
            }
        }
    }
}
