// Sound and speech need the browser's permission: Chromium and Firefox keep an AudioContext
// suspended and refuse speechSynthesis.speak ("not-allowed") until the person has touched the
// page once. So on first load, when the browser blocks audio, a full-screen "Tap to start" asks
// for that one touch; it resumes the audio and speaks a short confirmation inside the gesture,
// which unlocks both for the rest of the session. A kiosk started with
// --autoplay-policy=no-user-gesture-required never shows it (audio runs from the start).
export class Sound {
  constructor(status) {
    this.status = status;
    status.sound = 'blocked';
    status.speechResults = [];  // per utterance: 'end', or 'error:<SpeechSynthesisErrorEvent.error>'
    this.overlay = document.getElementById('tap-to-start');
    const Ctx = window.AudioContext || window.webkitAudioContext;
    this.audio = Ctx ? new Ctx() : null;
    if (!this.audio || this.audio.state === 'running') {
      status.sound = this.audio ? 'running' : 'unavailable';
      return;
    }
    this.overlay.classList.remove('hidden');
    const unlock = () => this.unlock();
    this.overlay.addEventListener('pointerdown', unlock, { once: true });
    this.overlay.addEventListener('keydown', unlock, { once: true });
  }

  unlock() {
    this.overlay.classList.add('hidden');
    // Both calls must happen inside the gesture's event handler.
    this.audio.resume().then(() => { this.status.sound = this.audio.state; }, () => {});
    this.speak('Sound on', false);
  }

  get context() { return this.audio; }

  speak(text, urgent) {
    if (!('speechSynthesis' in window)) return;
    if (urgent) window.speechSynthesis.cancel();  // an alarm must not wait behind an instruction
    const u = new SpeechSynthesisUtterance(text);
    u.rate = 0.95;
    const results = this.status.speechResults;
    u.onend = () => results.push('end');
    u.onerror = (e) => results.push('error:' + e.error);
    window.speechSynthesis.speak(u);
  }
}
