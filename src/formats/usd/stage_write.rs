//! A new stage of written prims under `/World`, its metadata, as `.usda` text, `.usdc` crate bytes or a `.usdz` package.
//!
//! Every stage carries `defaultPrim = "World"`, `upAxis` and `metersPerUnit` (Pixar's validators,
//! `StageMetadataChecker`, report a stage without the last two). The defaults are USD's own
//! fallbacks, `Y` and `0.01` (centimetres): what every USD reader already assumed of matspline's
//! stages before they carried the metadata, and what the hair renderer's camera takes for up.
//! [`StageOptions`] changes them.
//!
//! `.usdc` is written by openusd's crate writer; the workspace patches openusd 0.6.0 with the two
//! fixes of openusd 0.8.0 that Pixar's reader needs (`primChildren` and `properties` as token
//! vectors, int arrays compressed only from 16 items), see `vendor/openusd/PATCHED.md`. A `.usdz`
//! is a package (a zip, its entries stored and 64-byte aligned) holding that `.usdc` as its root
//! layer.

use super::error::UsdError;
use super::write::{PrimOut, write_prim};
use openusd::sdf::{self, ChildrenKey, FieldKey, SpecType, Specifier, Value};
use std::path::Path;

/// The stage's up axis (`upAxis`): USD allows `Y` and `Z`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum UpAxis {
    /// `Y` up: USD's fallback and the hair renderer's camera.
    #[default]
    Y,
    /// `Z` up.
    Z,
}

impl UpAxis {
    /// The token USD writes: `Y` or `Z`.
    pub fn token(self) -> &'static str {
        match self {
            UpAxis::Y => "Y",
            UpAxis::Z => "Z",
        }
    }
}

/// Which file a stage is written as.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StageFormat {
    /// `.usda` text.
    Usda,
    /// `.usdc` binary crate file (also what a `.usd` path gets, as Pixar's library writes it).
    Usdc,
    /// `.usdz` package holding one `.usdc` layer.
    Usdz,
}

impl StageFormat {
    /// The format a path's extension names (`.usda`, `.usdc`, `.usd` = crate, `.usdz`; any case),
    /// or `None` for a path that is not a USD file.
    pub fn of_path(path: &Path) -> Option<StageFormat> {
        let ext = path.extension()?.to_str()?.to_ascii_lowercase();
        match ext.as_str() {
            "usda" => Some(StageFormat::Usda),
            "usdc" | "usd" => Some(StageFormat::Usdc),
            "usdz" => Some(StageFormat::Usdz),
            _ => None,
        }
    }
}

/// The stage metadata written with the prims.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StageOptions {
    /// `upAxis`.
    pub up_axis: UpAxis,
    /// `metersPerUnit`: must be finite and positive (checked when the stage is written).
    pub meters_per_unit: f64,
}

impl Default for StageOptions {
    /// `Y` up, 0.01 metres per unit: USD's fallbacks.
    fn default() -> Self {
        StageOptions {
            up_axis: UpAxis::Y,
            meters_per_unit: 0.01,
        }
    }
}

/// A new stage holding `prims` under `/World` with the default [`StageOptions`], as the text of
/// a `.usda` file.
pub fn stage_usda(prims: &[PrimOut]) -> Result<String, UsdError> {
    let data = stage_data(prims, &StageOptions::default())?;
    openusd::usda::TextWriter::write_to_string(&data).map_err(UsdError::Write)
}

/// A new stage holding `prims` under `/World`, with `options`' metadata, as the bytes of a file
/// of `format`. A `metersPerUnit` that is not finite and positive is refused.
///
/// ```
/// use matspline::formats::usd::{self, StageFormat, StageOptions, UpAxis};
/// use matspline::{Basis, Curve, Ends};
/// use glam::DVec4;
///
/// let knots: Vec<DVec4> = (0..5).map(|i| DVec4::new(i as f64, (i % 2) as f64, 0.0, 0.1)).collect();
/// let prim = usd::bezier_prim("strokes", &[Curve::new(knots, Basis::catmull_rom(), Ends::Open)])?;
/// let options = StageOptions { up_axis: UpAxis::Z, meters_per_unit: 1.0 };
/// let bytes = usd::stage(&[prim], &options, StageFormat::Usdc)?;
/// assert!(bytes.starts_with(b"PXR-USDC"));
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn stage(
    prims: &[PrimOut],
    options: &StageOptions,
    format: StageFormat,
) -> Result<Vec<u8>, UsdError> {
    let data = stage_data(prims, options)?;
    match format {
        StageFormat::Usda => openusd::usda::TextWriter::write_to_string(&data)
            .map(String::into_bytes)
            .map_err(UsdError::Write),
        StageFormat::Usdc => crate_bytes(&data),
        StageFormat::Usdz => {
            let layer = crate_bytes(&data)?;
            let mut archive = openusd::usdz::ArchiveWriter::new(std::io::Cursor::new(Vec::new()));
            archive
                .add_layer("stage.usdc", &layer)
                .map_err(UsdError::Write)?;
            let out = archive.finish().map_err(UsdError::Write)?;
            Ok(out.into_inner())
        }
    }
}

/// `data` as a `.usdc` crate file.
fn crate_bytes(data: &sdf::Data) -> Result<Vec<u8>, UsdError> {
    let mut out = std::io::Cursor::new(Vec::new());
    openusd::usdc::CrateWriter::write(data, &mut out).map_err(UsdError::Write)?;
    Ok(out.into_inner())
}

/// The layer: the pseudo-root's metadata, `/World` (an `Xform`) and the prims under it.
fn stage_data(prims: &[PrimOut], options: &StageOptions) -> Result<sdf::Data, UsdError> {
    let fail = UsdError::Write;
    let mpu = options.meters_per_unit;
    if !(mpu.is_finite() && mpu > 0.0) {
        return Err(UsdError::Prim {
            at: "/".into(),
            problem: format!("metersPerUnit {mpu} is not a finite number above 0"),
        });
    }
    let names = unique_names(prims);
    let mut data = sdf::Data::new();
    let root = data.create_spec(sdf::Path::abs_root(), SpecType::PseudoRoot);
    root.add(
        ChildrenKey::PrimChildren,
        Value::TokenVec(vec!["World".into()]),
    );
    root.add(FieldKey::DefaultPrim, Value::Token("World".into()));
    root.add("upAxis", Value::Token(options.up_axis.token().into()));
    root.add("metersPerUnit", Value::Double(mpu));
    root.add(
        FieldKey::Documentation,
        Value::String("Written by matspline".into()),
    );
    let world = sdf::path("/World").map_err(fail)?;
    let spec = data.create_spec(world.clone(), SpecType::Prim);
    spec.add(FieldKey::Specifier, Value::Specifier(Specifier::Def));
    spec.add(FieldKey::TypeName, Value::Token("Xform".into()));
    spec.add(
        ChildrenKey::PrimChildren,
        Value::TokenVec(names.iter().map(|n| n.as_str().into()).collect()),
    );
    for (p, name) in prims.iter().zip(&names) {
        let path = world.append_path(name.as_str()).map_err(fail)?;
        write_prim(&mut data, &path, p)?;
    }
    Ok(data)
}

/// A valid USD prim name from `name`: letters, digits and `_`, not starting with a digit.
fn identifier(name: &str) -> String {
    let mut s: String = name
        .chars()
        .map(|c| if c.is_ascii_alphanumeric() { c } else { '_' })
        .collect();
    if s.is_empty() || s.starts_with(|c: char| c.is_ascii_digit()) {
        s.insert(0, '_');
    }
    s
}

/// The prims' names as valid USD identifiers, a repeated one numbered (`strokes`, `strokes_1`).
fn unique_names(prims: &[PrimOut]) -> Vec<String> {
    let mut names: Vec<String> = Vec::with_capacity(prims.len());
    for p in prims {
        let base = identifier(&p.name);
        let mut name = base.clone();
        let mut k = 1;
        while names.contains(&name) {
            name = format!("{base}_{k}");
            k += 1;
        }
        names.push(name);
    }
    names
}
