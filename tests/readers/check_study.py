"""heft's study in real Chromium with an emulated headset: the Immersive Web
Emulation Runtime (npm iwer 2.5.0, MIT, vendored beside this file) installed
over Chromium's own WebXR as a Meta Quest 3, driven by a scripted simulated
participant, and the experimenter's console in a second page.

Calibration (a kit of 8 sample controllers, 32 trials, shortened trial time
and breaks, a faster resize rate: options of the study): the participant
moves the left controller's thumbstick toward the goal `heft study simulate`
drew for each trial and confirms with its trigger. On the way: a trial left
to time out, a trial skipped from the console, a second headset refused, a
reload of the page, a pause and a resume, a disk that refuses to write (the
server's file-size limit lowered: the answer is not kept, the page says so,
keeps it and sends it again once the limit is lifted) and a redo from the
console. Then the data: every trial once in responses.csv, in the planned
order and initial sizes, the sizes the participant reached, and `heft fit`
on it against the simulation's truth. The frame time of the emulated run is
measured on the page.

User study (three test controllers designed with `heft design`): the
participant picks with the thumbstick and the trigger what the simulated
participant picked; `heft study report` gives the simulated Table 3.

Usage: check_study.py HEFT_BINARY OUT_DIR
"""

import csv
import hashlib
import json
import math
import os
import pathlib
import re
import resource
import signal
import socket
import ssl
import subprocess
import sys
import time

from lxml import etree
from playwright.sync_api import sync_playwright

CHROMIUM = "/usr/bin/chromium"
ARGS = ["--no-sandbox", "--use-gl=swiftshader", "--enable-unsafe-swiftshader", "--disable-quic",
        "--no-first-run", "--disable-background-networking", "--disable-component-update", "--disable-sync"]
HERE = pathlib.Path(__file__).resolve().parent
IWER = (HERE / "vendor" / "iwer-2.5.0" / "iwer.min.js").read_text()
INSTALL_XR = IWER + """
;window.__heftXR = new IWER.XRDevice(IWER.metaQuest3);
window.__heftXR.installRuntime({forceInstall: true});
window.__heftXR.controllers.right.position.set(0.15, 1.1, -0.35);
"""
# The scripted participant: every 25 ms it reads the page's state and moves
# the emulated left controller's thumbstick and trigger.
DRIVER = """(cfg) => {
  const dev = window.__heftXR, left = dev.controllers.left;
  const d = window.__driver = { cfg, seen: [], pressTicks: 0, flickTicks: 0, held: new Set(cfg.hold) };
  setInterval(() => {
    const st = window.heftStudy.state, s = st.step;
    if (d.pressTicks > 0) { d.pressTicks--; if (d.pressTicks === 0) left.updateButtonValue('trigger', 0); return; }
    if (!s || st.pending || st.sending || cfg.idle) { left.updateAxes('thumbstick', 0, 0); return; }
    const press = () => { left.updateAxes('thumbstick', 0, 0); left.updateButtonValue('squeeze', 0);
                          left.updateButtonValue('trigger', 1); d.pressTicks = 3; };
    if (s.step === 'reference') { press(); return; }
    if (s.step !== 'trial') { left.updateAxes('thumbstick', 0, 0); return; }
    if (!d.seen.length || d.seen[d.seen.length - 1].trial !== s.trial) {
      d.seen.push({ trial: s.trial, item: s.item, start: s.start, initial_mm: s.initial_mm });
    }
    if (d.held.has(s.trial)) { left.updateAxes('thumbstick', 0, 0); return; }
    const c = (v) => Math.max(-1, Math.min(1, v));
    if (cfg.kind === 'calibration' && st.phase === 'offset') {
      const e = cfg.offsets[s.trial] - st.offset;
      if (Math.abs(e) < 0.8) { press(); return; }
      const o = st.study.options, fine = Math.abs(e) < 10;
      left.updateButtonValue('squeeze', fine ? 1 : 0);
      left.updateAxes('thumbstick', c(e / (0.3 * o.offset_rate_mm_per_s * (fine ? o.fine_factor : 1))), 0);
      return;
    }
    if (cfg.kind === 'calibration') {
      const g = cfg.goals[s.trial];
      const eL = Math.log(g[0] / st.size[0]), eW = Math.log(g[1] / st.size[1]);
      if (Math.abs(eL) < cfg.tolerance && Math.abs(eW) < cfg.tolerance) { press(); return; }
      const fine = Math.abs(eL) < 0.15 && Math.abs(eW) < 0.15;
      const o = window.heftStudy.state.study.options;
      const gain = 1 / (0.3 * o.resize_rate_per_s * (fine ? o.fine_factor : 1));
      left.updateButtonValue('squeeze', fine ? 1 : 0);
      // Thumbstick up is negative y on a gamepad.
      left.updateAxes('thumbstick', c(gain * eW), -c(gain * eL));
    } else {
      const want = s.choices.indexOf(cfg.choices[s.trial]);
      if (st.selection === want) { press(); return; }
      // A flick right, then the stick back to the centre.
      if (d.flickTicks === 0) { left.updateAxes('thumbstick', 1, 0); d.flickTicks = 4; }
      else { d.flickTicks--; if (d.flickTicks <= 2) left.updateAxes('thumbstick', 0, 0); }
    }
  }, 25);
}"""

passed = 0
failed = 0


def check(ok, what):
    global passed, failed
    if ok:
        passed += 1
        print(f"ok   {what}")
    else:
        failed += 1
        print(f"FAIL {what}")


def run(heft, *args, **kw):
    r = subprocess.run([heft, *args], capture_output=True, text=True, **kw)
    if r.returncode != 0:
        raise SystemExit(f"heft {' '.join(args)} failed ({r.returncode}): {r.stderr}")
    return r.stdout


def read_csv(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def set_options(study, **options):
    p = study / "study.json"
    s = json.loads(p.read_text())
    s["options"].update(options)
    p.write_text(json.dumps(s, indent=2))


def serve(heft, study, tls_dir=None):
    def ignore_xfsz():
        # A write past the file-size limit then fails (EFBIG) instead of
        # killing the server: the test's full disk.
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
    tls = ["--tls", "--tls-dir", str(tls_dir)] if tls_dir else []
    server = subprocess.Popen([heft, "serve", "--addr", "127.0.0.1:0", "--study", str(study), *tls],
                              stdout=subprocess.PIPE, text=True, preexec_fn=ignore_xfsz)
    line = server.stdout.readline()
    url = re.search(r"https?://\S+", line).group(0)
    if tls_dir:
        fp = server.stdout.readline()
        check(fp.startswith("HTTPS certificate SHA-256 "), f"serve --tls prints its fingerprint: {fp.strip()}")
        server.fingerprint = fp.split()[-1]
    study_line = server.stdout.readline()
    check("/study/console" in study_line, f"serve prints the study's pages: {study_line.strip()}")
    return server, url


def headset(browser, url):
    # Over HTTPS the certificate is the server's own: pinned by the test
    # (tls_pinned), accepted here as a headset's browser is told to.
    ctx = browser.new_context(viewport={"width": 960, "height": 600}, ignore_https_errors=True)
    ctx.add_init_script(INSTALL_XR)
    page = ctx.new_page()
    page.on("pageerror", lambda e: print(f"page error: {e}"))
    page.goto(f"{url}/study")
    page.wait_for_function("() => !document.getElementById('enter-vr').disabled", timeout=20_000)
    return ctx, page


def enter(page, cfg):
    page.click("#enter-vr")
    page.wait_for_function("() => window.heftStudy.state.inXR && window.heftStudy.state.token", timeout=20_000)
    page.evaluate(DRIVER, cfg)


def step_of(page):
    return page.evaluate("() => window.heftStudy.state.step && window.heftStudy.state.step.step")


def answered(study):
    rows = read_csv(study / "responses.csv") if (study / "responses.csv").exists() else []
    return len(rows)


def wait_until(what, fn, timeout_s=120):
    t0 = time.time()
    while time.time() - t0 < timeout_s:
        v = fn()
        if v:
            return v
        time.sleep(0.1)
    raise SystemExit(f"timed out waiting for {what}")


def start_console(browser, url, participant):
    """The console in a page of its own, the participant started."""
    console = browser.new_page()
    console.goto(f"{url}/study/console")
    console.fill("#participant", participant)
    console.click("#start")
    return console


def console_action(console, button):
    console.click(f"#{button}")
    time.sleep(0.3)


def linear_predict(params, f):
    out = []
    for k in ("length", "width"):
        p = params[k]
        out.append(p["intercept_mm"] + p["ix_mm_per_g_mm2"] * f[0] + p["iy_mm_per_g_mm2"] * f[1]
                   + p["my_mm_per_g_mm"] * f[2])
    return out


def calibration(heft, out, browser):
    kit, study, sim = out / "kit", out / "study", out / "sim"
    run(heft, "kit", "--out", str(kit), "--count", "8", "--candidates", "400", "--formats", "none")
    run(heft, "study", "new", "--kit", str(kit), "--out", str(study), "--trial-time", "6",
        "--break-every", "8", "--break-time", "1")
    set_options(study, resize_rate_per_s=4.0)
    sim_text = run(heft, "study", "simulate", str(study), "--participants", "1", "--out", str(sim))
    goals = {int(r["trial"]): [float(r["goal_length_mm"]), float(r["goal_width_mm"])]
             for r in read_csv(sim / "goals.csv") if r["participant"] == "S01"}
    planned = {int(r["trial"]): r for r in read_csv(sim / "responses.csv") if r["participant"] == "S01"}
    check(len(goals) == 32 and len(planned) == 32, f"the simulated plan has 32 trials ({len(goals)})")
    server, url = serve(heft, study)
    try:
        console = start_console(browser, url, "S01")
        console.wait_for_function("() => document.getElementById('handover').textContent.includes('reference')")
        check(True, "the console started S01 and says to hand over the reference controller")
        cfg = {"kind": "calibration", "goals": goals, "offsets": {}, "tolerance": 0.02, "hold": [5], "choices": {}}
        ctx, page = headset(browser, url)
        enter(page, cfg)
        # Trial 5 is left alone: it times out and is recorded with the size then.
        wait_until("10 answers", lambda: answered(study) >= 10)
        # The console skips trial 11 as soon as it shows.
        wait_until("trial 11", lambda: console.evaluate(
            "() => document.getElementById('detail').textContent.includes('trial 11 ')"))
        hand = console.text_content("#handover")
        check(hand.startswith("hand over C"), f"the console names the sample to hand over: {hand}")
        console_action(console, "skip")
        # A second headset is told the session is taken.
        wait_until("14 answers", lambda: answered(study) >= 14)
        ctx2, second = headset(browser, url)
        second.click("#enter-vr")
        wait_until("the second page's refusal", lambda: "taken" in (second.text_content("#message") or ""), 20)
        check(True, f"a second headset is refused: {second.text_content('#message')[:90]}")
        ctx2.close()
        # A reload in the middle: the page resumes where it was.
        wait_until("16 answers", lambda: answered(study) >= 16)
        before = answered(study)
        page.reload()
        page.wait_for_function("() => !document.getElementById('enter-vr').disabled", timeout=20_000)
        enter(page, cfg)
        # A pause and a resume from the console.
        wait_until("20 answers", lambda: answered(study) >= 20)
        console_action(console, "pause")
        wait_until("the headset paused", lambda: step_of(page) == "paused", 10)
        check(True, "pause: the headset shows the pause")
        n_paused = answered(study)
        time.sleep(1.0)
        check(answered(study) == n_paused, "nothing is answered while paused")
        console_action(console, "resume")
        # The disk refuses: the server's file-size limit just above the record.
        wait_until("24 answers", lambda: answered(study) >= 24)
        page.evaluate("() => { window.__driver.cfg.idle = true; }")
        time.sleep(0.5)
        n_full = answered(study)
        log_size = (study / "log.jsonl").stat().st_size
        resource.prlimit(server.pid, resource.RLIMIT_FSIZE, (log_size + 40, resource.RLIM_INFINITY))
        page.evaluate("() => { window.__driver.cfg.idle = false; }")
        wait_until("the page's not-saved message",
                   lambda: "NOT SAVED" in (page.text_content("#message") or ""), 30)
        trial_kept = page.evaluate("() => window.heftStudy.state.pending && window.heftStudy.state.pending.body.trial")
        check(bool(trial_kept), f"a full disk: the page says NOT SAVED and keeps trial {trial_kept}'s answer")
        time.sleep(2.5)
        check(answered(study) == n_full, "nothing is recorded while the disk refuses")
        resource.prlimit(server.pid, resource.RLIMIT_FSIZE, (resource.RLIM_INFINITY, resource.RLIM_INFINITY))
        wait_until("the kept answer recorded", lambda: answered(study) > n_full, 30)
        check(True, "once the disk takes it again, the kept answer is recorded")
        # To the end, then a redo of the last answer from the console.
        wait_until("done", lambda: step_of(page) == "done", 240)
        console_action(console, "redo")
        wait_until("the redone trial shown", lambda: step_of(page) == "trial", 20)
        wait_until("done again", lambda: step_of(page) == "done", 60)
        check(True, "redo: the last trial is shown again and answered")
        stats = page.evaluate("() => window.heftStudy.frameStats()")
        objects = page.evaluate("() => window.heftStudy.sceneObjects()")
        seen = page.evaluate("() => window.__driver.seen")
        page.screenshot(path=str(out / "headset.png"))
        console.screenshot(path=str(out / "console.png"))
        ctx.close()
        console.close()
    finally:
        server.terminate()
        server.wait()
    print(f"frame time (emulated Quest 3, swiftshader): {json.dumps(stats)}; {objects} objects in the scene")
    check(stats["frames"] > 500 and stats["work_p95_ms"] < 40,
          f"frames measured: {stats['frames']}, work p95 {stats['work_p95_ms']:.1f} ms")
    check(objects <= 8, f"the scene is small: {objects} top-level objects")
    rows = read_csv(study / "responses.csv")
    trials = sorted(int(r["trial"]) for r in rows)
    check(trials == list(range(1, 33)), f"responses.csv holds every trial once ({len(rows)} rows)")
    by_trial = {int(r["trial"]): r for r in rows}
    order_ok = all(by_trial[t]["controller"] == planned[t]["controller"]
                   and by_trial[t]["start"] == planned[t]["start"] for t in by_trial)
    check(order_ok, "each trial showed the planned sample and initial size")
    first_seen = []
    for s in seen:
        if s["trial"] not in first_seen:
            first_seen.append(s["trial"])
    shown_ok = all(s["item"] == planned[s["trial"]]["controller"] and s["start"] == planned[s["trial"]]["start"]
                   and s["initial_mm"][0] == (30.0 if s["start"] == "min" else 1500.0) for s in seen)
    check(shown_ok and first_seen == sorted(first_seen), "the page showed the trials in the planned order and sizes")
    status = {t: r["status"] for t, r in by_trial.items()}
    check(status[5] == "timed_out" and status[11] == "skipped", f"trial 5 timed out, 11 skipped: {status[5]}, {status[11]}")
    check(sum(1 for v in status.values() if v == "ok") == 30 and all(r["mode"] == "headset" for r in rows),
          "the other 30 are ok and marked headset")
    worst = max(abs(math.log(float(by_trial[t]["length_mm"]) / goals[t][0])) for t in by_trial if status[t] == "ok")
    worst = max(worst, max(abs(math.log(float(by_trial[t]["width_mm"]) / goals[t][1]))
                           for t in by_trial if status[t] == "ok"))
    check(worst < 0.03, f"the recorded sizes are the goals reached: worst {100 * worst:.2f} %")
    log = [json.loads(x) for x in (study / "log.jsonl").read_text().splitlines()]
    check(sum(1 for x in log if x["event"] == "redo") == 1, "the record holds the redo")
    # heft fit on the headset's data against the simulation's truth and fit.
    run(heft, "fit", str(study / "responses.csv"), "--out", str(out / "fitted.json"))
    run(heft, "fit", str(sim / "responses.csv"), "--out", str(out / "fitted-sim.json"))
    fitted = json.loads((out / "fitted.json").read_text())["parameters"]
    fitted_sim = json.loads((out / "fitted-sim.json").read_text())["parameters"]
    truth = json.loads(run(heft, "model", "default"))["parameters"]
    samples = json.loads((study / "study.json").read_text())["samples"]
    diff_sim, diff_truth, mean = [0.0, 0.0], [0.0, 0.0], [0.0, 0.0]
    for s in samples:
        f = [s["ix_g_mm2"], s["iy_g_mm2"], s["my_g_mm"]]
        a, b, t = linear_predict(fitted, f), linear_predict(fitted_sim, f), linear_predict(truth, f)
        for k in range(2):
            diff_sim[k] += (a[k] - b[k]) ** 2 / len(samples)
            diff_truth[k] += (a[k] - t[k]) ** 2 / len(samples)
            mean[k] += t[k] / len(samples)
    rel_sim = [100 * math.sqrt(diff_sim[k]) / mean[k] for k in range(2)]
    rel_truth = [100 * math.sqrt(diff_truth[k]) / mean[k] for k in range(2)]
    print(f"heft fit on the headset's data vs the fit on the simulation's: RMS {rel_sim[0]:.1f} % (L), "
          f"{rel_sim[1]:.1f} % (W); vs the truth: {rel_truth[0]:.1f} %, {rel_truth[1]:.1f} %")
    check(max(rel_sim) < 5.0, "the headset's fit is the simulation's fit within 5 %")
    check(max(rel_truth) < 25.0, "and the truth within 25 % (one participant: its bias and the noise)")
    print(sim_text.strip().splitlines()[0])


def asymmetric(heft, out, browser):
    """An asymmetric kit: for a sample off the axis the participant also
    moves a bar to where they feel the centre of mass."""
    kit, study, sim = out / "akit", out / "astudy", out / "asim"
    run(heft, "kit", "--out", str(kit), "--count", "6", "--asymmetric", "--candidates", "300", "--formats", "none")
    run(heft, "study", "new", "--kit", str(kit), "--out", str(study), "--repetitions", "1", "--trial-time", "10",
        "--break-every", "0", "--no-reference")
    set_options(study, resize_rate_per_s=4.0)
    run(heft, "study", "simulate", str(study), "--participants", "1", "--out", str(sim))
    rows = [r for r in read_csv(sim / "goals.csv") if r["participant"] == "S01"]
    goals = {int(r["trial"]): [float(r["goal_length_mm"]), float(r["goal_width_mm"])] for r in rows}
    offsets = {int(r["trial"]): float(r["goal_offset_mm"]) for r in rows if r["goal_offset_mm"]}
    check(len(goals) == 18 and len(offsets) == 6, f"18 trials, 6 of them off the axis ({len(offsets)})")
    server, url = serve(heft, study)
    try:
        console = start_console(browser, url, "S01")
        cfg = {"kind": "calibration", "goals": goals, "offsets": offsets, "tolerance": 0.02, "hold": [],
               "choices": {}}
        ctx, page = headset(browser, url)
        enter(page, cfg)
        wait_until("the asymmetric study done", lambda: step_of(page) == "done", 180)
        ctx.close()
        console.close()
    finally:
        server.terminate()
        server.wait()
    got = {int(r["trial"]): r for r in read_csv(study / "responses.csv")}
    worst = max(abs(float(got[t]["offset_mm"]) - g) for t, g in offsets.items())
    on_axis = [float(r["offset_mm"]) for t, r in got.items() if t not in offsets]
    check(len(got) == 18 and worst < 1.0 and all(v == 0.0 for v in on_axis),
          f"the felt offsets are recorded: worst {worst:.2f} mm from the goals; on-axis samples 0")
    run(heft, "fit", str(study / "responses.csv"), "--out", str(out / "afitted.json"))
    fitted = json.loads((out / "afitted.json").read_text())
    check("offset" in fitted, "heft fit on it writes the model's offset output")


def user_study(heft, out, browser):
    designs = []
    for k, size in enumerate(["300x160", "480x180", "320x380"]):
        d = out / f"d{k + 1}"
        run(heft, "design", "--target-size", size, "--outline", "paper-frame", "--out", str(d))
        designs.append(str(d))
    study, sim = out / "ustudy", out / "usim"
    run(heft, "study", "new", "--designs", *designs, "--out", str(study), "--choice-repetitions", "2",
        "--trial-time", "10", "--break-every", "0", "--no-reference")
    run(heft, "study", "simulate", str(study), "--participants", "1", "--out", str(sim))
    simulated = {int(r["trial"]): r for r in read_csv(sim / "choices.csv")}
    server, url = serve(heft, study, tls_dir=out / "tls")
    try:
        check(url.startswith("https://"), f"the user study is served over HTTPS: {url}")
        tls_pinned(url, out / "tls", server.fingerprint)
        cctx = browser.new_context(ignore_https_errors=True)
        console = cctx.new_page()
        console.goto(f"{url}/study/console")
        console.wait_for_function("() => document.getElementById('tls').dataset.sha256 !== undefined")
        check(console.get_attribute("#tls", "data-sha256") == server.fingerprint,
              "the console shows the certificate's fingerprint")
        console.fill("#participant", "S01")
        console.click("#start")
        cfg = {"kind": "user-study", "goals": {}, "offsets": {}, "tolerance": 0, "hold": [],
               "choices": {t: r["chosen"] for t, r in simulated.items()}}
        ctx, page = headset(browser, url)
        enter(page, cfg)
        wait_until("the user study done", lambda: step_of(page) == "done", 120)
        check(page.evaluate("() => window.isSecureContext"), "the headset page is a secure context over HTTPS")
        ctx.close()
        pilot(browser, url, console, simulated_s02(heft, study, out))
        cctx.close()
    finally:
        server.terminate()
        server.wait()
    rows = [r for r in read_csv(study / "choices.csv") if r["participant"] == "S01"]
    check(len(rows) == 6 and all(r["chosen"] == simulated[int(r["trial"])]["chosen"] for r in rows),
          "the user study recorded the simulated participant's picks, each trial once")
    pilot_rows = [r for r in read_csv(study / "choices.csv") if r["participant"] == "S02"]
    check(len(pilot_rows) == 6 and all(r["mode"] == "pilot" for r in pilot_rows),
          "the desktop pilot's 6 answers are marked pilot")
    text = run(heft, "study", "report", str(study))
    print(text.strip())
    ids = ["T1", "T2", "T3"]
    expected = {(s, c): 0 for s in ids for c in ids}
    for r in read_csv(study / "choices.csv"):
        expected[(r["shown"], r["chosen"])] += 1
    got = read_csv(study / "report" / "confusion.csv")
    ok = True
    for r in got:
        total = sum(expected[(r["shown"], c)] for c in ids)
        for c in ids:
            want = 100.0 * expected[(r["shown"], c)] / total if total else 0.0
            ok &= abs(float(r[f"{c}_percent"]) - want) < 0.06
    check(ok and len(got) == 3, "heft study report's matrix is the simulated Table 3")
    svg = etree.parse(str(study / "report" / "confusion.svg"))
    cells = svg.getroot().findall(".//{http://www.w3.org/2000/svg}rect[@class='cell']")
    check(len(cells) == 9 and all(abs(float(c.get("data-percent")) - float(
        next(r for r in got if r["shown"] == c.get("data-shown"))[f"{c.get('data-picked')}_percent"])) < 0.06
        for c in cells), "the heat map's cells are the matrix")


def tls_pinned(url, tls_dir, fingerprint):
    """The server's certificate, verified by Python's TLS (OpenSSL) against
    the pinned cert.pem for localhost, is the one whose fingerprint it printed."""
    port = int(url.rsplit(":", 1)[1])
    ctx = ssl.create_default_context(cafile=str(tls_dir / "cert.pem"))
    with socket.create_connection(("127.0.0.1", port)) as raw:
        with ctx.wrap_socket(raw, server_hostname="localhost") as tls:
            der = tls.getpeercert(binary_form=True)
            tls.sendall(b"GET /api/study HTTP/1.1\r\nHost: localhost\r\nConnection: close\r\n\r\n")
            answer = b""
            while chunk := tls.recv(65536):
                answer += chunk
    got = ":".join(f"{b:02X}" for b in hashlib.sha256(der).digest())
    check(got == fingerprint, f"OpenSSL verifies the pinned certificate, SHA-256 {got[:23]}…")
    check(answer.startswith(b"HTTP/1.1 200") and b'"kind":"user-study"' in answer,
          "and reads the study over it")


def simulated_s02(heft, study, out):
    """The picks of a second simulated participant for the pilot."""
    sim = out / "usim2"
    run(heft, "study", "simulate", str(study), "--participants", "2", "--out", str(sim))
    return {int(r["trial"]): r["chosen"] for r in read_csv(sim / "choices.csv") if r["participant"] == "S02"}


def pilot(browser, url, console, picks):
    """A desktop pilot with the keyboard: arrows choose, Enter confirms."""
    console.fill("#participant", "S02")
    console.click("#start")
    ctx = browser.new_context(viewport={"width": 960, "height": 600}, ignore_https_errors=True)
    page = ctx.new_page()
    page.goto(f"{url}/study")
    page.click("#pilot")
    check(page.is_visible("#pilot-badge"), "the pilot is marked on the page")
    for _ in range(200):
        s = page.evaluate("() => window.heftStudy.state.step")
        if s and s["step"] == "done":
            break
        if not s or s["step"] != "trial" or page.evaluate("() => !!window.heftStudy.state.pending"):
            time.sleep(0.1)
            continue
        want = s["choices"].index(picks[s["trial"]])
        while page.evaluate("() => window.heftStudy.state.selection") != want:
            page.keyboard.press("ArrowRight")
        page.keyboard.press("Enter")
        page.wait_for_function(f"() => !window.heftStudy.state.step || window.heftStudy.state.step.trial !== {s['trial']}")
    check(page.evaluate("() => window.heftStudy.state.step.step") == "done", "the pilot answered every trial")
    # The console ends the session: the page is told.
    console.click("#end")
    page.wait_for_function("() => window.heftStudy.state.step && window.heftStudy.state.step.step === 'ended'"
                           " || (document.getElementById('message').textContent || '').includes('ended')",
                           timeout=10_000)
    check(True, "end: the page shows the session ended")
    ctx.close()


def main():
    heft, out = sys.argv[1], pathlib.Path(sys.argv[2])
    if out.exists():
        subprocess.run(["rm", "-rf", str(out)], check=True)
    out.mkdir(parents=True)
    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path=CHROMIUM, args=ARGS, headless=True)
        calibration(heft, out, browser)
        asymmetric(heft, out, browser)
        user_study(heft, out, browser)
        browser.close()
    print(f"study: {passed} passed, {failed} failed")
    sys.exit(1 if failed else 0)


if __name__ == "__main__":
    main()
