//! What a groom is drawn as: a perspective [`Camera`], a light, colours ([`HairStyle`]), and the pixel tolerance of adaptive strands.

use super::Groom;
use super::cores::on_every_core;
use super::records::Frame;
use crate::gpu::BatchError;
use crate::spline::{Curve, Tolerance};
use glam::{DMat4, DVec3, DVec4};

/// A perspective camera, `y` up by default.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Camera {
    /// Where it is.
    pub eye: DVec3,
    /// What it looks at.
    pub target: DVec3,
    /// Which way is up.
    pub up: DVec3,
    /// The vertical field of view, degrees.
    pub fov_y: f64,
    /// The near plane's distance.
    pub near: f64,
    /// The far plane's distance.
    pub far: f64,
}

impl Camera {
    /// A camera that frames the box `lo..hi` from `direction` (from the box's centre towards the
    /// eye): [`Camera::fit`] to the box's corners.
    pub fn framing(lo: DVec3, hi: DVec3, direction: DVec3, aspect: f64) -> Camera {
        let corners = (0..8).map(|i| {
            DVec3::new(
                if i & 1 == 0 { lo.x } else { hi.x },
                if i & 2 == 0 { lo.y } else { hi.y },
                if i & 4 == 0 { lo.z } else { hi.z },
            )
        });
        Camera::fit(lo, hi, corners, direction, aspect)
    }

    /// A camera with a 30° field of view that looks at the centre of the box `lo..hi` from
    /// `direction` (towards the eye), as near as it can while every one of `points` stays in view
    /// with a 4% margin, with near and far planes around the box.
    pub fn fit(
        lo: DVec3,
        hi: DVec3,
        points: impl IntoIterator<Item = DVec3>,
        direction: DVec3,
        aspect: f64,
    ) -> Camera {
        let fov_y: f64 = 30.0;
        let centre = 0.5 * (lo + hi);
        let back = direction.normalize_or(DVec3::Z);
        let up = if back.cross(DVec3::Y).length() > 1e-6 {
            DVec3::Y
        } else {
            DVec3::Z
        };
        let right = up.cross(back).normalize();
        let up_c = back.cross(right);
        let tan_v = (fov_y.to_radians() / 2.0).tan() / 1.04;
        let tan_h = tan_v * aspect;
        // A point p (from the centre) is in view from distance d when |p·right| ≤ (d − p·back)·tan_h,
        // and likewise upwards.
        let mut distance: f64 = 1e-9;
        for q in points {
            let p = q - centre;
            distance = distance
                .max(p.dot(back) + p.dot(right).abs() / tan_h)
                .max(p.dot(back) + p.dot(up_c).abs() / tan_v);
        }
        let radius = (0.5 * (hi - lo).length()).max(1e-9);
        // No points, or all in one place: stand off by the box's size instead.
        let distance = distance.max(1.05 * radius);
        Camera {
            eye: centre + back * distance,
            target: centre,
            up,
            fov_y,
            near: (distance - radius * 1.5).max(distance * 1e-3),
            far: distance + radius * 1.5,
        }
    }

    /// World to clip space for a target of this aspect ratio (width / height), wgpu's depth range 0..1.
    pub fn view_proj(&self, aspect: f64) -> DMat4 {
        // Right-handed, looking down −z in view space (glam 0.34 has no projection helpers).
        let f = (self.target - self.eye).normalize_or(-DVec3::Z);
        let s = f.cross(self.up).normalize_or(DVec3::X);
        let u = s.cross(f);
        let view = DMat4::from_cols(
            DVec4::new(s.x, u.x, -f.x, 0.0),
            DVec4::new(s.y, u.y, -f.y, 0.0),
            DVec4::new(s.z, u.z, -f.z, 0.0),
            DVec4::new(-s.dot(self.eye), -u.dot(self.eye), f.dot(self.eye), 1.0),
        );
        // clip.w is the view depth, and depth runs 0 at the near plane to 1 at the far one.
        let h = 1.0 / (self.fov_y.to_radians() / 2.0).tan();
        let r = self.far / (self.near - self.far);
        let proj = DMat4::from_cols(
            DVec4::new(h / aspect, 0.0, 0.0, 0.0),
            DVec4::new(0.0, h, 0.0, 0.0),
            DVec4::new(0.0, 0.0, r, -1.0),
            DVec4::new(0.0, 0.0, r * self.near, 0.0),
        );
        proj * view
    }
}

/// Colours and the narrowest ribbon; RGB in `[0, 1]`, written to the image as given.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HairStyle {
    /// The colour at the root.
    pub root: [f32; 3],
    /// The colour at the tip.
    pub tip: [f32; 3],
    /// The primary (light-coloured) and secondary (hair-coloured) highlights' strengths.
    pub highlights: [f32; 2],
    /// The background's top and bottom.
    pub background: [[f32; 3]; 2],
    /// The head's colour.
    pub skin: [f32; 3],
    /// Ribbons thinner than this many pixels are drawn this wide, fainter by the difference.
    pub min_width_px: f32,
}

impl Default for HairStyle {
    fn default() -> Self {
        HairStyle {
            root: [0.13, 0.07, 0.035],
            tip: [0.62, 0.42, 0.22],
            highlights: [0.5, 0.22],
            background: [[0.16, 0.17, 0.2], [0.045, 0.045, 0.055]],
            skin: [0.42, 0.29, 0.22],
            min_width_px: 1.0,
        }
    }
}

/// What to draw the groom as: the canvas, the camera, the light and the style.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HairScene {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// Samples per segment of every strand (unless `tolerance` is set).
    pub samples: u32,
    /// Adaptive tessellation instead: every strand's centre line within this many pixels of the
    /// curve on screen ([`HairScene::world_tolerances`] says how that becomes world units).
    pub tolerance: Option<f32>,
    /// The camera.
    pub camera: Camera,
    /// The unit direction towards the (distant) light.
    pub light: DVec3,
    /// Colours.
    pub style: HairStyle,
}

impl HairScene {
    /// A scene that frames `groom` (its strands, its meshes and its head) on a `width × height`
    /// canvas from behind on the right, slightly above (the procedural groom's face is towards
    /// `+z`), lit from the upper left of the camera.
    pub fn framing(groom: &Groom, width: u32, height: u32, samples: u32) -> HairScene {
        let (lo, hi) = groom.bounds();
        let aspect = width as f64 / height.max(1) as f64;
        // Fitted to the knots, the meshes and the head, which fill the picture better than their
        // box.
        let direction = DVec3::new(1.0, 0.35, -0.55);
        let camera = Camera::fit(lo, hi, groom.framed_points(), direction, aspect);
        let forward = (camera.target - camera.eye).normalize();
        let right = forward.cross(camera.up).normalize();
        let light = (-0.55 * right + 0.75 * camera.up - 0.55 * forward).normalize();
        HairScene {
            width,
            height,
            samples,
            tolerance: None,
            camera,
            light,
            style: HairStyle::default(),
        }
    }

    /// The widest any of `strands` is drawn, in pixels, as the hair shader measures a width:
    /// `f·w/z` for world width `w` at view depth `z`, `f` the focal length in pixels. Each point
    /// of a segment is a convex combination of its exact Bézier control points (widths included),
    /// and the ratio `Σλᵢwᵢ / Σλᵢzᵢ` of two such combinations is at most the largest `wᵢ/zᵢ`; so
    /// the largest over the control points bounds the curve (depths taken at least at the near
    /// plane, nearer being clipped; a strand wholly outside the near and far planes is never drawn
    /// and counts for nothing). `None` where a strand has no segments.
    pub(crate) fn widest_strand_px(&self, strands: &[Curve]) -> Option<f64> {
        let forward = (self.camera.target - self.camera.eye).normalize_or(-DVec3::Z);
        let focal =
            self.height.max(1) as f64 / (2.0 * (self.camera.fov_y.to_radians() / 2.0).tan());
        let (near, far) = (self.camera.near, self.camera.far);
        let widest = |c: &Curve| -> Option<f64> {
            let beziers = crate::spline::bezier::curve_to_beziers(c).ok()?;
            let (mut nearest, mut farthest, mut ratio) = (f64::INFINITY, f64::NEG_INFINITY, 0.0);
            for p in beziers.iter().flatten() {
                let z = (p.truncate() - self.camera.eye).dot(forward);
                (nearest, farthest) = (nearest.min(z), farthest.max(z));
                ratio = f64::max(ratio, p.w.abs() / z.max(near));
            }
            Some(match farthest >= near && nearest <= far {
                true => focal * ratio,
                false => 0.0,
            })
        };
        // A strand's Bézier points take as long as its tessellation on the CPU: on every core.
        on_every_core(strands.len(), |n| widest(&strands[n]))
            .into_iter()
            .try_fold(0.0, |w, s| Some(f64::max(w, s?)))
    }

    /// The world tolerance of each of `strands` that keeps it within [`HairScene::tolerance`]
    /// pixels on screen (`None` without one), for this camera.
    ///
    /// A point at view depth `z` and off-axis image position `p` (in units of the focal length)
    /// projects through `(x/z, y/z)`, whose Jacobian has norm `√(1 + |p|²) / z`; so within the
    /// picture, where `|p| ≤ tan(fov/2)·√(1 + aspect²)` (the corner), a world distance `d` at depth
    /// at least `z` spans at most `f·d·√(1 + |p|²)/(z − d)` pixels (`f` the focal length in
    /// pixels, `z − d` the nearest the displaced point can be). A strand's nearest depth `z` is
    /// taken over its exact Bézier control points, whose convex hull holds the curve (and every
    /// polyline through its points), and is at least the near plane (nearer is clipped). Solving
    /// `f·d·k/(z − d) = tol` gives `d = tol·z / (f·k + tol)`: far strands get coarser tolerances
    /// than near ones, and a strand wholly outside the near and far planes, which is never drawn,
    /// gets one sample a segment. This bounds the centre lines; a ribbon's edges add the
    /// interpolated width, which is not a distance on the curve. A strand without segments is an
    /// error that names it, and so is a tolerance that is not positive and finite.
    pub fn world_tolerances(
        &self,
        strands: &[Curve],
    ) -> Result<Option<Vec<Tolerance>>, BatchError> {
        let Some(pixels) = self.tolerance else {
            return Ok(None);
        };
        if !(pixels > 0.0 && pixels.is_finite()) {
            return Err(BatchError::Tolerance(pixels as f64));
        }
        let forward = (self.camera.target - self.camera.eye).normalize_or(-DVec3::Z);
        let tan = (self.camera.fov_y.to_radians() / 2.0).tan();
        let focal = self.height.max(1) as f64 / (2.0 * tan);
        let aspect = self.width as f64 / self.height.max(1) as f64;
        let k = (1.0 + tan * tan * (1.0 + aspect * aspect)).sqrt();
        let (near, far) = (self.camera.near, self.camera.far);
        let mut out = Vec::with_capacity(strands.len());
        for (index, c) in strands.iter().enumerate() {
            let beziers = crate::spline::bezier::curve_to_beziers(c)
                .map_err(|source| BatchError::Curve { index, source })?;
            let (nearest, farthest) =
                beziers
                    .iter()
                    .flatten()
                    .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| {
                        let z = (p.truncate() - self.camera.eye).dot(forward);
                        (lo.min(z), hi.max(z))
                    });
            out.push(if farthest < near || nearest > far {
                // Clipped whole, never drawn: a tolerance far above any strand's size, one sample
                // a segment (and still one the GPU counts with exactly, Tolerance::is_valid).
                Tolerance::World(1e12)
            } else {
                Tolerance::Pixels {
                    pixels: pixels as f64,
                    pixels_per_unit: (focal * k + pixels as f64) / nearest.max(near),
                }
            });
        }
        Ok(Some(out))
    }

    /// The uniforms for a pass of `samples` samples a pixel (one: the head's edge is filtered in
    /// the shader), the strands drawn in their own colours where `coloured`.
    pub(crate) fn frame(&self, head: Option<(DVec3, f64)>, samples: u32, coloured: bool) -> Frame {
        let aspect = self.width as f64 / self.height.max(1) as f64;
        let vp = self.camera.view_proj(aspect);
        let m = |m: DMat4| m.as_mat4().to_cols_array_2d();
        let rgb = |c: [f32; 3], a: f32| [c[0], c[1], c[2], a];
        let pixel = 2.0 * (self.camera.fov_y.to_radians() / 2.0).tan() / self.height.max(1) as f64;
        let (centre, radius) = head.unwrap_or((DVec3::ZERO, 0.0));
        let s = &self.style;
        Frame {
            view_proj: m(vp),
            inv_view_proj: m(vp.inverse()),
            eye: self.camera.eye.as_vec3().extend(pixel as f32).to_array(),
            light: self
                .light
                .normalize_or(DVec3::Y)
                .as_vec3()
                .extend(s.min_width_px)
                .to_array(),
            root: rgb(s.root, s.highlights[0]),
            tip: rgb(s.tip, s.highlights[1]),
            sky_top: rgb(s.background[0], 1.0),
            sky_bottom: rgb(s.background[1], 1.0),
            head: centre.as_vec3().extend(radius as f32).to_array(),
            skin: rgb(s.skin, 1.0),
            viewport: [
                self.width as f32,
                self.height as f32,
                if samples > 1 { 0.0 } else { 1.0 },
                if coloured { 1.0 } else { 0.0 },
            ],
        }
    }
}
