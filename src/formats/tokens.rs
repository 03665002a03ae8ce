//! USD's `basis` and `wrap` tokens and the crate's bases and end modes they mean, in both directions: the one table every USD reader and writer uses.
//!
//! A `BasisCurves` prim of `type` `cubic` names its basis by a token (`bezier`, the fallback;
//! `bspline`; `catmullRom`) and its ends by `wrap` (`nonperiodic`, the fallback; `periodic`;
//! `pinned`). USD defines `pinned` only for `bspline` and `catmullRom` (phantom end points
//! `2P₀ − P₁` that pull the curve onto its end points); a Bézier curve already ends on its points,
//! and USD treats a pinned Bézier (or linear) curve as a nonperiodic one: so do we
//! ([`UsdWrap::ends`]). The stage reader (`formats::usd`, feature `usd`), its writer and the
//! USD-like JSON strand files of [`crate::hair`] all read and write through this table, which
//! needs no feature.
//!
//! ```
//! use matspline::formats::tokens::{UsdBasis, UsdWrap};
//! use matspline::{Basis, Ends};
//!
//! let b = UsdBasis::from_token("catmullRom").unwrap();
//! assert_eq!(b.basis(), Basis::catmull_rom());
//! assert_eq!(UsdBasis::of(&Basis::catmull_rom()), Some(b));
//! assert_eq!(b.token(), "catmullRom");
//!
//! let pinned = UsdWrap::from_token("pinned").unwrap();
//! assert_eq!(pinned.ends(Some(UsdBasis::Bspline)), Ends::Pinned);
//! // A pinned Bézier curve is a nonperiodic one, as USD defines it.
//! assert_eq!(pinned.ends(Some(UsdBasis::Bezier)), Ends::Open);
//! assert_eq!(UsdWrap::of(Ends::Closed).token(), "periodic");
//! ```

use crate::spline::{Basis, Ends};

/// A cubic `BasisCurves` prim's `basis` token.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum UsdBasis {
    /// `bezier` (USD's fallback): [`Basis::bezier`], step 3.
    Bezier,
    /// `bspline`: [`Basis::bspline`].
    Bspline,
    /// `catmullRom`: [`Basis::catmull_rom`].
    CatmullRom,
}

/// Every basis token, in USD's order.
pub const BASES: [UsdBasis; 3] = [UsdBasis::Bezier, UsdBasis::Bspline, UsdBasis::CatmullRom];

impl UsdBasis {
    /// USD's fallback where a prim authors no `basis`.
    pub const FALLBACK: UsdBasis = UsdBasis::Bezier;

    /// The token as USD spells it.
    pub fn token(self) -> &'static str {
        match self {
            UsdBasis::Bezier => "bezier",
            UsdBasis::Bspline => "bspline",
            UsdBasis::CatmullRom => "catmullRom",
        }
    }

    /// The basis a token names, `None` for a token USD does not define.
    pub fn from_token(token: &str) -> Option<UsdBasis> {
        BASES.into_iter().find(|b| b.token() == token)
    }

    /// The crate's basis of the same name.
    pub fn basis(self) -> Basis {
        match self {
            UsdBasis::Bezier => Basis::bezier(),
            UsdBasis::Bspline => Basis::bspline(),
            UsdBasis::CatmullRom => Basis::catmull_rom(),
        }
    }

    /// The token of a basis that is exactly one of USD's (the same matrix and step), `None` for
    /// any other.
    pub fn of(basis: &Basis) -> Option<UsdBasis> {
        BASES.into_iter().find(|b| b.basis() == *basis)
    }

    /// The words a message lists the tokens in: `bezier, bspline or catmullRom`.
    pub fn expected() -> &'static str {
        "bezier, bspline or catmullRom"
    }
}

/// A `BasisCurves` prim's `wrap` token.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum UsdWrap {
    /// `nonperiodic` (USD's fallback): [`Ends::Open`].
    Nonperiodic,
    /// `periodic`: [`Ends::Closed`].
    Periodic,
    /// `pinned`: [`Ends::Pinned`] for `bspline` and `catmullRom`, [`Ends::Open`] otherwise.
    Pinned,
}

/// Every wrap token, in USD's order.
pub const WRAPS: [UsdWrap; 3] = [UsdWrap::Nonperiodic, UsdWrap::Periodic, UsdWrap::Pinned];

impl UsdWrap {
    /// USD's fallback where a prim authors no `wrap`.
    pub const FALLBACK: UsdWrap = UsdWrap::Nonperiodic;

    /// The token as USD spells it.
    pub fn token(self) -> &'static str {
        match self {
            UsdWrap::Nonperiodic => "nonperiodic",
            UsdWrap::Periodic => "periodic",
            UsdWrap::Pinned => "pinned",
        }
    }

    /// The wrap a token names, `None` for a token USD does not define.
    pub fn from_token(token: &str) -> Option<UsdWrap> {
        WRAPS.into_iter().find(|w| w.token() == token)
    }

    /// The end mode of a curve with this wrap: `basis` is the cubic curve's basis token, `None`
    /// for a `linear` curve. `pinned` is USD's pinned only for `bspline` and `catmullRom`: a
    /// Bézier or linear curve already ends on its points, and USD draws it as nonperiodic.
    pub fn ends(self, basis: Option<UsdBasis>) -> Ends {
        match self {
            UsdWrap::Nonperiodic => Ends::Open,
            UsdWrap::Periodic => Ends::Closed,
            UsdWrap::Pinned => match basis {
                Some(UsdBasis::Bspline | UsdBasis::CatmullRom) => Ends::Pinned,
                Some(UsdBasis::Bezier) | None => Ends::Open,
            },
        }
    }

    /// [`UsdWrap::ends`] for a curve of any of the crate's bases (a strand file may name one USD
    /// has no token for): `pinned` is [`Ends::Pinned`] but for USD's Bézier basis, which is
    /// nonperiodic.
    pub fn ends_for(self, basis: &Basis) -> Ends {
        match (self, UsdBasis::of(basis)) {
            (UsdWrap::Pinned, None) => Ends::Pinned,
            (wrap, usd) => wrap.ends(usd.or(Some(UsdBasis::Bspline))),
        }
    }

    /// The wrap that writes `ends`.
    pub fn of(ends: Ends) -> UsdWrap {
        match ends {
            Ends::Open => UsdWrap::Nonperiodic,
            Ends::Closed => UsdWrap::Periodic,
            Ends::Pinned => UsdWrap::Pinned,
        }
    }

    /// The words a message lists the tokens in: `nonperiodic, periodic or pinned`.
    pub fn expected() -> &'static str {
        "nonperiodic, periodic or pinned"
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tokens_go_both_ways() {
        for b in BASES {
            assert_eq!(UsdBasis::from_token(b.token()), Some(b));
            assert_eq!(UsdBasis::of(&b.basis()), Some(b));
        }
        for w in WRAPS {
            assert_eq!(UsdWrap::from_token(w.token()), Some(w));
        }
        for ends in [Ends::Open, Ends::Closed, Ends::Pinned] {
            // Every end mode is written with a wrap that reads back as it, for USD's pinned bases.
            assert_eq!(UsdWrap::of(ends).ends(Some(UsdBasis::Bspline)), ends);
        }
        assert_eq!(UsdBasis::from_token("catmull-rom"), None);
        assert_eq!(UsdWrap::from_token("closed"), None);
        assert_eq!(UsdBasis::of(&Basis::beta(2.0, 0.0).unwrap()), None);
    }

    #[test]
    fn pinned_is_pinned_only_where_usd_defines_it() {
        assert_eq!(UsdWrap::Pinned.ends(Some(UsdBasis::Bezier)), Ends::Open);
        assert_eq!(UsdWrap::Pinned.ends(None), Ends::Open);
        assert_eq!(UsdWrap::Pinned.ends(Some(UsdBasis::Bspline)), Ends::Pinned);
        assert_eq!(
            UsdWrap::Pinned.ends(Some(UsdBasis::CatmullRom)),
            Ends::Pinned
        );
        assert_eq!(UsdWrap::Periodic.ends(None), Ends::Closed);
        assert_eq!(UsdWrap::Pinned.ends_for(&Basis::bezier()), Ends::Open);
        assert_eq!(
            UsdWrap::Pinned.ends_for(&Basis::catmull_rom()),
            Ends::Pinned
        );
        let tcb = Basis::cardinal(0.25).unwrap();
        assert_eq!(UsdWrap::Pinned.ends_for(&tcb), Ends::Pinned);
        assert_eq!(UsdWrap::Nonperiodic.ends_for(&tcb), Ends::Open);
        assert_eq!(UsdWrap::Periodic.ends_for(&Basis::bezier()), Ends::Closed);
    }
}
