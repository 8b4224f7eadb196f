// flightmix studio: the Airframe panel's form. It edits the airframe object in place (the
// vehicle fields, the shared propeller and motor, the rotor and surface tables, every other field
// as JSON), tells the page after each edit, and marks an error at the field it names.

import { $, el, fmt } from "./dom.js";

/** What the form needs from the page: {state, changed(), setStatus(text, kind), errorText(data)}. */
let ctx = null;

/** Connect the form to the page (once, before the first render). */
export function initForm(context) {
  ctx = context;
  wireForm();
}

/** The keys the form edits; the rest are edited as JSON in "other fields". */
export const FORM_KEYS = ["name", "mass_kg", "battery_max_v", "air_density", "propeller", "motor", "rotors", "surfaces"];

function getPath(obj, dotted) {
  return dotted.split(".").reduce((o, k) => (o && typeof o === "object" ? o[k] : undefined), obj);
}

function setPath(obj, dotted, value) {
  const keys = dotted.split(".");
  let o = obj;
  for (const k of keys.slice(0, -1)) {
    if (!o[k] || typeof o[k] !== "object") o[k] = {};
    o = o[k];
  }
  const last = keys[keys.length - 1];
  if (value === undefined) delete o[last];
  else o[last] = value;
}

/** A number input's value: a number, or undefined when empty (the key is then left out, and
 * the server names a required one). */
function readNumber(input) {
  if (input.value.trim() === "") return undefined;
  const v = Number(input.value);
  return Number.isFinite(v) ? v : input.value;
}

export function emptyFrame() {
  return {
    flightmix_airframe: 1,
    name: "new-frame",
    mass_kg: 1.5,
    battery_max_v: 16.8,
    propeller: { diameter_in: 10, ct: 0.11, cq: 0.0072 },
    motor: { resistance_ohm: 0.12, kv_rpm_per_v: 920, no_load_current_a: 0.5 },
    rotors: [],
    inertia_kg_m2: [0.02, 0.02, 0.04],
    motor_time_constant_s: 0.03,
  };
}

// ---------------------------------------------------------------- the airframe form

export function renderForm() {
  const a = ctx.state.airframe || {};
  const form = $("airframe-form");
  // propeller and motor: the alternative spellings of the format, when the file uses them
  swapKey(form, "propeller.diameter_in", "propeller.diameter_m", getPath(a, "propeller.diameter_m") !== undefined, "diameter (m)", "diameter (in)");
  swapKey(form, "motor.kv_rpm_per_v", "motor.kv_v_s_per_rad", getPath(a, "motor.kv_v_s_per_rad") !== undefined, "K<sub>V</sub> (V s/rad)", "K<sub>V</sub> (rpm/V)");
  for (const input of form.querySelectorAll("fieldset.grid input[data-key]")) {
    const v = getPath(a, input.dataset.key);
    input.value = v === undefined || v === null ? "" : String(v);
  }
  renderRotors();
  renderSurfaces();
  const other = {};
  for (const [k, v] of Object.entries(a)) if (!FORM_KEYS.includes(k)) other[k] = v;
  $("other-fields").value = JSON.stringify(other, null, 1);
  clearFieldErrors();
}

function swapKey(form, keyA, keyB, useB, labelB, labelA) {
  const input = form.querySelector(`input[data-key="${keyA}"], input[data-key="${keyB}"]`);
  const key = useB ? keyB : keyA;
  if (input.dataset.key === key) return;
  input.dataset.key = key;
  input.dataset.field = key;
  input.parentElement.querySelector("span").innerHTML = useB ? labelB : labelA;
}

function rotorPositionMode(r) {
  return Array.isArray(r.position_m) ? "xyz" : "arm";
}

function tiltDeg(axis) {
  if (!Array.isArray(axis) || axis.length !== 3) return 0;
  const n = Math.hypot(axis[0], axis[1], axis[2]);
  if (!(n > 0)) return null;
  return (Math.acos(Math.max(-1, Math.min(1, -axis[2] / n))) * 180) / Math.PI;
}

function numberInput(field, value, label, onInput, extra) {
  const input = el("input", Object.assign({ type: "number", step: "any", "data-field": field, "aria-label": label }, extra || {}));
  input.value = value === undefined || value === null ? "" : String(value);
  input.addEventListener("input", () => onInput(readNumber(input)));
  return input;
}

function renderRotors() {
  const body = $("rotor-rows");
  body.replaceChildren();
  const rotors = ctx.state.airframe.rotors || [];
  rotors.forEach((r, i) => body.append(rotorRow(r, i)));
}

function rotorRow(r, i) {
  const f = `rotors[${i}]`;
  const who = () => `rotor ${i + 1} (output ${r.output})`;
  const row = el("tr", { "data-field": f });
  const changed = () => {
    ctx.changed();
  };

  const out = numberInput(`${f}.output`, r.output, `output of rotor ${i + 1}`, (v) => {
    r.output = v;
    spin.setAttribute("data-testid", `rotor-spin-${v}`);
    changed();
  }, { min: 0, max: 9, step: 1, class: "output" });

  const mode = el("select", { "data-field": `${f}.position`, "aria-label": `position form of ${who()}` },
    el("option", { value: "arm", text: "arm/angle" }), el("option", { value: "xyz", text: "x/y/z" }));
  mode.value = rotorPositionMode(r);
  mode.addEventListener("change", () => {
    convertPosition(r, mode.value);
    row.replaceWith(rotorRow(r, i));
    changed();
  });

  const cells = [];
  if (mode.value === "arm") {
    cells.push(numberInput(`${f}.arm_m`, r.arm_m, `arm (m) of ${who()}`, (v) => { setOrDelete(r, "arm_m", v); changed(); }));
    cells.push(numberInput(`${f}.angle_deg`, r.angle_deg, `angle (degrees from the nose) of ${who()}`, (v) => { setOrDelete(r, "angle_deg", v); changed(); }));
    cells.push(numberInput(`${f}.z_m`, r.z_m, `z (m, down) of ${who()}`, (v) => { setOrDelete(r, "z_m", v); changed(); }, { placeholder: "0" }));
  } else {
    const names = ["x (m, forward)", "y (m, right)", "z (m, down)"];
    for (let k = 0; k < 3; k++) {
      cells.push(numberInput(`${f}.position_m`, r.position_m[k], `${names[k]} of ${who()}`, (v) => { r.position_m[k] = v === undefined ? 0 : v; changed(); }));
    }
  }

  const tilt = el("td", { class: "num tilt" });
  const showTilt = () => {
    const t = tiltDeg(r.axis);
    tilt.textContent = t === null ? "–" : `${fmt(t, 3)}°`;
  };
  const axisInputs = [];
  const axisDefault = [0, 0, -1];
  for (let k = 0; k < 3; k++) {
    const value = Array.isArray(r.axis) ? r.axis[k] : undefined;
    axisInputs.push(numberInput(`${f}.axis`, value, `thrust axis ${"xyz"[k]} of ${who()}`, () => {
      const vals = axisInputs.map((inp) => readNumber(inp));
      if (vals.every((v) => v === undefined)) delete r.axis;
      else r.axis = vals.map((v, j) => (v === undefined ? axisDefault[j] : v));
      showTilt();
      changed();
    }, { placeholder: String(axisDefault[k]) }));
  }
  showTilt();

  const spin = el("select", { "data-testid": `rotor-spin-${r.output}`, "data-field": `${f}.spin`, "aria-label": `spin of ${who()}, seen from above` },
    el("option", { value: "CCW", text: "CCW" }), el("option", { value: "CW", text: "CW" }));
  spin.value = String(r.spin || "CCW").toUpperCase();
  spin.addEventListener("change", () => {
    r.spin = spin.value;
    changed();
  });

  const name = el("input", { type: "text", "data-field": `${f}.name`, "aria-label": `name of ${who()}`, placeholder: `rotor${r.output}` });
  name.value = r.name || "";
  name.addEventListener("input", () => { setOrDelete(r, "name", name.value || undefined); changed(); });

  const remove = el("button", { type: "button", class: "remove", "aria-label": `remove ${who()}`, text: "✕" });
  remove.addEventListener("click", () => {
    ctx.state.airframe.rotors.splice(i, 1);
    renderRotors();
    changed();
  });

  row.append(
    el("td", {}, out), el("td", {}, mode),
    ...cells.map((c) => el("td", {}, c)),
    ...axisInputs.map((c) => el("td", {}, c)),
    tilt, el("td", {}, spin), el("td", {}, name), el("td", {}, remove),
  );
  return row;
}

function setOrDelete(obj, key, value) {
  if (value === undefined) delete obj[key];
  else obj[key] = value;
}

/** Switch a rotor between arm/angle and x/y/z, keeping where it is. */
function convertPosition(r, mode) {
  if (mode === "xyz" && !Array.isArray(r.position_m)) {
    const arm = Number(r.arm_m) || 0;
    const ang = ((Number(r.angle_deg) || 0) * Math.PI) / 180;
    r.position_m = [round6(arm * Math.cos(ang)), round6(arm * Math.sin(ang)), Number(r.z_m) || 0];
    delete r.arm_m; delete r.angle_deg; delete r.z_m;
  } else if (mode === "arm" && Array.isArray(r.position_m)) {
    const [x, y, z] = r.position_m.map((v) => Number(v) || 0);
    r.arm_m = round6(Math.hypot(x, y));
    let ang = (Math.atan2(y, x) * 180) / Math.PI;
    if (ang < 0) ang += 360;
    r.angle_deg = round6(ang);
    if (z) r.z_m = z;
    delete r.position_m;
  }
}

const round6 = (v) => Math.round(v * 1e6) / 1e6;

function usedOutputs() {
  const used = new Set();
  for (const r of ctx.state.airframe.rotors || []) used.add(Number(r.output));
  for (const s of ctx.state.airframe.surfaces || []) used.add(Number(s.output));
  return used;
}

function freeOutput() {
  const used = usedOutputs();
  for (let k = 0; k < 10; k++) if (!used.has(k)) return k;
  return 9;
}

function addRotor() {
  const rotors = (ctx.state.airframe.rotors = ctx.state.airframe.rotors || []);
  const last = rotors[rotors.length - 1];
  const arm = last && last.arm_m !== undefined ? last.arm_m : 0.25;
  const angle = last && last.angle_deg !== undefined ? (Number(last.angle_deg) + 90) % 360 : 45;
  const spin = last && String(last.spin).toUpperCase() === "CCW" ? "CW" : "CCW";
  rotors.push({ output: freeOutput(), arm_m: arm, angle_deg: angle, spin });
  renderRotors();
  ctx.changed();
  const rows = $("rotor-rows").rows;
  rows[rows.length - 1].querySelector("input").focus();
}

function renderSurfaces() {
  const body = $("surface-rows");
  body.replaceChildren();
  (ctx.state.airframe.surfaces || []).forEach((s, i) => body.append(surfaceRow(s, i)));
}

function surfaceRow(s, i) {
  const f = `surfaces[${i}]`;
  const who = () => `surface ${i + 1} (output ${s.output})`;
  const row = el("tr", { "data-field": f });
  const out = numberInput(`${f}.output`, s.output, `output of surface ${i + 1}`, (v) => { s.output = v; ctx.changed(); }, { min: 0, max: 9, step: 1, class: "output" });
  const name = el("input", { type: "text", "data-field": `${f}.name`, "aria-label": `name of ${who()}` });
  name.value = s.name || "";
  name.addEventListener("input", () => { s.name = name.value; ctx.changed(); });
  const vec = (key, names) => names.map((n, k) => numberInput(`${f}.${key}`, Array.isArray(s[key]) ? s[key][k] : undefined, `${n} per unit of ${who()}`, (v) => {
    const cur = Array.isArray(s[key]) ? s[key] : [0, 0, 0];
    cur[k] = v === undefined ? 0 : v;
    s[key] = cur;
    ctx.changed();
  }, { placeholder: "0" }));
  const remove = el("button", { type: "button", class: "remove", "aria-label": `remove ${who()}`, text: "✕" });
  remove.addEventListener("click", () => {
    ctx.state.airframe.surfaces.splice(i, 1);
    if (!ctx.state.airframe.surfaces.length) delete ctx.state.airframe.surfaces;
    renderSurfaces();
    ctx.changed();
  });
  row.append(el("td", {}, out), el("td", {}, name),
    ...vec("torque_per_unit", ["Qx (N m)", "Qy (N m)", "Qz (N m)"]).map((c) => el("td", {}, c)),
    ...vec("force_per_unit", ["Fx (N)", "Fy (N)", "Fz (N)"]).map((c) => el("td", {}, c)),
    el("td", {}, remove));
  return row;
}

function addSurface() {
  const surfaces = (ctx.state.airframe.surfaces = ctx.state.airframe.surfaces || []);
  surfaces.push({ name: `surface${surfaces.length + 1}`, output: freeOutput(), torque_per_unit: [0, 0, 0] });
  renderSurfaces();
  ctx.changed();
  const rows = $("surface-rows").rows;
  rows[rows.length - 1].querySelector("input").focus();
}

function wireForm() {
  $("airframe-form").addEventListener("submit", (e) => e.preventDefault()); // Enter in a field
  for (const input of $("airframe-form").querySelectorAll("fieldset.grid input[data-key]")) {
    input.addEventListener("input", () => {
      if (!ctx.state.airframe) return;
      const v = input.type === "number" ? readNumber(input) : input.value || undefined;
      setPath(ctx.state.airframe, input.dataset.key, v);
      ctx.changed();
    });
  }
  $("other-fields").addEventListener("input", () => {
    if (!ctx.state.airframe) return;
    let other;
    try {
      other = JSON.parse($("other-fields").value || "{}");
      if (!other || typeof other !== "object" || Array.isArray(other)) throw new Error("not an object");
    } catch (e) {
      showFieldError({ error: `other fields: not a JSON object (${e.message})`, field: "other" });
      return;
    }
    for (const k of Object.keys(ctx.state.airframe)) if (!FORM_KEYS.includes(k)) delete ctx.state.airframe[k];
    for (const [k, v] of Object.entries(other)) if (!FORM_KEYS.includes(k)) ctx.state.airframe[k] = v;
    ctx.changed();
  });
  $("add-rotor").addEventListener("click", () => ctx.state.airframe && addRotor());
  $("add-surface").addEventListener("click", () => ctx.state.airframe && addSurface());
}

// ---------------------------------------------------------------- field errors

export function clearFieldErrors() {
  for (const node of document.querySelectorAll("[aria-invalid='true']")) {
    node.removeAttribute("aria-invalid");
    node.removeAttribute("title");
  }
  for (const node of document.querySelectorAll(".at-field")) node.remove();
  $("airframe-error").hidden = true;
  $("airframe-error").textContent = "";
}

/** Mark the form element the error's "field" names (rotors[2].spin, mass_kg, ...); a field
 * the form has no element for is tried without its last part (rotors[2].spin -> rotors[2]). */
export function showFieldError(data) {
  clearFieldErrors();
  const message = ctx.errorText(data);
  const named = data.field && data.field !== "airframe" ? data.field : fieldOfMessage(data.error);
  let field = named;
  let targets = [];
  while (field) {
    targets = [...document.querySelectorAll(`#airframe-form [data-field="${CSS.escape(field)}"]`)];
    if (targets.length) break;
    const cut = Math.max(field.lastIndexOf("."), field.lastIndexOf("["));
    field = cut > 0 ? field.slice(0, cut) : "";
  }
  if (!targets.length && named && !FORM_KEYS.includes(named.split(/[.[]/)[0])) targets = [$("other-fields")];
  const box = $("airframe-error");
  box.hidden = false;
  if (targets.length) {
    for (const t of targets) {
      t.setAttribute("aria-invalid", "true");
      t.setAttribute("title", message);
    }
    const first = targets[0];
    const note = el("span", { class: "at-field field-error", "data-testid": "field-error", role: "alert", text: message });
    if (first.tagName === "TR") {
      const cell = el("td", { colspan: first.cells.length, class: "at-field" }, note);
      first.after(el("tr", { class: "at-field" }, cell));
    } else if (first.tagName === "TABLE" || first.tagName === "TEXTAREA") {
      first.after(note);
    } else {
      (first.closest("td") || first.parentElement).append(note);
    }
    box.textContent = `airframe: ${message} (marked at the field)`;
  } else {
    box.textContent = `airframe: ${message}`;
  }
  ctx.setStatus(`airframe error: ${message}`, "error");
}

/** The field an error message names after its file and line ("airframe:34: rotors[2].spin:
 * expected ..." -> "rotors[2].spin"), or "". */
function fieldOfMessage(message) {
  const m = /^[^:]*(?::\d+)?: ([A-Za-z_][\w.[\]]*): /.exec(message || "");
  return m ? m[1] : "";
}
