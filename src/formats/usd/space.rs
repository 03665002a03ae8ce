//! A prim's local-to-world transform and what it does to points, tangents, normals and widths, computed so that tiny scales keep their directions.

use super::error::{UsdError, fault, fault_of};
use super::values::{When, local_to_world};
use glam::{DMat3, DMat4, DVec3};
use openusd::usd::Prim;

/// Below this, |det| of the linear part (over the product of its columns' lengths) is taken as
/// singular: some direction is scaled to nothing (or to rounding), and normals have no direction.
const SINGULAR: f64 = 1e-12;

/// A prim's local-to-world transform and what it does to points, tangents, normals and widths.
pub(super) struct Space {
    /// Points.
    pub world: DMat4,
    /// The linear part: tangents.
    pub linear: DMat3,
    /// The direction of the inverse transpose (the cofactor matrix of the linear part scaled to
    /// its largest entry, with det's sign): normals, where the transform is invertible.
    normal: Option<DMat3>,
    /// The cube root of |det|: widths (the scale, where it is uniform).
    pub scale: f64,
}

impl Space {
    /// The space of the prim at `at`, its transforms at `when`.
    pub fn of(prim: &Prim, at: &str, when: &When) -> Result<Space, UsdError> {
        let world = local_to_world(prim, when.transforms()).map_err(fault_of(at, ""))?;
        Space::new(world, at)
    }

    /// The space of `world`, the transform of the prim at `at`.
    pub fn new(world: DMat4, at: &str) -> Result<Space, UsdError> {
        if !world.is_finite() {
            return Err(fault(at, "", "its local-to-world transform is not finite"));
        }
        let linear = DMat3::from_mat4(world);
        // Scaled to its largest entry so that neither det nor the cofactors underflow (a scale of
        // 1e-150 has det 1e-450, which is 0 in f64): directions and the relative det are kept.
        let big = linear
            .to_cols_array()
            .iter()
            .fold(0.0f64, |m, x| m.max(x.abs()));
        let unit = if big > 0.0 {
            linear * (1.0 / big)
        } else {
            linear
        };
        let det = unit.determinant();
        let lengths = unit.x_axis.length() * unit.y_axis.length() * unit.z_axis.length();
        let invertible = big > 0.0 && det.abs() > SINGULAR * lengths;
        // cof(M) = det(M)·M⁻ᵀ, with no division: the inverse transpose's direction.
        let cofactor = DMat3::from_cols(
            unit.y_axis.cross(unit.z_axis),
            unit.z_axis.cross(unit.x_axis),
            unit.x_axis.cross(unit.y_axis),
        ) * det.signum();
        Ok(Space {
            world,
            linear,
            normal: invertible.then_some(cofactor),
            scale: big * det.abs().cbrt(),
        })
    }

    /// What takes normals to world space ([`Normals::apply`]), or the error naming the prim at
    /// `at` and its transform where that is singular.
    pub fn normals(&self, at: &str) -> Result<Normals, UsdError> {
        self.normal.map(Normals).ok_or_else(|| self.singular(at))
    }

    /// The error for normals under a singular transform, naming the prim and the transform.
    fn singular(&self, at: &str) -> UsdError {
        let l = self.linear;
        let row = |i: usize| {
            let r = l.row(i);
            format!("[{}, {}, {}]", r.x, r.y, r.z)
        };
        fault(
            at,
            "normals",
            format!(
                "its local-to-world transform is singular (linear part {}, {}, {}: it scales some \
                 direction to nothing), so its normals have no direction in world space; remove \
                 the zero scale or the normals",
                row(0),
                row(1),
                row(2)
            ),
        )
    }
}

/// The inverse transpose's direction, for normals of an invertible transform.
#[derive(Clone, Copy)]
pub(super) struct Normals(DMat3);

impl Normals {
    /// The normal `n` in world space: the inverse transpose's direction, `n`'s own length (USD's
    /// normals are directions; a scale changes no normal's length here).
    pub fn apply(self, n: DVec3) -> DVec3 {
        let t = self.0 * n;
        let length = t.length();
        if length > 0.0 && length.is_finite() {
            t * (n.length() / length)
        } else {
            t
        }
    }
}
