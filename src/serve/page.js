// The model explorer page (src/serve/page.rs): posts the form to /api/compute on every change
// and fills the result sections. Errors go next to their field or result; the last good
// results stay on the page. It listens to /api/events (src/serve/live.rs): a new model reloads
// the form and recomputes, the errors of the model's files are shown above the results until a
// fixed file clears them. Written for this project; no library.
"use strict";

// A number as text with `digits` significant digits, by the one rule of every view, Rust's
// `significant` (mbody-core/src/display.rs; tests/views_rounding.rs compares both): fixed notation when the rounded value v has 1e-3 <= |v| < 1e6
// (every digit before the point is shown, so a large value may show more digits than asked),
// else "d.ddde-N" (no "+" in the exponent). The rounding is that of the binary value's exact
// decimal expansion, ties away from zero (toExponential and toFixed); the exponent is the
// rounded value's, so 9.9995 to 3 digits is "10.0", not "10.00". Exact zero (either sign) is
// "0"; a missing value (null, undefined) is "-"; NaN is "NaN" and infinities "inf", "-inf".
// It is global (a function of the script's top level) so that tests can call it in the page.
function significant(x, digits) {
  if (x === null || x === undefined) return "-";
  if (Number.isNaN(x)) return "NaN";
  if (!Number.isFinite(x)) return x > 0 ? "inf" : "-inf";
  if (x === 0) return "0";
  const d = Math.min(100, Math.max(1, Math.round(digits)));
  const [mantissa, exponent] = x.toExponential(d - 1).split("e");
  const e = Number(exponent);
  if (e >= -3 && e < 6) return x.toFixed(Math.max(0, d - 1 - e));
  return mantissa + "e" + e;
}

(function () {
  const form = document.getElementById("parameters");
  const status = document.getElementById("status");
  const modeSelect = document.getElementById("mode-select");
  const signalSelect = document.getElementById("signal-select");
  let sequence = 0;
  let last = null;
  let selectedMode = null;

  function el(tag, attrs, text) {
    const e = document.createElement(tag);
    for (const [k, v] of Object.entries(attrs || {})) e.setAttribute(k, v);
    if (text !== undefined && text !== null) e.textContent = String(text);
    return e;
  }

  function table(header, rows, numeric) {
    const t = el("table");
    const head = el("thead");
    const tr = el("tr");
    header.forEach((h) => tr.appendChild(el("th", {}, h)));
    head.appendChild(tr);
    t.appendChild(head);
    const body = el("tbody");
    rows.forEach((r) => {
      const row = el("tr");
      r.forEach((c, j) => row.appendChild(el("td", numeric[j] ? { class: "num" } : {}, c)));
      body.appendChild(row);
    });
    t.appendChild(body);
    return t;
  }

  function request() {
    const parameters = {};
    const body = { parameters: parameters };
    form.querySelectorAll("input").forEach((input) => {
      if (input.dataset.kind === "parameter") parameters[input.name] = input.value;
      else body[input.name] = input.value;
    });
    if (signalSelect.value) body.signal = signalSelect.value;
    return body;
  }

  function clearErrors() {
    document.querySelectorAll(".error").forEach((e) => (e.textContent = ""));
    form.querySelectorAll("input.invalid").forEach((i) => {
      i.classList.remove("invalid");
      i.removeAttribute("aria-invalid");
    });
  }

  function showErrors(fields, results) {
    for (const [name, message] of Object.entries(fields || {})) {
      const slot = document.getElementById("e-" + name);
      const input = document.getElementById("f-" + name);
      if (slot) slot.textContent = message;
      if (input) {
        input.classList.add("invalid");
        input.setAttribute("aria-invalid", "true");
      }
    }
    for (const [name, message] of Object.entries(results || {})) {
      const slot = document.getElementById("r-" + name) || document.getElementById("r-general");
      slot.textContent = message;
    }
  }

  function renderEquilibrium(eq) {
    const box = document.getElementById("equilibrium");
    box.replaceChildren();
    const rows = eq.coordinates.map((c) => [
      c.name, significant(c.value, 6), c.unit, significant(c.reference, 4), c.pinned ? "pinned" : "", c.doc,
    ]);
    box.appendChild(table(["coordinate", "value", "unit", "reference", "", "meaning"], rows,
      [false, true, false, true, false, false]));
    box.appendChild(el("p", { class: "hint" },
      "Newton–Raphson: " + eq.iterations + " iterations, residual " + significant(eq.residual, 3) + "."));
  }

  function renderStability(s) {
    const box = document.getElementById("stability");
    box.replaceChildren();
    // An equilibrium whose contacts would have to pull is no rest on the ground, whatever K says.
    const label = s.on_ground === false ? "NOT RESTING ON THE GROUND" : (s.stable ? "Stable" : "UNSTABLE");
    const verdict = el("p", { class: "verdict " + (s.stable ? "stable" : "unstable") }, label);
    verdict.id = "verdict";
    box.appendChild(verdict);
    box.appendChild(el("p", {}, s.static));
    box.appendChild(el("p", {}, s.dynamic));
  }

  function selectMode(index) {
    if (!last) return;
    selectedMode = index;
    modeSelect.value = String(index);
    document.querySelectorAll("#modes tbody tr").forEach((tr) => {
      tr.classList.toggle("selected", Number(tr.dataset.mode) === index);
    });
    // The SVG comes from the server, which escapes every text in it.
    const box = document.getElementById("animation");
    box.innerHTML = last.animations[index] || "";
    startAnimation(box);
  }

  // The mode animation: every element of the picture's moving group carries its frames in
  // data-points, data-cx, ... attributes ("frame;frame;…", numbers separated by spaces or
  // commas); one cycle takes data-period seconds, interpolated linearly between frames.
  const ANIMATED = ["points", "cx", "cy", "x1", "y1", "x2", "y2"];
  let animation = null;

  function startAnimation(box) {
    const svg = box.querySelector("svg.mode-animation");
    animation = null;
    if (!svg) return;
    const items = [];
    svg.querySelectorAll("g.moving > *").forEach((e) => {
      ANIMATED.forEach((name) => {
        const text = e.getAttribute("data-" + name);
        if (!text) return;
        const frames = text.split(";").map((f) => f.trim().split(/[ ,]+/).map(Number));
        if (frames.length > 1) items.push({ e: e, name: name, frames: frames });
      });
    });
    const period = 1000 * Number(svg.dataset.period || 2);
    animation = { items: items, period: period, start: performance.now() };
  }

  function tick(now) {
    requestAnimationFrame(tick);
    if (animation) {
      // The frame time can be a little before the start taken in startAnimation.
      const elapsed = Math.max(0, now - animation.start);
      const phase = (elapsed % animation.period) / animation.period;
      animation.items.forEach((it) => {
        const n = it.frames.length - 1;
        const k = Math.min(Math.floor(phase * n), n - 1);
        const f = phase * n - k;
        const a = it.frames[k];
        const b = it.frames[k + 1];
        const v = a.map((x, i) => x + f * (b[i] - x));
        if (it.name === "points") {
          const pairs = [];
          for (let i = 0; i + 1 < v.length; i += 2) {
            pairs.push(v[i].toFixed(2) + "," + v[i + 1].toFixed(2));
          }
          it.e.setAttribute("points", pairs.join(" "));
        } else {
          it.e.setAttribute(it.name, v[0].toFixed(2));
        }
      });
    }
  }
  requestAnimationFrame(tick);

  function renderModes(r) {
    const box = document.getElementById("modes");
    box.replaceChildren();
    const rows = r.modes.map((m) => [
      m.number,
      m.kind === "elastic" ? significant(m.frequency_hz, 5) : (m.kind === "rigid" ? "0" : "unstable"),
      m.kind === "elastic" ? significant(m.omega, 5) : "-",
      m.kind,
      m.modal_zeta === null ? "-" : significant(m.modal_zeta, 3),
      m.exact ? significant(m.exact.zeta, 3) : "-",
      m.exact ? significant(m.exact.damped_frequency_hz, 5) : "-",
      m.energy.length
        ? m.energy.map((e) => e.coordinate + " " + Math.round(100 * e.share) + "%").join(", ")
        : "moves " + m.moves.map((c) => c.coordinate).join(", "),
    ]);
    const t = table(["mode", "f (Hz)", "ω (rad/s)", "kind", "modal ζ", "exact ζ",
      "damped f (Hz)", "strain energy mostly in"], rows,
    [true, true, true, false, true, true, true, false]);
    t.querySelectorAll("tbody tr").forEach((tr, i) => {
      tr.dataset.mode = String(i);
      tr.dataset.energy = r.modes[i].energy.length ? r.modes[i].energy[0].coordinate : "";
      tr.addEventListener("click", () => selectMode(i));
    });
    box.appendChild(t);
    box.appendChild(el("p", { class: "hint" },
      "Modal ζ = φᵀCφ/(2ωm) treats C as proportional; exact ζ = −Re λ/|λ| of the damped pole " +
      "nearest the modal prediction. Non-proportionality of C: " +
      significant(r.stability.non_proportionality, 3) + "."));
    modeSelect.replaceChildren();
    r.modes.forEach((m, i) => {
      const label = "mode " + m.number + (m.kind === "elastic" ? ": " + significant(m.frequency_hz, 4) +
        " Hz" : ": " + m.kind);
      modeSelect.appendChild(el("option", { value: String(i) }, label));
    });
    let pick = selectedMode;
    if (pick === null || pick >= r.modes.length) {
      pick = Math.max(0, r.modes.findIndex((m) => m.kind === "elastic"));
    }
    selectMode(pick);
    document.getElementById("configuration").innerHTML = r.configuration || "";
  }

  function renderSteps(s) {
    const box = document.getElementById("steps");
    box.replaceChildren();
    const keep = signalSelect.value;
    signalSelect.replaceChildren();
    s.signals.forEach((name) => signalSelect.appendChild(el("option", { value: name }, name)));
    signalSelect.value = s.signal || keep;
    signalSelect.disabled = s.signals.length === 0;
    if (!s.applies) {
      box.appendChild(el("p", { class: "note" }, "The model has no inputs: no step responses."));
      return;
    }
    if (s.error) box.appendChild(el("p", { class: "error" }, s.error));
    if (s.cases.length === 0) box.appendChild(el("p", { class: "note" }, "No speeds given."));
    s.cases.forEach((c) => {
      const fig = el("figure", { class: "step-case" });
      const head = "step " + significant(c.height, 3) + " m at " + significant(c.speed, 3) + " m/s" +
        (c.delay === null ? "" : ", second input delayed " + significant(c.delay, 4) + " s");
      fig.appendChild(el("figcaption", {}, head));
      if (c.plot) {
        const plot = el("div", { class: "step-plot" });
        plot.innerHTML = c.plot;
        fig.appendChild(plot);
      } else {
        fig.appendChild(el("p", { class: "note" }, "Step response not computed."));
      }
      (c.notes || []).forEach((w) => fig.appendChild(el("p", { class: "note" }, w)));
      c.warnings.forEach((w) => fig.appendChild(el("p", { class: "note" }, w)));
      box.appendChild(fig);
    });
    (s.comparison || []).forEach((t) => box.appendChild(el("p", { class: "comparison" }, t)));
  }

  // The ride comfort (a section only when the study has a comfort point): a_w per speed and
  // road class, its reading on the ISO 2631-1 scale and the linear model's caveat.
  function renderComfort(c) {
    const box = document.getElementById("comfort");
    if (!box) return;
    box.replaceChildren();
    if (!c) return;
    if (c.not_computed) {
      box.appendChild(el("p", { class: "note" }, "Not computed: " + c.not_computed + "."));
      return;
    }
    [c.table, c.unweighted].forEach((t) => {
      const tab = table(t.header, t.rows, t.header.map((_, j) => true));
      tab.insertBefore(el("caption", {}, t.title), tab.firstChild);
      box.appendChild(tab);
    });
    (c.interpretation || []).forEach((t) => box.appendChild(el("p", { class: "comparison" }, t)));
    if (c.caveat) box.appendChild(el("p", { class: "note" }, c.caveat));
  }

  // The suspension kinematics (a section only when the study asks for a sweep): what the
  // curves say, the table over the travel and the plots against the wheel travel.
  function renderKinematics(k) {
    const box = document.getElementById("kinematics");
    if (!box) return;
    box.replaceChildren();
    if (!k) return;
    if (k.not_computed) {
      box.appendChild(el("p", { class: "note" }, "Not computed: " + k.not_computed + "."));
      return;
    }
    k.sentences.forEach((t) => box.appendChild(el("p", { class: "comparison" }, t)));
    const tab = table(k.table.header, k.table.rows, k.table.header.map(() => true));
    tab.insertBefore(el("caption", {}, k.table.title), tab.firstChild);
    box.appendChild(tab);
    const pictures = el("div", { class: "pictures" });
    k.plots.forEach((p) => {
      const fig = el("figure", { class: "kinematics-plot" });
      const plot = el("div", { class: "step-plot" });
      plot.innerHTML = p.svg;
      fig.appendChild(plot);
      fig.appendChild(el("figcaption", {}, p.caption));
      pictures.appendChild(fig);
    });
    box.appendChild(pictures);
  }

  // The parameter sensitivities: how the ranges were taken, then per mode (and per comfort
  // speed) a select of the rankings with the chosen one's tornado chart and table.
  let selectedRanking = 0;
  function renderSensitivities(s) {
    const box = document.getElementById("sensitivities");
    if (!box) return;
    box.replaceChildren();
    if (!s) return;
    if (s.not_computed) {
      s.sentences.forEach((t) => box.appendChild(el("p", { class: "note" }, t)));
      return;
    }
    s.sentences.forEach((t) => box.appendChild(el("p", { class: "comparison" }, t)));
    if (s.rankings.length === 0) return;
    if (selectedRanking >= s.rankings.length) selectedRanking = 0;
    const label = el("label", { for: "sensitivity-select" }, "Result");
    const select = el("select", { id: "sensitivity-select" });
    s.rankings.forEach((r, i) => {
      const o = el("option", { value: String(i) }, r.title);
      if (i === selectedRanking) o.selected = true;
      select.appendChild(o);
    });
    const p = el("p");
    p.appendChild(label);
    p.appendChild(document.createTextNode(" "));
    p.appendChild(select);
    box.appendChild(p);
    const shown = el("div", { id: "sensitivity-ranking" });
    box.appendChild(shown);
    function show(i) {
      selectedRanking = i;
      const r = s.rankings[i];
      shown.replaceChildren();
      if (r.chart) {
        const fig = el("figure", { class: "sensitivity-chart" });
        const plot = el("div", { class: "step-plot" });
        plot.innerHTML = r.chart;
        fig.appendChild(plot);
        shown.appendChild(fig);
      }
      const t = r.table;
      const tab = table(t.header, t.rows, t.header.map((_, j) => j === 0 || j >= 4));
      tab.insertBefore(el("caption", {}, t.title), tab.firstChild);
      shown.appendChild(tab);
    }
    select.addEventListener("change", () => show(Number(select.value)));
    show(selectedRanking);
  }

  function render(r) {
    last = r;
    renderEquilibrium(r.equilibrium);
    renderStability(r.stability);
    renderModes(r);
    renderSteps(r.steps);
    renderComfort(r.comfort);
    renderKinematics(r.kinematics);
    renderSensitivities(r.sensitivities);
  }

  async function compute() {
    const mine = ++sequence;
    status.textContent = "Computing…";
    status.classList.remove("stale");
    let reply;
    let body;
    try {
      reply = await fetch("/api/compute", {
        method: "POST",
        headers: { "Content-Type": "application/json" },
        body: JSON.stringify(request()),
      });
      body = await reply.json();
    } catch (e) {
      if (mine !== sequence) return;
      clearErrors();
      showErrors({}, { general: "The server did not answer: " + e });
      status.textContent = "Not computed; the results shown are the last good ones.";
      status.classList.add("stale");
      return;
    }
    if (mine !== sequence) return;
    clearErrors();
    if (reply.ok) {
      render(body);
      status.textContent = "Recomputed in " + significant(body.server_ms, 3) + " ms of server time (" +
        significant(body.analyses_ms, 3) + " ms analyses).";
      status.dataset.serverMs = String(body.server_ms);
      document.body.dataset.computed = String(mine);
      return;
    }
    showErrors(body.field_errors, body.result_errors);
    if (body.error) showErrors({}, { general: body.error });
    status.textContent = (last ? "Not recomputed: fix the marked values. The results shown are " +
      "those of the last good values." : "Not computed: fix the marked values.");
    status.classList.add("stale");
    document.body.dataset.failed = String(mine);
  }

  let timer = null;
  function soon() {
    clearTimeout(timer);
    timer = setTimeout(compute, 120);
  }

  form.addEventListener("submit", (e) => {
    e.preventDefault();
    clearTimeout(timer);
    compute();
  });
  form.addEventListener("change", soon);
  // On the form, not the button: a new model replaces the form's contents.
  form.addEventListener("click", (e) => {
    if (e.target.id !== "reset") return;
    form.querySelectorAll("input").forEach((i) => (i.value = i.dataset.default));
    clearTimeout(timer);
    compute();
  });

  // The errors of the model's files: location, message and the compiler's text with the line
  // and the caret. An empty list hides the section.
  function showDiagnostics(list) {
    const box = document.getElementById("diagnostics");
    box.replaceChildren();
    list.forEach((d) => {
      const item = el("div", { class: "diagnostic" });
      const where = d.line ? d.file + ":" + d.line + ":" + d.column : d.file;
      const head = el("p");
      head.appendChild(el("span", { class: "location" }, where));
      head.appendChild(document.createTextNode(": " + d.message));
      item.appendChild(head);
      item.appendChild(el("pre", {}, d.rendered));
      box.appendChild(item);
    });
    document.getElementById("diagnostics-section").hidden = list.length === 0;
    document.body.dataset.diagnostics = String(list.length);
  }

  // A new model: the form and header of the page the server serves now replace these; the
  // values typed (those that differ from their default) stay where the field still exists.
  let reloads = 0;
  async function reloadModel(version) {
    const mine = ++reloads;
    let text;
    try {
      const reply = await fetch("/");
      text = await reply.text();
    } catch (e) {
      return;
    }
    if (mine !== reloads) return;
    const doc = new DOMParser().parseFromString(text, "text/html");
    const fresh = doc.getElementById("parameters");
    const header = doc.querySelector("header");
    if (!fresh || !header) return;
    const typed = new Map();
    form.querySelectorAll("input").forEach((i) => {
      if (i.value !== i.dataset.default) typed.set(i.name, i.value);
    });
    form.replaceChildren(...Array.from(fresh.childNodes, (n) => document.importNode(n, true)));
    form.querySelectorAll("input").forEach((i) => {
      if (typed.has(i.name)) i.value = typed.get(i.name);
    });
    document.querySelector("header").replaceWith(document.importNode(header, true));
    document.title = doc.title;
    document.body.dataset.version = String(version);
    clearTimeout(timer);
    compute();
  }

  if (window.EventSource) {
    const events = new EventSource("/api/events");
    events.addEventListener("model", (e) => {
      const version = JSON.parse(e.data).version;
      if (String(version) !== document.body.dataset.version) reloadModel(version);
    });
    events.addEventListener("diagnostics", (e) => showDiagnostics(JSON.parse(e.data).diagnostics));
    events.addEventListener("cleared", () => showDiagnostics([]));
  }
  modeSelect.addEventListener("change", () => selectMode(Number(modeSelect.value)));
  signalSelect.addEventListener("change", () => compute());
  compute();
})();
