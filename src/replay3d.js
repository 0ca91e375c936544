// The replay page's 3D view (src/replay.html inlines it after three.js, which defines
// PG3 = {THREE, OrbitControls}): the table, the regions, each object as a prism of its
// polygon and height, the arm's links as capsules between the points the page's data
// gives (forward kinematics is done by `pushgrasp replay`), the tool's shaft and its bar.
// It has no clock of its own: the player calls update() with what to show.
"use strict";
window.replay3d = function (D, canvas) {
  const THREE = PG3.THREE;
  const sc = D.scene;
  const rig = D.rig;
  const [x0, y0, x1, y1] = sc.bounds;
  const size = Math.max(x1 - x0, y1 - y0);
  const centre = new THREE.Vector3((x0 + x1) / 2, (y0 + y1) / 2, 0);

  const renderer = new THREE.WebGLRenderer({ canvas, antialias: true, preserveDrawingBuffer: true });
  renderer.setPixelRatio(1);
  const scene = new THREE.Scene();
  scene.background = new THREE.Color(0xf4f4f4);
  const camera = new THREE.PerspectiveCamera(40, 1, size / 100, size * 20);
  // z up, looking from across the table (high y) at the robot and the table.
  camera.up.set(0, 0, 1);
  camera.position.set(centre.x + 0.5 * size, y1 + 1.3 * size, 1.25 * size);
  const controls = new PG3.OrbitControls(camera, canvas);
  controls.target.set(centre.x, centre.y, 0.12 * size);
  controls.update();

  scene.add(new THREE.AmbientLight(0xffffff, 1.1));
  const sun = new THREE.DirectionalLight(0xffffff, 1.9);
  sun.position.set(centre.x - 0.4 * size, centre.y - 0.8 * size, 1.5 * size);
  scene.add(sun);

  const lambert = (colour) => new THREE.MeshLambertMaterial({ color: new THREE.Color(colour) });
  // The table: a slab under z = 0 over the drawing's bounds.
  const table = new THREE.Mesh(new THREE.BoxGeometry(x1 - x0, y1 - y0, 0.02), lambert("#d9d2c3"));
  table.position.set(centre.x, centre.y, -0.01);
  scene.add(table);

  const shapeOf = (pts) => {
    const s = new THREE.Shape();
    pts.forEach((p, k) => (k ? s.lineTo(p[0], p[1]) : s.moveTo(p[0], p[1])));
    s.closePath();
    return s;
  };
  for (const r of sc.regions) {
    const m = new THREE.Mesh(new THREE.ShapeGeometry(shapeOf(r.polygon)),
      new THREE.MeshLambertMaterial({ color: new THREE.Color(r.edge), transparent: true, opacity: 0.45 }));
    m.position.z = 0.0005;
    scene.add(m);
  }

  // Objects: prisms from z = 0 (their reference point's frame) up to their height.
  const objects = sc.objects.map((o) => {
    const g = new THREE.ExtrudeGeometry(shapeOf(sc.shapes[o.shape]), { depth: o.height, bevelEnabled: false });
    const m = new THREE.Mesh(g, lambert(o.colour));
    scene.add(m);
    return m;
  });

  // The robot: a cylinder and two balls per link, the shaft, the bar.
  const armMaterial = lambert("#8a93a6");
  const toolMaterial = lambert("#3c3c3c");
  const barMaterial = lambert("#e60078");
  const robot = new THREE.Group();
  scene.add(robot);
  const unitCylinder = new THREE.CylinderGeometry(1, 1, 1, 20);
  const unitBall = new THREE.SphereGeometry(1, 20, 12);
  const rod = (r, material) => {
    const body = new THREE.Mesh(unitCylinder, material);
    const a = new THREE.Mesh(unitBall, material), b = new THREE.Mesh(unitBall, material);
    for (const m of [a, b]) { m.scale.setScalar(r); robot.add(m); }
    robot.add(body);
    return { body, a, b, r };
  };
  const links = rig.links.map(([, , r]) => rod(r, armMaterial));
  const shaft = rod(rig.shaft_radius, toolMaterial);
  const [barW, barT, barH] = rig.bar;
  const bar = new THREE.Mesh(new THREE.BoxGeometry(barW, barT, barH), barMaterial);
  robot.add(bar);
  const up = new THREE.Vector3(0, 1, 0);
  const pa = new THREE.Vector3(), pb = new THREE.Vector3(), d = new THREE.Vector3();
  function place(link, p, ia, ib) {
    pa.set(p[3 * ia], p[3 * ia + 1], p[3 * ia + 2]);
    pb.set(p[3 * ib], p[3 * ib + 1], p[3 * ib + 2]);
    d.subVectors(pb, pa);
    const len = d.length();
    link.a.position.copy(pa);
    link.b.position.copy(pb);
    link.body.visible = len > 1e-6;
    if (len > 1e-6) {
      link.body.position.addVectors(pa, pb).multiplyScalar(0.5);
      link.body.quaternion.setFromUnitVectors(up, d.divideScalar(len));
      link.body.scale.set(link.r, len, link.r);
    }
  }

  function resize() {
    const w = canvas.clientWidth, h = canvas.clientHeight;
    if (canvas.width !== w || canvas.height !== h) renderer.setSize(w, h, false);
    camera.aspect = w / Math.max(h, 1);
    camera.updateProjectionMatrix();
  }
  function draw() { resize(); renderer.render(scene, camera); }
  controls.addEventListener("change", draw);
  window.addEventListener("resize", draw);

  const q = new THREE.Quaternion();
  return {
    /** Shows `poses` (8 numbers an object: x, y, theta, z, qx, qy, qz, qw) and the rig's
     *  points `p` (x, y, z each) with the bar at `yaw`. */
    update(poses, p, yaw) {
      objects.forEach((m, i) => {
        const j = 8 * i;
        m.position.set(poses[j], poses[j + 1], poses[j + 3]);
        m.quaternion.copy(q.set(poses[j + 4], poses[j + 5], poses[j + 6], poses[j + 7]).normalize());
      });
      rig.links.forEach(([a, b], k) => place(links[k], p, a, b));
      place(shaft, p, rig.shaft[0], rig.shaft[1]);
      const t = 3 * rig.shaft[1];
      bar.position.set(p[t], p[t + 1], p[t + 2] + barH / 2);
      bar.rotation.set(0, 0, yaw);
      draw();
    },
    /** The rendered picture's pixels that are not the background, and the robot's alone
     *  (drawn again in one flat colour with everything else hidden): their count and
     *  centre, for tests. */
    probe() {
      draw();
      const gl = renderer.getContext();
      const w = gl.drawingBufferWidth, h = gl.drawingBufferHeight;
      const px = new Uint8Array(4 * w * h);
      // The background is the top left pixel's colour (rows come bottom first): the view
      // looks down onto the table, whose far edge is below the picture's top.
      const count = () => {
        gl.readPixels(0, 0, w, h, gl.RGBA, gl.UNSIGNED_BYTE, px);
        let n = 0, sx = 0, sy = 0;
        const top = 4 * w * (h - 1);
        const bg = [px[top], px[top + 1], px[top + 2]];
        for (let k = 0; k < w * h; k++) {
          if (px[4 * k] !== bg[0] || px[4 * k + 1] !== bg[1] || px[4 * k + 2] !== bg[2]) { n++; sx += k % w; sy += Math.floor(k / w); }
        }
        return { n, x: n ? sx / n : 0, y: n ? h - sy / n : 0 };
      };
      const all = count();
      const shown = scene.children.map((c) => c.visible);
      scene.children.forEach((c) => { c.visible = c === robot; });
      const background = scene.background;
      scene.background = new THREE.Color(0x000000);
      scene.overrideMaterial = new THREE.MeshBasicMaterial({ color: 0xffffff });
      renderer.render(scene, camera);
      const arm = count();
      scene.overrideMaterial = null;
      scene.background = background;
      scene.children.forEach((c, k) => { c.visible = shown[k]; });
      draw();
      return { ink: all.n / (w * h), arm: arm.n, armX: arm.x, armY: arm.y };
    },
  };
};
