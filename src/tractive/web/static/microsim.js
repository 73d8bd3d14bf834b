// Microsimulation tab: a built-in or uploaded scenario runs as a job (POST /api/v1/jobs/microsim,
// polled for its progress, cancellable); then the time-space diagram with the lights' red and
// green phases (POST /microsim/layout), the detector flows, the fundamental diagram measured
// by the detectors, the collisions (must be 0) and every table as a download.
import { Tab, api, axis, downloads, el, fmt, get, getJson, plot, readUpload, set, showError, table } from "./core.js";

const TABLES = ["vehicles", "detectors", "sections", "queues", "trajectories"];
const SUMMARY = [
  ["collisions", "collisions (must be 0)", ""], ["vehicles_entered", "vehicles entered", ""],
  ["vehicles_exited", "vehicles exited", ""], ["min_gap_m", "smallest gap", "m"],
  ["mean_travel_time_s", "mean travel time", "s"], ["tank_energy_kwh", "tank energy", "kWh"],
  ["max_relative_balance_residual", "largest balance residual", "–"], ["wall_time_s", "run time", "s"],
];

function byVehicle(cols, length, ring) {
  // Trajectory rows -> one polyline per vehicle, null between vehicles and at a ring's lap.
  const order = cols.vehicle.map((_, i) => i).sort((a, b) => cols.vehicle[a] - cols.vehicle[b] || cols.time_s[a] - cols.time_s[b]);
  const x = [];
  const y = [];
  let last = null;
  let prev = null;
  for (const i of order) {
    const pos = ring ? cols.position_m[i] % length : cols.position_m[i];
    if (cols.vehicle[i] !== last || (ring && prev !== null && pos < prev - 0.5 * length)) { x.push(null); y.push(null); }
    x.push(cols.time_s[i]);
    y.push(pos);
    last = cols.vehicle[i];
    prev = pos;
  }
  return [x, y];
}

export class MicrosimTab extends Tab {
  constructor(root, presets) {
    super(root, presets);
    this.job = null;
  }

  async init() {
    const names = this.presets.scenarios.map((s) => s.name);
    this.select = el("select", { id: "sim.scenario" }, names.map((n) => el("option", { value: n, text: n })),
      el("option", { value: "upload", text: "uploaded file…" }));
    this.select.value = get("sim.scenario", "car-platoon");
    this.file = el("input", { type: "file", accept: ".toml", id: "sim-file" });
    this.select.addEventListener("change", () => {
      if (this.select.value === "upload") { this.file.click(); return; }
      set("sim.scenario", this.select.value, "car-platoon");
      set("sim.file", null);
      this.describe();
    });
    this.file.addEventListener("change", async () => {
      try {
        const data = await readUpload(this.file, "scenario");
        set("sim.file", data.scenario);
        set("sim.scenario", "upload", "car-platoon");
        this.describe();
      } catch (e) { showError(this.error, e); }
    });
    this.about = el("div", { class: "about" });
    this.progress = el("progress", { id: "sim-progress", max: 1, value: 0 });
    this.state = el("div", { id: "sim-state" });
    this.cancelButton = el("button", { type: "button", id: "sim-cancel", text: "Cancel", disabled: true, onclick: () => this.cancel() });
    this.resultParts("sim", { timespace: "tall", detectors: "", fundamental: "" });
    this.tables = el("div", { id: "sim-tables" });
    this.root.append(
      el("div", { class: "controls" },
        el("fieldset", {}, el("legend", { text: "Scenario" }), el("div", { class: "row" }, this.select,
          el("label", { class: "upload", text: "upload TOML " }, this.file)), this.about),
        el("div", { class: "row" }, el("button", { type: "button", id: "sim-run", class: "run", text: "Run", onclick: () => this.start() }), this.cancelButton),
        this.progress, this.state),
      el("div", { class: "results" }, this.error, this.summary, this.plots.timespace, this.plots.detectors,
        this.plots.fundamental, this.tables, this.bar));
    await this.describe();
  }

  spec() {
    return this.select.value === "upload" || get("sim.scenario") === "upload" ? getJson("sim.file") : this.select.value;
  }

  async describe() {
    showError(this.error, null);
    try {
      this.layout = await api("/microsim/layout", { scenario: this.spec() });
      const L = this.layout;
      this.about.textContent = `${L.name}: ${L.classes.join(", ")} on ${fmt(L.line_length_m)} m${L.ring ? " (ring)" : ""}, ` +
        `${fmt(L.duration_s)} s at dt = ${L.dt_s} s, ${L.lights.length} light(s), detectors at ${L.detectors_m.map((d) => fmt(d)).join(", ") || "–"} m` +
        (L.trajectories ? "" : "; no trajectories (set simulation.trajectories = true for the time-space diagram)");
    } catch (e) { showError(this.error, e); }
  }

  async run(first) {
    // On load: run only when the link says so (sim.run=1), as a study link does.
    if (first && get("sim.run") !== "1") return;
    await this.start();
  }

  async start() {
    showError(this.error, null);
    this.progress.value = 0;
    try {
      this.job = await api("/jobs/microsim", { scenario: this.spec() });
      set("sim.run", "1");
      this.root.dataset.job = this.job.id;
      this.cancelButton.disabled = false;
      let info = this.job;
      while (info.state === "queued" || info.state === "running") {
        this.state.textContent = `job ${info.id}: ${info.state}, ${Math.round(100 * info.progress)} %`;
        this.progress.value = info.progress;
        await new Promise((ok) => setTimeout(ok, 250));
        info = await api(`/jobs/${info.id}`);
      }
      this.cancelButton.disabled = true;
      this.progress.value = info.state === "done" ? 1 : this.progress.value;
      this.state.textContent = `job ${info.id}: ${info.state}${info.elapsed_s ? ` after ${fmt(info.elapsed_s, 3)} s` : ""}`;
      if (info.state === "failed") throw new Error(info.error.message);
      if (info.state !== "done") return;
      await this.describe();
      await this.draw(info);
      this.root.dataset.done = info.id;
    } catch (e) {
      showError(this.error, e);
    }
  }

  async cancel() {
    if (this.job) await api(`/jobs/${this.job.id}`, undefined, "DELETE").catch(() => {});
  }

  async draw(info) {
    const r = info.result;
    const s = r.summary;
    const cards = SUMMARY.map(([k, label, unit]) => {
      const bad = k === "collisions" && s[k] !== 0;
      const cell = el("td", { id: `sim-sum-${k}`, class: bad ? "bad" : "", text: fmt(s[k]) });
      cell.dataset.value = String(s[k]);
      return el("div", { class: "card" }, el("div", { class: "v" }, el("table", {}, el("tr", {}, cell))), el("div", { class: "l", text: `${label}${unit ? ` [${unit}]` : ""}` }));
    });
    this.summary.replaceChildren(el("h3", { text: `Run of ${s.scenario}` }), el("div", { class: "cards" }, cards),
      el("h4", { text: "Per class" }), table([["class", "class"], ["vehicles", "vehicles"], ["mean_travel_time_s", "mean travel time [s]"],
        ["traction_energy_kwh", "traction [kWh]"], ["tank_energy_kwh", "tank [kWh]"]], r.classes, { class: "data", id: "sim-classes" }));
    const L = this.layout;
    const jobs = [this.drawDetectors(r), this.drawFundamental(r)];
    if (info.tables.includes("trajectories")) {
      const tr = await fetch(`/api/v1/jobs/${info.id}/download?table=trajectories&format=json`).then((x) => x.json());
      jobs.push(this.drawTimeSpace(tr.columns, L));
    } else {
      this.plots.timespace.replaceChildren(el("p", { text: "no trajectories in this run (simulation.trajectories = false)" }));
    }
    await Promise.all(jobs);
    this.tables.replaceChildren(el("h4", { text: "Detectors" }), table(
      [["detector_position_m", "position [m]"], ["interval_start_s", "from [s]"], ["count", "vehicles"], ["flow_veh_per_h", "flow [veh/h]"], ["time_mean_speed_kmh", "speed [km/h]"], ["occupancy", "occupancy [–]"]],
      r.detectors.slice(0, 12), { class: "data", id: "sim-detector-table" }),
    r.detectors.length > 12 ? el("p", { class: "about", text: `first 12 of ${r.detectors.length} rows; the download has all` }) : "");
    this.bar.replaceChildren(...info.tables.filter((t) => TABLES.includes(t)).map((t) => downloads({
      name: `sim-${t}`, label: `the ${t} table`, file: (f) => [`/jobs/${info.id}/download?table=${t}&format=${f}`, undefined],
      plots: t === "vehicles" ? Object.entries(this.plots).map(([n, d]) => [d, n]) : [],
    })));
  }

  drawTimeSpace(cols, L) {
    const [x, y] = byVehicle(cols, L.line_length_m, L.ring);
    const band = 0.006 * L.line_length_m;
    const shapes = L.lights.flatMap((lt) => lt.phases.map((p) => ({
      type: "rect", x0: p.start_s, x1: p.end_s, y0: lt.position_m - band, y1: lt.position_m + band,
      fillcolor: p.red ? "#d62728" : "#2ca02c", line: { width: 0 }, opacity: 0.85,
    })));
    for (const d of L.detectors_m) shapes.push({ type: "line", xref: "paper", x0: 0, x1: 1, y0: d, y1: d, line: { color: "#999", dash: "dot", width: 1 } });
    const traces = [{ x, y, type: "scattergl", mode: "lines", name: "vehicle trajectories", line: { color: "#1f3b73", width: 1 } }];
    for (const lt of L.lights) {
      traces.push({ x: [null], y: [null], type: "scatter", mode: "markers", name: `light at ${fmt(lt.position_m)} m: red ${lt.red_s} s / green ${lt.green_s} s`, marker: { symbol: "square", color: "#d62728", size: 10 } });
    }
    if (L.detectors_m.length) traces.push({ x: [null], y: [null], type: "scatter", mode: "lines", name: "point detectors", line: { color: "#999", dash: "dot" } });
    return plot(this.plots.timespace, traces, {
      title: { text: `Time-space diagram: ${L.name}${L.lights.length ? " (lights: red and green bands)" : ""}` },
      xaxis: axis(`time t [s]${L.duration_s > 900 ? " (the first 900 s; drag or zoom out for the rest)" : ""}`, { range: [0, Math.min(L.duration_s, 900)] }), yaxis: axis("position s [m]", { range: [0, L.line_length_m] }), shapes, height: 600,
    });
  }

  drawDetectors(r) {
    const det = r.detectors;
    const at = [...new Set(det.map((d) => d.detector_position_m))];
    const traces = at.map((pos, i) => {
      const rows = det.filter((d) => d.detector_position_m === pos);
      // a step per interval, the last one drawn to the end of the run (its own width) too
      const end = Math.min(rows.at(-1).interval_start_s + this.layout.interval_s, this.layout.duration_s);
      return { x: [...rows.map((d) => d.interval_start_s), end], y: [...rows.map((d) => d.flow_veh_per_h), rows.at(-1).flow_veh_per_h], name: `detector at ${fmt(pos)} m`, type: "scatter", mode: "lines", line: { shape: "hv", width: 1.6, dash: ["solid", "dash", "dot", "dashdot"][i % 4] } };
    });
    return plot(this.plots.detectors, traces, {
      title: { text: `Detector flows per interval (${fmt(this.layout.interval_s)} s)` },
      xaxis: axis("time t [s] (start of the interval)"), yaxis: axis("flow q [veh/h]", { rangemode: "tozero" }), height: 380,
    });
  }

  drawFundamental(r) {
    // Measured points: the sections' density and flow when the scenario has sections, else each
    // detector interval's flow over its time-mean speed.
    if (r.sections.length) {
      return plot(this.plots.fundamental, [{ x: r.sections.map((s) => s.density_veh_per_km), y: r.sections.map((s) => s.flow_veh_per_h), type: "scatter", mode: "markers", name: "section intervals" }], {
        title: { text: "Fundamental diagram measured in the sections" }, xaxis: axis("density ρ [veh/km]", { rangemode: "tozero" }), yaxis: axis("flow q [veh/h]", { rangemode: "tozero" }), height: 380,
      });
    }
    const det = r.detectors.filter((d) => d.count > 0);
    return plot(this.plots.fundamental, [{ x: det.map((d) => d.time_mean_speed_kmh), y: det.map((d) => d.flow_veh_per_h), text: det.map((d) => `detector ${fmt(d.detector_position_m)} m, t = ${d.interval_start_s} s`), type: "scatter", mode: "markers", name: "detector intervals", marker: { size: 7 } }], {
      title: { text: "Fundamental diagram (flow over speed) measured by the detectors" }, xaxis: axis("time-mean speed v [km/h]", { rangemode: "tozero" }), yaxis: axis("flow q [veh/h]", { rangemode: "tozero" }), height: 380,
    });
  }
}
