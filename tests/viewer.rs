//! The interactive viewer `plan.html` in a real browser (Debian's headless chromium, driven
//! through the DevTools protocol): the page loads from a file with nothing fetched, the
//! slider moved programmatically draws the vehicle where path.csv has it at that s (the
//! drawn rectangles, and the canvas pixel at the tractor's centre), a screenshot is taken,
//! and no error reaches the console. Skips with a message where /usr/bin/chromium is absent
//! (`.ci/run` installs it).

use base64::Engine as _;
use serde_json::{json, Value};
use std::io::{BufRead, BufReader};
use std::net::TcpStream;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};
use tungstenite::{stream::MaybeTlsStream, Message, WebSocket};

const BIN: &str = env!("CARGO_BIN_EXE_tractrix");
const CHROMIUM: &str = "/usr/bin/chromium";

fn dir(name: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join("viewer")
        .join(name);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).expect("temp dir");
    d
}

/// A headless chromium and one page session on it.
struct Browser {
    child: Child,
    ws: WebSocket<MaybeTlsStream<TcpStream>>,
    session: String,
    next_id: u64,
    /// Console errors and exceptions seen so far.
    errors: Vec<String>,
}

impl Drop for Browser {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

impl Browser {
    fn launch(profile: &Path) -> Browser {
        let mut child = Command::new(CHROMIUM)
            .args([
                "--headless",
                "--no-sandbox",
                "--disable-gpu",
                "--disable-quic",
                "--no-first-run",
                "--disable-background-networking",
                "--disable-component-update",
                "--disable-sync",
                "--remote-debugging-port=0",
                "--window-size=1360,820",
            ])
            .arg(format!("--user-data-dir={}", profile.display()))
            .arg("about:blank")
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .expect("start chromium");
        // Chromium prints the browser's DevTools endpoint on stderr.
        let stderr = child.stderr.take().expect("stderr");
        let mut url = None;
        for line in BufReader::new(stderr).lines().map_while(|l| l.ok()) {
            if let Some(rest) = line.split("DevTools listening on ").nth(1) {
                url = Some(rest.trim().to_string());
                break;
            }
        }
        let url = url.expect("chromium printed no DevTools endpoint");
        let (ws, _) = tungstenite::connect(url.as_str()).expect("connect to DevTools");
        let mut b = Browser {
            child,
            ws,
            session: String::new(),
            next_id: 0,
            errors: Vec::new(),
        };
        let target = b.call("Target.createTarget", json!({"url": "about:blank"}));
        let target = target["targetId"].as_str().expect("target").to_string();
        let attached = b.call(
            "Target.attachToTarget",
            json!({"targetId": target, "flatten": true}),
        );
        b.session = attached["sessionId"].as_str().expect("session").to_string();
        b.call("Page.enable", json!({}));
        b.call("Runtime.enable", json!({}));
        b.call(
            "Emulation.setDeviceMetricsOverride",
            json!({"width": 1360, "height": 820, "deviceScaleFactor": 1, "mobile": false}),
        );
        b
    }

    /// Sends a command (on the page session once attached) and waits for its result,
    /// collecting console errors and exceptions on the way.
    fn call(&mut self, method: &str, params: Value) -> Value {
        self.next_id += 1;
        let id = self.next_id;
        let mut msg = json!({"id": id, "method": method, "params": params});
        if !self.session.is_empty() {
            msg["sessionId"] = json!(self.session);
        }
        self.ws
            .send(Message::Text(msg.to_string()))
            .expect("send to DevTools");
        let deadline = Instant::now() + Duration::from_secs(60);
        loop {
            assert!(Instant::now() < deadline, "no answer to {method}");
            let Message::Text(text) = self.ws.read().expect("read from DevTools") else {
                continue;
            };
            let v: Value = serde_json::from_str(&text).expect("DevTools json");
            self.note_event(&v);
            if v["id"].as_u64() == Some(id) {
                assert!(v.get("error").is_none(), "{method}: {v}");
                return v["result"].clone();
            }
        }
    }

    fn note_event(&mut self, v: &Value) {
        match v["method"].as_str() {
            Some("Runtime.exceptionThrown") => self
                .errors
                .push(v["params"]["exceptionDetails"].to_string()),
            Some("Runtime.consoleAPICalled") if v["params"]["type"] == "error" => {
                self.errors.push(v["params"]["args"].to_string())
            }
            _ => {}
        }
    }

    /// Navigates and waits for the load event.
    fn open(&mut self, url: &str) {
        self.call("Page.navigate", json!({"url": url}));
        let deadline = Instant::now() + Duration::from_secs(60);
        loop {
            assert!(Instant::now() < deadline, "page did not load");
            let Message::Text(text) = self.ws.read().expect("read") else {
                continue;
            };
            let v: Value = serde_json::from_str(&text).expect("json");
            self.note_event(&v);
            if v["method"] == "Page.loadEventFired" {
                return;
            }
        }
    }

    /// Evaluates a JavaScript expression and returns its value.
    fn eval(&mut self, expr: &str) -> Value {
        let r = self.call(
            "Runtime.evaluate",
            json!({"expression": expr, "returnByValue": true}),
        );
        assert!(r.get("exceptionDetails").is_none(), "{expr}: {r}");
        r["result"]["value"].clone()
    }

    fn screenshot(&mut self, path: &Path) {
        let r = self.call("Page.captureScreenshot", json!({"format": "png"}));
        let png = base64::engine::general_purpose::STANDARD
            .decode(r["data"].as_str().expect("data"))
            .expect("base64");
        std::fs::write(path, png).expect("write screenshot");
    }
}

/// Rows of path.csv as numbers.
fn rows(csv: &str) -> Vec<Vec<f64>> {
    csv.lines()
        .skip(1)
        .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
        .collect()
}

/// Rectangle corners of a body from its pose (DESIGN: width W centred on the axis, from
/// `rear` behind the reference point to `front` ahead).
fn corners(x: f64, y: f64, th: f64, rear: f64, front: f64, w: f64) -> [[f64; 2]; 4] {
    let (c, s) = (th.cos(), th.sin());
    let p = |a: f64, b: f64| [x + a * c - b * s, y + a * s + b * c];
    [
        p(-rear, -w / 2.0),
        p(front, -w / 2.0),
        p(front, w / 2.0),
        p(-rear, w / 2.0),
    ]
}

#[test]
fn slider_draws_the_vehicle_of_path_csv_in_chromium() {
    if !Path::new(CHROMIUM).exists() {
        eprintln!(
            "note: {CHROMIUM} not found (apt-get install chromium), skipping the browser test"
        );
        return;
    }
    let out = dir("uturn");
    let status = Command::new(BIN)
        .args(["plan", "--builtin", "paper-uturn", "--out"])
        .arg(&out)
        .arg("-q")
        .status()
        .expect("run tractrix");
    assert!(status.success());
    let html = out.join("plan.html");
    let text = std::fs::read_to_string(&html).expect("plan.html");
    assert!(
        !text.contains("http://") && !text.contains("https://"),
        "the page must not reference the network"
    );
    let path = rows(&std::fs::read_to_string(out.join("path.csv")).expect("path.csv"));

    let mut b = Browser::launch(&dir("profile"));
    b.open(&format!("file://{}", html.display()));
    let n = b.eval("Number(document.getElementById('slider').max)");
    assert_eq!(
        n.as_u64(),
        Some(path.len() as u64 - 1),
        "one slider step per sample"
    );

    // scania-24m (DESIGN Table 1).
    let (l1, l1f, l1r, w, l2, l2r) = (3.78, 1.46, 1.64, 2.54, 13.97, 4.50);
    for i in [0, 400, 671, 900, path.len() - 1] {
        let drawn = b.eval(&format!(
            "(() => {{ const s = document.getElementById('slider'); s.value = '{i}'; \
             s.dispatchEvent(new Event('input')); const d = window.tractrixView.drawn; \
             const ctx = document.getElementById('map').getContext('2d'); \
             const px = d.map(u => Array.from(ctx.getImageData(Math.round(u.centre_px[0]), \
             Math.round(u.centre_px[1]), 1, 1).data)); \
             return {{ drawn: d, px, readout: document.getElementById('readout').textContent }}; }})()"
        ));
        let row = &path[i];
        let want = [
            corners(row[1], row[2], row[3], l1r, l1 + l1f, w),
            corners(row[8], row[9], row[10], l2r, l2, w),
        ];
        let units = drawn["drawn"].as_array().expect("drawn units");
        assert_eq!(units.len(), 2);
        for (u, want) in units.iter().zip(&want) {
            for (k, c) in want.iter().enumerate() {
                for d in 0..2 {
                    let got = u["corners"][k][d].as_f64().expect("corner");
                    assert!(
                        (got - c[d]).abs() < 1e-9,
                        "sample {i}, {}: corner {k} {got} vs {}",
                        u["unit"],
                        c[d]
                    );
                }
            }
        }
        // The canvas shows each unit's colour (drawn at 85 % over the map) at its centre.
        for (px, rgb) in drawn["px"]
            .as_array()
            .unwrap()
            .iter()
            .zip([[0, 114, 178], [230, 159, 0]])
        {
            for (k, c) in rgb.iter().enumerate() {
                let got = px[k].as_i64().unwrap();
                assert!(
                    (got - c).abs() < 45,
                    "sample {i}: pixel {px} vs unit colour {rgb:?}"
                );
            }
        }
        let readout = drawn["readout"].as_str().unwrap();
        assert!(
            readout.contains(&format!("s = {:.2} m", row[0])),
            "{readout} at s = {}",
            row[0]
        );
    }
    b.eval("window.tractrixView.setIndex(671)");
    let shot = Path::new(env!("CARGO_TARGET_TMPDIR")).join("viewer/uturn.png");
    b.screenshot(&shot);
    assert!(std::fs::metadata(&shot).expect("screenshot").len() > 10_000);
    let page_errors = b.eval("window.tractrixView.errors");
    assert_eq!(page_errors, json!([]), "errors on the page");
    assert!(b.errors.is_empty(), "console errors: {:?}", b.errors);
    eprintln!("screenshot: {}", shot.display());
}
