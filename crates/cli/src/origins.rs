//! Failures named by file and curve: the library's errors name a curve by its place in the run, the command line's by where the user's file has it.
//!
//! The GPU stages (batching, upload, ribbons, rendering) run long after the file was read, on
//! curves numbered as the batch holds them; "curve 0" tells a user nothing about which file or
//! prim to look at. [`Origins`] keeps, for every curve a run hands the GPU, the file it came from
//! and its origin there ([`matspline::formats::FileCurve::origin`]: `/World/groom, curve 3`,
//! `the curve at line 7`, `strand 12`), and rewrites the errors that carry a curve index.
//! Control characters from files in these names are escaped where the message is written
//! ([`crate::io::warn`]).

use crate::{Failure, bad, gpu_failure, ribbon_failure};
use matspline::formats::usd::UsdError;
use matspline::gpu::ribbons::RibbonError;
use matspline::{BatchError, GpuError};

/// Where each curve of a run comes from.
pub struct Origins {
    /// The file (as given), or what made the curves (`--strands 100, seed 1`).
    file: String,
    curves: Curves,
}

/// The curves' own names.
enum Curves {
    /// One per curve, as the file's loader gave them.
    Listed(Vec<String>),
    /// `{word} {index}`, for curves that no file holds (a procedural groom): no list is made.
    Numbered { word: &'static str, count: usize },
    /// Nothing to name (a built-in picture): the library's messages as they are.
    Unknown,
}

impl Origins {
    /// Curves of `file`, `curves[i]` the origin of the run's curve `i`.
    pub fn listed(file: impl Into<String>, curves: Vec<String>) -> Self {
        Origins {
            file: file.into(),
            curves: Curves::Listed(curves),
        }
    }

    /// `count` curves made by `what`, each named `{word} {index}`.
    pub fn numbered(what: impl Into<String>, word: &'static str, count: usize) -> Self {
        Origins {
            file: what.into(),
            curves: Curves::Numbered { word, count },
        }
    }

    /// Curves of no file: errors keep the library's words.
    pub fn unknown() -> Self {
        Origins {
            file: String::new(),
            curves: Curves::Unknown,
        }
    }

    /// `FILE: ORIGIN` of the run's curve `index`, where it is known.
    fn name(&self, index: usize) -> Option<String> {
        let origin = match &self.curves {
            Curves::Listed(list) => list.get(index)?.clone(),
            Curves::Numbered { word, count } if index < *count => format!("{word} {index}"),
            _ => return None,
        };
        Some(format!("{}: {origin}", self.file))
    }

    /// `message`, which begins by naming `{word} {index}` (`curve 3: …`, `strand 3 has …`), with
    /// that name replaced by the file and origin; `None` where the curve is not known.
    fn renamed(&self, word: &str, index: usize, message: &str) -> Option<String> {
        let name = self.name(index)?;
        let own = format!("{word} {index}");
        Some(match message.strip_prefix(&own) {
            // `: why` or ` has …`: the rest reads on after the name.
            Some(rest) => format!("{name}{rest}"),
            // Words the library changed: the whole message, after the name.
            None => format!("{name}: {message}"),
        })
    }

    /// A batch error's message with its curve named, where it names one.
    fn batch(&self, e: &BatchError) -> Option<String> {
        let index = match e {
            BatchError::Curve { index, .. }
            | BatchError::OutOfF32 { index, .. }
            | BatchError::CurveTooLarge { index, .. } => *index,
            _ => return None,
        };
        self.renamed("curve", index, &e.to_string())
    }

    /// [`gpu_failure`] of `e`, its curve named by file and origin.
    pub fn gpu(&self, e: GpuError, cpu_hint: bool) -> Failure {
        if let GpuError::Batch(b) = &e
            && let Some(message) = self.batch(b)
        {
            // Every batch error is the input's (status 2); what f32 cannot carry, --cpu computes.
            return bad(match b {
                BatchError::OutOfF32 { .. } if cpu_hint => format!("{message}; pass --cpu"),
                _ => message,
            });
        }
        gpu_failure(e, cpu_hint)
    }

    /// [`ribbon_failure`] of `e`, its strand named by file and origin.
    pub fn ribbon(&self, e: RibbonError) -> Failure {
        match e {
            RibbonError::Gpu(g) => self.gpu(g, false),
            RibbonError::StrandTooLong { strand, .. } => {
                match self.renamed("strand", strand, &e.to_string()) {
                    Some(message) => bad(message),
                    None => ribbon_failure(e),
                }
            }
            other => ribbon_failure(other),
        }
    }
}

impl Origins {
    /// A USD output's error about one of the curves of the prim it was making (`/World/curves:
    /// curve 3: …`, the prim's curves being `self`'s) with the curve named by file and origin and
    /// the output prim after; any other is an input error as it is.
    pub fn usd(&self, e: UsdError) -> Failure {
        if let UsdError::Prim { at, problem } = &e
            && let Some(index) = leading_curve(problem)
            && let Some(message) = self.renamed("curve", index, problem)
        {
            return bad(format!("{message} (writing {at})"));
        }
        bad(e)
    }
}

/// The `N` of a message that begins `curve N`.
fn leading_curve(message: &str) -> Option<usize> {
    let rest = message.strip_prefix("curve ")?;
    let digits = rest
        .find(|c: char| !c.is_ascii_digit())
        .unwrap_or(rest.len());
    rest[..digits].parse().ok()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_replace_indices_and_unknown_curves_keep_the_library_words() {
        let o = Origins::listed("g.usda", vec!["/World/a, curve 0".into()]);
        let e = BatchError::OutOfF32 {
            index: 0,
            what: "knot 2".into(),
        };
        let m = o.batch(&e).unwrap();
        assert!(
            m.starts_with("g.usda: /World/a, curve 0: knot 2 is beyond"),
            "{m}"
        );
        assert_eq!(
            o.batch(&BatchError::OutOfF32 {
                index: 1,
                what: "x".into()
            }),
            None
        );
        // The hair path's NaN knot (normals through a transform): named as the file has it.
        let nan = BatchError::Curve {
            index: 0,
            source: matspline::CurveError::NotFinite {
                knot: 0,
                value: glam::DVec4::NAN,
            },
        };
        let m = o.batch(&nan).unwrap();
        assert!(
            m.starts_with("g.usda: /World/a, curve 0: knot 0 is not finite"),
            "{m}"
        );
        let n = Origins::numbered("--strands 3, seed 1", "strand", 3);
        assert_eq!(n.name(2).as_deref(), Some("--strands 3, seed 1: strand 2"));
        assert_eq!(n.name(3), None);
        assert_eq!(Origins::unknown().name(0), None);
        let r = n.renamed("strand", 1, "strand 1 has 9 vertices").unwrap();
        assert_eq!(r, "--strands 3, seed 1: strand 1 has 9 vertices");
        let e = UsdError::Prim {
            at: "/World/curves".into(),
            problem: "curve 0: no segments".into(),
        };
        let crate::Failure::Input(m) = o.usd(e) else {
            panic!("not an input error")
        };
        assert_eq!(
            m,
            "g.usda: /World/a, curve 0: no segments (writing /World/curves)"
        );
        assert_eq!(leading_curve("curve 12: x"), Some(12));
        assert_eq!(leading_curve("curves"), None);
    }
}
