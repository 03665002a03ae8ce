//! The editor's rules as a local server: a secret token, a `Host` of this machine at our port, and a body limit.
//!
//! Any web page the user visits can send requests to `127.0.0.1`; the token (in the URL the
//! command prints, nowhere else) keeps them out, and the `Host` check keeps out a page that
//! rebinds its own DNS name to `127.0.0.1` (its requests carry its name, not ours).

use axum::extract::{Request, State};
use axum::http::{HeaderMap, StatusCode, header};
use axum::middleware::Next;
use axum::response::{IntoResponse, Response};
use std::sync::Arc;

/// The most a request body may hold: a knot file of some hundred thousand knots.
pub const BODY_LIMIT: usize = 4 * 1024 * 1024;

/// The header a script may send the token in, instead of the `token` query parameter.
pub const TOKEN_HEADER: &str = "x-matspline-token";

/// What every request is checked against.
pub struct Guard {
    /// The secret of the printed URL: 32 hexadecimal digits.
    pub token: String,
    /// The `Host` values we answer: `127.0.0.1:PORT` and `localhost:PORT`.
    pub hosts: [String; 2],
}

impl Guard {
    /// A new random token, for the server at `port`.
    pub fn new(port: u16) -> Guard {
        Guard {
            token: random_token(),
            hosts: [format!("127.0.0.1:{port}"), format!("localhost:{port}")],
        }
    }

    /// Whether the request's `Host` is ours (compared without regard to case, as host names are).
    fn host_ok(&self, headers: &HeaderMap) -> bool {
        let mut hosts = headers.get_all(header::HOST).iter();
        match (hosts.next(), hosts.next()) {
            (Some(h), None) => h
                .to_str()
                .is_ok_and(|h| self.hosts.iter().any(|ours| ours.eq_ignore_ascii_case(h))),
            _ => false,
        }
    }

    /// Whether the request carries the token, in the query (`token=…`) or in [`TOKEN_HEADER`].
    fn token_ok(&self, query: Option<&str>, headers: &HeaderMap) -> bool {
        let from_query = query.into_iter().flat_map(|q| q.split('&')).any(|pair| {
            pair.strip_prefix("token=")
                .is_some_and(|t| same(t.as_bytes(), self.token.as_bytes()))
        });
        let from_header = headers
            .get(TOKEN_HEADER)
            .is_some_and(|t| same(t.as_bytes(), self.token.as_bytes()));
        from_query || from_header
    }
}

/// Equality in time independent of where the first difference is.
fn same(a: &[u8], b: &[u8]) -> bool {
    a.len() == b.len() && a.iter().zip(b).fold(0u8, |acc, (x, y)| acc | (x ^ y)) == 0
}

/// 128 bits from the operating system (`/dev/urandom`), else from std's randomly keyed hasher
/// (itself seeded from the operating system).
fn random_token() -> String {
    use std::io::Read;
    let mut bytes = [0u8; 16];
    let from_os = std::fs::File::open("/dev/urandom").and_then(|mut f| f.read_exact(&mut bytes));
    if from_os.is_err() {
        use std::hash::{BuildHasher, Hasher};
        for (i, chunk) in bytes.chunks_mut(8).enumerate() {
            let mut h = std::collections::hash_map::RandomState::new().build_hasher();
            h.write_usize(i);
            chunk.copy_from_slice(&h.finish().to_le_bytes());
        }
    }
    bytes.iter().map(|b| format!("{b:02x}")).collect()
}

/// A refusal: the status and one line saying why, as JSON `{"error": "…"}`.
pub fn refuse(status: StatusCode, why: &str) -> Response {
    (status, axum::Json(serde_json::json!({ "error": why }))).into_response()
}

/// The middleware: a wrong `Host` or a missing token is 403 before anything else is read.
pub async fn check(State(guard): State<Arc<Guard>>, request: Request, next: Next) -> Response {
    if !guard.host_ok(request.headers()) {
        return refuse(
            StatusCode::FORBIDDEN,
            "this server answers only requests for 127.0.0.1 or localhost at its own port",
        );
    }
    if !guard.token_ok(request.uri().query(), request.headers()) {
        return refuse(
            StatusCode::FORBIDDEN,
            "missing or wrong token: open the URL that `matspline edit` printed",
        );
    }
    // A declared length over the limit is refused before a byte of the body is read; a body
    // without one (chunked) is cut off by the router's `DefaultBodyLimit` as it grows past it.
    let declared = request
        .headers()
        .get(header::CONTENT_LENGTH)
        .and_then(|v| v.to_str().ok())
        .and_then(|v| v.parse::<u64>().ok());
    if declared.is_some_and(|n| n > BODY_LIMIT as u64) {
        return refuse(
            StatusCode::PAYLOAD_TOO_LARGE,
            &format!("the request body is over the limit of {BODY_LIMIT} bytes"),
        );
    }
    let response = next.run(request).await;
    // A body of no declared length (chunked) is cut off by `DefaultBodyLimit` as it grows past
    // the limit, and axum's rejection is plain text: it gets the same one-line JSON refusal.
    if response.status() == StatusCode::PAYLOAD_TOO_LARGE {
        return refuse(
            StatusCode::PAYLOAD_TOO_LARGE,
            &format!("the request body is over the limit of {BODY_LIMIT} bytes"),
        );
    }
    response
}

#[cfg(test)]
mod tests {
    use super::*;

    fn headers(host: &str) -> HeaderMap {
        let mut h = HeaderMap::new();
        h.insert(header::HOST, host.parse().unwrap());
        h
    }

    #[test]
    fn hosts_and_tokens() {
        let g = Guard::new(8123);
        assert_eq!(g.token.len(), 32);
        assert!(g.host_ok(&headers("127.0.0.1:8123")));
        assert!(g.host_ok(&headers("LOCALHOST:8123")));
        assert!(!g.host_ok(&headers("127.0.0.1:8124")));
        assert!(!g.host_ok(&headers("evil.example:8123")));
        assert!(!g.host_ok(&HeaderMap::new()));
        let q = format!("a=1&token={}", g.token);
        assert!(g.token_ok(Some(&q), &HeaderMap::new()));
        assert!(!g.token_ok(Some("token=0"), &HeaderMap::new()));
        assert!(!g.token_ok(None, &HeaderMap::new()));
        assert_ne!(Guard::new(1).token, g.token);
    }
}
