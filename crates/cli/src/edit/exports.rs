//! The editor's exports: the curves as SVG, as a USD stage and as PNG, made by the functions `matspline svg`, `usd` and `render` call.

use super::api::BadRequest;
use super::model::Built;
use matspline::formats::usd::{self, StageFormat, StageOptions};
use matspline::render::{LineStyle, Panel, Picture, PlotCurve};
use matspline::spline::bezier;

/// `POST /api/export/svg`: the exact cubic Bézier SVG paths, as `matspline svg` writes them.
pub fn svg(curves: &[Built]) -> Result<String, BadRequest> {
    let list: Vec<_> = curves.iter().map(|c| c.curve.clone()).collect();
    bezier::to_svg(&list).map_err(BadRequest::new)
}

/// `POST /api/export/usd`: a text USD stage of exact Bézier BasisCurves, as `matspline usd`
/// writes one prim of a knot file's curves (`/World/curves`).
pub fn usda(curves: &[Built]) -> Result<Vec<u8>, BadRequest> {
    let list: Vec<_> = curves.iter().map(|c| c.curve.clone()).collect();
    let families: Vec<Option<String>> = curves.iter().map(|c| Some(c.spec.clone())).collect();
    let colours: Vec<_> = curves.iter().map(|c| c.colour.clone()).collect();
    let prim = usd::bezier_prim_with("curves", &list, &families)
        .and_then(|p| p.with_colours(&list, &colours))
        .map_err(BadRequest::new)?;
    usd::stage(&[prim], &StageOptions::default(), StageFormat::Usda).map_err(BadRequest::new)
}

/// The page's curve colours, as straight RGBA (`editor.js`'s `COLOURS`).
const COLOURS: [[f32; 4]; 6] = [
    [0.122, 0.373, 0.749, 1.0],
    [0.753, 0.224, 0.169, 1.0],
    [0.153, 0.682, 0.376, 1.0],
    [0.557, 0.267, 0.678, 1.0],
    [0.827, 0.329, 0.0, 1.0],
    [0.086, 0.627, 0.522, 1.0],
];

/// The picture of the curves as the page shows them (knots and control polygon, one colour a
/// curve), 800 × 560 pixels.
pub fn picture(curves: &[Built]) -> Picture {
    let (width, height) = (800, 560);
    let plotted = curves
        .iter()
        .enumerate()
        .map(|(k, c)| PlotCurve {
            curve: c.curve.clone(),
            style: LineStyle {
                colour: COLOURS[k % COLOURS.len()],
                width: 2.5,
                dash: Vec::new(),
            },
            label: Some(c.spec.clone()),
        })
        .collect();
    Picture {
        width,
        height,
        background: [1.0; 4],
        samples: 48,
        tolerance: None,
        panels: vec![Panel {
            rect: [0.0, 0.0, width as f32, height as f32],
            title: None,
            curves: plotted,
            show_knots: true,
            show_polygon: true,
            frame: false,
            ui_scale: 1.0,
        }],
    }
}

/// `POST /api/export/png`: [`picture`] rendered on the GPU as `matspline render` renders a
/// scene, as PNG bytes. A failure is the command line's (no adapter: status 1's message).
pub fn png(curves: &[Built]) -> Result<Vec<u8>, crate::Failure> {
    use image::ImageEncoder;
    let origins = crate::origins::Origins::numbered("the editor's curves", "curve", curves.len());
    let image = crate::pictures::render_image(&picture(curves), "the editor's export", &origins)?;
    let mut bytes = Vec::new();
    image::codecs::png::PngEncoder::new(&mut bytes)
        .write_image(
            image.as_raw(),
            image.width(),
            image.height(),
            image::ExtendedColorType::Rgba8,
        )
        .map_err(|e| crate::Failure::Other(format!("cannot encode the PNG: {e}")))?;
    Ok(bytes)
}
