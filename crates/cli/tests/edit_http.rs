//! `matspline edit`'s server over plain HTTP: the first line, the page, and every security rule
//! (token, Host, body limit, bad JSON, the one path it writes), the server answering after each.

use std::io::{BufRead, BufReader, Read, Write};
use std::net::TcpStream;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};

mod common;

/// A running `matspline edit`, killed when dropped.
struct Server {
    child: Child,
    port: u16,
    token: String,
    url: String,
}

impl Drop for Server {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// An empty scratch folder `target/tmp/edit_http/NAME`.
fn scratch(name: &str) -> PathBuf {
    common::fresh_scratch("edit_http", name)
}

fn fixture(name: &str) -> PathBuf {
    common::root().join("tests/fixtures/edit").join(name)
}

/// Starts `matspline edit PATH` and reads the URL off its first line.
fn start(path: &Path) -> Server {
    let mut child = Command::new(common::bin())
        .arg("edit")
        .arg(path)
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .expect("the binary runs");
    let mut line = String::new();
    BufReader::new(child.stdout.take().unwrap())
        .read_line(&mut line)
        .unwrap();
    let url = line.trim().to_string();
    let rest = url
        .strip_prefix("http://127.0.0.1:")
        .unwrap_or_else(|| panic!("first line is not the URL: {url:?}"));
    let (port, token) = rest.split_once("/?token=").expect("URL has the token");
    assert_eq!(token.len(), 32, "{url}");
    assert!(token.bytes().all(|b| b.is_ascii_hexdigit()), "{url}");
    Server {
        child,
        port: port.parse().unwrap(),
        token: token.to_string(),
        url,
    }
}

/// One response: the status and the body.
struct Reply {
    status: u16,
    body: String,
}

/// Sends `head` (request line and headers, without the blank line) and `body`, and reads the
/// whole response (`Connection: close`).
fn raw(port: u16, head: &str, body: &[u8]) -> Reply {
    let mut s = TcpStream::connect(("127.0.0.1", port)).unwrap();
    s.set_read_timeout(Some(std::time::Duration::from_secs(30)))
        .unwrap();
    let head = format!("{head}\r\nConnection: close\r\n\r\n");
    s.write_all(head.as_bytes()).unwrap();
    // A server that refuses a body early may close before it is all sent.
    let _ = s.write_all(body);
    let mut bytes = Vec::new();
    let _ = s.read_to_end(&mut bytes);
    let text = String::from_utf8_lossy(&bytes).into_owned();
    let status = text
        .split(' ')
        .nth(1)
        .and_then(|c| c.parse().ok())
        .unwrap_or_else(|| panic!("no status line in {text:?}"));
    let body = text
        .split_once("\r\n\r\n")
        .map(|(_, b)| b.to_string())
        .unwrap_or_default();
    Reply { status, body }
}

impl Server {
    fn host(&self) -> String {
        format!("127.0.0.1:{}", self.port)
    }

    fn get(&self, target: &str) -> Reply {
        raw(
            self.port,
            &format!("GET {target} HTTP/1.1\r\nHost: {}", self.host()),
            b"",
        )
    }

    fn post(&self, api: &str, body: &str) -> Reply {
        let head = format!(
            "POST {api}?token={} HTTP/1.1\r\nHost: {}\r\nContent-Type: application/json\r\nContent-Length: {}",
            self.token,
            self.host(),
            body.len()
        );
        raw(self.port, &head, body.as_bytes())
    }

    /// The server still answers a good request.
    fn still_serving(&self) {
        let r = self.get(&format!("/api/families?token={}", self.token));
        assert_eq!(r.status, 200, "{}", r.body);
        assert!(r.body.contains("\"kochanek-bartels\""), "{}", r.body);
    }
}

/// A refusal's body: `{"error": "…"}`, one line.
fn error_of(r: &Reply) -> String {
    let v: serde_json::Value =
        serde_json::from_str(&r.body).unwrap_or_else(|e| panic!("{e}: not JSON: {:?}", r.body));
    let msg = v["error"].as_str().expect("an error message").to_string();
    assert!(!msg.contains('\n'), "{msg}");
    msg
}

#[test]
fn first_line_is_the_url_and_the_page_is_served() {
    let s = start(&fixture("two_curves.json"));
    assert_eq!(
        s.url,
        format!("http://127.0.0.1:{}/?token={}", s.port, s.token)
    );
    let page = s.get(&format!("/?token={}", s.token));
    assert_eq!(page.status, 200);
    for attr in [
        "select name=\"basis\"",
        "data-action=\"save\"",
        "data-analysis",
    ] {
        assert!(page.body.contains(attr), "page lacks {attr}");
    }
    // The page's own requests carry the token, which the server wrote into it.
    assert!(page.body.contains(&format!("editor.js?token={}", s.token)));
    let js = s.get(&format!("/editor.js?token={}", s.token));
    assert_eq!(js.status, 200);
    assert!(js.body.contains("/api/evaluate"));
    let doc = s.get(&format!("/api/document?token={}", s.token));
    assert_eq!(doc.status, 200);
    let v: serde_json::Value = serde_json::from_str(&doc.body).unwrap();
    assert_eq!(v["curves"][1]["basis"], "tcb");
    // Evaluation: the exact segments, the analysis and the joints.
    let r = s.post("/api/evaluate", &format!("{{\"document\": {}}}", doc.body));
    assert_eq!(r.status, 200, "{}", r.body);
    let v: serde_json::Value = serde_json::from_str(&r.body).unwrap();
    assert_eq!(v["curves"][0]["segments"].as_array().unwrap().len(), 3);
    assert_eq!(v["curves"][1]["per_knot"], true);
    assert!(
        v["curves"][0]["analysis_text"]
            .as_str()
            .unwrap()
            .contains("interpolating")
    );
}

#[test]
fn no_token_or_a_wrong_one_is_403() {
    let s = start(&fixture("two_curves.json"));
    let wrong = "0".repeat(32);
    for target in [
        "/".to_string(),
        "/editor.js".to_string(),
        "/api/document".to_string(),
        format!("/?token={wrong}"),
        format!("/?token={}", &s.token[..31]),
        format!("/?token={}0", s.token),
        format!("/?tok={}", s.token),
        "/nowhere".to_string(),
    ] {
        let r = s.get(&target);
        assert_eq!(r.status, 403, "{target}: {}", r.body);
        assert!(error_of(&r).contains("token"), "{target}");
        s.still_serving();
    }
    // A wrong token on a write: 403, and nothing written.
    let d = scratch("wrong_token");
    let path = d.join("k.json");
    let t = start(&path);
    let head = format!(
        "POST /api/save?token={wrong} HTTP/1.1\r\nHost: {}\r\nContent-Length: 2",
        t.host()
    );
    assert_eq!(raw(t.port, &head, b"{}").status, 403);
    assert!(!path.exists());
    // The token may come in a header instead of the query.
    let head = format!(
        "GET /api/families HTTP/1.1\r\nHost: {}\r\nX-Matspline-Token: {}",
        s.host(),
        s.token
    );
    assert_eq!(raw(s.port, &head, b"").status, 200);
}

#[test]
fn a_host_other_than_ours_is_403_against_dns_rebinding() {
    let s = start(&fixture("two_curves.json"));
    let target = format!("/api/families?token={}", s.token);
    let other_port = s.port.wrapping_add(1);
    for host in [
        format!("evil.example:{}", s.port),
        "evil.example".to_string(),
        format!("127.0.0.1.nip.io:{}", s.port),
        format!("127.0.0.1:{other_port}"),
        format!("localhost:{other_port}"),
        "127.0.0.1".to_string(),
        format!("[::1]:{}", s.port),
    ] {
        let r = raw(
            s.port,
            &format!("GET {target} HTTP/1.1\r\nHost: {host}"),
            b"",
        );
        assert_eq!(r.status, 403, "{host}: {}", r.body);
        assert!(error_of(&r).contains("127.0.0.1 or localhost"), "{host}");
        s.still_serving();
    }
    for host in [
        format!("localhost:{}", s.port),
        format!("LocalHost:{}", s.port),
    ] {
        let r = raw(
            s.port,
            &format!("GET {target} HTTP/1.1\r\nHost: {host}"),
            b"",
        );
        assert_eq!(r.status, 200, "{host}");
    }
}

#[test]
fn a_body_over_the_limit_is_413() {
    let s = start(&fixture("two_curves.json"));
    let big = 4 * 1024 * 1024 + 1;
    for api in ["/api/evaluate", "/api/save", "/api/sweep"] {
        // The length alone refuses it: the server need not read it.
        let head = format!(
            "POST {api}?token={} HTTP/1.1\r\nHost: {}\r\nContent-Type: application/json\r\nContent-Length: {big}",
            s.token,
            s.host()
        );
        // Nothing of the body is sent: the refusal comes from the headers alone.
        let r = raw(s.port, &head, b"");
        assert_eq!(r.status, 413, "{api}: {}", r.body);
        assert!(error_of(&r).contains("over the limit"), "{api}");
        s.still_serving();
    }
    // A body of no declared length (chunked) is cut off as it grows past the limit, with the
    // same one-line refusal.
    let chunk = vec![b' '; 1 << 20];
    let mut chunked = Vec::new();
    for _ in 0..5 {
        chunked.extend_from_slice(format!("{:x}\r\n", chunk.len()).as_bytes());
        chunked.extend_from_slice(&chunk);
        chunked.extend_from_slice(b"\r\n");
    }
    chunked.extend_from_slice(b"0\r\n\r\n");
    let head = format!(
        "POST /api/evaluate?token={} HTTP/1.1\r\nHost: {}\r\nContent-Type: application/json\r\nTransfer-Encoding: chunked",
        s.token,
        s.host()
    );
    let r = raw(s.port, &head, &chunked);
    assert_eq!(r.status, 413, "chunked: {}", r.body);
    assert!(
        error_of(&r).contains("over the limit"),
        "chunked: {}",
        r.body
    );
    s.still_serving();
    // Just under the limit is read (and refused for what it is, not for its size).
    let body = format!(
        "{{\"document\": [[0, 0]], \"x\": \"{}\"}}",
        "a".repeat(4 * 1024 * 1024 - 64)
    );
    let r = s.post("/api/evaluate", &body);
    assert_eq!(r.status, 400, "{}", r.body);
    assert!(error_of(&r).contains("unknown field `x`"));
    s.still_serving();
}

#[test]
fn malformed_json_and_non_finite_numbers_are_400_with_one_message() {
    let s = start(&fixture("two_curves.json"));
    let cases = [
        ("/api/evaluate", "{\"document\": ", "bad request JSON: EOF"),
        ("/api/evaluate", "not json", "bad request JSON: expected"),
        (
            "/api/evaluate",
            "{\"document\": [[1e999, 0], [1, 1], [2, 2], [3, 3]]}",
            "out of range",
        ),
        (
            "/api/evaluate",
            "{\"document\": [[NaN, 0], [1, 1], [2, 2], [3, 3]]}",
            "bad request JSON",
        ),
        (
            "/api/evaluate",
            "{\"document\": [[Infinity, 0]]}",
            "bad request JSON",
        ),
        ("/api/evaluate", "{}", "missing field `document`"),
        (
            "/api/evaluate",
            "{\"document\": {\"curves\": [{\"knots\": [[0, 0]], \"colour\": 1}]}}",
            "curves[0].colour: unknown key",
        ),
        (
            "/api/evaluate",
            "{\"document\": {\"curves\": [{\"knots\": [[0, 0], [1, 1]], \"basis\": \"bspline\"}]}}",
            "at least 4 knots",
        ),
        (
            "/api/evaluate",
            "{\"document\": {\"curves\": [{\"knots\": [[0,0],[1,1],[2,2],[3,3]], \"basis\": \"cardinal(c=1e999)\"}]}}",
            "not a finite number",
        ),
        (
            "/api/sweep",
            "{\"document\": [[0,0],[1,1],[2,2],[3,3]], \"curve\": 0, \"param\": \"c\", \"from\": 1e999}",
            "out of range",
        ),
        (
            "/api/sweep",
            "{\"document\": [[0,0],[1,1],[2,2],[3,3]], \"curve\": 0, \"param\": \"c\", \"steps\": 100000}",
            "steps",
        ),
        (
            "/api/sweep",
            "{\"document\": {\"curves\": [{\"knots\": [[0,0],[1,1],[2,2],[3,3]], \"basis\": \"cardinal\"}]}, \"curve\": 0, \"param\": \"zz\"}",
            "no parameter `zz`",
        ),
        (
            "/api/locality",
            "{\"document\": [[0,0],[1,1],[2,2],[3,3]], \"curve\": 0, \"knot\": 99}",
            "knot 99",
        ),
        (
            "/api/locality",
            "{\"document\": [[0,0],[1,1],[2,2],[3,3]], \"curve\": 7, \"knot\": 0}",
            "curve 7",
        ),
        (
            "/api/locality",
            "{\"document\": [[0,0],[1,1],[2,2],[3,3]], \"curve\": -1, \"knot\": 0}",
            "bad request JSON",
        ),
        ("/api/save", "[1, 2", "bad request JSON"),
        ("/api/evaluate", "\u{0}\u{1}", "bad request JSON"),
    ];
    for (api, body, says) in cases {
        let r = s.post(api, body);
        assert_eq!(r.status, 400, "{api} {body}: {}", r.body);
        let msg = error_of(&r);
        assert!(msg.contains(says), "{api} {body}: {msg}");
        s.still_serving();
    }
    // Bytes that are not UTF-8.
    let head = format!(
        "POST /api/evaluate?token={} HTTP/1.1\r\nHost: {}\r\nContent-Length: 3",
        s.token,
        s.host()
    );
    let r = raw(s.port, &head, &[0xff, 0xfe, 0xfd]);
    assert_eq!(r.status, 400);
    assert!(error_of(&r).contains("not UTF-8"));
    s.still_serving();
}

#[test]
fn save_writes_path_and_nothing_else() {
    let d = scratch("save");
    let path = d.join("knots.json");
    let s = start(&path);
    // A new file: the page starts from a document of its own.
    let doc = s.get(&format!("/api/document?token={}", s.token));
    assert_eq!(doc.status, 200);
    assert!(!path.exists(), "nothing is written before Save");
    // A request that names another path is refused as an unknown field, and writes nothing.
    let elsewhere = d.join("elsewhere.json");
    let r = s.post(
        "/api/save",
        &format!(
            "{{\"document\": {}, \"path\": {:?}}}",
            doc.body,
            elsewhere.display().to_string()
        ),
    );
    assert_eq!(r.status, 400);
    assert!(error_of(&r).contains("unknown field `path`"));
    // A document the knot-file reader refuses is not saved.
    let r = s.post(
        "/api/save",
        "{\"document\": {\"curves\": [{\"knots\": [[0, 0]], \"basis\": \"nurbs\"}]}}",
    );
    assert_eq!(r.status, 400);
    assert!(error_of(&r).contains("unknown basis `nurbs`"));
    assert!(!path.exists());
    // A good one is, in the knot-file format every command reads.
    let edited = "{\"curves\": [{\"knots\": [[0, 0], [1, 2], [3, 2], [4, 0], [5, 1]], \"basis\": \"tspline(t1=0.25)\", \"ends\": \"pinned\"}]}";
    let r = s.post("/api/save", &format!("{{\"document\": {edited}}}"));
    assert_eq!(r.status, 200, "{}", r.body);
    let names: Vec<String> = std::fs::read_dir(&d)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert_eq!(names, ["knots.json"], "only PATH, no temporary left");
    let out = Command::new(common::bin())
        .args(["analyze", "--knots"])
        .arg(&path)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(String::from_utf8_lossy(&out.stdout).contains("pinned ends"));
    let back = s.get(&format!("/api/document?token={}", s.token));
    let a: serde_json::Value = serde_json::from_str(&back.body).unwrap();
    let b: serde_json::Value = serde_json::from_str(edited).unwrap();
    assert_eq!(a, b, "the saved file reads back as it was sent");
    s.still_serving();
}

#[test]
fn a_path_that_is_not_a_json_knot_file_is_refused_at_start() {
    let d = scratch("bad_path");
    let csv = d.join("k.csv");
    std::fs::write(&csv, "0,0\n1,1\n2,2\n3,3\n").unwrap();
    let big = d.join("big.json");
    std::fs::write(&big, format!("[[0, 0]{}]", ", [1, 1]".repeat(600_000))).unwrap();
    for (path, says) in [
        (csv, "the editor edits JSON knot files"),
        (d.clone(), "is a folder"),
        (
            big,
            "larger than the editor's request limit of 4194304 bytes",
        ),
    ] {
        let out = Command::new(common::bin())
            .arg("edit")
            .arg(&path)
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(2));
        assert!(out.stdout.is_empty());
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(says), "{err}");
    }
}

#[test]
fn sigint_and_sigterm_end_it_with_status_130() {
    for signal in ["-INT", "-TERM"] {
        let mut s = start(&fixture("two_curves.json"));
        s.still_serving();
        let killed = Command::new("kill")
            .args([signal, &s.child.id().to_string()])
            .status()
            .unwrap();
        assert!(killed.success());
        let status = s.child.wait().unwrap();
        assert_eq!(status.code(), Some(130), "{signal}");
    }
}

#[test]
fn exports_are_what_svg_usd_and_render_make() {
    let s = start(&fixture("two_curves.json"));
    let doc = s.get(&format!("/api/document?token={}", s.token)).body;
    let body = format!("{{\"document\": {doc}}}");
    let svg = s.post("/api/export/svg", &body);
    assert_eq!(svg.status, 200);
    let by_command = Command::new(common::bin())
        .args(["svg", "--knots"])
        .arg(fixture("two_curves.json"))
        .output()
        .unwrap();
    assert_eq!(
        svg.body,
        String::from_utf8_lossy(&by_command.stdout),
        "as `matspline svg`"
    );
    let usd = s.post("/api/export/usd", &body);
    assert_eq!(usd.status, 200);
    assert!(
        usd.body.starts_with("#usda 1.0"),
        "{}",
        &usd.body[..40.min(usd.body.len())]
    );
    assert!(usd.body.contains("BasisCurves"));
    // A curve's colour goes with it, as `matspline usd` writes it.
    let coloured = "{\"document\": {\"curves\": [{\"knots\": [[0,0],[1,2],[3,2],[4,0]], \"basis\": \"bspline\", \"color\": [1, 0.5, 0.25]}]}}";
    let usd = s.post("/api/export/usd", coloured);
    assert_eq!(usd.status, 200, "{}", usd.body);
    assert!(usd.body.contains("primvars:displayColor"), "{}", usd.body);
    let bad = s.post("/api/export/png", "{\"document\": 3}");
    assert_eq!(bad.status, 400);
    if std::env::var("MATSPLINE_SKIP_GPU_TESTS").as_deref() == Ok("1") {
        return;
    }
    // The PNG, read as bytes: the GPU renderer's picture, 800 × 560, not blank.
    let head = format!(
        "POST /api/export/png?token={} HTTP/1.1\r\nHost: {}\r\nContent-Length: {}\r\nConnection: close\r\n\r\n",
        s.token,
        s.host(),
        body.len()
    );
    let mut t = TcpStream::connect(("127.0.0.1", s.port)).unwrap();
    t.write_all(head.as_bytes()).unwrap();
    t.write_all(body.as_bytes()).unwrap();
    let mut bytes = Vec::new();
    t.read_to_end(&mut bytes).unwrap();
    let at = bytes.windows(4).position(|w| w == b"\r\n\r\n").unwrap() + 4;
    assert!(
        bytes.starts_with(b"HTTP/1.1 200"),
        "{}",
        String::from_utf8_lossy(&bytes[..at])
    );
    let png = image::load_from_memory(&bytes[at..]).unwrap().to_rgba8();
    assert_eq!(png.dimensions(), (800, 560));
    let inked = png
        .pixels()
        .filter(|p| p.0[0] < 128 || p.0[1] < 128)
        .count();
    assert!(inked > 1000, "{inked} inked pixels");
}
