//! Writing a USD stage: its format (from `--format` and the `-o` extension), `--up-axis` and `--meters-per-unit`, and the file.

use crate::{Failure, Outcome, bad, io};
use matspline::formats::usd::{self, PrimOut, StageFormat, StageOptions, UpAxis};
use std::io::IsTerminal;
use std::path::Path;

/// The stage metadata flags of `matspline usd` and `tessellate --format usda|usdc|usdz`.
#[derive(clap::Args, Clone, Copy, Debug, Default)]
pub struct StageFlags {
    /// The stage's `upAxis`, Y or Z [default: Y, USD's fallback].
    #[arg(long, value_name = "AXIS", value_parser = parse_up_axis)]
    pub up_axis: Option<UpAxis>,
    /// The stage's `metersPerUnit`: what one unit of the knots measures, in metres, finite and
    /// above 0 [default: 0.01, USD's fallback (centimetres)].
    #[arg(long, value_name = "F", allow_hyphen_values = true, value_parser = parse_meters_per_unit)]
    pub meters_per_unit: Option<f64>,
}

impl StageFlags {
    /// Whether either flag was given.
    pub fn given(&self) -> bool {
        self.up_axis.is_some() || self.meters_per_unit.is_some()
    }

    /// The library's options: the flags, USD's fallbacks for the rest.
    pub fn options(&self) -> StageOptions {
        let d = StageOptions::default();
        StageOptions {
            up_axis: self.up_axis.unwrap_or(d.up_axis),
            meters_per_unit: self.meters_per_unit.unwrap_or(d.meters_per_unit),
        }
    }
}

fn parse_up_axis(s: &str) -> Result<UpAxis, String> {
    match s {
        "Y" | "y" => Ok(UpAxis::Y),
        "Z" | "z" => Ok(UpAxis::Z),
        _ => Err(format!(
            "`{s}` is not an up axis: Y or Z (USD allows no other)"
        )),
    }
}

fn parse_meters_per_unit(s: &str) -> Result<f64, String> {
    match s.parse::<f64>() {
        Ok(m) if m.is_finite() && m > 0.0 => Ok(m),
        _ => Err(format!(
            "`{s}` is not a number of metres per unit (finite, above 0)"
        )),
    }
}

/// The format `path` is written as, `asked` (from `--format`) where there is one: a USD extension
/// must agree with it; a path that is not USD is refused unless the format is asked for.
pub fn format_for(path: Option<&Path>, asked: Option<StageFormat>) -> Result<StageFormat, Failure> {
    let of_path = path.and_then(StageFormat::of_path);
    match (path, of_path, asked) {
        (Some(p), Some(f), Some(a)) if f != a => Err(bad(format!(
            "-o {}: the extension says {}, --format says {}",
            p.display(),
            name(f),
            name(a)
        ))),
        (_, Some(f), _) => Ok(f),
        (_, None, Some(a)) => Ok(a),
        (Some(p), None, None) => Err(bad(format!(
            "-o {}: a USD stage is written as .usda (text), .usdc or .usd (binary) or .usdz \
             (a package)",
            p.display()
        ))),
        (None, None, None) => Err(bad("a USD stage needs -o PATH")),
    }
}

/// The extension of a format, for messages.
fn name(f: StageFormat) -> &'static str {
    match f {
        StageFormat::Usda => ".usda",
        StageFormat::Usdc => ".usdc",
        StageFormat::Usdz => ".usdz",
    }
}

/// `prims` as a stage of `format`, written like every output (to `path` through a temporary, or to
/// standard output). A binary stage is not written to a terminal.
pub fn write_stage(
    path: Option<&Path>,
    prims: &[PrimOut],
    format: StageFormat,
    flags: &StageFlags,
) -> Outcome {
    if path.is_none() && format != StageFormat::Usda && std::io::stdout().is_terminal() {
        return Err(bad(format!(
            "a {} stage is binary: not written to a terminal (give -o PATH, or redirect)",
            name(format)
        )));
    }
    let bytes = usd::stage(prims, &flags.options(), format).map_err(|e| match e {
        usd::UsdError::Write(_) => Failure::Other(e.to_string()),
        other => bad(other),
    })?;
    let mut out = io::Output::open(path)?;
    let written = out.writer().write_all(&bytes);
    out.finish(written)
}
