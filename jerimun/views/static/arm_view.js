// The Jeri-Mun arm drawn in the browser: a small perspective renderer on a 2D canvas.
//
// Why a 2D canvas and not WebGL/three.js: a classroom laptop (or a headless browser) often
// has no usable GPU, and the whole scene is a few capsules, lines and points; drawing them
// with Canvas 2D takes well under a millisecond and needs no third-party code to ship.
//
// The kernel sends `scene` once (capsule radii from the safety model, the bench, the
// gripper's finger sizes), then only what changes: `pose` (the joint origins, the tool
// frame, the gripper opening, validity and reasons), `target`, and the extras (`frames`,
// `markers`, `ghosts`, `clouds`, `animation`).  See jerimun/view3d.py.

const VALID = [31, 78, 121];
const INVALID = [214, 39, 40];
const BASE = [110, 110, 110];
const FOV = (40 * Math.PI) / 180;
const HOME = { azim: -58, elev: 24, dist: 1150, center: null };

const sub = (a, b) => [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
const add = (a, b) => [a[0] + b[0], a[1] + b[1], a[2] + b[2]];
const mul = (a, s) => [a[0] * s, a[1] * s, a[2] * s];
const dot = (a, b) => a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
const cross = (a, b) => [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
const norm = (a) => mul(a, 1 / (Math.hypot(a[0], a[1], a[2]) || 1));
const rgb = (c, a = 1) => `rgba(${c[0]},${c[1]},${c[2]},${a})`;
const shade = (c, k) => c.map((v) => Math.max(0, Math.min(255, Math.round(v * k))));
const col = (R, j) => [R[j], R[3 + j], R[6 + j]]; // column j of a row-major 3x3

// A state's joint origins as five [x, y, z]: the kernel sends them flat (15 numbers).
const nested = new WeakMap();
function pts(s) {
  const p = s.p;
  if (typeof p[0] !== "number") return p;
  if (!nested.has(s)) nested.set(s, [0, 1, 2, 3, 4].map((i) => p.slice(3 * i, 3 * i + 3)));
  return nested.get(s);
}

function parseColor(s, fallback) {
  if (Array.isArray(s)) return s;
  if (typeof s === "string" && /^#[0-9a-f]{6}$/i.test(s)) {
    return [1, 3, 5].map((i) => parseInt(s.slice(i, i + 2), 16));
  }
  return fallback;
}

class Camera {
  constructor(center) {
    this.home = { ...HOME, center: center.slice() };
    this.reset();
  }
  reset() {
    this.azim = this.home.azim;
    this.elev = this.home.elev;
    this.dist = this.home.dist;
    this.center = this.home.center.slice();
  }
  set(c) {
    if (!c) return;
    if (Number.isFinite(c.azim)) this.azim = c.azim;
    if (Number.isFinite(c.elev)) this.elev = Math.max(-5, Math.min(89, c.elev));
    if (Number.isFinite(c.dist)) this.dist = Math.max(150, Math.min(6000, c.dist));
    if (Array.isArray(c.center) && c.center.length === 3) this.center = c.center.map(Number);
  }
  frame(w, h) {
    const a = (this.azim * Math.PI) / 180;
    const e = (this.elev * Math.PI) / 180;
    const eye = add(this.center, mul([Math.cos(e) * Math.cos(a), Math.cos(e) * Math.sin(a), Math.sin(e)], this.dist));
    const f = norm(sub(this.center, eye));
    const r = norm(cross(f, [0, 0, 1]));
    const u = cross(r, f);
    const k = h / (2 * Math.tan(FOV / 2));
    this.eye = eye;
    this.f = f;
    this.r = r;
    this.u = u;
    this.k = k;
    this.w = w;
    this.h = h;
  }
  // world point -> [screen x, screen y, depth]
  p(P) {
    const v = sub(P, this.eye);
    const z = Math.max(1, dot(v, this.f));
    return [this.w / 2 + (this.k * dot(v, this.r)) / z, this.h / 2 - (this.k * dot(v, this.u)) / z, z];
  }
  // the world point on the plane z = z0 under screen point (sx, sy), or null
  onPlane(sx, sy, z0) {
    const x = (sx - this.w / 2) / this.k;
    const y = -(sy - this.h / 2) / this.k;
    const d = add(add(mul(this.r, x), mul(this.u, y)), this.f);
    if (Math.abs(d[2]) < 1e-9) return null;
    const t = (z0 - this.eye[2]) / d[2];
    return t > 0 ? add(this.eye, mul(d, t)) : null;
  }
}

function capsulePath(ctx, a, b, ra, rb) {
  const dx = b[0] - a[0];
  const dy = b[1] - a[1];
  const len = Math.hypot(dx, dy);
  ctx.beginPath();
  if (len < 1e-6) {
    ctx.arc(a[0], a[1], Math.max(ra, rb), 0, 2 * Math.PI);
    return;
  }
  const nx = -dy / len;
  const ny = dx / len;
  const tn = Math.atan2(ny, nx);
  ctx.moveTo(a[0] + nx * ra, a[1] + ny * ra);
  ctx.lineTo(b[0] + nx * rb, b[1] + ny * rb);
  ctx.arc(b[0], b[1], rb, tn, tn - Math.PI, true);
  ctx.lineTo(a[0] - nx * ra, a[1] - ny * ra);
  ctx.arc(a[0], a[1], ra, tn + Math.PI, tn, true);
  ctx.closePath();
}

function fingers(fin, p, R, opening) {
  const g = Math.max(0, Math.min(1, opening));
  const half = fin.closed + (fin.open - fin.closed) * g;
  const side = col(R, 1);
  const palm = sub(p, mul(col(R, 2), fin.length));
  return [sub(p, mul(side, half)), sub(palm, mul(side, half)), add(palm, mul(side, half)), add(p, mul(side, half))];
}

// Forward kinematics of the Jeri-Mun chain, as jerimun.kinematics computes it: the joint
// origins (base, shoulder, elbow, wrist, tool) and the tool frame's rotation with the gripper
// channel at zero.  Used only to draw a slider's pose at once; the kernel's answer (the same
// points, plus the validator's verdict) follows and replaces it.
export function fk(q, lengths) {
  const [a1, a2, a3, a4] = lengths;
  const d = Math.PI / 180;
  const t1 = q[0] * d;
  const p2 = q[1] * d;
  const p3 = (q[1] + 90 + q[2]) * d;
  const p4 = (q[1] + 90 + q[2] + q[3]) * d;
  const s1 = Math.sin(t1);
  const c1 = Math.cos(t1);
  const s4 = Math.sin(p4);
  const c4 = Math.cos(p4);
  const r = [0, 0];
  const z = [0, a1];
  for (const [len, phi] of [[a2, p2], [a3, p3], [a4, p4]]) {
    r.push(r[r.length - 1] + len * Math.sin(phi));
    z.push(z[z.length - 1] + len * Math.cos(phi));
  }
  const p = r.map((ri, i) => [c1 * ri, s1 * ri, z[i]]);
  const R = [c1 * c4, -s1, c1 * s4, s1 * c4, c1, s1 * s4, -s4, 0, c4];
  return { p, R };
}

function render({ model, el }) {
  const root = document.createElement("div");
  root.className = "jerimun-view";
  root.style.cssText = "position:relative;width:100%;min-width:240px;user-select:none;";
  const canvas = document.createElement("canvas");
  canvas.className = "jerimun-view-canvas";
  canvas.style.cssText = "display:block;width:100%;cursor:grab;touch-action:none;";
  canvas.tabIndex = 0;
  const info = document.createElement("div");
  info.className = "jerimun-view-info";
  info.style.cssText =
    "position:absolute;left:8px;top:6px;font:12px/1.35 sans-serif;color:#444;pointer-events:none;max-width:70%;";
  const reasons = document.createElement("div");
  reasons.className = "jerimun-view-reasons";
  reasons.style.cssText =
    "position:absolute;left:8px;bottom:6px;font:12px/1.35 sans-serif;color:#b00;pointer-events:none;max-width:90%;";
  const reset = document.createElement("button");
  reset.className = "jerimun-view-reset";
  reset.textContent = "reset view";
  reset.title = "back to the starting view (or double-click the picture)";
  reset.style.cssText = "position:absolute;right:6px;top:6px;font:11px sans-serif;padding:2px 6px;cursor:pointer;";
  root.append(canvas, info, reasons, reset);
  el.appendChild(root);

  const ctx = canvas.getContext("2d", { willReadFrequently: true });
  const scene = model.get("scene") || {};
  const cam = new Camera(scene.center || [140, 0, 150]);
  cam.set(model.get("camera"));
  let width = 0;
  let height = 0;
  let dirty = true;
  let raf = 0;
  let anim = null; // {frames, fps, loop, first, t0}
  // A pose drawn from the panel's sliders before the kernel's answer: {q, t}; dropped when the
  // kernel's pose for the same angles arrives, or after PENDING_MS without one.
  let pending = null;
  let noAnswer = false;
  const PENDING_MS = 1000;

  function size() {
    const w = Math.max(240, Math.round(root.clientWidth || el.clientWidth || 540));
    const h = Math.max(160, Math.round(model.get("height") || 440));
    const dpr = window.devicePixelRatio || 1;
    if (w !== width || h !== height || canvas.width !== Math.round(w * dpr)) {
      width = w;
      height = h;
      canvas.width = Math.round(w * dpr);
      canvas.height = Math.round(h * dpr);
      canvas.style.height = `${h}px`;
      ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
      dirty = true;
    }
  }

  function request() {
    dirty = true;
    if (!raf) raf = requestAnimationFrame(frame);
  }

  function frame(now) {
    raf = 0;
    if (anim && !anim.done) {
      if (anim.t0 === null) anim.t0 = now;
      request();
    }
    if (pending) {
      // keep looking, to notice a missing answer
      if (now - pending.t > PENDING_MS) dirty = true;
      if (!raf) raf = requestAnimationFrame(frame);
    }
    if (dirty) {
      dirty = false;
      draw(now);
    }
  }

  // ---- drawing -------------------------------------------------------------------------
  function drawBench(b) {
    const z = b.z || 0;
    const [x0, x1] = b.x;
    const [y0, y1] = b.y;
    const corners = [[x0, y0, z], [x1, y0, z], [x1, y1, z], [x0, y1, z]].map((P) => cam.p(P));
    ctx.beginPath();
    corners.forEach((c, i) => (i ? ctx.lineTo(c[0], c[1]) : ctx.moveTo(c[0], c[1])));
    ctx.closePath();
    ctx.fillStyle = "rgba(200,195,184,0.55)";
    ctx.fill();
    ctx.strokeStyle = "#8a857a";
    ctx.lineWidth = 1;
    ctx.stroke();
    const step = b.grid || 100;
    ctx.beginPath();
    for (let x = Math.ceil(x0 / step) * step; x <= x1 + 1e-9; x += step) {
      const a = cam.p([x, y0, z]);
      const c = cam.p([x, y1, z]);
      ctx.moveTo(a[0], a[1]);
      ctx.lineTo(c[0], c[1]);
    }
    for (let y = Math.ceil(y0 / step) * step; y <= y1 + 1e-9; y += step) {
      const a = cam.p([x0, y, z]);
      const c = cam.p([x1, y, z]);
      ctx.moveTo(a[0], a[1]);
      ctx.lineTo(c[0], c[1]);
    }
    ctx.strokeStyle = "rgba(120,114,100,0.55)";
    ctx.lineWidth = 0.7;
    ctx.stroke();
  }

  function triad(items, p, R, size, label, alpha = 1) {
    const colors = ["#c0392b", "#27ae60", "#2c6fbb"];
    for (let j = 0; j < 3; j++) {
      const q = add(p, mul(col(R, j), size));
      const a = cam.p(p);
      const b = cam.p(q);
      items.push({
        z: (a[2] + b[2]) / 2 - 0.5,
        draw: () => {
          ctx.globalAlpha = alpha;
          ctx.strokeStyle = colors[j];
          ctx.lineWidth = 2.2;
          ctx.beginPath();
          ctx.moveTo(a[0], a[1]);
          ctx.lineTo(b[0], b[1]);
          ctx.stroke();
          ctx.fillStyle = colors[j];
          ctx.font = "11px sans-serif";
          ctx.fillText("xyz"[j], b[0] + 2, b[1] - 2);
          ctx.globalAlpha = 1;
        },
      });
    }
    if (label) {
      const a = cam.p(p);
      items.push({
        z: a[2] - 1,
        draw: () => {
          ctx.fillStyle = "#333";
          ctx.font = "11px sans-serif";
          ctx.fillText(label, a[0] + 4, a[1] + 12);
        },
      });
    }
  }

  // an arm state {p: 5 joint origins, R, g, ok} as capsules, joints, fingers, tool axes
  function arm(items, s, opts) {
    const caps = scene.capsules || [];
    const base = opts.color || (s.ok === false ? INVALID : VALID);
    const alpha = opts.alpha ?? 1;
    const P = pts(s);
    // the shadow on the bench (depth cue)
    if (opts.shadow) {
      for (const c of caps) {
        const a = cam.p([P[c.a][0], P[c.a][1], 0]);
        const b = cam.p([P[c.b][0], P[c.b][1], 0]);
        items.push({
          z: 1e9 - 1, // just above the bench, under everything else
          draw: () => {
            capsulePath(ctx, a, b, (cam.k * c.r) / a[2], (cam.k * c.r) / b[2]);
            ctx.fillStyle = "rgba(60,55,45,0.13)";
            ctx.fill();
          },
        });
      }
    }
    for (const c of caps) {
      const a = cam.p(P[c.a]);
      const b = cam.p(P[c.b]);
      const ra = (cam.k * c.r) / a[2];
      const rb = (cam.k * c.r) / b[2];
      const isGrip = c.b === 4 && !c.fixed;
      const color = c.fixed ? BASE : base;
      items.push({
        z: (a[2] + b[2]) / 2,
        draw: () => {
          capsulePath(ctx, a, b, ra, rb);
          const dx = b[0] - a[0];
          const dy = b[1] - a[1];
          const len = Math.hypot(dx, dy) || 1;
          const nx = -dy / len;
          const ny = dx / len;
          const r = (ra + rb) / 2;
          const g = ctx.createLinearGradient(a[0] - nx * r, a[1] - ny * r, a[0] + nx * r, a[1] + ny * r);
          const aa = isGrip ? 0.28 * alpha : alpha;
          g.addColorStop(0, rgb(shade(color, 0.6), aa));
          g.addColorStop(0.4, rgb(shade(color, 1.25), aa));
          g.addColorStop(1, rgb(shade(color, 0.75), aa));
          ctx.fillStyle = g;
          ctx.fill();
          ctx.strokeStyle = rgb(shade(color, 0.5), isGrip ? 0.5 * alpha : 0.8 * alpha);
          ctx.lineWidth = 1;
          ctx.stroke();
        },
      });
    }
    // the joints: white discs at shoulder, elbow, wrist
    for (let i = 1; i < 4; i++) {
      const a = cam.p(P[i]);
      items.push({
        z: a[2] - 30,
        draw: () => {
          ctx.beginPath();
          ctx.arc(a[0], a[1], Math.max(2.5, (cam.k * 7) / a[2]), 0, 2 * Math.PI);
          ctx.fillStyle = rgb([255, 255, 255], alpha);
          ctx.fill();
          ctx.strokeStyle = rgb(shade(base, 0.7), alpha);
          ctx.lineWidth = 1.5;
          ctx.stroke();
        },
      });
    }
    if (s.R && scene.fingers) {
      const f = fingers(scene.fingers, P[4], s.R, s.g ?? 0).map((Q) => cam.p(Q));
      items.push({
        z: f.reduce((m, v) => m + v[2], 0) / 4 - 25,
        draw: () => {
          ctx.beginPath();
          f.forEach((v, i) => (i ? ctx.lineTo(v[0], v[1]) : ctx.moveTo(v[0], v[1])));
          ctx.strokeStyle = rgb([50, 50, 50], alpha);
          ctx.lineWidth = 3;
          ctx.lineJoin = "round";
          ctx.stroke();
        },
      });
      if (opts.axes) triad(items, P[4], s.R, 55, "", alpha);
    }
    if (opts.label) {
      // at the elbow (the branches of one IK target share their tool point), moved down
      // below any label already there (mirrored branches share their elbow too)
      const a = cam.p(P[2]);
      const at = placeLabel(a[0] + 8, a[1] - 8);
      items.push({
        z: a[2] - 40,
        draw: () => {
          ctx.fillStyle = rgb(base, 1);
          ctx.font = "11px sans-serif";
          ctx.fillText(opts.label, at[0], at[1]);
        },
      });
    }
  }

  function marker(items, m, draggable) {
    const a = cam.p(m.p);
    const c = parseColor(m.color, [44, 160, 44]);
    const r = Math.max(4, (cam.k * (m.size || 9)) / a[2]);
    items.push({
      z: a[2] - 50,
      draw: () => {
        ctx.beginPath();
        ctx.arc(a[0], a[1], r, 0, 2 * Math.PI);
        ctx.fillStyle = rgb(c, 0.35);
        ctx.fill();
        ctx.strokeStyle = rgb(c, 1);
        ctx.lineWidth = 2;
        ctx.stroke();
        ctx.beginPath();
        ctx.moveTo(a[0] - r * 1.6, a[1]);
        ctx.lineTo(a[0] + r * 1.6, a[1]);
        ctx.moveTo(a[0], a[1] - r * 1.6);
        ctx.lineTo(a[0], a[1] + r * 1.6);
        ctx.stroke();
        if (draggable) {
          // a drop line to the bench: where the target stands
          const g = cam.p([m.p[0], m.p[1], 0]);
          ctx.setLineDash([3, 3]);
          ctx.beginPath();
          ctx.moveTo(a[0], a[1]);
          ctx.lineTo(g[0], g[1]);
          ctx.lineWidth = 1;
          ctx.stroke();
          ctx.setLineDash([]);
        }
        if (m.label) {
          ctx.fillStyle = rgb(c, 1);
          ctx.font = "11px sans-serif";
          ctx.fillText(m.label, a[0] + r + 4, a[1] - r);
        }
      },
    });
    return { x: a[0], y: a[1], r };
  }

  function points(cloud) {
    const buf = cloud.points;
    if (!buf) return;
    const view = buf instanceof DataView ? buf : new DataView(buf.buffer || buf);
    const n = Math.floor(view.byteLength / 12);
    const c = parseColor(cloud.color, [120, 120, 120]);
    const s = cloud.size || 2;
    ctx.fillStyle = rgb(c, cloud.alpha ?? 0.5);
    for (let i = 0; i < n; i++) {
      const o = i * 12;
      const q = cam.p([view.getFloat32(o, true), view.getFloat32(o + 4, true), view.getFloat32(o + 8, true)]);
      ctx.fillRect(q[0] - s / 2, q[1] - s / 2, s, s);
    }
  }

  function polyline(pts, color, width = 1.5, dash = null) {
    if (!pts || pts.length < 2) return;
    ctx.beginPath();
    pts.forEach((P, i) => {
      const a = cam.p(P);
      if (i) ctx.lineTo(a[0], a[1]);
      else ctx.moveTo(a[0], a[1]);
    });
    ctx.strokeStyle = color;
    ctx.lineWidth = width;
    if (dash) ctx.setLineDash(dash);
    ctx.stroke();
    ctx.setLineDash([]);
  }

  let targetHit = null;
  let placed = []; // the labels of this frame's arms, so that none is written over another
  function placeLabel(x, y) {
    while (placed.some((q) => Math.abs(q[0] - x) < 90 && Math.abs(q[1] - y) < 12)) y += 13;
    placed.push([x, y]);
    return [x, y];
  }

  function draw(now) {
    placed = [];
    size();
    cam.frame(width, height);
    ctx.clearRect(0, 0, width, height);
    ctx.fillStyle = "#ffffff";
    ctx.fillRect(0, 0, width, height);
    if (scene.bench) drawBench(scene.bench);
    for (const c of model.get("clouds") || []) points(c);
    const items = [];
    // the world axes at a corner of the bench
    if (scene.bench) {
      const b = scene.bench;
      triad(items, [b.x[0] + 40, b.y[0] + 40, b.z || 0], [1, 0, 0, 0, 1, 0, 0, 0, 1], 90, "", 0.9);
    }
    for (const fr of model.get("frames") || []) {
      triad(items, fr.p, fr.R, fr.size || 60, fr.label || "");
    }
    for (const g of model.get("ghosts") || []) {
      arm(items, g, { color: parseColor(g.color, g.ok === false ? INVALID : [90, 140, 190]), alpha: g.alpha ?? 0.35, label: g.label });
    }
    let live = model.get("pose");
    let status = noAnswer ? "no answer from the kernel: the last pose it checked is shown" : "";
    if (pending && !anim && live && live.q && scene.lengths) {
      if (now - pending.t > PENDING_MS) {
        pending = null;
        noAnswer = true;
      } else {
        const g = scene.gripper_range || [0, 90];
        const k = fk(pending.q, scene.lengths);
        live = { ...live, p: k.p, R: k.R, g: (pending.q[4] - g[0]) / (g[1] - g[0]), q: pending.q, pending: true };
        status = "checking…";
      }
    }
    let refusedText = live && live.ok === false ? live.reasons || [] : [];
    if (anim) {
      const fr = anim.frames;
      let i = anim.done ? fr.length - 1 : Math.floor(((now - anim.t0) * anim.fps) / 1000);
      if (i >= fr.length) {
        if (anim.loop) {
          anim.t0 = now;
          i = 0;
        } else {
          i = fr.length - 1;
          anim.done = true;
          model.set("playing", false); // the last pose stays shown until stop()
          model.save_changes();
        }
      }
      const f = fr[i];
      if (f.p) {
        live = f;
        const tools = fr.filter((s) => s.p).map((s) => pts(s)[4]);
        const k = anim.first;
        if (k !== null && k !== undefined && k >= 0) {
          polyline(tools.slice(0, k + 1), "rgba(44,160,44,0.9)", 1.5);
          polyline(tools.slice(k), "rgba(214,39,40,0.9)", 1.5, [4, 3]);
          arm(items, fr[k], { color: INVALID, alpha: 0.3, label: `first refused: pose ${k}` });
        } else {
          polyline(tools, "rgba(44,160,44,0.9)", 1.5);
        }
        refusedText = live.ok === false ? live.reasons || ["refused"] : [];
      }
      for (const t of f.triads || []) triad(items, t.p, t.R, t.size || 60, t.label || "");
      status = `${f.p ? "pose" : "step"} ${i + 1} / ${fr.length}${anim.done ? " (done)" : ""}`;
    }
    if (live && live.p && model.get("show_arm")) arm(items, live, { shadow: true, axes: model.get("show_axes") });
    for (const m of model.get("markers") || []) marker(items, m, false);
    const t = model.get("target");
    targetHit = null;
    if (Array.isArray(t) && t.length === 3) {
      targetHit = marker(items, { p: t, color: "#2ca02c", label: model.get("target_draggable") ? "drag me" : "" }, model.get("target_draggable"));
    }
    items.sort((a, b) => b.z - a.z);
    for (const it of items) it.draw();
    // text
    const lines = [];
    if (model.get("title")) lines.push(`<b>${escapeHtml(model.get("title"))}</b>`);
    if (live && live.p && model.get("show_arm")) {
      const p = pts(live)[4];
      lines.push(`tool at (${p[0].toFixed(0)}, ${p[1].toFixed(0)}, ${p[2].toFixed(0)}) mm`);
    }
    if (status) lines.push(status);
    info.innerHTML = lines.join("<br>");
    reasons.innerHTML = refusedText.length
      ? "<b>refused:</b> " + refusedText.map(escapeHtml).join("; ")
      : "";
    canvas.dataset.drawn = live && live.pending ? "pending" : String(live && live.seq !== undefined ? live.seq : "");
    canvas.dataset.q0 = live && live.q ? String(live.q[0]) : "";
    // where the target marker is, in CSS pixels from the canvas's corner (for tests and tools)
    canvas.dataset.targetXy = targetHit ? `${targetHit.x.toFixed(1)},${targetHit.y.toFixed(1)}` : "";
    const answer = model.get("pose"); // the kernel's latest pose: the verdict drawn comes from it
    canvas.dataset.verdictQ0 = answer && answer.q ? String(answer.q[0]) : "";
    canvas.dataset.ok = live ? String(live.ok !== false) : "";
  }

  function escapeHtml(s) {
    return String(s).replace(/[&<>"']/g, (c) => ({ "&": "&amp;", "<": "&lt;", ">": "&gt;", '"': "&quot;", "'": "&#39;" })[c]);
  }

  // ---- the mouse -----------------------------------------------------------------------
  let drag = null;
  canvas.addEventListener("contextmenu", (e) => e.preventDefault());
  canvas.addEventListener("pointerdown", (e) => {
    const r = canvas.getBoundingClientRect();
    const x = e.clientX - r.left;
    const y = e.clientY - r.top;
    let mode = e.button === 2 || e.button === 1 || e.ctrlKey ? "pan" : "orbit";
    if (targetHit && model.get("target_draggable") && e.button === 0 && Math.hypot(x - targetHit.x, y - targetHit.y) <= targetHit.r + 8) {
      mode = e.shiftKey ? "lift" : "move";
    } else if (e.shiftKey) {
      mode = "pan";
    }
    drag = { mode, x, y, z0: (model.get("target") || [0, 0, 0])[2] };
    canvas.setPointerCapture(e.pointerId);
    canvas.style.cursor = "grabbing";
    e.preventDefault();
  });
  canvas.addEventListener("pointermove", (e) => {
    if (!drag) return;
    const r = canvas.getBoundingClientRect();
    const x = e.clientX - r.left;
    const y = e.clientY - r.top;
    const dx = x - drag.x;
    const dy = y - drag.y;
    if (drag.mode === "orbit") {
      cam.azim -= dx * 0.4;
      cam.elev = Math.max(-5, Math.min(89, cam.elev + dy * 0.4));
    } else if (drag.mode === "pan") {
      const s = cam.dist / cam.k;
      cam.center = add(cam.center, add(mul(cam.r, -dx * s), mul(cam.u, dy * s)));
    } else if (drag.mode === "move") {
      const t = model.get("target");
      const P = cam.onPlane(x, y, t[2]);
      if (P) setTarget([P[0], P[1], t[2]]);
    } else if (drag.mode === "lift") {
      const t = model.get("target");
      const s = cam.dist / cam.k;
      setTarget([t[0], t[1], Math.max(0, t[2] - dy * s)]);
    }
    drag.x = x;
    drag.y = y;
    request();
  });
  const end = (e) => {
    if (!drag) return;
    const moved = drag.mode === "orbit" || drag.mode === "pan";
    drag = null;
    canvas.style.cursor = "grab";
    if (e && e.pointerId !== undefined && canvas.hasPointerCapture(e.pointerId)) canvas.releasePointerCapture(e.pointerId);
    if (moved) {
      model.set("camera", { azim: cam.azim, elev: cam.elev, dist: cam.dist, center: cam.center });
      model.save_changes();
    }
  };
  canvas.addEventListener("pointerup", end);
  canvas.addEventListener("pointercancel", end);
  canvas.addEventListener(
    "wheel",
    (e) => {
      e.preventDefault();
      cam.dist = Math.max(150, Math.min(6000, cam.dist * Math.exp(e.deltaY * 0.001)));
      request();
    },
    { passive: false },
  );
  canvas.addEventListener("dblclick", () => resetView());
  reset.addEventListener("click", () => resetView());

  function setTarget(p) {
    model.set("target", p.map((v) => Math.round(v * 10) / 10));
    model.save_changes();
  }

  function resetView() {
    cam.reset();
    model.set("camera", {});
    model.save_changes();
    request();
  }

  // ---- the model -----------------------------------------------------------------------
  const redraw = () => request();
  const onPose = () => {
    const s = model.get("pose");
    if (pending && s && s.q && s.q.every((v, i) => Math.abs(v - pending.q[i]) < 1e-6)) pending = null;
    noAnswer = false;
    request();
  };
  model.on("change:pose", onPose);
  // The panel's joint sliders: a change made in this browser (not one the kernel sent) is
  // drawn at once from fk(); the kernel's checked pose follows.
  const sliderModels = [];
  const onSlider = (i) => (m) => {
    if (!model.get("predict") || m._state_lock) return; // the kernel set it: its pose follows
    const base = pending ? pending.q : (model.get("pose") || {}).q;
    if (!base) return;
    const q = base.slice();
    q[i] = Number(m.get("value"));
    if (!Number.isFinite(q[i])) return;
    pending = { q, t: performance.now() };
    request();
  };
  (async () => {
    const refs = model.get("sliders") || [];
    for (let i = 0; i < refs.length; i++) {
      const ref = refs[i];
      if (typeof ref !== "string" || !ref.startsWith("IPY_MODEL_")) continue;
      try {
        const m = await model.widget_manager.get_model(ref.slice(10));
        const cb = onSlider(i);
        m.on("change:value", cb);
        sliderModels.push([m, cb]);
      } catch (err) {
        console.warn("jerimun view: slider", i, "not found", err);
      }
    }
  })();
  const names = ["show_arm", "target", "target_draggable", "frames", "markers", "ghosts", "clouds", "show_axes", "title"];
  for (const n of names) model.on(`change:${n}`, redraw);
  const onHeight = () => {
    size();
    request();
  };
  model.on("change:height", onHeight);
  const onCamera = () => {
    const c = model.get("camera");
    if (c && Object.keys(c).length) cam.set(c);
    else if (!drag) cam.reset();
    request();
  };
  model.on("change:camera", onCamera);
  const onAnimation = () => {
    const a = model.get("animation");
    if (a && Array.isArray(a.frames) && a.frames.length) {
      anim = { frames: a.frames, fps: Math.max(0.1, a.fps || 20), loop: !!a.loop, first: a.first_refused, reasons: a.reasons, t0: null, done: false };
    } else {
      anim = null;
    }
    request();
  };
  model.on("change:animation", onAnimation);
  if (model.get("playing")) onAnimation();

  const ro = new ResizeObserver(() => {
    size();
    request();
  });
  ro.observe(root);
  size();
  request();

  return () => {
    ro.disconnect();
    if (raf) cancelAnimationFrame(raf);
    for (const n of names) model.off(`change:${n}`, redraw);
    model.off("change:height", onHeight);
    model.off("change:camera", onCamera);
    model.off("change:animation", onAnimation);
    model.off("change:pose", onPose);
    for (const [m, cb] of sliderModels) m.off("change:value", cb);
  };
}

export default { render };
