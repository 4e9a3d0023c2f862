//! `heft serve`'s API against a running server (in-process, on a free
//! port, spoken to over TCP): every endpoint, every error path answering a
//! 4xx with a message, and 50 sessions designing at once, each getting the
//! design a cold run gives for its own target.

#![allow(clippy::unwrap_used, clippy::expect_used)] // tests fail loudly

use crate::common;

use heft::serve::client::{self, Answer};
use heft::serve::{ServeOptions, Server};
use serde_json::{json, Value};
use std::net::SocketAddr;

trait Json {
    fn json(&self) -> Value;
    fn error(&self) -> String;
}

impl Json for Answer {
    fn json(&self) -> Value {
        serde_json::from_slice(&self.body)
            .unwrap_or_else(|e| panic!("{e}: {}", String::from_utf8_lossy(&self.body)))
    }
    fn error(&self) -> String {
        self.json()["error"].as_str().unwrap_or("").to_string()
    }
}

fn call(addr: SocketAddr, method: &str, path: &str, body: &[u8], extra: &str) -> Answer {
    client::call(addr, method, path, body, extra).unwrap()
}

fn get(addr: SocketAddr, path: &str) -> Answer {
    call(addr, "GET", path, b"", "")
}

fn post(addr: SocketAddr, path: &str, body: &Value) -> Answer {
    call(addr, "POST", path, body.to_string().as_bytes(), "")
}

/// A server of `options` on a free port, running; its address.
pub(crate) fn start(options: ServeOptions) -> SocketAddr {
    let server = Server::bind(ServeOptions {
        addr: "127.0.0.1:0".parse().unwrap(),
        ..options
    })
    .unwrap();
    let addr = server.addr();
    std::thread::spawn(move || server.run());
    addr
}

/// A new session of the server at `addr`; its id.
pub(crate) fn session(addr: SocketAddr) -> String {
    let a = call(addr, "POST", "/api/sessions", b"", "");
    assert_eq!(a.status, 201);
    a.json()["session"].as_str().unwrap().to_string()
}

fn size(l: f64, w: f64) -> Value {
    json!({"size": {"length_mm": l, "width_mm": w}})
}

#[test]
fn every_endpoint_answers() {
    let addr = start(ServeOptions::default());
    let page = get(addr, "/");
    assert_eq!(page.status, 200);
    assert!(String::from_utf8_lossy(&page.body).contains("heft designer"));
    assert!(
        get(addr, "/vendor/three-0.170.0/three.module.min.js")
            .body
            .len()
            > 100_000
    );

    let cat = get(addr, "/api/catalog").json();
    assert!(cat["templates"]
        .as_array()
        .unwrap()
        .iter()
        .any(|t| t["name"] == "sword"));
    assert!(cat["outlines"]
        .as_array()
        .unwrap()
        .iter()
        .any(|t| t["name"] == "paper-frame"));

    let id = session(addr);
    let base = format!("/api/sessions/{id}");
    // A size target, then a change of target: the session is re-used.
    let first = post(
        addr,
        &format!("{base}/design"),
        &json!({"seq": 1, "target": size(300.0, 160.0)}),
    );
    assert_eq!(first.status, 200, "{}", first.error());
    let first = first.json();
    assert_eq!(first["session_reused"], false);
    let p = &first["summary"]["predicted_mm"];
    assert!(
        (p["length_mm"].as_f64().unwrap() - 300.0).abs() < 1.0,
        "{p}"
    );
    assert!(first["preview_svg"]
        .as_str()
        .unwrap()
        .contains("id=\"predicted\""));
    let second = post(
        addr,
        &format!("{base}/design"),
        &json!({"seq": 2, "target": size(310.0, 165.0)}),
    )
    .json();
    assert_eq!(second["session_reused"], true);
    // A superseded request.
    let stale = post(
        addr,
        &format!("{base}/design"),
        &json!({"seq": 1, "target": size(300.0, 160.0)}),
    );
    assert_eq!(stale.status, 409);
    assert_eq!(stale.json()["stale"], true);

    // A template in a bound: the bound and the target's outline are drawn.
    let t = post(
        addr,
        &format!("{base}/design"),
        &json!({"target": {"template": "sword"}, "bound_mm": [-60, 60, -60, 300]}),
    );
    assert_eq!(t.status, 200, "{}", t.error());
    let svg = t.json()["preview_svg"].as_str().unwrap().to_string();
    assert!(svg.contains("id=\"bound\"") && svg.contains("id=\"target-outline\""));

    // An uploaded model with its handle part.
    let obj = std::fs::read(common::fixture("models/sword.obj")).unwrap();
    let up = call(
        addr,
        "POST",
        &format!("{base}/uploads?name=sword.obj"),
        &obj,
        "",
    );
    assert_eq!(up.status, 200, "{}", up.error());
    let up = up.json();
    assert_eq!(up["parts"], json!(["Blade", "Grip", "Guard"]));
    assert!(up["mesh"]["triangles"].as_array().unwrap().len() >= 3);
    let m = post(
        addr,
        &format!("{base}/design"),
        &json!({"target": {"upload": {"id": up["id"], "handle_node": "Grip"}}, "bound_mm": [-100, 100, -60, 200]}),
    );
    assert_eq!(m.status, 200, "{}", m.error());
    assert!(m.json()["frame"]["axes"].is_array());

    // The checks and every file of the current design.
    let c = call(addr, "POST", &format!("{base}/check"), b"", "").json();
    assert!(c["checks"].as_array().unwrap().len() >= 5, "{c}");
    assert!(c["table"].as_str().unwrap().contains("margin"));
    let mini = post(
        addr,
        &format!("{base}/check"),
        &json!({"printer": "prusa-mini"}),
    );
    assert_eq!(mini.status, 200, "{}", mini.error());
    assert!(mini.json()["table"]
        .as_str()
        .unwrap()
        .contains("prusa-mini bed"));
    let unknown = post(
        addr,
        &format!("{base}/check"),
        &json!({"printer": "prusa-mk9"}),
    );
    assert!(
        unknown.status == 400 || unknown.status == 422,
        "{}",
        unknown.status
    );
    assert!(unknown.error().contains("prusa-mk9"), "{}", unknown.error());
    for (what, name, magic) in [
        ("dxf", "controller.dxf", &b""[..]),
        ("svg", "controller.svg", b"<"),
        ("stl", "controller.stl", b""),
        ("3mf", "controller.3mf", b"PK"),
        ("pdf", "assembly.pdf", b"%PDF"),
        ("step", "controller.step", b"ISO-10303-21;"),
        ("zip", "heft-design.zip", b"PK"),
        ("preview.svg", "preview.svg", b"<"),
    ] {
        let f = get(addr, &format!("{base}/files/{what}"));
        assert_eq!(
            f.status,
            200,
            "{what}: {}",
            String::from_utf8_lossy(&f.body)
        );
        assert!(
            f.header("content-disposition").unwrap().contains(name),
            "{what}"
        );
        assert!(f.body.starts_with(magic), "{what}");
    }
    // design.json round trip: what is downloaded is read back as the design.
    let dj = get(addr, &format!("{base}/files/design.json"));
    assert_eq!(dj.status, 200);
    let back = call(addr, "POST", &format!("{base}/design.json"), &dj.body, "");
    assert_eq!(back.status, 200, "{}", back.error());
    assert_eq!(back.json()["summary"], m.json()["summary"]);

    // A perception model upload, then a design predicted by it.
    let prior = std::fs::read(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/templates/models/true-size-prior.json"
    ))
    .unwrap();
    let mu = call(
        addr,
        "POST",
        &format!("{base}/uploads?kind=model&name=mine.json"),
        &prior,
        "",
    );
    assert_eq!(mu.status, 200, "{}", mu.error());
    let mid = mu.json()["id"].as_str().unwrap().to_string();
    let d = post(
        addr,
        &format!("{base}/design"),
        &json!({"target": size(300.0, 160.0), "model": {"upload": mid}}),
    );
    assert_eq!(d.status, 200, "{}", d.error());
    assert_eq!(
        d.json()["design"]["request"]["model"]["source"],
        "mine.json"
    );

    // A press fit narrows the sockets; acrylic takes none.
    let press = post(
        addr,
        &format!("{base}/design"),
        &json!({"target": size(300.0, 160.0), "fit": "press"}),
    );
    assert_eq!(press.status, 200, "{}", press.error());
    let sockets = press.json()["design"]["cut"]["sockets"].clone();
    assert!(
        sockets
            .as_array()
            .unwrap()
            .iter()
            .all(|s| s["diameter_mm"].as_f64().unwrap() < 9.0),
        "{sockets}"
    );
    let acrylic = post(
        addr,
        &format!("{base}/design"),
        &json!({"target": size(300.0, 160.0), "fit": "press", "material": "acrylic-5"}),
    );
    assert!(
        acrylic.status == 400 || acrylic.status == 422,
        "{}",
        acrylic.status
    );
    assert!(acrylic.error().contains("fit"), "{}", acrylic.error());
    assert!(cat["printers"].as_array().unwrap().len() >= 4);

    let del = call(addr, "DELETE", &base, b"", "");
    assert_eq!(del.status, 204);
    assert_eq!(
        post(
            addr,
            &format!("{base}/design"),
            &json!({"target": size(300.0, 160.0)})
        )
        .status,
        404
    );
}

#[test]
fn every_error_is_a_4xx_with_a_message() {
    let addr = start(ServeOptions {
        max_body_bytes: 1 << 20,
        ..ServeOptions::default()
    });
    let id = session(addr);
    let base = format!("/api/sessions/{id}");
    let expect = |a: Answer, status: u16, words: &[&str]| {
        assert_eq!(a.status, status, "{}", String::from_utf8_lossy(&a.body));
        let e = a.error();
        for w in words {
            assert!(e.contains(w), "'{w}' not in: {e}");
        }
    };
    let design = format!("{base}/design");
    expect(
        call(addr, "POST", &design, b"{not json", ""),
        400,
        &["design body", "line 1"],
    );
    expect(
        post(addr, &design, &json!({"target": {"template": "swrd"}})),
        422,
        &["unknown", "swrd", "sword"],
    );
    expect(
        post(
            addr,
            &design,
            &json!({"target": size(300.0, 160.0), "colour": 1}),
        ),
        400,
        &["colour"],
    );
    expect(
        post(addr, &design, &json!({"target": size(-3.0, 160.0)})),
        400,
        &["target.size"],
    );
    expect(
        post(
            addr,
            &design,
            &json!({"target": {"template": "sword"}, "bound_mm": [60, -60, 0, 300]}),
        ),
        400,
        &["bound_mm"],
    );
    expect(
        post(
            addr,
            &design,
            &json!({"target": size(300.0, 160.0), "material": "gold"}),
        ),
        422,
        &["material", "gold"],
    );
    expect(
        post(
            addr,
            &design,
            &json!({"target": size(300.0, 160.0), "model": {"file": "../../etc/passwd"}}),
        ),
        422,
        &["without a folder of model files"],
    );
    expect(
        post(
            addr,
            &design,
            &json!({"target": {"upload": {"id": "u9", "handle_node": "Grip"}}}),
        ),
        422,
        &["upload", "u9"],
    );
    expect(
        post(
            addr,
            &design,
            &json!({"target": size(300.0, 160.0), "max_mass_g": 1}),
        ),
        422,
        &["infeasible"],
    );
    // Before any design: nothing to check or download.
    expect(
        call(addr, "POST", &format!("{base}/check"), b"", ""),
        400,
        &["no design yet"],
    );
    expect(
        get(addr, &format!("{base}/files/dxf")),
        400,
        &["no design yet"],
    );
    // Uploads: too large, malformed, a glTF naming a file, no name, bad units.
    let big = vec![b'v'; (1 << 20) + 10];
    expect(
        call(
            addr,
            "POST",
            &format!("{base}/uploads?name=big.obj"),
            &big,
            "",
        ),
        413,
        &["1048576"],
    );
    expect(
        call(
            addr,
            "POST",
            &format!("{base}/uploads?name=bad.obj"),
            b"v 0 0 0\nf 1 2 99\n",
            "",
        ),
        422,
        &["bad.obj"],
    );
    expect(
        call(
            addr,
            "POST",
            &format!("{base}/uploads?name=x.stl"),
            b"solid x\nfacet normal",
            "",
        ),
        422,
        &["x.stl"],
    );
    let gltf = json!({"asset": {"version": "2.0"}, "buffers": [{"uri": "/etc/passwd", "byteLength": 10}], "scenes": [{"nodes": []}]});
    expect(
        call(
            addr,
            "POST",
            &format!("{base}/uploads?name=a.gltf"),
            gltf.to_string().as_bytes(),
            "",
        ),
        422,
        &["a.gltf", "uploaded glTF"],
    );
    expect(
        call(addr, "POST", &format!("{base}/uploads"), b"v 0 0 0", ""),
        400,
        &["name"],
    );
    expect(
        call(
            addr,
            "POST",
            &format!("{base}/uploads?name=a.obj&units=inch"),
            b"v 0 0 0",
            "",
        ),
        400,
        &["units", "inch"],
    );
    expect(
        call(
            addr,
            "POST",
            &format!("{base}/uploads?name=a.step"),
            b"ISO-10303-21;",
            "",
        ),
        422,
        &["unknown model format"],
    );
    expect(
        call(
            addr,
            "POST",
            &format!("{base}/uploads?kind=model&name=m.json"),
            b"{\"format\": 3}",
            "",
        ),
        422,
        &["m.json"],
    );
    // A path in an upload's name names the file only.
    let obj = std::fs::read(common::fixture("models/sword.obj")).unwrap();
    let up = call(
        addr,
        "POST",
        &format!("{base}/uploads?name=..%2F..%2Fsword.obj"),
        &obj,
        "",
    );
    assert_eq!(up.status, 200);
    assert_eq!(up.json()["name"], "sword.obj");
    expect(
        post(
            addr,
            &design,
            &json!({"target": {"upload": {"id": up.json()["id"]}}}),
        ),
        400,
        &["handle"],
    );
    expect(
        post(
            addr,
            &design,
            &json!({"target": {"upload": {"id": up.json()["id"], "handle_node": "Hilt"}}, "bound_mm": [-99, 99, -60, 200]}),
        ),
        400,
        &["target.upload.handle_node", "Hilt", "Grip"],
    );
    // A bound that misses the handle is named by its field, not by a flag.
    expect(
        post(
            addr,
            &design,
            &json!({"target": {"upload": {"id": up.json()["id"], "handle_node": "Grip"}}, "bound_mm": [-99, 99, -40, 200]}),
        ),
        400,
        &["invalid bound_mm", "handle"],
    );
    // Unknown sessions, routes and assets; another site's page.
    expect(
        post(addr, "/api/sessions/nope/design", &json!({})),
        404,
        &["nope"],
    );
    expect(get(addr, "/api/teapot"), 404, &["/api/teapot"]);
    expect(get(addr, "/../../etc/passwd"), 404, &["no page"]);
    expect(
        call(
            addr,
            "POST",
            "/api/sessions",
            b"",
            "Origin: http://evil.example\r\n",
        ),
        403,
        &["evil.example"],
    );
    expect(
        get(addr, &format!("{base}/files/dxf?kerf_mm=abc")),
        400,
        &["kerf_mm"],
    );
    // A DNS-rebinding page: its name as the Host, its own origin.
    expect(
        call(
            addr,
            "POST",
            &design,
            json!({"target": size(300.0, 160.0)}).to_string().as_bytes(),
            &format!(
                "Host: evil.example:{port}\r\nOrigin: http://evil.example:{port}\r\n",
                port = addr.port()
            ),
        ),
        403,
        &["'evil.example'", "rebinding"],
    );
    // A body a form could post cross-site without asking: refused.
    expect(
        call(
            addr,
            "POST",
            &design,
            json!({"target": size(300.0, 160.0)}).to_string().as_bytes(),
            "Content-Type: text/plain\r\n",
        ),
        415,
        &["application/json", "text/plain"],
    );
    expect(
        call(
            addr,
            "POST",
            &format!("{base}/uploads?name=a.stl"),
            b"solid a\nendsolid a\n",
            "Content-Type: multipart/form-data; boundary=x\r\n",
        ),
        415,
        &["application/octet-stream"],
    );
    // A counter past JavaScript's exact integers would supersede every
    // later request of the session.
    expect(
        post(
            addr,
            &design,
            &json!({"target": size(300.0, 160.0), "seq": u64::MAX}),
        ),
        400,
        &["invalid seq", "9007199254740991"],
    );
    let a = post(
        addr,
        &design,
        &json!({"target": size(300.0, 160.0), "seq": 5}),
    );
    assert_eq!(a.status, 200, "{}", String::from_utf8_lossy(&a.body));
}

#[test]
fn fifty_sessions_at_once_get_their_own_designs() {
    let addr = start(ServeOptions::default());
    let targets: Vec<(f64, f64)> = (0..50)
        .map(|i| (240.0 + 2.0 * f64::from(i), 150.0 + f64::from(i % 7) * 5.0))
        .collect();
    let answers: Vec<Value> = std::thread::scope(|s| {
        let handles: Vec<_> = targets
            .iter()
            .map(|&(l, w)| {
                s.spawn(move || {
                    let id = session(addr);
                    let a = post(
                        addr,
                        &format!("/api/sessions/{id}/design"),
                        &json!({"target": size(l, w)}),
                    );
                    assert_eq!(a.status, 200, "{}", a.error());
                    a.json()
                })
            })
            .collect();
        handles.into_iter().map(|h| h.join().unwrap()).collect()
    });
    for (&(l, w), a) in targets.iter().zip(&answers) {
        let t = &a["summary"]["target_mm"];
        assert_eq!(
            (t["length_mm"].as_f64(), t["width_mm"].as_f64()),
            (Some(l), Some(w))
        );
        let cold = heft::app::design(&heft::app::DesignSpec::new(heft::app::TargetSpec::Size(
            heft::outline::ShapeSize {
                length_mm: l,
                width_mm: w,
            },
        )))
        .unwrap()
        .design;
        let mass = a["summary"]["mass_g"].as_f64().unwrap();
        assert!(
            (mass - cold.mass_properties.mass_g).abs() <= 0.5,
            "{l}x{w}: {mass} g served, {} cold",
            cold.mass_properties.mass_g
        );
        let p = &a["summary"]["predicted_mm"];
        assert!(
            (p["length_mm"].as_f64().unwrap() - cold.result.predicted.length_mm).abs() <= 0.1,
            "{l}x{w}"
        );
        assert!(
            (p["width_mm"].as_f64().unwrap() - cold.result.predicted.width_mm).abs() <= 0.1,
            "{l}x{w}"
        );
    }
}

/// The request that ends a drag (`explain`) analyses the swung plate and
/// keeps it strong: its design carries `result.structure`, and with
/// `stress_map` its preview draws the stress; a drag's request does neither.
#[test]
fn the_settled_request_analyses_the_plate_and_draws_its_stress() {
    let addr = start(ServeOptions::default());
    let id = session(addr);
    let url = format!("/api/sessions/{id}/design");
    let drag = post(addr, &url, &json!({"seq": 1, "target": size(640.0, 180.0)}));
    assert_eq!(drag.status, 200, "{}", drag.error());
    let drag = drag.json();
    assert!(drag["design"]["result"]["structure"].is_null());
    assert!(!drag["preview_svg"].as_str().unwrap().contains("stress-map"));
    let settled = post(
        addr,
        &url,
        &json!({"seq": 2, "target": size(640.0, 180.0), "explain": true, "stress_map": true}),
    );
    assert_eq!(settled.status, 200, "{}", settled.error());
    let settled = settled.json();
    let s = &settled["design"]["result"]["structure"];
    assert!(s["safety_factor"].as_f64().unwrap() >= 2.0, "{s}");
    assert!(settled["design"]["result"]["strengthening"].is_object());
    assert!(settled["preview_svg"]
        .as_str()
        .unwrap()
        .contains("id=\"stress-map\""));
}

/// An asymmetric design through the API: `symmetry` none and the target's
/// `offset_mm`; a mirrored request with an offset is a 400 naming it.
#[test]
fn an_asymmetric_design_is_asked_with_symmetry_none_and_an_offset() {
    let addr = start(ServeOptions::default());
    let id = session(addr);
    let url = format!("/api/sessions/{id}/design");
    let target = json!({"size": {"length_mm": 260.0, "width_mm": 180.0, "offset_mm": 25.0}});
    let a = post(
        addr,
        &url,
        &json!({"target": target, "outline": "side-frame", "symmetry": "none"}),
    );
    assert_eq!(a.status, 200, "{}", a.error());
    let d = &a.json()["design"];
    assert_eq!(d["request"]["target_offset_mm"], 25.0);
    assert_eq!(d["request"]["options"]["grid"]["symmetry"], "none");
    let o = d["result"]["predicted_offset_mm"].as_f64().unwrap();
    assert!((o - 25.0).abs() <= 1.0, "{o}");
    assert!(a.json()["preview_svg"]
        .as_str()
        .unwrap()
        .contains("id=\"target-offset\""));
    // The same session re-designs a new offset warm.
    let target = json!({"size": {"length_mm": 260.0, "width_mm": 180.0, "offset_mm": 20.0}});
    let b = post(
        addr,
        &url,
        &json!({"target": target, "outline": "side-frame", "symmetry": "none"}),
    );
    assert_eq!(b.status, 200, "{}", b.error());
    let o = b.json()["design"]["result"]["predicted_offset_mm"]
        .as_f64()
        .unwrap();
    assert!((o - 20.0).abs() <= 1.0, "{o}");
    let bad = post(addr, &url, &json!({"target": target}));
    assert_eq!(bad.status, 400);
    assert!(bad.error().contains("offset_mm"), "{}", bad.error());
}
