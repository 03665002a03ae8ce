//! Composition arcs that openusd could not follow ([`UnreadArc`]), found in its composition errors and made an error or a warning per arc.
//!
//! openusd composes a stage without an arc it cannot follow (a sublayer, reference or payload
//! whose layer is missing or unreadable, or that names no prim there) and records why in
//! `Stage::composition_errors`. Left there, the stage reads as if the arc's content had never
//! been authored; matspline makes each one an error ([`MissingArcs::Error`]) or a warning
//! ([`MissingArcs::Warn`]).

use super::error::UsdError;
use crate::formats::{MissingArcs, UsdOptions};
use openusd::pcp::{self, ArcType};
use openusd::usd::Stage;

/// One arc that could not be followed: what it is, where it is authored, and why.
#[derive(Clone, Debug, PartialEq, Eq)]
pub(super) struct UnreadArc {
    /// `sublayer`, `reference` or `payload` (or another arc's name), and its asset path:
    /// `reference @./hair.usda@`.
    pub arc: String,
    /// The layer that authors the arc (its identifier, a path), or `the prim /World/arc` where
    /// openusd names the prim instead.
    pub layer: String,
    /// Why it could not be followed.
    pub why: String,
}

impl UnreadArc {
    /// The one line that names the arc, its layer and why, control characters escaped.
    pub fn line(&self) -> String {
        format!(
            "the {} in {} cannot be read: {}",
            self.arc, self.layer, self.why
        )
    }
}

/// The arcs of `stage` openusd could not follow so far (prims are composed as they are asked
/// for: call this after the traversal).
pub(super) fn unread_arcs(stage: &Stage) -> Vec<UnreadArc> {
    let mut out: Vec<UnreadArc> = Vec::new();
    for e in stage.composition_errors() {
        if let Some(a) = unread_arc(&e) {
            if !out.contains(&a) {
                out.push(a);
            }
        }
    }
    out
}

/// What `options` say to do with `arcs`: `Ok` where there are none or they are warnings (each
/// told, one line per arc), else the error that names the first (and how many more there are).
pub(super) fn check(arcs: Vec<UnreadArc>, options: &UsdOptions) -> Result<(), UsdError> {
    match &options.missing_arcs {
        MissingArcs::Warn(to) => {
            for a in &arcs {
                to.warn(&format!("warning: {}; read without it", a.line()));
            }
            Ok(())
        }
        MissingArcs::Error => match arcs.split_first() {
            None => Ok(()),
            Some((first, rest)) => Err(UsdError::Arc {
                arc: first.arc.clone(),
                layer: first.layer.clone(),
                why: first.why.clone(),
                more: rest.len(),
            }),
        },
    }
}

/// The arc of a composition error that drops one, where it is one.
fn unread_arc(e: &pcp::Error) -> Option<UnreadArc> {
    let make = |kind: &str, asset: &str, layer: &str, why: &str| UnreadArc {
        arc: format!("{kind} @{}@", escape(asset)),
        layer: escape(layer),
        why: escape(why),
    };
    Some(match e {
        pcp::Error::UnresolvedSublayer {
            asset_path,
            introduced_by,
        } => make("sublayer", asset_path, introduced_by, NOT_FOUND),
        pcp::Error::MalformedSublayer {
            asset_path,
            introduced_by,
            reason,
        } => make("sublayer", asset_path, introduced_by, reason),
        pcp::Error::UnresolvedLayer {
            asset_path,
            arc,
            introduced_by,
            ..
        } => make(arc_name(*arc), asset_path, introduced_by, NOT_FOUND),
        pcp::Error::MalformedLayer {
            asset_path,
            arc,
            introduced_by,
            reason,
            ..
        } => make(arc_name(*arc), asset_path, introduced_by, reason),
        pcp::Error::UnresolvedPrimPath {
            arc,
            target_layer,
            prim_path,
            introduced_by,
            ..
        } => UnreadArc {
            arc: format!(
                "{} @{}@<{}>",
                arc_name(*arc),
                escape(target_layer),
                escape(prim_path.as_str())
            ),
            layer: escape(introduced_by),
            why: "that layer has no prim at that path".into(),
        },
        pcp::Error::MissingDefaultPrim {
            layer_id,
            arc,
            site_path,
        } => prim_site(
            *arc,
            layer_id,
            site_path,
            "that layer has no defaultPrim, and the arc names no prim",
        ),
        pcp::Error::InvalidDefaultPrim {
            layer_id,
            arc,
            site_path,
        } => prim_site(
            *arc,
            layer_id,
            site_path,
            "that layer's defaultPrim is not a prim path",
        ),
        _ => return None,
    })
}

/// An arc whose error names the prim that authors it, not the layer.
fn prim_site(arc: ArcType, target: &str, site: &openusd::sdf::Path, why: &str) -> UnreadArc {
    UnreadArc {
        arc: format!("{} @{}@", arc_name(arc), escape(target)),
        layer: format!("the prim {}", escape(site.as_str())),
        why: why.into(),
    }
}

/// Why an arc whose asset resolution did not find is not read.
const NOT_FOUND: &str = "no such file (the path is resolved against the layer's folder)";

/// The arc's name as USD writes it in a layer.
fn arc_name(arc: ArcType) -> &'static str {
    match arc {
        ArcType::Root => "sublayer",
        ArcType::Inherit => "inherit",
        ArcType::Variant => "variant",
        ArcType::Relocate => "relocate",
        ArcType::Reference => "reference",
        ArcType::Payload => "payload",
        ArcType::Specialize => "specialize",
    }
}

/// `text` with its control characters written as Rust writes them in a string (`\u{1b}`, `\n`):
/// asset paths and reasons come from the file, and a message must not carry a terminal escape.
fn escape(text: &str) -> String {
    text.chars()
        .map(|c| match c.is_control() {
            true => c.escape_debug().to_string(),
            false => c.to_string(),
        })
        .collect()
}
