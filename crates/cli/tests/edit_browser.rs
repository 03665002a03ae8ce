//! `matspline edit` in a real browser: headless Chromium driven over WebDriver (chromedriver).
//!
//! One browser for the whole file (Chromium is heavy on a small machine), one server per scenario:
//! a knot dragged with pointer actions moves exactly the segments the family's locality predicts;
//! a parameter changed makes the analysis panel say what `matspline analyze` says; a family
//! switched; a save that `matspline tessellate --knots PATH` reads as the curve the page drew; the
//! sweep view against a golden screenshot (FLIP). Chromium or chromedriver missing fails the test
//! unless `MATSPLINE_SKIP_BROWSER_TESTS=1`; `MATSPLINE_BLESS=1` rewrites the golden
//! (`assets/golden/editor_sweep.png`) and the README's screenshot (`docs/editor.png`).

use fantoccini::actions::{InputSource, MOUSE_BUTTON_LEFT, MouseActions, PointerAction};
use fantoccini::{Client, ClientBuilder, Locator};
use std::io::BufRead;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

mod common;

const CHROMIUM: &str = "/usr/bin/chromium";
const CHROMEDRIVER: &str = "/usr/bin/chromedriver";
/// The mean FLIP error a golden screenshot may differ by (the library's goldens' bound).
const FLIP_MEAN: f32 = 0.005;

fn fixture(name: &str) -> PathBuf {
    common::root().join("tests/fixtures/edit").join(name)
}

/// An empty scratch folder `target/tmp/edit_browser/NAME`.
fn fresh(name: &str) -> PathBuf {
    common::fresh_scratch("edit_browser", name)
}

fn matspline(args: &[&str]) -> String {
    let out = common::matspline(args);
    assert!(
        out.status.success(),
        "matspline {args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).unwrap()
}

/// A process killed when dropped: chromedriver, or `matspline edit`.
struct Killed(Child);

impl Drop for Killed {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

/// `matspline edit PATH`, and the URL it printed.
fn serve(path: &Path) -> (Killed, String) {
    let mut child = Command::new(common::bin())
        .arg("edit")
        .arg(path)
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let mut url = String::new();
    std::io::BufReader::new(child.stdout.take().unwrap())
        .read_line(&mut url)
        .unwrap();
    (Killed(child), url.trim().to_string())
}

fn free_port() -> u16 {
    std::net::TcpListener::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port()
}

/// chromedriver on a free port and a headless Chromium session of a fixed window size, or `None`
/// where `MATSPLINE_SKIP_BROWSER_TESTS=1`.
async fn browser() -> Option<(Killed, Client)> {
    if std::env::var("MATSPLINE_SKIP_BROWSER_TESTS").as_deref() == Ok("1") {
        eprintln!("MATSPLINE_SKIP_BROWSER_TESTS=1: skipping the browser tests");
        return None;
    }
    for program in [CHROMIUM, CHROMEDRIVER] {
        assert!(
            Path::new(program).exists(),
            "{program} is missing: install Debian's `chromium` and `chromium-driver` (.ci/run does), \
             or set MATSPLINE_SKIP_BROWSER_TESTS=1 to skip the browser tests deliberately"
        );
    }
    let port = free_port();
    let driver = Killed(
        Command::new(CHROMEDRIVER)
            .arg(format!("--port={port}"))
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .unwrap(),
    );
    let caps: serde_json::Map<String, serde_json::Value> = serde_json::from_value(serde_json::json!({
        "goog:chromeOptions": {
            "binary": CHROMIUM,
            "args": ["--headless=new", "--no-sandbox", "--disable-gpu", "--window-size=1400,1000",
                     "--force-device-scale-factor=1", "--hide-scrollbars", "--font-render-hinting=none"],
        }
    }))
    .unwrap();
    let connector = hyper_util::client::legacy::connect::HttpConnector::new();
    let started = Instant::now();
    loop {
        let client = ClientBuilder::new(connector.clone())
            .capabilities(caps.clone())
            .connect(&format!("http://127.0.0.1:{port}"))
            .await;
        match client {
            Ok(c) => return Some((driver, c)),
            Err(e) if started.elapsed() > Duration::from_secs(60) => {
                panic!("chromedriver did not start a Chromium session: {e}")
            }
            Err(_) => tokio::time::sleep(Duration::from_millis(200)).await,
        }
    }
}

/// Waits until the page has no request in flight (`body[data-pending="0"]`).
async fn settled(c: &Client) {
    let started = Instant::now();
    loop {
        let pending = c
            .execute("return document.body.dataset.pending", vec![])
            .await
            .unwrap();
        if pending == "0" {
            return;
        }
        assert!(
            started.elapsed() < Duration::from_secs(60),
            "the page never settled"
        );
        tokio::time::sleep(Duration::from_millis(50)).await;
    }
}

/// Waits until the analysis panel is of the basis `spec`, and the page has settled.
async fn panel_of(c: &Client, spec: &str) {
    let started = Instant::now();
    loop {
        let now = c
            .execute(
                "return document.querySelector('[data-analysis]').dataset.spec",
                vec![],
            )
            .await
            .unwrap();
        if now == spec {
            return settled(c).await;
        }
        assert!(
            started.elapsed() < Duration::from_secs(30),
            "the panel shows {now}, not {spec}"
        );
        tokio::time::sleep(Duration::from_millis(50)).await;
    }
}

async fn open(c: &Client, url: &str) {
    c.goto(url).await.unwrap();
    c.wait()
        .at_most(Duration::from_secs(60))
        .for_element(Locator::Css("[data-curve-path=\"0\"]"))
        .await
        .unwrap();
    settled(c).await;
}

/// Copies the fixture `name` to `file` in a fresh scratch folder `group`, serves it with
/// `matspline edit` and opens the page: the server (ended when dropped) and the copy's path.
async fn edit_copy(c: &Client, group: &str, name: &str, file: &str) -> (Killed, PathBuf) {
    let path = fresh(group).join(file);
    std::fs::copy(fixture(name), &path).unwrap();
    let (server, url) = serve(&path);
    open(c, &url).await;
    (server, path)
}

/// Each segment's drawn path of curve `k`, in order.
async fn segment_paths(c: &Client, k: usize) -> Vec<String> {
    let script = format!(
        "return [...document.querySelectorAll('path[data-curve=\"{k}\"][data-segment]')].map(p => p.getAttribute('d'))"
    );
    serde_json::from_value(c.execute(&script, vec![]).await.unwrap()).unwrap()
}

async fn text(c: &Client, css: &str) -> String {
    let v = c
        .execute(
            &format!("return document.querySelector('{css}').textContent"),
            vec![],
        )
        .await
        .unwrap();
    v.as_str().unwrap().to_string()
}

/// Drags knot `i` of curve 0 by `(dx, dy)` pixels; returns the segments highlighted as moving
/// while it was held.
async fn drag(c: &Client, i: usize, (dx, dy): (f64, f64)) -> Vec<usize> {
    let handle = c
        .find(Locator::Css(&format!(
            "circle[data-curve=\"0\"][data-knot=\"{i}\"]"
        )))
        .await
        .unwrap();
    let step = Some(Duration::from_millis(100));
    let press = MouseActions::new("mouse".into())
        .then(PointerAction::MoveToElement {
            element: handle,
            duration: None,
            x: 0.0,
            y: 0.0,
        })
        .then(PointerAction::Down {
            button: MOUSE_BUTTON_LEFT,
        })
        .then(PointerAction::MoveBy {
            duration: step,
            x: dx / 2.0,
            y: dy / 2.0,
        });
    c.perform_actions(press).await.unwrap();
    let started = Instant::now();
    let moved = loop {
        let v = c
            .execute(
                "return [...document.querySelectorAll('path[data-curve=\"0\"][data-moved=\"yes\"]')].map(p => Number(p.dataset.segment))",
                vec![],
            )
            .await
            .unwrap();
        let moved: Vec<usize> = serde_json::from_value(v).unwrap();
        if !moved.is_empty() || started.elapsed() > Duration::from_secs(30) {
            break moved;
        }
        tokio::time::sleep(Duration::from_millis(50)).await;
    };
    let release = MouseActions::new("mouse".into())
        .then(PointerAction::MoveBy {
            duration: step,
            x: dx / 2.0,
            y: dy / 2.0,
        })
        .then(PointerAction::Up {
            button: MOUSE_BUTTON_LEFT,
        });
    c.perform_actions(release).await.unwrap();
    settled(c).await;
    moved
}

async fn drag_moves_only_the_segments_locality_predicts(c: &Client) {
    let (_server, _) = edit_copy(c, "drag", "bspline.json", "k.json").await;
    let before = segment_paths(c, 0).await;
    assert_eq!(before.len(), 5, "8 knots of an open B-spline: 5 segments");
    for knot in [3usize, 0, 7] {
        let before = segment_paths(c, 0).await;
        // A uniform B-spline's segment j is its knots j..j+3: knot i moves segments i-3..=i.
        let predicted: Vec<usize> = (knot.saturating_sub(3)..=knot.min(4)).collect();
        let highlighted = drag(c, knot, (30.0, -40.0)).await;
        assert_eq!(
            highlighted, predicted,
            "knot {knot}: highlighted while dragged"
        );
        let after = segment_paths(c, 0).await;
        let changed: Vec<usize> = (0..5).filter(|&j| before[j] != after[j]).collect();
        assert_eq!(
            changed, predicted,
            "knot {knot}: segments whose geometry changed"
        );
    }
    // The dragged knot moved in the document, the others not.
    let doc = c
        .execute("return window.matsplineEditor.doc", vec![])
        .await
        .unwrap();
    let start: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(fixture("bspline.json")).unwrap()).unwrap();
    for i in 0..8 {
        let same = doc["curves"][0]["knots"][i] == start["curves"][0]["knots"][i];
        assert_eq!(same, ![0, 3, 7].contains(&i), "knot {i}");
    }
}

async fn parameter_and_family_match_analyze(c: &Client) {
    let (_server, _) = edit_copy(c, "params", "two_curves.json", "k.json").await;
    // The slider `c` to 0.25, as a person's drag of it ends.
    c.execute(
        "const s = document.querySelector('input[data-param=\"c\"]'); s.value = '0.25'; \
         s.dispatchEvent(new Event('input', {bubbles: true}));",
        vec![],
    )
    .await
    .unwrap();
    panel_of(c, "cardinal(c=0.25)").await;
    let panel = text(c, "[data-analysis-text]").await;
    assert_eq!(
        panel,
        matspline(&["analyze", "cardinal(c=0.25)"]).trim_end()
    );
    // The per-knot curve: its joints, knot by knot, as `analyze --knots` says them.
    let curve = c
        .find(Locator::Css("select[name=\"curve\"]"))
        .await
        .unwrap();
    curve.select_by_value("1").await.unwrap();
    panel_of(c, "kochanek-bartels(tension=0.0, continuity=0.0, bias=0.0)").await;
    let joints = text(c, "[data-joints-text]").await;
    assert!(
        joints.contains("knots with their own parameters"),
        "{joints}"
    );
    assert_eq!(
        text(c, "[data-analysis-text]").await,
        matspline(&["analyze", "tcb"]).trim_end(),
        "the spec's own basis"
    );
    let by_file = matspline(&[
        "analyze",
        "--knots",
        fixture("two_curves.json").to_str().unwrap(),
    ]);
    assert!(by_file.contains(&joints), "{joints}\nnot in\n{by_file}");
    // Back to curve 0, another family: its own sliders, its own analysis, another curve.
    curve.select_by_value("0").await.unwrap();
    panel_of(c, "cardinal(c=0.25)").await;
    let before = segment_paths(c, 0).await;
    let basis = c
        .find(Locator::Css("select[name=\"basis\"]"))
        .await
        .unwrap();
    basis.select_by_value("tspline").await.unwrap();
    panel_of(c, "tspline(t1=0.5, t2=1.0)").await;
    for p in ["t1", "t2"] {
        c.find(Locator::Css(&format!("input[data-param=\"{p}\"]")))
            .await
            .unwrap();
    }
    assert!(
        c.find_all(Locator::Css("input[data-param=\"c\"]"))
            .await
            .unwrap()
            .is_empty()
    );
    assert_eq!(
        text(c, "[data-analysis-text]").await,
        matspline(&["analyze", "tspline(t1=0.5, t2=1.0)"]).trim_end()
    );
    assert_ne!(before, segment_paths(c, 0).await, "the curve is redrawn");
    // End modes: 6 knots closed are 6 segments, open 3.
    let ends = c.find(Locator::Css("select[name=\"ends\"]")).await.unwrap();
    for (mode, n) in [("closed", 6), ("open", 3)] {
        ends.select_by_value(mode).await.unwrap();
        let started = Instant::now();
        while segment_paths(c, 0).await.len() != n {
            assert!(
                started.elapsed() < Duration::from_secs(30),
                "{mode}: not {n} segments"
            );
            tokio::time::sleep(Duration::from_millis(50)).await;
        }
        settled(c).await;
    }
    // A family the knots cannot make (an open Bézier needs 3n + 1 knots) is refused and undone.
    basis.select_by_value("bezier").await.unwrap();
    let started = Instant::now();
    let status = loop {
        let s = text(c, "[data-status]").await;
        if s.contains("(undone)") {
            break s;
        }
        assert!(
            started.elapsed() < Duration::from_secs(30),
            "not refused: {s}"
        );
        tokio::time::sleep(Duration::from_millis(50)).await;
    };
    settled(c).await;
    assert!(status.contains("3n + 1"), "{status}");
    let kept = c
        .execute(
            "return [window.matsplineEditor.doc.curves[0].basis, document.querySelector('select[name=\"basis\"]').value]",
            vec![],
        )
        .await
        .unwrap();
    assert_eq!(kept, serde_json::json!(["tspline", "tspline"]));
}

async fn click(c: &Client, css: &str) {
    c.find(Locator::Css(css))
        .await
        .unwrap()
        .click()
        .await
        .unwrap();
}

async fn knot_count(c: &Client, k: usize) -> usize {
    let v = c
        .execute(
            &format!("return window.matsplineEditor.doc.curves[{k}].knots.length"),
            vec![],
        )
        .await
        .unwrap();
    v.as_u64().unwrap() as usize
}

/// The document the page edits, written where `matspline` can read it.
async fn document_to(c: &Client, path: &Path) {
    let doc = c
        .execute("return window.matsplineEditor.doc", vec![])
        .await
        .unwrap();
    std::fs::write(path, doc.to_string()).unwrap();
}

async fn knot_params_knot_edits_and_a_typed_matrix(c: &Client) {
    let (_server, path) = edit_copy(c, "knots", "two_curves.json", "k.json").await;
    // A click on knot 2 of the Kochanek–Bartels curve selects it (and leaves it where it is).
    let before = segment_paths(c, 1).await;
    click(c, "circle[data-curve=\"1\"][data-knot=\"2\"]").await;
    settled(c).await;
    assert_eq!(before, segment_paths(c, 1).await, "a click moves nothing");
    // Its own tension: the joints, knot by knot, as `analyze --knots` says them of the document.
    c.execute(
        "const f = document.querySelector('input[data-knot-param=\"tension\"]'); f.value = '0.9'; \
         f.dispatchEvent(new Event('change', {bubbles: true}));",
        vec![],
    )
    .await
    .unwrap();
    settled(c).await;
    let params = c
        .execute(
            "return window.matsplineEditor.doc.curves[1].params[2]",
            vec![],
        )
        .await
        .unwrap();
    assert_eq!(
        params,
        serde_json::json!({"continuity": 0.6, "tension": 0.9})
    );
    assert_ne!(
        before,
        segment_paths(c, 1).await,
        "the knot's tension redraws the curve"
    );
    let file = path.with_file_name("as_edited.json");
    document_to(c, &file).await;
    let joints = text(c, "[data-joints-text]").await;
    let by_file = matspline(&["analyze", "--knots", file.to_str().unwrap()]);
    assert!(by_file.contains(&joints), "{joints}\nnot in\n{by_file}");
    // Insert after the selected knot, then delete it: the knots and their parameters.
    let with_tension = segment_paths(c, 1).await;
    click(c, "[data-action=\"insert\"]").await;
    settled(c).await;
    assert_eq!(knot_count(c, 1).await, 7);
    assert_eq!(
        segment_paths(c, 1).await.len(),
        6,
        "a pinned curve of 7 knots"
    );
    click(c, "[data-action=\"delete\"]").await;
    settled(c).await;
    assert_eq!(knot_count(c, 1).await, 6);
    assert_eq!(segment_paths(c, 1).await, with_tension, "back as it was");
    // Curve 0 with a typed matrix: Catmull-Rom's, which the panel analyses as `analyze` does.
    let curve = c
        .find(Locator::Css("select[name=\"curve\"]"))
        .await
        .unwrap();
    curve.select_by_value("0").await.unwrap();
    let basis = c
        .find(Locator::Css("select[name=\"basis\"]"))
        .await
        .unwrap();
    basis.select_by_value("matrix").await.unwrap();
    let typed = "-0.5, 1.5, -1.5, 0.5, 1, -2.5, 2, -0.5, -0.5, 0, 0.5, 0, 0, 1, 0, 0";
    c.find(Locator::Css("textarea[name=\"matrix\"]"))
        .await
        .unwrap()
        .send_keys(typed)
        .await
        .unwrap();
    click(c, "[data-action=\"apply-matrix\"]").await;
    let spec = matspline(&["matrix", &format!("matrix({typed})"), "--json"]);
    assert!(spec.contains("\"step\":1"), "{spec}");
    let started = Instant::now();
    let shown = loop {
        let now = c
            .execute(
                "return document.querySelector('[data-analysis]').dataset.spec",
                vec![],
            )
            .await
            .unwrap();
        if now.as_str().is_some_and(|s| s.starts_with("matrix(")) {
            break now.as_str().unwrap().to_string();
        }
        assert!(
            started.elapsed() < Duration::from_secs(30),
            "no matrix: {now}"
        );
        tokio::time::sleep(Duration::from_millis(50)).await;
    };
    settled(c).await;
    assert_eq!(
        text(c, "[data-analysis-text]").await,
        matspline(&["analyze", &shown]).trim_end()
    );
    assert_eq!(
        text(c, "[data-analysis-text]").await,
        matspline(&["analyze", "catmull-rom"]).trim_end(),
        "Catmull-Rom's matrix is Catmull-Rom"
    );
}

/// A cubic Bézier at `t`.
fn bezier(p: &[[f64; 4]; 4], t: f64) -> [f64; 2] {
    let s = 1.0 - t;
    let w = [s * s * s, 3.0 * s * s * t, 3.0 * s * t * t, t * t * t];
    let mut out = [0.0; 2];
    for (wk, pk) in w.iter().zip(p) {
        out[0] += wk * pk[0];
        out[1] += wk * pk[1];
    }
    out
}

async fn save_is_read_by_tessellate(c: &Client) {
    let (_server, path) = edit_copy(c, "save", "two_curves.json", "edited.json").await;
    drag(c, 2, (-25.0, 35.0)).await;
    c.find(Locator::Css("[data-action=\"save\"]"))
        .await
        .unwrap()
        .click()
        .await
        .unwrap();
    let started = Instant::now();
    while c
        .execute("return document.body.dataset.saved", vec![])
        .await
        .unwrap()
        != "1"
    {
        assert!(started.elapsed() < Duration::from_secs(30), "no save");
        tokio::time::sleep(Duration::from_millis(50)).await;
    }
    let drawn = c
        .execute("return window.matsplineEditor.result", vec![])
        .await
        .unwrap();
    let csv = matspline(&[
        "tessellate",
        "--knots",
        path.to_str().unwrap(),
        "--cpu",
        "--samples",
        "8",
    ]);
    let mut checked = 0;
    for line in csv.lines().skip(1) {
        let f: Vec<f64> = line.split(',').map(|x| x.parse().unwrap()).collect();
        let (k, j, t) = (f[0] as usize, f[1] as usize, f[2]);
        let seg: [[f64; 4]; 4] =
            serde_json::from_value(drawn["curves"][k]["segments"][j].clone()).unwrap();
        let p = bezier(&seg, t);
        assert!(
            (p[0] - f[3]).abs() < 1e-9 && (p[1] - f[4]).abs() < 1e-9,
            "{line}: the page drew {p:?}"
        );
        checked += 1;
    }
    assert!(checked > 40, "{checked} vertices");
    let saved: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    let start: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(fixture("two_curves.json")).unwrap())
            .unwrap();
    assert_ne!(
        saved["curves"][0]["knots"][2],
        start["curves"][0]["knots"][2]
    );
    assert_eq!(
        saved["curves"][1], start["curves"][1],
        "the other curve is as it was"
    );
}

fn flip_mean(a: &image::RgbaImage, b: &image::RgbaImage) -> f32 {
    let rgb = |i: &image::RgbaImage| {
        let raw = image::DynamicImage::ImageRgba8(i.clone()).to_rgb8();
        nv_flip::FlipImageRgb8::with_data(i.width(), i.height(), raw.as_raw())
    };
    let error = nv_flip::flip(rgb(a), rgb(b), nv_flip::DEFAULT_PIXELS_PER_DEGREE);
    nv_flip::FlipPool::from_image(&error).mean()
}

async fn sweep_view_matches_its_golden(c: &Client) {
    let (_server, path) = edit_copy(c, "sweep", "sweep.json", "k.json").await;
    c.find(Locator::Css("[data-action=\"sweep\"]"))
        .await
        .unwrap()
        .click()
        .await
        .unwrap();
    settled(c).await;
    let specs = c
        .execute(
            "return [...document.querySelectorAll('[data-sweep-step]')].map(p => p.dataset.spec)",
            vec![],
        )
        .await
        .unwrap();
    assert_eq!(
        specs,
        serde_json::json!([
            "cardinal(c=0.0)",
            "cardinal(c=0.25)",
            "cardinal(c=0.5)",
            "cardinal(c=0.75)",
            "cardinal(c=1.0)"
        ])
    );
    let canvas = c.find(Locator::Css("[data-canvas]")).await.unwrap();
    let png = canvas.screenshot().await.unwrap();
    let actual = image::load_from_memory(&png).unwrap().to_rgba8();
    let golden = common::root().join("assets/golden/editor_sweep.png");
    if std::env::var("MATSPLINE_BLESS").as_deref() == Ok("1") {
        actual.save(&golden).unwrap();
        let page = c.screenshot().await.unwrap();
        std::fs::write(common::root().join("docs/editor.png"), page).unwrap();
        eprintln!("blessed {} and docs/editor.png", golden.display());
        return;
    }
    let expected = image::open(&golden)
        .unwrap_or_else(|e| panic!("{}: {e}; run with MATSPLINE_BLESS=1", golden.display()))
        .to_rgba8();
    assert_eq!(expected.dimensions(), actual.dimensions());
    let mean = flip_mean(&expected, &actual);
    if mean > FLIP_MEAN {
        let out = path.with_file_name("editor_sweep-actual.png");
        actual.save(&out).unwrap();
        panic!(
            "sweep view: mean FLIP error {mean:.4} > {FLIP_MEAN}; see {}",
            out.display()
        );
    }
}

#[test]
fn editor_in_headless_chromium() {
    let rt = tokio::runtime::Builder::new_current_thread()
        .enable_all()
        .build()
        .unwrap();
    rt.block_on(async {
        let Some((_driver, c)) = browser().await else {
            return;
        };
        // On a task of its own, so that a failed check still ends the browser's session (killing
        // chromedriver alone would leave Chromium running).
        let session = c.clone();
        let checks = tokio::spawn(async move {
            drag_moves_only_the_segments_locality_predicts(&session).await;
            parameter_and_family_match_analyze(&session).await;
            knot_params_knot_edits_and_a_typed_matrix(&session).await;
            save_is_read_by_tessellate(&session).await;
            sweep_view_matches_its_golden(&session).await;
        })
        .await;
        let closed = c.close().await;
        if let Err(failed) = checks {
            std::panic::resume_unwind(failed.into_panic());
        }
        closed.unwrap();
    });
}
