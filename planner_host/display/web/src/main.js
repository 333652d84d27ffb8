// Entry point of the operator display: keeps one WebSocket to the cell and renders each state.
// The page holds no state of its own beyond the last message; window.hcDisplay exposes what it
// did (for the browser tests and for a technician's console). When the server goes away after a
// completed assembly, the last state stays on screen marked "run finished" instead of the
// "not connected" cover: planner_host exits once the assembly is done.
import { renderPanels } from './panels.js';
import { drawTopView } from './topview.js';
import { View3d } from './view3d.js';
import { Alerts } from './alerts.js';
import { Sound } from './sound.js';

const RECONNECT_MIN_MS = 250;
const RECONNECT_MAX_MS = 4000;

const status = { state: null, received: 0, ignored: 0, connected: false, replies: [], view3d: 'starting' };
window.hcDisplay = status;

const alerts = new Alerts(status, new Sound(status));
let view3d = null;
try {
  view3d = new View3d(document.getElementById('view3d'), status);
} catch (err) {
  status.view3d = 'unavailable: ' + err.message;
  document.getElementById('view3d-status').textContent = '3D view unavailable (' + err.message + ')';
}

function validState(msg) {
  return msg && msg.type === 'state' && msg.schema === 'hybridcell-display/1' &&
    typeof msg.sequence === 'number' && msg.instruction && msg.safety && msg.top_view;
}

function render(state) {
  status.state = state;
  renderPanels(state);
  renderDone(state);
  drawTopView(document.getElementById('topview'), state.top_view, state.safety);
  alerts.update(state);
  if (view3d) view3d.update(state);
}

function onMessage(text) {
  let msg;
  try { msg = JSON.parse(text); } catch (err) { status.ignored++; return; }
  if (msg.type === 'control_refused' || msg.type === 'control_accepted') { status.replies.push(msg); return; }
  if (!validState(msg)) { status.ignored++; return; }
  // A reconnect resends the latest state; never go back to an older one.
  if (status.state && msg.sequence < status.state.sequence) return;
  status.received++;
  render(msg);
}

let socket = null;
let delay = RECONNECT_MIN_MS;
function connect() {
  const url = (location.protocol === 'https:' ? 'wss://' : 'ws://') + location.host + '/ws';
  socket = new WebSocket(url);
  socket.onopen = () => {
    delay = RECONNECT_MIN_MS;
    status.connected = true;
    status.finished = alerts.finished = false;
    document.body.classList.remove('finished');
    document.body.classList.add('online');
    const c = document.getElementById('connection');
    c.textContent = 'connected to ' + location.host;
    c.className = 'connection ok';
  };
  socket.onmessage = (ev) => onMessage(ev.data);
  socket.onclose = () => {
    status.connected = false;
    document.body.classList.remove('online');
    const c = document.getElementById('connection');
    const done = !!status.state && status.state.instruction.kind === 'done';
    status.finished = alerts.finished = done;
    document.body.classList.toggle('finished', done);
    c.textContent = done ? 'run finished: planner_host has stopped' : 'connection lost, retrying';
    c.className = done ? 'connection ok' : 'connection lost';
    if (done) render(status.state);
    setTimeout(connect, delay);
    delay = Math.min(delay * 2, RECONNECT_MAX_MS);
  };
}

function sendControl(action, extra) {
  if (socket && socket.readyState === WebSocket.OPEN) {
    socket.send(JSON.stringify(Object.assign({ type: 'control', action }, extra)));
  }
}
status.sendControl = sendControl;
// Confirming the human's current step (its confirm_id) is what the cell waits for; an alarm is
// acknowledged only when no step waits for confirmation.
function confirmStep() {
  const id = status.state && status.state.instruction.confirm_id;
  if (!id) return false;
  sendControl('acknowledge', { alert_id: id });
  status.confirmed = id;
  renderDone(status.state);
  return true;
}
function renderDone(state) {
  const id = state.instruction.confirm_id;
  const button = document.getElementById('done');
  button.classList.toggle('hidden', !id || status.finished);
  button.disabled = !!id && status.confirmed === id;  // sent; the step changes when the cell takes it
  button.textContent = button.disabled ? 'Sent\u2026' : 'Done \u2713';
}
document.getElementById('done').onclick = confirmStep;
document.getElementById('acknowledge').onclick = () => {
  if (confirmStep()) return;
  const alarm = status.state && status.state.alerts.find((a) => a.severity !== 'info');
  if (alarm) sendControl('acknowledge', { alert_id: alarm.id });
};
document.getElementById('reset').onclick = () => sendControl('reset_request', {});
if (new URLSearchParams(location.search).has('controls')) {
  document.getElementById('controls').classList.remove('hidden');
}
window.addEventListener('resize', () => { if (status.state) render(status.state); });
connect();
