// Editors of a vehicle and of a route: a built-in preset or an uploaded file, every key editable
// (quantities as text with their unit). The state lives in the URL: `<p>vehicle` (a preset's
// name or "upload"), `<p>vedit` (the keys changed), `<p>vfile` (an uploaded vehicle's keys);
// `<p>route`, `<p>rtable` (the route's keys once a table is edited or a file uploaded).
import { api, el, get, getJson, readUpload, set, showError } from "./core.js";

const LONG = new Set(["description", "source"]);

function pretty(v) {
  // A quantity from the API with at most 6 significant digits for reading ("36.1111 m/s");
  // the value sent stays the original until the field is edited.
  if (typeof v !== "string") return v;
  const m = v.match(/^(-?\d+\.\d{7,}(?:e[+-]?\d+)?)( .*)?$/i);
  return m ? `${Number(Number(m[1]).toPrecision(6))}${m[2] || ""}` : v;
}

function asText(v) {
  return typeof v === "object" && v !== null ? JSON.stringify(v) : pretty(String(v));
}

function fromText(text, original) {
  if (typeof original === "object" && original !== null) return JSON.parse(text);
  if (typeof original === "number") return text.trim() === "" ? original : Number(text);
  if (typeof original === "boolean") return text.trim() === "true";
  return text;
}

class PresetEditor {
  // A preset picker with an upload, shared by the vehicle and the route editors: `kind` names
  // the state key and the upload's kind (POST /files/{kind}), `cleared` the state keys a chosen
  // preset resets, `details` the editor's body.
  constructor({ prefix, kind, legend, names, fallback, onchange, choice, accept, label, cleared, details }) {
    this.p = prefix;
    this.kind = kind;
    this.fallback = fallback;
    this.onchange = onchange;
    this.cleared = cleared;
    this.select = el("select", { id: `${prefix}${kind}` },
      names.map((n) => el("option", { value: n, text: n })), el("option", { value: "upload", text: choice }));
    this.file = el("input", { type: "file", accept, id: `${prefix}${kind}-file` });
    this.error = el("div", { class: "error", hidden: true });
    this.about = el("p", { class: "about" });
    this.element = el("fieldset", { class: "editor" }, el("legend", { text: legend }),
      el("div", { class: "row" }, this.select, el("label", { class: "upload", text: label }, this.file)),
      this.error, this.about, details);
    this.select.addEventListener("change", () => this.choose(this.select.value));
    this.file.addEventListener("change", () => this.upload());
  }

  get name() { return get(`${this.p}${this.kind}`, this.fallback); }

  shownWhileUploading() { return this.name; }

  async choose(name) {
    if (name === "upload") { this.file.click(); this.select.value = this.shownWhileUploading(); return; }
    set(`${this.p}${this.kind}`, name, this.fallback);
    for (const k of this.cleared) set(`${this.p}${k}`, null);
    await this.load();
    this.onchange();
  }

  async upload() {
    try {
      const data = await readUpload(this.file, this.kind);
      if (!data) return;
      this.uploaded(data);
      await this.load();
      this.onchange();
    } catch (e) { showError(this.error, e); }
  }
}

export class VehicleEditor extends PresetEditor {
  constructor(prefix, names, fallback, onchange) {
    const grid = el("div", { class: "keys" });
    super({ prefix, kind: "vehicle", legend: "Vehicle", names, fallback, onchange, choice: "uploaded file…",
      accept: ".toml", label: "upload TOML ", cleared: ["vedit", "vfile"],
      details: el("details", {}, el("summary", { text: "every parameter (with units)" }), grid) });
    this.names = names;
    this.base = null; // the preset's or the file's keys
    this.grid = grid;
  }

  get edits() { return getJson(`${this.p}vedit`, {}); }

  uploaded(data) {
    set(`${this.p}vfile`, data.vehicle);
    set(`${this.p}vehicle`, "upload", this.fallback);
    set(`${this.p}vedit`, null);
  }

  async load() {
    const name = this.name;
    this.select.value = name;
    showError(this.error, null);
    if (name === "upload") this.base = getJson(`${this.p}vfile`, null);
    else this.base = (await api(`/presets/vehicles/${encodeURIComponent(name)}`)).vehicle;
    this.draw();
  }

  draw() {
    const base = this.base || {};
    const edits = this.edits;
    this.about.textContent = `${base.name || ""}: ${base.description || ""}`;
    this.grid.replaceChildren();
    for (const [k, v] of Object.entries(base)) {
      if (LONG.has(k)) continue;
      const shown = k in edits ? asText(edits[k]) : asText(v);
      const nested = typeof v === "object" && v !== null;
      const input = nested
        ? el("textarea", { id: `${this.p}v-${k}`, rows: 2 })
        : el("input", { id: `${this.p}v-${k}`, type: "text" });
      input.value = shown;
      if (k in edits) input.classList.add("edited");
      input.addEventListener("change", () => this.edit(k, input, v));
      this.grid.append(el("label", { class: "key", text: k }), input);
    }
  }

  edit(key, input, original) {
    const edits = this.edits;
    try {
      edits[key] = fromText(input.value, original);
    } catch (e) { showError(this.error, `${key}: ${e.message}`); return; }
    showError(this.error, null);
    input.classList.add("edited");
    set(`${this.p}vedit`, edits);
    this.onchange();
  }

  spec() {
    // The request's vehicle: a preset's name, or the keys with the edits.
    const edits = this.edits;
    if (this.name !== "upload" && Object.keys(edits).length === 0) return this.name;
    return { ...this.base, ...edits };
  }
}

const TABLES = {
  stops: ["name", "position", "dwell"],
  grades: ["from", "grade"],
  limits: ["from", "speed"],
  curves: ["from", "radius"],
};

export class RouteEditor extends PresetEditor {
  constructor(prefix, names, fallback, onchange) {
    const tables = el("div", { class: "route-tables" });
    super({ prefix, kind: "route", legend: "Route", names, fallback, onchange, choice: "uploaded or edited…",
      accept: ".toml,.csv", label: "upload TOML/CSV ", cleared: ["rtable"],
      details: el("details", {}, el("summary", { text: "stops, dwell, grades, limits" }), tables) });
    this.keys = null;
    this.tables = tables;
  }

  shownWhileUploading() { return getJson(`${this.p}rtable`) ? "upload" : this.name; }

  uploaded(data) { set(`${this.p}rtable`, data.route); }

  async load() {
    showError(this.error, null);
    const table = getJson(`${this.p}rtable`, null);
    this.select.value = table ? "upload" : this.name;
    this.keys = table || (await api(`/presets/routes/${encodeURIComponent(this.name)}`)).route;
    this.draw();
  }

  draw() {
    const k = this.keys;
    this.about.textContent = `${k.name}: ${k.length}, ${k.stops.length} stops. ${k.description || ""}`;
    this.tables.replaceChildren();
    for (const [name, cols] of Object.entries(TABLES)) {
      if (name === "curves" && !k.curves) continue;
      const rows = k[name] || [];
      const body = el("tbody", {}, rows.map((row, i) => el("tr", {},
        cols.map((c) => {
          const input = el("input", { type: "text", id: `${this.p}r-${name}-${i}-${c}`, value: pretty(row[c] ?? "") });
          input.addEventListener("change", () => { row[c] = input.value; this.save(); });
          return el("td", {}, input);
        }),
        el("td", {}, el("button", { type: "button", class: "small", title: "remove the row", text: "×",
          onclick: () => { rows.splice(i, 1); this.save(); this.draw(); } })))));
      const add = el("button", { type: "button", class: "small", text: `+ ${name.slice(0, -1)}`,
        onclick: () => { rows.push(Object.fromEntries(cols.map((c) => [c, ""]))); k[name] = rows; this.draw(); } });
      this.tables.append(el("div", { class: "route-table" }, el("h4", { text: name }),
        el("table", {}, el("thead", {}, el("tr", {}, cols.map((c) => el("th", { text: c })), el("th"))), body), add));
    }
  }

  save() {
    set(`${this.p}rtable`, this.keys);
    this.select.value = "upload";
    this.onchange();
  }

  spec() {
    const table = getJson(`${this.p}rtable`, null);
    if (!table) return this.name;
    const out = { ...table };
    for (const t of Object.keys(TABLES)) if (out[t]) out[t] = out[t].filter((r) => Object.values(r).some((v) => v !== ""));
    return out;
  }
}
