//! Input files: knot files in JSON and CSV, read into curves with errors that name the place at fault.
//!
//! Every file is hostile until checked: it is read up to a limit ([`read_text`]), a UTF-8 byte
//! order mark is skipped, and an error quotes at most a short, printable excerpt of the file
//! ([`excerpt`]), since a file may be someone else's and need not be a knot file at all.

pub mod hair_file;
pub mod knot_file;
#[cfg(feature = "usd")]
pub mod usd;

use std::io::Read;
use std::path::Path;

/// Which curves of a USD stage to read, and when (read with the `usd` feature: [`usd`]).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct UsdOptions {
    /// Evaluate time-sampled values at this time code; without one, each attribute's default
    /// value, or its value at the stage's start time code where it has only time samples.
    pub time: Option<f64>,
    /// Only prims at or below this path, such as `/World/groom`.
    pub prim: Option<String>,
}

/// A triangle mesh in world space: what hides a groom where a file has one (a USD stage's `Mesh`
/// prims, such as the head the hair grows on).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Triangles {
    /// The points.
    pub points: Vec<glam::DVec3>,
    /// The triangles, as indices into `points`.
    pub triangles: Vec<[u32; 3]>,
}

/// Whether `path` names a USD file: `.usd`, `.usda`, `.usdc` or `.usdz`.
pub fn is_usd(path: &Path) -> bool {
    path.extension().and_then(|e| e.to_str()).is_some_and(|e| {
        ["usd", "usda", "usdc", "usdz"]
            .iter()
            .any(|u| e.eq_ignore_ascii_case(u))
    })
}

/// The most a file is read by default: 1 GiB (a knot file of that size parses into several times
/// as much memory). Loaders with `_limited` take another limit.
pub const READ_LIMIT: u64 = 1 << 30;

/// Reads `path` as UTF-8 text, at most `limit` bytes (a larger file, or an endless one such as
/// `/dev/zero`, is [`knot_file::Problem::TooLarge`]), without a leading byte order mark.
pub fn read_text(path: &Path, limit: u64) -> Result<String, knot_file::Problem> {
    let file = std::fs::File::open(path).map_err(knot_file::Problem::Io)?;
    let mut bytes = Vec::new();
    file.take(limit.saturating_add(1))
        .read_to_end(&mut bytes)
        .map_err(knot_file::Problem::Io)?;
    if bytes.len() as u64 > limit {
        return Err(knot_file::Problem::TooLarge { limit });
    }
    let text = String::from_utf8(bytes).map_err(|e| {
        knot_file::Problem::Io(std::io::Error::new(
            std::io::ErrorKind::InvalidData,
            format!(
                "it is not UTF-8 text (byte {})",
                e.utf8_error().valid_up_to()
            ),
        ))
    })?;
    Ok(match text.strip_prefix('\u{feff}') {
        Some(rest) => rest.to_string(),
        None => text,
    })
}

/// At most 12 characters of `text`, with anything unprintable escaped, for an error message that
/// must not echo a file it was not meant to read.
pub fn excerpt(text: &str) -> String {
    const MAX: usize = 12;
    let mut out: String = text
        .chars()
        .take(MAX)
        .flat_map(|c| {
            if c.is_control() || c == '\u{feff}' {
                c.escape_default().collect::<Vec<_>>()
            } else {
                vec![c]
            }
        })
        .collect();
    if text.chars().nth(MAX).is_some() {
        out.push('…');
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn excerpts_are_short_and_printable() {
        assert_eq!(excerpt("0.5"), "0.5");
        assert_eq!(excerpt("root:x:0:0:root:/root:/bin/bash"), "root:x:0:0:r…");
        assert_eq!(excerpt("a\u{1b}[2Jb"), "a\\u{1b}[2Jb");
    }

    #[test]
    fn reads_are_capped_and_skip_the_bom() {
        let dir = std::env::temp_dir().join(format!("matspline-read-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join("bom.csv");
        std::fs::write(&p, "\u{feff}0,0\n1,1\n").unwrap();
        assert_eq!(read_text(&p, 100).unwrap(), "0,0\n1,1\n");
        assert!(matches!(
            read_text(&p, 4),
            Err(knot_file::Problem::TooLarge { limit: 4 })
        ));
        if std::path::Path::new("/dev/zero").exists() {
            assert!(matches!(
                read_text(Path::new("/dev/zero"), 1 << 16),
                Err(knot_file::Problem::TooLarge { .. })
            ));
        }
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
