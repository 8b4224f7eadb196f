// flightmix studio: the page. Vanilla JavaScript (ES2020), no build step, no network but the
// studio's own server (docs/studio.md). The page keeps two things: the airframe being edited (a
// plain object, sent as JSON text, which is YAML) and the parameter file of the Mixer panel (the
// mixer the user would load on the board). Editing the airframe re-draws the top view and re-runs
// check and authority (debounced, stale requests aborted); only "Design mixer" changes the mixer.
import { $, el, fmt, numCell } from "./dom.js";
import { clearFieldErrors, emptyFrame, initForm, renderForm, showFieldError } from "./form.js";
import { drawPlots } from "./plots.js";
import { drawLayout } from "./topview.js";

(() => {
  const TOKEN = document.querySelector('meta[name="flightmix-token"]').content;
  const LIVE_DELAY_MS = 300;
  const INPUTS = ["Fx", "Fy", "Fz", "Qx", "Qy", "Qz"];
  const TYPE_LETTERS = { motor: "M", servo: "S", aux: "A", gpio: "G" };

  /** Everything the page holds. */
  const state = {
    airframe: null, // the airframe object being edited
    params: null, // the Mixer panel's parameter file text
    paramsName: "params", // a stem for the save path
    examples: null, // the /api/examples answer
    liveTimer: 0,
    liveControllers: [], // AbortControllers of the running live requests
    liveSeq: 0, // the newest live round; older answers are dropped
    designController: null,
    flyController: null,
  };

  // ---------------------------------------------------------------- HTTP

  /** A JSON request to the studio; resolves to {ok, status, data}, rejects only when aborted
   * or on a network failure. */
  async function api(path, body, signal) {
    const init = { method: body === undefined ? "GET" : "POST", signal, headers: {} };
    if (body !== undefined) {
      init.headers["Content-Type"] = "application/json";
      init.headers["X-Flightmix-Token"] = TOKEN;
      init.body = JSON.stringify(body);
    }
    const res = await fetch(path, init);
    let data = null;
    try {
      data = await res.json();
    } catch (_) {
      data = { error: `HTTP ${res.status}: not a JSON answer` };
    }
    return { ok: res.ok, status: res.status, data: data || {} };
  }

  const isAbort = (e) => e && e.name === "AbortError";

  function setStatus(text, kind) {
    const el = $("status");
    el.textContent = text;
    el.className = kind || "";
  }

  function busy(panelId, on) {
    const el = $(panelId);
    el.setAttribute("aria-busy", on ? "true" : "false");
    el.classList.toggle("busy", on);
  }

  function errorText(data) {
    const where = data.line ? `line ${data.line}: ` : "";
    return where + (data.error || "unknown error");
  }

  // ---------------------------------------------------------------- the airframe object

  const clone = (o) => JSON.parse(JSON.stringify(o));
  const airframeText = () => JSON.stringify(state.airframe, null, 1);

  // ---------------------------------------------------------------- live: layout, check, authority

  function scheduleLive() {
    markFlightStale();
    clearTimeout(state.liveTimer);
    for (const c of state.liveControllers) c.abort();
    state.liveControllers = [];
    state.liveTimer = setTimeout(runLive, LIVE_DELAY_MS);
  }

  function liveController() {
    const c = new AbortController();
    state.liveControllers.push(c);
    return c;
  }

  async function runLive() {
    if (!state.airframe) return;
    const seq = ++state.liveSeq;
    const stale = () => seq !== state.liveSeq;
    const text = airframeText();
    if (!(state.airframe.rotors || []).length && !(state.airframe.surfaces || []).length) {
      // nothing to compute yet: say what comes next instead of asking for an error
      clearFieldErrors();
      drawLayout({ rotors: [], surfaces: [], cg: [0, 0], span_m: 0.3 }, []);
      $("check-summary").textContent = "no actuators yet: add rotors (or surfaces)";
      $("findings").replaceChildren();
      $("authority-view").replaceChildren();
      return;
    }
    busy("layout-panel", true);
    let res;
    try {
      res = await api("/api/airframe", { airframe: text }, liveController().signal);
    } catch (e) {
      if (!isAbort(e)) setStatus(`the studio does not answer: ${e.message}`, "error");
      return;
    } finally {
      if (!stale()) busy("layout-panel", false);
    }
    if (stale()) return;
    if (!res.ok) {
      showFieldError(res.data);
      $("findings").replaceChildren();
      $("check-summary").textContent = "the airframe has an error: fix it first (see the Airframe panel)";
      return;
    }
    clearFieldErrors();
    if ($("status").className === "error") setStatus("airframe ok", "ok");
    drawLayout(res.data.layout, res.data.warnings || []);
    runCheck(seq, text);
    if (liftsWithEveryMotor(res.data.layout)) runAuthority(seq, text);
    else {
      $("authority-view").replaceChildren(el("p", { text: "The authority analysis is for multirotors: every motor pushing upwards. This airframe has none, or a motor that pushes forwards or sideways (a fixed wing, a pusher)." }));
      $("degraded-view").replaceChildren();
    }
  }

  /** Whether every rotor pushes upwards (a multirotor: what flightmix authority analyses). */
  function liftsWithEveryMotor(layout) {
    const rotors = layout.rotors || [];
    return rotors.length > 0 && rotors.every((r) => !Array.isArray(r.axis) || r.axis[2] < 0);
  }

  async function runCheck(seq, text) {
    if (state.params === null) {
      $("findings").replaceChildren();
      $("check-summary").textContent = "no mixer yet: press Design mixer (or pick an example)";
      return;
    }
    busy("check-panel", true);
    const params = state.params;
    try {
      const res = await api("/api/check", { params, airframe: text }, liveController().signal);
      if (seq !== state.liveSeq || params !== state.params) return; // a newer edit or mixer
      if (res.ok) showFindings(res.data);
      else $("check-summary").textContent = `check: ${errorText(res.data)}`;
    } catch (e) {
      if (!isAbort(e)) $("check-summary").textContent = `check: ${e.message}`;
    } finally {
      if (seq === state.liveSeq) busy("check-panel", false);
    }
  }

  async function runAuthority(seq, text) {
    busy("authority-panel", true);
    try {
      const res = await api("/api/authority", { airframe: text }, liveController().signal);
      if (seq !== state.liveSeq) return;
      if (res.ok) showAuthority(res.data);
      else $("authority-view").replaceChildren(el("p", { class: "error", text: `authority: ${errorText(res.data)}` }));
    } catch (e) {
      if (!isAbort(e)) $("authority-view").replaceChildren(el("p", { class: "error", text: `authority: ${e.message}` }));
    } finally {
      if (seq === state.liveSeq) busy("authority-panel", false);
    }
  }

  // ---------------------------------------------------------------- mixer

  async function design(extra) {
    if (!state.airframe) return;
    if (state.designController) state.designController.abort();
    const c = (state.designController = new AbortController());
    busy("mixer-panel", true);
    setStatus("designing the mixer…");
    try {
      const res = await api("/api/design", Object.assign({ airframe: airframeText() }, extra || {}), c.signal);
      if (c !== state.designController) return;
      if (!res.ok) {
        showFieldError(res.data);
        return;
      }
      const d = res.data;
      if (d.refused || d.params === null) {
        setStatus(`design refused: ${d.refused}`, "error");
        return;
      }
      setMixer(d.params, d, `designed from ${state.airframe.name || "the airframe"} at ${new Date().toLocaleTimeString()}`);
      showFindings({ findings: d.findings || [], summary: summaryOf(d.findings || []) });
      setStatus("mixer designed", "ok");
    } catch (e) {
      if (!isAbort(e)) setStatus(`design: ${e.message}`, "error");
    } finally {
      if (c === state.designController) {
        state.designController = null;
        busy("mixer-panel", false);
      }
    }
  }

  function summaryOf(findings) {
    const n = { error: 0, warning: 0, info: 0 };
    for (const f of findings) n[f.severity] = (n[f.severity] || 0) + 1;
    return `${n.error} errors, ${n.warning} warnings, ${n.info} info`;
  }

  /** An empty Mixer panel: no parameter file yet. */
  function forgetMixer() {
    state.params = null;
    $("params-text").textContent = "";
    $("report-text").textContent = "";
    $("mixer-source").textContent = "";
    $("mixer-matrix").replaceChildren();
    $("save-result").replaceChildren();
  }

  /** Put a parameter file in the Mixer panel (with its matrix when known). */
  function setMixer(params, designAnswer, source) {
    markFlightStale();
    state.params = params;
    $("params-text").textContent = params;
    $("mixer-source").textContent = source;
    $("report-text").textContent = designAnswer && designAnswer.report_text ? designAnswer.report_text : "";
    const matrix = designAnswer && designAnswer.matrix ? designAnswer.matrix : matrixFromParams(params);
    drawMatrix(matrix, designAnswer ? designAnswer.hover_throttle : null);
    $("save-path").value = `${state.paramsName}-params.yaml`;
    $("save-result").replaceChildren();
  }

  /** The custom matrix of a parameter file's text (PRI_MIXER_a_b), or null for a canned one. */
  function matrixFromParams(text) {
    const values = {};
    for (const m of text.matchAll(/name:\s*([A-Z0-9_]+)\s*,\s*type:\s*\d+\s*,\s*value:\s*([-+0-9.eE]+|nan|inf)/g)) values[m[1]] = Number(m[2]);
    if (values.PRIMARY_MIXER !== 11) return null;
    const outputs = [];
    const types = [];
    const rates = [];
    const typeNames = ["aux", "servo", "motor", "gpio"];
    for (let b = 0; b < 10; b++) {
      const t = values[`PRI_MIXER_OUT_${b}`];
      if (t === 1 || t === 2) {
        outputs.push(b);
        types.push(typeNames[t]);
        rates.push(values[`PRI_MIXER_PWM_${b}`] === undefined ? null : values[`PRI_MIXER_PWM_${b}`]);
      }
    }
    const rows = INPUTS.map((_, a) => outputs.map((b) => values[`PRI_MIXER_${a}_${b}`] || 0));
    return { inputs: INPUTS, outputs, values: rows, types, pwm_rates_hz: rates };
  }

  function drawMatrix(matrix, hover, into) {
    const table = into || $("mixer-matrix");
    table.replaceChildren();
    if (!matrix) {
      table.append(el("caption", { text: "a canned mixer: its matrix is the firmware's table (docs/firmware-canned.md)" }));
      return;
    }
    table.append(el("caption", { text: "mixer matrix PRI_MIXER_a_b: rows are inputs, columns outputs" }));
    const outs = matrix.outputs;
    const typeName = (t) => String(t);
    const letter = (t) => TYPE_LETTERS[t] || String(t);
    const head = el("thead");
    head.append(el("tr", {}, el("td", { class: "corner", text: "input \\ output" }),
      ...outs.map((o, j) => el("th", { scope: "col", text: `out ${o} (${letter(matrix.types[j])})` }))));
    head.append(el("tr", { class: "header-row" }, el("th", { scope: "row", text: "type" }), ...outs.map((_, j) => el("td", { text: typeName(matrix.types[j]) }))));
    head.append(el("tr", { class: "header-row" }, el("th", { scope: "row", text: "PWM rate (Hz)" }), ...outs.map((_, j) => numCell(matrix.pwm_rates_hz ? matrix.pwm_rates_hz[j] : null))));
    table.append(head);
    const body = el("tbody");
    matrix.inputs.forEach((name, a) => {
      body.append(el("tr", {}, el("th", { scope: "row", text: name }), ...outs.map((_, j) => numCell(matrix.values[a][j], 6))));
    });
    table.append(body);
    if (Array.isArray(hover)) {
      table.append(el("tfoot", {}, el("tr", {}, el("th", { scope: "row", text: "hover throttle" }),
        ...outs.map((o, j) => numCell(hover.length === outs.length ? hover[j] : hover[o], 4)))));
    }
  }

  async function saveParams() {
    if (state.params === null) {
      setStatus("nothing to save: design a mixer first", "error");
      return;
    }
    const path = $("save-path").value.trim();
    if (!path) {
      setStatus("give the file a name", "error");
      $("save-path").focus();
      return;
    }
    busy("mixer-panel", true);
    try {
      let res = await api("/api/save", { path, text: state.params, overwrite: false });
      if (res.status === 409) {
        if (!window.confirm(`${path} exists in the studio's folder. Overwrite it?`)) {
          setStatus(`not saved: ${path} exists`);
          return;
        }
        res = await api("/api/save", { path, text: state.params, overwrite: true });
      }
      if (!res.ok) {
        setStatus(`save: ${errorText(res.data)}`, "error");
        return;
      }
      showSaved(res.data);
      refreshFiles();
    } catch (e) {
      setStatus(`save: ${e.message}`, "error");
    } finally {
      busy("mixer-panel", false);
    }
  }

  function showSaved(d) {
    const lines = Array.isArray(d.load_commands) ? d.load_commands : [
      `ros2 service call /param_load_from_file rosflight_msgs/srv/ParamFile "{filename: ${d.absolute_path || d.path}}"`,
      "ros2 service call /param_write std_srvs/srv/Trigger",
    ];
    $("save-result").replaceChildren(
      el("p", { text: `saved ${d.path}. To load it onto the board (rosflight_io running), then store it in flash:` }),
      el("pre", { "data-testid": "load-commands", text: lines.join("\n") }),
    );
    setStatus(`saved ${d.path}`, "ok");
  }

  // ---------------------------------------------------------------- check

  function showFindings(d) {
    const list = $("findings");
    list.replaceChildren();
    for (const f of d.findings || []) {
      const li = el("li", { "data-severity": f.severity, "data-rule": f.rule, class: `finding ${f.severity}` },
        el("span", { class: "severity", text: f.severity }), " ",
        el("code", { class: "rule", text: f.rule }),
        f.line ? el("span", { class: "line", text: ` (line ${f.line})` }) : null,
        el("span", { class: "message", text: `: ${f.message}` }),
        f.fix ? el("div", { class: "fix", text: `fix: ${f.fix}` }) : null);
      list.append(li);
    }
    $("check-summary").textContent = (d.findings || []).length ? d.summary || summaryOf(d.findings) : `no findings. ${d.summary || ""}`.trim();
  }

  // ---------------------------------------------------------------- authority

  function showAuthority(d) {
    const view = $("authority-view");
    view.replaceChildren();
    const hover = d.hover || {};
    view.append(el("p", { class: hover.controllable ? "ok" : "error", text: `hover at ${fmt(d.thrust_n, 4)} N: ${hover.verdict || (hover.controllable ? "controllable" : "not controllable")}` }));
    const limits = (d.authority && d.authority.axis_limits) || {};
    const attain = (d.attainable && d.attainable.axis_limits) || {};
    const axes = [...new Set([...Object.keys(limits), ...Object.keys(attain)])];
    if (axes.length) {
      const t = el("table", { class: "authority" }, el("caption", { text: "torque at hover (N m)" }),
        el("thead", {}, el("tr", {}, el("th", { scope: "col", text: "axis" }), el("th", { scope: "col", text: "firmware mixer" }), el("th", { scope: "col", text: "attainable (any allocation)" }))));
      const body = el("tbody");
      const range = (r) => (Array.isArray(r) ? `${fmt(r[0], 4)} .. ${fmt(r[1], 4)}` : "–");
      for (const ax of axes) body.append(el("tr", {}, el("th", { scope: "row", text: ax }), el("td", { text: range(limits[ax]) }), el("td", { text: range(attain[ax]) })));
      t.append(body);
      view.append(t);
    }
    const strategies = d.strategies || {};
    if (Object.keys(strategies).length) {
      const t = el("table", { class: "authority" }, el("caption", { text: "the strategies: fraction of the attainable torques each reaches" }),
        el("thead", {}, el("tr", {}, el("th", { scope: "col", text: "strategy" }), el("th", { scope: "col", text: "fraction" }))));
      const body = el("tbody");
      for (const [name, s] of Object.entries(strategies)) {
        const frac = s && typeof s === "object" ? s.fraction : s;
        body.append(el("tr", {}, el("th", { scope: "row", text: name }), el("td", { class: "num", text: frac === null || frac === undefined ? "–" : `${(100 * frac).toFixed(1)} %` })));
      }
      t.append(body);
      view.append(t);
    }
    const failures = d.failures || [];
    if (failures.length) {
      const ul = el("ul", { class: "failures", "data-testid": "failures" });
      for (const f of failures) {
        const button = el("button", { type: "button", "data-testid": `degraded-button-${f.output}`, text: `Design without output ${f.output}` });
        button.addEventListener("click", () => degradedDesign(f.output));
        ul.append(el("li", { class: f.controllable ? "ok" : "error" },
          el("span", { text: `output ${f.output} fails: ${f.controllable ? "controllable" : "not controllable"}${f.verdict ? ` (${f.verdict})` : ""} ` }), button));
      }
      view.append(el("h3", { text: "one motor failed" }), ul);
    }
    for (const w of d.warnings || []) view.append(el("p", { class: "warning", text: String(w) }));
  }

  async function degradedDesign(output, giveUp) {
    const view = $("degraded-view");
    const what = `without output ${output}${giveUp ? `, giving up ${giveUp.join(", ")}` : ""}`;
    busy("authority-panel", true);
    view.replaceChildren(el("p", { text: `designing ${what}…` }));
    try {
      const body = { airframe: airframeText(), failed: [output] };
      if (giveUp) body.give_up = giveUp;
      const res = await api("/api/design", body);
      if (!res.ok) {
        view.replaceChildren(el("p", { class: "error", text: `design ${what}: ${errorText(res.data)}` }));
        return;
      }
      const d = res.data;
      if (d.refused || d.params === null) {
        view.replaceChildren(el("p", { class: "error", "data-testid": "degraded-refused", text: `no design ${what}: ${d.refused}` }));
        if (!giveUp) {
          const retry = el("button", { type: "button", "data-testid": "degraded-give-up", text: `Design without output ${output}, giving up yaw (Qz)` });
          retry.addEventListener("click", () => degradedDesign(output, ["Qz"]));
          view.append(retry);
        }
        return;
      }
      const use = el("button", { type: "button", "data-testid": "use-degraded", text: "Use this mixer in the Mixer panel" });
      use.addEventListener("click", () => {
        setMixer(d.params, d, `degraded design ${what}`);
        scheduleLive();
      });
      const pre = el("pre", { text: d.report_text || "" });
      const table = el("table", { class: "matrix", "data-testid": "degraded-matrix" });
      if (d.matrix) drawMatrix(d.matrix, d.hover_throttle, table);
      view.replaceChildren(el("h3", { text: `the design ${what}` }),
        el("p", { text: `check: ${summaryOf(d.findings || [])}` }), el("div", { class: "scroll" }, table), use,
        el("details", {}, el("summary", { text: "its design report" }), pre));
    } catch (e) {
      view.replaceChildren(el("p", { class: "error", text: e.message }));
    } finally {
      busy("authority-panel", false);
    }
  }

  // ---------------------------------------------------------------- fly

  async function fly() {
    if (!state.airframe || state.params === null) {
      $("sim-verdict").textContent = "design a mixer first (pick an example or press Design mixer)";
      return;
    }
    if (state.flyController) state.flyController.abort();
    const c = (state.flyController = new AbortController());
    busy("fly-panel", true);
    $("sim-verdict").textContent = "flying…";
    $("criteria").replaceChildren();
    $("plots").replaceChildren();
    try {
      const which = await scenarioRequest(c.signal);
      const res = which.ok ? await api("/api/sim", { params: state.params, airframe: airframeText(), ...which.data, monte_carlo: null, seed: 0 }, c.signal) : which;
      if (c !== state.flyController) return;
      if (!res.ok) {
        $("sim-verdict").textContent = `not flown: ${errorText(res.data)}`;
        if (Array.isArray(res.data.findings) && res.data.findings.length) {
          const list = el("ul", { class: "findings", "data-testid": "sim-refusal" });
          for (const f of res.data.findings) list.append(el("li", { "data-severity": f.severity, class: `finding ${f.severity}` }, el("code", { class: "rule", text: f.rule }), `: ${f.message}`));
          $("plots").replaceChildren(list);
        }
        return;
      }
      const d = res.data;
      const verdict = el("strong", { class: `verdict ${d.verdict}`, text: d.verdict });
      $("sim-verdict").replaceChildren(verdict, document.createTextNode(`${d.reason ? `: ${d.reason}` : ""} (${d.scenario || ""}${d.t_end_s ? `, ${fmt(d.t_end_s, 4)} s` : ""})`));
      drawCriteria($("criteria"), d.criteria || [], false);
      drawPlots(d.trace);
    } catch (e) {
      if (!isAbort(e)) $("sim-verdict").textContent = `not flown: ${e.message}`;
    } finally {
      if (c === state.flyController) {
        state.flyController = null;
        busy("fly-panel", false);
      }
    }
  }

  /** A flight already shown was flown with the airframe and mixer before this change. */
  function markFlightStale() {
    const verdict = $("sim-verdict");
    if (!verdict.querySelector(".verdict") || verdict.querySelector(".stale")) return;
    verdict.append(el("span", { class: "stale", text: " (flown before the last change: press Fly again)" }));
  }

  function drawCriteria(table, criteria, withVariant) {
    table.replaceChildren();
    if (!criteria.length) return;
    table.append(el("caption", { text: withVariant ? "the worst value of each criterion over the variants" : "the criteria of the verdict" }));
    table.append(el("thead", {}, el("tr", {}, ...["criterion", "value", "limit", "unit", "pass", ...(withVariant ? ["variant"] : [])].map((h) => el("th", { scope: "col", text: h })))));
    const body = el("tbody");
    for (const c of criteria) {
      const pass = c.judged === false ? "not judged" : c.passed ? "pass" : "FAIL";
      body.append(el("tr", { class: c.passed || c.judged === false ? "" : "failed" },
        el("th", { scope: "row", text: c.name }), numCell(c.value, 4), numCell(c.limit, 4),
        el("td", { text: c.unit || "" }), el("td", { text: pass }),
        withVariant ? el("td", { class: "num", text: c.variant === undefined ? "" : String(c.variant) }) : null));
    }
    table.append(body);
  }

  async function monteCarlo() {
    if (!state.airframe || state.params === null) {
      $("mc-summary").textContent = "design a mixer first";
      return;
    }
    const n = Math.round(Number($("mc-count").value));
    if (!(n >= 1 && n <= 500)) {
      $("mc-summary").textContent = "Monte-Carlo: between 1 and 500 variants";
      $("mc-count").setAttribute("aria-invalid", "true");
      return;
    }
    $("mc-count").removeAttribute("aria-invalid");
    busy("fly-panel", true);
    $("mc-summary").textContent = `flying ${n} variants…`;
    try {
      const which = await scenarioRequest();
      const res = which.ok ? await api("/api/sim", { params: state.params, airframe: airframeText(), ...which.data, monte_carlo: n, seed: 0 }) : which;
      if (!res.ok) {
        $("mc-summary").textContent = `not flown: ${errorText(res.data)}`;
        return;
      }
      const d = res.data;
      const counts = Object.entries(d.verdicts || {}).map(([k, v]) => `${k} ${v}`).join(", ");
      const box = $("mc-summary");
      box.replaceChildren(el("p", { "data-testid": "mc-verdicts", text: `${d.flown === undefined ? d.n : d.flown} of ${d.n} variants flown (seed ${d.seed}): ${counts}` }));
      const worst = el("table", { class: "criteria" });
      drawCriteria(worst, d.worst || [], true);
      box.append(el("div", { class: "scroll" }, worst));
      const failures = d.failures || [];
      if (failures.length) {
        box.append(el("p", { text: "failed variants:" }), el("ul", {}, ...failures.slice(0, 20).map((f) => el("li", { text: typeof f === "object" ? `variant ${f.variant}: ${f.verdict || ""} ${f.reason || ""}` : String(f) }))));
      }
    } catch (e) {
      $("mc-summary").textContent = `not flown: ${e.message}`;
    } finally {
      busy("fly-panel", false);
    }
  }

  // ---------------------------------------------------------------- board

  async function boardCall(what) {
    const out = $("board-result");
    const body = what === "pull" ? {} : { params: state.params };
    if (what === "push") {
      body.write = $("board-write").checked;
      body.dry_run = $("board-dry-run").checked;
    }
    if (what !== "pull" && state.params === null) {
      out.textContent = "the page has no parameter file yet";
      return;
    }
    const flash = $("board-write").checked ? ", then store them in flash" : "";
    if (what === "push" && !$("board-dry-run").checked && !window.confirm(`Push the page's parameter file to the board (only the values that differ, each read back${flash})?`)) return;
    busy("board-panel", true);
    out.textContent = `${what}…`;
    try {
      const res = await api(`/api/board/${what}`, body);
      if (!res.ok) {
        out.textContent = `${what}: ${errorText(res.data)}`;
        return;
      }
      const d = res.data;
      if (what === "pull") {
        const use = el("button", { type: "button", text: "Use the board's file in the Mixer panel" });
        use.addEventListener("click", () => { setMixer(d.params, null, "pulled from the board"); scheduleLive(); });
        out.replaceChildren(use, el("pre", { text: d.params }));
      } else if (what === "diff") {
        out.replaceChildren(el("pre", { text: d.text || JSON.stringify(d.diff, null, 1) }));
      } else {
        const verified = d.verified ? "every value read back as sent" : "NOT verified: see the problems";
        const lines = [`${d.dry_run ? "dry run: " : ""}${verified}${d.written ? "; stored in flash" : ""}`];
        for (const p of d.problems || []) lines.push(`problem: ${p}`);
        for (const n of d.notes || []) lines.push(String(n));
        out.replaceChildren(el("p", { class: d.verified ? "ok" : "error", "data-testid": "board-verdict", text: lines[0] }),
          ...lines.slice(1).map((l) => el("p", { text: l })),
          el("details", {}, el("summary", { text: "the push's JSON" }), el("pre", { text: JSON.stringify(d, null, 1) })));
      }
    } catch (e) {
      out.textContent = `${what}: ${e.message}`;
    } finally {
      busy("board-panel", false);
    }
  }

  // ---------------------------------------------------------------- starting points

  function loadAirframe(obj, stem) {
    state.airframe = clone(obj);
    state.paramsName = stem || "airframe";
    renderForm();
    scheduleLive();
  }

  async function pickExample() {
    const name = $("example-select").value;
    if (!name) return;
    const ex = state.examples.airframes.find((a) => a.name === name);
    if (!ex) return;
    forgetMixer(); // the previous example's mixer is no mixer for this one
    loadAirframe(ex.airframe, ex.name);
    setStatus(`example ${ex.name} loaded`);
    await design();
  }

  async function pickCanned() {
    const name = $("canned-select").value;
    if (!name) return;
    const canned = state.examples.canned.find((c) => c.name === name);
    const ex = canned.airframe ? state.examples.airframes.find((a) => a.name === canned.airframe) : null;
    if (ex) loadAirframe(ex.airframe, canned.name.toLowerCase());
    const params = canned.params || `- {name: PRIMARY_MIXER, type: 6, value: ${canned.id}}\n`;
    state.paramsName = canned.name.toLowerCase();
    setMixer(params, null, `canned mixer ${canned.name} (PRIMARY_MIXER = ${canned.id})${ex ? `, airframe ${ex.name}` : ""}`);
    setStatus(`canned mixer ${canned.name}${ex ? "" : ": no example airframe matches it, edit one or load a file"}`);
    scheduleLive();
  }

  async function pickFile() {
    const path = $("file-select").value;
    if (!path) return;
    setStatus(`loading ${path}…`);
    try {
      const res = await api(`/api/file?path=${encodeURIComponent(path)}`);
      if (!res.ok) {
        setStatus(`${path}: ${errorText(res.data)}`, "error");
        return;
      }
      const stem = path.replace(/^.*\//, "").replace(/\.[^.]*$/, "");
      if (res.data.kind === "params") {
        state.paramsName = stem.replace(/-params$/, "");
        setMixer(res.data.text, null, `loaded from ${path}`);
        setStatus(`parameter file ${path} loaded into the Mixer panel`, "ok");
        scheduleLive();
        return;
      }
      // an airframe file: the server parses the YAML for the form
      const parsed = await api("/api/airframe", { airframe: res.data.text });
      if (!parsed.ok) {
        setStatus(`${path}: ${errorText(parsed.data)}`, "error");
        return;
      }
      loadAirframe(parsed.data.airframe, stem);
      setStatus(`airframe ${path} loaded; press Design mixer for its mixer`, "ok");
    } catch (e) {
      setStatus(`${path}: ${e.message}`, "error");
    }
  }

  function fillFiles(files) {
    const select = $("file-select");
    const keep = select.value;
    select.replaceChildren(el("option", { value: "", text: "choose a file…" }));
    for (const f of files) if (f.kind === "airframe" || f.kind === "params") select.append(el("option", { value: f.path, text: `${f.path} (${f.kind})` }));
    select.value = keep;
    // scenario files of the folder fly beside the built-in scenarios ("file:" + their path)
    const scenarios = $("scenario-select");
    const flying = scenarios.value;
    for (const o of [...scenarios.options]) if (o.value.startsWith("file:")) o.remove();
    for (const f of files) if (f.kind === "scenario") scenarios.append(el("option", { value: `file:${f.path}`, text: `${f.path} (file)` }));
    if ([...scenarios.options].some((o) => o.value === flying)) scenarios.value = flying;
  }

  // The scenario part of a /api/sim request: a built-in name, or a folder file's text.
  async function scenarioRequest(signal) {
    const value = $("scenario-select").value || "hover";
    if (!value.startsWith("file:")) return { ok: true, data: { scenario: value } };
    const path = value.slice("file:".length);
    const res = await api(`/api/file?path=${encodeURIComponent(path)}`, undefined, signal);
    if (!res.ok) return res;
    return { ok: true, data: { scenario_text: res.data.text, scenario_file: path } };
  }

  async function refreshFiles() {
    try {
      const res = await api("/api/examples");
      if (res.ok) fillFiles(res.data.files || []);
    } catch (_) {
      // the list of files is a convenience: keep the old one
    }
  }

  async function start() {
    initForm({ state, changed: scheduleLive, setStatus, errorText });
    $("example-select").addEventListener("change", pickExample);
    $("canned-select").addEventListener("change", pickCanned);
    $("file-select").addEventListener("change", pickFile);
    $("empty-button").addEventListener("click", () => {
      forgetMixer();
      loadAirframe(emptyFrame(), "new-frame");
      setStatus("an empty frame: add rotors, then press Design mixer");
    });
    $("design-button").addEventListener("click", () => design());
    $("save-params-button").addEventListener("click", saveParams);
    $("fly-button").addEventListener("click", fly);
    $("mc-button").addEventListener("click", monteCarlo);
    for (const what of ["pull", "diff", "push"]) $(`board-${what}`).addEventListener("click", () => boardCall(what));

    let res;
    try {
      res = await api("/api/examples");
    } catch (e) {
      setStatus(`the studio does not answer: ${e.message}`, "error");
      return;
    }
    if (!res.ok) {
      setStatus(`examples: ${errorText(res.data)}`, "error");
      return;
    }
    const d = (state.examples = res.data);
    for (const a of d.airframes || []) $("example-select").append(el("option", { value: a.name, title: a.description || null, text: `${a.name} (${a.title || a.name})` }));
    for (const c of d.canned || []) $("canned-select").append(el("option", { value: c.name, text: `${c.name} (${c.id})` }));
    for (const s of d.scenarios || []) $("scenario-select").append(el("option", { value: s.name, title: s.description || null, text: s.name }));
    fillFiles(d.files || []);
    if (d.board) {
      $("board-panel").hidden = false;
      $("board-target").textContent = `board at ${d.board.target}`;
    }
    setStatus("ready: pick an example airframe, a canned mixer, a file, or start an empty frame");
  }

  document.addEventListener("DOMContentLoaded", start);
})();
