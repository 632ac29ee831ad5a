"use strict";
// A small 3-D renderer shipped with the console (no library, no download): flat-shaded
// polygons sorted back to front (painter's algorithm) on a canvas 2-D context, with depth fog,
// spheres and lines. World frame: NED [m] (z down). A camera is {eye: [3], R: row-major 3x3
// whose columns are the camera axes in the world (x forward, y right, z down), fov: horizontal
// field of view [rad]}: the same pinhole model as taskqp.operator.sensors.Camera.
const Render = (() => {
  const FOG = [6, 38, 58];
  const LIGHT = normalize([0.3, -0.2, -1.0]); // from above (NED: -z is up)

  function normalize(v) { const n = Math.hypot(v[0], v[1], v[2]) || 1; return [v[0] / n, v[1] / n, v[2] / n]; }
  function cross(a, b) { return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]; }
  function sub(a, b) { return [a[0] - b[0], a[1] - b[1], a[2] - b[2]]; }
  function dot(a, b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
  function toCamera(cam, p) { // R^T (p - eye)
    const d = sub(p, cam.eye), R = cam.R;
    return [R[0] * d[0] + R[3] * d[1] + R[6] * d[2], R[1] * d[0] + R[4] * d[1] + R[7] * d[2],
            R[2] * d[0] + R[5] * d[1] + R[8] * d[2]];
  }
  function lookAt(eye, target) { // camera looking from eye to target, image "down" towards world +z
    const f = normalize(sub(target, eye));
    let r = cross([0, 0, 1], f);
    if (Math.hypot(r[0], r[1], r[2]) < 1e-6) r = [0, 1, 0];
    r = normalize(r);
    const d = cross(f, r);
    return { eye, R: [f[0], r[0], d[0], f[1], r[1], d[1], f[2], r[2], d[2]] };
  }
  function shade(color, normal) {
    const k = 0.35 + 0.65 * Math.abs(dot(normal, LIGHT));
    return [color[0] * k, color[1] * k, color[2] * k];
  }
  function rgb(c) { return `rgb(${c[0] | 0},${c[1] | 0},${c[2] | 0})`; }
  function fogged(c, dist, fogLength) {
    const f = 1 - Math.exp(-dist / fogLength);
    return [c[0] + (FOG[0] - c[0]) * f, c[1] + (FOG[1] - c[1]) * f, c[2] + (FOG[2] - c[2]) * f];
  }
  function boxFaces(centre, half, R, color) { // R: row-major body->world (identity for boxes on axes)
    const corner = (sx, sy, sz) => {
      const b = [sx * half[0], sy * half[1], sz * half[2]];
      return [centre[0] + R[0] * b[0] + R[1] * b[1] + R[2] * b[2],
              centre[1] + R[3] * b[0] + R[4] * b[1] + R[5] * b[2],
              centre[2] + R[6] * b[0] + R[7] * b[1] + R[8] * b[2]];
    };
    const faces = [[[1, -1, -1], [1, 1, -1], [1, 1, 1], [1, -1, 1]], [[-1, -1, -1], [-1, -1, 1], [-1, 1, 1], [-1, 1, -1]],
      [[-1, 1, -1], [-1, 1, 1], [1, 1, 1], [1, 1, -1]], [[-1, -1, -1], [1, -1, -1], [1, -1, 1], [-1, -1, 1]],
      [[-1, -1, -1], [-1, 1, -1], [1, 1, -1], [1, -1, -1]], [[-1, -1, 1], [1, -1, 1], [1, 1, 1], [-1, 1, 1]]];
    return faces.map((f, i) => {
      const pts = f.map(s => corner(s[0], s[1], s[2]));
      const n = normalize(cross(sub(pts[1], pts[0]), sub(pts[2], pts[0])));
      const c = Array.isArray(color[0]) ? color[i] : color;
      return { pts, color: shade(c, n) };
    });
  }
  const IDENTITY = [1, 0, 0, 0, 1, 0, 0, 0, 1];

  // Static scene from the server's "scene" message: seabed quads, panel faces, spheres.
  function buildScene(msg) {
    const polys = [];
    const { x, y, depth } = msg.seabed;
    let dmin = Infinity, dmax = -Infinity;
    depth.forEach(row => row.forEach(d => { dmin = Math.min(dmin, d); dmax = Math.max(dmax, d); }));
    for (let i = 0; i + 1 < x.length; i++) {
      for (let j = 0; j + 1 < y.length; j++) {
        const pts = [[x[i], y[j], depth[i][j]], [x[i + 1], y[j], depth[i + 1][j]],
                     [x[i + 1], y[j + 1], depth[i + 1][j + 1]], [x[i], y[j + 1], depth[i][j + 1]]];
        const n = normalize(cross(sub(pts[1], pts[0]), sub(pts[3], pts[0])));
        const h = (dmax - (pts[0][2] + pts[2][2]) / 2) / Math.max(dmax - dmin, 1e-6); // 0 deep .. 1 high
        const checker = ((i >> 1) + (j >> 1)) % 2 ? 1.0 : 0.93;
        const base = [(150 + 70 * h) * checker, (130 + 50 * h) * checker, (90 + 20 * h) * checker];
        polys.push({ pts, color: shade(base, n) });
      }
    }
    boxFaces(msg.panel.centre, msg.panel.half, IDENTITY,
      [[230, 140, 40], [200, 200, 205], [200, 200, 205], [200, 200, 205], [220, 220, 225], [120, 120, 120]])
      .forEach(f => polys.push(f));
    const spheres = msg.obstacles.map(o => ({ centre: o.centre, radius: o.radius, color: o.name === "buoy" ? [230, 80, 60] : [120, 110, 100], name: o.name }));
    return { polys, spheres, panel: msg.panel, camera: msg.camera, laserAngles: msg.laser.angles };
  }

  // Draw the scene from ``cam``; ``dynamic`` = {vehicle: {position, R}, laser, altimeter, target}.
  function draw(canvas, cam, scene, dynamic, options = {}) {
    const ctx = canvas.getContext("2d");
    const w = canvas.width, h = canvas.height;
    const f = 0.5 * w / Math.tan(0.5 * cam.fov);
    const fogLength = options.fogLength || 30;
    const near = 0.05;
    const sky = ctx.createLinearGradient(0, 0, 0, h);
    sky.addColorStop(0, "#0b4a6e"); sky.addColorStop(1, rgb(FOG));
    ctx.fillStyle = sky; ctx.fillRect(0, 0, w, h);
    const project = p => {
      const c = toCamera(cam, p);
      if (c[0] < near) return null;
      return [0.5 * w + f * c[1] / c[0], 0.5 * h + f * c[2] / c[0], c[0]];
    };
    const items = [];
    const addPoly = poly => {
      const pr = [];
      let far = 0;
      for (const p of poly.pts) { const q = project(p); if (!q) return; pr.push(q); far += q[2]; }
      let inside = false;
      for (const q of pr) if (q[0] > -w && q[0] < 2 * w && q[1] > -h && q[1] < 2 * h) { inside = true; break; }
      if (!inside) return;
      items.push({ depth: far / pr.length, pr, color: poly.color });
    };
    scene.polys.forEach(addPoly);
    if (dynamic && dynamic.vehicle && !options.hideVehicle) {
      boxFaces(dynamic.vehicle.position, [0.75, 0.5, 0.45], dynamic.vehicle.R,
        [[250, 210, 40], [200, 160, 30], [240, 200, 40], [240, 200, 40], [255, 230, 80], [90, 90, 90]]).forEach(addPoly);
    }
    for (const s of scene.spheres) {
      const q = project(s.centre);
      if (!q) continue;
      items.push({ depth: q[2], sphere: s, q, r: f * s.radius / q[2] });
    }
    items.sort((a, b) => b.depth - a.depth);
    for (const it of items) {
      if (it.sphere) {
        const c = fogged(it.sphere.color, it.depth, fogLength);
        const g = ctx.createRadialGradient(it.q[0] - it.r / 3, it.q[1] - it.r / 3, it.r / 8, it.q[0], it.q[1], it.r);
        g.addColorStop(0, rgb([c[0] + 60, c[1] + 60, c[2] + 60])); g.addColorStop(1, rgb([c[0] * 0.5, c[1] * 0.5, c[2] * 0.5]));
        ctx.fillStyle = g; ctx.beginPath(); ctx.arc(it.q[0], it.q[1], Math.max(it.r, 0.5), 0, 2 * Math.PI); ctx.fill();
        continue;
      }
      const c = rgb(fogged(it.color, it.depth, fogLength));
      ctx.fillStyle = c; ctx.strokeStyle = c; ctx.lineWidth = 0.6;
      ctx.beginPath(); ctx.moveTo(it.pr[0][0], it.pr[0][1]);
      for (let k = 1; k < it.pr.length; k++) ctx.lineTo(it.pr[k][0], it.pr[k][1]);
      ctx.closePath(); ctx.fill(); ctx.stroke();
    }
    const line = (a, b, color, width) => {
      const p = project(a), q = project(b);
      if (!p || !q) return;
      ctx.strokeStyle = color; ctx.lineWidth = width; ctx.beginPath(); ctx.moveTo(p[0], p[1]); ctx.lineTo(q[0], q[1]); ctx.stroke();
    };
    if (dynamic && dynamic.laser && options.showRays !== false) {
      const L = dynamic.laser;
      L.hits.forEach((hit, i) => {
        if (hit[0] !== null) line(L.origin, hit, "rgba(255,40,40,0.9)", 1.4);
        else if (L.free) line(L.origin, L.free[i], "rgba(255,120,120,0.25)", 0.8);
      });
    }
    if (dynamic && dynamic.altimeter && dynamic.altimeter.hit[0] !== null && options.showRays !== false) {
      line(dynamic.altimeter.origin, dynamic.altimeter.hit, "rgba(60,255,120,0.95)", 1.6);
    }
    if (dynamic && dynamic.target) {
      const q = project(dynamic.target);
      if (q) { ctx.strokeStyle = "#ffe14d"; ctx.lineWidth = 1.5; ctx.strokeRect(q[0] - 7, q[1] - 7, 14, 14); }
    }
    return items.length;
  }

  return { buildScene, draw, lookAt, toCamera };
})();
