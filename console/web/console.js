// The operator console's page: the live image with the overlay, the state as it streams in, the
// last 30 s in plots, and the commands (docs/console.md). No library: the page must work in a
// lab without a network.
"use strict";

const HISTORY_S = 30;
const REDRAW_MS = 200;         // the status and the plots, 5 times a second: enough to read
const FRAME_INTERVAL_MS = 40;  // at most 25 images a second
const BALL_PICK_PX = 12;       // a click this close to a ball selects it
const COIL_COLOURS = ["#e74c3c", "#f1c40f", "#2ecc71", "#3498db", "#9b59b6"];

const params = new URLSearchParams(window.location.search);
const token = params.get("token") || "";

const ferroConsole = {
  state: null,
  framesShown: 0,
  samples: [],
  selectedBall: null,
  pathPx: [],
  lastAnswer: null,
};
window.ferroConsole = ferroConsole;

const $ = (id) => document.getElementById(id);

function withToken(url) {
  return token ? url + (url.includes("?") ? "&" : "?") + "token=" + encodeURIComponent(token) : url;
}

async function post(path, body) {
  const headers = { "Content-Type": "application/json" };
  if (token) headers["Authorization"] = "Bearer " + token;
  const response = await fetch(path, { method: "POST", headers, body: JSON.stringify(body || {}) });
  const answer = await response.json().catch(() => ({ error: "HTTP " + response.status }));
  ferroConsole.lastAnswer = { status: response.status, answer };
  $("message").textContent = answer.error ? answer.error : "";
  return answer;
}

// The image: one request at a time, each asking for an image newer than the one shown (the
// console holds the request until there is one), at most 25 a second; a slow link shows fewer.
let shownCycle = -1;
async function frameLoop() {
  const canvas = $("frame");
  for (;;) {
    const started = performance.now();
    try {
      const headers = token ? { "Authorization": "Bearer " + token } : {};
      const response = await fetch("/api/frame.jpg?after=" + shownCycle, { headers, cache: "no-store" });
      const cycle = Number(response.headers.get("X-Ferro-Cycle"));
      if (response.ok && cycle > shownCycle) {
        const bitmap = await createImageBitmap(await response.blob());
        shownCycle = cycle;
        canvas.width = bitmap.width;
        canvas.height = bitmap.height;
        canvas.getContext("2d").drawImage(bitmap, 0, 0);
        bitmap.close();
        ferroConsole.framesShown += 1;
      }
    } catch (e) {
      // The run ended or the link dropped: keep trying quietly.
    }
    const wait = FRAME_INTERVAL_MS - (performance.now() - started);
    await new Promise((resolve) => setTimeout(resolve, Math.max(wait, 0)));
  }
}

function toImagePx(event) {
  const canvas = $("marks");
  const rect = canvas.getBoundingClientRect();
  const s = ferroConsole.state;
  const w = s ? s.camera.width : canvas.width;
  const h = s ? s.camera.height : canvas.height;
  return [(event.clientX - rect.left) / rect.width * w, (event.clientY - rect.top) / rect.height * h];
}

function deformation() {
  const mode = $("deformation").value;
  if (mode === "none") return undefined;
  const d = { mode, sigma: Number($("sigma").value) };
  if (mode === "fixed") d.angle_deg = Number($("angle").value);
  return d;
}

function mode() { return document.querySelector("input[name=mode]:checked").value; }

function hint() {
  const m = mode();
  if (m === "push") {
    $("hint").textContent = ferroConsole.selectedBall === null
      ? "Click a ball to select it, then click where it should go."
      : "Ball " + ferroConsole.selectedBall + " selected: click its goal.";
  } else if (m === "move") {
    $("hint").textContent = "Click where the droplet should go.";
  } else {
    $("hint").textContent = "Click the points of a path, then 'send path'.";
  }
}

function nearestBall(px) {
  const s = ferroConsole.state;
  if (!s) return null;
  let best = null;
  let bestD = BALL_PICK_PX;
  for (const o of s.objects) {
    const d = Math.hypot(o.px[0] - px[0], o.px[1] - px[1]);
    if (d <= bestD) { best = o.id; bestD = d; }
  }
  return best;
}

async function onClick(event) {
  const px = toImagePx(event);
  const m = mode();
  if (m === "push") {
    const ball = nearestBall(px);
    if (ferroConsole.selectedBall === null || ball !== null) {
      ferroConsole.selectedBall = ball;
      if (ball === null) $("message").textContent = "no ball there";
    } else {
      // The ball's pace is the console's default (the paper's), not the droplet's speed field.
      await post("/api/task", { kind: "transport", ball: ferroConsole.selectedBall, to_px: px });
      ferroConsole.selectedBall = null;
    }
  } else if (m === "move") {
    const task = { kind: "move", to_px: px, speed_mm_s: Number($("speed").value) };
    const d = deformation();
    if (d) task.deformation = d;
    await post("/api/task", task);
  } else {
    ferroConsole.pathPx.push(px);
    $("send-path").disabled = false;
  }
  hint();
  drawMarks();
}

function drawMarks() {
  const canvas = $("marks");
  const s = ferroConsole.state;
  if (s) { canvas.width = s.camera.width; canvas.height = s.camera.height; }
  const g = canvas.getContext("2d");
  g.clearRect(0, 0, canvas.width, canvas.height);
  g.lineWidth = 2;
  if (ferroConsole.selectedBall !== null && s) {
    const o = s.objects.find((b) => b.id === ferroConsole.selectedBall);
    if (o) { g.strokeStyle = "#ff0"; g.beginPath(); g.arc(o.px[0], o.px[1], 9, 0, 2 * Math.PI); g.stroke(); }
  }
  if (ferroConsole.pathPx.length > 0) {
    g.strokeStyle = "#0ff";
    g.beginPath();
    ferroConsole.pathPx.forEach((p, i) => (i === 0 ? g.moveTo(p[0], p[1]) : g.lineTo(p[0], p[1])));
    g.stroke();
    for (const p of ferroConsole.pathPx) { g.beginPath(); g.arc(p[0], p[1], 3, 0, 2 * Math.PI); g.stroke(); }
  }
}

function fmt(x, digits) { return x === null || x === undefined ? "–" : Number(x).toFixed(digits); }

// The paper's names for the transport's states (III.B).
const PHASES = { approach: "A · approach", adjust: "B · adjust", push: "C · push", done: "done" };

function showStatus(s) {
  const link = s.link;
  const rows = [
    ["run", s.scenario + " · " + s.controller],
    ["time", fmt(s.t_s, 2) + " of " + fmt(s.duration_s, 0) + " s"],
    ["task", "#" + s.task.id + " " + (s.task.description || "") + (s.task.paused ? " (paused)" : "")],
    ["phase", s.task.phase ? PHASES[s.task.phase] || s.task.phase : "–"],
    ["droplet", s.droplet.lost ? "LOST" : "(" + fmt(s.droplet.mm[0], 2) + ", " + fmt(s.droplet.mm[1], 2) +
      ") mm, σ " + fmt(s.droplet.sigma, 2)],
    ["error", fmt(s.error_mm, 3) + " mm"],
    ["solve", fmt(s.solve_ms, 2) + " ms of " + fmt(s.budget_ms, 1) + " (" + s.status + ")"],
    ["power", fmt(s.power_w, 1) + " W"],
    ["link", link.commands + " commands, " + link.missing_replies + " missing, " + link.corrupt_replies + " corrupt"],
    ["dead coils", s.dead_coils.length ? s.dead_coils.join(", ") : "none"],
    ["fallbacks", s.fallbacks + " · overruns " + s.overruns + " · dropped frames " + s.dropped_frames],
    ["recording", s.recording.on ? "on, " + s.recording.frames + " frames" : "off"],
    ["stop", s.stop || "running"],
  ];
  const dl = $("status");
  dl.replaceChildren();
  for (const [k, v] of rows) {
    const dt = document.createElement("dt"); dt.textContent = k;
    const dd = document.createElement("dd"); dd.textContent = v; dd.dataset.key = k;
    if ((k === "stop" && s.stop) || (k === "dead coils" && s.dead_coils.length)) dd.className = "stopped";
    dl.append(dt, dd);
  }
  $("run").textContent = s.stop ? "stopped: " + s.stop : "running";
  $("record").classList.toggle("on", s.recording.on);
  const list = $("tasks");
  list.replaceChildren();
  const add = (t, state) => {
    const li = document.createElement("li");
    li.textContent = "#" + t.id + " " + t.description + " — " + state + (t.error ? ": " + t.error : "");
    li.className = state;
    list.append(li);
  };
  for (const t of s.finished) add(t, t.state);
  add({ id: s.task.id, description: s.task.description || "" }, "running");
  for (const t of s.queue) add(t, "queued");
}

function plot(id, series, lo, hi, guides) {
  const canvas = $(id);
  const g = canvas.getContext("2d");
  const w = canvas.width, h = canvas.height;
  g.fillStyle = "#111"; g.fillRect(0, 0, w, h);
  const samples = ferroConsole.samples;
  if (samples.length < 2) return;
  const t1 = samples[samples.length - 1].t, t0 = t1 - HISTORY_S;
  const x = (t) => (t - t0) / HISTORY_S * w;
  const y = (v) => h - (v - lo) / (hi - lo) * h;
  g.strokeStyle = "#666"; g.setLineDash([4, 4]);
  for (const v of guides) { g.beginPath(); g.moveTo(0, y(v)); g.lineTo(w, y(v)); g.stroke(); }
  g.setLineDash([]);
  series.forEach(([pick, colour]) => {
    g.strokeStyle = colour; g.beginPath();
    let started = false;
    for (const s of samples) {
      const v = pick(s);
      if (v === null || v === undefined) { started = false; continue; }
      if (!started) { g.moveTo(x(s.t), y(v)); started = true; } else { g.lineTo(x(s.t), y(v)); }
    }
    g.stroke();
  });
  g.fillStyle = "#aab"; g.fillText(hi.toFixed(1), 2, 10); g.fillText(lo.toFixed(1), 2, h - 2);
}

function drawPlots() {
  const s = ferroConsole.state;
  if (!s) return;
  const samples = ferroConsole.samples;
  const maxError = Math.max(0.5, ...samples.map((x) => x.error || 0));
  plot("plot-error", [[(x) => x.error, "#2ecc71"]], 0, maxError, []);
  const imax = s.max_current_a;
  plot("plot-currents", COIL_COLOURS.map((c, i) => [(x) => x.currents[i], c]), -imax * 1.1, imax * 1.1,
       [-imax, 0, imax]);
  const maxSolve = Math.max(s.budget_ms * 1.2, ...samples.map((x) => x.solve));
  plot("plot-solve", [[(x) => x.solve, "#3498db"]], 0, maxSolve, [s.budget_ms]);
  const maxPower = Math.max(10, ...samples.map((x) => x.power));
  plot("plot-power", [[(x) => x.power, "#e67e22"]], 0, maxPower * 1.1, []);
}

function onState(s) {
  ferroConsole.state = s;
  const samples = ferroConsole.samples;
  if (samples.length === 0 || s.t_s > samples[samples.length - 1].t) {
    samples.push({ t: s.t_s, error: s.error_mm, currents: s.currents_a, solve: s.solve_ms, power: s.power_w });
  }
  while (samples.length > 0 && samples[0].t < s.t_s - HISTORY_S) samples.shift();
  // The state comes 20 times a second; redrawing the page that often costs the image frames.
  const now = performance.now();
  if (s.stop || now - lastRedraw >= REDRAW_MS) {
    lastRedraw = now;
    showStatus(s);
    drawPlots();
    drawMarks();
  }
}
let lastRedraw = -Infinity;

function connect() {
  const events = new EventSource(withToken("/api/events"));
  events.onmessage = (e) => onState(JSON.parse(e.data));
  events.onerror = () => { events.close(); setTimeout(connect, 1000); };
}

function stop() { post("/api/stop"); }

$("marks").addEventListener("click", onClick);
$("stop").addEventListener("click", stop);
document.addEventListener("keydown", (e) => {
  if (e.code === "Space" && e.target.tagName !== "INPUT" && e.target.tagName !== "SELECT") {
    e.preventDefault();
    stop();
  }
});
$("send-path").addEventListener("click", async () => {
  const task = { kind: "track", points_px: ferroConsole.pathPx, speed_mm_s: Number($("speed").value) };
  const d = deformation();
  if (d) task.deformation = d;
  await post("/api/task", task);
  ferroConsole.pathPx = [];
  $("send-path").disabled = true;
  drawMarks();
});
$("clear-path").addEventListener("click", () => { ferroConsole.pathPx = []; $("send-path").disabled = true; drawMarks(); });
$("pause").addEventListener("click", () => post("/api/pause"));
$("resume").addEventListener("click", () => post("/api/resume"));
$("record").addEventListener("click", () => post("/api/record", { on: !(ferroConsole.state && ferroConsole.state.recording.on) }));
document.querySelectorAll("input[name=mode]").forEach((r) => r.addEventListener("change", () => {
  ferroConsole.selectedBall = null; hint(); drawMarks();
}));
hint();
connect();
frameLoop();
