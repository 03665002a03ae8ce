//! What a picture shows (panels of styled curves, knots, control polygons, titles and legends),
//! laid out on the CPU into the records the renderer draws.
//!
//! A [`Picture`] is a canvas of [`Panel`]s. Each panel fits a 2D view to its content (the knots and
//! the curves' exact Bézier control points, which contain the curves) with a margin, keeping the
//! aspect ratio, and `y` pointing up. The renderer lays it out, turning the description into GPU records:
//! curves to tessellate with their pixel transforms and styles, and the overlays that are cheap on
//! the CPU (polygons, frames, legend samples, knot dots and text).

use super::records::{Dot, LineVertex, NONE, PrepCurve, StyleRecord};
use super::text::{Anchor, Label};
use crate::spline::bezier::curve_to_beziers;
use crate::spline::{Curve, CurveError};
use glam::{DVec2, DVec4};

/// How a curve is stroked.
#[derive(Clone, Debug, PartialEq)]
pub struct LineStyle {
    /// Straight RGBA in `[0, 1]`, written to the image as given (no colour-space conversion).
    pub colour: [f32; 4],
    /// Line width in pixels.
    pub width: f32,
    /// Dash pattern in pixels of arc length, `[on, off]` or `[on, off, on, off]`; empty for solid.
    pub dash: Vec<f32>,
}

impl Default for LineStyle {
    fn default() -> Self {
        LineStyle {
            colour: [0.0, 0.0, 0.0, 1.0],
            width: 2.0,
            dash: Vec::new(),
        }
    }
}

/// A curve with its style and, optionally, its legend entry.
#[derive(Clone, Debug, PartialEq)]
pub struct PlotCurve {
    /// The curve.
    pub curve: Curve,
    /// Its stroke.
    pub style: LineStyle,
    /// Its legend text; panels draw a legend when any of their curves has one.
    pub label: Option<String>,
}

/// One plot on the canvas.
#[derive(Clone, Debug, PartialEq)]
pub struct Panel {
    /// `[x, y, width, height]` in pixels from the canvas's top left.
    pub rect: [f32; 4],
    /// Drawn at the top of the panel.
    pub title: Option<String>,
    /// The curves.
    pub curves: Vec<PlotCurve>,
    /// Dots at the knots.
    pub show_knots: bool,
    /// The control polygon (the knots joined by straight lines).
    pub show_polygon: bool,
    /// A thin frame around the panel.
    pub frame: bool,
    /// The size of text, dots and legend relative to their defaults (18 px titles, 13 px legend).
    pub ui_scale: f32,
}

/// A canvas of panels.
///
/// Made in Rust or read from a scene file ([`super::scene`]); the renderer lays it out and draws
/// it into the app's pass or to PNG.
///
/// ```
/// use matspline::render::{LineStyle, Panel, Picture, PlotCurve};
/// use matspline::{Basis, Curve, Ends};
/// use glam::{DVec2, DVec4};
///
/// let knots: Vec<DVec4> = [(0.0, 0.0), (1.0, 2.0), (3.0, 2.0), (4.0, 0.0)]
///     .map(|(x, y)| DVec4::new(x, y, 0.0, 1.0))
///     .to_vec();
/// let panel = Panel {
///     rect: [0.0, 0.0, 400.0, 300.0],
///     title: Some("Catmull-Rom".into()),
///     curves: vec![PlotCurve {
///         curve: Curve::new(knots, Basis::catmull_rom(), Ends::Pinned),
///         style: LineStyle { width: 3.0, ..LineStyle::default() },
///         label: None,
///     }],
///     show_knots: true,
///     show_polygon: false,
///     frame: false,
///     ui_scale: 1.0,
/// };
/// let picture = Picture {
///     width: 400,
///     height: 300,
///     background: [1.0; 4],
///     samples: 32,
///     tolerance: None,
///     panels: vec![panel],
/// };
/// // Each panel fits its content into its rectangle, y up: the first knot lands inside it.
/// let view = picture.panels[0].view()?;
/// let p = view.to_pixel(DVec2::new(0.0, 0.0));
/// assert!(p.x > 0.0 && p.x < 400.0 && p.y > 0.0 && p.y < 300.0);
/// assert!(view.to_pixel(DVec2::new(1.0, 2.0)).y < p.y);
/// # Ok::<(), matspline::CurveError>(())
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct Picture {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// Straight RGBA.
    pub background: [f32; 4],
    /// Samples per segment for every curve, unless `tolerance` is given.
    pub samples: u32,
    /// Instead of `samples`: adaptive sampling that keeps every curve within this many pixels of
    /// its polyline ([`crate::spline::flatten`]), in every panel.
    pub tolerance: Option<f32>,
    /// The panels.
    pub panels: Vec<Panel>,
}

/// The affine map from a panel's world coordinates to canvas pixels: `x_px = x·scale + offset.x`,
/// `y_px = −y·scale + offset.y`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct View {
    /// Pixels per world unit.
    pub scale: f64,
    /// The pixel position of the world origin.
    pub offset: DVec2,
}

impl View {
    /// The pixel position of a world point.
    pub fn to_pixel(&self, p: DVec2) -> DVec2 {
        DVec2::new(
            p.x * self.scale + self.offset.x,
            -p.y * self.scale + self.offset.y,
        )
    }
}

/// Everything the renderer draws, as records.
#[derive(Clone, Debug, Default, PartialEq)]
pub(crate) struct Layout {
    /// The curves to tessellate, in order.
    pub curves: Vec<Curve>,
    /// One per curve, in the same order; their lines come after the overlays.
    pub prep: Vec<PrepCurve>,
    /// The curves' tessellated vertices at the layout's knots: `samples` per segment, or the
    /// adaptive counts of [`Layout::world_tolerance`] (which are the GPU's).
    pub vertices: u64,
    /// The styles.
    pub styles: Vec<StyleRecord>,
    /// Lines made on the CPU (polygons, frames, legend samples), before the curves' lines.
    pub overlay: Vec<LineVertex>,
    /// Knot dots.
    pub dots: Vec<Dot>,
    /// Text.
    pub labels: Vec<Label>,
    /// Each panel's view.
    pub views: Vec<View>,
    /// With [`Picture::tolerance`]: the tolerance in world units that keeps every panel within
    /// its pixel tolerance (the pixel tolerance over the largest panel scale).
    pub world_tolerance: Option<crate::spline::flatten::Tolerance>,
}

const TITLE_SIZE: f32 = 18.0;
const LEGEND_SIZE: f32 = 13.0;
const LEGEND_SAMPLE: f32 = 40.0;
const GREY: [f32; 4] = [0.62, 0.62, 0.62, 1.0];
const FRAME: [f32; 4] = [0.8, 0.8, 0.8, 1.0];
const INK: [f32; 4] = [0.1, 0.1, 0.1, 1.0];

fn style_record(s: &LineStyle) -> StyleRecord {
    let mut dash = [0.0; 4];
    match s.dash.len() {
        2 => dash[..2].copy_from_slice(&s.dash),
        4 => dash.copy_from_slice(&s.dash),
        _ => {}
    }
    if dash.iter().sum::<f32>() <= 0.0 {
        dash = [0.0; 4];
    }
    StyleRecord {
        colour: s.colour,
        dash,
        width: s.width,
        _pad: [0.0; 3],
    }
}

/// Appends a polyline through pixel points, linked as the line shader expects.
fn push_polyline(out: &mut Vec<LineVertex>, points: &[DVec2], style: u32, closed: bool) {
    let mut pts: Vec<DVec2> = points.to_vec();
    if closed && pts.len() > 2 {
        pts.push(pts[0]);
    }
    let base = out.len() as u32;
    let mut s = 0.0;
    for (k, p) in pts.iter().enumerate() {
        if k > 0 {
            s += p.distance(pts[k - 1]);
        }
        let k = k as u32;
        out.push(LineVertex {
            pos: p.as_vec2().to_array(),
            s: s as f32,
            style,
            prev: if k == 0 { NONE } else { base + k - 1 },
            next: if k as usize + 1 == pts.len() {
                NONE
            } else {
                base + k + 1
            },
            _pad: [0; 2],
        });
    }
}

/// The world-space bounding box of a panel's content: knots and Bézier control points.
fn bounds(panel: &Panel) -> Result<(DVec2, DVec2), CurveError> {
    let (mut lo, mut hi) = (DVec2::splat(f64::INFINITY), DVec2::splat(f64::NEG_INFINITY));
    for pc in &panel.curves {
        let beziers = curve_to_beziers(&pc.curve)?;
        for p in pc.curve.knots.iter().chain(beziers.iter().flatten()) {
            lo = lo.min(p.truncate().truncate());
            hi = hi.max(p.truncate().truncate());
        }
    }
    if !lo.is_finite() {
        (lo, hi) = (DVec2::ZERO, DVec2::ONE);
    }
    Ok((lo, hi))
}

impl Panel {
    /// The rectangle inside the panel where curves go: below the title, inside a margin.
    fn plot_area(&self) -> [f64; 4] {
        let [x, y, w, h] = self.rect.map(f64::from);
        let top = if self.title.is_some() {
            1.8 * (TITLE_SIZE * self.ui_scale) as f64
        } else {
            0.0
        };
        let bottom = self.legend().1 as f64;
        let m = 0.05 * w.min(h) + 4.0;
        [
            x + m,
            y + top + m,
            (w - 2.0 * m).max(1.0),
            (h - top - bottom - 2.0 * m).max(1.0),
        ]
    }

    /// The legend along the bottom of the panel: for each labelled curve, the pixel position where
    /// its sample stroke starts (rows fill left to right and wrap), and the height the rows take.
    fn legend(&self) -> (Vec<(usize, [f32; 2])>, f32) {
        let [x, y, w, h] = self.rect;
        let (size, sample) = (LEGEND_SIZE * self.ui_scale, LEGEND_SAMPLE * self.ui_scale);
        let widths: Vec<(usize, f32)> = self
            .curves
            .iter()
            .enumerate()
            .filter_map(|(n, pc)| {
                let t = pc.label.as_ref()?;
                Some((
                    n,
                    sample + 6.0 + crate::render::text::measure(t, size)[0] + 18.0 * self.ui_scale,
                ))
            })
            .collect();
        if widths.is_empty() {
            return (Vec::new(), 0.0);
        }
        let row_height = 1.6 * size;
        let mut rows: Vec<Vec<(usize, f32)>> = vec![Vec::new()];
        let mut used = 0.0;
        for (n, width) in widths {
            if used + width > w - 16.0 && !rows.last().unwrap().is_empty() {
                rows.push(Vec::new());
                used = 0.0;
            }
            rows.last_mut().unwrap().push((n, width));
            used += width;
        }
        let height = row_height * rows.len() as f32 + 8.0;
        let mut out = Vec::new();
        for (r, row) in rows.iter().enumerate() {
            let total: f32 = row.iter().map(|e| e.1).sum::<f32>() - 18.0 * self.ui_scale;
            let mut cx = x + 0.5 * (w - total);
            let cy = y + h - height + row_height * (r as f32 + 0.5);
            for &(n, width) in row {
                out.push((n, [cx.round(), cy.round()]));
                cx += width;
            }
        }
        (out, height)
    }

    /// The panel's view: its content's bounds fitted to its plot area, centred, aspect kept.
    pub fn view(&self) -> Result<View, CurveError> {
        let (lo, hi) = bounds(self)?;
        let [ax, ay, aw, ah] = self.plot_area();
        let size = (hi - lo).max(DVec2::splat(1e-12));
        let scale = (aw / size.x).min(ah / size.y);
        let centre = 0.5 * (lo + hi);
        let pixel_centre = DVec2::new(ax + 0.5 * aw, ay + 0.5 * ah);
        Ok(View {
            scale,
            offset: DVec2::new(
                pixel_centre.x - centre.x * scale,
                pixel_centre.y + centre.y * scale,
            ),
        })
    }
}

/// A curve to tessellate: the curve, its style record and its panel's view.
type ToTessellate = (Curve, u32, View);

impl Picture {
    /// Lays the picture out into GPU records; an error where a curve has no segments.
    pub(crate) fn layout(&self) -> Result<Layout, CurveError> {
        let mut l = Layout::default();
        let mut tessellated = Vec::new();
        for panel in &self.panels {
            let view = panel.view()?;
            l.views.push(view);
            l.panel(panel, view, &mut tessellated);
        }
        l.world_tolerance = self.tolerance.map(|px| {
            let scale = l
                .views
                .iter()
                .map(|v| v.scale)
                .fold(f64::MIN_POSITIVE, f64::max);
            crate::spline::flatten::Tolerance::Pixels {
                pixels: px as f64,
                pixels_per_unit: scale,
            }
        });
        l.place(tessellated, self.samples)?;
        Ok(l)
    }
}

/// A thin line of `colour`, for frames and control polygons.
fn thin(colour: [f32; 4]) -> LineStyle {
    LineStyle {
        colour,
        width: 1.0,
        dash: Vec::new(),
    }
}

impl Layout {
    /// The index of `s`'s style record, added where it is new.
    fn style(&mut self, s: &LineStyle) -> u32 {
        let r = style_record(s);
        match self.styles.iter().position(|x| *x == r) {
            Some(i) => i as u32,
            None => {
                self.styles.push(r);
                (self.styles.len() - 1) as u32
            }
        }
    }

    /// One panel's overlays (frame, title, control polygons, knot dots, legend), and its curves
    /// onto `tessellated`.
    fn panel(&mut self, panel: &Panel, view: View, tessellated: &mut Vec<ToTessellate>) {
        let px = |k: &DVec4| view.to_pixel(k.truncate().truncate());
        let [x, y, w, h] = panel.rect;
        if panel.frame {
            let s = self.style(&thin(FRAME));
            let corners = [(x, y), (x + w, y), (x + w, y + h), (x, y + h)]
                .map(|(a, b)| DVec2::new(a as f64 + 0.5, b as f64 + 0.5));
            push_polyline(&mut self.overlay, &corners, s, true);
        }
        if let Some(title) = &panel.title {
            self.labels.push(Label {
                text: title.clone(),
                at: [x + 0.5 * w, y + 0.6 * TITLE_SIZE * panel.ui_scale],
                size: TITLE_SIZE * panel.ui_scale,
                colour: INK,
                anchor: Anchor::TopCentre,
            });
        }
        for pc in &panel.curves {
            if panel.show_polygon {
                let s = self.style(&thin(GREY));
                let pts: Vec<DVec2> = pc.curve.knots.iter().map(px).collect();
                let closed = pc.curve.ends == crate::spline::Ends::Closed;
                push_polyline(&mut self.overlay, &pts, s, closed);
            }
            let style = self.style(&pc.style);
            tessellated.push((pc.curve.clone(), style, view));
        }
        if panel.show_knots {
            let mut seen: Vec<DVec2> = Vec::new();
            for pc in &panel.curves {
                for k in &pc.curve.knots {
                    let p = px(k);
                    if seen.iter().any(|q| q.distance(p) < 0.5) {
                        continue;
                    }
                    seen.push(p);
                    self.dots.push(Dot {
                        centre: p.as_vec2().to_array(),
                        radius: 3.5 * panel.ui_scale,
                        _pad: 0.0,
                        colour: INK,
                    });
                }
            }
        }
        // The legend: a sample stroke and the label of each labelled curve.
        for (n, [lx, ly]) in panel.legend().0 {
            let pc = &panel.curves[n];
            let s = self.style(&pc.style);
            let a = DVec2::new(lx as f64, ly as f64 + 0.5);
            let sample = LEGEND_SAMPLE * panel.ui_scale;
            let b = a + DVec2::new(sample as f64, 0.0);
            push_polyline(&mut self.overlay, &[a, b], s, false);
            self.labels.push(Label {
                text: pc.label.clone().unwrap_or_default(),
                at: [lx + sample + 6.0 * panel.ui_scale, ly],
                size: LEGEND_SIZE * panel.ui_scale,
                colour: INK,
                anchor: Anchor::MiddleLeft,
            });
        }
    }

    /// Each curve's vertex range, in the order tessellated: `samples` per segment, or the
    /// adaptive counts of [`Layout::world_tolerance`].
    fn place(&mut self, tessellated: Vec<ToTessellate>, samples: u32) -> Result<(), CurveError> {
        // Counts in u64, refused past what the GPU's 32-bit indices address.
        let too_many = |what: &str, n: u64| CurveError::TooManyVertices {
            what: what.to_string(),
            count: n,
        };
        let line_base = self.overlay.len() as u64;
        let mut first_vertex = 0u64;
        for (curve, style, view) in tessellated {
            // The GPU's adaptive counts are the CPU's, so the picture's vertices are known here
            // (until its knots move: then the GPU's own draws say where each curve is).
            let count: u64 = match self.world_tolerance {
                Some(t) => {
                    crate::spline::flatten::counts(&curve, t)?
                        .iter()
                        .map(|&n| n as u64)
                        .sum::<u64>()
                        + 1
                }
                None => curve.segment_count()? as u64 * samples as u64 + 1,
            };
            let end = first_vertex + count;
            if line_base + end > u32::MAX as u64 {
                return Err(too_many("line vertices", line_base + end));
            }
            self.prep.push(PrepCurve {
                curve: self.prep.len() as u32,
                style,
                line_base: line_base as u32,
                _pad: 0,
                transform: [
                    view.scale as f32,
                    -view.scale as f32,
                    view.offset.x as f32,
                    view.offset.y as f32,
                ],
            });
            self.curves.push(curve);
            first_vertex = end;
        }
        self.vertices = first_vertex;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Basis, Ends};

    fn panel() -> Panel {
        let knots = [(0.0, 0.0), (1.0, 2.0), (3.0, 2.0), (4.0, 0.0)]
            .map(|(x, y)| DVec4::new(x, y, 0.0, 1.0))
            .to_vec();
        Panel {
            rect: [0.0, 0.0, 400.0, 300.0],
            title: Some("t".into()),
            curves: vec![PlotCurve {
                curve: Curve::new(knots, Basis::catmull_rom(), Ends::Pinned),
                style: LineStyle::default(),
                label: Some("catmull-rom".into()),
            }],
            show_knots: true,
            show_polygon: true,
            frame: true,
            ui_scale: 1.0,
        }
    }

    #[test]
    fn view_fits_content_inside_the_plot_area_with_y_up() {
        let p = panel();
        let v = p.view().unwrap();
        let [ax, ay, aw, ah] = p.plot_area();
        for k in &p.curves[0].curve.knots {
            let q = v.to_pixel(k.truncate().truncate());
            assert!(
                q.x >= ax - 1e-9
                    && q.x <= ax + aw + 1e-9
                    && q.y >= ay - 1e-9
                    && q.y <= ay + ah + 1e-9
            );
        }
        assert!(v.to_pixel(DVec2::new(0.0, 2.0)).y < v.to_pixel(DVec2::ZERO).y);
    }

    #[test]
    fn layout_links_overlays_and_counts_vertices() {
        let pic = Picture {
            width: 400,
            height: 300,
            background: [1.0; 4],
            samples: 8,
            tolerance: None,
            panels: vec![panel()],
        };
        let l = pic.layout().unwrap();
        // frame (5) + polygon (4) + legend sample (2)
        assert_eq!(l.overlay.len(), 11);
        assert_eq!(l.overlay[4].next, NONE);
        assert_eq!(l.overlay[5].prev, NONE);
        assert_eq!(l.prep[0].line_base, 11);
        assert_eq!(l.vertices, 3 * 8 + 1);
        assert_eq!(l.dots.len(), 4);
        assert_eq!(l.labels.len(), 2);
    }
}
