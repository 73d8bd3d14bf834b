// Trip tab: a vehicle on a route (POST /api/v1/trip): the speed and way profile with the phases
// shaded (seed Fig. 2.4), the force diagram (Fig. 2.3, POST /forces), the cumulative energies
// (Fig. 2.8), the ledger with its balance residual; two settings A and B side by side.
import { RouteEditor, VehicleEditor } from "./editors.js";
import {
  Tab, api, axis, bodyValue, busy, columnsOf, downloads, el, field, fmt, get, plot, schema, set, valueCell,
} from "./core.js";

const PHASE_COLORS = { accelerate: "#8fd18f", cruise: "#9ec9ff", coast: "#ffe08a", brake: "#ff9e9e", dwell: "#d0d0d0" };
const SETTING_COLORS = { A: "#111111", B: "#d62728" };
const OPTIONS = ["dt", "scheme", "coast_distance", "passengers", "head_wind"];
const ACCEL_TO = "50 km/h"; // the page's default target: every built-in vehicle but the bicycle reaches it
// Two tables, one row per quantity: [key, label, colour] and [key, label, unit] (look-alikes in the
// duplicate check).
export const ENERGIES = [
  ["traction_energy_j", "traction WT", "#2ca02c"],
  ["friction_energy_j", "friction WR (rolling + air)", "#ff7f0e"],
  ["brake_energy_j", "friction brake WB", "#d62728"],
  ["electric_brake_energy_j", "electric brake", "#9467bd"],
  ["regenerated_energy_j", "regenerated Wrec", "#c5b0d5"],
  ["kinetic_energy_j", "kinetic WK", "#1f77b4"],
  ["potential_energy_j", "potential WP", "#8c564b"],
  ["auxiliary_energy_j", "auxiliary Waux", "#7f7f7f"],
];
export const SUMMARY = [
  ["status", "status", ""],
  ["running_time_s", "running time", "s"],
  ["distance_m", "distance", "m"],
  ["mean_speed_kmh", "mean speed", "km/h"],
  ["max_speed_kmh", "maximum speed", "km/h"],
  ["tank_energy_kwh", "tank energy", "kWh"],
  ["tank_energy_kwh_per_km", "tank energy per km", "kWh/km"],
  ["tank_energy_kwh_per_pkm", "tank energy per passenger-km", "kWh/pkm"],
  ["primary_energy_kwh", "primary energy", "kWh"],
  ["primary_energy_kwh_per_km", "primary energy per km", "kWh/km"],
  ["traction_energy_kwh", "traction energy WT", "kWh"],
  ["regenerated_energy_kwh", "regenerated energy", "kWh"],
  ["balance_residual_j", "energy balance residual", "J"],
  ["relative_balance_residual", "residual / largest term", "–"],
  ["tank_to_wheel", "tank-to-wheel efficiency", "–"],
  ["well_to_wheel", "well-to-wheel efficiency", "–"],
];
const COLUMNS = ["time_s", "position_m", "speed_kmh", "phase", "speed_limit_mps", ...ENERGIES.map((e) => e[0])];

export function phaseShapes(t, phase, yref) {
  // Shaded runs of one phase; row k's phase holds over (t[k-1], t[k]].
  const shapes = [];
  let a = 1;
  for (let k = 2; k <= phase.length; k++) {
    if (k === phase.length || phase[k] !== phase[a]) {
      shapes.push({
        type: "rect", xref: "x", yref, x0: t[a - 1], x1: t[k - 1], y0: 0, y1: 1, layer: "below",
        line: { width: 0 }, fillcolor: PHASE_COLORS[phase[a]] || "#ffffff", opacity: 0.45,
      });
      a = k;
    }
  }
  return shapes;
}

export function phaseLegend(phase) {
  return Object.keys(PHASE_COLORS).filter((p) => phase.includes(p)).map((p) => ({
    x: [null], y: [null], type: "scatter", mode: "markers", name: `phase: ${p}`,
    marker: { symbol: "square", size: 12, color: PHASE_COLORS[p] }, hoverinfo: "skip",
  }));
}

export function energyTraces(cols, dash, suffix) {
  const t = cols.time_s;
  return ENERGIES.filter(([c]) => cols[c] && cols[c].some((v) => Math.abs(v) > 0)).map(([c, name, color]) => ({
    x: t, y: cols[c].map((v) => v / 3.6e6), name: name + suffix, type: "scatter", mode: "lines",
    line: { color, dash, width: 1.6 },
  }));
}

export function summaryTable(id, results, rows) {
  const names = Object.keys(results);
  return el("table", { id, class: "summary" },
    el("thead", {}, el("tr", {}, el("th", { text: "quantity" }), el("th", { text: "unit" }), names.map((n) => el("th", { text: n })))),
    el("tbody", {}, rows.map(([k, label, unit]) => el("tr", {},
      el("td", { text: label }), el("td", { class: "unit", text: unit }),
      names.map((n) => valueCell(`${id}-${n}-${k}`, results[n].summary[k]))))));
}

export class TripTab extends Tab {
  constructor(root, presets) {
    super(root, presets);
    this.timer = null;
    this.results = {};
  }

  async init() {
    const props = await schema("TripIn");
    const forces = await schema("ForcesIn");
    const accel = { ...(await schema("AccelIn")).to_speed, default: ACCEL_TO };
    this.settings = {};
    const names = this.presets.vehicles.map((v) => v.name);
    const routes = this.presets.routes.map((r) => r.name);
    const change = () => this.schedule();
    for (const s of ["A", "B"]) {
      const p = `${s.toLowerCase()}.`;
      const veh = new VehicleEditor(p, names, props.vehicle.default, change);
      const route = new RouteEditor(p, routes, props.route.default, change);
      const opts = el("fieldset", { class: "options" }, el("legend", { text: "Trip options" }),
        OPTIONS.map((k) => field(`${p}${k}`, props[k], get(`${p}${k}`, props[k].default ?? ""), (v) => {
          set(`${p}${k}`, String(v), String(props[k].default ?? ""));
          change();
        })));
      const box = el("div", { class: "setting", id: `trip-setting-${s}` }, veh.element, route.element, opts);
      this.settings[s] = { veh, route, box, props, p };
    }
    this.grades = field("trip.grades", forces.grades, get("trip.grades", forces.grades.default), (v) => {
      set("trip.grades", v, forces.grades.default);
      change();
    });
    this.accelTo = field("trip.accel", accel, get("trip.accel", ACCEL_TO), (v) => {
      set("trip.accel", v, ACCEL_TO);
      change();
    });
    const pick = el("div", { class: "row" }, ["A", "B"].map((s) => el("button", {
      type: "button", class: "setting-pick", id: `trip-pick-${s}`, text: `edit setting ${s}`,
      onclick: () => this.show(s),
    })));
    this.compare = el("input", { type: "checkbox", id: "trip-compare" });
    this.compare.checked = get("trip.compare") === "1";
    this.compare.addEventListener("change", () => { set("trip.compare", this.compare.checked ? "1" : ""); change(); });
    this.resultParts("trip", { profile: "tall", forces: "", energy: "" });
    this.ledger = el("div", { id: "trip-ledger" });
    this.accel = el("div", { id: "trip-accel" });
    this.root.append(
      el("div", { class: "controls" }, pick,
        el("label", { class: "check" }, this.compare, " compare A and B side by side"),
        this.settings.A.box, this.settings.B.box,
        el("fieldset", {}, el("legend", { text: "Force diagram" }), this.grades),
        el("fieldset", {}, el("legend", { text: "Full-throttle acceleration from 0" }), this.accelTo),
        el("button", { type: "button", id: "trip-run", class: "run", text: "Run", onclick: () => this.run() })),
      el("div", { class: "results" }, this.error, this.summary, this.plots.profile, this.plots.energy,
        this.plots.forces, this.accel, el("h3", { text: "Energy ledger" }), this.ledger, this.bar));
    await Promise.all(["A", "B"].flatMap((s) => [this.settings[s].veh.load(), this.settings[s].route.load()]));
    this.show("A");
  }

  show(s) {
    for (const k of ["A", "B"]) {
      this.settings[k].box.hidden = k !== s;
      this.root.querySelector(`#trip-pick-${k}`).classList.toggle("active", k === s);
    }
  }

  schedule() {
    clearTimeout(this.timer);
    this.timer = setTimeout(() => this.run(), 150);
  }

  body(s, extra = {}) {
    const { veh, route, props, p } = this.settings[s];
    const b = { vehicle: veh.spec(), route: route.spec(), ...extra };
    for (const k of OPTIONS) {
      const v = bodyValue(props[k], get(`${p}${k}`, props[k].default ?? ""));
      if (v !== undefined) b[k] = v;
    }
    return b;
  }

  run() {
    const which = this.compare.checked ? ["A", "B"] : ["A"];
    const grades = get("trip.grades", "") || undefined;
    return busy(this.root, this.error, async () => {
      const out = await Promise.all(which.map(async (s) => {
        const vehicle = this.settings[s].veh.spec();
        const [trip, forces, accel] = await Promise.all([
          api("/trip", this.body(s, { points: 4000, columns: COLUMNS })),
          api("/forces", { vehicle, ...(grades ? { grades } : {}) }),
          // a speed the vehicle cannot reach is said in the table, not as the run's error
          api("/accel", { vehicle, to_speed: get("trip.accel", ACCEL_TO) }).catch((e) => ({ error: e.message })),
        ]);
        return [s, { ...trip, forces, accel }];
      }));
      this.results = Object.fromEntries(out);
      await this.draw();
    });
  }

  async draw() {
    const R = this.results;
    const names = Object.keys(R);
    this.summary.replaceChildren(el("h3", { text: "Summary" }), summaryTable("trip-sum", R, SUMMARY));
    for (const n of names) {
      if (R[n].status_message) this.summary.append(el("p", { class: "warning", text: `${n}: ${R[n].status_message}` }));
    }
    const keys = [...new Set(names.flatMap((n) => Object.keys(R[n].ledger)))]
      .filter((k) => k.includes("residual") || names.some((n) => R[n].ledger[k]));
    this.ledger.replaceChildren(el("table", { id: "trip-ledger-table", class: "summary" },
      el("thead", {}, el("tr", {}, el("th", { text: "ledger term" }), el("th", { text: "unit" }), names.map((n) => el("th", { text: n })))),
      el("tbody", {}, keys.map((k) => el("tr", {}, el("td", { text: k.replace(/_(kwh|j)$/, "").replaceAll("_", " ") }),
        el("td", { class: "unit", text: k.endsWith("_kwh") ? "kWh" : k.endsWith("_j") ? "J" : "–" }),
        names.map((n) => valueCell(`trip-ledger-${n}-${k}`, R[n].ledger[k])))))));
    this.drawAccel();
    await Promise.all([this.drawProfile(), this.drawEnergy(), this.drawForces()]);
    const first = names[0];
    this.bar.replaceChildren(
      downloads({ name: "trip", file: (f) => [`/trip/download?format=${f}`, this.body(first)],
        plots: [[this.plots.profile, "profile"], [this.plots.energy, "energy"], [this.plots.forces, "forces"]] }),
      downloads({ name: "trip-ledger", table: () => columnsOf(keys.map((k) => ({ term: k, ...Object.fromEntries(names.map((n) => [n, R[n].ledger[k]])) }))) }),
    );
  }

  drawAccel() {
    // POST /accel: the time to the speed and the traction limit that binds per speed band.
    const R = this.results;
    this.accel.replaceChildren(el("h3", { text: "Full-throttle acceleration (tractive accel)" }),
      ...Object.keys(R).map((n) => {
        const a = R[n].accel;
        if (a.error) return el("p", { class: "warning", id: `trip-accel-${n}-error`, text: `${n}: ${a.error}` });
        const head = el("tr", {}, ["from [km/h]", "to [km/h]", "time [s]", "cumulative [s]", "limit"].map((t) => el("th", { text: t })));
        const rows = a.bands.map((b, i) => el("tr", {}, ["from_kmh", "to_kmh", "time_s", "cumulative_time_s"]
          .map((k) => valueCell(`trip-accel-${n}-${i}-${k}`, b[k])), el("td", { text: b.limit })));
        return el("div", {},
          el("table", { class: "summary" }, el("tr", {}, el("td", { text: `${n}: ${a.vehicle}, 0–${fmt(a.to_speed_kmh)} km/h in` }),
            valueCell(`trip-accel-${n}-time_s`, a.time_s), el("td", { text: "s over" }),
            valueCell(`trip-accel-${n}-distance_m`, a.distance_m), el("td", { text: "m" }))),
          el("table", { class: "data", id: `trip-accel-${n}` }, el("thead", {}, head), el("tbody", {}, rows)));
      }));
  }

  title(n) {
    const s = this.results[n].summary;
    return `${n}: ${s.vehicle} on ${s.route}`;
  }

  drawProfile() {
    const R = this.results;
    const traces = [];
    let shapes = [];
    for (const [n, r] of Object.entries(R)) {
      const c = r.series.columns;
      const dash = n === "A" ? "solid" : "dash";
      traces.push({ x: c.time_s, y: c.speed_kmh, name: `speed v (${this.title(n)})`, type: "scatter", mode: "lines", line: { color: SETTING_COLORS[n], dash, width: 1.5 } });
      traces.push({ x: c.time_s, y: c.speed_limit_mps.map((v) => (v === null || v > 1e3 ? null : v * 3.6)), name: `speed limit (${n})`, type: "scatter", mode: "lines", line: { color: "#1f77b4", dash: "dot", width: 1, shape: "hv" } });
      traces.push({ x: c.time_s, y: c.position_m, name: `way s (${n})`, type: "scatter", mode: "lines", xaxis: "x", yaxis: "y2", line: { color: SETTING_COLORS[n], dash, width: 1.5 }, showlegend: false });
      if (n === Object.keys(R)[0]) {
        shapes = [...phaseShapes(c.time_s, c.phase, "y domain"), ...phaseShapes(c.time_s, c.phase, "y2 domain")];
        traces.push(...phaseLegend(c.phase));
      }
    }
    return plot(this.plots.profile, traces, {
      title: { text: `Speed and way profile, phases shaded (seed Fig. 2.4): ${Object.keys(R).map((n) => this.title(n)).join(" vs ")}` },
      xaxis: axis("time t [s]", { anchor: "y2" }),
      yaxis: axis("speed v [km/h]", { domain: [0.55, 1], rangemode: "tozero" }),
      yaxis2: axis("way s [m]", { domain: [0, 0.45], rangemode: "tozero" }),
      shapes, height: 560,
    });
  }

  drawEnergy() {
    const R = this.results;
    const traces = Object.entries(R).flatMap(([n, r]) => energyTraces(r.series.columns, n === "A" ? "solid" : "dash", Object.keys(R).length > 1 ? ` (${n})` : ""));
    const res = Object.entries(R).map(([n, r]) => `${n}: residual ${r.ledger.balance_residual_j.toExponential(2)} J`).join(", ");
    return plot(this.plots.energy, traces, {
      title: { text: `Cumulative energies (seed Fig. 2.8); ${res}` },
      xaxis: axis("time t [s]"), yaxis: axis("cumulative energy [kWh]"), height: 430,
    });
  }

  drawForces() {
    const R = this.results;
    const traces = [];
    const palette = ["#440154", "#31688e", "#35b779", "#b5a300", "#e45756", "#8c564b"];
    for (const [n, r] of Object.entries(R)) {
      const dash = n === "A" ? "solid" : "dash";
      const tag = Object.keys(R).length > 1 ? ` (${n})` : "";
      const first = r.forces.curves[0];
      traces.push({ x: first.speed_kmh, y: first.traction_force_n.map((f) => f / 1000), name: `traction FT${tag}`, type: "scatter", mode: "lines", line: { color: SETTING_COLORS[n], width: 2.2, dash } });
      r.forces.curves.forEach((cv, i) => {
        traces.push({ x: cv.speed_kmh, y: cv.total_resistance_n.map((f) => f / 1000), name: `FR + Fgrav at ${cv.grade_percent.toPrecision(3) * 1} %${tag}`, type: "scatter", mode: "lines", line: { color: palette[i % palette.length], width: 1.3, dash } });
      });
      const eq = r.forces.equilibria.filter((e) => e.feasible && e.equilibrium_speed_kmh !== null && e.equilibrium_speed_kmh <= first.speed_kmh.at(-1));
      traces.push({
        x: eq.map((e) => e.equilibrium_speed_kmh),
        y: eq.map((e) => {
          const cv = r.forces.curves.find((c) => Math.abs(c.grade_percent - e.grade_fraction * 100) < 1e-9);
          const i = cv.speed_kmh.findIndex((v) => v >= e.equilibrium_speed_kmh);
          return cv.total_resistance_n[Math.max(i, 0)] / 1000;
        }),
        text: eq.map((e) => `${(e.grade_fraction * 100).toPrecision(3) * 1} %: ${e.equilibrium_speed_kmh.toFixed(1)} km/h`),
        name: `equilibrium speed FT = FR + Fgrav${tag}`, type: "scatter", mode: "markers+text", textposition: "top right",
        marker: { color: "#d62728", size: 8 },
      });
    }
    // equilibria beyond the drawn speeds (above the line speed, or none) are named in the title
    // rather than dropped without a word
    const beyond = Object.entries(R).flatMap(([n, r]) => r.forces.equilibria
      .filter((e) => !(e.feasible && e.equilibrium_speed_kmh !== null && e.equilibrium_speed_kmh <= r.forces.curves[0].speed_kmh.at(-1)))
      .map((e) => `${(e.grade_fraction * 100).toPrecision(3) * 1} %${Object.keys(R).length > 1 ? ` (${n})` : ""}: ${
        !e.feasible ? "cannot climb" : e.equilibrium_speed_kmh === null ? "none" : `${e.equilibrium_speed_kmh.toFixed(1)} km/h, off the axis`}`));
    const note = beyond.length ? `<br><sub>equilibria not drawn: ${beyond.join("; ")}</sub>` : "";
    return plot(this.plots.forces, traces, {
      title: { text: `Force diagram (seed Fig. 2.3): ${Object.keys(R).map((n) => R[n].forces.vehicle).join(" vs ")}${note}` },
      xaxis: axis("speed v [km/h]", { rangemode: "tozero" }), yaxis: axis("force [kN]", { rangemode: "tozero" }), height: 460,
    });
  }
}
