// The text panels: instruction, look-alike hint, safety state, pose correction, alert list.
function setText(id, text) {
  document.getElementById(id).textContent = text;
}

function show(id, visible) {
  document.getElementById(id).classList.toggle('hidden', !visible);
}

const MODES = ['RUN', 'SLOW', 'STOP', 'FAULT'];

export function renderPanels(state) {
  const ins = state.instruction;
  const KINDS = { pick: 'pick', place_intake: 'place for the robot', place_fixture: 'place on the fixture',
    return: 'return to the bin', correct: 'correct the pose', finish: 'by hand', wait: 'wait', done: 'done' };
  const kind = KINDS[ins.kind] ? ' \u00b7 ' + KINDS[ins.kind] : '';
  const confirm = ins.confirm_id ? ' \u00b7 confirm when done' : '';
  setText('step', (ins.step > 0 ? 'Step ' + ins.step + ' of ' + ins.step_count : 'Waiting for the cell') + kind + confirm);
  setText('instruction-text', ins.text || '\u00a0');
  setText('part-name', ins.part_name ? 'Part: ' + ins.part_name : '');
  setText('look-alike-hint', ins.look_alike_hint ? '\u26a0 ' + ins.look_alike_hint : '');
  show('look-alike-hint', !!ins.look_alike_hint);

  const s = state.safety;
  // An unknown mode from a newer server is shown as FAULT, the reading that keeps people away.
  const mode = MODES.includes(s.mode) ? s.mode : 'FAULT';
  const panel = document.getElementById('safety');
  panel.className = 'panel safety mode-' + mode;
  setText('safety-mode', mode);
  // The texts come from the cell (safety_view.cpp), so panel and banner cannot disagree.
  setText('separation', s.separation_text || 'separation: no data');
  setText('safety-speed', s.speed_text || '');
  setText('safety-reason', s.reason || '');
  const scale = Math.max(2 * (s.required_separation_m || 0), s.min_separation_m || 0, 0.5);
  const fill = document.getElementById('separation-fill');
  fill.style.width = Math.max(0, Math.min(100, 100 * (s.min_separation_m || 0) / scale)) + '%';
  fill.style.background = (s.min_separation_m || 0) < (s.required_separation_m || 0) ? '#d7263d' : '#3fd07f';
  document.getElementById('separation-required').style.left =
    Math.min(100, 100 * (s.required_separation_m || 0) / scale) + '%';

  setText('pose-correction-text', state.pose_correction || '');
  show('pose-correction', !!state.pose_correction);

  const list = document.getElementById('alerts');
  list.replaceChildren(...state.alerts.map((a) => {
    const li = document.createElement('li');
    li.className = a.severity;
    li.textContent = a.severity.toUpperCase() + ': ' + a.text;
    return li;
  }));
}
