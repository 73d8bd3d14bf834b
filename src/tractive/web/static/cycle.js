// Cycle tab: a vehicle following a drive cycle (POST /api/v1/cycle; every built-in cycle or an
// uploaded cycle CSV), the speed trace with the samples it cannot follow marked, the test's
// phases, the energies, and where a powertrain's energy goes (the report's `losses`). State: `c.cycle` (a preset's name or "upload"), `c.cfile` (the uploaded
// cycle as the API's inline cycle, POST /files/cycle).
import { VehicleEditor } from "./editors.js";
import {
  Tab, api, axis, bodyValue, busy, columnsOf, downloads, el, field, get, getJson, plot, readUpload, schema,
  set, table,
} from "./core.js";
import { ENERGIES, SUMMARY, energyTraces, summaryTable } from "./trip.js";

const OPTIONS = ["dt", "head_wind"];
const COLUMNS = ["time_s", "speed_kmh", "target_speed_mps", "feasible", "phase", ...ENERGIES.map((e) => e[0])];
const TRACE_ROWS = [
  ["trace_missed_samples", "time steps it cannot follow the trace", "–"],
  ["max_speed_deficit_kmh", "largest speed deficit", "km/h"],
  ["distance_short_m", "distance short of the cycle", "m"],
];
const PHASE_COLUMNS = [
  ["phase", "phase"], ["start_s", "start [s]"], ["end_s", "end [s]"], ["distance_m", "distance [m]"],
  ["mean_speed_kmh", "mean speed [km/h]"], ["traction_energy_kwh", "traction [kWh]"],
  ["tank_energy_kwh", "tank [kWh]"], ["tank_energy_kwh_per_100km", "tank [kWh/100 km]"],
];

export class CycleTab extends Tab {
  constructor(root, presets) {
    super(root, presets);
    this.timer = null;
  }

  async init() {
    this.props = await schema("CycleIn");
    const props = this.props;
    const change = () => { clearTimeout(this.timer); this.timer = setTimeout(() => this.run(), 150); };
    this.veh = new VehicleEditor("c.", this.presets.vehicles.map((v) => v.name), props.vehicle.default, change);
    this.cycle = el("select", { id: "c.cycle" }, this.presets.cycles.map((c) => el("option", {
      value: c.name, text: `${c.name} (${Math.round(c.duration_s)} s, ${(c.distance_m / 1000).toFixed(1)} km)` })));
    this.cycle.append(el("option", { value: "upload", text: "uploaded CSV…" }));
    this.file = el("input", { type: "file", accept: ".csv", id: "c.cycle-file" });
    this.cycle.value = get("c.cycle", props.cycle.default);
    const shown = (c) => { this.cycle.querySelector('option[value="upload"]').text = `uploaded: ${c.name} (${c.time.length} samples)`; };
    if (this.cycle.value === "upload") {
      if (this.uploaded()) shown(this.uploaded()); else this.cycle.value = props.cycle.default;
    }
    this.cycle.addEventListener("change", () => {
      if (this.cycle.value === "upload") { this.cycle.value = get("c.cycle", props.cycle.default); this.file.click(); return; }
      set("c.cycle", this.cycle.value, props.cycle.default);
      set("c.cfile", null);
      change();
    });
    this.file.addEventListener("change", () => busy(this.root, this.error, async () => {
      // the CSV (time_s,speed_mps[,grade]) checked by the API, kept in the URL as an inline cycle
      let data;
      try {
        data = await readUpload(this.file, "cycle");
      } finally {
        this.file.value = ""; // the same file again is a new upload
      }
      if (!data) return;
      set("c.cfile", data.cycle);
      set("c.cycle", "upload", props.cycle.default);
      this.cycle.value = "upload";
      shown(data.cycle);
      await this.run();
    }));
    const opts = el("fieldset", {}, el("legend", { text: "Drive cycle" }),
      el("label", { class: "field wide" }, el("span", { class: "name", text: "cycle" }), this.cycle),
      el("label", { class: "upload", text: "upload cycle CSV (time_s,speed_mps[,grade]) " }, this.file),
      OPTIONS.map((k) => field(`c.${k}`, props[k], get(`c.${k}`, props[k].default), (v) => {
        set(`c.${k}`, String(v), String(props[k].default)); change();
      })));
    this.resultParts("cycle", { speed: "", energy: "", losses: "" });
    this.phases = el("div", { id: "cycle-phases" });
    this.root.append(
      el("div", { class: "controls" }, this.veh.element, opts,
        el("button", { type: "button", id: "cycle-run", class: "run", text: "Run", onclick: () => this.run() })),
      el("div", { class: "results" }, this.error, this.summary, this.plots.speed, this.phases, this.plots.energy, this.plots.losses, this.bar));
    await this.veh.load();
  }

  uploaded() { return getJson("c.cfile", null); }

  body(extra = {}) {
    const cycle = this.cycle.value === "upload" ? this.uploaded() : this.cycle.value;
    const b = { vehicle: this.veh.spec(), cycle, ...extra };
    for (const k of OPTIONS) b[k] = bodyValue(this.props[k], get(`c.${k}`, this.props[k].default));
    return b;
  }

  run() {
    return busy(this.root, this.error, async () => {
      this.result = await api("/cycle", this.body({ points: 20000, columns: COLUMNS }));
      await this.draw();
    });
  }

  async draw() {
    const r = this.result;
    const s = r.summary;
    this.summary.replaceChildren(el("h3", { text: `Summary: ${s.vehicle} on ${s.route}` }),
      summaryTable("cycle-sum", { value: r }, [...SUMMARY, ...TRACE_ROWS]));
    if (r.status_message) this.summary.append(el("p", { class: "warning", id: "cycle-status", text: r.status_message }));
    const rows = r.cycle_phases || [];
    this.phases.replaceChildren(el("h3", { text: "Phases of the test cycle" }),
      rows.length ? table(PHASE_COLUMNS, rows, { class: "data", id: "cycle-phase-table" }) : el("p", { text: "this cycle has no test phases" }));
    const c = r.series.columns;
    const missed = c.feasible.map((ok, i) => (ok ? -1 : i)).filter((i) => i >= 0);
    const bands = rows.map((p, i) => ({
      type: "rect", xref: "x", yref: "y domain", x0: p.start_s, x1: p.end_s, y0: 0, y1: 1, layer: "below",
      line: { width: 0 }, fillcolor: i % 2 ? "#eef3fb" : "#fbf6ea", opacity: 1,
    }));
    const labels = rows.map((p) => ({ x: (p.start_s + p.end_s) / 2, y: 1.0, xref: "x", yref: "y domain", yanchor: "bottom", text: p.phase, showarrow: false }));
    await plot(this.plots.speed, [
      { x: c.time_s, y: c.target_speed_mps.map((v) => v * 3.6), name: "cycle trace", type: "scatter", mode: "lines", line: { color: "#1f77b4", dash: "dash", width: 1 } },
      { x: c.time_s, y: c.speed_kmh, name: "vehicle speed v", type: "scatter", mode: "lines", line: { color: "#111", width: 1.4 } },
      { x: missed.map((i) => c.time_s[i]), y: missed.map((i) => c.speed_kmh[i]), name: `cannot follow (${missed.length} samples)`, type: "scatter", mode: "markers", marker: { symbol: "x", color: "#d62728", size: 7 } },
    ], {
      title: { text: `${s.vehicle} on ${s.route}: ${s.trace_missed_samples} time steps missed (status ${s.status})` },
      xaxis: axis("time t [s]"), yaxis: axis("speed v [km/h]", { rangemode: "tozero" }), shapes: bands, annotations: labels, height: 440,
    });
    await plot(this.plots.energy, energyTraces(c, "solid", ""), {
      title: { text: `Cumulative energies (seed Fig. 2.8); residual ${r.ledger.balance_residual_j.toExponential(2)} J` },
      xaxis: axis("time t [s]"), yaxis: axis("cumulative energy [kWh]"), height: 400,
    });
    // where the energy goes (vehicles with a powertrain model; the constant chain has none)
    const L = r.losses;
    this.plots.losses.hidden = !L;
    if (L) {
      const terms = [...L.terms].reverse(); // the first term on top
      await plot(this.plots.losses, [{
        type: "bar", orientation: "h", y: terms.map((t) => t.label), x: terms.map((t) => t.energy_kwh),
        text: terms.map((t) => `${t.energy_kwh.toPrecision(3)} kWh (${(100 * t.source_fraction).toFixed(1)} %)`),
        textposition: "outside", cliponaxis: false, marker: { color: "#1f77b4" }, hoverinfo: "text", name: "losses",
      }], {
        title: { text: `Where the energy goes: ${L.source_energy_kwh.toPrecision(4)} kWh (from the wall, or fuel and battery)` },
        xaxis: axis("energy [kWh]"), yaxis: axis("", { automargin: true }), height: 120 + 28 * terms.length,
        showlegend: false, margin: { l: 200, r: 140, t: 50, b: 55 },
      });
    }
    const plots = [[this.plots.speed, "speed"], [this.plots.energy, "energy"], ...(L ? [[this.plots.losses, "losses"]] : [])];
    this.bar.replaceChildren(
      downloads({ name: "cycle", file: (f) => [`/cycle/download?format=${f}`, this.body()], plots }),
      rows.length ? downloads({ name: "cycle-phases", table: () => columnsOf(rows) }) : "");
  }
}
