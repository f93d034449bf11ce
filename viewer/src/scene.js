// The 3-D view: orbit/zoom/pan around the tool's workspace, the robot, the tip's trail and the
// fixtures of the shown cycle's phase. All geometry is drawn relative to the first tip
// position so that micrometre detail survives the GPU's single precision.
import * as THREE from "three";
import { OrbitControls } from "three/examples/jsm/controls/OrbitControls.js";
import { RobotView } from "./robot.js";
import { FixtureView } from "./fixtures.js";
import { phaseAt, residualState } from "./data.js";

function tipOf(d, row) {
  return [d.column("tip_x")[row], d.column("tip_y")[row], d.column("tip_z")[row]];
}
function axisOf(d, row) {
  return [d.column("axis_x")[row], d.column("axis_y")[row], d.column("axis_z")[row]];
}

/// The point that places a fixture (direction and spin follow the tool instead).
const ANCHOR = { dot: "point", line: "point", plane: "point", port_rcm: "point", sphere: "center", rcm_cone: "apex" };

/// Size of the work volume: the tip's path and the fixtures' points [m].
function workExtent(d) {
  const box = new THREE.Box3();
  for (let r = 0; r < d.rows; ++r) box.expandByPoint(new THREE.Vector3(...tipOf(d, r)));
  for (const p of d.phases) for (const f of p.fixtures) {
    const at = ANCHOR[f.type];
    if (at) box.expandByPoint(new THREE.Vector3(...f[at]));
    if (f.type === "sphere") box.union(new THREE.Sphere(new THREE.Vector3(...f.center), f.radius).getBoundingBox(new THREE.Box3()));
  }
  return { box, size: Math.max(box.getSize(new THREE.Vector3()).length(), 0.005) };
}

export class SceneView {
  constructor(container, d) {
    this.d = d;
    this.renderer = new THREE.WebGLRenderer({ antialias: false });  // software WebGL: MSAA costs 4x the fill
    this.renderer.setPixelRatio(window.devicePixelRatio || 1);
    this.renderer.setClearColor(0xf7f8fa);
    container.appendChild(this.renderer.domElement);
    this.container = container;
    const { box, size } = workExtent(d);
    this.origin = new THREE.Vector3(...tipOf(d, 0));
    this.scene = new THREE.Scene();
    this.root = new THREE.Group();
    this.root.position.copy(this.origin).negate();
    this.scene.add(this.root);
    this.scene.add(new THREE.HemisphereLight(0xffffff, 0x667788, 2.0));
    const sun = new THREE.DirectionalLight(0xffffff, 1.5);
    sun.position.set(1, -1, 2);
    this.scene.add(sun);

    this.camera = new THREE.PerspectiveCamera(40, 1, size * 1e-3, size * 1e3);
    this.camera.up.set(0, 0, 1);
    this.controls = new OrbitControls(this.camera, this.renderer.domElement);
    this.workBox = box.clone().translate(this.origin.clone().negate());
    this.controls.addEventListener("change", () => {
      this.fitDepth();
      this.render();
    });

    this.robot = new RobotView(d.robot);
    this.root.add(this.robot.group);
    this.addTrail();
    this.fixtures = d.phases.map((p) => {
      const shaft = new THREE.Vector3(...axisOf(d, d.rowOfCycle(p.first)));
      return p.fixtures.map((f) => {
        const v = new FixtureView(f, size, shaft);
        this.root.add(v.group);
        return v;
      });
    });
    this.resize(false);
    this.frame("tool", false);
    new ResizeObserver(() => this.resize(true)).observe(container);
  }

  addTrail() {
    const d = this.d, pts = new Float32Array(d.rows * 3);
    for (let r = 0; r < d.rows; ++r) {
      const t = tipOf(d, r);
      for (let k = 0; k < 3; ++k) pts[3 * r + k] = t[k] - this.origin.getComponent(k);
    }
    const geometry = () => new THREE.BufferGeometry().setAttribute("position", new THREE.BufferAttribute(pts, 3));
    const all = new THREE.Line(geometry(), new THREE.LineBasicMaterial({ color: 0xb0b8c4, transparent: true, opacity: 0.9 }));
    this.trail = new THREE.Line(geometry(), new THREE.LineBasicMaterial({ color: 0x1f77b4, transparent: true }));
    all.position.copy(this.origin);
    this.trail.position.copy(this.origin);
    this.root.add(all, this.trail);
  }

  /// Points the camera at the tool's work volume ("tool") or at the whole robot ("robot").
  frame(what, draw = true) {
    const box = this.workBox.clone();
    if (what === "robot") box.expandByObject(this.robot.group);
    const centre = box.getCenter(new THREE.Vector3());
    const radius = Math.max(box.getSize(new THREE.Vector3()).length() / 2, 1e-3);
    const fov = THREE.MathUtils.degToRad(this.camera.fov) / 2;
    const dist = (radius / Math.sin(Math.min(fov, fov * this.camera.aspect))) * 1.05;
    this.camera.position.copy(centre).add(new THREE.Vector3(0.55, -0.75, 0.37).normalize().multiplyScalar(dist));
    this.controls.target.copy(centre);
    this.controls.update();
    this.fitDepth();
    if (draw) this.render();
  }

  /// Depth range follows the zoom: micrometre balls and the metre-long robot in one view.
  fitDepth() {
    const dist = this.camera.position.distanceTo(this.controls.target);
    this.camera.near = dist * 1e-3;
    this.camera.far = dist * 1e3;
    this.camera.updateProjectionMatrix();
  }

  resize(draw) {
    const w = this.container.clientWidth, h = this.container.clientHeight;
    if (w === 0 || h === 0) return;
    if (w === this.width && h === this.height) return;
    [this.width, this.height] = [w, h];
    this.renderer.setSize(w, h);
    this.camera.aspect = w / h;
    this.camera.updateProjectionMatrix();
    if (draw) this.render();
  }

  /// Shows decimated row `row`: robot pose, trail up to it, the phase's fixtures coloured.
  show(row) {
    const d = this.d, cycle = d.cycleOfRow(row), phase = phaseAt(d, cycle);
    const q = d.robot.joints.map((j) => (j.column ? d.column(j.column)[row] : 0));
    const tip = tipOf(d, row);
    this.robot.update((i) => q[i], tip, axisOf(d, row));
    this.trail.geometry.setDrawRange(0, row + 1);
    const tipV = new THREE.Vector3(...tip);
    this.fixtures.forEach((views, p) => views.forEach((v) => {
      v.group.visible = p === phase;
      if (p === phase) v.update(residualState(d.column(v.spec.column)[row], v.spec), tipV);
    }));
    this.render();
  }

  render() { this.renderer.render(this.scene, this.camera); }
}
