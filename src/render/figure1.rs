//! The memo's Figure 1: four spline families swept through the same six knots.
//!
//! "Each of the illustrations uses the same set of six knots and varies one of the parameters of
//! the family from 0 to 1 in steps of 1/4. Curves drawn with longer dashed lines correspond to
//! larger parameter values, with the solid curve showing the parameter set to 1." Upper left:
//! tensed B-splines, `g2 = 0(.25)1`; upper right: Cardinal splines, `c = 0(.25)1`; lower left:
//! t-splines, `t1 = 0(.25)1`, `t2 = .5`; lower right: d-splines, `d1 = 0(.25)1`, `d2 = .5`.
//! The curves are pinned, so that each runs through all six knots.

use super::{LineStyle, Panel, Picture, PlotCurve};
use crate::formats::knot_file;
use crate::{Basis, Curve, Ends};

/// The six knots, `assets/six-knots.json`, built into the crate so the figure needs no files.
pub const SIX_KNOTS: &str = include_str!("../../assets/six-knots.json");

/// The parameter values of every panel.
pub const VALUES: [f64; 5] = [0.0, 0.25, 0.5, 0.75, 1.0];

/// Dash patterns (pixels) for the five values: longer dashes for larger values, solid for 1.
pub const DASHES: [&[f32]; 5] = [&[2.0, 4.0], &[6.0, 5.0], &[12.0, 5.0], &[22.0, 6.0], &[]];

/// Colours for the five values, dark blue to dark red, so that the sweep also reads by hue.
pub const COLOURS: [[f32; 4]; 5] = [
    [0.16, 0.24, 0.62, 1.0],
    [0.13, 0.52, 0.71, 1.0],
    [0.22, 0.60, 0.33, 1.0],
    [0.86, 0.50, 0.12, 1.0],
    [0.72, 0.12, 0.15, 1.0],
];

/// A panel of the figure: its title, the swept parameter's name, and the family as a function of it.
type Sweep = (
    &'static str,
    &'static str,
    fn(f64) -> Result<Basis, crate::BasisError>,
);

/// The four panels.
fn families() -> [Sweep; 4] {
    [
        ("Tensed B-splines", "g2", Basis::tense_bspline),
        ("Cardinal splines", "c", Basis::cardinal),
        ("t-splines, t2 = .5", "t1", |v| Basis::tspline(v, 0.5)),
        ("d-splines, d2 = .5", "d1", |v| Basis::dspline(v, 0.5)),
    ]
}

/// Figure 1 on a canvas of `width × height` pixels.
pub fn picture(width: u32, height: u32) -> Picture {
    let knots = knot_file::parse(SIX_KNOTS, knot_file::Format::Json)
        .expect("the bundled knots parse")
        .remove(0)
        .knots;
    let (w, h) = (width as f32 / 2.0, height as f32 / 2.0);
    // Text, dots and strokes scale with the canvas, 1 at the default 1200 × 900.
    let ui = (width as f32 / 1200.0)
        .min(height as f32 / 900.0)
        .clamp(0.6, 3.0);
    let line = (2.0 * ui).max(1.2);
    let panels = families()
        .into_iter()
        .enumerate()
        .map(|(n, (title, param, family))| Panel {
            rect: [(n % 2) as f32 * w, (n / 2) as f32 * h, w, h],
            title: Some(title.to_string()),
            curves: VALUES
                .iter()
                .enumerate()
                .map(|(k, &v)| PlotCurve {
                    curve: Curve::new(
                        knots.clone(),
                        family(v).expect("every family is defined on 0..=1"),
                        Ends::Pinned,
                    ),
                    style: LineStyle {
                        colour: COLOURS[k],
                        width: line,
                        dash: DASHES[k].iter().map(|d| d * line / 1.5).collect(),
                    },
                    label: Some(format!("{param} = {v}")),
                })
                .collect(),
            show_knots: true,
            show_polygon: true,
            frame: true,
            ui_scale: ui,
        })
        .collect();
    Picture {
        width,
        height,
        background: [1.0, 1.0, 1.0, 1.0],
        samples: 48,
        tolerance: None,
        panels,
    }
}
