//! API tests of `sdfray serve`: the real binary on a free loopback port, spoken
//! to over plain HTTP/1.1 from a small client in this file. Every endpoint,
//! every error status, the limits, the served file's watch and save, and a
//! bounded loopback load test of the trace endpoint (its numbers go to
//! BENCHMARKS.md; run it alone with
//! `cargo test --release -p sdfray --test serve_api load -- --nocapture --test-threads=1`).
//!
//! A hand-written client rather than an HTTP crate: the tests must send
//! malformed requests (wrong content types, oversized bodies, no Host, a
//! foreign Origin) that a client library would refuse or repair.

use serde_json::{Value, json};
use std::io::{BufRead, BufReader, Read, Write};
use std::net::TcpStream;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::{Duration, Instant};

// ---- the server -----------------------------------------------------------------------

struct Server {
    child: Child,
    port: u16,
    stderr: PathBuf,
}

impl Server {
    fn start(args: &[&str]) -> Server {
        static N: AtomicUsize = AtomicUsize::new(0);
        let stderr = std::env::temp_dir().join(format!(
            "sdfray-serve-{}-{}.err",
            std::process::id(),
            N.fetch_add(1, Ordering::Relaxed)
        ));
        let mut child = Command::new(env!("CARGO_BIN_EXE_sdfray"))
            .arg("serve")
            .args(args)
            .args(["--port", "0"])
            .stdout(Stdio::piped())
            .stderr(std::fs::File::create(&stderr).unwrap())
            .spawn()
            .expect("start sdfray serve");
        let mut out = BufReader::new(child.stdout.take().unwrap());
        let mut line = String::new();
        out.read_line(&mut line).unwrap();
        let port = line
            .trim()
            .strip_prefix("sdfray explorer: http://127.0.0.1:")
            .or_else(|| line.trim().strip_prefix("sdfray explorer: http://[::1]:"))
            .and_then(|r| r.trim_end_matches('/').parse().ok());
        let Some(port) = port else {
            let _ = child.kill();
            let _ = child.wait();
            panic!("no URL in {line:?}: {}", std::fs::read_to_string(&stderr).unwrap_or_default());
        };
        // keep reading stdout so the server never blocks on a full pipe
        std::thread::spawn(move || {
            let mut sink = String::new();
            let _ = out.read_to_string(&mut sink);
        });
        Server { child, port, stderr }
    }

    fn get(&self, path: &str) -> Resp {
        request(self.port, "GET", path, &[], b"")
    }

    fn post(&self, path: &str, body: &Value) -> Resp {
        request(self.port, "POST", path, &[("Content-Type", "application/json")], body.to_string().as_bytes())
    }

    fn put(&self, path: &str, body: &Value) -> Resp {
        request(self.port, "PUT", path, &[("Content-Type", "application/json")], body.to_string().as_bytes())
    }
}

impl Drop for Server {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
        let _ = std::fs::remove_file(&self.stderr);
    }
}

// ---- a small HTTP/1.1 client ------------------------------------------------------------

#[derive(Debug)]
struct Resp {
    status: u16,
    headers: Vec<(String, String)>,
    body: Vec<u8>,
}

impl Resp {
    fn header(&self, name: &str) -> Option<&str> {
        self.headers.iter().find(|(k, _)| k.eq_ignore_ascii_case(name)).map(|(_, v)| v.as_str())
    }

    fn json(&self) -> Value {
        serde_json::from_slice(&self.body)
            .unwrap_or_else(|e| panic!("not JSON ({e}): {}", String::from_utf8_lossy(&self.body)))
    }

    fn text(&self) -> String {
        String::from_utf8_lossy(&self.body).into_owned()
    }

    /// The one-line reason of an error answer.
    fn error(&self) -> String {
        let v = self.json();
        let e = v["error"].as_str().unwrap_or_else(|| panic!("no error field in {v}")).to_string();
        assert!(!e.contains('\n'), "one line: {e:?}");
        assert_eq!(self.header("content-type"), Some("application/json"));
        e
    }
}

fn raw(port: u16, head: &str, body: &[u8]) -> Resp {
    let mut s = TcpStream::connect(("127.0.0.1", port)).expect("connect");
    s.set_read_timeout(Some(Duration::from_secs(120))).unwrap();
    s.write_all(head.as_bytes()).unwrap();
    s.write_all(body).unwrap();
    let mut buf = Vec::new();
    s.read_to_end(&mut buf).unwrap();
    parse(&buf).unwrap_or_else(|| panic!("bad response: {}", String::from_utf8_lossy(&buf)))
}

fn request(port: u16, method: &str, path: &str, headers: &[(&str, &str)], body: &[u8]) -> Resp {
    let mut head = format!("{method} {path} HTTP/1.1\r\nHost: 127.0.0.1:{port}\r\nConnection: close\r\n");
    for (k, v) in headers {
        head.push_str(&format!("{k}: {v}\r\n"));
    }
    if method != "GET" || !body.is_empty() {
        head.push_str(&format!("Content-Length: {}\r\n", body.len()));
    }
    head.push_str("\r\n");
    raw(port, &head, body)
}

fn parse(buf: &[u8]) -> Option<Resp> {
    let end = buf.windows(4).position(|w| w == b"\r\n\r\n")?;
    let head = std::str::from_utf8(&buf[..end]).ok()?;
    let mut lines = head.split("\r\n");
    let status = lines.next()?.split(' ').nth(1)?.parse().ok()?;
    let headers: Vec<(String, String)> =
        lines.filter_map(|l| l.split_once(':').map(|(k, v)| (k.trim().to_string(), v.trim().to_string()))).collect();
    let mut body = buf[end + 4..].to_vec();
    let chunked = headers.iter().any(|(k, v)| k.eq_ignore_ascii_case("transfer-encoding") && v.contains("chunked"));
    if chunked {
        let mut out = Vec::new();
        let mut rest = &body[..];
        loop {
            let nl = rest.windows(2).position(|w| w == b"\r\n")?;
            let n = usize::from_str_radix(std::str::from_utf8(&rest[..nl]).ok()?.trim(), 16).ok()?;
            if n == 0 {
                break;
            }
            out.extend_from_slice(&rest[nl + 2..nl + 2 + n]);
            rest = &rest[nl + 2 + n + 2..];
        }
        body = out;
    }
    Some(Resp { status, headers, body })
}

/// A keep-alive connection (for the load test).
struct Conn {
    r: BufReader<TcpStream>,
    w: TcpStream,
    port: u16,
}

impl Conn {
    fn open(port: u16) -> Conn {
        let s = TcpStream::connect(("127.0.0.1", port)).unwrap();
        s.set_nodelay(true).unwrap();
        s.set_read_timeout(Some(Duration::from_secs(30))).unwrap();
        Conn { r: BufReader::new(s.try_clone().unwrap()), w: s, port }
    }

    fn post(&mut self, path: &str, body: &[u8]) -> Option<(u16, Vec<u8>)> {
        let head = format!(
            "POST {path} HTTP/1.1\r\nHost: 127.0.0.1:{}\r\nContent-Type: application/json\r\nContent-Length: {}\r\n\r\n",
            self.port,
            body.len()
        );
        self.w.write_all(head.as_bytes()).ok()?;
        self.w.write_all(body).ok()?;
        let mut line = String::new();
        self.r.read_line(&mut line).ok()?;
        let status = line.split(' ').nth(1)?.parse().ok()?;
        let mut len = 0;
        loop {
            line.clear();
            self.r.read_line(&mut line).ok()?;
            if line == "\r\n" {
                break;
            }
            if let Some((k, v)) = line.split_once(':')
                && k.eq_ignore_ascii_case("content-length")
            {
                len = v.trim().parse().ok()?;
            }
        }
        let mut out = vec![0; len];
        self.r.read_exact(&mut out).ok()?;
        Some((status, out))
    }
}

// ---- fixtures -------------------------------------------------------------------------

fn temp_dir(name: &str) -> PathBuf {
    static N: AtomicUsize = AtomicUsize::new(0);
    let d = std::env::temp_dir().join(format!(
        "sdfray-api-{name}-{}-{}",
        std::process::id(),
        N.fetch_add(1, Ordering::Relaxed)
    ));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn starter(name: &str) -> String {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/scenes").join(format!("{name}.rhai"));
    std::fs::read_to_string(path).unwrap()
}

fn stepping_request() -> Value {
    json!({
        "scene": { "circles": [{ "center": [0.8, 0.0], "radius": 0.9 }] },
        "origin": [-1.4, -0.47],
        "angle": 34.0,
        "march": { "epsilon": 0.001, "max_steps": 64, "max_distance": 6.0 }
    })
}

fn stats(r: &Resp) -> Value {
    serde_json::from_str(r.header("x-sdfray-stats").expect("stats header")).unwrap()
}

fn assert_status(r: &Resp, status: u16, contains: &str) {
    assert_eq!(r.status, status, "{}", r.text());
    let e = r.error();
    assert!(e.contains(contains), "{e:?} should contain {contains:?}");
}

// ---- the page -------------------------------------------------------------------------

#[test]
fn the_page_and_its_assets_are_embedded_with_no_outside_urls() {
    let s = Server::start(&[]);
    let page = s.get("/");
    assert_eq!(page.status, 200);
    assert_eq!(page.header("content-type"), Some("text/html; charset=utf-8"));
    assert!(page.header("content-security-policy").unwrap().contains("default-src 'none'"));
    assert!(page.text().contains("<title>sdfray explorer</title>"));
    for (path, ct) in [
        ("/app.js", "text/javascript; charset=utf-8"),
        ("/style.css", "text/css; charset=utf-8"),
        ("/favicon.svg", "image/svg+xml"),
        ("/index.html", "text/html; charset=utf-8"),
    ] {
        let r = s.get(path);
        assert_eq!(r.status, 200, "{path}");
        assert_eq!(r.header("content-type"), Some(ct), "{path}");
        assert_eq!(r.header("x-content-type-options"), Some("nosniff"));
    }
    // no CDN: the only absolute URL anywhere is the SVG namespace
    for path in ["/", "/app.js", "/style.css", "/favicon.svg"] {
        let t = s.get(path).text().replace("http://www.w3.org/2000/svg", "");
        assert!(
            !t.contains("http://") && !t.contains("https://") && !t.contains("//cdn"),
            "{path} loads nothing from outside"
        );
    }
}

#[test]
fn info_lists_the_scenes_the_figures_and_the_limits() {
    let s = Server::start(&[]);
    let r = s.get("/api/info");
    assert_eq!(r.status, 200);
    assert_eq!(r.header("cache-control"), Some("no-store"));
    let v = r.json();
    assert_eq!(v["served"], Value::Null);
    assert_eq!(v["scenes"].as_array().unwrap().len(), sdfray_render::scenes::SCENES.len());
    assert_eq!(v["figures"].as_array().unwrap().len(), 6);
    assert_eq!(v["limits"]["rays"], 256);
    assert_eq!(v["limits"]["concurrent_renders"], 2);
    assert_eq!(v["limits"]["channel_chars"], 64);
    assert_eq!(v["limits"]["concurrent_2d_scripts"], 2);
    assert_eq!(v["limits"]["concurrent_2d_requests"], 8);
    assert_eq!(v["work_running_2d"], 0);
    assert_eq!(v["limits"]["body_bytes"], 256 * 1024);
}

#[test]
fn every_starter_script_is_its_standard_scene() {
    let s = Server::start(&[]);
    let r = s.get("/api/scenes");
    assert_eq!(r.status, 200);
    let v = r.json();
    let list = v["scenes"].as_array().unwrap();
    assert_eq!(list.len(), sdfray_render::scenes::SCENES.len());
    for sc in list {
        let name = sc["name"].as_str().unwrap();
        // the script and the built-in Rust scene trace the same rays the same way
        let a = s.post(
            "/api/render",
            &json!({ "script": sc["script"], "width": 40, "height": 24, "mode": "steps", "channel": "a" }),
        );
        let b = s
            .post("/api/render", &json!({ "scene": name, "width": 40, "height": 24, "mode": "steps", "channel": "b" }));
        assert_eq!(a.status, 200, "{name}: {}", a.text());
        assert_eq!(b.status, 200, "{name}: {}", b.text());
        let (sa, sb) = (stats(&a), stats(&b));
        for key in ["hits", "rays", "max_steps", "mean_steps", "scene_camera", "lipschitz"] {
            assert_eq!(sa[key], sb[key], "{name}: {key}");
        }
        assert_eq!(a.body, b.body, "{name}: the same steps");
        // and shade them the same: materials, lights, sky, fog
        let shaded = |src: Value| {
            let mut req = json!({ "width": 40, "height": 24, "spp": 1, "channel": "c" });
            req.as_object_mut().unwrap().extend(src.as_object().unwrap().clone());
            let r = s.post("/api/render", &req);
            assert_eq!(r.status, 200, "{name}: {}", r.text());
            r.body
        };
        assert!(
            shaded(json!({ "script": sc["script"] })) == shaded(json!({ "scene": name })),
            "{name}: the same picture"
        );
    }
    // the scene panel's 2D script is the article's circles-and-ground scene
    let t = |scene: Value| {
        s.post("/api/trace", &json!({ "scene": scene, "origin": [-2.4, 0.2], "angle": -5, "rays": 9, "spread": 60 }))
            .json()
    };
    assert_eq!(
        t(json!({ "script": v["scene_2d"] }))["traces"],
        t(json!({ "builtin": "circles-and-ground" }))["traces"]
    );
}

// ---- 2D: traces -------------------------------------------------------------------------

#[test]
fn trace_returns_the_librarys_trace() {
    let s = Server::start(&[]);
    let r = s.post("/api/trace", &stepping_request());
    assert_eq!(r.status, 200, "{}", r.text());
    let v = r.json();
    assert_eq!(v["lipschitz"], 1.0);
    assert_eq!(v["exactness"], "exact");
    assert_eq!(v["method"], "sphere tracing");
    let t = &v["traces"][0];
    assert_eq!(t["outcome"], "hit");
    // the same march, run here through the library
    let field =
        sdfray_figures::Field2::new(&sdfray_field::circle(0.9).translate(glam::Vec3::new(0.8, 0.0, 0.0))).unwrap();
    let ray = sdfray_figures::Ray2::from_angle(glam::Vec2::new(-1.4, -0.47), 34.0);
    let settings = sdfray_march::MarchSettings { max_distance: 6.0, max_steps: 64, ..Default::default() };
    let lib = sdfray_figures::trace(&field, &ray, &settings).unwrap();
    let samples = t["samples"].as_array().unwrap();
    assert_eq!(t["steps"], lib.steps());
    assert_eq!(samples.len(), lib.samples.len());
    for (s, l) in samples.iter().zip(&lib.samples) {
        assert_eq!(s["t"].as_f64().unwrap() as f32, l.t);
        assert_eq!(s["d"].as_f64().unwrap() as f32, l.distance);
        assert_eq!(s["r"].as_f64().unwrap() as f32, l.radius);
        assert_eq!(s["step"].as_f64().unwrap() as f32, l.step);
        assert_eq!([s["p"][0].as_f64().unwrap() as f32, s["p"][1].as_f64().unwrap() as f32], l.point.to_array());
        // each ring touches the circle: the touch point lies on the surface
        let q = glam::Vec2::new(s["touch"][0].as_f64().unwrap() as f32, s["touch"][1].as_f64().unwrap() as f32);
        assert!(field.value(q).abs() < 1e-3, "touch point off the surface by {}", field.value(q));
    }
    assert!(samples.last().unwrap()["d"].as_f64().unwrap() < 0.001);
    assert_eq!(v["counts"]["hit"], 1);
    assert_eq!(t["skipped"].as_array().unwrap().len(), 0);
}

#[test]
fn trace_fans_fixed_steps_and_lipschitz() {
    let s = Server::start(&[]);
    // the article's fan through circles and a ground line
    let v = s
        .post(
            "/api/trace",
            &json!({ "scene": { "builtin": "circles-and-ground" }, "origin": [-2.4, 0.2], "angle": -5, "rays": 9, "spread": 60 }),
        )
        .json();
    let traces = v["traces"].as_array().unwrap();
    assert_eq!(traces.len(), 9);
    let c = &v["counts"];
    assert_eq!(
        c["hit"].as_u64().unwrap() + c["miss-max-distance"].as_u64().unwrap() + c["miss-max-steps"].as_u64().unwrap(),
        9
    );
    // fixed steps jump through the thin wall; sphere tracing never does
    let thin = |method: &str| {
        let mut march = json!({ "method": method, "max_distance": 4.6 });
        if method == "fixed" {
            march["step"] = json!(0.4);
        }
        s.post(
            "/api/trace",
            &json!({ "scene": { "builtin": "thin-wall" }, "origin": [-2.3, 0.1], "dir": [1.0, 0.03], "march": march }),
        )
        .json()
    };
    let fixed = thin("fixed");
    assert_eq!(fixed["method"], "fixed steps of 0.4");
    assert!(!fixed["traces"][0]["skipped"].as_array().unwrap().is_empty(), "{fixed}");
    let sphere = thin("sphere");
    assert!(sphere["traces"][0]["skipped"].as_array().unwrap().is_empty());
    assert_eq!(sphere["traces"][0]["outcome"], "hit");
    let relaxed = thin("relaxed");
    assert!(relaxed["method"].as_str().unwrap().starts_with("over-relaxed"));
    // over-relaxation falls back where a step overshoots: it finds the wall too
    assert_eq!(relaxed["traces"][0]["outcome"], "hit", "{relaxed}");
    assert!(relaxed["traces"][0]["skipped"].as_array().unwrap().is_empty(), "{relaxed}");
    // a squashed ellipse: L = 2.5, every ring is d / L
    let e = s
        .post(
            "/api/trace",
            &json!({ "scene": { "builtin": "squashed-ellipse" }, "origin": [-2.0, 1.0], "dir": [1.0, -0.6] }),
        )
        .json();
    assert_eq!(e["lipschitz"], 2.5);
    let s0 = &e["traces"][0]["samples"][0];
    assert!((s0["r"].as_f64().unwrap() - s0["d"].as_f64().unwrap() / 2.5).abs() < 1e-6);
    assert!(s0.get("touch").is_none(), "no touch points for a bound");
    // shapes: boxes and a ground line; a ray straight down hits the ground
    let g = s
        .post(
            "/api/trace",
            &json!({ "scene": { "boxes": [{ "center": [3.0, 3.0], "half": [0.5, 0.25], "round": 0.1 }], "ground": -1.0 },
                     "origin": [0.0, 0.0], "angle": -90 }),
        )
        .json();
    let end = &g["traces"][0]["end"];
    assert!((end[1].as_f64().unwrap() + 1.0).abs() < 0.01, "{end}");
    // a 2D scene script
    let sc = s
        .post("/api/trace", &json!({ "scene": { "script": "circle(0.5).translate(1.0, 0.0, 0.0)" }, "origin": [-1.0, 0.0], "angle": 0 }))
        .json();
    assert_eq!(sc["traces"][0]["outcome"], "hit");
    assert!((sc["traces"][0]["end"][0].as_f64().unwrap() - 0.5).abs() < 0.01);
    assert!(sc.get("view").is_none(), "a script without a view of its own: {sc}");
    // its exactness in the scene language's words
    let union = "circle(0.5) | half_plane([0.0, 1.0], 1.0)";
    let ex = s.post("/api/trace", &json!({ "scene": { "script": union }, "origin": [-1.0, 0.0], "angle": 0 })).json();
    assert_eq!(ex["exactness"], "exact outside");
    // a script's own view comes back, as a square of its height
    let script = "figure(circle(0.5).translate(10.0, 10.0, 0.0)).view([10.0, 10.0], 3.0)";
    let v = s.post("/api/trace", &json!({ "scene": { "script": script }, "origin": [8.6, 10.0], "angle": 0 })).json();
    assert_eq!(v["view"], json!({ "min": [8.5, 8.5], "max": [11.5, 11.5] }));
    // a view the page could not ask the field of (widened to its aspect, it would
    // leave the coordinates a request may carry) is the script's error, on every endpoint
    for (view, got) in
        [("[20000.0, 0.0], 10.0", "centre [20000, 0] and height 10"), ("[0.0, 0.0], 30000.0", "height 30000")]
    {
        let script = format!("figure(circle(0.5)).view({view})");
        for (path, body) in [
            ("/api/trace", json!({ "scene": { "script": script }, "origin": [0.0, 0.0], "angle": 0 })),
            ("/api/field", json!({ "scene": { "script": script }, "size": [32, 32] })),
        ] {
            let r = s.post(path, &body);
            assert_status(&r, 422, "view: the explorer shows views centred within ±5000 and at most 1250 high");
            assert!(r.error().contains(got), "{}", r.error());
            // (placed at the `.view(..)` call, as the script's own errors are)
            let j = r.json();
            assert!(j["line"] == 1 && j["col"].as_u64().is_some_and(|c| c > 19), "{j}");
        }
    }
    let edge = "figure(circle(0.5).translate(5000.0, 0.0, 0.0)).view([5000.0, 0.0], 1250.0)";
    let r = s.post("/api/trace", &json!({ "scene": { "script": edge }, "origin": [4990.0, 0.0], "angle": 0 }));
    assert_eq!(r.status, 200, "{}", r.text());
    // every 2D endpoint holds a script to the same limit as a render
    let huge = json!({ "script": format!("// {}\ncircle(1.0)", "x".repeat(206 * 1024)) });
    for (path, body) in [
        ("/api/trace", json!({ "scene": huge, "origin": [-2.0, 0.0], "angle": 0 })),
        ("/api/value", json!({ "scene": huge, "points": [[0, 0]] })),
        ("/api/probe", json!({ "scene": huge, "point": [0.5, 0.5] })),
        ("/api/field", json!({ "scene": huge, "size": [32, 32] })),
        ("/api/figure", json!({ "kind": "scene", "scene": huge })),
    ] {
        assert_status(&s.post(path, &body), 422, "over the limit of 204800 bytes");
    }
}

#[test]
fn trace_rejects_bad_requests_with_one_line_reasons() {
    let s = Server::start(&[]);
    let with = |patch: Value| {
        let mut req = stepping_request();
        for (k, v) in patch.as_object().unwrap() {
            if v.is_null() {
                req.as_object_mut().unwrap().remove(k);
            } else {
                req[k] = v.clone();
            }
        }
        s.post("/api/trace", &req)
    };
    // malformed and mistyped: 400
    let r = request(s.port, "POST", "/api/trace", &[("Content-Type", "application/json")], b"{\"scene\": ");
    assert_status(&r, 400, "malformed JSON");
    assert_status(&with(json!({ "origni": [0, 0] })), 400, "unknown field `origni`");
    assert_status(&with(json!({ "origin": null })), 400, "missing field `origin`");
    // (named by its path, in the API's words)
    assert_status(&with(json!({ "origin": "left" })), 400, "bad request: origin: invalid type: string \"left\"");
    let e = with(json!({ "rays": -3 })).error();
    assert_eq!(e, "bad request: rays: invalid value: integer `-3`, expected a whole number from 0 to 4294967295");
    let e = with(json!({ "march": { "max_steps": 1.5 } })).error();
    assert!(e.starts_with("bad request: march.max_steps: invalid type: floating point `1.5`"), "{e}");
    assert_status(&with(json!({ "march": { "method": "bisection" } })), 400, "unknown variant `bisection`");
    // not JSON at all: 415
    let r = request(
        s.port,
        "POST",
        "/api/trace",
        &[("Content-Type", "text/plain")],
        stepping_request().to_string().as_bytes(),
    );
    assert_status(&r, 415, "application/json");
    let r = request(s.port, "POST", "/api/trace", &[], stepping_request().to_string().as_bytes());
    assert_eq!(r.status, 415);
    // compressed: 415, not "malformed JSON" (the body is never decompressed)
    let r = request(
        s.port,
        "POST",
        "/api/trace",
        &[("Content-Type", "application/json"), ("Content-Encoding", "gzip")],
        stepping_request().to_string().as_bytes(),
    );
    assert_status(&r, 415, "content-encoding \"gzip\"");
    // (however it is spelled: a second header, or a list)
    for (headers, named) in [
        (
            &[("Content-Type", "application/json"), ("Content-Encoding", "identity"), ("Content-Encoding", "gzip")][..],
            "\"gzip\"",
        ),
        (&[("Content-Type", "application/json"), ("Content-Encoding", "identity, br")], "\"br\""),
    ] {
        let r = request(s.port, "POST", "/api/trace", headers, stepping_request().to_string().as_bytes());
        assert_status(&r, 415, named);
    }
    // identity, in any spelling of a list (an empty element counts for nothing)
    for value in ["identity", "Identity, ", ""] {
        let r = request(
            s.port,
            "POST",
            "/api/trace",
            &[("Content-Type", "application/json"), ("Content-Encoding", value)],
            stepping_request().to_string().as_bytes(),
        );
        assert_eq!(r.status, 200, "{value:?}: {}", r.text());
    }
    // a key twice, even deep inside: which one counts would be a guess
    let body = stepping_request().to_string();
    for twice in
        [body.replacen('{', "{\"angle\": 3, ", 1), body.replacen("\"march\":{", "\"march\":{\"max_steps\":9,", 1)]
    {
        assert_ne!(twice, body, "the request has a march object");
        let r = request(s.port, "POST", "/api/trace", &[("Content-Type", "application/json")], twice.as_bytes());
        assert_status(&r, 400, "appears twice in one object");
    }
    // out of range: 422
    assert_status(&with(json!({ "rays": 0 })), 422, "rays must be from 1 to 256");
    assert_status(&with(json!({ "rays": 257 })), 422, "rays must be from 1 to 256");
    assert_status(&with(json!({ "spread": 400 })), 422, "spread");
    assert_status(&with(json!({ "march": { "max_steps": 1001 } })), 422, "max_steps must be from 1 to 1000");
    assert_status(&with(json!({ "march": { "max_steps": 0 } })), 422, "max_steps");
    assert_status(
        &with(json!({ "rays": 256, "march": { "max_steps": 1000 } })),
        422,
        "rays × max_steps must be at most 65536",
    );
    assert_status(&with(json!({ "march": { "epsilon": 0 } })), 422, "epsilon");
    assert_status(&with(json!({ "march": { "max_distance": -1 } })), 422, "max_distance");
    assert_status(&with(json!({ "march": { "method": "fixed", "step": 0 } })), 422, "step");
    assert_status(&with(json!({ "march": { "method": "relaxed", "omega": 2.5 } })), 422, "omega");
    // a method's parameter without its method is refused, as in the scene language
    assert_status(&with(json!({ "march": { "step": 0.3 } })), 422, "march: step needs method \"fixed\"");
    assert_status(&with(json!({ "march": { "method": "relaxed", "step": 0.3 } })), 422, "step needs method");
    assert_status(&with(json!({ "march": { "omega": 1.5 } })), 422, "march: omega needs method \"relaxed\"");
    assert_status(&with(json!({ "origin": [1e9, 0] })), 422, "origin must be a finite number");
    assert_status(&with(json!({ "angle": null, "dir": [0, 0] })), 422, "dir must not be zero");
    assert_status(&with(json!({ "dir": [1, 0] })), 422, "not both");
    assert_status(&with(json!({ "angle": null })), 422, "give the ray direction");
    // scenes that fail: 422, scripts with their place
    assert_status(&with(json!({ "scene": {} })), 422, "exactly one of builtin, script, or shapes");
    assert_status(&with(json!({ "scene": { "builtin": "thin-wall", "ground": 0 } })), 422, "exactly one");
    assert_status(&with(json!({ "scene": { "builtin": "donut" } })), 422, "unknown built-in 2D scene \"donut\"");
    assert_status(
        &with(json!({ "scene": { "circles": [{ "center": [0, 0], "radius": -1 }] } })),
        422,
        "radius must be positive",
    );
    let many: Vec<Value> = (0..65).map(|i| json!({ "center": [i, 0], "radius": 0.1 })).collect();
    assert_status(&with(json!({ "scene": { "circles": many } })), 422, "at most 64 shapes");
    let r = with(json!({ "scene": { "script": "let a = circle(0.5);\nlet b = circle(-2.0);\na | b" } }));
    assert_status(&r, 422, "scene.rhai:2:9: circle: r must be positive");
    let v = r.json();
    assert_eq!((v["line"].as_u64(), v["col"].as_u64()), (Some(2), Some(9)));
    assert_eq!(v["source_line"], "let b = circle(-2.0);");
    let r = with(json!({ "scene": { "script": "let a = circle(0.5)\nlet b = ;" } }));
    assert_eq!(r.status, 422);
    assert!(r.json()["line"].as_u64().unwrap() >= 1);
    // (an error without a place names no file: the page shows it for whichever script it sent)
    let e = with(json!({ "scene": { "script": "sphere(1.0)" } }));
    assert_status(&e, 422, "3D scene");
    assert!(e.error().starts_with("this script builds a 3D scene"), "{}", e.error());
    assert_status(&with(json!({ "scene": { "script": "loop { }" } })), 422, "scene.rhai");
}

// ---- 2D: the field, values, probes, figures ---------------------------------------------------

#[test]
fn field_backgrounds_are_bands_iso_lines_and_the_surface() {
    let s = Server::start(&[]);
    let r = s.post(
        "/api/field",
        &json!({ "scene": { "builtin": "unit-circle" }, "view": { "min": [-2, -1], "max": [2, 1] }, "size": [400, 200], "cell": 4 }),
    );
    assert_eq!(r.status, 200, "{}", r.text());
    let v = r.json();
    assert!((v["lo"].as_f64().unwrap() + 1.0).abs() < 0.05, "deepest inside ≈ −1");
    assert_eq!(v["scale"], 100.0);
    assert!(!v["bands"].as_array().unwrap().is_empty());
    assert!(v["surface"].as_str().unwrap().starts_with('M'));
    assert!(v["iso"].as_str().unwrap().contains('L'));
    let legend = v["legend"].as_array().unwrap();
    assert_eq!(legend[0]["from"], v["lo"]);
    assert!(legend.windows(2).all(|w| w[0]["to"] == w[1]["from"]), "the legend is one bar");
    assert!(v["levels"].as_array().unwrap().contains(&json!(0.0)));
    // the view is widened to the size's aspect
    let w = s.post("/api/field", &json!({ "scene": { "builtin": "unit-circle" }, "view": { "min": [-1, -1], "max": [1, 1] }, "size": [400, 200] })).json();
    assert_eq!(w["view"], json!({ "min": [-2.0, -1.0], "max": [2.0, 1.0] }));
    // no view: the scene's bounds with a margin
    let fit = s
        .post(
            "/api/field",
            &json!({ "scene": { "script": "figure(circle(1.0)).view([3.0, 0.0], 2.0)" }, "size": [200, 200] }),
        )
        .json();
    assert_eq!(fit["view"], json!({ "min": [2.0, -1.0], "max": [4.0, 1.0] }));
    // the limits
    let f = |size: Value, cell: Value| {
        s.post("/api/field", &json!({ "scene": { "builtin": "unit-circle" }, "size": size, "cell": cell }))
    };
    assert_status(&f(json!([8, 8]), json!(4)), 422, "size must be 16 to 4096");
    assert_status(&f(json!([5000, 100]), json!(4)), 422, "size must be 16 to 4096");
    assert_status(&f(json!([4096, 4096]), json!(1)), 422, "over the limit of 250000");
    assert_status(&f(json!([400, 400]), json!(0.5)), 422, "cell must be from 1 to 32");
    let bad_view = s.post(
        "/api/field",
        &json!({ "scene": { "builtin": "unit-circle" }, "view": { "min": [1, 1], "max": [1, 2] }, "size": [100, 100] }),
    );
    assert_status(&bad_view, 422, "view must have max above min");
    let tiny = json!({ "min": [-1e-30, -1e-30], "max": [1e-30, 1e-30] });
    let tiny =
        s.post("/api/field", &json!({ "scene": { "builtin": "unit-circle" }, "view": tiny, "size": [100, 100] }));
    assert_status(
        &tiny,
        422,
        "view must be more than 0.0001 wide and high (0.0001, and 4e-4 of its farthest coordinate",
    );
    assert_status(&tiny, 422, "got 2e-30 by 2e-30");
    // (far out, wide enough for an f32's steps there: 4 at 1e4)
    let far = json!({ "min": [9999.0, 9999.0], "max": [9999.5, 9999.5] });
    let far = s.post("/api/field", &json!({ "scene": { "builtin": "unit-circle" }, "view": far, "size": [100, 100] }));
    assert_status(&far, 422, "view must be more than 3.9998 wide and high");
}

#[test]
fn values_and_probes() {
    let s = Server::start(&[]);
    // a field whose shapes lie far out: no fitted view to send back, an error
    // (not a view of no width and a scale of null)
    for x in ["1e8", "20000.0"] {
        let script = format!("circle(1.0).translate([{x}, 0.0])");
        let r = s.post("/api/field", &json!({ "scene": { "script": script }, "size": [64, 64] }));
        assert_status(&r, 422, "the view fitted to the shapes");
    }
    // a probe's ε below the trace's least rounds its stencil to one value
    let r = s.post("/api/probe", &json!({ "scene": { "builtin": "unit-circle" }, "point": [2, 0], "eps": 1e-30 }));
    assert_status(&r, 422, "eps must be from 0.000001 to 10");
    let v = s
        .post("/api/value", &json!({ "scene": { "builtin": "unit-circle" }, "points": [[0, 0], [2, 0], [0, 1]] }))
        .json();
    let vals: Vec<f64> = v["values"].as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect();
    assert!((vals[0] + 1.0).abs() < 1e-6 && (vals[1] - 1.0).abs() < 1e-6 && vals[2].abs() < 1e-6, "{vals:?}");
    assert_status(
        &s.post("/api/value", &json!({ "scene": { "builtin": "unit-circle" }, "points": [] })),
        422,
        "1 to 1024 points",
    );
    // a number no f32 holds is named as sent, not as the infinity it would become
    assert_status(
        &s.post("/api/value", &json!({ "scene": { "builtin": "unit-circle" }, "points": [[0, 0], [1e308, 0]] })),
        422,
        "numbers must be at most 3.4028235e38 in size (32-bit floats), got 1e+308 at points[1][0]",
    );
    let many: Vec<Value> = (0..1025).map(|_| json!([0, 0])).collect();
    assert_status(
        &s.post("/api/value", &json!({ "scene": { "builtin": "unit-circle" }, "points": many })),
        422,
        "1 to 1024 points",
    );
    // a probe on the unit circle: the normal is the position
    let p = s
        .post("/api/probe", &json!({ "scene": { "builtin": "unit-circle" }, "point": [0.643, 0.766], "eps": 0.12 }))
        .json();
    let n = [p["normal"][0].as_f64().unwrap(), p["normal"][1].as_f64().unwrap()];
    assert!((n[0] - 0.643).abs() < 0.01 && (n[1] - 0.766).abs() < 0.01, "{n:?}");
    assert!((p["gradient_length"].as_f64().unwrap() - 1.0).abs() < 0.01);
    assert!(p["error_degrees"].as_f64().unwrap() < 0.5);
    assert_eq!(p["left"]["p"][1], p["point"][1]);
    // at the centre the gradient vanishes: no normal, rather than a made-up one
    let p = s.post("/api/probe", &json!({ "scene": { "builtin": "unit-circle" }, "point": [0.0, 0.0] })).json();
    assert_eq!((&p["normal"], &p["reference_normal"], &p["error_degrees"]), (&Value::Null, &Value::Null, &Value::Null));
    assert!(p["gradient_length"].as_f64().unwrap() < 1e-6, "{p}");
    // snapping moves the point onto the surface
    let p = s.post("/api/probe", &json!({ "scene": { "builtin": "unit-circle" }, "point": [2.0, 0.0] })).json();
    assert!((p["point"][0].as_f64().unwrap() - 1.0).abs() < 1e-4 && p["value"].as_f64().unwrap().abs() < 1e-4);
    let p = s
        .post("/api/probe", &json!({ "scene": { "builtin": "unit-circle" }, "point": [2.0, 0.0], "snap": false }))
        .json();
    assert_eq!(p["point"], json!([2.0, 0.0]));
    // near a corner a large ε drifts from the true normal
    let corner = |eps: f64| {
        s.post("/api/probe", &json!({ "scene": { "boxes": [{ "center": [0, 0], "half": [1.2, 0.7] }] }, "point": [1.15, 0.7], "eps": eps }))
            .json()["error_degrees"]
            .as_f64()
            .unwrap()
    };
    assert!(corner(0.6) > 5.0 * corner(0.01).max(0.2), "{} vs {}", corner(0.6), corner(0.01));
    assert_status(
        &s.post("/api/probe", &json!({ "scene": { "builtin": "unit-circle" }, "point": [1, 0], "eps": 0 })),
        422,
        "eps must be from 0.000001 to 10, got 0",
    );
    assert_status(
        &s.post("/api/probe", &json!({ "scene": { "builtin": "unit-circle" }, "point": [1, 0], "eps": 11 })),
        422,
        "eps must be from 0.000001 to 10, got 11",
    );
}

#[test]
fn figure_is_the_cli_figure() {
    let s = Server::start(&[]);
    for kind in sdfray_figures::FigureKind::ALL {
        let r = s.post("/api/figure", &json!({ "kind": kind.name() }));
        assert_eq!(r.status, 200, "{}", r.text());
        assert_eq!(r.header("content-type"), Some("image/svg+xml"));
        let lib = sdfray_figures::render(kind, &sdfray_figures::FigureOptions::default()).unwrap();
        assert_eq!(r.text(), lib, "{}: the very figure `sdfray figure` draws", kind.name());
    }
    let r = s.post(
        "/api/figure",
        &json!({ "kind": "scene", "scene": { "circles": [{ "center": [0, 0], "radius": 0.5 }] }, "rays": 5, "size": [640, 400],
                 "march": { "max_steps": 20 } }),
    );
    assert_eq!(r.status, 200);
    assert_eq!(r.text().matches("<g class=\"ray ").count(), 5);
    assert_status(&s.post("/api/figure", &json!({ "kind": "pie-chart" })), 422, "unknown figure \"pie-chart\"");
    assert_status(&s.post("/api/figure", &json!({ "kind": "scene", "rays": 300 })), 422, "rays");
    assert_status(&s.post("/api/figure", &json!({ "kind": "scene", "size": [3000, 3000] })), 422, "2048");
    // both ends of the size range are the API's own
    for size in [[639, 400], [2049, 2048]] {
        let r = s.post("/api/figure", &json!({ "kind": "scene", "size": size }));
        assert_status(&r, 422, "figure size must be 640x400 to 2048x2048 pixels, got");
    }
    // a figure's step is its fixed-step comparison, whatever the method
    let r = s.post("/api/figure", &json!({ "kind": "stepping", "march": { "step": 0.3 } }));
    assert_eq!(r.status, 200, "{}", r.text());
    // the direction as an angle, as `--angle` gives it
    let r = s.post("/api/figure", &json!({ "kind": "stepping", "angle": 40 }));
    let dir = sdfray_figures::glam::Vec2::from_angle(40f32.to_radians());
    let opts = sdfray_figures::FigureOptions { dir: Some(dir), ..Default::default() };
    assert_eq!(r.text(), sdfray_figures::render(sdfray_figures::FigureKind::Stepping, &opts).unwrap());
    let both = json!({ "kind": "stepping", "angle": 40, "dir": [1, 0] });
    assert_status(&s.post("/api/figure", &both), 422, "give dir or angle, not both");
}

// ---- 3D ----------------------------------------------------------------------------------

#[test]
fn render_returns_a_png_with_stats() {
    let s = Server::start(&[]);
    let r = s.post("/api/render", &json!({ "scene": "sphere", "width": 64, "height": 36 }));
    assert_eq!(r.status, 200, "{}", r.text());
    assert_eq!(r.header("content-type"), Some("image/png"));
    let (w, h, rgb) = sdfray_render::decode_png(&r.body).unwrap();
    assert_eq!((w, h), (64, 36));
    assert!(rgb.chunks(3).any(|p| p != &rgb[..3]), "not blank");
    let st = stats(&r);
    assert_eq!(st["rays"], 64 * 36);
    assert!(st["hits"].as_u64().unwrap() > 0);
    assert!(st["mean_steps"].as_f64().unwrap() > 1.0);
    assert_eq!(st["cached"], false);
    assert_eq!(st["warnings"], json!([]));
    // what `sdfray render` would warn about comes with the frame
    let inside = "scene(sphere(5.0) | plane()).camera(look_at([0.0, 1.0, 0.0], [0.0, 1.0, 3.0], 40.0))";
    let inside = format!("let s = {inside};\ns");
    let wr = s.post("/api/render", &json!({ "script": inside, "width": 16, "height": 9 }));
    let w = stats(&wr)["warnings"].clone();
    assert!(
        w.as_array().is_some_and(|a| a.len() == 1)
            && w[0].as_str().unwrap().starts_with("warning: the camera is inside a shape"),
        "{w}"
    );
    // (one that says `ε`, past ASCII, comes too: a header carries it escaped)
    let far = "scene(sphere(1.0) | plane()).camera(look_at([0.0, 1.5, -5000000.0], [0.0, 0.5, 0.0], 40.0))";
    let fr = s.post("/api/render", &json!({ "script": far, "width": 16, "height": 9 }));
    assert_eq!(fr.status, 200, "{}", fr.text());
    let w = stats(&fr)["warnings"].clone();
    assert!(
        w[0].as_str().unwrap().starts_with("warning: the hit distance ε = 0.001 is below what f32 resolves"),
        "{w}"
    );
    // with the line of the script it is about (0 for a standard scene's), but
    // not once the view is another camera
    assert_eq!(stats(&wr)["warning_lines"], json!([1]));
    assert_eq!(stats(&fr)["warning_lines"], json!([1]));
    assert_eq!(st["warning_lines"], json!([]));
    let camera = json!({ "eye": [0.0, 1.0, 0.5], "target": [0.0, 1.0, 3.0], "fov": 40.0 });
    let wr = s.post("/api/render", &json!({ "script": inside, "width": 16, "height": 9, "camera": camera }));
    assert_eq!(stats(&wr)["warning_lines"], json!([0]), "{}", wr.text());
    // a steep part's line, apart (the page shows that warning from `steepest`)
    let steep = "let floor = plane();\nfloor | sphere(1.0).scale_xyz([1.0, 1.0, 0.001])";
    let wr = s.post("/api/render", &json!({ "script": steep, "width": 16, "height": 9 }));
    assert_eq!((stats(&wr)["steep_line"].clone(), stats(&wr)["warnings"].clone()), (json!(2), json!([])));
    assert_eq!(st["steep_line"], json!(0));
    assert_eq!(st["scene_camera"]["fov"], 45.0);
    let again = s.post("/api/render", &json!({ "scene": "sphere", "width": 64, "height": 36 }));
    assert_eq!(stats(&again)["cached"], true);
    assert_eq!(again.body, r.body, "the cached scene renders the same frame");
    // and a server of its own, compiling the scene afresh, renders it bit for bit
    let fresh = Server::start(&[]).post("/api/render", &json!({ "scene": "sphere", "width": 64, "height": 36 }));
    assert_eq!(stats(&fresh)["cached"], false);
    assert_eq!(fresh.body, r.body, "deterministic");
    // the camera override and every mode
    let cam = json!({ "eye": [3.0, 2.0, -3.0], "target": [0.0, 1.0, 0.0] });
    let moved = s.post("/api/render", &json!({ "scene": "sphere", "width": 64, "height": 36, "camera": cam }));
    assert_eq!(moved.status, 200);
    assert_ne!(moved.body, r.body);
    assert_eq!(stats(&moved)["scene_camera"], st["scene_camera"], "the scene's own camera is reported");
    let mut images = Vec::new();
    for mode in ["shaded", "normals", "depth", "steps"] {
        let m = s.post("/api/render", &json!({ "scene": "sphere", "width": 32, "height": 18, "mode": mode }));
        assert_eq!(m.status, 200, "{mode}");
        images.push(m.body);
    }
    // each mode is its own picture
    for i in 0..images.len() {
        for j in 0..i {
            assert_ne!(images[i], images[j], "modes {i} and {j} gave the same image");
        }
    }
    // a script, spp; a quick frame is 1 spp and the same picture
    let sc = s.post("/api/render", &json!({ "script": starter("sphere"), "width": 32, "height": 18, "spp": 4 }));
    assert_eq!(stats(&sc)["spp"], 4);
    let quick = s.post(
        "/api/render",
        &json!({ "script": starter("sphere"), "width": 32, "height": 18, "spp": 4, "preview": true }),
    );
    assert_eq!((stats(&quick)["spp"].clone(), stats(&quick)["preview"].clone()), (json!(1), json!(true)));
    let full = s.post("/api/render", &json!({ "script": starter("sphere"), "width": 32, "height": 18, "spp": 1 }));
    let (_, _, a) = sdfray_render::decode_png(&quick.body).unwrap();
    let (_, _, b) = sdfray_render::decode_png(&full.body).unwrap();
    // (both pruned, both 1 spp: the same bytes)
    assert!(a == b, "a quick frame differs from a 1-spp frame");
    // orthographic zoom through view_height
    let o = s.post(
        "/api/render",
        &json!({ "scene": "blobs-1000", "width": 16, "height": 16,
        "camera": { "eye": [0.0, 0.0, -2.0], "target": [0.0, 0.0, 0.0], "view_height": 1.0 } }),
    );
    assert_eq!(o.status, 200);
    assert_eq!(stats(&o)["scene_camera"]["view_height"], 2.0);
    // the override's height is the one drawn: half the height, another picture
    let o2 = s.post(
        "/api/render",
        &json!({ "scene": "blobs-1000", "width": 16, "height": 16,
        "camera": { "eye": [0.0, 0.0, -2.0], "target": [0.0, 0.0, 0.0], "view_height": 2.0 } }),
    );
    assert_eq!(o2.status, 200);
    assert_ne!(o.body, o2.body, "view_height 1 and 2 give the same frame");
}

#[test]
fn render_rejects_bad_requests() {
    let s = Server::start(&[]);
    let r = |body: Value| s.post("/api/render", &body);
    assert_status(&r(json!({ "scene": "sphere", "width": 0, "height": 10 })), 422, "render size must be 1 to 2048");
    assert_status(&r(json!({ "scene": "sphere", "width": 4000, "height": 10 })), 422, "render size");
    assert_status(&r(json!({ "scene": "sphere", "width": 1921, "height": 1081 })), 422, "at most 2073600 pixels");
    assert_status(
        &r(json!({ "scene": "sphere", "width": 8, "height": 8, "spp": 17 })),
        422,
        "spp must be from 1 to 16",
    );
    assert_status(
        &r(json!({ "scene": "sphere", "width": 8, "height": 8, "mode": "xray" })),
        400,
        "unknown variant `xray`",
    );
    assert_status(
        &r(json!({ "scene": "teapot", "width": 8, "height": 8 })),
        422,
        "unknown scene \"teapot\" (expected one of: sphere, ",
    );
    let neither = r(json!({ "width": 8, "height": 8 }));
    assert_status(&neither, 422, "give a scene script (script) or a standard scene name (scene)");
    assert!(!neither.error().contains("not both"), "{}", neither.error());
    assert_status(&r(json!({ "scene": "sphere", "script": "sphere(1.0)", "width": 8, "height": 8 })), 422, "not both");
    assert_status(&r(json!({ "scene": "sphere", "width": 8, "height": 8, "channel": "" })), 422, "channel");
    assert_status(&r(json!({ "scene": "sphere", "width": 8, "height": 8, "channel": "a b" })), 422, "channel");
    let same = json!({ "eye": [0, 1, 0], "target": [0, 1, 0] });
    assert_status(
        &r(json!({ "scene": "sphere", "width": 8, "height": 8, "camera": same })),
        422,
        "eye and target must be at least 1e-6 apart",
    );
    let both = json!({ "eye": [0, 1, -3], "target": [0, 1, 0], "fov": 40, "view_height": 2 });
    assert_status(&r(json!({ "scene": "sphere", "width": 8, "height": 8, "camera": both })), 422, "not both");
    let bad = r(json!({ "script": "let ball = sphere(1.0);\nscene(ball | flor)", "width": 8, "height": 8 }));
    assert_status(&bad, 422, "scene.rhai:2:");
    assert_eq!(bad.json()["line"], 2);
    assert!(bad.error().contains("flor"));
    let e = r(json!({ "script": "circle(1.0)", "width": 8, "height": 8 }));
    assert_status(&e, 422, "2D figure");
    assert!(e.error().starts_with("this script builds a 2D figure"), "{}", e.error());
    let huge = format!("// {}\nsphere(1.0)", "x".repeat(206 * 1024));
    assert_status(&r(json!({ "script": huge, "width": 8, "height": 8 })), 422, "over the limit of 204800 bytes");
}

/// A render that runs for minutes: the terrain scene at the largest size and
/// sample count the API takes (about 4.5 min on 2 cores, half a minute on 16).
/// The tests below never wait for one to finish; they cancel it, and a render
/// that is not cancelled shows as a status, or as the reader's 120 s hang guard.
fn slow(channel: &str) -> Value {
    json!({ "scene": "terrain", "width": 1920, "height": 1080, "spp": 16, "channel": channel })
}

#[test]
fn a_superseded_render_is_cancelled_not_queued() {
    let s = Server::start(&[]);
    let port = s.port;
    let old = std::thread::spawn(move || {
        request(
            port,
            "POST",
            "/api/render",
            &[("Content-Type", "application/json")],
            slow("tab").to_string().as_bytes(),
        )
    });
    // (time for the slow request to arrive and take its channel: the order of the
    // two requests is the test's premise; a slow one that came second would run
    // for minutes and fail at the reader's hang guard, not pass)
    std::thread::sleep(Duration::from_millis(1000));
    let new = s.post("/api/render", &json!({ "scene": "sphere", "width": 32, "height": 18, "channel": "tab" }));
    assert_eq!(new.status, 200, "{}", new.text());
    // the old render stopped (within a tile) instead of running on: a render left to
    // finish would answer 200, and long after the reader's hang guard
    assert_status(&old.join().unwrap(), 409, "superseded");
    // other channels are independent
    let a = s.post("/api/render", &json!({ "scene": "sphere", "width": 16, "height": 9, "channel": "one" }));
    let b = s.post("/api/render", &json!({ "scene": "sphere", "width": 16, "height": 9, "channel": "two" }));
    assert_eq!((a.status, b.status), (200, 200));
}

#[test]
fn a_superseded_script_stops_running() {
    // a script that would run for its whole minute: every operation allowed
    let s = Server::start(&["--limit", "operations=100000000000", "--limit", "seconds=60"]);
    let port = s.port;
    let endless = json!({ "script": "let n = 0;\nloop { n += 1; }", "width": 16, "height": 9, "channel": "tab" });
    let old = std::thread::spawn(move || {
        let t0 = Instant::now();
        let r = request(
            port,
            "POST",
            "/api/render",
            &[("Content-Type", "application/json")],
            endless.to_string().as_bytes(),
        );
        (r, t0.elapsed())
    });
    // (time for the script to start: see above)
    std::thread::sleep(Duration::from_millis(1000));
    let new = s.post("/api/render", &json!({ "scene": "sphere", "width": 32, "height": 18, "channel": "tab" }));
    assert_eq!(new.status, 200, "{}", new.text());
    // the script stopped at its next operation, not at its limit a minute on
    // (the bound is a hang guard, half that minute)
    let (r, took) = old.join().unwrap();
    assert_status(&r, 409, "superseded");
    assert!(took < Duration::from_secs(30), "the superseded script ran {took:?}");
}

/// `POST /api/value` with `body`, from any thread.
fn post_value(port: u16, body: serde_json::Value) -> Resp {
    request(port, "POST", "/api/value", &[("Content-Type", "application/json")], body.to_string().as_bytes())
}

#[test]
fn at_most_two_2d_scripts_run_at_once() {
    let s = Server::start(&[]);
    let port = s.port;
    // five different slow scripts (none is cached): each loops a few million
    // operations, then gives a circle
    let slow: Vec<_> = (0..5)
        .map(|k| {
            std::thread::spawn(move || {
                let script = format!("let x = 0;\nfor i in 0..1500000 {{ x += i; }}\ncircle(1.0 + {k}.0 * 0.01)");
                post_value(port, json!({ "scene": { "script": script }, "points": [[2, 0]] }))
            })
        })
        .collect();
    // (the server counts them: two run, never more, until all are done)
    let (mut most, t0) = (0, Instant::now());
    while slow.iter().any(|t| !t.is_finished()) {
        let n = s.get("/api/info").json()["scripts_running_2d"].as_u64().unwrap();
        most = most.max(n);
        assert!(n <= 2, "{n} 2D scripts ran at once");
        assert!(t0.elapsed() < Duration::from_secs(120), "the scripts never finished");
        std::thread::sleep(Duration::from_millis(10));
    }
    assert_eq!(most, 2, "two scripts should have run side by side");
    for (k, t) in slow.into_iter().enumerate() {
        let r = t.join().unwrap();
        assert_eq!(r.status, 200, "{}", r.text());
        let d = r.json()["values"][0].as_f64().unwrap();
        assert!((d - (1.0 - k as f64 * 0.01)).abs() < 1e-4, "{k}: {d}");
    }
    assert_eq!(s.get("/api/info").json()["scripts_running_2d"], 0);
    drop(s);
    // two runaway scripts hold both slots: a third waits the queue timeout and
    // is refused, not queued forever; the runaways stop at their own limit
    let s = Server::start(&["--queue-timeout", "1", "--limit", "seconds=4", "--limit", "operations=100000000000"]);
    let port = s.port;
    let runaways: Vec<_> = (0..2)
        .map(|k| {
            std::thread::spawn(move || {
                post_value(
                    port,
                    json!({ "scene": { "script": format!("let k = {k}; loop {{ }}") }, "points": [[0, 0]] }),
                )
            })
        })
        .collect();
    let t0 = Instant::now();
    while s.get("/api/info").json()["scripts_running_2d"] != 2 {
        assert!(t0.elapsed() < Duration::from_secs(30), "the runaway scripts never both started");
        std::thread::sleep(Duration::from_millis(10));
    }
    let t0 = Instant::now();
    let third = s.post("/api/value", &json!({ "scene": { "script": "circle(1.0)" }, "points": [[2, 0]] }));
    assert_status(&third, 503, "2D script slots stayed busy for 1 s");
    assert!(t0.elapsed() >= Duration::from_millis(900), "{:?}", t0.elapsed());
    for r in runaways {
        assert_status(&r.join().unwrap(), 422, "longer than 4 seconds");
    }
    // (and once they are done, the script runs)
    let v = s.post("/api/value", &json!({ "scene": { "script": "circle(1.0)" }, "points": [[2, 0]] }));
    assert_eq!(v.json()["values"][0], 1.0);
}

#[test]
fn concurrent_renders_are_bounded() {
    let s = Server::start(&["--queue-timeout", "2"]);
    let port = s.port;
    let busy: Vec<_> = ["x", "y"]
        .into_iter()
        .map(|ch| {
            std::thread::spawn(move || {
                request(
                    port,
                    "POST",
                    "/api/render",
                    &[("Content-Type", "application/json")],
                    slow(ch).to_string().as_bytes(),
                )
            })
        })
        .collect();
    // (both slow renders hold their slots: the server says so)
    let t0 = Instant::now();
    while s.get("/api/info").json()["renders_running"] != 2 {
        assert!(t0.elapsed() < Duration::from_secs(30), "the two slow renders never both started");
        std::thread::sleep(Duration::from_millis(20));
    }
    // both slots are taken: a third render waits for the queue timeout and is refused
    let t0 = Instant::now();
    let third = s.post("/api/render", &json!({ "scene": "sphere", "width": 16, "height": 9, "channel": "z" }));
    assert_status(&third, 503, "render slots stayed busy for 2 s");
    assert!(t0.elapsed() >= Duration::from_millis(1900));
    // superseding the busy renders frees their slots (within a tile; the machine may be loaded)
    for ch in ["x", "y"] {
        let mut r = s.post("/api/render", &json!({ "scene": "sphere", "width": 16, "height": 9, "channel": ch }));
        for _ in 0..3 {
            if r.status != 503 {
                break;
            }
            r = s.post("/api/render", &json!({ "scene": "sphere", "width": 16, "height": 9, "channel": ch }));
        }
        assert_eq!(r.status, 200, "{}", r.text());
    }
    for b in busy {
        assert_eq!(b.join().unwrap().status, 409);
    }
}

#[test]
fn a_client_that_goes_away_frees_its_render_slot() {
    let s = Server::start(&["--queue-timeout", "3"]);
    // two slow renders whose clients hang up
    for ch in ["gone-1", "gone-2"] {
        let c = open_post(s.port, "/api/render", &slow(ch));
        std::thread::sleep(Duration::from_millis(300));
        drop(c);
    }
    // their renders were cancelled, so a new one gets a slot well within the queue timeout
    let r = s.post("/api/render", &json!({ "scene": "sphere", "width": 16, "height": 9, "channel": "here" }));
    assert_eq!(r.status, 200, "{}", r.text());
}

/// Send a JSON POST and keep the connection open without reading the answer
/// (drop the stream to hang up).
fn open_post(port: u16, path: &str, body: &Value) -> TcpStream {
    let body = body.to_string();
    let mut c = TcpStream::connect(("127.0.0.1", port)).unwrap();
    let head = format!(
        "POST {path} HTTP/1.1\r\nHost: 127.0.0.1:{port}\r\nContent-Type: application/json\r\nContent-Length: {}\r\n\r\n",
        body.len()
    );
    c.write_all(head.as_bytes()).unwrap();
    c.write_all(body.as_bytes()).unwrap();
    c
}

/// Wait until `/api/info` reports `n` 2D requests at work.
fn await_2d_work(s: &Server, n: u64, within: Duration) {
    let t0 = Instant::now();
    while s.get("/api/info").json()["work_running_2d"] != n {
        assert!(t0.elapsed() < within, "2D work never came to {n} within {within:?}");
        std::thread::sleep(Duration::from_millis(20));
    }
}

/// 2D work holds its slot until it ends, and stops once its client leaves: a
/// slow trace does not outlive its request. A stop signal ends the server at
/// once, even while work a client gave up on still runs (a 2D script, which
/// runs to its limits).
#[test]
fn a_client_that_goes_away_stops_its_2d_work() {
    // (scripts may loop for their 30 seconds)
    let mut s = Server::start(&["--limit", "operations=1000000000000"]);
    // 65 rays of 1000 fixed steps near 5000 circles: about a second a ray
    // here (each sample takes its touch point and a scan for skipped surfaces)
    let script =
        "let a = []; for i in 0..5000 { a.push(circle(0.001).translate([i * 0.0004 + 5.0, 3.0])); } union_all(a)";
    let slow_trace = json!({
        "scene": { "script": script },
        "origin": [0.0, 0.0], "angle": 0.0, "rays": 65, "spread": 10.0,
        "march": { "method": "fixed", "step": 0.001, "max_steps": 1000, "max_distance": 100.0 }
    });
    let c = open_post(s.port, "/api/trace", &slow_trace);
    await_2d_work(&s, 1, Duration::from_secs(30));
    // (held on a little, so that the script is surely done and the rays march)
    std::thread::sleep(Duration::from_millis(1500));
    drop(c);
    // the work stops after the ray it is on, long before the rest would have run
    await_2d_work(&s, 0, Duration::from_secs(6));

    // a script that loops for its 30 seconds, whose client left
    let c = open_post(s.port, "/api/value", &json!({ "scene": { "script": "loop { }" }, "points": [[0, 0]] }));
    let t0 = Instant::now();
    while s.get("/api/info").json()["scripts_running_2d"] != 1 {
        assert!(t0.elapsed() < Duration::from_secs(30), "the script never started");
        std::thread::sleep(Duration::from_millis(20));
    }
    drop(c);
    std::thread::sleep(Duration::from_millis(300));
    let sent = Instant::now();
    assert!(Command::new("kill").args(["-TERM", &s.child.id().to_string()]).status().unwrap().success());
    loop {
        if let Some(status) = s.child.try_wait().unwrap() {
            assert!(status.success(), "{status}");
            break;
        }
        assert!(sent.elapsed() < Duration::from_secs(3), "the server still runs 3 s after SIGTERM");
        std::thread::sleep(Duration::from_millis(50));
    }
}

// ---- limits, guards, routes ---------------------------------------------------------------------

#[test]
fn request_bodies_are_bounded() {
    let s = Server::start(&[]);
    let big = vec![b' '; 300 * 1024];
    let r = request(s.port, "POST", "/api/trace", &[("Content-Type", "application/json")], &big);
    assert_status(&r, 413, "over the limit of 262144 bytes");
    // a body without a declared length is cut off at the limit too
    let head = format!(
        "POST /api/trace HTTP/1.1\r\nHost: 127.0.0.1:{}\r\nContent-Type: application/json\r\nTransfer-Encoding: chunked\r\nConnection: close\r\n\r\n",
        s.port
    );
    let mut chunked = Vec::new();
    for _ in 0..40 {
        chunked.extend_from_slice(format!("{:x}\r\n", 8192).as_bytes());
        chunked.extend_from_slice(&[b' '; 8192]);
        chunked.extend_from_slice(b"\r\n");
    }
    chunked.extend_from_slice(b"0\r\n\r\n");
    assert_status(&raw(s.port, &head, &chunked), 413, "over the limit");
    // a request's fields come in an object, not in an array in their order
    let r = request(s.port, "POST", "/api/trace", &[("Content-Type", "application/json")], b"[]");
    assert_status(&r, 400, "the request body must be a JSON object, got an array");
}

#[test]
fn stalled_clients_are_cut_off_and_cannot_crowd_others_out() {
    let s = Server::start(&["--idle-timeout", "1"]);
    let started = Instant::now();
    // more connections than are served at once, each sending half a request head
    let stalled: Vec<TcpStream> = (0..300)
        .map(|_| {
            let mut c = TcpStream::connect(("127.0.0.1", s.port)).unwrap();
            c.write_all(format!("GET /api/info HTTP/1.1\r\nHost: 127.0.0.1:{}\r\n", s.port).as_bytes()).unwrap();
            c
        })
        .collect();
    // no more are open in the server than it serves at once (the others wait
    // in the backlog, costing it no file)
    #[cfg(target_os = "linux")]
    {
        std::thread::sleep(Duration::from_millis(300));
        let open = std::fs::read_dir(format!("/proc/{}/fd", s.child.id())).unwrap().count();
        assert!(open < 290, "{open} files open");
    }
    // a whole request is still answered (once the stalled ones are closed)
    assert_eq!(s.get("/api/info").status, 200);
    // and each stalled one was closed, with nothing sent back
    for mut c in stalled {
        c.set_read_timeout(Some(Duration::from_secs(20))).unwrap();
        let mut buf = Vec::new();
        c.read_to_end(&mut buf).expect("closed by the server");
        assert!(buf.is_empty() || buf.starts_with(b"HTTP/1.1 408"), "{}", String::from_utf8_lossy(&buf));
    }
    assert!(started.elapsed() < Duration::from_secs(60));
    // a client that asks and never reads is cut off once the server has waited
    // that long to write (it held its place for as long as it stayed)
    let mut c = TcpStream::connect(("127.0.0.1", s.port)).unwrap();
    c.set_write_timeout(Some(Duration::from_secs(5))).unwrap();
    let asked = 2000;
    let _ = c.write_all(format!("GET /app.js HTTP/1.1\r\nHost: 127.0.0.1:{}\r\n\r\n", s.port).repeat(asked).as_bytes());
    std::thread::sleep(Duration::from_secs(3));
    c.set_read_timeout(Some(Duration::from_secs(20))).unwrap();
    let (mut got, mut buf) = (0, vec![0; 1 << 16]);
    loop {
        match c.read(&mut buf) {
            Ok(0) => break,
            Ok(n) => got += n,
            Err(e) if e.kind() == std::io::ErrorKind::ConnectionReset => break,
            Err(e) => panic!("still open after {got} bytes: {e}"),
        }
    }
    let one = s.get("/app.js").body.len();
    assert!(got < asked * one, "{got} bytes: every response");
    // but one that reads slowly, past the idle time, gets the whole of a large answer
    let body = json!({ "scene": { "script": "circle(0.013).repeat([0.031, 0.029])" },
                       "view": { "min": [-2, -2], "max": [2, 2] }, "size": [498, 498], "cell": 1 })
    .to_string();
    let mut c = TcpStream::connect(("127.0.0.1", s.port)).unwrap();
    let head = format!(
        "POST /api/field HTTP/1.1\r\nHost: 127.0.0.1:{}\r\nContent-Type: application/json\r\nContent-Length: {}\r\nConnection: close\r\n\r\n",
        s.port,
        body.len()
    );
    c.write_all(head.as_bytes()).unwrap();
    c.write_all(body.as_bytes()).unwrap();
    c.set_read_timeout(Some(Duration::from_secs(60))).unwrap();
    let (mut got, mut buf) = (Vec::new(), vec![0; 32 * 1024]);
    // (the answer takes seconds to make: slow from its first bytes on)
    let n = c.read(&mut buf).unwrap();
    got.extend_from_slice(&buf[..n]);
    let slow = Instant::now();
    while slow.elapsed() < Duration::from_secs(4) {
        let n = c.read(&mut buf).unwrap();
        got.extend_from_slice(&buf[..n]);
        std::thread::sleep(Duration::from_millis(50));
    }
    c.read_to_end(&mut got).expect("the rest of the answer");
    let r = parse(&got).unwrap();
    let declared: usize = r.header("content-length").unwrap().parse().unwrap();
    assert!(declared > 8 << 20, "a large answer: {declared} bytes");
    assert_eq!(r.body.len(), declared);
    // a body that stops short of its length gets a 408, in JSON
    let head = format!(
        "POST /api/trace HTTP/1.1\r\nHost: 127.0.0.1:{}\r\nContent-Type: application/json\r\nContent-Length: 100\r\n\r\n",
        s.port
    );
    let mut c = TcpStream::connect(("127.0.0.1", s.port)).unwrap();
    c.set_read_timeout(Some(Duration::from_secs(60))).unwrap();
    c.write_all(head.as_bytes()).unwrap();
    c.write_all(b"{").unwrap();
    let mut buf = vec![0; 4096];
    let n = c.read(&mut buf).unwrap();
    let r = parse(&buf[..n]).unwrap_or_else(|| panic!("{}", String::from_utf8_lossy(&buf[..n])));
    assert_status(&r, 408, "the request body did not arrive within 1 s");
}

#[test]
fn other_sites_are_kept_out() {
    let s = Server::start(&[]);
    let body = stepping_request().to_string();
    // DNS rebinding: a foreign Host
    let r = raw(
        s.port,
        &format!("GET /api/info HTTP/1.1\r\nHost: evil.example:{}\r\nConnection: close\r\n\r\n", s.port),
        b"",
    );
    assert_status(&r, 403, "is not this server");
    // a cross-site request
    let r = request(
        s.port,
        "POST",
        "/api/trace",
        &[("Content-Type", "application/json"), ("Origin", "http://evil.example")],
        body.as_bytes(),
    );
    assert_status(&r, 403, "cross-origin");
    let own = format!("http://127.0.0.1:{}", s.port);
    let r = request(
        s.port,
        "POST",
        "/api/trace",
        &[("Content-Type", "application/json"), ("Origin", &own)],
        body.as_bytes(),
    );
    assert_eq!(r.status, 200);
    let r =
        raw(s.port, &format!("GET /api/info HTTP/1.1\r\nHost: localhost:{}\r\nConnection: close\r\n\r\n", s.port), b"");
    assert_eq!(r.status, 200);
    // no Host at all
    let r = raw(s.port, "GET /api/info HTTP/1.0\r\n\r\n", b"");
    assert_eq!(r.status, 400);
    // two, the second another site's (which one a proxy read is not known)
    let two =
        format!("GET /api/info HTTP/1.1\r\nHost: 127.0.0.1:{}\r\nHost: evil\r\nConnection: close\r\n\r\n", s.port);
    assert_status(&raw(s.port, &two, b""), 400, "more than one Host header");
}

#[test]
fn unknown_routes_and_methods() {
    let s = Server::start(&[]);
    assert_status(&s.get("/api/nothing"), 404, "no such endpoint: GET /api/nothing");
    assert_status(&s.get("/../../etc/passwd"), 404, "no such endpoint");
    assert_status(&s.get("/api/trace"), 405, "GET is not allowed on /api/trace");
    let r = request(s.port, "DELETE", "/api/source", &[], b"");
    assert_status(&r, 405, "DELETE is not allowed");
}

// ---- the served file -------------------------------------------------------------------------------

#[test]
fn without_a_scene_file_there_is_no_source() {
    let s = Server::start(&[]);
    assert_status(&s.get("/api/source"), 404, "no scene file is served");
    assert_status(&s.put("/api/source", &json!({ "text": "x", "version": 1 })), 404, "no scene file is served");
}

#[test]
fn a_served_file_that_does_not_run_yet_opens_where_it_probably_belongs() {
    let dir = temp_dir("likely");
    for (name, text, likely) in [
        ("flat.rhai", "let c = circle(1.0);\nfigure(c | flor)", "figure"),
        ("solid.rhai", "let c = sphere(1.0);\nc | flor", "scene"),
        ("lifted.rhai", "let c = circle(1.0).extrude(0.5);\nc | flor", "scene"),
    ] {
        let file = dir.join(name);
        std::fs::write(&file, text).unwrap();
        let s = Server::start(&[file.to_str().unwrap()]);
        let info = s.get("/api/info").json();
        assert_eq!(info["served"]["kind"], "error", "{name}");
        assert_eq!(info["served"]["likely"], likely, "{name}");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// The served file runs as it does from the command line: its imports load
/// from beside it, in the 3D and the 2D panels, and an edit of an imported file
/// is seen by the next request (what imports is not cached by its text). A
/// script without a served file still cannot import.
#[test]
fn the_served_file_imports_from_beside_it() {
    let dir = temp_dir("imports");
    std::fs::create_dir_all(dir.join("lib")).unwrap();
    std::fs::write(dir.join("lib/parts.rhai"), "fn ball(r) { sphere(r) }\nfn disc(r) { circle(r) }\n").unwrap();
    let main = "import \"lib/parts\" as parts;\nscene(parts::ball(1.0) | plane())\n";
    let file = dir.join("main.rhai");
    std::fs::write(&file, main).unwrap();
    let s = Server::start(&[file.to_str().unwrap()]);
    assert_eq!(s.get("/api/info").json()["served"]["kind"], "scene");
    let render = |script: &str| s.post("/api/render", &json!({ "script": script, "width": 32, "height": 18 }));
    assert_eq!(render(main).status, 200, "{}", render(main).text());
    // (an edit in the page: its text, not the file's)
    let flat = "import \"lib/parts\" as parts;\nfigure(parts::disc(0.5))\n";
    let field = s.post("/api/field", &json!({ "scene": { "script": flat }, "size": [16, 16] }));
    assert_eq!(field.status, 200, "{}", field.text());
    // the imported file changes: the same script now fails there, named
    std::fs::write(dir.join("lib/parts.rhai"), "fn ball(r) { sphere(-r) }\n").unwrap();
    let r = render(main);
    assert_status(&r, 422, "parts.rhai:1:14");
    assert!(r.error().contains("must be positive"), "{}", r.error());
    // (not the editor's line: the page names the file, and marks the call that led there)
    let body = r.json();
    assert_eq!((body["imported"].as_bool(), body["script_line"].as_u64()), (Some(true), Some(2)), "{body}");
    let step = body["trail"][0].as_str().unwrap();
    assert!(step.starts_with("in `ball`, called at ") && step.contains("main.rhai:2:"), "{step}");
    // a missing import is named from the served file, and so is any error of a
    // script while a file is served (the page's editor holds that file)
    assert_status(
        &render("import \"nothere\" as n;\nscene(sphere(1.0))"),
        422,
        "main.rhai:1:8: cannot import \"nothere\"",
    );
    assert_status(&render("let b = sphere(-1.0);\nscene(b)"), 422, "main.rhai:1:9: sphere: r must be positive");
    // the imported file fixed again: the cached scene's import changed, so the
    // same script renders again (not the stale error, not a stale field)
    std::fs::write(dir.join("lib/parts.rhai"), "fn ball(r) { sphere(r) }\nfn disc(r) { circle(r) }\n").unwrap();
    assert_eq!(render(main).status, 200);
    std::fs::write(dir.join("lib/parts.rhai"), "fn ball(r) { sphere(r) }\nfn disc(r) { circle(-r) }\n").unwrap();
    let field = s.post("/api/field", &json!({ "scene": { "script": flat }, "size": [16, 16] }));
    assert_status(&field, 422, "parts.rhai:2:14");
    // the served file gone for a while (a save that replaces it): the page's
    // scripts still run, their imports still load
    std::fs::remove_file(&file).unwrap();
    assert_eq!(render("scene(sphere(1.0))").status, 200);
    assert_eq!(render(main).status, 200, "{}", render(main).text());
    drop(s);
    // with no file served, a script reads no file
    let s = Server::start(&[]);
    let r = s.post("/api/render", &json!({ "script": main, "width": 32, "height": 18 }));
    assert_status(&r, 422, "scene.rhai:1:8: import needs a scene file");
    drop(s);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_change_of_an_imported_file_is_told_to_the_page() {
    let dir = temp_dir("imports-told");
    std::fs::write(dir.join("parts.rhai"), "fn ball() { sphere(1.0) }\n").unwrap();
    // (written a while ago, as far as its stamp says: a file changed just before a
    // run is told of once anyway, since the run may have read it half-written)
    let past = std::time::SystemTime::now() - std::time::Duration::from_secs(60);
    std::fs::File::options().write(true).open(dir.join("parts.rhai")).unwrap().set_modified(past).unwrap();
    let main = "import \"parts\" as parts;\nscene(parts::ball() | plane())\n";
    let file = dir.join("main.rhai");
    std::fs::write(&file, main).unwrap();
    let s = Server::start(&[file.to_str().unwrap()]);
    let render = |script: &str| s.post("/api/render", &json!({ "script": script, "width": 32, "height": 18 }));
    assert_eq!(render(main).status, 200);
    let first = s.get("/api/source").json();
    let (v, i) = (first["version"].as_u64().unwrap(), first["imports"].as_u64().unwrap());
    // the imported file changes, the served one does not: the long poll answers
    // with the imports' count bumped and the same version (a save from the page
    // is still based on it)
    std::fs::write(dir.join("parts.rhai"), "fn ball() { sphere(1.25) }\n").unwrap();
    let told = s.get(&format!("/api/source?wait={v}&imports={i}")).json();
    assert_eq!((told["version"].as_u64(), told["imports"].as_u64()), (Some(v), Some(i + 1)), "{told}");
    // (and then not again: the poller checks every 250 ms)
    std::thread::sleep(std::time::Duration::from_millis(1000));
    assert_eq!(s.get("/api/source").json()["imports"].as_u64(), Some(i + 1), "told more than once");
    // told once: the next wait is for the next change
    std::fs::write(dir.join("parts.rhai"), "fn ball() { sphere(1.5) }\n").unwrap();
    let again = s.get(&format!("/api/source?wait={v}&imports={}", i + 1)).json();
    assert_eq!(again["imports"].as_u64(), Some(i + 2), "{again}");
    let r = s.put("/api/source", &json!({ "text": format!("{main}// saved\n"), "version": v }));
    assert_eq!(r.status, 200, "{}", r.text());
    // an import that is missing: creating it is a change too
    assert_status(&render("import \"later\" as l;\nscene(l::ball())"), 422, "cannot import \"later\"");
    let now = s.get("/api/source").json();
    std::fs::write(dir.join("later.rhai"), "fn ball() { sphere(1.0) }\n").unwrap();
    let n = now["imports"].as_u64().unwrap();
    let created = s.get(&format!("/api/source?wait={}&imports={n}", now["version"])).json();
    assert_eq!(created["imports"].as_u64(), Some(n + 1), "{created}");
    // runs that read no import (a syntax error, another panel's script) leave the
    // imported files watched: what the page shows may still come from them
    assert_status(&render("scene(sphere(1.0)"), 422, "main.rhai");
    assert_eq!(render("scene(sphere(1.0))").status, 200);
    let n = created["imports"].as_u64().unwrap();
    std::fs::write(dir.join("parts.rhai"), "fn ball() { sphere(1.75) }\n").unwrap();
    let still = s.get(&format!("/api/source?wait={}&imports={n}", created["version"])).json();
    assert_eq!(still["imports"].as_u64(), Some(n + 1), "{still}");
    // a file changed just before the run that first read it may have changed as
    // it read it: told of once, with no further change
    std::fs::write(dir.join("fresh.rhai"), "fn ball() { sphere(1.0) }\n").unwrap();
    assert_eq!(render("import \"fresh\" as f;\nscene(f::ball())").status, 200);
    let n = still["imports"].as_u64().unwrap();
    let once = s.get(&format!("/api/source?wait={}&imports={n}", still["version"])).json();
    assert_eq!(once["imports"].as_u64(), Some(n + 1), "{once}");
    std::thread::sleep(std::time::Duration::from_millis(1000));
    assert_eq!(s.get("/api/source").json()["imports"].as_u64(), Some(n + 1), "told more than once");
    // (a count is a number, and goes with a version to wait on)
    assert_status(&s.get(&format!("/api/source?wait={v}&imports=x")), 400, "imports must be a whole number");
    assert_status(&s.get("/api/source?imports=1"), 400, "imports=COUNT goes with wait=VERSION");
    assert_status(&s.get(&format!("/api/source?wait={v}&imports=1&imports=2")), 400, "imports is given twice");
    drop(s);
    std::fs::remove_dir_all(&dir).unwrap();
}

/// The served file's state once `done` holds, waited for by long polls from
/// version `from` (a watcher may see a state in between, such as the file
/// missing while it is replaced: each is a version of its own).
fn source_until(s: &Server, from: u64, done: impl Fn(&Value) -> bool) -> Value {
    let mut v = from;
    for _ in 0..4 {
        let seen = s.get(&format!("/api/source?wait={v}")).json();
        if done(&seen) {
            return seen;
        }
        v = seen["version"].as_u64().unwrap();
    }
    panic!("no such state of the served file after version {from}");
}

#[test]
fn a_restarted_server_never_repeats_a_version() {
    // a page left open across a restart holds the old server's version: the new
    // one must not have it, or a save from the page would pass over an edit made
    // on disk while the server was down
    let dir = temp_dir("restart");
    let file = dir.join("scene.rhai");
    std::fs::write(&file, "sphere(1.0)\n").unwrap();
    let s = Server::start(&[file.to_str().unwrap()]);
    let old = s.get("/api/source").json()["version"].as_u64().unwrap();
    drop(s);
    std::fs::write(&file, "sphere(1.0)\n// edited elsewhere\n").unwrap();
    let s = Server::start(&[file.to_str().unwrap()]);
    let now = s.get("/api/source").json()["version"].as_u64().unwrap();
    assert_ne!(old, now);
    let r = s.put("/api/source", &json!({ "text": "sphere(2.0)\n", "version": old }));
    assert_status(&r, 409, "reload it first");
    assert_eq!(std::fs::read_to_string(&file).unwrap(), "sphere(1.0)\n// edited elsewhere\n");
    drop(s);
}

#[test]
fn a_save_that_cannot_be_written_is_a_500_naming_the_file() {
    let dir = temp_dir("blocked");
    let file = dir.join("scene.rhai");
    std::fs::write(&file, "sphere(1.0)\n").unwrap();
    let s = Server::start(&[file.to_str().unwrap()]);
    let v1 = s.get("/api/source").json()["version"].as_u64().unwrap();
    // a directory takes the file's place (as root, permissions would not stop a
    // write; a rename onto a directory fails for anyone)
    std::fs::remove_file(&file).unwrap();
    std::fs::create_dir(&file).unwrap();
    std::fs::write(file.join("keep"), "x").unwrap();
    let seen = source_until(&s, v1, |j| j["error"].as_str().is_some_and(|e| e.contains("not a regular file")));
    let v2 = seen["version"].as_u64().unwrap();
    // something there that cannot be read is not saved over (409)
    let r = s.put("/api/source", &json!({ "text": "sphere(2.0)\n", "version": v2 }));
    assert_status(&r, 409, "is there but cannot be read");
    assert_eq!(std::fs::read_to_string(file.join("keep")).unwrap(), "x");
    let names: Vec<String> =
        std::fs::read_dir(&dir).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
    assert_eq!(names, ["scene.rhai"]);
    // its whole folder gone: the save is tried and fails, naming the file (500)
    std::fs::remove_dir_all(&dir).unwrap();
    let seen = source_until(&s, v2, |j| j["error"].as_str().is_some_and(|e| !e.contains("not a regular file")));
    let r = s.put("/api/source", &json!({ "text": "sphere(2.0)\n", "version": seen["version"] }));
    assert_status(&r, 500, "cannot save scene.rhai");
    // and nothing is created in its place
    assert!(!dir.exists());
    drop(s);
}

#[test]
fn an_outside_edit_that_keeps_size_and_modification_time_is_not_saved_over() {
    let dir = temp_dir("hidden-edit");
    let file = dir.join("scene.rhai");
    std::fs::write(&file, "sphere(1.0)\n").unwrap();
    let s = Server::start(&[file.to_str().unwrap()]);
    let v1 = s.get("/api/source").json()["version"].as_u64().unwrap();
    // an edit of the same length, its modification time set back (as `touch -r` or `cp -p` do)
    let mtime = std::fs::metadata(&file).unwrap().modified().unwrap();
    std::fs::write(&file, "sphere(0.9)\n").unwrap();
    std::fs::File::options().write(true).open(&file).unwrap().set_modified(mtime).unwrap();
    // a save from the version before it is refused (the save checks the file first)
    let r = s.put("/api/source", &json!({ "text": "sphere(3.0)\n", "version": v1 }));
    assert_status(&r, 409, "changed since version");
    assert_eq!(std::fs::read_to_string(&file).unwrap(), "sphere(0.9)\n");
    drop(s);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_served_file_replaced_by_a_pipe_is_an_error_and_the_server_recovers() {
    let dir = temp_dir("fifo");
    let file = dir.join("scene.rhai");
    std::fs::write(&file, "sphere(1.0)\n").unwrap();
    let s = Server::start(&[file.to_str().unwrap()]);
    let v1 = s.get("/api/source").json()["version"].as_u64().unwrap();
    // a named pipe nobody writes: opening it would block the watcher for good
    std::fs::remove_file(&file).unwrap();
    assert!(Command::new("mkfifo").arg(&file).status().is_ok_and(|st| st.success()), "mkfifo");
    let seen = source_until(&s, v1, |j| j["error"].as_str().is_some_and(|e| e.contains("not a regular file")));
    // a real file again: the watcher sees it, and a save answers
    std::fs::remove_file(&file).unwrap();
    std::fs::write(&file, "sphere(2.0)\n").unwrap();
    let back = source_until(&s, seen["version"].as_u64().unwrap(), |j| j["text"] == "sphere(2.0)\n");
    let saved = s.put("/api/source", &json!({ "text": "sphere(3.0)\n", "version": back["version"] }));
    assert_eq!(saved.status, 200, "{}", saved.text());
    assert_eq!(std::fs::read_to_string(&file).unwrap(), "sphere(3.0)\n");
    drop(s);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_save_writes_back_a_deleted_file_but_not_over_one_it_cannot_read() {
    let dir = temp_dir("served-unreadable");
    let file = dir.join("scene.rhai");
    std::fs::write(&file, "sphere(1.0)\n").unwrap();
    let s = Server::start(&[file.to_str().unwrap()]);
    let v1 = s.get("/api/source").json()["version"].as_u64().unwrap();
    // Latin-1 text in the file: not readable as a script, and not saved over
    // (the write truncates first: the watcher may see the empty file on the way)
    std::fs::write(&file, b"sphere(1.0) // caf\xe9\n").unwrap();
    let seen = source_until(&s, v1, |j| j["text"].is_null());
    // (placed, as the CLI places it)
    let why = "cannot read the scene file: not UTF-8 text: the byte 0xe9 at line 1, column 19 (save it as UTF-8)";
    assert_eq!(seen["error"], why, "{seen}");
    let r = s.put("/api/source", &json!({ "text": "sphere(3.0)\n", "version": seen["version"] }));
    assert_status(&r, 409, "is there but cannot be read");
    assert_eq!(std::fs::read(&file).unwrap(), b"sphere(1.0) // caf\xe9\n");
    // deleted: a save writes it back
    std::fs::remove_file(&file).unwrap();
    let v = seen["version"].as_u64().unwrap();
    let gone = s.get(&format!("/api/source?wait={v}")).json();
    assert!(gone["text"].is_null(), "{gone}");
    let r = s.put("/api/source", &json!({ "text": "sphere(3.0)\n", "version": gone["version"] }));
    assert_eq!(r.status, 200, "{}", r.text());
    assert_eq!(std::fs::read_to_string(&file).unwrap(), "sphere(3.0)\n");
    drop(s);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[cfg(unix)]
#[test]
fn a_save_replaces_a_link_put_where_the_served_file_was() {
    let dir = temp_dir("served-link");
    std::fs::create_dir(dir.join("other")).unwrap();
    let (file, victim) = (dir.join("scene.rhai"), dir.join("other").join("victim.txt"));
    std::fs::write(&file, "sphere(1.0)\n").unwrap();
    std::fs::write(&victim, "sphere(2.0) // not the served file\n").unwrap();
    let s = Server::start(&[file.to_str().unwrap()]);
    let v1 = s.get("/api/source").json()["version"].as_u64().unwrap();
    // someone puts a link to another file where the scene was
    std::fs::remove_file(&file).unwrap();
    std::os::unix::fs::symlink("other/victim.txt", &file).unwrap();
    // it is not read through (a poll may have come between the removal and the
    // link, and seen no file: then the link is the next change)
    let seen =
        source_until(&s, v1, |j| j["error"].as_str().is_some_and(|e| e.starts_with("the scene file was replaced")));
    assert!(seen["text"].is_null(), "{seen}");
    assert!(seen["error"].as_str().unwrap().starts_with("the scene file was replaced by a link"), "{seen}");
    // nor written through: a save replaces the link, its target untouched
    let saved = s.put("/api/source", &json!({ "text": "sphere(3.0)\n", "version": seen["version"] }));
    assert_eq!(saved.status, 200, "{}", saved.text());
    assert!(!std::fs::symlink_metadata(&file).unwrap().file_type().is_symlink());
    assert_eq!(std::fs::read_to_string(&file).unwrap(), "sphere(3.0)\n");
    assert_eq!(std::fs::read_to_string(&victim).unwrap(), "sphere(2.0) // not the served file\n");
    drop(s);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn the_served_file_is_watched_and_saved_atomically() {
    let dir = temp_dir("served");
    let file = dir.join("scene.rhai");
    let other = dir.join("other.rhai");
    std::fs::write(&file, starter("sphere")).unwrap();
    std::fs::write(&other, "// not served\n").unwrap();
    let s = Server::start(&[file.to_str().unwrap()]);
    let info = s.get("/api/info").json();
    assert_eq!(info["served"]["name"], "scene.rhai");
    assert_eq!(info["served"]["kind"], "scene");
    let v = s.get("/api/source").json();
    assert_eq!(v["text"], starter("sphere"));
    let v1 = v["version"].as_u64().unwrap();
    // a change on disk: the long poll answers with it
    let port = s.port;
    let waiter = std::thread::spawn(move || request(port, "GET", &format!("/api/source?wait={v1}"), &[], b"").json());
    std::thread::sleep(Duration::from_millis(200));
    std::fs::write(&file, "sphere(2.0)\n").unwrap();
    let changed = waiter.join().unwrap();
    assert_eq!(changed["text"], "sphere(2.0)\n");
    let v2 = changed["version"].as_u64().unwrap();
    assert!(v2 > v1);
    // a long poll on an old version answers at once, not after the server's 25 s
    // (the bound is a hang guard, a fifth of that wait, not a speed claim)
    let t0 = Instant::now();
    assert_eq!(s.get(&format!("/api/source?wait={v1}")).json()["version"], v2);
    assert!(t0.elapsed() < Duration::from_secs(5), "a long poll on an old version waited {:?}", t0.elapsed());
    // saving from a stale version is refused; from the current one it writes the file
    assert_status(
        &s.put("/api/source", &json!({ "text": "sphere(3.0)\n", "version": v1 })),
        409,
        "changed since version",
    );
    assert_eq!(std::fs::read_to_string(&file).unwrap(), "sphere(2.0)\n");
    let saved = s.put("/api/source", &json!({ "text": "sphere(3.0)\n", "version": v2 }));
    assert_eq!(saved.status, 200, "{}", saved.text());
    assert_eq!(std::fs::read_to_string(&file).unwrap(), "sphere(3.0)\n");
    let v3 = saved.json()["version"].as_u64().unwrap();
    assert!(v3 > v2);
    std::thread::sleep(Duration::from_millis(600));
    assert_eq!(s.get("/api/source").json()["version"], v3, "our own save is not a change on disk");
    // saving what the file holds writes nothing and keeps the version, even from
    // an old one (no edit can be lost), so another tab's version stays current
    let before = std::fs::metadata(&file).unwrap().modified().unwrap();
    for from in [v3, v1] {
        let same = s.put("/api/source", &json!({ "text": "sphere(3.0)\n", "version": from }));
        assert_eq!((same.status, same.json()["version"].as_u64()), (200, Some(v3)), "{}", same.text());
    }
    assert_eq!(std::fs::metadata(&file).unwrap().modified().unwrap(), before);
    // only that file was touched: no temporary files left, the sibling untouched
    let mut names: Vec<String> =
        std::fs::read_dir(&dir).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
    names.sort();
    assert_eq!(names, ["other.rhai", "scene.rhai"]);
    assert_eq!(std::fs::read_to_string(&other).unwrap(), "// not served\n");
    // bad requests
    assert_status(&s.get("/api/source?wait=soon"), 400, "wait must be a version number");
    assert_status(&s.get("/api/source?wait=1&wait=2"), 400, "wait is given twice");
    assert_status(&s.get("/api/source?path=/etc/passwd"), 400, "unknown query parameter");
    assert_status(&s.put("/api/source", &json!({ "text": "x" })), 400, "missing field `version`");
    let huge = "x".repeat(210 * 1024);
    assert_status(&s.put("/api/source", &json!({ "text": huge, "version": v3 })), 422, "over the limit");
    // a file deleted on disk is reported, not fatal
    std::fs::remove_file(&file).unwrap();
    let gone = s.get(&format!("/api/source?wait={v3}")).json();
    assert!(gone["text"].is_null() && gone["error"].as_str().unwrap().contains("cannot read"), "{gone}");
    drop(s);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn the_command_line() {
    let dir = temp_dir("cli");
    let txt = dir.join("notes.txt");
    std::fs::write(&txt, "hello").unwrap();
    let run = |args: &[&str]| Command::new(env!("CARGO_BIN_EXE_sdfray")).arg("serve").args(args).output().unwrap();
    let o = run(&[txt.to_str().unwrap(), "--port", "0"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("serves scene scripts (.rhai) only"));
    let o = run(&["no-such-scene", "--port", "0"]);
    assert!(String::from_utf8_lossy(&o.stderr).contains("no such scene file or standard scene"));
    // a new scene file is started with a small scene that renders, and served
    let new = dir.join("new.rhai");
    let s = Server::start(&[new.to_str().unwrap()]);
    let text = std::fs::read_to_string(&new).unwrap();
    assert!(text.starts_with("// a new scene") && text.contains("scene(ball | floor)"), "{text}");
    let src = s.get("/api/source").json();
    assert_eq!((src["name"].as_str(), src["text"].as_str()), (Some("new.rhai"), Some(text.as_str())));
    assert_eq!(s.get("/api/info").json()["served"]["kind"], "scene");
    let err = std::fs::read_to_string(&s.stderr).unwrap();
    assert!(err.contains("new.rhai: a new scene file, started with a sphere on a floor"), "{err}");
    drop(s);
    // (nothing else was left beside it)
    let mut names: Vec<String> =
        std::fs::read_dir(&dir).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
    names.sort();
    assert_eq!(names, ["new.rhai", "notes.txt"]);
    // but not in a directory that does not exist
    let o = run(&[dir.join("no/such/dir.rhai").to_str().unwrap(), "--port", "0"]);
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    assert!(
        err.contains("no such scene file, and ") && err.contains("no/such does not exist to start one in"),
        "{o:?}"
    );
    // nor below a file
    let o = run(&[dir.join("notes.txt/dir.rhai").to_str().unwrap(), "--port", "0"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("notes.txt is not a directory to start one in"), "{o:?}");
    // nor through a link that leads to no file
    #[cfg(unix)]
    {
        let dangling = dir.join("dangling.rhai");
        std::os::unix::fs::symlink(dir.join("elsewhere/gone.rhai"), &dangling).unwrap();
        let o = run(&[dangling.to_str().unwrap(), "--port", "0"]);
        assert_eq!(o.status.code(), Some(2));
        let err = String::from_utf8_lossy(&o.stderr).into_owned();
        assert!(err.contains("dangling.rhai: a link to ") && err.contains("that leads to no file"), "{err}");
        assert!(!err.contains("a new scene file"), "{err}");
        std::fs::remove_file(&dangling).unwrap();
    }
    // a standard scene by name opens the 3D panel with it
    let s = Server::start(&["columns"]);
    assert_eq!(s.get("/api/info").json()["start_scene"], "columns");
    // another address only with --host, and then with a warning
    // (the warning is written before the URL that `start` waits for)
    let s = Server::start(&["--host", "0.0.0.0"]);
    let err = std::fs::read_to_string(&s.stderr).unwrap();
    assert!(err.contains("warning: listening on 0.0.0.0"), "{err}");
    let quiet = Server::start(&[]);
    assert_eq!(std::fs::read_to_string(&quiet.stderr).unwrap(), "");
    // --limit bounds every script the explorer runs, as the hint in its errors says
    let looping = "let r = 0.0;\nfor i in 0..2000 { r += 0.0001; }\nsphere(1.0 + r)";
    let body = json!({ "script": looping, "width": 8, "height": 8 });
    let tight = Server::start(&["--limit", "operations=500"]);
    let r = tight.post("/api/render", &body);
    assert_status(&r, 422, "raise the operations limit with --limit operations=N");
    assert_eq!((r.json()["kind"].as_str(), r.json()["limit"].as_str()), (Some("limit"), Some("operations")));
    assert_eq!(quiet.post("/api/render", &body).status, 200);
    // the deepest recursion the limits allow runs on the explorer's threads
    let deep = Server::start(&["--limit", "call_levels=1000"]);
    let script = "fn f(n) { if n == 0 { 1.0 } else { f(n - 1) } }\nsphere(f(990))";
    let r = deep.post("/api/render", &json!({ "script": script, "width": 8, "height": 8 }));
    assert_eq!(r.status, 200, "{}", r.error());
    assert_eq!(deep.get("/api/info").status, 200);
    let o = run(&["--limit", "nope=1", "--port", "0"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("unknown limit"));
    // depths that cannot fit the stack together are refused at the start, not
    // at every script
    let o = run(&["--limit", "call_levels=1000", "--limit", "expr_depth=1000", "--port", "0"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("call_levels 1000 with expr_depth 1000 could nest deeper"));
    std::fs::remove_dir_all(&dir).unwrap();
}

// ---- the load test ------------------------------------------------------------------------------------

#[test]
fn load_test_trace_endpoint_and_first_frame() {
    const CONNECTIONS: usize = 4;
    const REQUESTS: usize = 2500; // per connection (a fixed count: nothing here is timed against a limit)
    let s = Server::start(&[]);
    let port = s.port;
    // a drag: the circle moves a little with every request
    let start = Instant::now();
    let workers: Vec<_> = (0..CONNECTIONS)
        .map(|w| {
            std::thread::spawn(move || {
                let mut conn = Conn::open(port);
                let (mut lat, mut errors) = (Vec::with_capacity(REQUESTS), 0usize);
                for i in 0..REQUESTS {
                    let x = 0.8 + 0.3 * ((i + 97 * w) as f32 * 0.05).sin();
                    let mut req = stepping_request();
                    req["scene"]["circles"][0]["center"] = json!([x, 0.1 * (i % 7) as f32]);
                    let body = req.to_string();
                    let t = Instant::now();
                    match conn.post("/api/trace", body.as_bytes()) {
                        Some((200, b)) if b.starts_with(b"{\"lipschitz\"") => lat.push(t.elapsed()),
                        _ => {
                            errors += 1;
                            conn = Conn::open(port);
                        }
                    }
                }
                (lat, errors)
            })
        })
        .collect();
    let mut lat = Vec::new();
    let mut errors = 0;
    for w in workers {
        let (l, e) = w.join().unwrap();
        lat.extend(l);
        errors += e;
    }
    let wall = start.elapsed();
    lat.sort();
    let pct = |p: f64| lat[((lat.len() as f64 * p) as usize).min(lat.len() - 1)].as_secs_f64() * 1e3;
    let rps = lat.len() as f64 / wall.as_secs_f64();
    println!(
        "explorer load: POST /api/trace, {} requests over {CONNECTIONS} keep-alive connections in {:.2} s: \
         {rps:.0} req/s, p50 {:.3} ms, p99 {:.3} ms, max {:.3} ms, {errors} errors",
        lat.len(),
        wall.as_secs_f64(),
        pct(0.50),
        pct(0.99),
        pct(1.0),
    );
    assert_eq!((errors, lat.len()), (0, CONNECTIONS * REQUESTS));
    // the first 3D frame at 320×180 (script, compile, render, encode; a fresh server)
    for scene in ["sphere", "showcase"] {
        let fresh = Server::start(&[]);
        // the page's quick frame: what a user sees first
        let body = json!({ "script": starter(scene), "width": 320, "height": 180, "preview": true });
        let t = Instant::now();
        let r = fresh.post("/api/render", &body);
        let ms = t.elapsed().as_secs_f64() * 1e3;
        assert_eq!(r.status, 200);
        let st = stats(&r);
        println!(
            "explorer first frame: {scene} 320x180, {ms:.1} ms round trip ({:.1} ms rendering, {:.1} ms in the server)",
            st["render_ms"].as_f64().unwrap(),
            st["total_ms"].as_f64().unwrap()
        );
        // the refined frame at the same size (the scene's spp, interval pruning on)
        let t = Instant::now();
        let r = fresh.post("/api/render", &json!({ "script": starter(scene), "width": 320, "height": 180 }));
        let ms = t.elapsed().as_secs_f64() * 1e3;
        assert_eq!(r.status, 200);
        println!(
            "explorer full frame: {scene} 320x180, {ms:.1} ms round trip ({:.1} ms rendering)",
            stats(&r)["render_ms"].as_f64().unwrap()
        );
    }
}
