// The heft designer page: builds design requests from the controls, keeps
// one request in flight (a newer one waits and replaces any older waiting
// one), shows the server's drawing (preview.svg, rendered by heft) and
// lets the bound (or, for a size target, the target rectangle) be dragged.
// Drawing coordinates: SVG x = handle-frame x, SVG y = -(handle-frame y), mm.

const $ = (id) => document.getElementById(id);
const EXPLICIT = "\u0000explicit"; // the handle-part choice "given by a point and axes"
const state = { session: null, seq: 0, inFlight: false, pending: null, upload: null, stale: false,
                drag: null, last: null, shown: 0, view3d: null };
window.heftState = state; // read by the browser test

function setStatus(text) { $("status").textContent = text; }
// The banner keeps its place when empty, so the drawing below never moves.
function showError(text) {
  const e = $("error");
  if (text) { e.textContent = text; e.classList.add("shown"); } else { e.textContent = ""; e.classList.remove("shown"); }
}

async function api(method, path, body, raw) {
  const init = { method, headers: {} };
  if (body !== undefined) {
    if (raw) { init.body = body; init.headers["Content-Type"] = "application/octet-stream"; }
    else { init.body = JSON.stringify(body); init.headers["Content-Type"] = "application/json"; }
  }
  const r = await fetch(path, init);
  let j = null;
  try { j = await r.json(); } catch (_) { j = { error: `HTTP ${r.status}` }; }
  return { status: r.status, ok: r.ok, body: j };
}

function mode() { return document.querySelector("input[name=mode]:checked").value; }
function num(id) { const v = parseFloat($(id).value); return Number.isFinite(v) ? v : null; }

function option(select, value, text) {
  const o = document.createElement("option"); o.value = value; o.textContent = text || value;
  select.appendChild(o); return o;
}

function bound() {
  const b = ["bx0", "bx1", "by0", "by1"].map(num);
  return b.every((v) => v !== null) ? b : null;
}

function setBound(b) { ["bx0", "bx1", "by0", "by1"].forEach((id, i) => { $(id).value = Math.round(b[i]); }); }

function modelChoice() {
  const v = $("model").value;
  if (v === "prior") return "prior";
  if (v.startsWith("file:")) return { file: v.slice(5) };
  return { upload: v.slice(7) };
}

function designBody(explain) {
  const m = mode();
  const body = { material: $("material").value, weight: $("weight").value, fit: $("fit").value,
                 rounding: $("rounding").value, model: modelChoice(), explain,
                 stress_map: explain && $("stress-map").checked };
  const mass = num("max-mass"); if (mass !== null) body.max_mass_g = mass;
  const asymmetric = $("asymmetric").checked;
  if (asymmetric) body.symmetry = "none";
  if (m === "size") {
    body.target = { size: { length_mm: num("length"), width_mm: num("width") } };
    if (asymmetric) body.target.size.offset_mm = num("offset") ?? 0;
    body.outline = $("outline").value;
  } else if (m === "template") {
    body.target = { template: $("template").value };
    body.bound_mm = bound();
  } else {
    if (!state.upload) return null;
    if ($("handle-node").value === "") return null;
    if ($("handle-node").value === EXPLICIT) {
      const three = (id) => $(id).value.split(",").map(Number);
      body.target = { upload: { id: state.upload.id,
        handle: { point: three("h-point"), axis: three("h-axis"), normal: three("h-normal") } } };
    } else {
      body.target = { upload: { id: state.upload.id, handle_node: $("handle-node").value } };
    }
    body.bound_mm = bound();
    if ($("units").value) body.units = $("units").value;
  }
  return body;
}

// The page's own fields checked before anything is sent: a message in the
// field's words beside the field (its label and the range its input and
// slider share), never a server's complaint about a JSON body.
function fieldLabel(input) {
  const l = input.closest("label");
  return l ? l.childNodes[0].textContent.trim() : input.id;
}

function fieldProblems() {
  const m = mode();
  const ids = ["max-mass"];
  if (m === "size") ids.push("length", "width");
  const out = [];
  for (const id of ids) {
    const input = $(id), v = num(id);
    const lo = input.min === "" ? -Infinity : +input.min, hi = input.max === "" ? Infinity : +input.max;
    if (v === null) out.push([id, `${fieldLabel(input)} is empty: give a number${Number.isFinite(hi) ? ` from ${lo} to ${hi}` : ""}`]);
    else if (v < lo || v > hi) out.push([id, `${fieldLabel(input)} ${v} is outside ${lo} to ${hi}`]);
  }
  if (m !== "size") {
    const b = ["bx0", "bx1", "by0", "by1"].map(num);
    if (b.some((v) => v === null) && b.some((v) => v !== null)) {
      out.push(["bx0", "the bound needs all four values (x min, x max, y min, y max), or none for the default"]);
    } else if (b.every((v) => v !== null) && (b[0] >= b[1] || b[2] >= b[3])) {
      out.push(["bx0", "the bound's x min must be below x max and y min below y max"]);
    }
  }
  return out;
}

function showFieldProblems(problems) {
  document.querySelectorAll(".field-error").forEach((e) => e.remove());
  document.querySelectorAll("input.bad").forEach((e) => e.classList.remove("bad"));
  for (const [id, text] of problems) {
    const input = $(id); input.classList.add("bad");
    const note = document.createElement("span"); note.className = "field-error"; note.textContent = text;
    (input.closest("label") || input).insertAdjacentElement("afterend", note);
  }
}

// One request in flight; the newest waiting one replaces older waiting ones.
function requestDesign(explain) {
  const problems = fieldProblems();
  showFieldProblems(problems);
  if (problems.length) { state.replaying = false; setStatus("fix the marked field"); return; }
  const body = designBody(!!explain);
  if (!body) return;
  state.pending = body;
  pump();
}

async function pump() {
  if (state.inFlight || !state.pending || !state.session) return;
  const body = state.pending; state.pending = null; state.inFlight = true;
  body.seq = ++state.seq;
  setStatus("designing…");
  // A settled request (not a drag's) may take a while: the drawing says so.
  if (body.explain) $("drawing").classList.add("busy");
  const t0 = performance.now();
  try {
    const r = await api("POST", `/api/sessions/${state.session}/design`, body);
    if (r.status === 409) { /* superseded by a newer request */ }
    else if (r.status === 404 && r.body.session_gone) {
      // The server restarted (or dropped the session): a new session gets
      // the page's state again, and the change is sent anew.
      state.inFlight = false;
      if (await reopen()) { setStatus("the server was restarted: reconnected"); requestDesign(body.explain); }
      else markStale("the server no longer holds this page's session and it could not be reopened: reload the page");
      return;
    }
    else if (!r.ok) { state.replaying = false; markStale(r.body.error); setStatus("the last change failed"); }
    else { showError(null); showDesign(r.body, body.explain); setStatus(`designed in ${(performance.now() - t0).toFixed(0)} ms (server ${r.body.timings_ms.total.toFixed(0)} ms${r.body.session_reused ? ", warm" : ""})`); }
  } catch (e) { showError(`no answer from heft serve: ${e}`); setStatus("offline"); }
  state.inFlight = false;
  if (!state.pending) $("drawing").classList.remove("busy");
  pump();
}

// After a change that failed, the drawing, numbers and report are those of
// the last design that worked: they are greyed and labelled, and the checks
// and downloads, which would serve that design, are off until the inputs
// design again.
function markStale(error) {
  showError(`${error}\nShown: the last design that worked, not these inputs; checks and downloads are off until they design.`);
  if (!state.last) return;
  state.stale = true;
  for (const id of ["drawing", "summary", "report"]) $(id).classList.add("stale");
  $("check").disabled = true;
  $("checks").hidden = true;
  showDownloads();
}

function fmtSize(s) { return s ? `${s.length_mm.toFixed(1)} × ${s.width_mm.toFixed(1)} mm` : "–"; }

function showDesign(r, settled) {
  state.last = r;
  state.shown += 1;
  state.stale = false;
  for (const id of ["drawing", "summary", "report"]) $(id).classList.remove("stale");
  $("check").disabled = false;
  $("drawing").innerHTML = r.preview_svg;
  // While an edge is dragged the view keeps the scale and origin it had
  // when the drag began, so a pixel stays the same millimetres; the answer
  // after the drag refits it.
  const svg = $("drawing").querySelector("svg");
  if (state.drag && svg) {
    for (const [k, v] of Object.entries(state.drag.frame)) if (v !== null) svg.setAttribute(k, v);
  }
  if (svg) layoutDrawing(svg);
  const s = r.summary;
  $("predicted").textContent = fmtSize(s.predicted_mm);
  $("target-size").textContent = fmtSize(s.target_mm);
  $("mass").textContent = `${s.mass_g.toFixed(1)} g`;
  $("cost").textContent = s.cost === null || s.cost === undefined ? "–" : s.cost.toFixed(3);
  $("balls").textContent = s.balls; $("carvings").textContent = s.carvings;
  const reach = $("reach");
  reach.textContent = s.reachable ? "reachable" : "NOT reachable (see the report)";
  reach.className = s.reachable ? "yes" : "no";
  $("report").textContent = r.report + (r.warnings && r.warnings.length ? "\nwarnings:\n" + r.warnings.join("\n") : "");
  if (r.design && r.design.request && r.design.request.target_source && r.design.request.target_source.bound_mm
      && mode() !== "size" && !state.drag) {
    setBound(r.design.request.target_source.bound_mm);
  }
  if (r.frame && state.view3d) state.view3d.showFrame(r.frame);
  $("checks").hidden = true;
  showDownloads();
  // A drag's re-designs are not steps of the history; the one it ends with is.
  if (settled) remember(r);
}

// ---- the drawing on screen ----

const SVGNS = "http://www.w3.org/2000/svg";
// The least size of text drawn on the page, px (the preview file's text is
// 3.5 mm, for print at 1:1).
const TEXT_PX = 12;

// The preview is drawn for print (1 unit = 1 mm); on the page its chart, key
// and captions move beside the drawing at a readable size, the labels the
// summary already gives leave the drawing, the view fits what is left (kept
// while an edge is dragged), and the remaining text is scaled to TEXT_PX.
function layoutDrawing(svg) {
  for (const id of ["reach-chart", "key", "caption-lines"]) $(id).innerHTML = "";
  const chart = svg.querySelector("#reachable-region");
  if (chart) {
    const bb = chart.getBBox(), pad = 2, k = TEXT_PX / 3.5;
    const c = document.createElementNS(SVGNS, "svg");
    c.setAttribute("viewBox", `${bb.x - pad} ${bb.y - pad} ${bb.width + 2 * pad} ${bb.height + 2 * pad}`);
    c.setAttribute("width", ((bb.width + 2 * pad) * k).toFixed(0));
    c.setAttribute("height", ((bb.height + 2 * pad) * k).toFixed(0));
    c.appendChild(chart);
    $("reach-chart").appendChild(c);
  }
  const legend = svg.querySelector("#legend");
  if (legend) {
    for (const r of legend.querySelectorAll("rect")) {
      const t = r.nextElementSibling;
      if (!t || t.tagName !== "text") continue;
      const li = document.createElement("li");
      const sw = document.createElementNS(SVGNS, "svg");
      sw.setAttribute("viewBox", "-0.8 -0.8 6.6 4.6"); sw.setAttribute("width", "22"); sw.setAttribute("height", "15");
      const swatch = r.cloneNode();
      swatch.setAttribute("x", "0"); swatch.setAttribute("y", "0");
      sw.appendChild(swatch);
      li.append(sw, t.textContent);
      $("key").appendChild(li);
    }
    const dot = document.createElement("li");
    dot.textContent = "● the handle centre, where sizes are measured from";
    $("key").appendChild(dot);
    legend.remove();
  }
  const captions = svg.querySelector("#captions");
  if (captions) {
    for (const t of captions.querySelectorAll("text")) {
      const p = document.createElement("p"); p.textContent = t.textContent; $("caption-lines").appendChild(p);
    }
    captions.remove();
  }
  for (const id of ["target-label", "predicted-label"]) { const e = svg.querySelector(`#${id}`); if (e) e.remove(); }
  svg.removeAttribute("width"); svg.removeAttribute("height");
  // Twice: the labels' size depends on the scale, the view on the labels.
  for (let pass = 0; pass < 2; pass++) {
    if (!state.drag) {
      const bb = svg.getBBox(), m = 0.04 * Math.max(bb.width, bb.height);
      svg.setAttribute("viewBox", `${bb.x - m} ${bb.y - m} ${bb.width + 2 * m} ${bb.height + 2 * m}`);
    }
    const px = svg.getScreenCTM().a;
    for (const t of svg.querySelectorAll("text")) t.setAttribute("font-size", (TEXT_PX / px).toFixed(2));
  }
}

function showDownloads() {
  const d = $("downloads"); d.innerHTML = "";
  if (!state.session || !state.last) return;
  if (state.stale) {
    const note = document.createElement("span"); note.id = "downloads-off"; note.className = "hint";
    note.textContent = "no files: the last change failed (the drawing is of an earlier design)";
    d.appendChild(note);
    return;
  }
  const kerf = num("kerf") || 0;
  for (const f of ["dxf", "svg", "stl", "3mf", "pdf", "step", "design.json", "zip"]) {
    const a = document.createElement("a");
    a.id = `download-${f.replace(".", "-")}`;
    a.href = `/api/sessions/${state.session}/files/${f}?kerf_mm=${kerf}`;
    a.textContent = f === "zip" ? "all (zip)" : f;
    a.setAttribute("download", "");
    d.appendChild(a);
  }
}

// ---- dragging the bound (template, model) or the target (size) ----

function svgPoint(svg, ev) {
  const p = svg.createSVGPoint(); p.x = ev.clientX; p.y = ev.clientY;
  return p.matrixTransform(svg.getScreenCTM().inverse());
}

function rectOf(el) {
  const x = +el.getAttribute("x"), y = +el.getAttribute("y");
  const w = +el.getAttribute("width"), h = +el.getAttribute("height");
  return { x0: x, x1: x + w, y0: y, y1: y + h }; // SVG coordinates
}

// The draggable edge under the pointer, if any (within 10 px).
function edgeAt(ev) {
  const svg = $("drawing").querySelector("svg");
  if (!svg) return null;
  const el = svg.querySelector(mode() === "size" ? "#target" : "#bound");
  if (!el) return null;
  const p = svgPoint(svg, ev), r = rectOf(el);
  const tol = 10 / svg.getScreenCTM().a; // 10 px in mm
  // An asymmetric size target's offset line, dragged sideways.
  const line = mode() === "size" && $("asymmetric").checked && svg.querySelector("#target-offset");
  if (line) {
    const b = line.getBBox(); // a vertical line: its x and its extent
    if (Math.abs(p.x - (b.x + b.width / 2)) < tol / 2 && p.y > b.y && p.y < b.y + b.height) return "offset";
  }
  const inY = p.y > r.y0 - tol && p.y < r.y1 + tol, inX = p.x > r.x0 - tol && p.x < r.x1 + tol;
  let edge = null;
  if (inY && Math.abs(p.x - r.x0) < tol) edge = "left";
  else if (inY && Math.abs(p.x - r.x1) < tol) edge = "right";
  else if (inX && Math.abs(p.y - r.y0) < tol) edge = "top";
  else if (inX && Math.abs(p.y - r.y1) < tol) edge = "bottom";
  // A size target's bottom edge is the handle's end: not draggable.
  if (mode() === "size" && edge === "bottom") edge = null;
  return edge;
}

$("drawing").addEventListener("pointerdown", (ev) => {
  const svg = $("drawing").querySelector("svg");
  const edge = edgeAt(ev);
  if (!edge) return;
  const frame = {};
  for (const k of ["viewBox", "width", "height"]) frame[k] = svg.getAttribute(k);
  // The edge follows the pointer's movement from where it was grabbed (not
  // the pointer itself): a grab a few pixels off the edge does not jump it.
  const p0 = svgPoint(svg, ev);
  state.drag = { edge, frame, x0: p0.x, y0: -p0.y, length: num("length"), width: num("width"), offset: num("offset"), bound: bound() };
  $("drawing").setPointerCapture(ev.pointerId);
  ev.preventDefault();
});

$("drawing").addEventListener("pointermove", (ev) => {
  if (!state.drag) {
    // The cue: a resize cursor over a draggable edge.
    const edge = edgeAt(ev);
    $("drawing").style.cursor = ["left", "right", "offset"].includes(edge) ? "ew-resize" : edge ? "ns-resize" : "";
    return;
  }
  const svg = $("drawing").querySelector("svg");
  if (!svg) return;
  const p = svgPoint(svg, ev);
  const d = state.drag, e = d.edge;
  const dx = p.x - d.x0, dy = -p.y - d.y0; // handle frame, mm
  if (mode() === "size") {
    const clamp = (id, v) => Math.min(+$(id).max, Math.max(+$(id).min, v));
    if ((e === "left" || e === "right") && d.width !== null) {
      const w = clamp("width", d.width + 2 * (e === "right" ? dx : -dx));
      $("width").value = w.toFixed(0); $("width-range").value = w;
    } else if (e === "offset" && d.offset !== null) {
      $("offset").value = clamp("offset", d.offset + dx).toFixed(0);
    } else if (e === "top" && d.length !== null) {
      const l = clamp("length", d.length + dy);
      $("length").value = l.toFixed(0); $("length-range").value = l;
    } else return;
  } else {
    if (!d.bound) return;
    const b = [...d.bound];
    if (e === "left") b[0] = Math.min(b[0] + dx, b[1] - 5);
    if (e === "right") b[1] = Math.max(b[1] + dx, b[0] + 5);
    if (e === "bottom") b[2] = Math.min(b[2] + dy, b[3] - 5);
    if (e === "top") b[3] = Math.max(b[3] + dy, b[2] + 5);
    setBound(b);
    const el = svg.querySelector("#bound");
    if (el) { el.setAttribute("x", b[0]); el.setAttribute("width", b[1] - b[0]); el.setAttribute("y", -b[3]); el.setAttribute("height", b[3] - b[2]); }
  }
  requestDesign(false);
});

function endDrag(ev) {
  if (!state.drag) return;
  state.drag = null;
  try { $("drawing").releasePointerCapture(ev.pointerId); } catch (_) { /* released */ }
  requestDesign(true);
}
$("drawing").addEventListener("pointerup", endDrag);
$("drawing").addEventListener("pointercancel", endDrag);

// ---- uploads ----

async function uploadModel(file, replay) {
  if (!file) return;
  setStatus(`reading ${file.name}…`);
  const units = $("units").value;
  const q = `name=${encodeURIComponent(file.name)}&kind=target${units ? "&units=" + units : ""}`;
  const r = await api("POST", `/api/sessions/${state.session}/uploads?${q}`, await file.arrayBuffer(), true);
  if (!r.ok) {
    // The previous model is gone: its parts, 3D view and design no longer
    // match what the page was given.
    state.upload = null;
    $("handle-node").innerHTML = ""; $("model-info").textContent = "";
    $("view3d").hidden = true;
    markStale(r.body.error); setStatus(`${file.name} was not read`); return;
  }
  showError(null);
  state.upload = r.body;
  const sel = $("handle-node"); sel.innerHTML = "";
  option(sel, "", "(pick the handle part)");
  for (const p of r.body.parts) option(sel, p);
  option(sel, EXPLICIT, "(a point and axes, below)");
  // The server's guess (a part named like a handle, else the most elongated
  // part a hand can hold, else a WebXR grip frame), shown for the user to
  // confirm; none: they pick.
  const guess = r.body.handle_guess;
  if (guess && guess.point_mm) {
    sel.value = EXPLICIT;
    $("h-point").value = guess.point_mm.join(",");
    $("h-axis").value = guess.axis.join(",");
    $("h-normal").value = guess.normal.join(",");
  } else {
    sel.value = guess ? guess.part : "";
  }
  showExplicitHandle();
  $("model-info").textContent = `${r.body.name}: ${r.body.triangles} triangles, parts: ${r.body.parts.join(", ") || "none"}`
    + `; handle: ${guess ? guess.why : "no part looks like one: pick it, or give a point and axes"}`
    + (r.body.warnings.length ? `; ${r.body.warnings.join("; ")}` : "");
  document.querySelector("input[name=mode][value=model]").checked = true;
  modeChanged(false);
  show3d(r.body.mesh);
  setStatus(`${file.name} read`);
  if (replay) return;
  keepModel(file);
  clearBound();
  requestDesign(true);
}

// The point-and-axes fields, shown when the handle is given by them.
function showExplicitHandle() { $("explicit-handle").hidden = $("handle-node").value !== EXPLICIT; }

function clearBound() { ["bx0", "bx1", "by0", "by1"].forEach((id) => { $(id).value = ""; }); }

const drop = $("drop");
drop.addEventListener("dragover", (e) => { e.preventDefault(); drop.classList.add("over"); });
drop.addEventListener("dragleave", () => drop.classList.remove("over"));
drop.addEventListener("drop", (e) => {
  e.preventDefault(); e.stopPropagation(); drop.classList.remove("over");
  if (e.dataTransfer.files.length) uploadModel(e.dataTransfer.files[0]);
});
document.body.addEventListener("dragover", (e) => e.preventDefault());
document.body.addEventListener("drop", (e) => {
  e.preventDefault();
  if (e.dataTransfer && e.dataTransfer.files.length) uploadModel(e.dataTransfer.files[0]);
});
$("model-file").addEventListener("change", (e) => uploadModel(e.target.files[0]));
// The drop zone by keyboard: Enter or Space opens the file chooser.
drop.addEventListener("keydown", (e) => {
  if (e.key === "Enter" || e.key === " ") { e.preventDefault(); $("model-file").click(); }
});

$("model-json").addEventListener("change", async (e) => {
  const f = e.target.files[0]; if (!f) return;
  const r = await api("POST", `/api/sessions/${state.session}/uploads?kind=model&name=${encodeURIComponent(f.name)}`, await f.arrayBuffer(), true);
  if (!r.ok) { showError(r.body.error); return; }
  showError(null);
  option($("model"), `upload:${r.body.id}`, `${r.body.name} (${r.body.family}, uploaded)`).selected = true;
  requestDesign(true);
});

$("design-json").addEventListener("change", async (e) => {
  const f = e.target.files[0]; if (!f) return;
  const r = await api("POST", `/api/sessions/${state.session}/design.json`, await f.text(), true);
  if (!r.ok) { showError(r.body.error); return; }
  showError(null); showDesign(r.body, false); setStatus(`${f.name} opened`);
});

$("check").addEventListener("click", async () => {
  const body = { kerf_mm: num("kerf") || 0 };
  if ($("printer").value) body.printer = $("printer").value;
  const r = await api("POST", `/api/sessions/${state.session}/check`, body);
  const pre = $("checks");
  if (!r.ok) { showError(r.body.error); return; }
  showError(null);
  pre.textContent = (r.body.passed ? "every check passed\n" : `${r.body.failed} check(s) FAILED\n`) + r.body.table;
  pre.hidden = false;
});
$("kerf").addEventListener("change", showDownloads);

// ---- 3D view (three.js, vendored) ----

async function show3d(mesh) {
  const box = $("view3d"); box.hidden = false;
  try {
    if (!state.view3d) state.view3d = await makeView(box);
    state.view3d.setMesh(mesh);
  } catch (e) {
    $("view3d-note").textContent = `the 3D view needs WebGL (${e.message || e}); the drawing above is the design`;
  }
}

async function makeView(box) {
  const THREE = await import("three");
  const { OrbitControls } = await import("three/addons/controls/OrbitControls.js");
  const renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
  const w = box.clientWidth || 600, h = box.clientHeight || 320;
  renderer.setSize(w, h);
  box.appendChild(renderer.domElement);
  const scene = new THREE.Scene(); scene.background = new THREE.Color(0xeeeeff);
  const camera = new THREE.PerspectiveCamera(40, w / h, 0.1, 1e6);
  scene.add(new THREE.HemisphereLight(0xffffff, 0x444466, 1.2));
  const sun = new THREE.DirectionalLight(0xffffff, 1.5); sun.position.set(1, 2, 3); scene.add(sun);
  const controls = new OrbitControls(camera, renderer.domElement);
  let object = null, axes = null, size = 100;
  const render = () => renderer.render(scene, camera);
  controls.addEventListener("change", render);
  return {
    setMesh(m) {
      if (object) scene.remove(object);
      const g = new THREE.BufferGeometry();
      g.setAttribute("position", new THREE.Float32BufferAttribute(m.positions_mm, 3));
      g.setIndex(m.triangles); g.computeVertexNormals(); g.computeBoundingSphere();
      object = new THREE.Mesh(g, new THREE.MeshStandardMaterial({ color: 0xb0b8c8, side: THREE.DoubleSide }));
      scene.add(object);
      const s = g.boundingSphere; size = s.radius;
      controls.target.copy(s.center);
      camera.position.set(s.center.x + 2.2 * s.radius, s.center.y + 1.2 * s.radius, s.center.z + 2.2 * s.radius);
      camera.near = s.radius / 100; camera.far = s.radius * 100; camera.updateProjectionMatrix();
      controls.update(); render();
    },
    showFrame(f) {
      if (axes) scene.remove(axes);
      axes = new THREE.Group();
      const o = new THREE.Vector3(...f.origin_mm);
      [0xd03030, 0x20a040, 0x3050d0].forEach((c, i) => {
        const d = new THREE.Vector3(...f.axes[i]);
        axes.add(new THREE.ArrowHelper(d, o, size * 0.5, c, size * 0.08, size * 0.04));
      });
      scene.add(axes); render();
    },
  };
}

// ---- controls ----

function modeChanged(send) {
  const m = mode();
  document.querySelectorAll("[data-mode]").forEach((d) => { d.hidden = d.dataset.mode !== m; });
  $("bound-set").disabled = m === "size";
  $("view3d").hidden = m !== "model";
  if (send !== false) { clearBound(); requestDesign(true); }
}
document.querySelectorAll("input[name=mode]").forEach((r) => r.addEventListener("change", () => modeChanged(true)));

function linked(numberId, rangeId) {
  $(rangeId).addEventListener("input", () => { $(numberId).value = $(rangeId).value; requestDesign(false); });
  $(rangeId).addEventListener("change", () => requestDesign(true));
  $(numberId).addEventListener("change", () => { $(rangeId).value = $(numberId).value; requestDesign(true); });
}
linked("length", "length-range");
linked("width", "width-range");
$("handle-node").addEventListener("change", () => {
  showExplicitHandle();
  // Another handle is another frame: the bound is derived anew.
  clearBound();
});
for (const id of ["outline", "template", "material", "weight", "fit", "max-mass", "rounding", "model", "stress-map", "handle-node", "units",
                  "bx0", "bx1", "by0", "by1", "h-point", "h-axis", "h-normal", "asymmetric", "offset"]) {
  $(id).addEventListener("change", () => { if (id === "template") clearBound(); requestDesign(true); });
}

// A new session for the page's state: the dropped model sent again from
// the browser's copy, its handle choice kept.
async function reopen() {
  const s = await api("POST", "/api/sessions");
  if (!s.ok) return false;
  state.session = s.body.session;
  if (mode() === "model" && state.upload) {
    const file = await storedModel();
    if (!file) return false;
    const handle = $("handle-node").value;
    await uploadModel(file, true);
    if ([...$("handle-node").options].some((o) => o.value === handle)) $("handle-node").value = handle;
  }
  showDownloads();
  return true;
}

// ---- the page's state kept in the browser: reload, undo, recent ----
// The choice: the browser keeps the inputs (localStorage) and the uploaded
// model file (IndexedDB); a reload or a restarted server gets them sent
// again into a new session, so nothing of a user's work lives on the
// server. Every design that works is a step of the undo history.

const STORE = "heft-designer-v1";
const INPUTS = ["outline", "template", "material", "weight", "fit", "max-mass", "rounding", "model", "stress-map",
                "handle-node", "units", "bx0", "bx1", "by0", "by1", "h-point", "h-axis", "h-normal",
                "length", "width", "kerf", "printer", "asymmetric", "offset"];
const HISTORY_MAX = 50, RECENT_MAX = 10;
state.history = []; state.at = -1; state.replaying = false;

function snapshot() {
  const values = {};
  for (const id of INPUTS) { const e = $(id); values[id] = e.type === "checkbox" ? e.checked : e.value; }
  return { mode: mode(), values, upload: state.upload ? { name: state.upload.name, units: $("units").value } : null };
}

function sameSnap(a, b) { return a && b && JSON.stringify(a) === JSON.stringify(b); }

function saveStore() {
  try {
    const recent = state.recent || [];
    localStorage.setItem(STORE, JSON.stringify({ current: state.history[state.at] || null, recent }));
  } catch (_) { /* storage full or off: the page still works */ }
}

function remember(r) {
  const snap = snapshot();
  if (!state.replaying && !sameSnap(snap, state.history[state.at])) {
    state.history = state.history.slice(0, state.at + 1);
    state.history.push(snap);
    if (state.history.length > HISTORY_MAX) state.history.shift();
    state.at = state.history.length - 1;
  }
  state.replaying = false;
  const s = r.summary;
  const label = `${snap.mode === "size" ? `${snap.values.length} × ${snap.values.width} mm, ${snap.values.outline}`
    : snap.mode === "template" ? snap.values.template : (snap.upload ? snap.upload.name : "model")}`
    + ` — ${s.mass_g.toFixed(0)} g, ${s.reachable ? "reachable" : "not reachable"}`;
  state.recent = [{ label, snap }, ...(state.recent || []).filter((x) => !sameSnap(x.snap, snap))].slice(0, RECENT_MAX);
  showHistory();
  saveStore();
}

function showHistory() {
  $("undo").disabled = state.at <= 0;
  $("redo").disabled = state.at >= state.history.length - 1;
  const sel = $("recent"); sel.innerHTML = "";
  option(sel, "", "designs of this browser…");
  (state.recent || []).forEach((x, i) => option(sel, String(i), x.label));
}

async function restore(snap) {
  if (!snap) return;
  state.replaying = true;
  document.querySelector(`input[name=mode][value=${snap.mode}]`).checked = true;
  modeChanged(false);
  if (snap.mode === "model" && snap.upload && (!state.upload || state.upload.name !== snap.upload.name)) {
    const file = await storedModel();
    if (!file || file.name !== snap.upload.name) { state.replaying = false; markStale(`${snap.upload.name} is not kept in this browser: drop it again`); return; }
    $("units").value = snap.upload.units || "";
    await uploadModel(file, true);
  }
  for (const id of INPUTS) {
    const e = $(id), v = snap.values[id];
    if (v === undefined) continue;
    if (e.type === "checkbox") e.checked = v;
    else if (e.tagName !== "SELECT" || [...e.options].some((o) => o.value === v)) e.value = v;
  }
  $("length-range").value = $("length").value; $("width-range").value = $("width").value;
  showExplicitHandle();
  requestDesign(true);
}

function step(by) {
  const to = state.at + by;
  if (to < 0 || to >= state.history.length) return;
  state.at = to;
  showHistory();
  restore(state.history[to]);
}
$("undo").addEventListener("click", () => step(-1));
$("redo").addEventListener("click", () => step(1));
document.addEventListener("keydown", (e) => {
  if (!(e.ctrlKey || e.metaKey) || e.altKey) return;
  const k = e.key.toLowerCase();
  if (k === "z" || k === "y") { e.preventDefault(); step(k === "y" || e.shiftKey ? 1 : -1); }
});
$("recent").addEventListener("change", () => {
  const x = (state.recent || [])[+$("recent").value];
  if ($("recent").value !== "" && x) restore(x.snap);
});

function idb() {
  return new Promise((ok, fail) => {
    const r = indexedDB.open(STORE, 1);
    r.onupgradeneeded = () => r.result.createObjectStore("files");
    r.onsuccess = () => ok(r.result); r.onerror = () => fail(r.error);
  });
}
async function keepModel(file) {
  try {
    const db = await idb();
    await new Promise((ok, fail) => {
      const t = db.transaction("files", "readwrite"); t.objectStore("files").put(file, "model");
      t.oncomplete = ok; t.onerror = () => fail(t.error);
    });
  } catch (_) { /* no IndexedDB: a reload asks for the file again */ }
}
async function storedModel() {
  try {
    const db = await idb();
    return await new Promise((ok, fail) => {
      const r = db.transaction("files").objectStore("files").get("model");
      r.onsuccess = () => ok(r.result || null); r.onerror = () => fail(r.error);
    });
  } catch (_) { return null; }
}

async function start() {
  const cat = await api("GET", "/api/catalog");
  if (!cat.ok) { showError(cat.body.error); return; }
  const c = cat.body;
  for (const o of c.outlines) option($("outline"), o.name, `${o.name} (${o.length_mm.toFixed(0)} × ${o.width_mm.toFixed(0)} mm)`);
  $("outline").value = c.defaults.outline;
  for (const t of c.templates) option($("template"), t.name, `${t.name} (${t.length_mm.toFixed(0)} × ${t.width_mm.toFixed(0)} mm)`);
  for (const m of c.materials) option($("material"), m.name);
  $("material").value = c.defaults.material;
  for (const w of c.weights) option($("weight"), w.name);
  for (const p of c.printers) option($("printer"), p.name, `${p.name} (${p.bed_mm[0]} × ${p.bed_mm[1]} mm)`);
  $("weight").value = c.defaults.weight;
  for (const r of c.roundings) option($("rounding"), r);
  option($("model"), "prior", "embedded prior (not measured on people)");
  for (const f of c.model_files) option($("model"), `file:${f}`, `${f} (server)`);
  $("max-mass").value = c.defaults.max_mass_g;
  const s = await api("POST", "/api/sessions");
  if (!s.ok) { showError(s.body.error); return; }
  state.session = s.body.session;
  let kept = null;
  try { kept = JSON.parse(localStorage.getItem(STORE) || "null"); } catch (_) { kept = null; }
  if (kept && kept.current) {
    state.recent = kept.recent || [];
    showHistory();
    await restore(kept.current);
    return;
  }
  modeChanged(false);
  requestDesign(true);
}
start();
