//! `matspline edit [PATH]`: a knot editor in the browser, served on 127.0.0.1 (`docs/editor.md`).
//!
//! The server computes everything the page draws with the library (exact Bézier segments,
//! matrices, analysis, locality, sweeps); the page holds no spline mathematics. Ctrl-C (SIGINT)
//! and SIGTERM end it through the command line's own handler, which removes any temporary of a
//! save in progress and exits with status 130.

mod api;
mod exports;
mod model;
mod page;
mod security;
mod server;

use crate::{Failure, Outcome, bad, io};
use serde_json::{Value, json};
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// The new document of a PATH that does not exist yet: one Catmull-Rom curve through six knots.
fn new_document() -> Value {
    json!({"curves": [{
        "knots": [[0, 0], [1, 2], [3, 2.5], [4, 0.5], [6, 1], [7, 3]],
        "basis": model::DEFAULT_BASIS,
        "ends": "open",
    }]})
}

/// The knot file as the page edits it: `{"curves": [...]}` (a bare array of points becomes one
/// curve), checked by the knot-file reader; a new document where PATH does not exist.
pub fn read_document(path: &Path) -> Result<Value, api::BadRequest> {
    let text = match read_limited(path) {
        Ok(t) => t,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(new_document()),
        Err(e) => {
            return Err(api::BadRequest::new(format!(
                "{}: cannot read it: {e}",
                path.display()
            )));
        }
    };
    let in_file =
        |e: &dyn std::fmt::Display| api::BadRequest::new(format!("{}: {e}", path.display()));
    let text = text.strip_prefix('\u{feff}').unwrap_or(&text);
    let value: Value = serde_json::from_str(text)
        .map_err(|e| in_file(&format!("the editor edits JSON knot files: {e}")))?;
    let value = match value {
        Value::Array(points) => json!({"curves": [{"knots": points}]}),
        other => other,
    };
    model::build(&value).map_err(|e| in_file(&e.0))?;
    Ok(value)
}

/// The file's text, if it is no larger than a request body may be (the page sends the whole
/// document back with every request, so a larger one could never be saved).
fn read_limited(path: &Path) -> std::io::Result<String> {
    use std::io::Read;
    let limit = security::BODY_LIMIT as u64;
    let mut text = String::new();
    std::fs::File::open(path)?
        .take(limit + 1)
        .read_to_string(&mut text)?;
    if text.len() as u64 > limit {
        return Err(std::io::Error::other(format!(
            "it is larger than the editor's request limit of {limit} bytes"
        )));
    }
    Ok(text)
}

/// A failure's message.
fn failure_text(f: Failure) -> String {
    match f {
        Failure::Input(m) | Failure::Other(m) => m,
    }
}

/// `matspline edit`: checks PATH, binds 127.0.0.1:`port` (0: a free port), prints the page's URL
/// as the first line of standard output, and serves until the process is interrupted.
pub fn edit(path: PathBuf, port: u16) -> Outcome {
    if path.is_dir() {
        return Err(bad(format!(
            "{}: is a folder; give a knot file",
            path.display()
        )));
    }
    read_document(&path).map_err(|e| bad(e.0))?;
    let runtime = tokio::runtime::Builder::new_current_thread()
        .enable_io()
        .build()
        .map_err(|e| Failure::Other(format!("cannot start the server: {e}")))?;
    runtime.block_on(serve(path, port))
}

async fn serve(path: PathBuf, port: u16) -> Outcome {
    let listener = tokio::net::TcpListener::bind(("127.0.0.1", port))
        .await
        .map_err(|e| Failure::Other(format!("cannot listen on 127.0.0.1:{port}: {e}")))?;
    let port = listener
        .local_addr()
        .map_err(|e| Failure::Other(e.to_string()))?
        .port();
    let guard = Arc::new(security::Guard::new(port));
    io::say(&format!("http://127.0.0.1:{port}/?token={}", guard.token))?;
    io::warn(&format!(
        "matspline edit: editing {}; Ctrl-C ends the server",
        path.display()
    ));
    let editor = Arc::new(server::Editor { guard, path });
    axum::serve(listener, server::router(editor))
        .await
        .map_err(|e| Failure::Other(format!("the server failed: {e}")))
}
