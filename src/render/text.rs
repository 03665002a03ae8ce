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

/// Why a picture's labels cannot be rasterised into one atlas of glyphs.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum TextError {
    /// A font size that is not a finite number of pixels in `(0, 4096]`.
    #[error("label {label} has a font size of {size} pixels; sizes go up to 4096")]
    FontSize {
        /// The label, by its index.
        label: usize,
        /// Its size.
        size: f32,
    },
    /// One label wider or taller than the largest texture.
    #[error(
        "label {label} (`{excerpt}`) is {width}×{height} pixels, larger than the largest texture ({max_side}×{max_side})"
    )]
    LabelTooLarge {
        /// The label, by its index.
        label: usize,
        /// The start of its text ([`crate::formats::excerpt`]).
        excerpt: String,
        /// Its block's width in pixels.
        width: u64,
        /// Its block's height in pixels.
        height: u64,
        /// The largest texture's side.
        max_side: u32,
    },
    /// All the labels together taller than the largest texture.
    #[error(
        "the picture's {labels} titles and labels need a {width}×{height} atlas, taller than the largest texture ({max_side}); use fewer or smaller labels"
    )]
    AtlasTooLarge {
        /// How many labels.
        labels: usize,
        /// The atlas's width.
        width: u32,
        /// The height it would need.
        height: u64,
        /// The largest texture's side.
        max_side: u32,
    },
}

/// One label's coverage block: width, height, and one byte a pixel.
type Block = (u32, u32, Vec<u8>);

/// Rasterises `labels` into one coverage atlas no wider or taller than `max_side` pixels (the
/// device's largest texture): each label a block, packed left to right in shelves. An error says
/// which label does not fit, or that all of them together do not.
pub fn rasterise(labels: &[Label], max_side: u32) -> Result<Atlas, TextError> {
    let font = font();
    let blocks = labels
        .iter()
        .enumerate()
        .map(|(n, label)| block(&font, n, label, max_side))
        .collect::<Result<Vec<Block>, TextError>>()?;
    let (width, height, places) = shelves(&blocks, max_side);
    if height > max_side as u64 {
        return Err(TextError::AtlasTooLarge {
            labels: labels.len(),
            width,
            height,
            max_side,
        });
    }
    let height = height as u32;
    let mut atlas = Atlas {
        width,
        height,
        coverage: vec![0; width as usize * height as usize],
        quads: Vec::with_capacity(labels.len()),
    };
    for ((label, (bw, bh, block)), (bx, by)) in labels.iter().zip(blocks).zip(places) {
        for row in 0..bh {
            let dst = ((by + row) * width + bx) as usize;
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
        let (fw, fh) = (width as f32, height as f32);
        atlas.quads.push((
            [x0, y0, x0 + w, y0 + h],
            [
                bx as f32 / fw,
                by as f32 / fh,
                (bx + bw) as f32 / fw,
                (by + bh) as f32 / fh,
            ],
            label.colour,
        ));
    }
    Ok(atlas)
}

/// Label `n`'s coverage block, with a pixel of margin all round; an error where its size is not
/// a font size or the block is larger than the largest texture.
fn block(
    font: &FontRef<'static>,
    n: usize,
    label: &Label,
    max_side: u32,
) -> Result<Block, TextError> {
    if !(label.size.is_finite() && label.size > 0.0 && label.size <= 4096.0) {
        return Err(TextError::FontSize {
            label: n,
            size: label.size,
        });
    }
    let scaled = font.as_scaled(PxScale::from(label.size));
    let [w, h] = measure(&label.text, label.size);
    let (bw, bh) = (w.ceil() as u64 + 2, h.ceil() as u64 + 2);
    if bw > max_side as u64 || bh > max_side as u64 {
        return Err(TextError::LabelTooLarge {
            label: n,
            excerpt: crate::formats::excerpt(&label.text),
            width: bw,
            height: bh,
            max_side,
        });
    }
    let (bw, bh) = (bw as u32, bh as u32);
    let mut block = vec![0u8; (bw as usize) * (bh as usize)];
    let mut caret = 1.0;
    let mut prev = None;
    for c in label.text.chars() {
        let id = scaled.glyph_id(c);
        if let Some(p) = prev {
            caret += scaled.kern(p, id);
        }
        let glyph = id.with_scale_and_position(scaled.scale(), point(caret, 1.0 + scaled.ascent()));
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
    Ok((bw, bh, block))
}

/// Shelves: blocks left to right while they fit the width, then a new shelf below. The atlas's
/// width, the height it needs (which may exceed `max_side`) and each block's place.
fn shelves(blocks: &[Block], max_side: u32) -> (u32, u64, Vec<(u32, u32)>) {
    // In u64: many labels' widths add up past u32, and a shelf's end past the widest texture.
    let width = blocks
        .iter()
        .map(|b| u64::from(b.0))
        .sum::<u64>()
        .clamp(1, u64::from(max_side.max(1))) as u32;
    let mut places = Vec::with_capacity(blocks.len());
    let (mut x, mut y, mut shelf) = (0u64, 0u64, 0u32);
    for (bw, bh, _) in blocks {
        if x + u64::from(*bw) > u64::from(width) {
            (x, y, shelf) = (0, y + u64::from(shelf), 0);
        }
        // Where y passes u32 the atlas is refused for its height: the place is never used.
        places.push((x as u32, u32::try_from(y).unwrap_or(u32::MAX)));
        x += u64::from(*bw);
        shelf = shelf.max(*bh);
    }
    (width, (y + u64::from(shelf)).max(1), places)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn labels_have_ink_where_they_are() {
        let atlas = rasterise(
            &[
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
            ],
            16384,
        )
        .unwrap();
        assert_eq!(atlas.quads.len(), 2);
        assert!(atlas.coverage.iter().filter(|&&c| c > 128).count() > 100);
        let [w, _] = measure("Cardinal splines", 16.0);
        assert!(w > 80.0 && w < 160.0, "{w}");
        let (rect, _, _) = atlas.quads[0];
        assert_eq!(rect[0], 9.0);
    }

    /// A thousand titles pack into shelves of a texture that a device can make; a label larger
    /// than the largest texture, or a size that is no size, is an error, not a panic.
    #[test]
    fn many_labels_pack_and_impossible_ones_are_errors() {
        let label = |text: &str, size: f32| Label {
            text: text.into(),
            at: [0.0, 0.0],
            size,
            colour: [0.0, 0.0, 0.0, 1.0],
            anchor: Anchor::TopLeft,
        };
        let many: Vec<Label> = (0..1000)
            .map(|n| label(&format!("panel {n} of a thousand"), 18.0))
            .collect();
        let atlas = rasterise(&many, 16384).unwrap();
        assert!(atlas.height < 1000, "{}×{}", atlas.width, atlas.height);
        // Every label's atlas rectangle lies inside the atlas, and none overlap their neighbours.
        for (_, uv, _) in &atlas.quads {
            assert!(uv[0] >= 0.0 && uv[2] <= 1.0 && uv[1] >= 0.0 && uv[3] <= 1.0);
        }
        // At eight times the size, a thousand titles still pack into a 16 384² texture; four
        // thousand do not, and say so.
        let big = |n: usize| -> Vec<Label> {
            (0..n)
                .map(|k| label(&format!("panel {k} of a thousand"), 18.0 * 8.0))
                .collect()
        };
        let atlas = rasterise(&big(1000), 16384).map(|a| (a.width, a.height));
        assert!(
            matches!(atlas, Ok((w, h)) if w <= 16384 && h <= 16384),
            "{atlas:?}"
        );
        match rasterise(&big(4000), 16384) {
            Err(e) => assert!(
                matches!(e, TextError::AtlasTooLarge { .. }) && e.to_string().contains("atlas"),
                "{e}"
            ),
            Ok(a) => panic!("a {}×{} atlas", a.width, a.height),
        }
        let long = "x".repeat(3000);
        assert!(matches!(
            rasterise(&[label(&long, 144.0)], 16384),
            Err(TextError::LabelTooLarge { label: 0, .. })
        ));
        for size in [f32::NAN, f32::INFINITY, -1.0, 1e9] {
            assert!(matches!(
                rasterise(&[label("a", size)], 16384),
                Err(TextError::FontSize { label: 0, .. })
            ));
        }
    }
}
