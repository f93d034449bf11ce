// Every fixture of every phase drawn in place (base frame) at its true tolerance ε, plus a
// marker of constant screen size on point-like ones so that a 5 µm ball is still seen next
// to a 0.7 m robot. Colour: the fixture's residual state at the shown cycle.
import * as THREE from "three";
import { STATE_COLOUR } from "./data.js";
import { placeCylinder } from "./robot.js";

const v3 = (a) => new THREE.Vector3(...a);
const UP = new THREE.Vector3(0, 1, 0);

function translucent(opacity = 0.18) {
  return new THREE.MeshLambertMaterial({ color: 0x888888, transparent: true, opacity, depthWrite: false,
    side: THREE.DoubleSide });
}

function marker(position) {
  const g = new THREE.BufferGeometry().setAttribute("position", new THREE.Float32BufferAttribute(position.toArray(), 3));
  return new THREE.Points(g, new THREE.PointsMaterial({ color: 0x888888, size: 9, sizeAttenuation: false, transparent: true }));
}

function ball(center, radius, material) {
  const m = new THREE.Mesh(new THREE.SphereGeometry(1, 48, 24), material);
  m.position.copy(center);
  m.scale.setScalar(Math.max(radius, 1e-9));
  return m;
}

function orient(obj, dir) {
  obj.quaternion.setFromUnitVectors(UP, dir.clone().normalize());
  return obj;
}

/// Cone with its apex at the group origin opening along +y (half angle a, height h).
function cone(halfAngle, height, material) {
  const r = Math.tan(Math.min(halfAngle, 1.5)) * height;
  const m = new THREE.Mesh(new THREE.ConeGeometry(r, height, 48, 1, true), material);
  m.rotation.x = Math.PI;  // three's cone points +y; turn it so the apex is at the origin
  m.position.y = height / 2;
  const g = new THREE.Group();
  g.add(m);
  return g;
}

function patch(point, normal, size, material) {
  const m = new THREE.Mesh(new THREE.PlaneGeometry(size, size), material);
  m.position.copy(point);
  m.quaternion.setFromUnitVectors(new THREE.Vector3(0, 0, 1), normal.clone().normalize());
  return m;
}

const BUILDERS = {
  dot: (f) => [ball(v3(f.point), f.epsilon, translucent(0.3)), marker(v3(f.point))],
  direction: (f, L) => [orient(cone(f.epsilon, L * 0.5, translucent(0.25)), v3(f.direction))],
  line(f, L) {
    const m = new THREE.Mesh(new THREE.CylinderGeometry(1, 1, 1, 24, 1, true), translucent(0.3));
    const d = v3(f.direction).normalize(), p = v3(f.point);
    placeCylinder(m, p.clone().addScaledVector(d, -L), p.clone().addScaledVector(d, L), f.epsilon);
    const g = new THREE.BufferGeometry().setFromPoints([p.clone().addScaledVector(d, -L), p.clone().addScaledVector(d, L)]);
    return [m, new THREE.Line(g, new THREE.LineBasicMaterial({ color: 0x888888, transparent: true, opacity: 0.9 }))];
  },
  spin: (f, L) => [patch(new THREE.Vector3(), v3(f.direction), L * 0.4, translucent(0.2))],
  plane(f, L) {
    const n = v3(f.normal).normalize(), p = v3(f.point);
    const out = [patch(p.clone().addScaledVector(n, f.epsilon), n, L, translucent(0.25))];
    if (f.side === "on") out.push(patch(p.clone().addScaledVector(n, -f.epsilon), n, L, translucent(0.25)));
    out.push(marker(p));
    return out;
  },
  sphere(f) {
    const c = v3(f.center);
    const bound = f.radius - f.offset + (f.mode === "inside" ? f.epsilon : 0);
    // The sphere itself as a sparse grey wireframe, the boundary the tip may reach coloured.
    const wire = new THREE.Mesh(new THREE.SphereGeometry(1, 24, 12), new THREE.MeshLambertMaterial({ color: 0x99a3b0,
      wireframe: true, transparent: true, opacity: 0.25, depthWrite: false, side: THREE.DoubleSide }));
    wire.position.copy(c);
    wire.scale.setScalar(f.radius);
    wire.userData.fixedColour = true;
    return [wire, ball(c, bound, translucent(0.16))];
  },
  rcm_cone(f, L) {
    const c = orient(cone(f.half_angle, L * 0.5, translucent(0.2)), v3(f.axis));
    c.position.copy(v3(f.apex));
    return [c, ball(v3(f.apex), f.epsilon, translucent(0.3)), marker(v3(f.apex))];
  },
  port_rcm(f, L, shaft) {
    const m = new THREE.Mesh(new THREE.TorusGeometry(f.epsilon, f.epsilon * 0.15, 12, 64), translucent(0.6));
    m.position.copy(v3(f.point));
    m.quaternion.setFromUnitVectors(new THREE.Vector3(0, 0, 1), shaft.clone().normalize());
    return [m, marker(v3(f.point))];
  },
};

const FOLLOWS_TIP = new Set(["direction", "spin"]);

export class FixtureView {
  /// @param shaft the tool axis when the phase starts (orients the port ring)
  constructor(spec, extent, shaft) {
    this.spec = spec;
    this.group = new THREE.Group();
    this.parts = BUILDERS[spec.type](spec, extent, shaft);
    this.parts.forEach((p) => this.group.add(p));
    this.followsTip = FOLLOWS_TIP.has(spec.type);
  }
  update(state, tip) {
    const colour = new THREE.Color(STATE_COLOUR[state]);
    this.group.traverse((o) => { if (o.material && o.material.color && !o.userData.fixedColour) o.material.color.copy(colour); });
    if (this.followsTip) this.group.position.copy(tip);
  }
}
