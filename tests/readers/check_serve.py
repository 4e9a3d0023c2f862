"""heft serve in real Chromium (Debian's, driven headless by Playwright):
start the server on a free port, load the page, design paper-frame for
300 x 160 and read the predicted size from the page, drag the bound's edge
with the mouse and see the drawing change, drop an OBJ and pick its handle,
download the DXF and the zip and read them back with ezdxf and lib3mf, and
see a bad upload's message on the page, and design the Valve Index, Meta
Quest 3 and HTC Vive controllers' own models (the WebXR input profiles'
GLBs, fetched once with npm into target/xr-profiles) with no handle or bound
given. Screenshots of every step go to OUT_DIR for a person to look at.

Usage: check_serve.py HEFT_BINARY OUT_DIR
"""

import base64
import io
import json
import pathlib
import re
import subprocess
import sys
import zipfile

import ezdxf
import lib3mf
from playwright.sync_api import sync_playwright

CHROMIUM = "/usr/bin/chromium"
# Chromium as root on a closed network: no sandbox, no background traffic.
ARGS = ["--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
        "--disable-background-networking", "--disable-component-update", "--disable-sync"]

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


def size_of(text):
    """'300.1 × 160.0 mm' -> (300.1, 160.0)."""
    m = re.match(r"\s*([\d.]+) × ([\d.]+) mm", text)
    return (float(m.group(1)), float(m.group(2))) if m else None


def wait_designed(page, before_seq):
    """Waits until a design newer than `before_seq` is shown and no request waits."""
    page.wait_for_function(
        "(s) => window.heftState && window.heftState.shown > s && !window.heftState.inFlight "
        "&& !window.heftState.pending", arg=before_seq, timeout=60_000)


def drop_file(page, name, text):
    """Drops a file of `text` called `name` onto the page's drop zone, as a
    user dragging it from their files does."""
    page.evaluate("""([name, text]) => {
        const dt = new DataTransfer();
        dt.items.add(new File([text], name, {type: "model/obj"}));
        document.getElementById("drop").dispatchEvent(
            new DragEvent("drop", {dataTransfer: dt, bubbles: true, cancelable: true}));
    }""", [name, text])


# The WebXR input profiles' controller models: (profile, file, what the
# handle is guessed from). Quest 3's controllers are meta-quest-touch-plus.
XR_ASSETS = "@webxr-input-profiles/assets@1.0.20"
XR_MODELS = [
    ("valve-index", "right.glb", "WebXR controller's grip"),
    ("meta-quest-touch-plus", "right.glb", "its name, 'squeeze', says so"),
    ("htc-vive", "none.glb", "WebXR controller's grip"),
]


def xr_models(cache):
    """The three controllers' GLBs, from the npm package (packed once into
    `cache`, 94 MB; the GLBs extracted beside it)."""
    import tarfile

    cache.mkdir(parents=True, exist_ok=True)
    tgz = cache / "webxr-input-profiles-assets-1.0.20.tgz"
    if not tgz.exists():
        subprocess.run(["npm", "pack", XR_ASSETS, "--silent"], cwd=cache, check=True,
                       stdout=subprocess.DEVNULL, timeout=600)
    out = []
    with tarfile.open(tgz) as t:
        for profile, name, why in XR_MODELS:
            path = cache / f"{profile}-{name}"
            if not path.exists():
                data = t.extractfile(f"package/dist/profiles/{profile}/{name}").read()
                path.write_bytes(data)
            out.append((path, why))
    return out


def drop_bytes(page, name, data):
    """Drops a binary file onto the drop zone."""
    page.evaluate("""([name, b64]) => {
        const bin = Uint8Array.from(atob(b64), (c) => c.charCodeAt(0));
        const dt = new DataTransfer();
        dt.items.add(new File([bin], name, {type: "model/gltf-binary"}));
        document.getElementById("drop").dispatchEvent(
            new DragEvent("drop", {dataTransfer: dt, bubbles: true, cancelable: true}));
    }""", [name, base64.b64encode(data).decode()])


def shown(page):
    return page.evaluate("window.heftState.shown")


def main():
    heft, out = sys.argv[1], pathlib.Path(sys.argv[2])
    out.mkdir(parents=True, exist_ok=True)
    root = pathlib.Path(__file__).resolve().parents[2]
    server = subprocess.Popen([heft, "serve", "--addr", "127.0.0.1:0"], stdout=subprocess.PIPE, text=True)
    try:
        line = server.stdout.readline()
        url = re.search(r"http://\S+", line).group(0)
        print(f"server: {line.strip()}")
        with sync_playwright() as p:
            browser = p.chromium.launch(executable_path=CHROMIUM, args=ARGS)
            page = browser.new_page(viewport={"width": 1400, "height": 1000}, accept_downloads=True)
            errors = []
            page.on("pageerror", lambda e: errors.append(str(e)))
            page.goto(url)

            # 1. paper-frame with target 300 x 160.
            wait_designed(page, 0)
            s = shown(page)
            page.select_option("#outline", "paper-frame")
            wait_designed(page, s)
            s = shown(page)
            page.fill("#length", "300")
            page.fill("#width", "160")
            page.dispatch_event("#width", "change")
            wait_designed(page, s)
            predicted = size_of(page.text_content("#predicted"))
            target = size_of(page.text_content("#target-size"))
            check(target == (300.0, 160.0), f"the page designs for 300 x 160 (shows {target})")
            check(predicted is not None and abs(predicted[0] - 300) < 1 and abs(predicted[1] - 160) < 1,
                  f"the predicted size on the page is {predicted}")
            page.screenshot(path=str(out / "1-paper-frame-300x160.png"), full_page=True)
            structure = json.loads(page.evaluate("JSON.stringify(window.heftState.last.design.result.structure)"))
            check(structure is not None and structure["safety_factor"] >= 2.0,
                  f"the settled design's plate is analysed and strong: {structure and structure['safety_factor']}")
            s = shown(page)
            page.check("#stress-map")
            wait_designed(page, s)
            paths = page.locator("#drawing #stress-map path").count()
            check(paths >= 2, f"the stress box draws the plate's stress in colour steps ({paths})")
            page.screenshot(path=str(out / "1b-stress-map.png"), full_page=True)
            s = shown(page)
            page.uncheck("#stress-map")
            wait_designed(page, s)
            check(page.locator("#drawing #stress-map").count() == 0, "unticked, the stress map is gone")

            # 1c. A drag of the target's top edge by 10 px, then held still
            # for 20 moves: the length grows by 10 px' worth and no more
            # (the view keeps its scale while the edge is held).
            px_per_mm = page.evaluate("document.querySelector('#drawing svg').getScreenCTM().a")
            box = page.locator("#drawing #target").bounding_box()
            x, y = box["x"] + box["width"] / 2, box["y"]
            before = float(page.input_value("#length"))
            s = shown(page)
            page.mouse.move(x, y)
            page.mouse.down()
            page.mouse.move(x, y - 10)
            for i in range(20):
                page.mouse.move(x, y - 10 - 0.2 * (i % 2))
                page.wait_for_timeout(40)
            held = float(page.input_value("#length"))
            page.mouse.up()
            wait_designed(page, s)
            want = before + 10 / px_per_mm
            check(abs(held - want) <= 1.0,
                  f"a 10 px drag held for 20 moves: length {before:.0f} -> {held:.0f} mm (10 px = {10 / px_per_mm:.1f} mm)")

            # 1f. An emptied or out-of-range field: a message in the page's
            # words beside it, nothing sent.
            n = shown(page)
            for value, words in [("", "length L, mm is empty: give a number from 50 to 700"),
                                 ("99999", "length L, mm 99999 is outside 50 to 700")]:
                page.fill("#length", value)
                page.dispatch_event("#length", "change")
                page.wait_for_timeout(300)
                note = page.locator("#length").locator("xpath=ancestor::label/following-sibling::*[1]")
                said = note.text_content() if note.count() else ""
                check(said == words and shown(page) == n and "design body" not in page.text_content("body"),
                      f"the length field {value!r} is refused beside it: {said!r}")
            s = shown(page)
            page.fill("#length", f"{held:.0f}")
            page.dispatch_event("#length", "change")
            wait_designed(page, s)
            check(page.locator(".field-error").count() == 0, "a good value clears the message")

            # 1g. Undo and redo re-design (the buttons and Ctrl+Z / Ctrl+Shift+Z).
            s = shown(page)
            page.fill("#length", "330")
            page.dispatch_event("#length", "change")
            wait_designed(page, s)
            s = shown(page)
            page.keyboard.press("Control+z")
            wait_designed(page, s)
            undone = (page.input_value("#length"), size_of(page.text_content("#target-size")))
            s = shown(page)
            page.keyboard.press("Control+Shift+z")
            wait_designed(page, s)
            redone = (page.input_value("#length"), size_of(page.text_content("#target-size")))
            check(undone[1] is not None and undone[1][0] == float(undone[0]) and undone[0] != "330"
                  and redone == ("330", (330.0, 160.0)),
                  f"undo returns the previous design and redo the next: {undone}, {redone}")

            # 1d. The drawing stays put while the state above it flips:
            # unreachable, then an error, then back.
            top = page.locator("#drawing").bounding_box()["y"]
            tops = []
            for length, mass in [("700", "150"), ("700", "1"), (f"{held:.0f}", "150")]:
                s = shown(page)
                page.fill("#max-mass", mass)
                page.fill("#length", length)
                page.dispatch_event("#length", "change")
                if mass == "1":
                    page.wait_for_selector("#error.shown")
                    page.wait_for_function("!window.heftState.inFlight && !window.heftState.pending")
                    # 1e. A failed change leaves nothing that looks current.
                    off = page.evaluate("""() => ({
                        check: document.getElementById("check").disabled,
                        links: document.querySelectorAll("#downloads a").length,
                        note: !!document.getElementById("downloads-off"),
                        grey: document.getElementById("drawing").classList.contains("stale"),
                        says: document.getElementById("error").textContent })""")
                    check(off["check"] and off["links"] == 0 and off["note"] and off["grey"]
                          and "last design that worked" in off["says"],
                          f"a failed change greys the drawing, says so, and turns the checks and downloads off: {off}")
                    page.screenshot(path=str(out / "1e-failed-change.png"), full_page=True)
                else:
                    wait_designed(page, s)
                tops.append(page.locator("#drawing").bounding_box()["y"])
            back = page.evaluate("""() => ({check: document.getElementById("check").disabled,
                links: document.querySelectorAll("#downloads a").length,
                grey: document.getElementById("drawing").classList.contains("stale")})""")
            check(not back["check"] and back["links"] > 0 and not back["grey"],
                  f"the next design that works turns them back on: {back}")
            check(all(abs(t - top) < 0.5 for t in tops) and page.text_content("#reach") != "",
                  f"the drawing does not move as reachable, not reachable and an error come and go ({top:.1f}: {tops})")

            # 1g. An asymmetric design: the box, an offset, an outline that allows it;
            # the preview draws the target's and the felt offset.
            s = shown(page)
            page.select_option("#outline", "side-frame")
            page.fill("#length", "260")
            page.fill("#width", "180")
            page.fill("#offset", "25")
            page.check("#asymmetric")
            wait_designed(page, s)
            drawn = page.evaluate("""() => !!document.querySelector('#drawing #target-offset')
                && !!document.querySelector('#drawing #predicted-offset')""")
            check(drawn and "offset     target +25.0 mm" in page.text_content("#report"),
                  "an asymmetric design (side-frame, offset 25 mm) draws its offsets and reports them")
            # Its offset line dragged 10 px to the left: the offset moves by
            # 10 px' worth.
            line = page.evaluate("""() => {
                const svg = document.querySelector('#drawing svg'), l = svg.querySelector('#target-offset');
                const b = l.getBoundingClientRect();
                return [b.x + b.width / 2, b.y + b.height / 2, svg.getScreenCTM().a];
            }""")
            page.mouse.move(line[0], line[1])
            cursor = page.evaluate("document.getElementById('drawing').style.cursor")
            s = shown(page)
            page.mouse.down()
            page.mouse.move(line[0] - 10, line[1])
            page.mouse.up()
            wait_designed(page, s)
            moved = float(page.input_value("#offset"))
            want = 25 - 10 / line[2]
            check(cursor == "ew-resize" and abs(moved - want) <= 1.0 and page.locator("#error").is_hidden(),
                  f"the offset line dragged 10 px: offset 25 -> {moved:.0f} mm (10 px = {10 / line[2]:.1f} mm; cursor {cursor!r})")
            s = shown(page)
            page.uncheck("#asymmetric")
            page.select_option("#outline", "paper-frame")
            wait_designed(page, s)

            # 2. A template in a bound; drag the bound's right edge inwards.
            s = shown(page)
            page.check("input[name=mode][value=template]")
            page.select_option("#template", "sword")
            wait_designed(page, s)
            before_svg = page.inner_html("#drawing")
            before_x1 = float(page.input_value("#bx1"))
            box = page.locator("#bound").bounding_box()
            x, y = box["x"] + box["width"], box["y"] + box["height"] / 2
            page.mouse.move(x - 3, y)
            cursor = page.evaluate("document.getElementById('drawing').style.cursor")
            check(cursor == "ew-resize", f"a draggable edge under the pointer shows a resize cursor ({cursor!r})")
            page.evaluate("""() => {
                window.sawBusy = false;
                new MutationObserver(() => { if (document.getElementById("drawing").classList.contains("busy")) window.sawBusy = true; })
                    .observe(document.getElementById("drawing"), {attributes: true, attributeFilter: ["class"]});
            }""")
            s = shown(page)
            page.mouse.move(x, y)
            page.mouse.down()
            for i in range(1, 9):
                page.mouse.move(x - 2 * i, y)
                page.wait_for_timeout(30)
            page.mouse.up()
            wait_designed(page, s)
            after_x1 = float(page.input_value("#bx1"))
            after_svg = page.inner_html("#drawing")
            check(after_x1 < before_x1 - 5, f"the drag moved the bound's x max from {before_x1} to {after_x1}")
            check(after_svg != before_svg, "the drawing changed after the drag")
            check(page.evaluate("window.sawBusy") and "busy" not in (page.get_attribute("#drawing", "class") or ""),
                  "the drawing is marked busy while the settled design computes, and not after")
            check(page.locator("#download-step").count() == 1, "every format is in the links, STEP too")
            check(page.locator("#error").is_hidden(), "no error after the drag")
            bound = json.loads(page.evaluate("JSON.stringify(window.heftState.last.design.request.target_source.bound_mm)"))
            check(abs(bound[1] - after_x1) < 0.51, f"the design was made for the dragged bound {bound}")
            page.screenshot(path=str(out / "2-bound-dragged.png"), full_page=True)

            # 3. Drop an OBJ onto the page and pick its handle.
            obj = (root / "fixtures/models/sword.obj").read_text()
            s = shown(page)
            drop_file(page, "sword.obj", obj)
            page.wait_for_function("document.querySelectorAll('#handle-node option').length >= 3")
            parts = page.eval_on_selector_all(
                "#handle-node option", "os => os.map(o => o.value).filter(v => v && !v.startsWith('\\u0000'))")
            check(sorted(parts) == ["Blade", "Grip", "Guard"], f"the page lists the model's parts {parts}")
            wait_designed(page, s)
            info = page.text_content("#model-info")
            check(page.input_value("#handle-node") == "Grip" and "its name, 'Grip', says so" in info,
                  f"the handle is guessed from the part names and shown to confirm: {info!r}")
            s = shown(page)
            page.select_option("#handle-node", "Grip")
            wait_designed(page, s)
            for field, value in [("#bx0", "-100"), ("#bx1", "100"), ("#by0", "-60"), ("#by1", "220")]:
                s = shown(page)
                page.fill(field, value)
                page.dispatch_event(field, "change")
                wait_designed(page, s)
            last = page.evaluate("window.heftState.last.design")
            check(last["request"]["target_source"]["bound_mm"] == [-100, 100, -60, 220],
                  f"the typed bound is the design's {last['request']['target_source']['bound_mm']}")
            report = page.text_content("#report")
            check("sword.obj" in report, "the report names the dropped model")
            check(page.locator("#error").is_hidden(), "no error after the model's design")
            page.screenshot(path=str(out / "3-model-dropped.png"), full_page=True)

            # 4. Downloads, read back by the independent readers.
            with page.expect_download() as d:
                page.click("#download-dxf")
            dxf_path = out / "controller.dxf"
            d.value.save_as(dxf_path)
            doc = ezdxf.readfile(dxf_path)
            inner = sum(1 for e in doc.modelspace() if e.dxf.layer == "CUT_INNER")
            outer = sum(1 for e in doc.modelspace() if e.dxf.layer == "CUT_OUTER")
            cuts = len(last["cut"]["holes"]) + len(last["cut"]["balls"])
            check(outer == 1 and inner == cuts and cuts > 0,
                  f"the DXF reads in ezdxf: {outer} outer cut, {inner} inner cuts for {cuts} holes and sockets")
            with page.expect_download() as d:
                page.click("#download-zip")
            zip_path = out / "heft-design.zip"
            d.value.save_as(zip_path)
            z = zipfile.ZipFile(zip_path)
            names = set(z.namelist())
            check({"controller.dxf", "controller.svg", "controller.stl", "controller.3mf", "assembly.pdf",
                   "design.json", "preview.svg"} <= names, f"the zip holds every file {sorted(names)}")
            design = json.loads(z.read("design.json"))
            check(design["request"]["target_source"]["name"] == "sword.obj", "the zip's design.json is the model's design")
            tmf = out / "controller.3mf"
            tmf.write_bytes(z.read("controller.3mf"))
            wrapper = lib3mf.get_wrapper()
            model = wrapper.CreateModel()
            model.QueryReader("3mf").ReadFromFile(str(tmf))
            objects = model.GetObjects()
            count = 0
            while objects.MoveNext():
                count += 1
            check(count >= 1, f"the zip's 3MF reads in lib3mf ({count} objects)")
            ezdxf.read(io.StringIO(z.read("controller.dxf").decode()))

            # 5. The checks on the page.
            page.click("#check")
            page.wait_for_selector("#checks:not([hidden])")
            check("margin" in page.text_content("#checks"), "the check table is shown")

            # 5b. The drop zone by keyboard.
            page.check("input[name=mode][value=model]")
            # The file input's click is what opens the chooser; it is recorded
            # (and the chooser itself not opened, which headless Chromium may
            # hold back).
            page.evaluate("""() => { window.choose = 0; document.getElementById("model-file")
                .addEventListener("click", (e) => { window.choose += 1; e.preventDefault(); }); }""")
            page.focus("#drop")
            page.keyboard.press("Enter")
            page.keyboard.press(" ")
            check(page.evaluate("window.choose") == 2, "Enter and Space on the drop zone open the file chooser")

            # 6. A bad upload: a clear message on the page.
            drop_file(page, "broken.obj", "v 0 0 0\nf 1 2 99\n")
            page.wait_for_selector("#error.shown")
            message = page.text_content("#error")
            check("broken.obj" in message, f"a bad upload shows its message: {message!r}")
            page.screenshot(path=str(out / "4-bad-upload.png"), full_page=True)
            parts = page.locator("#handle-node option").count()
            check(parts == 0 and page.locator("#view3d").is_hidden() and page.locator("#check").is_disabled(),
                  f"a failed upload clears the previous model (parts left {parts}) and turns the checks off")
            # The sword again, for the next step.
            s = shown(page)
            drop_file(page, "sword.obj", obj)
            wait_designed(page, s)

            # 7. The handle given by a point and axes instead of a part (the
            # README's sword.obj example: --handle 100,-20,5:1,0,0 --normal 0,1,0).
            s = shown(page)
            page.evaluate("""() => {
                document.getElementById("h-point").value = "100,-20,5";
                document.getElementById("h-axis").value = "1,0,0";
                document.getElementById("h-normal").value = "0,1,0";
                const sel = document.getElementById("handle-node");
                sel.value = sel.options[sel.options.length - 1].value;
                sel.dispatchEvent(new Event("change"));
            }""")
            wait_designed(page, s)
            frame = page.evaluate("window.heftState.last.frame")
            check(frame is not None and [round(v) for v in frame["origin_mm"]] == [100, -20, 5]
                  and page.locator("#error").is_hidden(),
                  f"a handle given by a point and axes designs (frame origin {frame and frame['origin_mm']})")
            check(page.text_content("#cost") not in ("", "–"), f"the cost is shown: {page.text_content('#cost')}")

            # 7a. The server restarts on the same address under the open page:
            # the next change reopens a session, sends the model again and
            # designs.
            port = url.rsplit(":", 1)[1].strip("/")
            server.kill()
            server.wait()
            server = subprocess.Popen([heft, "serve", "--addr", f"127.0.0.1:{port}"], stdout=subprocess.PIPE, text=True)
            server.stdout.readline()
            s = shown(page)
            page.fill("#max-mass", "140")
            page.dispatch_event("#max-mass", "change")
            wait_designed(page, s)
            frame = page.evaluate("window.heftState.last.frame")
            check(frame is not None and [round(v) for v in frame["origin_mm"]] == [100, -20, 5]
                  and page.locator("#error").is_hidden(),
                  f"after a server restart the page reconnects and designs its model again (frame {frame and frame['origin_mm']})")

            # 7b. A reload keeps the state: the inputs and the dropped model
            # come back from the browser and are designed anew.
            before = page.evaluate("window.heftState.last.frame")
            page.reload()
            page.wait_for_function("window.heftState && window.heftState.shown > 0 && !window.heftState.inFlight "
                                   "&& !window.heftState.pending", timeout=60_000)
            after = page.evaluate("window.heftState.last && window.heftState.last.frame")
            check(page.is_checked("input[name=mode][value=model]") and after is not None
                  and [round(v) for v in after["origin_mm"]] == [round(v) for v in before["origin_mm"]]
                  and page.locator("#recent option").count() > 1,
                  f"a reload keeps the model, its handle and the recent designs (frame {after and after['origin_mm']})")
            page.screenshot(path=str(out / "5-explicit-handle.png"), full_page=True)

            # 8. The VR controllers' own models, dropped as they come: the
            # handle guessed (by name, else the WebXR grip convention), the
            # bound derived, a design with balls, nothing set by the user.
            for path, why in xr_models(root / "target" / "xr-profiles"):
                s = shown(page)
                drop_bytes(page, path.name, path.read_bytes())
                page.wait_for_function("(n) => window.heftState.upload && window.heftState.upload.name === n",
                                       arg=path.name, timeout=60_000)
                wait_designed(page, s)
                info = page.text_content("#model-info")
                last = page.evaluate("window.heftState.last.design")
                source = last["request"]["target_source"]
                balls = len(last["cut"]["balls"])
                check(why in info and page.locator("#error").is_hidden() and source["name"] == path.name and balls > 0,
                      f"{path.stem}: designs with the guessed handle and the derived bound ({balls} balls; {info[:160]!r})")
                page.screenshot(path=str(out / f"8-{path.stem}.png"), full_page=True)

            # 9. At 1024 × 700 the page does not scroll, the drawing and the
            # main actions are in sight, and every text is 11 px or more.
            small = browser.new_page(viewport={"width": 1024, "height": 700})
            small.on("pageerror", lambda e: errors.append(str(e)))
            small.goto(url)
            wait_designed(small, 0)
            for mode in ["size", "template"]:
                if mode == "template":
                    s = shown(small)
                    small.check("input[name=mode][value=template]")
                    small.select_option("#template", "guitar")
                    wait_designed(small, s)
                m = small.evaluate("""() => {
                  const px = (t) => parseFloat(getComputedStyle(t).fontSize) * t.getScreenCTM().a;
                  const svgText = [...document.querySelectorAll("#drawing svg text, #reach-chart svg text")].map(px);
                  const html = [...document.querySelectorAll("#key li, #caption-lines p, #summary, #actions a, #actions button")]
                    .map((e) => parseFloat(getComputedStyle(e).fontSize));
                  const inView = (id) => { const r = document.getElementById(id).getBoundingClientRect();
                    return r.height > 0 && r.top >= 0 && r.bottom <= innerHeight && r.right <= innerWidth; };
                  const chart = document.querySelector("#reach-chart svg");
                  return {scroll: document.documentElement.scrollHeight, svgText: Math.min(...svgText), html: Math.min(...html),
                          seen: ["drawing", "check", "download-zip", "summary"].every(inView),
                          chart: chart ? chart.getBoundingClientRect().width : 0};
                }""")
                check(m["scroll"] <= 700 and m["seen"], f"{mode} at 1024 x 700: no page scroll ({m['scroll']} px), drawing and actions in sight")
                check(m["svgText"] >= 11 and m["html"] >= 11,
                      f"{mode} at 1024 x 700: drawing text {m['svgText']:.1f} px, page text {m['html']:.1f} px (11 asked)")
                check(m["chart"] >= 200, f"{mode} at 1024 x 700: the reachable-region chart is {m['chart']:.0f} px wide")
                small.screenshot(path=str(out / f"9-{mode}-1024x700.png"))
            small.close()

            # 10. A DNS-rebinding page: another site's name in Host, with a
            # matching Origin, is refused.
            import http.client
            port = int(url.rsplit(":", 1)[1].strip("/"))
            conn = http.client.HTTPConnection("127.0.0.1", port, timeout=30)
            conn.request("POST", "/api/sessions", body=b"", headers={
                "Host": f"evil.example:{port}", "Origin": f"http://evil.example:{port}"})
            r = conn.getresponse()
            body = r.read().decode()
            check(r.status == 403, f"a rebinding Host gets {r.status}: {body[:120]!r}")
            conn.close()

            check(not errors, f"no script errors on the page {errors}")
            browser.close()
    finally:
        server.terminate()
        server.wait()
    print(f"serve: {passed} passed, {failed} failed; screenshots in {out}")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
