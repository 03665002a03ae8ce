//! The page, embedded in the binary: no CDN, no network, nothing but this server.

/// `index.html`, its `{{TOKEN}}` replaced by the server's token.
pub const HTML: &str = include_str!("page/index.html");
/// `editor.js`: the page's behaviour (drawing what the server computes, dragging, panels).
pub const JS: &str = include_str!("page/editor.js");
/// `editor.css`.
pub const CSS: &str = include_str!("page/editor.css");
