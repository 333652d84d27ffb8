// The 3D view of the current step: the partial assembly in grey, the target pose as a green
// wireframe, the insertion path as a line, and the part itself moving from its exploded position
// along the path into place, over and over. A part with a look-alike warning pulses amber.
import * as THREE from 'three';
import { STLLoader } from 'three/examples/jsm/loaders/STLLoader.js';

const MOVE_S = 2.5;
const HOLD_S = 1.0;
const PART_COLOUR = 0x3fa0ff;
const HINT_COLOUR = 0xffb000;
const WRONG_COLOUR = 0xff5a1f;

function quat(q) {
  return new THREE.Quaternion(q[1], q[2], q[3], q[0]).normalize();
}

function vec(a) {
  return new THREE.Vector3(a[0] || 0, a[1] || 0, a[2] || 0);
}

export class View3d {
  constructor(container, status) {
    this.status = status;
    this.container = container;
    const canvas = document.createElement('canvas');
    // Throws without WebGL; main.js then shows the text panels only.
    this.renderer = new THREE.WebGLRenderer({ canvas, antialias: true, preserveDrawingBuffer: true });
    this.renderer.setPixelRatio(window.devicePixelRatio || 1);
    container.appendChild(canvas);
    this.scene = new THREE.Scene();
    this.scene.background = new THREE.Color(0x1b222c);
    this.camera = new THREE.PerspectiveCamera(40, 1, 0.01, 50);
    this.camera.up.set(0, 0, 1);
    this.scene.add(new THREE.HemisphereLight(0xffffff, 0x334455, 1.6));
    const sun = new THREE.DirectionalLight(0xffffff, 1.8);
    sun.position.set(1, -1.5, 2);
    this.scene.add(sun);
    const grid = new THREE.GridHelper(1, 20, 0x556677, 0x333d49);
    grid.rotateX(Math.PI / 2);  // GridHelper lies in x-z; the cell floor is x-y
    this.scene.add(grid);
    this.group = new THREE.Group();
    this.scene.add(this.group);
    this.loader = new STLLoader();
    this.geometries = new Map();
    this.key = '';
    this.build = 0;
    this.path = null;
    this.part = null;
    status.view3d = 'ready';
    status.frames = 0;
    status.meshes = 0;
    this.start = performance.now();
    this.renderer.setAnimationLoop(() => this.frame());
  }

  geometry(url) {
    if (!url) return Promise.resolve(new THREE.BoxGeometry(0.05, 0.05, 0.05));
    if (!this.geometries.has(url)) {
      this.geometries.set(url, this.loader.loadAsync(url).then((g) => {
        g.computeVertexNormals();
        this.status.meshes++;
        return g;
      }));
    }
    return this.geometries.get(url);
  }

  update(state) {
    const key = JSON.stringify([state.part, state.assembled, state.instruction.look_alike_hint]);
    if (key === this.key) return;
    this.key = key;
    const build = ++this.build;
    this.group.clear();
    this.part = null;
    this.path = null;
    const label = document.getElementById('view3d-label');
    const p = state.part;
    label.classList.toggle('hidden', !(p && p.look_alikes.length));
    label.textContent = p && p.look_alikes.length ? 'Look-alike: ' + p.look_alikes.join(', ') : '';
    this.status.partShown = '';

    for (const a of state.assembled) {
      this.geometry(a.mesh_url).then((g) => {
        if (build !== this.build) return;
        const m = new THREE.Mesh(g, new THREE.MeshStandardMaterial({ color: 0x9aa7b8, transparent: true, opacity: 0.35 }));
        m.position.copy(vec(a.pose.position_m));
        m.quaternion.copy(quat(a.pose.quaternion_wxyz));
        this.group.add(m);
      }).catch(() => {});
    }
    if (!p) {
      // No current part (the assembly is complete, or the cell waits): frame what is built.
      if (state.assembled.length) {
        const centre = new THREE.Vector3();
        for (const a of state.assembled) centre.add(vec(a.pose.position_m));
        centre.divideScalar(state.assembled.length);
        this.frameCamera(centre, 0.3);
      }
      return;
    }
    const target = vec(p.target.position_m);
    this.turn = p.observed_pose ? { from: quat(p.observed_pose.quaternion_wxyz), to: quat(p.target.quaternion_wxyz),
      fromPos: vec(p.observed_pose.position_m), toPos: target } : null;
    const points = [target.clone().add(vec(p.exploded_offset_m)), ...p.insertion_path_m.map(vec)];
    if (points[points.length - 1].distanceTo(target) > 1e-6) points.push(target);
    this.path = points;
    if (!this.turn) this.group.add(new THREE.Line(new THREE.BufferGeometry().setFromPoints(points),
      new THREE.LineDashedMaterial({ color: 0xffffff, dashSize: 0.01, gapSize: 0.006 })).computeLineDistances());
    const hint = p.look_alikes.length > 0 || !!state.instruction.look_alike_hint;
    this.geometry(p.mesh_url).then((g) => {
      if (build !== this.build) return;
      const ghost = new THREE.Mesh(g, new THREE.MeshBasicMaterial({ color: 0x3fd07f, wireframe: true, transparent: true, opacity: 0.5 }));
      ghost.position.copy(target);
      ghost.quaternion.copy(quat(p.target.quaternion_wxyz));
      this.group.add(ghost);
      const colour = this.turn ? WRONG_COLOUR : hint ? HINT_COLOUR : PART_COLOUR;
      const mat = new THREE.MeshStandardMaterial({ color: colour, metalness: 0.3, roughness: 0.5 });
      this.part = new THREE.Mesh(g, mat);
      this.part.quaternion.copy(ghost.quaternion);
      this.part.userData.hint = hint;
      this.group.add(this.part);
      g.computeBoundingSphere();
      // A part lying in the wrong pose reaches further from the target: step back more.
      const size = Math.max(g.boundingSphere.radius, 0.05) * (this.turn ? 1.6 : 1);
      this.frameCamera(target, size + points[0].distanceTo(target) / 2);
      this.status.partShown = p.name;
      this.start = performance.now();
    }).catch((err) => {
      document.getElementById('view3d-status').textContent = 'mesh ' + p.mesh_url + ' failed: ' + err.message;
    });
  }

  frameCamera(target, radius) {
    const dir = new THREE.Vector3(0.9, -1.2, 0.9).normalize();
    this.camera.position.copy(target.clone().addScaledVector(dir, radius * 3.2));
    this.camera.lookAt(target);
  }

  positionAt(t) {
    const pts = this.path;
    let total = 0;
    for (let i = 1; i < pts.length; i++) total += pts[i].distanceTo(pts[i - 1]);
    let d = t * total;
    for (let i = 1; i < pts.length; i++) {
      const seg = pts[i].distanceTo(pts[i - 1]);
      if (d <= seg && seg > 0) return pts[i - 1].clone().lerp(pts[i], d / seg);
      d -= seg;
    }
    return pts[pts.length - 1].clone();
  }

  frame() {
    const w = this.container.clientWidth, h = this.container.clientHeight;
    const size = this.renderer.getSize(new THREE.Vector2());
    if (w > 0 && h > 0 && (size.x !== w || size.y !== h)) {
      this.renderer.setSize(w, h, false);
      this.camera.aspect = w / h;
      this.camera.updateProjectionMatrix();
    }
    const s = (performance.now() - this.start) / 1000;
    if (this.part && this.turn) {
      // Pose correction: show the part lying as it is, then turning into the pose it must have.
      const t = Math.min(1, Math.max(0, ((s % (MOVE_S + 2 * HOLD_S)) - HOLD_S) / MOVE_S));
      const eased = t * t * (3 - 2 * t);
      this.part.quaternion.slerpQuaternions(this.turn.from, this.turn.to, eased);
      this.part.position.lerpVectors(this.turn.fromPos, this.turn.toPos, eased);
      this.status.insertion = eased;
    } else if (this.part && this.path) {
      const phase = s % (MOVE_S + HOLD_S);
      const t = Math.min(1, phase / MOVE_S);
      const eased = t * t * (3 - 2 * t);
      this.part.position.copy(this.positionAt(eased));
      this.status.insertion = eased;
      if (this.part.userData.hint) {
        this.part.material.emissive.setHex(HINT_COLOUR).multiplyScalar(0.25 + 0.25 * Math.sin(s * 6));
      }
    }
    this.renderer.render(this.scene, this.camera);
    this.status.frames++;
  }
}
