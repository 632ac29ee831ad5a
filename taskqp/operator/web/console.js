"use strict";
// The console page: WebSocket to the server, control panel, telemetry, plots, 3-D scene and
// camera view, keyboard and Gamepad API input. The server validates every request; the page
// shows its answer (refusals in red). window.consoleState is read by the browser tests.
const state = window.consoleState = {
  connected: false, role: null, telemetryCount: 0, framesRendered: 0, lastMessage: "", lastRefusal: null,
  telemetry: null,
};
const $ = id => document.getElementById(id);
let ws = null, scene = null, orbit = { azimuth: Math.PI * 0.8, elevation: 0.5, distance: 13 };
const plots = {};
const LABELS = {
  obstacle_avoidance: "obstacle avoidance", minimum_altitude: "auto-altitude (min.)", auto_altitude: "auto-altitude",
  auto_depth: "auto-depth", attitude: "auto-attitude", field_of_view: "field of view", heading: "auto-heading",
};
const PLOT_SPEC = [
  ["plots-419", "attitude", "attitude error", "rad"], ["plots-419", "heading", "heading error", "rad"],
  ["plots-419", "field_of_view", "field-of-view error", "rad"],
  ["plots-420", "auto_altitude", "altitude error", "m"], ["plots-420", "auto_depth", "depth error", "m"],
  ["plots-420", "command", "pilot command override |J\u03b6 - u|", "m/s, rad/s"],
  ["plots-421", "obstacle_avoidance", "obstacle distance", "m"], ["plots-421", "minimum_altitude", "altitude", "m"],
  ["plots-421", "pitch_limit", "pitch", "rad"], ["plots-421", "roll_limit", "roll", "rad"],
];

function showMessage(text, kind) {
  const el = $("message");
  el.textContent = text; el.className = "message " + (kind || "");
  state.lastMessage = text;
  if (kind === "refused") state.lastRefusal = text;
}
function send(message) {
  if (!ws || ws.readyState !== WebSocket.OPEN) { showMessage("not connected", "refused"); return; }
  ws.send(JSON.stringify(message));
}

function connect() {
  ws = new WebSocket(`ws://${location.host}/ws`);
  ws.onopen = () => { state.connected = true; $("connection").textContent = "connected"; $("connection").className = "badge on"; };
  ws.onclose = () => {
    state.connected = false; $("connection").textContent = "disconnected"; $("connection").className = "badge off";
    setTimeout(connect, 1000);
  };
  ws.onmessage = event => {
    const msg = JSON.parse(event.data);
    if (msg.type === "scene") onScene(msg);
    else if (msg.type === "telemetry") onTelemetry(msg);
    else if (msg.type === "role") onRole(msg);
    else if (msg.type === "refused") showMessage("refused: " + msg.message, "refused");
    else if (msg.type === "ack" && !msg.quiet) showMessage(msg.message, "ack");
  };
}

function onRole(msg) {
  state.role = msg.role;
  $("role").textContent = `console ${msg.console}: ${msg.role} (${msg.viewers} open)`;
  $("role").className = "badge " + (msg.role === "driver" ? "on" : "");
}

function onScene(msg) {
  scene = Render.buildScene(msg);
  const toggles = $("toggles"); toggles.innerHTML = "";
  for (const [key, kind] of Object.entries(msg.toggles)) {
    const row = document.createElement("label"); row.className = "toggle";
    row.innerHTML = `<input type="checkbox" id="toggle-${key}"> <span>${LABELS[key] || key}</span> <span class="kind">${kind}</span> <span class="state" id="state-${key}"></span>`;
    toggles.appendChild(row);
    row.querySelector("input").addEventListener("change", e => {
      send({ type: "toggle", task: key, on: e.target.checked });
      e.target.checked = !e.target.checked; // the server's telemetry sets the real state
    });
  }
  const params = $("parameters"); params.innerHTML = "";
  const addParam = (name, value, unit, help) => {
    const row = document.createElement("div"); row.className = "param";
    row.innerHTML = `<label for="param-${name}" title="${help}">${name}</label><input id="param-${name}" value="${value}"><span class="unit">${unit}</span><button id="set-${name}" type="button">set</button>`;
    params.appendChild(row);
    const input = row.querySelector("input");
    const submit = () => send({ type: "param", name, value: input.value });
    row.querySelector("button").addEventListener("click", submit);
    input.addEventListener("keydown", e => { e.stopPropagation(); if (e.key === "Enter") submit(); });
    input.addEventListener("keyup", e => e.stopPropagation());
  };
  for (const [name, p] of Object.entries(msg.parameters)) addParam(name, p.value, p.unit, `${p.help}, ${p.lo}..${p.hi}`);
  addParam("fov_target", msg.targets[0], "", "target: " + msg.targets.join(", "));
  const fill = (select, values) => { select.innerHTML = values.map(v => `<option value="${v}">${v}</option>`).join(""); };
  fill($("mode"), msg.modes); fill($("frame"), msg.frames);
  for (const [parent, key, title, unit] of PLOT_SPEC) {
    if (!plots[key]) plots[key] = new TaskPlot($(parent), key, title, unit);
  }
}

function row(name, value) { return `<tr><td>${name}</td><td>${value}</td></tr>`; }
const deg = r => (r * 180 / Math.PI).toFixed(1) + "°";

function onTelemetry(msg) {
  state.telemetry = msg; state.telemetryCount += 1;
  if (!scene) return;
  for (const key of Object.keys(LABELS)) {
    const box = $(`toggle-${key}`);
    if (box) box.checked = !!msg.enabled[key];
    const badge = $(`state-${key}`);
    if (badge) badge.textContent = msg.active.includes(key) ? "active" : (key === "auto_altitude" && msg.switched ? "auto-switched" : "");
  }
  if (document.activeElement !== $("mode")) $("mode").value = msg.mode;
  if (document.activeElement !== $("frame")) $("frame").value = msg.frame;
  const s = msg.spins;
  $("telemetry").innerHTML = row("time", msg.t.toFixed(1) + " s") + row("depth", msg.depth.toFixed(2) + " m") +
    row("altitude", msg.altitude === null ? "no return" : msg.altitude.toFixed(2) + " m") +
    row("heading", msg.heading_deg.toFixed(1) + "°") + row("roll / pitch", deg(msg.rpy[0]) + " / " + deg(msg.rpy[1])) +
    row("position N, E", msg.position[0].toFixed(2) + ", " + msg.position[1].toFixed(2) + " m") +
    row("spins", `${s.right} right, ${s.left} left (${s.turns.toFixed(2)} turns)`) +
    row("active set-based", msg.active.join(", ") || "none") +
    row("step time", `median ${msg.stats.median_ms.toFixed(2)} ms, p99 ${msg.stats.p99_ms.toFixed(2)} ms / 10 ms`) +
    (msg.failure ? row("failure", msg.failure) : "");
  const events = $("events");
  events.textContent = msg.events.join("\n");
  events.scrollTop = events.scrollHeight;
  for (const [, key] of PLOT_SPEC) plots[key].push(msg.t, msg.plots[key], !!msg.enabled[key], msg.thresholds[key]);
  // draw at most DRAW_RATE times a second, leaving the CPU to the simulation on small machines
  const now = performance.now();
  if (now - lastDraw >= 1000 / DRAW_RATE) {
    lastDraw = now;
    for (const [, key] of PLOT_SPEC) plots[key].draw();
    drawViews();
  }
}
const DRAW_RATE = 10; // [Hz]
let lastDraw = -Infinity;

function drawViews() {
  const msg = state.telemetry;
  if (!scene || !msg) return;
  const p = msg.position, R = msg.camera.R, yaw = msg.rpy[2];
  const az = yaw + orbit.azimuth, el = orbit.elevation, d = orbit.distance;
  const eye = [p[0] - d * Math.cos(el) * Math.cos(az), p[1] - d * Math.cos(el) * Math.sin(az), p[2] - d * Math.sin(el)];
  const main = Render.lookAt(eye, p); main.fov = 1.1;
  const L = msg.laser;
  const free = L.hits.map((_, i) => {
    const a = scene.laserAngles[i];
    const dirB = [Math.cos(a), Math.sin(a), 0];
    return [0, 1, 2].map(k => L.origin[k] + L.range * (R[3 * k] * dirB[0] + R[3 * k + 1] * dirB[1]));
  });
  const dynamic = {
    vehicle: { position: p, R }, laser: { ...L, free }, altimeter: msg.altimeter,
    target: msg.fov_target === "panel" ? scene.panel.centre : null,
  };
  Render.draw($("scene"), main, scene, dynamic, { fogLength: 45 });
  Render.draw($("camera"), { eye: msg.camera.eye, R, fov: msg.camera.fov }, scene, dynamic, { hideVehicle: true, fogLength: 18 });
  const cam = $("camera").getContext("2d");
  cam.strokeStyle = "rgba(255,255,255,0.6)"; cam.beginPath();
  cam.moveTo(150, 100); cam.lineTo(170, 100); cam.moveTo(160, 90); cam.lineTo(160, 110); cam.stroke();
  state.framesRendered += 1;
}

// ---- orbit the 3-D view with the mouse
(() => {
  let drag = null;
  const canvas = $("scene");
  canvas.addEventListener("mousedown", e => { drag = [e.clientX, e.clientY]; });
  window.addEventListener("mouseup", () => { drag = null; });
  window.addEventListener("mousemove", e => {
    if (!drag) return;
    orbit.azimuth -= (e.clientX - drag[0]) * 0.01;
    orbit.elevation = Math.min(1.5, Math.max(0.05, orbit.elevation + (e.clientY - drag[1]) * 0.01));
    drag = [e.clientX, e.clientY]; drawViews();
  });
  canvas.addEventListener("wheel", e => { orbit.distance = Math.min(60, Math.max(3, orbit.distance * (e.deltaY > 0 ? 1.1 : 0.9))); e.preventDefault(); drawViews(); });
})();

// ---- operator input: keyboard and gamepad -> a 6-D velocity command in the chosen frame
const KEYS = { w: [0, 1], s: [0, -1], d: [1, 1], a: [1, -1], f: [2, 1], r: [2, -1], l: [3, 1], j: [3, -1], i: [4, 1], k: [4, -1], e: [5, 1], q: [5, -1] };
const SPEED = [0.5, 0.5, 0.4, 0.3, 0.3, 0.3]; // [m/s, rad/s] at full stick
const held = new Set();
let shift = false, lastSent = "";
function keyboardCommand() {
  const v = [0, 0, 0, 0, 0, 0];
  held.forEach(key => { const [axis, sign] = KEYS[key]; v[axis] += sign * SPEED[axis] * (shift ? 2 : 1); });
  return v;
}
function sendCommand(v) {
  const text = JSON.stringify(v.map(x => Math.round(x * 1000) / 1000));
  if (text === lastSent) return;
  lastSent = text;
  send({ type: "command", velocity: JSON.parse(text) });
}
window.addEventListener("keydown", e => {
  shift = e.shiftKey;
  const key = e.key.toLowerCase();
  if (KEYS[key] && !held.has(key)) { held.add(key); sendCommand(keyboardCommand()); }
});
window.addEventListener("keyup", e => {
  shift = e.shiftKey;
  const key = e.key.toLowerCase();
  if (held.delete(key)) sendCommand(keyboardCommand());
});
window.addEventListener("blur", () => { held.clear(); sendCommand(keyboardCommand()); });
const DEAD_ZONE = 0.12;
function pollGamepad() {
  const pads = navigator.getGamepads ? navigator.getGamepads() : [];
  const pad = Array.from(pads).find(p => p && p.connected);
  if (pad && held.size === 0) {
    const axis = i => { const a = pad.axes[i] || 0; return Math.abs(a) < DEAD_ZONE ? 0 : a; };
    const button = i => (pad.buttons[i] && pad.buttons[i].pressed ? 1 : 0);
    // left stick: surge (up = forward) and sway; right stick: yaw and heave; d-pad: pitch, roll
    const v = [-axis(1) * SPEED[0], axis(0) * SPEED[1], axis(3) * SPEED[2],
      (button(15) - button(14)) * SPEED[3], (button(12) - button(13)) * SPEED[4], axis(2) * SPEED[5]];
    sendCommand(v);
  }
}
setInterval(pollGamepad, 50);
window.addEventListener("gamepadconnected", e => showMessage(`gamepad: ${e.gamepad.id}`, "ack"));

$("take-control").addEventListener("click", () => send({ type: "drive" }));
$("mode").addEventListener("change", e => send({ type: "mode", mode: e.target.value }));
$("frame").addEventListener("change", e => send({ type: "frame", frame: e.target.value }));
connect();
