// The robot of the run: forward kinematics of the serial chain (URDF joints: child frame =
// origin · motion(q) in the parent frame), drawn as cylinders between joint origins with a
// sphere at each joint, and the tool shaft ending at the tip.
import * as THREE from "three";

// Every material is transparent and every mesh one shader (Lambert, double-sided): software
// WebGL compiles each distinct shader for hundreds of milliseconds, so the page opens faster.
const LINK_COLOUR = 0x8a9bb0, JOINT_COLOUR = 0x44546a, SHAFT_COLOUR = 0xc0c0c0, TIP_COLOUR = 0x1f77b4;

export function jointMotion(joint, q) {
  const m = new THREE.Matrix4();
  const axis = new THREE.Vector3(...joint.axis).normalize();
  if (joint.type === "prismatic") m.makeTranslation(axis.x * q, axis.y * q, axis.z * q);
  else if (joint.type === "revolute" || joint.type === "continuous") m.makeRotationAxis(axis, q);
  return m;
}

function rowMajor(a) {
  return new THREE.Matrix4().set(...a);
}

/// Link frames (base first) for joint positions q (by chain index; fixed joints ignored).
export function linkFrames(robot, qOfJoint) {
  const frames = [new THREE.Matrix4()];
  robot.joints.forEach((j, i) => {
    const t = frames[i].clone().multiply(rowMajor(j.origin));
    if (j.type !== "fixed") t.multiply(jointMotion(j, qOfJoint(i)));
    frames.push(t);
  });
  return frames;
}

export class RobotView {
  constructor(robot) {
    this.robot = robot;
    this.group = new THREE.Group();
    // Links 1.2 % of the robot's size thick (its joint origins at q = 0).
    const box = new THREE.Box3();
    for (const f of linkFrames(robot, () => 0)) box.expandByPoint(new THREE.Vector3().setFromMatrixPosition(f));
    const radius = Math.max(box.getSize(new THREE.Vector3()).length() * 0.012, 1e-4);
    this.linkMaterial = new THREE.MeshLambertMaterial({ color: LINK_COLOUR, side: THREE.DoubleSide, transparent: true });
    const jointMaterial = new THREE.MeshLambertMaterial({ color: JOINT_COLOUR, side: THREE.DoubleSide, transparent: true });
    this.links = robot.joints.map(() => {
      const m = new THREE.Mesh(new THREE.CylinderGeometry(radius, radius, 1, 16), this.linkMaterial);
      this.group.add(m);
      return m;
    });
    this.joints = robot.joints.map(() => {
      const m = new THREE.Mesh(new THREE.SphereGeometry(radius * 1.6, 16, 12), jointMaterial);
      this.group.add(m);
      return m;
    });
    this.shaftLength = robot.shaft_length;
    this.shaft = new THREE.Mesh(new THREE.CylinderGeometry(1, 1, 1, 16),
      new THREE.MeshLambertMaterial({ color: SHAFT_COLOUR, side: THREE.DoubleSide, transparent: true }));
    this.shaftRadius = robot.shaft_radius;
    this.tip = new THREE.Mesh(new THREE.SphereGeometry(1, 16, 12), new THREE.MeshLambertMaterial({ color: TIP_COLOUR, emissive: TIP_COLOUR, side: THREE.DoubleSide, transparent: true }));
    this.group.add(this.shaft, this.tip);
  }

  /// Poses the links for joint positions q (array by chain index) and the tool at tip/axis.
  update(qOfJoint, tip, axis) {
    const frames = linkFrames(this.robot, qOfJoint);
    const p = frames.map((f) => new THREE.Vector3().setFromMatrixPosition(f));
    this.robot.joints.forEach((_, i) => {
      placeCylinder(this.links[i], p[i], p[i + 1]);
      this.joints[i].position.copy(p[i + 1]);
    });
    const t = new THREE.Vector3(...tip), a = new THREE.Vector3(...axis).normalize();
    const back = t.clone().addScaledVector(a, -this.shaftLength);
    placeCylinder(this.shaft, back, t, this.shaftRadius);
    this.tip.position.copy(t);
    this.tip.scale.setScalar(this.shaftRadius * 1.5);
  }
}

/// Stretches a unit-height cylinder (along y) from a to b; hides it for a zero-length link.
export function placeCylinder(mesh, a, b, radius) {
  const d = b.clone().sub(a);
  const len = d.length();
  mesh.visible = len > 1e-12;
  if (!mesh.visible) return;
  mesh.position.copy(a).addScaledVector(d, 0.5);
  mesh.quaternion.setFromUnitVectors(new THREE.Vector3(0, 1, 0), d.divideScalar(len));
  const r = radius === undefined ? 1 : radius;
  mesh.scale.set(r, len, r);
}
