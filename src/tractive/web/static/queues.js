// Queues tab (seed §2.6, Fig. 2.23): Poisson arrivals during a red time, the probability that
// the queue outgrows its buffer, and the buffer needed for a target probability
// (POST /api/v1/queue?curve=N); a Monte Carlo check on demand.
import { Panel, SliderTab, hline, withApiDefaults } from "./capacity.js";
import { api, axis, el, fmt, showError } from "./core.js";

// The sliders are rows of capacity.js's table form (a look-alike of its tables in the duplicate check).
const QUEUE = {
  id: "queue", title: "Queue overflow at a red light (seed §2.6, Fig. 2.23)", path: "/queue", schema: "QueueIn",
  sliders: [
    ["flow", "arrival flow λ", "veh/h", 0, 1800, 10, null],
    ["red_time", "red time TR", "s", 5, 120, 1, null],
    ["buffer_length", "buffer length LB", "m", 6, 300, 1, null],
    ["vehicle_length", "space per vehicle LV", "m", 4, 12, 0.5, null],
    ["target_probability", "target P(n > NB)", "", -6, -1, 0.1, -3, false, (x) => Number((10 ** x).toPrecision(3))],
  ],
  numbers: [
    ["mean_arrivals", "mean arrivals in red λTR", "veh"], ["buffer_vehicles", "buffer NB", "veh"],
    ["overflow_probability", "P(n > NB)", "–"], ["required_buffer_vehicles", "buffer needed", "veh"],
    ["required_buffer_length_m", "buffer length needed", "m"], ["meets_target", "meets the target", ""],
  ],
  draw(r) {
    const c = r.curve;
    const nb = r.buffer_vehicles;
    const need = r.required_buffer_vehicles;
    const over = c.buffer_vehicles.map((n) => n > nb);
    return [[
      { x: c.buffer_vehicles, y: c.arrival_probability, type: "bar", name: "P(n) arrivals in the red time (Poisson; red: n > NB, the queue overflows)", marker: { color: over.map((o) => (o ? "#d62728" : "#1f77b4")) }, xaxis: "x", yaxis: "y" },
      { x: c.buffer_vehicles, y: c.overflow_probability.map((p) => (p > 0 ? p : null)), type: "scatter", mode: "lines+markers", name: "P(n > NB) over the buffer NB", xaxis: "x2", yaxis: "y2", line: { color: "#111" }, marker: { size: 4 } },
      { x: [nb], y: [r.overflow_probability], type: "scatter", mode: "markers", name: `this buffer: NB = ${nb}, P = ${fmt(r.overflow_probability, 3)}`, xaxis: "x2", yaxis: "y2", marker: { color: "#d62728", size: 11 } },
      ...(need === undefined ? [] : [{ x: [need], y: [c.overflow_probability[c.buffer_vehicles.indexOf(need)]], type: "scatter", mode: "markers", name: `buffer needed for ${fmt(r.target_probability, 3)}: ${need} veh = ${fmt(r.required_buffer_length_m)} m`, xaxis: "x2", yaxis: "y2", marker: { color: "#2ca02c", size: 11, symbol: "diamond" } }]),
    ], {
      title: { text: `λ = ${fmt(r.flow_veh_per_h)} veh/h, TR = ${fmt(r.red_time_s)} s: P(n > ${nb}) = ${fmt(r.overflow_probability, 3)}` },
      xaxis: axis("arrivals n in the red time [veh]", { domain: [0, 0.45] }), yaxis: axis("probability P(n) [–]", { rangemode: "tozero" }),
      xaxis2: axis("buffer NB [veh]", { domain: [0.55, 1], anchor: "y2" }), yaxis2: axis("overflow probability P(n > NB) [–]", { type: "log", anchor: "x2", exponentformat: "power" }),
      shapes: r.target_probability ? [{ ...hline(r.target_probability, "#2ca02c"), xref: "x2 domain", yref: "y2" }] : [],
      height: 420,
    }];
  },
};

export class QueueTab extends SliderTab {

  async init() {
    this.error = el("div", { class: "error", hidden: true, id: "queues-error" });
    this.panel = new Panel(await withApiDefaults(QUEUE), this);
    this.panel.element.addEventListener("input", () => this.clearStaleCheck());
    this.panel.element.addEventListener("change", () => this.clearStaleCheck());
    this.mc = el("div", { id: "queue-mc" });
    const button = el("button", { type: "button", id: "queue-mc-run", text: "Monte Carlo check (200,000 red periods)", onclick: () => this.monteCarlo() });
    this.root.append(
      el("div", { class: "controls" }, el("h3", { text: "Queues (seed §2.6)" }),
        el("p", { text: "Vehicles arrive at random (exponential headways, Poisson counts) during the red time; the queue overflows its buffer when more than NB = ⌊LB/LV⌋ arrive. The queue is assumed to clear in every green time." }), button, this.mc),
      el("div", { class: "results" }, this.error, this.panel.element));
  }

  async monteCarlo() {
    try {
      const body = this.panel.body();
      const r = await api("/queue", { ...body, monte_carlo: 200000, seed: 1 });
      const m = r.monte_carlo;
      const names = { probability: "P(n > NB), simulated", lower: "99 % range, low", upper: "99 % range, high", cycles: "red periods" };
      // the inputs it was run for: a check of other sliders than the ones shown is cleared
      this.mcFor = JSON.stringify(body);
      this.mc.replaceChildren(el("p", { text: `Monte Carlo check of λ = ${fmt(r.flow_veh_per_h)} veh/h, TR = ${fmt(r.red_time_s)} s, NB = ${r.buffer_vehicles} veh (analytic ${fmt(r.overflow_probability, 4)}):` }),
        el("table", { class: "data" }, el("tbody", {},
          Object.entries(m).map(([k, v]) => el("tr", {}, el("td", { text: names[k] || k.replaceAll("_", " ") }), el("td", { class: "num", text: fmt(v, 4) }))))));
    } catch (e) { showError(this.error, e); }
  }

  clearStaleCheck() {
    if (this.mcFor && this.mcFor !== JSON.stringify(this.panel.body())) {
      this.mc.replaceChildren();
      this.mcFor = null;
    }
  }

  run() {
    this.panel.request();
    return this.panel.idle();
  }
}
