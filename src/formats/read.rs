//! Reading a file that may be anyone's: at most a limit of bytes, as UTF-8 without a byte order mark, and quoting it only in short printable excerpts.

use super::error::Problem;
use std::io::Read;
use std::path::Path;

/// Whether `path` names a USD file: `.usd`, `.usda`, `.usdc` or `.usdz`.
pub fn is_usd(path: &Path) -> bool {
    path.extension().and_then(|e| e.to_str()).is_some_and(|e| {
        ["usd", "usda", "usdc", "usdz"]
            .iter()
            .any(|u| e.eq_ignore_ascii_case(u))
    })
}

/// Reads `path` as UTF-8 text, at most `limit` bytes (a larger file, or an endless one such as
/// `/dev/zero`, is [`Problem::TooLarge`]), without a leading byte order mark.
pub fn read_text(path: &Path, limit: u64) -> Result<String, Problem> {
    let file = std::fs::File::open(path).map_err(Problem::Io)?;
    let mut bytes = Vec::new();
    // The whole file at once where its size is known and within the limit, so that the buffer
    // is not copied as it grows (a size that lies costs growth, no more).
    if let Ok(m) = file.metadata() {
        if m.is_file() && m.len() <= limit {
            let _ = bytes.try_reserve_exact(m.len() as usize + 1);
        }
    }
    file.take(limit.saturating_add(1))
        .read_to_end(&mut bytes)
        .map_err(Problem::Io)?;
    if bytes.len() as u64 > limit {
        return Err(Problem::TooLarge { limit });
    }
    let text = String::from_utf8(bytes).map_err(|e| {
        Problem::Io(std::io::Error::new(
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
            Err(Problem::TooLarge { limit: 4 })
        ));
        if std::path::Path::new("/dev/zero").exists() {
            assert!(matches!(
                read_text(Path::new("/dev/zero"), 1 << 16),
                Err(Problem::TooLarge { .. })
            ));
        }
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
