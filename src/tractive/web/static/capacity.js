// Capacity tab (seed §2.5): flow at minimum safe spacing with Q and v_crit (Figs. 2.14/2.15),
// Greenshields and the triangular diagram (Figs. 2.16/2.17), bike lanes (Fig. 2.19), rail with
// fixed or moving block and dwell (§2.5.5), signalised approaches, levels of service and the
// mode comparison. Sliders ask the API (?curve=N) at each move and redraw; the time from the
// move to the redrawn plot is kept in window.tractive.latency (the browser test reads it).
import { Tab, api, axis, columnsOf, downloads, el, fmt, get, plot, schema, set, showError, table, valueCell } from "./core.js";

const CURVE = 200;
const NONE = "none";

// [field, label, unit sent, min, max, step, default]; min === 0 with optional: 0 means "none";
// default null: the API's, from the request schema named by the panel's `schema` (one default
// for the library's CLI, the API and the page); a number only where the API has none in the
// slider's unit (an optional field, a default in another unit)
// (tables: one row per field; the duplicate check lists the rows of two tables as look-alikes)
const PANELS = [
  {
    id: "spacing", title: "Minimum safe spacing (Eq. 2.6, Figs. 2.14/2.15)", path: "/capacity/spacing", schema: "SpacingIn",
    sliders: [
      ["reaction_time", "reaction time TE", "s", 0.1, 3, 0.05, null],
      ["emergency_deceleration", "follower aE", "m/s^2", 0.5, 10, 0.1, null],
      ["failure_deceleration", "leader aF", "m/s^2", 0.5, 12, 0.1, null],
      ["vehicle_length", "vehicle length L", "m", 1, 200, 0.5, null],
      ["line_speed", "line speed VL (0: none)", "km/h", 0, 300, 1, 0, true],
    ],
    checks: [["brick_wall", "leader stops dead (brick wall)"]],
    numbers: [["capacity_veh_per_h", "capacity Q", "veh/h"], ["critical_speed_kmh", "v_crit", "km/h"],
      ["space_headway_m", "space headway at Q", "m"], ["numeric_capacity_veh_per_h", "numeric check of Q", "veh/h"]],
    body(v) {
      const b = { ...v };
      if (v.brick_wall) b.failure_deceleration = "brick-wall";
      delete b.brick_wall;
      return b;
    },
    draw(r) {
      const c = r.curve;
      const q = r.capacity_veh_per_h;
      const vc = r.critical_speed_kmh;
      return [[
        { x: c.speed_kmh, y: c.flow_veh_per_h, name: "flow f(v) at minimum safe spacing", type: "scatter", mode: "lines", line: { color: "#111", width: 2 } },
        { x: [vc], y: [q], name: `Q = ${fmt(q)} veh/h at v_crit = ${fmt(vc)} km/h`, type: "scatter", mode: "markers", marker: { color: "#d62728", size: 10 } },
      ], {
        title: { text: "Flow at minimum safe spacing (seed Figs. 2.14, 2.15)" },
        xaxis: axis("speed v [km/h]", { rangemode: "tozero" }), yaxis: axis("flow f(v) [veh/h]", { range: [0, q * 1.2] }),
        shapes: [hline(q, "#d62728"), vline(vc, "#1f77b4")],
      }];
    },
  },
  {
    id: "greenshields", title: "Greenshields (Figs. 2.16/2.17)", path: "/capacity/greenshields", schema: "GreenshieldsIn",
    sliders: [
      ["free_speed", "free speed VF", "km/h", 10, 150, 1, null],
      ["jam_density", "jam density ρJ", "veh/km", 20, 250, 1, null],
      ["wave_speed", "wave speed w (0: none)", "km/h", 0, 40, 0.5, 0, true],
    ],
    numbers: [["capacity_veh_per_h", "capacity Q", "veh/h"], ["critical_speed_kmh", "v_crit", "km/h"],
      ["critical_density_veh_per_km", "ρ_crit", "veh/km"], ["triangular_capacity_veh_per_h", "triangular Q", "veh/h"]],
    draw(r) {
      const c = r.curve;
      const traces = [
        { x: c.speed_kmh, y: c.flow_veh_per_h, name: "Greenshields f(v)", type: "scatter", mode: "lines", line: { color: "#111", width: 2 } },
        { x: [r.critical_speed_kmh], y: [r.capacity_veh_per_h], name: `Q = ${fmt(r.capacity_veh_per_h)} veh/h`, type: "scatter", mode: "markers", marker: { color: "#d62728", size: 9 } },
        { x: c.density_veh_per_km, y: c.density_flow_veh_per_h, name: "Greenshields f(ρ)", type: "scatter", mode: "lines", xaxis: "x2", yaxis: "y2", line: { color: "#1f77b4", width: 2 } },
      ];
      if (c.triangular_flow_veh_per_h) {
        traces.push({ x: c.density_veh_per_km, y: c.triangular_flow_veh_per_h, name: "triangular f(ρ)", type: "scatter", mode: "lines", xaxis: "x2", yaxis: "y2", line: { color: "#ff7f0e", dash: "dash", width: 2 } });
      }
      return [traces, {
        title: { text: `Greenshields: VF = ${fmt(r.free_speed_kmh)} km/h, ρJ = ${fmt(r.jam_density_veh_per_km)} veh/km` },
        xaxis: axis("speed v [km/h]", { domain: [0, 0.45], rangemode: "tozero" }), yaxis: axis("flow f(v) [veh/h]", { rangemode: "tozero" }),
        xaxis2: axis("density ρ [veh/km]", { domain: [0.55, 1], anchor: "y2", rangemode: "tozero" }),
        yaxis2: axis("flow f(ρ) [veh/h]", { anchor: "x2", rangemode: "tozero" }),
      }];
    },
  },
  {
    id: "bike", title: "Bike lane (Fig. 2.19)", path: "/capacity/bike", schema: "BikeIn",
    // the API's free speed is 12 mph (19.3 km/h), not in the slider's unit; step 0.1 so that the
    // slider holds 19.3 (with 0.5 the browser rounded it to 19.5)
    sliders: [["width", "lane width", "m", 1, 6, 0.1, null], ["free_speed", "free speed VF", "km/h", 5, 40, 0.1, 19.3]],
    numbers: [["capacity_bikes_per_h", "capacity Q", "bikes/h"], ["critical_speed_kmh", "v_crit", "km/h"], ["jam_density_bikes_per_km", "jam density", "bikes/km"]],
    draw(r) {
      const c = r.curve;
      return [[
        { x: c.speed_kmh, y: c.flow_bikes_per_h, name: "f(v), Greenshields", type: "scatter", mode: "lines", line: { color: "#111", width: 2 } },
        { x: [r.critical_speed_kmh], y: [r.capacity_bikes_per_h], name: `Q = ${fmt(r.capacity_bikes_per_h)} bikes/h`, type: "scatter", mode: "markers", marker: { color: "#d62728", size: 9 } },
      ], { title: { text: `Bike lane ${fmt(r.width_m)} m wide (seed Fig. 2.19)` }, xaxis: axis("speed v [km/h]", { rangemode: "tozero" }), yaxis: axis("flow f(v) [bikes/h]", { rangemode: "tozero" }) }];
    },
  },
  {
    id: "rail", title: "Rail: fixed or moving block, dwell (§2.5.5)", path: "/capacity/rail", schema: "RailIn",
    curve: 120, // one rail_line_capacity per speed: about 0.3 ms each
    sliders: [
      ["line_speed", "line speed vmax", "km/h", 20, 300, 1, null],
      ["emergency_deceleration", "aE", "m/s^2", 0.5, 3, 0.05, null],
      ["train_length", "train length LT", "m", 20, 400, 5, null],
      ["aspects", "aspects (fixed block)", "", 3, 6, 1, null],
      ["sighting_margin", "sighting margin LE", "m", 0, 500, 5, null],
      ["dwell_time", "dwell at stations", "s", 0, 120, 1, null],
      ["acceleration", "acceleration", "m/s^2", 0.3, 2, 0.05, null],
      ["system_delay", "CBTC delay", "s", 0, 10, 0.1, null],
      ["safety_margin", "CBTC margin", "m", 0, 200, 5, null],
      ["train_capacity", "passengers per train", "", 0, 3000, 50, null],
    ],
    selects: [["signalling", "signalling", ["fixed-block", "moving-block"]]],
    // the sliders of the other signalling are not sent (the API refuses them: they would be
    // ignored without a word) and are shown disabled
    unused: (v) => (v.signalling === "fixed-block" ? ["system_delay", "safety_margin"] : ["aspects", "sighting_margin"]),
    body(v) {
      const other = this.unused(v);
      return Object.fromEntries(Object.entries(v).filter(([k]) => !other.includes(k)));
    },
    numbers: [["capacity_trains_per_h", "capacity", "trains/h"], ["headway_s", "headway", "s"], ["limited_by", "limited by", ""],
      ["capacity_pax_per_h", "capacity", "pax/h"], ["optimum_line_speed_kmh", "open-line optimum speed", "km/h"]],
    draw(r) {
      const c = r.curve;
      const station = c.station_trains_per_h.some((x) => x !== null);
      const traces = [{ x: c.line_speed_kmh, y: c.trains_per_h, name: "capacity (the binding headway)", type: "scatter", mode: "lines", line: { color: "#111", width: 3 } }];
      if (station) {
        traces.push({ x: c.line_speed_kmh, y: c.line_trains_per_h, name: "open line 3600/h_line", type: "scatter", mode: "lines", line: { color: "#555", dash: "dash", width: 1 } });
        traces.push({ x: c.line_speed_kmh, y: c.station_trains_per_h, name: "station stop 3600/h_station", type: "scatter", mode: "lines", line: { color: "#ff7f0e", dash: "dash", width: 1 } });
      }
      traces.push({ x: [r.line_speed_kmh], y: [r.capacity_trains_per_h], name: `at ${fmt(r.line_speed_kmh)} km/h: ${fmt(r.capacity_trains_per_h)} trains/h (${r.limited_by})`, type: "scatter", mode: "markers", marker: { color: "#d62728", size: 10 } });
      traces.push({ x: [r.optimum_line_speed_kmh], y: [r.optimum_capacity_trains_per_h], name: "open-line optimum", type: "scatter", mode: "markers", marker: { color: "#777", symbol: "square", size: 8 } });
      return [traces, {
        title: { text: `Rail capacity, ${r.signalling}: ${fmt(r.capacity_trains_per_h)} trains/h, limited by ${r.limited_by}` },
        xaxis: axis("line speed vmax [km/h]", { rangemode: "tozero" }), yaxis: axis("capacity Q [trains/h]", { rangemode: "tozero" }),
      }];
    },
  },
  {
    id: "signal", title: "Signalised approach (HCM)", path: "/capacity/signal", schema: "SignalIn",
    sliders: [
      ["saturation_flow", "saturation flow s", "veh/h", 1000, 2200, 10, null],
      ["effective_green", "effective green g", "s", 5, 120, 1, null],
      ["cycle_length", "cycle length C", "s", 30, 180, 1, null],
      ["lanes", "lanes N", "", 1, 6, 1, null],
    ],
    numbers: [["capacity_veh_per_h", "capacity c = N·s·g/C", "veh/h"]],
    draw(r) {
      const c = r.curve;
      return [[
        { x: c.effective_green_s, y: c.capacity_veh_per_h, name: "c(g) = N·s·g/C", type: "scatter", mode: "lines", line: { color: "#111", width: 2 } },
        { x: [r.effective_green_s], y: [r.capacity_veh_per_h], name: `c = ${fmt(r.capacity_veh_per_h)} veh/h`, type: "scatter", mode: "markers", marker: { color: "#d62728", size: 10 } },
      ], { title: { text: `Signalised approach: C = ${fmt(r.cycle_length_s)} s, ${r.lanes} lane(s)` }, xaxis: axis("effective green g [s]"), yaxis: axis("capacity c [veh/h]", { rangemode: "tozero" }) }];
    },
  },
];

const unitText = (u) => (u ?? "").replaceAll("**", "^");

function apiDefault(prop, field, unit) {
  // The schema's default of a slider's field as a number in the slider's unit: a number (an
  // integer field, no unit) or "<number> <unit>" in exactly that unit; anything else is refused
  // (no silently wrong default).
  const text = String(prop?.default ?? "");
  const m = /^\s*([-+]?[0-9.]+(?:e[-+]?[0-9]+)?)\s*(.*?)\s*$/i.exec(text);
  const given = m ? unitText(m[2]) : null;
  if (!m || given !== unitText(unit) || (given !== "" && unitText(prop["x-unit"]) !== given)) {
    throw new Error(`${field}: the API's default ${text || "(none)"} is not in the slider's unit ${unit || "(none)"}`);
  }
  return parseFloat(m[1]);
}

export async function withApiDefaults(spec) {
  // The sliders whose default is null take the API's (e.g. data/rail_signalling.toml: one value
  // for the library, the command line and the page).
  if (!spec.schema) return spec;
  const props = await schema(spec.schema);
  const sliders = spec.sliders.map((s) => (s[6] !== null ? s : [...s.slice(0, 6), apiDefault(props[s[0]], s[0], s[2]), ...s.slice(7)]));
  return { ...spec, sliders };
}

export const hline = (y, color) => ({ type: "line", xref: "paper", x0: 0, x1: 1, y0: y, y1: y, line: { color, dash: "dash", width: 1 } });
export const vline = (x, color) => ({ type: "line", yref: "paper", y0: 0, y1: 1, x0: x, x1: x, line: { color, dash: "dot", width: 1 } });

export class Panel {
  constructor(spec, tab) {
    this.spec = spec;
    this.tab = tab;
    this.controller = null; // of the request that is out
    this.inputs = {};
    const p = `cap.${spec.id}.`;
    this.prefix = p;
    const rows = spec.sliders.map(([k, label, unit, min, max, step, dflt]) => {
      const input = el("input", { type: "range", id: `${p}${k}`, min, max, step, value: get(`${p}${k}`, String(dflt)) });
      const out = el("output", { for: `${p}${k}` });
      const [, , , , , , , optional, send] = spec.sliders.find((s) => s[0] === k);
      const show = () => {
        const x = Number(input.value);
        out.textContent = optional && x === 0 ? NONE : send ? fmt(send(x), 3) : `${input.value} ${unit.replace("^2", "²")}`;
      };
      show();
      input.addEventListener("input", (ev) => { show(); set(`${p}${k}`, input.value, String(dflt)); this.request(ev.timeStamp); });
      this.inputs[k] = input;
      return el("label", { class: "slider" }, el("span", { text: label }), input, out);
    });
    for (const [k, label, options] of spec.selects || []) {
      const input = el("select", { id: `${p}${k}` }, options.map((o) => el("option", { value: o, text: o })));
      input.value = get(`${p}${k}`, options[0]);
      input.addEventListener("change", (ev) => { set(`${p}${k}`, input.value, options[0]); this.request(ev.timeStamp); });
      this.inputs[k] = input;
      rows.push(el("label", { class: "slider" }, el("span", { text: label }), input, el("span")));
    }
    for (const [k, label] of spec.checks || []) {
      const input = el("input", { type: "checkbox", id: `${p}${k}` });
      input.checked = get(`${p}${k}`) === "1";
      input.addEventListener("change", (ev) => { set(`${p}${k}`, input.checked ? "1" : ""); this.request(ev.timeStamp); });
      this.inputs[k] = input;
      rows.push(el("label", { class: "check" }, input, label));
    }
    this.numbers = el("div", { class: "cards" });
    this.plot = el("div", { class: "plot", id: `cap-${spec.id}-plot` });
    this.bar = el("div");
    // the panel's own error line: another panel's answer does not clear it, and the numbers and
    // plot it leaves are dimmed (stale) until this panel's next answer
    this.error = el("div", { class: "error", hidden: true, id: `cap-${spec.id}-error` });
    this.element = el("section", { class: "panel", id: `cap-${spec.id}` }, el("h3", { text: spec.title }), this.error,
      el("div", { class: "panel-grid" }, el("div", {}, rows, this.numbers, this.bar), this.plot));
  }

  values() {
    const v = {};
    for (const [k, , unit, , , , , optional, send] of this.spec.sliders) {
      const x = Number(this.inputs[k].value);
      if (optional && x === 0) continue;
      v[k] = send ? send(x) : unit ? `${x} ${unit}` : x;
    }
    for (const [k] of this.spec.selects || []) v[k] = this.inputs[k].value;
    for (const [k] of this.spec.checks || []) v[k] = this.inputs[k].checked;
    return v;
  }

  body() {
    const v = this.values();
    return this.spec.body ? this.spec.body(v) : v;
  }

  disableUnused() {
    // A slider the panel's other choices leave unused (a fixed-block option with moving block)
    // is disabled: moving it would change nothing.
    if (!this.spec.unused) return;
    const off = this.spec.unused(this.values());
    for (const [k] of this.spec.sliders) this.inputs[k].disabled = off.includes(k);
  }

  request(t0 = performance.now()) {
    // The latest move wins: a request still out for an older one is aborted (its answer would
    // be stale), so a move waits for its own answer only.
    this.disableUnused();
    if (this.controller) this.controller.abort();
    this.controller = new AbortController();
    this.send(t0, this.controller);
  }

  async send(t0, controller) {
    try {
      const t1 = performance.now();
      const r = await api(`${this.spec.path}?curve=${this.spec.curve || CURVE}`, this.body(), undefined, controller.signal);
      if (controller !== this.controller) return;
      const t2 = performance.now();
      this.result = r;
      this.failed(null);
      await this.draw(r);
      if (controller !== this.controller) return;
      const t3 = performance.now();
      window.tractive.latency.push({ panel: this.spec.id, ms: t3 - t0, api_ms: t2 - t1, draw_ms: t3 - t2 });
      window.dispatchEvent(new CustomEvent("tractive-latency"));
    } catch (e) {
      if (e.name !== "AbortError") this.failed(e);
    } finally {
      if (controller === this.controller) this.controller = null;
    }
  }

  failed(e) {
    // This panel's error (null: its answer came): in its own line and the tab's, which only
    // this panel clears again; the numbers and plot of the answer before are marked stale.
    showError(this.error, e);
    this.element.classList.toggle("stale", !!e);
    if (e) {
      showError(this.tab.error, e);
      this.tab.errorOwner = this;
    } else if (this.tab.errorOwner === this) {
      showError(this.tab.error, null);
      this.tab.errorOwner = null;
    }
  }

  idle() {
    // Resolves when no request of this panel is out.
    return new Promise((ok) => { const w = () => (this.controller ? setTimeout(w, 20) : ok()); w(); });
  }

  async draw(r) {
    this.numbers.replaceChildren(...this.spec.numbers.filter(([k]) => k in r).map(([k, label, unit]) => {
      const cell = valueCell(`cap-${this.spec.id}-${k}`, r[k]);
      return el("div", { class: "card" }, el("div", { class: "v" }, el("table", {}, el("tr", {}, cell))), el("div", { class: "l", text: `${label}${unit ? ` [${unit}]` : ""}` }));
    }));
    const [traces, layout] = this.spec.draw(r);
    await plot(this.plot, traces, { height: 380, ...layout });
    if (!this.bar.firstChild) {
      this.bar.append(downloads({ name: `capacity-${this.spec.id}`, table: () => this.result.curve, plots: [[this.plot, "plot"]] }));
    }
  }
}

// A tab of slider panels (Capacity, Queues): its root, the presets, and the page-wide list of
// slider-move latencies that the browser tests read.
export class SliderTab extends Tab {
  constructor(root, presets) {
    super(root, presets);
    if (!window.tractive.latency) window.tractive.latency = [];
  }
}

export class CapacityTab extends SliderTab {

  async init() {
    this.error = el("div", { class: "error", hidden: true, id: "capacity-error" });
    this.panels = (await Promise.all(PANELS.map(withApiDefaults))).map((s) => new Panel(s, this));
    this.los = el("div", { id: "cap-los" });
    this.modes = el("div", { class: "plot tall", id: "cap-modes-plot" });
    this.modesTable = el("div");
    const nav = el("div", { class: "controls" }, el("h3", { text: "Capacity (seed §2.5)" }),
      el("p", { class: "about", text: "Each slider asks the API and redraws at once. Panels:" }),
      el("ul", {}, [...PANELS.map((s) => el("li", {}, el("a", { href: `#cap-${s.id}`, text: s.title, onclick: (e) => { e.preventDefault(); document.getElementById(`cap-${s.id}`).scrollIntoView(); } }))),
        el("li", { text: "Level of service (HCM 2000)" }), el("li", { text: "Modes compared" })]));
    this.root.append(nav, el("div", { class: "results" }, this.error, this.panels.map((p) => p.element),
      el("section", { class: "panel" }, el("h3", { text: "Level of service (HCM 2000, seed Tab. 2.5/2.6)" }), this.losControls(), this.los),
      el("section", { class: "panel", id: "cap-modes" }, el("h3", { text: "Modes compared (seed §2.5, §2.7)" }), this.modes, this.modesTable)));
  }

  losControls() {
    this.density = el("input", { type: "range", id: "cap.los.density", min: 0, max: 80, step: 0.5, value: get("cap.los.density", "15") });
    const out = el("output");
    const show = () => { out.textContent = `${this.density.value} veh/km`; };
    show();
    this.density.addEventListener("input", () => { show(); set("cap.los.density", this.density.value, "15"); this.drawLos(); });
    return el("label", { class: "slider" }, el("span", { text: "density (highways)" }), this.density, out);
  }

  async drawLos() {
    const [table_, one] = await Promise.all([api("/los", {}), api("/los", { density: `${this.density.value} veh/km` })]);
    const letter = one.los;
    const t = table([["los", "LOS"], ["description", "description"], ["density_low_veh_per_km", "density from [veh/km]"],
      ["density_high_veh_per_km", "to [veh/km]"], ["speed_ratio_low", "speed / VF from"], ["speed_ratio_high", "to"]], table_.table, { class: "data", id: "cap-los-table" });
    for (const tr of t.querySelectorAll("tbody tr")) if (tr.firstChild.textContent === letter) tr.classList.add("hit");
    this.los.replaceChildren(el("p", { id: "cap-los-result", text: `LOS ${letter} at ${this.density.value} veh/km` }), t);
    this.los.dataset.los = letter;
  }

  async drawModes() {
    const rows = (await api("/modes")).modes;
    // the mode, and the station dwell its figure includes (none: an open line without stops)
    const y = rows.map((r) => (r.stations && r.stations !== "none" ? `${r.mode} (with ${r.stations})` : r.mode));
    // log axes: a bar's length is not proportional to its value, so each bar carries it
    const labelled = (x) => ({ x, text: x.map((v) => fmt(v, 3)), textposition: "outside", cliponaxis: false });
    await plot(this.modes, [
      { y, ...labelled(rows.map((r) => r.capacity_veh_per_h)), type: "bar", orientation: "h", name: "vehicles per hour", marker: { color: "#1f77b4" } },
      { y, ...labelled(rows.map((r) => r.capacity_full_pax_per_h)), type: "bar", orientation: "h", name: "passengers per hour, full vehicles", xaxis: "x2", marker: { color: "#ff7f0e" } },
      { y, ...labelled(rows.map((r) => r.capacity_occupancy_pax_per_h)), type: "bar", orientation: "h", name: "passengers per hour, average occupancy", xaxis: "x2", marker: { color: "#2ca02c" } },
    ], {
      title: { text: "Theoretical line capacity of modes (per lane or track and direction)<br><sub>an open line without stops unless a station dwell is named</sub>" }, barmode: "group", height: 560,
      xaxis: axis("capacity [veh/h]", { type: "log", dtick: 1, domain: [0, 0.45] }), xaxis2: axis("capacity [passengers/h]", { type: "log", dtick: 1, domain: [0.55, 1], anchor: "y" }),
      yaxis: axis("", { autorange: "reversed" }), margin: { l: 220, r: 60, t: 50, b: 60 },
    });
    this.modesTable.replaceChildren(downloads({ name: "modes", table: () => columnsOf(rows), plots: [[this.modes, "modes"]] }));
  }

  async run() {
    await Promise.all([...this.panels.map((p) => { p.request(); return p.idle(); }),
      this.drawLos().catch((e) => showError(this.error, e)), this.drawModes().catch((e) => showError(this.error, e))]);
  }
}
