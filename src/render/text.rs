//! Text labels rasterised on the CPU into one coverage atlas, for the renderer to draw as quads.
//!
//! Glyph outlines come from `ab_glyph` with the Ubuntu Light font that egui ships in
//! `epaint_default_fonts`, so pictures look the same on every machine without a system font.

use ab_glyph::{Font, FontRef, PxScale, ScaleFont, point};

/// Where a label's anchor point is relative to its text.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Anchor {
    /// The anchor is the top left of the text's box.
    #[default]
    TopLeft,
    /// The anchor is the middle of the left edge.
    MiddleLeft,
    /// The anchor is the top centre.
    TopCentre,
}

/// One line of text at a pixel position.
#[derive(Clone, Debug, PartialEq)]
pub struct Label {
    /// The text, one line.
    pub text: String,
    /// The anchor, in pixels from the canvas's top left.
    pub at: [f32; 2],
    /// The font size in pixels (the em height).
    pub size: f32,
    /// Straight RGBA.
    pub colour: [f32; 4],
    /// How the text sits on the anchor.
    pub anchor: Anchor,
}

/// The rasterised labels: an 8-bit coverage image and, per label, its rectangle on the canvas and
/// in the atlas (normalised coordinates).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Atlas {
    /// Atlas width in pixels.
    pub width: u32,
    /// Atlas height in pixels.
    pub height: u32,
    /// Coverage, row-major, one byte a pixel.
    pub coverage: Vec<u8>,
    /// `(canvas rect [x0, y0, x1, y1], atlas rect [u0, v0, u1, v1], colour)` per label.
    pub quads: Vec<([f32; 4], [f32; 4], [f32; 4])>,
}

fn font() -> FontRef<'static> {
    FontRef::try_from_slice(epaint_default_fonts::UBUNTU_LIGHT).expect("the bundled font parses")
}

/// The width and height in pixels of `text` at `size`.
pub fn measure(text: &str, size: f32) -> [f32; 2] {
    let font = font();
    let scaled = font.as_scaled(PxScale::from(size));
    let mut width = 0.0;
    let mut prev = None;
    for c in text.chars() {
        let id = scaled.glyph_id(c);
        if let Some(p) = prev {
            width += scaled.kern(p, id);
        }
        width += scaled.h_advance(id);
        prev = Some(id);
    }
    [width, scaled.ascent() - scaled.descent()]
}

/// Rasterises `labels` into one atlas, stacking them vertically with a pixel of padding.
pub fn rasterise(labels: &[Label]) -> Atlas {
    let font = font();
    let mut blocks = Vec::with_capacity(labels.len());
    for label in labels {
        let scaled = font.as_scaled(PxScale::from(label.size));
        let [w, h] = measure(&label.text, label.size);
        let (bw, bh) = (w.ceil() as u32 + 2, h.ceil() as u32 + 2);
        let mut block = vec![0u8; (bw * bh) as usize];
        let mut caret = 1.0;
        let mut prev = None;
        for c in label.text.chars() {
            let id = scaled.glyph_id(c);
            if let Some(p) = prev {
                caret += scaled.kern(p, id);
            }
            let glyph =
                id.with_scale_and_position(scaled.scale(), point(caret, 1.0 + scaled.ascent()));
            caret += scaled.h_advance(id);
            prev = Some(id);
            if let Some(outline) = font.outline_glyph(glyph) {
                let b = outline.px_bounds();
                outline.draw(|x, y, c| {
                    let (px, py) = (b.min.x as i64 + x as i64, b.min.y as i64 + y as i64);
                    if px >= 0 && py >= 0 && (px as u32) < bw && (py as u32) < bh {
                        let v = &mut block[(py as u32 * bw + px as u32) as usize];
                        *v = (*v).max((c.clamp(0.0, 1.0) * 255.0).round() as u8);
                    }
                });
            }
        }
        blocks.push((bw, bh, block));
    }
    let width = blocks.iter().map(|b| b.0).max().unwrap_or(1).max(1);
    let height = blocks.iter().map(|b| b.1).sum::<u32>().max(1);
    let mut atlas = Atlas {
        width,
        height,
        coverage: vec![0; (width * height) as usize],
        quads: Vec::with_capacity(labels.len()),
    };
    let mut y = 0;
    for (label, (bw, bh, block)) in labels.iter().zip(blocks) {
        for row in 0..bh {
            let dst = ((y + row) * width) as usize;
            atlas.coverage[dst..dst + bw as usize]
                .copy_from_slice(&block[(row * bw) as usize..((row + 1) * bw) as usize]);
        }
        let (w, h) = (bw as f32, bh as f32);
        let [ax, ay] = label.at;
        let (x0, y0) = match label.anchor {
            Anchor::TopLeft => (ax - 1.0, ay - 1.0),
            Anchor::MiddleLeft => (ax - 1.0, ay - 0.5 * h),
            Anchor::TopCentre => (ax - 0.5 * w, ay - 1.0),
        };
        let (x0, y0) = (x0.round(), y0.round()); // whole pixels keep the glyphs crisp
        let (fw, fh) = (width as f32, atlas.height as f32);
        atlas.quads.push((
            [x0, y0, x0 + w, y0 + h],
            [0.0, y as f32 / fh, w / fw, (y + bh) as f32 / fh],
            label.colour,
        ));
        y += bh;
    }
    atlas
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn labels_have_ink_where_they_are() {
        let atlas = rasterise(&[
            Label {
                text: "Cardinal splines".into(),
                at: [10.0, 20.0],
                size: 16.0,
                colour: [0.0, 0.0, 0.0, 1.0],
                anchor: Anchor::TopLeft,
            },
            Label {
                text: "c = 0.5".into(),
                at: [100.0, 50.0],
                size: 12.0,
                colour: [1.0, 0.0, 0.0, 1.0],
                anchor: Anchor::MiddleLeft,
            },
        ]);
        assert_eq!(atlas.quads.len(), 2);
        assert!(atlas.coverage.iter().filter(|&&c| c > 128).count() > 100);
        let [w, _] = measure("Cardinal splines", 16.0);
        assert!(w > 80.0 && w < 160.0, "{w}");
        let (rect, _, _) = atlas.quads[0];
        assert_eq!(rect[0], 9.0);
    }
}
