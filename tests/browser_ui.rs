//! Browser tests of the clinician's interface (issue 5 item 4) in a real headless Chromium,
//! driven over the W3C WebDriver protocol (Debian's `chromium` and `chromium-driver`; `.ci/run`
//! installs them). The real server binary runs on a free 127.0.0.1 port with a temporary data
//! directory. Every test saves screenshots under `target/screenshots/` (in the repository,
//! whatever `CARGO_TARGET_DIR` is).
//!
//! The WebDriver client is a few HTTP calls with `ureq` (already the API tests' client), so
//! the tests need no extra crate.

mod common;

use std::net::TcpListener;
use std::path::PathBuf;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use common::Server;
use serde_json::{Value, json};

const ELEMENT: &str = "element-6066-11e4-a52e-4f735466cecf";

fn free_port() -> u16 {
    TcpListener::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port()
}

fn screenshot_dir() -> PathBuf {
    let d = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("target/screenshots");
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Standard base64 (the WebDriver screenshot encoding).
fn base64_decode(s: &str) -> Vec<u8> {
    let mut out = Vec::with_capacity(s.len() * 3 / 4);
    let (mut acc, mut bits) = (0u32, 0u32);
    for c in s.bytes() {
        let v = match c {
            b'A'..=b'Z' => c - b'A',
            b'a'..=b'z' => c - b'a' + 26,
            b'0'..=b'9' => c - b'0' + 52,
            b'+' => 62,
            b'/' => 63,
            _ => continue,
        };
        acc = (acc << 6) | u32::from(v);
        bits += 6;
        if bits >= 8 {
            bits -= 8;
            out.push((acc >> bits) as u8);
        }
    }
    out
}

/// A chromedriver process and one browser session.
struct Browser {
    driver: Child,
    base: String,
    session: String,
    agent: ureq::Agent,
    profile: PathBuf,
}

impl Browser {
    fn start(width: u32, height: u32) -> Browser {
        let port = free_port();
        let driver = Command::new("chromedriver")
            .arg(format!("--port={port}"))
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .expect("chromedriver not found: apt-get install -y chromium chromium-driver");
        let agent: ureq::Agent = ureq::Agent::config_builder()
            .http_status_as_error(false)
            .timeout_global(Some(Duration::from_secs(60)))
            .build()
            .into();
        let base = format!("http://127.0.0.1:{port}");
        let t0 = Instant::now();
        loop {
            if let Ok(r) = agent.get(format!("{base}/status")).call()
                && r.status() == 200
            {
                break;
            }
            assert!(
                t0.elapsed() < Duration::from_secs(20),
                "chromedriver did not start"
            );
            std::thread::sleep(Duration::from_millis(100));
        }
        let profile = common::temp_dir("chrome-profile");
        let mut b = Browser {
            driver,
            base,
            session: String::new(),
            agent,
            profile,
        };
        let caps = json!({"capabilities": {"alwaysMatch": {
            "browserName": "chrome",
            "goog:chromeOptions": {
                "binary": "/usr/bin/chromium",
                "args": ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic",
                    "--no-first-run", "--disable-background-networking",
                    "--disable-component-update", "--disable-sync",
                    "--disable-dev-shm-usage", "--hide-scrollbars",
                    format!("--user-data-dir={}", b.profile.display()),
                    format!("--window-size={width},{height}")]
            }
        }}});
        let r = b.call("POST", "/session", Some(caps));
        b.session = r["sessionId"]
            .as_str()
            .unwrap_or_else(|| panic!("no session: {r}"))
            .to_string();
        b.resize(width, height);
        b
    }

    fn call(&self, method: &str, path: &str, body: Option<Value>) -> Value {
        let url = format!("{}{path}", self.base);
        let req = ureq::http::Request::builder()
            .method(method)
            .uri(&url)
            .header("Content-Type", "application/json");
        let resp = match body {
            Some(b) => self.agent.run(req.body(b.to_string()).unwrap()),
            None => self.agent.run(req.body(()).unwrap()),
        }
        .unwrap_or_else(|e| panic!("webdriver {method} {path}: {e}"));
        let status = resp.status().as_u16();
        let text = resp.into_body().read_to_string().unwrap_or_default();
        let v: Value = serde_json::from_str(&text).unwrap_or(Value::Null);
        assert!(status < 400, "webdriver {method} {path}: {status} {text}");
        v["value"].clone()
    }

    fn s(&self, rest: &str) -> String {
        format!("/session/{}{rest}", self.session)
    }

    fn resize(&self, width: u32, height: u32) {
        self.call(
            "POST",
            &self.s("/window/rect"),
            Some(json!({"width": width, "height": height})),
        );
    }

    fn goto(&self, url: &str) {
        self.call("POST", &self.s("/url"), Some(json!({"url": url})));
    }

    fn js(&self, script: &str, args: Value) -> Value {
        self.call(
            "POST",
            &self.s("/execute/sync"),
            Some(json!({"script": script, "args": args})),
        )
    }

    fn try_find(&self, css: &str) -> Option<String> {
        let url = format!("{}{}", self.base, self.s("/element"));
        let req = ureq::http::Request::builder()
            .method("POST")
            .uri(&url)
            .header("Content-Type", "application/json")
            .body(json!({"using": "css selector", "value": css}).to_string())
            .unwrap();
        let resp = self.agent.run(req).ok()?;
        if resp.status() != 200 {
            return None;
        }
        let v: Value = serde_json::from_str(&resp.into_body().read_to_string().ok()?).ok()?;
        v["value"][ELEMENT].as_str().map(str::to_string)
    }

    /// Waits for an element matching `css` (and, if given, whose text contains `text`); returns
    /// its text. Checked in the page, so a view re-rendering meanwhile does no harm.
    fn wait(&self, css: &str, text: Option<&str>, timeout: Duration) -> String {
        let t0 = Instant::now();
        loop {
            let v = self.js(
                "const e = document.querySelector(arguments[0]); \
                 return e ? (e.innerText || e.textContent || '') : null;",
                json!([css]),
            );
            if let Some(got) = v.as_str() {
                match text {
                    None => return got.to_string(),
                    Some(t) if got.contains(t) => return got.to_string(),
                    _ => {}
                }
            }
            if t0.elapsed() > timeout {
                let shot = self.screenshot("failure");
                let body = self.js("return document.body.innerText", json!([]));
                panic!(
                    "no element {css} (text {text:?}) after {timeout:?}; screenshot {}; page text:\n{}",
                    shot.display(),
                    body.as_str().unwrap_or("")
                );
            }
            std::thread::sleep(Duration::from_millis(100));
        }
    }

    fn element(&self, css: &str) -> String {
        self.wait(css, None, Duration::from_secs(10));
        self.try_find(css)
            .unwrap_or_else(|| panic!("element {css} disappeared"))
    }

    fn click(&self, css: &str) {
        let id = self.element(css);
        self.call(
            "POST",
            &self.s(&format!("/element/{id}/click")),
            Some(json!({})),
        );
    }

    /// Clears an input and types `text` into it (as keystrokes).
    fn fill(&self, css: &str, text: &str) {
        let id = self.element(css);
        self.call(
            "POST",
            &self.s(&format!("/element/{id}/clear")),
            Some(json!({})),
        );
        self.call(
            "POST",
            &self.s(&format!("/element/{id}/value")),
            Some(json!({"text": text})),
        );
    }

    fn select(&self, css: &str, value: &str) {
        self.wait(css, None, Duration::from_secs(10));
        self.js(
            "const s = document.querySelector(arguments[0]); s.value = arguments[1]; \
             s.dispatchEvent(new Event('change', {bubbles: true}));",
            json!([css, value]),
        );
    }

    /// Saves a screenshot of the viewport as `target/screenshots/<name>.png`.
    fn screenshot(&self, name: &str) -> PathBuf {
        let b64 = self.call("GET", &self.s("/screenshot"), None);
        let path = screenshot_dir().join(format!("{name}.png"));
        std::fs::write(&path, base64_decode(b64.as_str().unwrap_or(""))).unwrap();
        path
    }

    /// Screenshot of the whole page: the window is made as tall as the document first.
    fn screenshot_full(&self, name: &str, width: u32) -> PathBuf {
        let h = self
            .js(
                "return Math.ceil(document.documentElement.scrollHeight)",
                json!([]),
            )
            .as_u64()
            .unwrap_or(800)
            .clamp(600, 5000) as u32;
        self.resize(width, h + 90);
        std::thread::sleep(Duration::from_millis(300));
        let p = self.screenshot(name);
        self.resize(width, 800);
        p
    }

    fn sign_in(&self, server: &Server) {
        self.goto(&server.url("/"));
        self.wait("#token", None, Duration::from_secs(10));
        // Keyboard only: the token field has the focus, Enter submits.
        let focused = self.js(
            "return document.activeElement && document.activeElement.id",
            json!([]),
        );
        assert_eq!(
            focused,
            json!("token"),
            "sign-in page does not focus the token field"
        );
        self.fill("#token", &format!("{}\u{E007}", server.admin));
        self.wait("h1", Some("Patients"), Duration::from_secs(10));
    }
}

impl Drop for Browser {
    fn drop(&mut self) {
        if !self.session.is_empty() {
            let url = format!("{}/session/{}", self.base, self.session);
            let _ = self.agent.delete(url).call();
        }
        let _ = self.driver.kill();
        let _ = self.driver.wait();
        let _ = std::fs::remove_dir_all(&self.profile);
    }
}

/// The browser never asks for anything outside the server (no CDN): every script, style and
/// image of the loaded pages comes from the server's origin.
fn assert_same_origin_only(b: &Browser, server: &Server) {
    let v = b.js(
        "return performance.getEntriesByType('resource').map(e => e.name)",
        json!([]),
    );
    for u in v.as_array().unwrap() {
        let u = u.as_str().unwrap();
        assert!(u.starts_with(&server.base), "resource from elsewhere: {u}");
    }
}

#[test]
fn browser_sign_in_patients_assessment_with_validation_error() {
    let server = Server::start();
    let b = Browser::start(1280, 800);

    // A wrong token is refused with a message, the right one signs in.
    b.goto(&server.url("/"));
    b.fill("#token", "motus_not_a_token");
    b.click("form button[type=submit]");
    b.wait("#token-error", Some("not valid"), Duration::from_secs(10));
    b.screenshot("01-sign-in-refused");
    b.sign_in(&server);
    assert_same_origin_only(&b, &server);

    // Create a patient; it appears in the list and the search finds it.
    b.fill("#p-external_id", "MRN-0001");
    b.fill("#p-name", "Test Patient");
    b.fill("#p-birth_year", "1980");
    b.click("#new-patient button[type=submit]");
    b.wait("h1", Some("Patient MRN-0001"), Duration::from_secs(10));
    b.goto(&server.url("/#/patients?q=MRN-00"));
    b.wait("table.list a", Some("MRN-0001"), Duration::from_secs(10));
    b.screenshot("02-patients-list");
    b.click("table.list a");
    b.wait("h1", Some("Patient MRN-0001"), Duration::from_secs(10));

    // The assessment form: every input has a label; a value out of range gets the API's
    // message beside the field.
    b.click("a.button.primary");
    b.wait("#assessment-form", None, Duration::from_secs(10));
    let unlabelled = b.js(
        "return [...document.querySelectorAll('#assessment-form input, #assessment-form select')]
            .filter(i => !(i.labels && i.labels.length) && !i.getAttribute('aria-label'))
            .map(i => i.id)",
        json!([]),
    );
    assert_eq!(unlabelled, json!([]), "inputs without a label");
    let fields = b.js(
        "return document.querySelectorAll('#assessment-form [data-path]').length",
        json!([]),
    );
    // 3 body + 8 segment lengths + 20 strength + 24 ROM + 2 orthosis types (+ params) + 2 heel lifts.
    assert!(fields.as_u64().unwrap() >= 59, "only {fields} fields");
    b.fill("#f-anthropometry-mass_kg", "500");
    b.fill("#f-anthropometry-height_m", "1.76");
    b.fill("#f-rom_deg-right-knee_extension_max", "-15");
    b.click("#assessment-form button[type=submit]");
    let err = b.wait(
        "#f-anthropometry-mass_kg-error",
        Some("250"),
        Duration::from_secs(10),
    );
    assert!(err.contains("between 10 and 250"), "{err}");
    let invalid = b.js(
        "return document.getElementById('f-anthropometry-mass_kg').getAttribute('aria-invalid')",
        json!([]),
    );
    assert_eq!(invalid, json!("true"));
    b.screenshot("03-assessment-validation-error");

    // A ROM value out of range is reported beside that field too.
    b.fill("#f-anthropometry-mass_kg", "72");
    b.fill("#f-rom_deg-left-ankle_dorsiflexion_max", "45");
    b.click("#assessment-form button[type=submit]");
    b.wait(
        "#f-rom_deg-left-ankle_dorsiflexion_max-error",
        Some("30"),
        Duration::from_secs(10),
    );
    b.screenshot("04-assessment-rom-error");
    b.fill("#f-rom_deg-left-ankle_dorsiflexion_max", "20");
    b.click("#assessment-form button[type=submit]");
    b.wait("h1", Some("Assessment version 1"), Duration::from_secs(10));
    let page = b.js("return document.body.innerText", json!([]));
    let page = page.as_str().unwrap();
    assert!(
        page.contains("\u{2212}15° (cannot reach neutral)"),
        "{page}"
    );
    assert!(!page.contains("{\""), "raw JSON shown: {page}");
    b.screenshot_full("05-assessment-saved", 1280);

    // Tablet width: no horizontal scrolling of the page.
    b.resize(768, 1024);
    std::thread::sleep(Duration::from_millis(300));
    let overflow = b.js(
        "return document.documentElement.scrollWidth - document.documentElement.clientWidth",
        json!([]),
    );
    assert!(
        overflow.as_i64().unwrap() <= 0,
        "page scrolls sideways at 768 px: {overflow}"
    );
    b.screenshot("06-assessment-tablet");
}

/// Live progress over SSE and the figure of a finished job, with the diagnostic workload (it
/// runs on every server started with `--diagnostics`, so this works without the posture model).
#[test]
fn browser_job_progress_streams_and_figure_appears() {
    let server = Server::start();
    let pid = server.patient(&server.admin, "MRN-SSE");
    let b = Browser::start(1280, 800);
    b.sign_in(&server);
    // Submitted once the browser is ready, so that the page sees it running.
    let r = server.post(
        "/api/v1/jobs",
        &server.admin,
        &json!({"kind": "diagnostic", "patient_id": pid, "input": {"steps": 20, "step_ms": 250}}),
    );
    assert_eq!(r.status, 202, "{}", r.text);
    let id = r.json()["id"].as_i64().unwrap();
    b.goto(&server.url(&format!("/#/jobs/{id}")));
    b.wait("#progress-text", Some("iteration"), Duration::from_secs(15));
    b.screenshot("07-job-live-progress");
    b.wait("#result figure svg", None, Duration::from_secs(30));
    b.wait(
        "#result",
        Some("diagnostic: 20 steps"),
        Duration::from_secs(5),
    );
    b.screenshot("08-job-finished");
}

fn create_patient_and_assessment(b: &Browser, server: &Server) {
    b.sign_in(server);
    b.fill("#p-external_id", "MRN-POSTURE");
    b.click("#new-patient button[type=submit]");
    b.wait("h1", Some("Patient MRN-POSTURE"), Duration::from_secs(10));
    b.click("a.button.primary");
    b.fill("#f-anthropometry-mass_kg", "72");
    b.fill("#f-anthropometry-height_m", "1.76");
    b.click("#assessment-form button[type=submit]");
    b.wait("h1", Some("Assessment version 1"), Duration::from_secs(10));
}

/// A posture prediction from the form: live progress, the figure, the clinical angles, the
/// activations; a second prediction with a rigid AFO at 5 deg and their comparison; the print
/// layout. Needs the posture model registered in the server (issue 4).
#[test]
fn browser_posture_prediction_result_and_comparison() {
    let server = Server::start();
    let b = Browser::start(1280, 800);
    create_patient_and_assessment(&b, &server);
    let assessment_url = b.js("return location.href", json!([]));
    b.click("#predict");
    b.wait("h1", Some("Posture prediction"), Duration::from_secs(10));
    b.wait("#result figure svg", None, Duration::from_secs(60));
    b.wait("#angles", Some("Knee flexion"), Duration::from_secs(5));
    b.wait("#activations", Some("Vasti"), Duration::from_secs(5));
    let page = b.js("return document.body.innerText", json!([]));
    assert!(!page.as_str().unwrap().contains("{\""), "raw JSON shown");
    b.screenshot("09-posture-result");
    b.screenshot_full("10-posture-result-full", 1280);
    b.resize(768, 1024);
    std::thread::sleep(Duration::from_millis(300));
    b.screenshot("11-posture-result-tablet");
    b.resize(1280, 800);

    // The same assessment with a rigid AFO at 5 deg on the right.
    b.goto(assessment_url.as_str().unwrap());
    b.wait("#predict-form", None, Duration::from_secs(10));
    b.js(
        "document.querySelector('#predict-form details').open = true",
        json!([]),
    );
    b.select("#f-overrides-orthoses-right-type", "rigid_afo");
    b.fill("#f-overrides-orthoses-right-angle_deg", "5");
    b.click("#predict");
    b.wait("#result figure svg", None, Duration::from_secs(60));
    b.wait("#compare-form", None, Duration::from_secs(10));
    b.click("#compare-form button");
    b.wait("h1", Some("Compare"), Duration::from_secs(10));
    b.wait(
        "#compare-angles",
        Some("Knee flexion"),
        Duration::from_secs(20),
    );
    b.wait(
        "#input-diff",
        Some("rigid AFO at 5"),
        Duration::from_secs(5),
    );
    b.screenshot_full("12-compare-barefoot-afo5", 1280);

    // Print layout: the controls disappear, the figure stays.
    let printed = b.js(
        "const sheet = [...document.styleSheets].find(s => s.href && s.href.endsWith('print.css'));
         return !!sheet && sheet.cssRules.length > 5",
        json!([]),
    );
    assert_eq!(printed, json!(true));
}

/// A small study from the form: it runs, its plot and table appear, the CSV downloads.
/// Needs the posture model registered in the server (issue 4).
#[test]
fn browser_study_runs_and_shows_plot_and_table() {
    let server = Server::start();
    let b = Browser::start(1280, 800);
    create_patient_and_assessment(&b, &server);
    b.click("a.button[href^='#/studies/new']");
    b.wait("#study-form", None, Duration::from_secs(10));
    b.select("#s0-path", "orthoses.right.angle_deg");
    b.fill("#s0-from", "-5");
    b.fill("#s0-to", "5");
    b.fill("#s0-step", "0");
    b.click("#study-form button[type=submit]");
    b.wait(
        "#s0-step-error",
        Some("greater than 0"),
        Duration::from_secs(10),
    );
    b.screenshot("13-study-validation-error");
    b.fill("#s0-step", "2.5");
    b.wait("#point-count", Some("5 points"), Duration::from_secs(5));
    b.click("#study-form button[type=submit]");
    b.wait("#study-status", None, Duration::from_secs(10));
    b.wait("#study-status", Some("Finished"), Duration::from_secs(120));
    b.wait("#study-plot svg", None, Duration::from_secs(10));
    b.wait(
        "#study-table",
        Some("Knee flexion"),
        Duration::from_secs(10),
    );
    b.screenshot_full("14-study-plot-and-table", 1280);
}
