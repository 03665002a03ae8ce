//! Every shader binding by name: the Rust twins of each shader's `@binding`s, checked against the WGSL through naga (`src/shaders.rs`, `bindings_match_their_rust_twins`).
//!
//! A binding is named for the WGSL global it binds; a module per shader (its file in
//! `shaders/`), and [`shared`] for the globals `shaders/shared.wgsl` declares for every shader,
//! at numbers no shader uses for anything else.

/// `shaders/shared.wgsl`: bindings several shaders declare.
pub(crate) mod shared {
    /// `tessellated`: the tessellated vertices a pass reads (the line renderer's prep).
    #[cfg(feature = "render")]
    pub(crate) const TESSELLATED: u32 = 16;
    /// `canvas`: the canvas of a picture drawn in pixels.
    #[cfg(feature = "render")]
    pub(crate) const CANVAS: u32 = 17;
}

/// `shaders/tessellate.wgsl`: the uniform and adaptive passes.
pub(crate) mod tessellate {
    /// `knots`.
    pub(crate) const KNOTS: u32 = 0;
    /// `curves`: the curve records.
    pub(crate) const CURVES: u32 = 1;
    /// `bases`: the basis records.
    pub(crate) const BASES: u32 = 2;
    /// `params`: the dispatch's parameters.
    pub(crate) const PARAMS: u32 = 3;
    /// `out`: the output window.
    pub(crate) const OUT: u32 = 4;
    /// `points_out`: the control points `extend` writes.
    pub(crate) const POINTS_OUT: u32 = 5;
    /// `points`: the control points the segment passes read.
    pub(crate) const POINTS: u32 = 6;
    /// `seg_counts`: each segment's samples.
    pub(crate) const SEG_COUNTS: u32 = 7;
    /// `spans`: the vertex spans, then their offsets (the scan's level 0).
    pub(crate) const SPANS: u32 = 8;
    /// `adaptive`: the adaptive parameters.
    pub(crate) const ADAPTIVE: u32 = 9;
    /// `blocks`: the curve search table.
    pub(crate) const BLOCKS: u32 = 10;
    /// `strip_indices`.
    pub(crate) const STRIP_INDICES: u32 = 11;
    /// `curve_draws`: one indirect draw a curve.
    pub(crate) const CURVE_DRAWS: u32 = 12;
    /// `batch_draw`: the draw of every vertex.
    pub(crate) const BATCH_DRAW: u32 = 13;
    /// `batch_strips`: the indexed draw of the strip indices.
    pub(crate) const BATCH_STRIPS: u32 = 14;
    /// `status`: the run's status.
    pub(crate) const STATUS: u32 = 15;
    /// `plan`: the window plan's parameters.
    pub(crate) const PLAN: u32 = 18;
    /// `knot_conditions`: each knot's conditions (only `extend` reads them).
    pub(crate) const KNOT_CONDITIONS: u32 = 19;
    /// `windows`: each write window's run of segments (past [`super::shared`]'s 16 and 17).
    pub(crate) const WINDOWS: u32 = 20;
    /// `window_groups`: each write window's indirect workgroup grid.
    pub(crate) const WINDOW_GROUPS: u32 = 21;
}

/// `shaders/scan.wgsl`.
pub(crate) mod scan {
    /// `data`: the values, scanned in place.
    pub(crate) const DATA: u32 = 0;
    /// `sums`: the block totals, the next level's values.
    pub(crate) const SUMS: u32 = 1;
    /// `params`.
    pub(crate) const PARAMS: u32 = 2;
}

/// `shaders/ribbons.wgsl`.
pub(crate) mod ribbons {
    /// `tessellated` (declared by `shared.wgsl`, bound here to a window of the strands).
    pub(crate) const TESSELLATED: u32 = 16;
    /// `normals`.
    pub(crate) const NORMALS: u32 = 1;
    /// `strands`: the strand records.
    pub(crate) const STRANDS: u32 = 2;
    /// `view`.
    pub(crate) const VIEW: u32 = 3;
    /// `params`.
    pub(crate) const PARAMS: u32 = 4;
    /// `ribbons`: the output window.
    pub(crate) const RIBBONS: u32 = 5;
    /// `indices`: the index window.
    pub(crate) const INDICES: u32 = 6;
    /// `blocks`: the strand search table.
    pub(crate) const BLOCKS: u32 = 7;
    /// `offsets`: the adaptive scan's offsets.
    pub(crate) const OFFSETS: u32 = 8;
    /// `first_segments`: each strand's first segment.
    pub(crate) const FIRST_SEGMENTS: u32 = 9;
    /// `strands_out`: the strand records `strands_from_offsets` writes.
    pub(crate) const STRANDS_OUT: u32 = 10;
    /// `blocks_out`: the search table it writes.
    pub(crate) const BLOCKS_OUT: u32 = 11;
    /// `draw`: the ribbons' indexed draw.
    pub(crate) const DRAW: u32 = 12;
    /// `batch_status`: the adaptive run's status.
    pub(crate) const BATCH_STATUS: u32 = 13;
}

/// `shaders/lines.wgsl`.
#[cfg(feature = "render")]
pub(crate) mod lines {
    /// `prep_curves`.
    pub(crate) const PREP_CURVES: u32 = 1;
    /// `prep_out`: the line vertices `prep` writes.
    pub(crate) const PREP_OUT: u32 = 2;
    /// `lines`: the line vertices the lines draw.
    pub(crate) const LINES: u32 = 3;
    /// `styles`.
    pub(crate) const STYLES: u32 = 4;
    /// `curve_draws`: the tessellation's draw of each curve, which `prep` reads.
    pub(crate) const CURVE_DRAWS: u32 = 5;
    /// `all_draw`: the tessellation's draw of every vertex.
    pub(crate) const ALL_DRAW: u32 = 6;
    /// `line_draw`: the indirect line draw `prep` writes.
    pub(crate) const LINE_DRAW: u32 = 7;
}

/// `shaders/marks.wgsl`.
#[cfg(feature = "render")]
pub(crate) mod marks {
    /// `dots`.
    pub(crate) const DOTS: u32 = 1;
    /// `labels`: the glyph quads.
    pub(crate) const LABELS: u32 = 2;
    /// `atlas`: the text atlas.
    pub(crate) const ATLAS: u32 = 3;
    /// `atlas_sampler`.
    pub(crate) const ATLAS_SAMPLER: u32 = 4;
}

/// `shaders/hair.wgsl`.
#[cfg(feature = "hair")]
pub(crate) mod hair {
    /// `frame`: the camera, light and colours.
    pub(crate) const FRAME: u32 = 0;
    /// `colours`: the strands' tessellated colours (a [`crate::Vertex`] per strand vertex).
    pub(crate) const COLOURS: u32 = 1;
}

/// Every binding: the shader file, the WGSL global and its Rust twin, for the naga check.
#[cfg(test)]
pub(crate) fn table() -> Vec<(&'static str, &'static str, u32)> {
    let mut t = vec![];
    for (name, b) in [
        ("knots", tessellate::KNOTS),
        ("curves", tessellate::CURVES),
        ("bases", tessellate::BASES),
        ("params", tessellate::PARAMS),
        ("out", tessellate::OUT),
        ("points_out", tessellate::POINTS_OUT),
        ("points", tessellate::POINTS),
        ("seg_counts", tessellate::SEG_COUNTS),
        ("spans", tessellate::SPANS),
        ("adaptive", tessellate::ADAPTIVE),
        ("blocks", tessellate::BLOCKS),
        ("strip_indices", tessellate::STRIP_INDICES),
        ("curve_draws", tessellate::CURVE_DRAWS),
        ("batch_draw", tessellate::BATCH_DRAW),
        ("batch_strips", tessellate::BATCH_STRIPS),
        ("status", tessellate::STATUS),
        ("plan", tessellate::PLAN),
        ("knot_conditions", tessellate::KNOT_CONDITIONS),
        ("windows", tessellate::WINDOWS),
        ("window_groups", tessellate::WINDOW_GROUPS),
    ] {
        t.push(("tessellate.wgsl", name, b));
    }
    for (name, b) in [
        ("data", scan::DATA),
        ("sums", scan::SUMS),
        ("params", scan::PARAMS),
    ] {
        t.push(("scan.wgsl", name, b));
    }
    for (name, b) in [
        ("tessellated", ribbons::TESSELLATED),
        ("normals", ribbons::NORMALS),
        ("strands", ribbons::STRANDS),
        ("view", ribbons::VIEW),
        ("params", ribbons::PARAMS),
        ("ribbons", ribbons::RIBBONS),
        ("indices", ribbons::INDICES),
        ("blocks", ribbons::BLOCKS),
        ("offsets", ribbons::OFFSETS),
        ("first_segments", ribbons::FIRST_SEGMENTS),
        ("strands_out", ribbons::STRANDS_OUT),
        ("blocks_out", ribbons::BLOCKS_OUT),
        ("draw", ribbons::DRAW),
        ("batch_status", ribbons::BATCH_STATUS),
    ] {
        t.push(("ribbons.wgsl", name, b));
    }
    #[cfg(feature = "render")]
    {
        for (name, b) in [
            ("tessellated", shared::TESSELLATED),
            ("canvas", shared::CANVAS),
            ("prep_curves", lines::PREP_CURVES),
            ("prep_out", lines::PREP_OUT),
            ("lines", lines::LINES),
            ("styles", lines::STYLES),
            ("curve_draws", lines::CURVE_DRAWS),
            ("all_draw", lines::ALL_DRAW),
            ("line_draw", lines::LINE_DRAW),
        ] {
            t.push(("lines.wgsl", name, b));
        }
        for (name, b) in [
            ("canvas", shared::CANVAS),
            ("dots", marks::DOTS),
            ("labels", marks::LABELS),
            ("atlas", marks::ATLAS),
            ("atlas_sampler", marks::ATLAS_SAMPLER),
        ] {
            t.push(("marks.wgsl", name, b));
        }
    }
    #[cfg(feature = "hair")]
    t.push(("hair.wgsl", "frame", hair::FRAME));
    #[cfg(feature = "hair")]
    t.push(("hair.wgsl", "colours", hair::COLOURS));
    t
}
