// The teaching page: one WebSocket = one session. Sends the stick at 20 Hz while it is out
// of its dead zone (and once more, centred, on release); draws what the server reports.
// Every constant and list of the session (the dead zone, the sensors and their range, the
// tick, behaviours, cases, the name limit) comes from the server's `hello`. A closed socket
// is reopened after a pause that doubles each time, up to RETRY_MAX_MS; the new socket is a
// new session (the server recorded the old one when it closed).

import { Input } from "./input.js";
import { ArenaView } from "./view.js";
import { MqeChart, LapBars } from "./charts.js";

const $ = (id) => document.getElementById(id);
const SEND_MS = 50;
const RETRY_FIRST_MS = 500;
const RETRY_MAX_MS = 8000;

const view = new ArenaView($("arena"));
const mqe = new MqeChart($("mqe"));
const interventions = new LapBars($("interventions"), [["interventions", "#d9480f"]], 1);
const eq3 = new LapBars($("eq3"), [["sensor", "#7048e8"], ["action", "#0c8599"]], 1e-6);
const input = new Input($("stick"), $("knob"));
let sensorFills = [];
// The facts of the session in force (its `hello`).
let hello = null;

/// One bar per sensor the server reports.
function buildSensors(count) {
  if (sensorFills.length === count) return;
  sensorFills = [];
  $("sensors").replaceChildren();
  for (let i = 0; i < count; i++) {
    const d = document.createElement("div");
    d.className = "sensor";
    d.innerHTML = `<div class="bar"><div class="fill"></div></div><span>${i + 1}</span>`;
    $("sensors").append(d);
    sensorFills.push(d.querySelector(".fill"));
  }
}

function fillSelect(id, choices) {
  $(id).replaceChildren(...choices.map((c) => new Option(c.label, String(c.value))));
}

// What the end-to-end test and the screenshots read.
const status = { mode: "connecting", ticks: 0, teacherTicks: 0, examples: 0, errors: [],
  sources: new Set(), lastTick: null, lastLap: null, stop: null, regions: 0, solo: null, closed: false };
window.coherence = status;

let ws = null;
let retryMs = RETRY_FIRST_MS;
const send = (msg) => { if (ws && ws.readyState === WebSocket.OPEN) ws.send(JSON.stringify(msg)); };

function showError(text) {
  status.errors.push(text);
  const el = document.createElement("div");
  el.className = "error";
  el.textContent = text;
  $("errors").append(el);
  setTimeout(() => el.remove(), 6000);
}

function settings() {
  return { behavior: $("behavior").value, case: Number($("case").value),
    arena: $("arena-name").value, teacher: $("teacher").value.trim() || "anonymous" };
}

function onHello(h) {
  hello = h;
  status.hello = h;
  retryMs = RETRY_FIRST_MS;
  buildSensors(h.sensor_angles.length);
  fillSelect("behavior", h.behaviors);
  fillSelect("case", h.cases);
  $("teacher").maxLength = h.teacher_max;
  view.setArena(h);
  mqe.reset(); interventions.reset(); eq3.reset();
  status.examples = 0; status.stop = null; status.solo = null;
  $("banner").hidden = true; $("solo").hidden = true;
  const sel = $("arena-name");
  sel.replaceChildren(...h.arenas.map((a) => new Option(a, a)));
  sel.value = h.settings.arena;
  $("behavior").value = h.settings.behavior;
  $("case").value = String(h.settings.case);
  $("teacher").value = h.settings.teacher;
  $("regions").innerHTML = '<li class="muted">Nothing yet: teach a little first.</li>';
  $("recording").textContent = `Recorded as ${h.recording} (MCAP + CSV) in the server's record folder.`;
  status.laps = h.laps;
}

function onTick(t) {
  view.tick(t, performance.now());
  status.ticks++;
  status.lastTick = t;
  if (t.teacher) status.teacherTicks++;
  status.examples = t.examples;
  if (t.mqe) mqe.add(t.examples, t.mqe[0], t.mqe[1]);
  t.sensors.forEach((v, i) => (sensorFills[i].style.height = `${(100 * v) / hello.sensor_max}%`));
  $("control").textContent = t.teacher ? "you are driving" : "the robot drives";
  $("control").className = `pill ${t.teacher ? "teacher" : "robot"}`;
  $("lap").textContent = t.lap === 0 ? "teleoperation lap" : `interactive lap ${t.lap} of ${status.laps}`;
  $("examples").textContent = `${t.examples} examples`;
  adviseSight(t);
}

// A reading under this fraction of the highest counts as nothing seen (the sensors' own
// noise floor sits well under it).
const BLIND_READING = 0.02;

/// Says live, in plain words, when the person teaches where the robot is blind: every
/// sensor reads (almost) nothing, so this place looks to the robot like any other open
/// place, and what is taught here will be done everywhere in the open.
function adviseSight(t) {
  const blind = t.sensors.every((v) => v < BLIND_READING * hello.sensor_max);
  const teachingBlind = t.teacher && blind;
  if (teachingBlind) status.blindTeacherTicks = (status.blindTeacherTicks ?? 0) + 1;
  status.blindAdvice = teachingBlind;
  const el = $("sight");
  el.hidden = !teachingBlind;
  if (teachingBlind) {
    el.textContent = `The robot is blind here: no wall is within its sensors' ` +
      `${hello.sensor_range_mm} mm. It cannot tell this spot from any other open spot, so what ` +
      `you do now it will do everywhere in the open. Bring it back into the shaded band ` +
      `along the walls to teach it something it can see.`;
  }
}

function onLap(m) {
  const r = m.record;
  status.lastLap = r;
  mqe.boundary(m.examples, r.lap + 1);
  interventions.set(r.lap, [r.interventions]);
  if (r.lap > 0) eq3.set(r.lap, [r.prediction_sensor, r.prediction_action]);
  if (m.stop && !status.stop) {
    status.stop = m.stop;
    $("banner").hidden = false;
    $("banner").textContent = `You can stop teaching: the stopping rule stops at lap ${m.stop.lap} ` +
      `(${m.stop.examples_at_stop} examples given by then). Going on to lap ${status.laps} ` +
      `would take about ${m.stop.examples_saved_estimate} more examples in ${m.stop.laps_left} laps.`;
  }
}

function onRegions(list) {
  view.regions = list;
  status.regions = list.length;
  const ol = $("regions");
  if (!list.length) return;
  ol.replaceChildren(...list.map((r) => {
    const li = document.createElement("li");
    li.textContent = r.text;
    return li;
  }));
}

function onSolo(s) {
  view.solo = s;
  status.solo = s;
  const el = $("solo");
  el.hidden = false;
  const perf = s.performance == null ? "" :
    ` Performance (eq. 4): ${s.performance.toFixed(2)} — the reference controller scores 2, smaller is better.`;
  el.textContent = `Alone, the robot ${s.finished ? "finished the lap" : "did not finish the lap"} in ` +
    `${s.time_s.toFixed(1)} s, ${s.mean_wall_distance_mm.toFixed(0)} mm from the walls on average, ` +
    `${s.collisions} wall contacts (blue dashed path).${perf}`;
}

function onMessage(e) {
  let m;
  try { m = JSON.parse(e.data); } catch { return; }
  switch (m.type) {
    case "hello": onHello(m); break;
    case "state":
      status.mode = m.mode;
      $("mode").textContent = m.mode;
      $("b-pause").textContent = m.mode === "paused" ? "Resume" : "Pause";
      break;
    case "tick": onTick(m); break;
    case "lap": onLap(m); break;
    case "regions": onRegions(m.regions); break;
    case "solo": onSolo(m); break;
    case "error": showError(m.message); break;
    case "bye": showError(m.reason); break;
  }
}

function onClose(e) {
  status.closed = true;
  status.reconnects = (status.reconnects ?? 0) + 1;
  // The server says why when it closes a tab that fell behind.
  if (e.reason) showError(e.reason);
  $("mode").textContent = `disconnected: reconnecting in ${(retryMs / 1000).toFixed(1)} s`;
  setTimeout(connect, retryMs);
  retryMs = Math.min(2 * retryMs, RETRY_MAX_MS);
}

function connect() {
  ws = new WebSocket(`${location.protocol === "https:" ? "wss" : "ws"}://${location.host}/ws`);
  ws.addEventListener("open", () => { status.closed = false; });
  ws.addEventListener("message", onMessage);
  ws.addEventListener("close", onClose);
}
connect();

$("b-teleop").onclick = () => send({ type: "start", mode: "teleop" });
$("b-interactive").onclick = () => send({ type: "start", mode: "interactive" });
$("b-pause").onclick = () => send({ type: status.mode === "paused" ? "resume" : "pause" });
$("b-reset").onclick = () => send({ type: "reset", ...settings() });
$("b-solo").onclick = () => send({ type: "solo" });
$("settings").addEventListener("change", () => send({ type: "reset", ...settings() }));
$("settings").addEventListener("submit", (e) => e.preventDefault());

let engaged = false;
setInterval(() => {
  const s = input.read();
  const dead = hello ? hello.dead_zone : Infinity;
  const on = Math.abs(s.forward) >= dead || Math.abs(s.turn) >= dead;
  if (on) status.sources.add(input.source);
  if (on || engaged) send({ type: "stick", forward: s.forward, turn: s.turn });
  engaged = on;
}, SEND_MS);

let chartsDrawn = 0;
function frame(now) {
  view.draw(now);
  if (now - chartsDrawn > 250) { mqe.draw(); chartsDrawn = now; }
  requestAnimationFrame(frame);
}
requestAnimationFrame(frame);
