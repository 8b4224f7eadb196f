// flightmix studio: the Top view, an SVG of the airframe from above, nose up (x forward is up,
// y right is right), with the conventions of flightmix plot.

import { $, el, fmt, svg } from "./dom.js";

/** The top view: nose up (x forward = up), y right = right, seen from above. */
export function drawLayout(layout, warnings) {
  const view = $("layout-view");
  const title = view.querySelector("title");
  view.replaceChildren(title);
  const rotors = layout.rotors || [];
  const px = (ym) => ym; // screen x = body y (right)
  const py = (xm) => -xm; // screen y = -body x (nose up)
  // a coaxial pair side by side, as flightmix plot draws it
  const placed = placeRotors(rotors, px, py, layout.cg || [0, 0]);
  const drawnReach = placed.map((p, i) => Math.max(Math.abs(p.cx), Math.abs(p.cy)) + (Number(rotors[i].radius_m) || 0.05));
  const span = Math.max(Number(layout.span_m) || 0, 0.05, ...drawnReach);
  const half = span * 1.25;
  view.setAttribute("viewBox", `${-half * 1.3} ${-half * 1.12} ${2.6 * half} ${2 * half * 1.12}`);
  const stroke = half / 150;
  const fontSize = half / 14;
  // axes: the centre lines, the nose arrow, the y arrow
  view.append(svg("line", { x1: 0, y1: half * 0.95, x2: 0, y2: -half * 0.9, class: "axis", "stroke-width": stroke }));
  view.append(svg("line", { x1: -half * 0.95, y1: 0, x2: half * 0.9, y2: 0, class: "axis", "stroke-width": stroke }));
  view.append(svg("path", { d: arrowHead(0, -half * 1.02, 0, -1, half / 25), class: "axis-head" }));
  view.append(svg("path", { d: arrowHead(half * 0.98, 0, 1, 0, half / 25), class: "axis-head" }));
  view.append(svg("text", { x: half / 40, y: -half * 0.98, "font-size": fontSize, class: "axis-label" }, "x: nose"));
  view.append(svg("text", { x: half * 0.98, y: half * 1.05, "font-size": fontSize, class: "axis-label", "text-anchor": "end", "dominant-baseline": "central" }, "y: right →"));
  // arms
  for (const r of rotors) {
    view.append(svg("line", { x1: px(layout.cg ? layout.cg[1] : 0), y1: py(layout.cg ? layout.cg[0] : 0), x2: px(r.y_m), y2: py(r.x_m), class: "arm", "stroke-width": stroke * 3 }));
  }
  // rotors
  rotors.forEach((r, i) => {
    const { cx, cy, hx, hy, coaxial } = placed[i];
    const rad = Math.max(Number(r.radius_m) || 0.05, span / 60);
    if (coaxial) view.append(svg("line", { x1: hx, y1: hy, x2: cx, y2: cy, class: "arm", "stroke-width": stroke * 3 }));
    const spin = String(r.spin || "").toUpperCase();
    const g = svg("g", { class: `rotor ${spin.toLowerCase()}`, "data-output": r.output, "data-spin": spin });
    const axis = Array.isArray(r.axis) ? r.axis : [0, 0, -1];
    const edgeOn = Math.abs(axis[2]) < 0.5;
    g.append(svg("title", {}, `${r.label || r.name || "rotor"}: output ${r.output}, ${spin} seen from above, at x ${fmt(r.x_m, 3)} m, y ${fmt(r.y_m, 3)} m`));
    const rim = edgeOn || coaxial === "lower" ? "disc edge-on" : "disc";
    if (coaxial) g.setAttribute("data-coaxial", coaxial);
    g.append(svg("circle", { cx, cy, r: rad, class: rim, "stroke-width": stroke * 1.5 }));
    if (spin === "CCW" || spin === "CW") {
      // an arc of 3/4 turn with its head: counter-clockwise on the screen is CCW from above
      const ar = rad * 0.72;
      const ccw = spin === "CCW";
      const a0 = ccw ? -Math.PI / 4 : Math.PI + Math.PI / 4; // screen angles
      const a1 = ccw ? a0 - 1.5 * Math.PI : a0 + 1.5 * Math.PI;
      const p0 = [cx + ar * Math.cos(a0), cy + ar * Math.sin(a0)];
      const p1 = [cx + ar * Math.cos(a1), cy + ar * Math.sin(a1)];
      const sweep = ccw ? 0 : 1;
      g.append(svg("path", { d: `M ${p0[0]} ${p0[1]} A ${ar} ${ar} 0 1 ${sweep} ${p1[0]} ${p1[1]}`, class: "spin-arc", "stroke-width": stroke * 2, fill: "none" }));
      const tx = ccw ? Math.sin(a1) : -Math.sin(a1); // the tangent at the end, in the sense of travel
      const ty = ccw ? -Math.cos(a1) : Math.cos(a1);
      g.append(svg("path", { d: arrowHead(p1[0], p1[1], tx, ty, rad * 0.28), class: "spin-head" }));
    }
    // a tilted thrust: its horizontal part as an arrow
    const horiz = Math.hypot(axis[0], axis[1]);
    if (horiz > 0.02) {
      const len = edgeOn ? rad * 1.3 : rad * (0.4 + horiz);
      const ux = axis[1] / horiz;
      const uy = -axis[0] / horiz;
      g.append(svg("line", { x1: cx, y1: cy, x2: cx + ux * len, y2: cy + uy * len, class: "thrust", "stroke-width": stroke * 2 }));
      g.append(svg("path", { d: arrowHead(cx + ux * len, cy + uy * len, ux, uy, rad * 0.25), class: "thrust-head" }));
    }
    g.append(svg("text", { x: cx, y: cy, "font-size": Math.min(rad * 0.8, fontSize * 1.4), class: "out-label", "text-anchor": "middle", "dominant-baseline": "central" }, String(r.output)));
    // the name outside the disc, away from the CG
    const cgx0 = px(layout.cg ? layout.cg[1] : 0);
    const cgy0 = py(layout.cg ? layout.cg[0] : 0);
    const away = Math.hypot(cx - cgx0, cy - cgy0);
    const [dx, dy] = away > 1e-9 ? [(cx - cgx0) / away, (cy - cgy0) / away] : [0, 1];
    const reach = rad + fontSize * 0.9;
    g.append(svg("text", { x: cx + dx * reach, y: cy + dy * reach, "font-size": fontSize * 0.85, class: "name-label", "text-anchor": Math.abs(dx) < 0.35 ? "middle" : dx > 0 ? "start" : "end", "dominant-baseline": "central" }, `${(r.label || r.name || "").slice(0, 24)} ${spin}`.trim()));
    view.append(g);
  });
  // the CG
  const cg = layout.cg || [0, 0];
  const c = span / 25;
  const cgx = px(cg[1]);
  const cgy = py(cg[0]);
  view.append(svg("path", { d: `M ${cgx - c} ${cgy} L ${cgx + c} ${cgy} M ${cgx} ${cgy - c} L ${cgx} ${cgy + c}`, class: "cg", "stroke-width": stroke * 2.5 }));
  // the scale bar: a round length near a quarter of the span
  const bar = niceLength(span / 2);
  const bx = -half * 0.95;
  const by = half * 1.05;
  view.append(svg("path", { d: `M ${bx} ${by} L ${bx + bar} ${by} M ${bx} ${by - c / 2} L ${bx} ${by + c / 2} M ${bx + bar} ${by - c / 2} L ${bx + bar} ${by + c / 2}`, class: "scale", "stroke-width": stroke * 2 }));
  view.append(svg("text", { x: bx + bar + half / 40, y: by, "font-size": fontSize, "dominant-baseline": "central", class: "axis-label" }, `${fmt(bar, 3)} m`));

  $("coaxial-note").hidden = !placed.some((p) => p.coaxial);
  const list = $("surface-list");
  list.replaceChildren();
  for (const s of layout.surfaces || []) list.append(el("li", { text: `output ${s.output}: ${s.name} (surface)` }));
  const warn = $("layout-warnings");
  warn.replaceChildren(...warnings.map((w) => el("li", { text: String(w) })));
}

/** Where each rotor's disc is drawn (screen units): at its hub, except the two rotors of a
 * coaxial pair (the same x, y within 1 mm), moved apart across the arm by a radius each,
 * the upper one (smaller z, z down) first. */
function placeRotors(rotors, px, py, cg) {
  const groups = new Map();
  rotors.forEach((r, i) => {
    const key = `${Math.round(r.x_m * 1000)},${Math.round(r.y_m * 1000)}`;
    if (!groups.has(key)) groups.set(key, []);
    groups.get(key).push(i);
  });
  const placed = rotors.map((r) => ({ cx: px(r.y_m), cy: py(r.x_m), hx: px(r.y_m), hy: py(r.x_m), coaxial: null }));
  for (const members of groups.values()) {
    if (members.length !== 2) continue;
    members.sort((a, b) => (Number(rotors[a].z_m) || 0) - (Number(rotors[b].z_m) || 0));
    const [a, b] = members;
    const { hx, hy } = placed[a];
    const ax = hx - px(cg[1]);
    const ay = hy - py(cg[0]);
    const len = Math.hypot(ax, ay);
    const [nx, ny] = len > 1e-9 ? [-ay / len, ax / len] : [1, 0];
    const rad = Math.max(Number(rotors[a].radius_m) || 0.05, Number(rotors[b].radius_m) || 0.05);
    const same = Math.abs((Number(rotors[a].z_m) || 0) - (Number(rotors[b].z_m) || 0)) < 1e-6;
    placed[a] = { cx: hx + nx * rad, cy: hy + ny * rad, hx, hy, coaxial: same ? "pair" : "upper" };
    placed[b] = { cx: hx - nx * rad, cy: hy - ny * rad, hx, hy, coaxial: same ? "pair" : "lower" };
  }
  return placed;
}

function arrowHead(x, y, ux, uy, size) {
  const n = Math.hypot(ux, uy) || 1;
  ux /= n; uy /= n;
  const bx = x - ux * size;
  const by = y - uy * size;
  const w = size * 0.5;
  return `M ${x} ${y} L ${bx - uy * w} ${by + ux * w} L ${bx + uy * w} ${by - ux * w} Z`;
}

function niceLength(target) {
  const p = 10 ** Math.floor(Math.log10(target));
  for (const m of [5, 2, 1]) if (m * p <= target) return m * p;
  return p;
}
