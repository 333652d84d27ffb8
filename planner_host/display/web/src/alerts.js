// Warnings and alarms the operator cannot miss: a full-width banner in the alert's colour, a tone
// through WebAudio and the text spoken through speechSynthesis (sound.js unlocks both). Each alert
// id, instruction and safety stop the worker must act on is announced once, when it first appears.
// After a completed run whose server went away (`finished`), a green banner says so.
const RANK = { info: 0, warning: 1, alarm: 2 };

export class Alerts {
  constructor(status, sound) {
    this.status = status;
    this.sound = sound;
    status.spoken = [];
    status.tones = [];
    this.announced = new Set();
    this.lastInstruction = '';
    this.lastMode = '';
  }

  tone(kind) {
    const pattern = kind === 'alarm' ? [880, 660, 880, 660] : [660];
    this.status.tones.push(kind);
    const ctx = this.sound.context;
    if (!ctx || ctx.state !== 'running') return;
    this.status.tonesPlayed = (this.status.tonesPlayed || 0) + 1;  // scheduled on a running context
    pattern.forEach((hz, i) => {
      const osc = ctx.createOscillator();
      const gain = ctx.createGain();
      osc.type = 'square';
      osc.frequency.value = hz;
      gain.gain.value = 0.2;
      osc.connect(gain).connect(ctx.destination);
      const t = ctx.currentTime + i * 0.25;
      osc.start(t);
      osc.stop(t + 0.2);
    });
  }

  speak(text, urgent) {
    if (!text) return;
    this.status.spoken.push(text);
    this.sound.speak(text, urgent);
  }

  update(state) {
    const banner = document.getElementById('banner');
    let top = null;
    for (const a of state.alerts) {
      if (a.severity !== 'info' && (!top || RANK[a.severity] > RANK[top.severity])) top = a;
    }
    // The cell's "safety-*" alert carries the stop and its reason (planner_host's show_safety);
    // a state without one (display_demo) raises the banner here, and only when the worker must act.
    const mode = state.safety.mode;
    const stopped = mode === 'STOP' || mode === 'FAULT';
    const action = state.safety.action || '';
    const cellSaysIt = state.alerts.some((a) => a.id.startsWith('safety-'));
    if (!top && stopped && action && !cellSaysIt) {
      top = { severity: mode === 'FAULT' ? 'alarm' : 'warning', id: 'safety-' + mode,
        text: (mode === 'FAULT' ? 'ROBOT FAULT: ' : 'ROBOT STOPPED: ') + action };
    }
    // Once the completed run's server is gone nothing on the page is live any more: the last
    // state's warnings are history, and the banner says the run is over.
    if (this.finished && (!top || top.severity !== 'alarm')) {
      top = { severity: 'finished', id: 'run-finished', text: 'RUN FINISHED: assembly complete' };
    }
    banner.className = top ? 'banner ' + top.severity : 'banner hidden';
    banner.textContent = top ? top.text : '';
    document.body.dataset.alert = top ? top.severity : 'none';

    const ids = new Set(state.alerts.map((a) => a.id));
    for (const a of state.alerts) {
      if (a.severity === 'info' || this.announced.has(a.id)) continue;
      this.announced.add(a.id);
      this.tone(a.severity);
      this.speak(a.text, a.severity === 'alarm');
    }
    // Forget cleared alerts so the same condition announces again if it returns.
    for (const id of [...this.announced]) if (!ids.has(id)) this.announced.delete(id);

    if (stopped && action && !cellSaysIt && this.lastMode !== mode) {
      this.tone('alarm');
      this.speak(mode === 'FAULT' ? 'Robot fault' : 'Robot stopped. ' + action, true);
    }
    this.lastMode = mode;

    const ins = state.instruction;
    const key = ins.step + '|' + ins.text;
    if (ins.text && key !== this.lastInstruction) {
      this.lastInstruction = key;
      this.speak(ins.speech || ins.text, false);
      if (ins.look_alike_hint) this.speak(ins.look_alike_hint, false);
    }
    if (state.pose_correction && state.pose_correction !== this.lastCorrection) this.speak(state.pose_correction, true);
    this.lastCorrection = state.pose_correction;
  }
}
