// flightmix studio: the Fly panel's small line plots of a simulated flight's trace.

import { $, fmt, svg } from "./dom.js";

export function drawPlots(trace) {
  const box = $("plots");
  box.replaceChildren();
  if (!trace || !Array.isArray(trace.t_s) || !trace.t_s.length) return;
  const t = trace.t_s;
  const column = (rows, k) => rows.map((r) => (Array.isArray(r) ? r[k] : null));
  if (trace.attitude_deg) box.append(linePlot("attitude (deg)", t, ["roll", "pitch", "yaw"].map((n, k) => [n, column(trace.attitude_deg, k)])));
  if (trace.position_ned_m) box.append(linePlot("position (m, NED)", t, ["north", "east", "down"].map((n, k) => [n, column(trace.position_ned_m, k)])));
  if (trace.outputs && trace.outputs.length) {
    const names = trace.output_names || trace.outputs[0].map((_, k) => `out ${k}`);
    box.append(linePlot("outputs", t, names.map((n, k) => [String(n), column(trace.outputs, k)])));
  }
}

const PLOT_COLOURS = ["#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b", "#e377c2", "#7f7f7f", "#bcbd22", "#17becf"];

/** A small line plot: time on x, each series a polyline. */
export function linePlot(title, t, series) {
  const W = 320;
  const H = 168;
  const L = 44;
  const R = 8;
  const T = 18;
  const B = 34;
  const values = series.flatMap(([, ys]) => ys.filter((v) => typeof v === "number" && Number.isFinite(v)));
  let lo = Math.min(...values, 0);
  let hi = Math.max(...values, 0);
  if (!(hi > lo)) { lo -= 1; hi += 1; }
  const pad = (hi - lo) * 0.05;
  lo -= pad; hi += pad;
  const t0 = t[0];
  const t1 = t[t.length - 1] > t0 ? t[t.length - 1] : t0 + 1;
  const X = (v) => L + ((v - t0) / (t1 - t0)) * (W - L - R);
  const Y = (v) => T + ((hi - v) / (hi - lo)) * (H - T - B);
  const plot = svg("svg", { viewBox: `0 0 ${W} ${H}`, class: "plot", role: "img", "aria-label": `${title} against time` });
  plot.append(svg("title", {}, `${title} against time (s)`));
  plot.append(svg("text", { x: L, y: 12, class: "plot-title" }, title));
  plot.append(svg("rect", { x: L, y: T, width: W - L - R, height: H - T - B, class: "plot-frame" }));
  if (lo < 0 && hi > 0) plot.append(svg("line", { x1: L, x2: W - R, y1: Y(0), y2: Y(0), class: "plot-zero" }));
  for (const v of [lo + pad, hi - pad]) plot.append(svg("text", { x: L - 3, y: Y(v), class: "plot-tick", "text-anchor": "end", "dominant-baseline": "central" }, fmt(v, 3)));
  plot.append(svg("text", { x: L, y: H - B + 11, class: "plot-tick" }, `${fmt(t0, 3)} s`));
  plot.append(svg("text", { x: W - R, y: H - B + 11, class: "plot-tick", "text-anchor": "end" }, `${fmt(t1, 3)} s`));
  series.forEach(([name, ys], k) => {
    const pts = [];
    ys.forEach((v, i) => {
      if (typeof v === "number" && Number.isFinite(v)) pts.push(`${X(t[i]).toFixed(1)},${Y(v).toFixed(1)}`);
    });
    const colour = PLOT_COLOURS[k % PLOT_COLOURS.length];
    plot.append(svg("polyline", { points: pts.join(" "), fill: "none", stroke: colour, "stroke-width": 1.2 }));
    const step = Math.min(60, (W - L - R) / Math.max(series.length, 1));
    plot.append(svg("text", { x: L + k * step, y: H - 4, fill: colour, class: "plot-legend" }, `— ${name}`.slice(0, Math.floor(step / 5))));
  });
  return plot;
}
