// The headset page of heft's study: the participant's view. It claims the
// session of the participant the console started, shows each step the
// server gives (reference, trial, break), lets the participant resize the
// evaluation model (calibration) or pick a test controller (user study)
// with the controller in the non-dominant hand, and sends each answer.
// Every decision (order, clock, status) is the server's. The frame loop
// allocates nothing of its own: its vectors and buffers are made once.
import * as THREE from "three";

const $ = (id) => document.getElementById(id);
const params = new URLSearchParams(location.search);
const MOUNT_HAND = params.get("mount") === "left" ? "left" : "right";
const INPUT_HAND = MOUNT_HAND === "right" ? "left" : "right";
const DEADZONE = 0.1;

const state = {
  study: null,
  token: sessionStorage.getItem("heft-study-token"),
  mode: sessionStorage.getItem("heft-study-mode"),
  step: null,
  stepAt: 0,
  size: [30, 30],
  // A sample off the axis: after the size ("size"), the felt centre of
  // mass beside the axis ("offset"), mm.
  phase: "size",
  offset: 0,
  selection: 0,
  pending: null,
  sending: false,
  message: "",
  trigger: false,
  flick: 0,
  inXR: false,
};

// Frame times: the time between frames and the time spent in one, ms.
const FRAMES = 2048;
const frameGap = new Float64Array(FRAMES);
const frameWork = new Float64Array(FRAMES);
let frameCount = 0;
let lastFrame = 0;
function percentile(a, n, q) {
  const s = Array.from(a.subarray(0, n)).sort((x, y) => x - y);
  return s[Math.min(n - 1, Math.floor(q * n))];
}
function frameStats() {
  const n = Math.min(frameCount, FRAMES);
  if (n < 2) return { frames: frameCount };
  return {
    frames: frameCount,
    gap_p50_ms: percentile(frameGap, n, 0.5), gap_p95_ms: percentile(frameGap, n, 0.95),
    work_p50_ms: percentile(frameWork, n, 0.5), work_p95_ms: percentile(frameWork, n, 0.95),
    work_max_ms: percentile(frameWork, n, 1.0),
  };
}
window.heftStudy = { state, frameStats, sceneObjects: () => scene.children.length };

// The scene: a handle and the evaluation model in the handle frame (mm:
// y along the handle toward the tip, z the plate's normal), the panel.
const renderer = new THREE.WebGLRenderer({ antialias: false });
renderer.setPixelRatio(Math.min(window.devicePixelRatio, 2));
renderer.setSize(window.innerWidth, window.innerHeight);
renderer.xr.enabled = true;
renderer.xr.setReferenceSpaceType("local-floor");
$("view").appendChild(renderer.domElement);
const scene = new THREE.Scene();
scene.background = new THREE.Color(0x2a2a2a);
const camera = new THREE.PerspectiveCamera(70, window.innerWidth / window.innerHeight, 0.01, 20);
camera.position.set(0, 1.4, 1.3);
camera.lookAt(0, 1.4, -0.5);
scene.add(new THREE.HemisphereLight(0xffffff, 0x444444, 2.0));
const sun = new THREE.DirectionalLight(0xffffff, 1.5);
sun.position.set(1, 3, 2);
scene.add(sun);
const floor = new THREE.Mesh(new THREE.PlaneGeometry(4, 4), new THREE.MeshStandardMaterial({ color: 0x505050 }));
floor.rotation.x = -Math.PI / 2;
scene.add(floor);

// The mount: the grip pose of the tracked controller fastened to the
// handle (or a fixed pose in the pilot). The handle frame maps y to the
// grip's -z (forward) and z to the grip's y, in metres.
const mount = new THREE.Group();
mount.matrixAutoUpdate = false;
scene.add(mount);
const handleFrame = new THREE.Group();
handleFrame.rotation.x = -Math.PI / 2;
handleFrame.scale.setScalar(0.001);
mount.add(handleFrame);
const handleMesh = new THREE.Mesh(new THREE.BoxGeometry(1, 1, 1), new THREE.MeshStandardMaterial({ color: 0x888888 }));
handleFrame.add(handleMesh);
const plate = new THREE.Mesh(new THREE.BoxGeometry(1, 1, 1), new THREE.MeshStandardMaterial({ color: 0xff00ff }));
plate.visible = false;
handleFrame.add(plate);
// The felt-offset marker: a cyan bar along the plate at x = offset.
const marker = new THREE.Mesh(new THREE.BoxGeometry(1, 1, 1), new THREE.MeshStandardMaterial({ color: 0x00e0ff }));
marker.visible = false;
handleFrame.add(marker);
const pilotPose = new THREE.Matrix4().compose(
  new THREE.Vector3(0, 0.9, -0.5),
  new THREE.Quaternion().setFromAxisAngle(new THREE.Vector3(1, 0, 0), Math.PI / 2),
  new THREE.Vector3(1, 1, 1));
mount.matrix.copy(pilotPose);

const panelCanvas = document.createElement("canvas");
panelCanvas.width = 1024;
panelCanvas.height = 384;
const panelCtx = panelCanvas.getContext("2d");
const panelTexture = new THREE.CanvasTexture(panelCanvas);
// Drawn over everything: a large plate never hides the countdown.
const panel = new THREE.Mesh(new THREE.PlaneGeometry(0.8, 0.3),
  new THREE.MeshBasicMaterial({ map: panelTexture, depthTest: false, transparent: true }));
panel.renderOrder = 10;
panel.position.set(0, 1.75, -1.2);
scene.add(panel);
let panelText = "";

function drawPanel(lines) {
  const text = lines.join("\n");
  if (text === panelText) return;
  panelText = text;
  panelCtx.fillStyle = "#111";
  panelCtx.fillRect(0, 0, panelCanvas.width, panelCanvas.height);
  panelCtx.fillStyle = "#fff";
  panelCtx.font = "44px sans-serif";
  lines.forEach((l, i) => panelCtx.fillText(l, 30, 70 + i * 70));
  panelTexture.needsUpdate = true;
  $("message").textContent = lines.join(" — ");
}

// The plate of `[length, width]` mm: its far edge at `length` from the
// handle's centre, its near edge at the handle's tip (or just short of the
// far edge for a length within the handle).
function showPlate(lengthMm, widthMm) {
  const h = state.study.handle.length_mm / 2;
  const near = Math.min(h, lengthMm - 1);
  plate.scale.set(widthMm, lengthMm - near, state.study.options.plate_thickness_mm);
  plate.position.set(0, (lengthMm + near) / 2, 0);
  plate.visible = true;
}

function showMarker(lengthMm, offsetMm) {
  const t = state.study.options.plate_thickness_mm;
  marker.scale.set(4, Math.max(lengthMm, 60), t + 4);
  marker.position.set(offsetMm, Math.max(lengthMm, 60) / 2, 0);
  marker.visible = true;
}

function remaining() {
  const s = state.step;
  if (!s || s.step !== "trial") return 0;
  return s.remaining_s - (performance.now() - state.stepAt) / 1000;
}

function applyStep(step) {
  const prev = state.step;
  const fresh = step.step === "trial" && !(prev && prev.step === "trial" && prev.trial === step.trial);
  state.step = step;
  state.stepAt = performance.now();
  if (fresh) {
    if (step.initial_mm) { state.size[0] = step.initial_mm[0]; state.size[1] = step.initial_mm[1]; }
    state.selection = 0;
    state.phase = "size";
    state.offset = 0;
  }
  updatePanel();
}

function updatePanel() {
  const s = state.step;
  const pilot = state.mode === "pilot" ? " (pilot)" : "";
  if (!s) return drawPanel([state.message || "connecting…"]);
  const msg = state.message ? [state.message] : [];
  switch (s.step) {
    case "waiting": return drawPanel(["Waiting for the experimenter", "to start a participant" + pilot, ...msg]);
    case "reference": return drawPanel([`${s.participant}${pilot}: wield the reference controller`, "then press the trigger", ...msg]);
    case "break": return drawPanel([`Break: ${Math.ceil(s.remaining_s - (performance.now() - state.stepAt) / 1000)} s left`, "rest your arm", ...msg]);
    case "paused": return drawPanel(["Paused by the experimenter", ...msg]);
    case "done": return drawPanel(["Thank you: every trial is answered", ...msg]);
    case "ended": return drawPanel(["The session has ended", ...msg]);
    case "trial": {
      const left = Math.max(0, Math.ceil(remaining()));
      if (state.study.kind === "calibration" && state.phase === "offset") {
        return drawPanel([`Trial ${s.trial} of ${s.of}${pilot}   ${left} s`,
          "move the bar to where you feel the centre of mass", "stick left/right (grip: fine), trigger: confirm", ...msg]);
      }
      if (state.study.kind === "calibration") {
        return drawPanel([`Trial ${s.trial} of ${s.of}${pilot}   ${left} s`,
          "stick: resize (grip: fine), trigger: confirm", ...msg]);
      }
      return drawPanel([`Trial ${s.trial} of ${s.of}${pilot}   ${left} s`,
        `Which controller matches?  < ${s.choices[state.selection]} >`, "stick: choose, trigger: confirm", ...msg]);
    }
    default: return drawPanel([s.step, ...msg]);
  }
}

async function api(method, path, body) {
  const r = await fetch(path, {
    method,
    headers: body ? { "Content-Type": "application/json" } : {},
    body: body ? JSON.stringify(body) : undefined,
  });
  let v = {};
  try { v = await r.json(); } catch (_) { /* an empty body */ }
  return { status: r.status, ok: r.ok, v };
}

async function claim() {
  if (!state.mode) return;
  const { status, ok, v } = await api("POST", "/api/study/claim", { token: state.token, mode: state.mode });
  if (!ok) {
    state.message = v.error || `the server answered ${status}`;
    updatePanel();
    setTimeout(claim, 3000);
    return;
  }
  state.message = "";
  if (!v.token) {
    applyStep(v.step);
    setTimeout(claim, 1000);
    return;
  }
  state.token = v.token;
  sessionStorage.setItem("heft-study-token", v.token);
  sessionStorage.setItem("heft-study-mode", state.mode);
  applyStep(v.step);
}

async function poll() {
  if (!state.token || state.sending || state.pending) return;
  try {
    const { ok, status, v } = await api("GET", `/api/study/step?token=${encodeURIComponent(state.token)}`);
    if (ok) { applyStep(v.step); return; }
    if (status === 409) {
      state.token = null;
      sessionStorage.removeItem("heft-study-token");
      state.message = v.error;
      claim();
    }
  } catch (e) {
    state.message = "the server does not answer; retrying";
    updatePanel();
  }
}

async function send() {
  if (!state.pending) return;
  state.sending = true;
  try {
    const { ok, status, v } = await api("POST", state.pending.path, state.pending.body);
    if (ok) {
      state.pending = null;
      state.message = "";
      applyStep(v.step);
    } else if (status === 507) {
      state.message = "NOT SAVED (the server's disk?): retrying";
      setTimeout(send, 2000);
    } else {
      state.pending = null;
      state.message = v.error || `the server answered ${status}`;
      poll();
    }
  } catch (e) {
    state.message = "the server does not answer: retrying";
    setTimeout(send, 2000);
  } finally {
    state.sending = false;
    updatePanel();
  }
}

function confirm(timedOut) {
  const s = state.step;
  if (!s || state.pending || !state.token) return;
  if (s.step === "reference") {
    state.pending = { path: "/api/study/reference", body: { token: state.token } };
  } else if (s.step === "trial") {
    // A sample off the axis: the first confirm fixes the size, the second the offset.
    if (state.study.kind === "calibration" && s.ask_offset && state.phase === "size" && !timedOut) {
      state.phase = "offset";
      updatePanel();
      return;
    }
    const body = { token: state.token, trial: s.trial, timed_out: timedOut };
    if (state.study.kind === "calibration") {
      body.length_mm = Math.round(state.size[0] * 10) / 10;
      body.width_mm = Math.round(state.size[1] * 10) / 10;
      if (s.ask_offset) body.offset_mm = Math.round(state.offset * 10) / 10;
    } else {
      body.chosen = s.choices[state.selection];
    }
    state.pending = { path: "/api/study/respond", body };
  } else {
    return;
  }
  send();
}

// Input, read every frame into these, without allocating.
const stick = [0, 0];
let fineHeld = false;
let triggerHeld = false;
const keys = { up: false, down: false, left: false, right: false, fine: false };

function readXRInput(frame, refSpace) {
  const sources = frame.session.inputSources;
  stick[0] = 0; stick[1] = 0; fineHeld = false; triggerHeld = false;
  for (let i = 0; i < sources.length; i++) {
    const src = sources[i];
    if (src.handedness === MOUNT_HAND && src.gripSpace) {
      const pose = frame.getPose(src.gripSpace, refSpace);
      if (pose) mount.matrix.fromArray(pose.transform.matrix);
    } else if (src.handedness === INPUT_HAND && src.gamepad) {
      const gp = src.gamepad;
      if (gp.axes.length >= 4) { stick[0] = gp.axes[2]; stick[1] = -gp.axes[3]; }
      triggerHeld = gp.buttons.length > 0 && gp.buttons[0].pressed;
      fineHeld = gp.buttons.length > 1 && gp.buttons[1].pressed;
    }
  }
}

function readKeys() {
  stick[0] = (keys.right ? 1 : 0) - (keys.left ? 1 : 0);
  stick[1] = (keys.up ? 1 : 0) - (keys.down ? 1 : 0);
  fineHeld = keys.fine;
}

let lastTime = 0;
function onFrame(time, frame) {
  const t0 = performance.now();
  const dt = lastTime ? Math.min(0.1, (time - lastTime) / 1000) : 0;
  lastTime = time;
  if (frame && state.inXR) {
    readXRInput(frame, renderer.xr.getReferenceSpace());
  } else {
    readKeys();
  }
  const s = state.step;
  if (s && state.study) {
    if (s.step === "trial" && state.study.kind === "calibration" && state.phase === "offset") {
      if (!state.pending) {
        const o = state.study.options;
        const rate = o.offset_rate_mm_per_s * (fineHeld ? o.fine_factor : 1);
        const ax = Math.abs(stick[0]) > DEADZONE ? stick[0] : 0;
        const max = state.study.max_offset_mm;
        state.offset = Math.min(max, Math.max(-max, state.offset + rate * ax * dt));
      }
      showPlate(state.size[0], state.size[1]);
      showMarker(state.size[0], state.offset);
    } else if (s.step === "trial" && state.study.kind === "calibration") {
      marker.visible = false;
      if (!state.pending) {
        const o = state.study.options;
        const rate = o.resize_rate_per_s * (fineHeld ? o.fine_factor : 1);
        const ax = Math.abs(stick[0]) > DEADZONE ? stick[0] : 0;
        const ay = Math.abs(stick[1]) > DEADZONE ? stick[1] : 0;
        const [lo, hi] = o.size_range_mm;
        state.size[0] = Math.min(hi, Math.max(lo, state.size[0] * Math.exp(rate * ay * dt)));
        state.size[1] = Math.min(hi, Math.max(lo, state.size[1] * Math.exp(rate * ax * dt)));
      }
      showPlate(state.size[0], state.size[1]);
    } else if (s.step === "trial") {
      showPlate(s.shape_mm[0], s.shape_mm[1]);
      const dir = stick[0] > 0.6 ? 1 : (stick[0] < -0.6 ? -1 : 0);
      if (dir !== 0 && state.flick === 0 && !state.pending) {
        const n = s.choices.length;
        state.selection = (state.selection + dir + n) % n;
        updatePanel();
      }
      state.flick = dir;
    } else if (s.step === "reference") {
      showPlate(s.reference_mm[0], s.reference_mm[1]);
    } else {
      plate.visible = false;
    }
    if (s.step !== "trial") marker.visible = false;
    if (triggerHeld && !state.trigger) confirm(false);
    state.trigger = triggerHeld;
    if (s.step === "trial" && remaining() <= 0 && !state.pending) confirm(true);
  }
  renderer.render(scene, camera);
  const t1 = performance.now();
  if (lastFrame) {
    frameGap[frameCount % FRAMES] = t0 - lastFrame;
    frameWork[frameCount % FRAMES] = t1 - t0;
    frameCount++;
  }
  lastFrame = t0;
}

function startPilot() {
  state.mode = "pilot";
  $("pilot-badge").style.display = "inline";
  claim();
}

async function enterVR() {
  const session = await navigator.xr.requestSession("immersive-vr", { requiredFeatures: ["local-floor"] });
  state.inXR = true;
  state.mode = "headset";
  $("pilot-badge").style.display = "none";
  session.addEventListener("end", () => { state.inXR = false; mount.matrix.copy(pilotPose); });
  await renderer.xr.setSession(session);
  claim();
}

window.addEventListener("keydown", (e) => {
  const k = { ArrowUp: "up", ArrowDown: "down", ArrowLeft: "left", ArrowRight: "right", Shift: "fine" }[e.key];
  if (k) { keys[k] = true; e.preventDefault(); }
  if (state.mode === "pilot" && state.step && state.step.step === "trial" && state.study.kind === "user-study"
      && (e.key === "ArrowLeft" || e.key === "ArrowRight") && !e.repeat) {
    const n = state.step.choices.length;
    state.selection = (state.selection + (e.key === "ArrowRight" ? 1 : -1) + n) % n;
    updatePanel();
  }
  if (e.key === "Enter" && state.mode === "pilot" && !e.repeat) confirm(false);
});
window.addEventListener("keyup", (e) => {
  const k = { ArrowUp: "up", ArrowDown: "down", ArrowLeft: "left", ArrowRight: "right", Shift: "fine" }[e.key];
  if (k) keys[k] = false;
});
window.addEventListener("resize", () => {
  camera.aspect = window.innerWidth / window.innerHeight;
  camera.updateProjectionMatrix();
  renderer.setSize(window.innerWidth, window.innerHeight);
});

async function main() {
  const { ok, v } = await api("GET", "/api/study");
  if (!ok) { drawPanel([v.error || "no study"]); return; }
  state.study = v;
  const h = v.handle;
  handleMesh.scale.set(h.width_mm, h.length_mm, 25);
  const m = v.options.mount_offset_mm;
  handleFrame.position.set(m[0] / 1000, m[1] / 1000, m[2] / 1000);
  state.size[0] = v.options.size_range_mm[0];
  state.size[1] = v.options.size_range_mm[0];
  if (navigator.xr && await navigator.xr.isSessionSupported("immersive-vr")) {
    $("enter-vr").disabled = false;
  }
  $("enter-vr").onclick = () => enterVR().catch((e) => { state.message = `cannot enter VR: ${e}`; updatePanel(); });
  $("pilot").onclick = startPilot;
  renderer.setAnimationLoop(onFrame);
  if (state.token && state.mode === "pilot") {
    $("pilot-badge").style.display = "inline";
    claim();
  } else if (state.token) {
    state.message = "press Enter VR to go on";
  } else {
    state.message = "press Enter VR (or Pilot on this desktop)";
  }
  updatePanel();
  setInterval(poll, 1000);
  setInterval(updatePanel, 250);
}
main();
