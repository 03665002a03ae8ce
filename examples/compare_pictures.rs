//! Compares two pictures with NVIDIA's FLIP: `cargo run --release --example compare_pictures -- REFERENCE.png TEST.png`.
//!
//! The reference may be larger than the test picture by a whole factor in each direction (a
//! supersampled rendering of the same scene): it is box-filtered down to the test's size first.
//! Prints the mean FLIP error (0: the same picture; `assets/golden/` pictures are compared at
//! 0.005) and, with a third path, writes the error map there.

use std::io::Write as _;
use std::process::ExitCode;

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    if !(2..=3).contains(&args.len()) {
        let _ = writeln!(
            std::io::stderr().lock(),
            "usage: compare_pictures REFERENCE.png TEST.png [ERROR-MAP.png]"
        );
        return ExitCode::from(2);
    }
    match compare(&args[0], &args[1], args.get(2)) {
        Ok(mean) => {
            let _ = writeln!(std::io::stdout().lock(), "{mean:.6}");
            ExitCode::SUCCESS
        }
        Err(e) => {
            let _ = writeln!(std::io::stderr().lock(), "compare_pictures: {e}");
            ExitCode::from(2)
        }
    }
}

fn compare(reference: &str, test: &str, map: Option<&String>) -> Result<f32, String> {
    let open = |p: &str| {
        image::open(p)
            .map(|i| i.to_rgb8())
            .map_err(|e| format!("{p}: {e}"))
    };
    let (reference, test) = (open(reference)?, open(test)?);
    let reference = box_down(&reference, test.width(), test.height())?;
    let flip_image =
        |i: &image::RgbImage| nv_flip::FlipImageRgb8::with_data(i.width(), i.height(), i.as_raw());
    let error = nv_flip::flip(
        flip_image(&reference),
        flip_image(&test),
        nv_flip::DEFAULT_PIXELS_PER_DEGREE,
    );
    if let Some(path) = map {
        let lut = error.apply_color_lut(&nv_flip::magma_lut());
        image::RgbImage::from_raw(lut.width(), lut.height(), lut.to_vec())
            .ok_or("the error map has the wrong size")?
            .save(path)
            .map_err(|e| format!("{path}: {e}"))?;
    }
    Ok(nv_flip::FlipPool::from_image(&error).mean())
}

/// `image` averaged over `k × l` blocks down to `width × height` (each channel in its own
/// encoding, as the pictures are written).
pub fn box_down(
    image: &image::RgbImage,
    width: u32,
    height: u32,
) -> Result<image::RgbImage, String> {
    let (w, h) = image.dimensions();
    if width == 0 || height == 0 || w % width != 0 || h % height != 0 {
        return Err(format!(
            "the reference is {w}×{h}, not a whole multiple of the test's {width}×{height}"
        ));
    }
    let (k, l) = (w / width, h / height);
    let mut out = image::RgbImage::new(width, height);
    for (x, y, p) in out.enumerate_pixels_mut() {
        let mut sum = [0u32; 3];
        for j in 0..l {
            for i in 0..k {
                let q = image.get_pixel(x * k + i, y * l + j);
                for c in 0..3 {
                    sum[c] += q[c] as u32;
                }
            }
        }
        let n = k * l;
        *p = image::Rgb(sum.map(|s| ((s + n / 2) / n) as u8));
    }
    Ok(out)
}
