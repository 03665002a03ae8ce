//! The editor's HTTP routes: the embedded page, the JSON API of `docs/editor.md`, and the one file it writes.

use super::api::{self, BadRequest, DocumentRequest, LocalityRequest, SweepRequest};
use super::security::{self, BODY_LIMIT, Guard};
use super::{exports, model, page};
use crate::io;
use axum::Router;
use axum::body::Bytes;
use axum::extract::{DefaultBodyLimit, State};
use axum::http::{StatusCode, header};
use axum::response::{IntoResponse, Response};
use axum::routing::{get, post};
use serde_json::Value;
use std::path::PathBuf;
use std::sync::Arc;

/// What the handlers share: the guard (for the page's token) and the one file Save writes.
pub struct Editor {
    /// The token and hosts.
    pub guard: Arc<Guard>,
    /// The knot file: the only path the server ever writes.
    pub path: PathBuf,
}

type Shared = State<Arc<Editor>>;

impl IntoResponse for BadRequest {
    fn into_response(self) -> Response {
        security::refuse(StatusCode::BAD_REQUEST, &self.0)
    }
}

/// Every route, behind the guard and the body limit.
pub fn router(editor: Arc<Editor>) -> Router {
    let guard = editor.guard.clone();
    Router::new()
        .route("/", get(index))
        .route(
            "/editor.js",
            get(|| async { asset("text/javascript", page::JS) }),
        )
        .route(
            "/editor.css",
            get(|| async { asset("text/css", page::CSS) }),
        )
        .route(
            "/api/families",
            get(|| async { axum::Json(model::families()) }),
        )
        .route("/api/document", get(document))
        .route("/api/evaluate", post(evaluate))
        .route("/api/locality", post(locality))
        .route("/api/sweep", post(sweep))
        .route("/api/save", post(save))
        .route("/api/export/svg", post(export_svg))
        .route("/api/export/usd", post(export_usd))
        .route("/api/export/png", post(export_png))
        .fallback(|| async { security::refuse(StatusCode::NOT_FOUND, "no such page") })
        .layer(DefaultBodyLimit::max(BODY_LIMIT))
        .layer(axum::middleware::from_fn_with_state(guard, security::check))
        .with_state(editor)
}

fn asset(kind: &'static str, text: &'static str) -> Response {
    ([(header::CONTENT_TYPE, kind)], text).into_response()
}

/// The page, with the token for its own requests.
async fn index(State(e): Shared) -> Response {
    let html = page::HTML.replace("{{TOKEN}}", &e.guard.token);
    (
        [
            (header::CONTENT_TYPE, "text/html; charset=utf-8"),
            // The page loads nothing from anywhere but this server.
            (
                header::CONTENT_SECURITY_POLICY,
                "default-src 'self'; img-src 'self' data: blob:; style-src 'self'",
            ),
        ],
        html,
    )
        .into_response()
}

/// A body over the limit is 413 before it is parsed; axum's rejection says so.
fn body<T: serde::de::DeserializeOwned>(bytes: &Bytes) -> Result<T, BadRequest> {
    api::parse(bytes)
}

/// `GET /api/document`: the knot file as it is on disk, or a new one where there is none yet.
async fn document(State(e): Shared) -> Result<axum::Json<Value>, BadRequest> {
    let path = e.path.clone();
    let value = tokio::task::spawn_blocking(move || super::read_document(&path))
        .await
        .map_err(|err| BadRequest::new(format!("reading the document failed: {err}")))??;
    Ok(axum::Json(value))
}

async fn evaluate(bytes: Bytes) -> Result<axum::Json<Value>, BadRequest> {
    let r: DocumentRequest = body(&bytes)?;
    model::evaluate(&r.document).map(axum::Json)
}

async fn locality(bytes: Bytes) -> Result<axum::Json<Value>, BadRequest> {
    let r: LocalityRequest = body(&bytes)?;
    model::locality(&r.document, r.curve, r.knot).map(axum::Json)
}

async fn sweep(bytes: Bytes) -> Result<axum::Json<Value>, BadRequest> {
    let r: SweepRequest = body(&bytes)?;
    let from = api::finite(r.from.unwrap_or(0.0), "from")?;
    let to = api::finite(r.to.unwrap_or(1.0), "to")?;
    let steps = r.steps.unwrap_or(5);
    model::sweep(&r.document, r.curve, &r.param, (from, to, steps)).map(axum::Json)
}

/// `POST /api/save`: the document, checked as every command reads it, written to PATH
/// atomically (a temporary beside it, renamed when complete). No other path is ever written.
async fn save(State(e): Shared, bytes: Bytes) -> Result<axum::Json<Value>, Response> {
    let r: DocumentRequest = body(&bytes).map_err(IntoResponse::into_response)?;
    model::build(&r.document).map_err(IntoResponse::into_response)?;
    let text = serde_json::to_string_pretty(&r.document)
        .map_err(|err| BadRequest::new(err).into_response())?
        + "\n";
    let path = e.path.clone();
    let written = tokio::task::spawn_blocking(move || {
        io::write_file(&path, |w| w.write_all(text.as_bytes())).map(|()| text.len())
    })
    .await;
    match written {
        Ok(Ok(n)) => Ok(axum::Json(serde_json::json!({
            "saved": e.path.display().to_string(),
            "bytes": n,
        }))),
        Ok(Err(f)) => Err(security::refuse(
            StatusCode::INTERNAL_SERVER_ERROR,
            &crate::one_paragraph(&super::failure_text(f)),
        )),
        Err(err) => Err(security::refuse(
            StatusCode::INTERNAL_SERVER_ERROR,
            &format!("saving failed: {err}"),
        )),
    }
}

async fn export_svg(bytes: Bytes) -> Result<Response, BadRequest> {
    let r: DocumentRequest = body(&bytes)?;
    let svg = exports::svg(&model::build(&r.document)?)?;
    Ok(([(header::CONTENT_TYPE, "image/svg+xml")], svg).into_response())
}

async fn export_usd(bytes: Bytes) -> Result<Response, BadRequest> {
    let r: DocumentRequest = body(&bytes)?;
    let usda = exports::usda(&model::build(&r.document)?)?;
    Ok(([(header::CONTENT_TYPE, "model/vnd.usda")], usda).into_response())
}

/// The GPU's work runs off the server's thread; no adapter is status 500 with the command line's
/// message.
async fn export_png(bytes: Bytes) -> Result<Response, Response> {
    let r: DocumentRequest = body(&bytes).map_err(IntoResponse::into_response)?;
    let curves = model::build(&r.document).map_err(IntoResponse::into_response)?;
    let made = tokio::task::spawn_blocking(move || exports::png(&curves)).await;
    let failed = |why: String| security::refuse(StatusCode::INTERNAL_SERVER_ERROR, &why);
    match made {
        Ok(Ok(png)) => Ok(([(header::CONTENT_TYPE, "image/png")], png).into_response()),
        Ok(Err(f)) => Err(failed(crate::one_paragraph(&super::failure_text(f)))),
        Err(e) => Err(failed(format!("the export failed: {e}"))),
    }
}
