// The experimenter's console of heft's study: polls the overview, sends
// the console's actions. Every decision is the server's.
const $ = (id) => document.getElementById(id);

async function post(action, extra = {}) {
  const r = await fetch("/api/study/control", {
    method: "POST",
    headers: { "Content-Type": "application/json" },
    body: JSON.stringify({ action, ...extra }),
  });
  const v = await r.json();
  if (!r.ok) { $("error").textContent = v.error; return; }
  $("error").textContent = "";
  show(v);
}

function cell(tr, text) {
  const td = document.createElement("td");
  td.textContent = text;
  tr.appendChild(td);
}

function answerText(a) {
  if (a.answer === "size") return `${a.length_mm.toFixed(0)} x ${a.width_mm.toFixed(0)} mm`;
  if (a.answer === "choice") return a.chosen;
  return "—";
}

function show(o) {
  const s = o.step;
  const hand = $("handover"), detail = $("detail");
  hand.dataset.step = s.step;
  if (s.step === "trial") {
    hand.textContent = o.kind === "calibration"
      ? `hand over ${s.item}` : `show ${s.item}'s shape (${s.shape_mm[0].toFixed(0)} x ${s.shape_mm[1].toFixed(0)} mm)`;
    hand.dataset.item = s.item;
    detail.textContent = `${s.participant}: trial ${s.trial} of ${s.of}` +
      (s.start ? `, starts at ${s.start}` : "") + `, repetition ${s.repetition}, ${s.remaining_s.toFixed(0)} s left`;
  } else {
    delete hand.dataset.item;
    const words = {
      waiting: () => "no participant started",
      reference: () => `${s.participant}: hand over the reference controller`,
      break: () => `${s.participant}: break, ${s.remaining_s.toFixed(0)} s left`,
      paused: () => `${s.participant}: paused`,
      done: () => `${s.participant}: every trial answered`,
      ended: () => `${s.participant}: session ended`,
    };
    hand.textContent = words[s.step] ? words[s.step]() : s.step;
    detail.textContent = "";
  }
  const pb = $("participants").querySelector("tbody");
  pb.replaceChildren();
  for (const p of o.participants) {
    const tr = document.createElement("tr");
    tr.dataset.participant = p.participant;
    cell(tr, p.participant); cell(tr, p.answered); cell(tr, p.of);
    cell(tr, p.timed_out); cell(tr, p.skipped);
    cell(tr, p.claimed ? `held (${p.mode})` : (p.mode ? `left (${p.mode})` : "—"));
    pb.appendChild(tr);
  }
  const rb = $("recent").querySelector("tbody");
  rb.replaceChildren();
  for (const r of o.recent) {
    const tr = document.createElement("tr");
    cell(tr, r.participant); cell(tr, r.trial); cell(tr, r.item);
    cell(tr, answerText(r.answer)); cell(tr, r.time_s.toFixed(1)); cell(tr, r.status);
    rb.appendChild(tr);
  }
  $("datafile").textContent = `(the study folder's ${o.data_file})`;
  $("data-warning").textContent = o.data_file_error || "";
}

async function poll() {
  try {
    const r = await fetch("/api/study/overview");
    const v = await r.json();
    if (!r.ok) { $("error").textContent = v.error; return; }
    show(v);
  } catch (e) {
    $("error").textContent = `the server does not answer: ${e}`;
  }
}

$("start").onclick = () => post("start", { participant: $("participant").value.trim() });
$("pause").onclick = () => post("pause");
$("resume").onclick = () => post("resume");
$("skip").onclick = () => post("skip");
$("redo").onclick = () => post("redo");
$("end").onclick = () => post("end");
fetch("/api/study").then((r) => r.json()).then((s) => {
  $("tls").textContent = s.tls_sha256
    ? `HTTPS: the headset must be shown this certificate, SHA-256 ${s.tls_sha256}`
    : "HTTP: a headset reaches the page only as localhost (adb reverse), or start heft serve with --tls";
  $("tls").dataset.sha256 = s.tls_sha256 || "";
});
poll();
setInterval(poll, 1000);
