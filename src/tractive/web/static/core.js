// The page's shared pieces: API calls, the state in the URL, forms built from the API's schema,
// plots, number cells and downloads. The page computes no physics: every number shown comes
// from /api/v1 (the quantities typed here are sent as text with their unit and parsed there).

export const API = "/api/v1";

export class ApiError extends Error {}

// ---- the API --------------------------------------------------------------------------------
function message(status, data) {
  const d = data && data.detail;
  if (Array.isArray(d)) {
    // the library's messages start with their field already ("dt: must be ..."): not twice
    return d.map((e) => {
      const where = (e.loc || []).filter((x) => x !== "body").join(".");
      const last = String((e.loc || []).at(-1) ?? "");
      return !where || String(e.msg).startsWith(`${last}:`) || String(e.msg).includes(`${where}:`) ? e.msg : `${where}: ${e.msg}`;
    }).join("; ");
  }
  return typeof d === "string" ? d : `HTTP ${status}`;
}

export async function api(path, body, method, signal) {
  // signal: an AbortController's, to cancel a request that a newer one makes stale.
  const init = { method: method || (body === undefined ? "GET" : "POST"), headers: {}, signal };
  if (body !== undefined) {
    init.headers["Content-Type"] = "application/json";
    init.body = JSON.stringify(body);
  }
  const key = init.method === "POST" ? path.split("?")[0] : null;
  const gen = key && warningsSent(key);
  let data = null;
  try {
    const r = await fetch(API + path, init);
    data = await r.json().catch(() => null);
    if (!r.ok) throw new ApiError(message(r.status, data));
    return data;
  } finally {
    if (key) warningsAnswered(key, gen, data && data.warnings);
  }
}

// The API's warnings (plausibility, rounded inputs) shown above the tabs, as the command line
// prints them. Per endpoint, the requests sent while another is out (settings A and B of a
// comparison) are one generation, whose answers' warnings add up; a request sent when none
// is out starts the next generation, which replaces them when its answers come.
const warned = new Map(); // endpoint -> { gen, out, lines, shown }
function warningsSent(key) {
  const w = warned.get(key) || { gen: 0, out: 0, lines: new Set(), shown: [] };
  warned.set(key, w);
  if (w.out === 0) {
    w.gen += 1;
    w.lines = new Set();
  }
  w.out += 1;
  return w.gen;
}
function warningsAnswered(key, gen, lines) {
  const w = warned.get(key);
  w.out -= 1;
  if (gen !== w.gen) return;
  for (const line of lines || []) w.lines.add(line);
  if (w.out === 0) w.shown = [...w.lines]; // the generation is complete
  const box = document.getElementById("page-warnings");
  if (!box) return;
  const all = [...new Set([...warned.values()].flatMap((x) => (x.out === 0 ? x.shown : [...x.shown, ...x.lines])))];
  box.textContent = all.map((line) => `warning: ${line}`).join("\n");
  box.hidden = all.length === 0;
}

let schemas = null;
export async function schema(name) {
  // A request body's fields (the API's OpenAPI schema): defaults, descriptions with units.
  if (!schemas) schemas = (await api("/openapi.json")).components.schemas;
  return schemas[name].properties;
}

export function describe(prop) {
  // Label and unit of a field from its description ("Red time TR [s]: a quantity ...").
  const text = prop.description || prop.title || "";
  const short = (t) => t.split(", in [")[0].split(" (")[0];
  if (prop.enum) return { label: prop.title, unit: "" };
  const m = text.match(/^(.*) \[([^\]]+)\]: a (quantity|list)/);
  if (m) return { label: short(m[1]), unit: m[2] };
  return { label: short(text.split(", an integer")[0]) || prop.title, unit: "" };
}

// ---- the state in the URL (its hash): a link reproduces a study -----------------------------
export const state = new URLSearchParams(location.hash.slice(1));

export function get(key, fallback = "") {
  return state.has(key) ? state.get(key) : fallback;
}

export function getJson(key, fallback = null) {
  if (!state.has(key)) return fallback;
  try {
    return JSON.parse(state.get(key));
  } catch {
    return fallback;
  }
}

export function set(key, value, fallback = "") {
  if (value === null || value === undefined || value === "" || value === fallback) state.delete(key);
  else state.set(key, typeof value === "string" ? value : JSON.stringify(value));
  history.replaceState(null, "", "#" + state.toString());
}

// ---- DOM helpers ----------------------------------------------------------------------------
export function el(tag, attrs = {}, ...children) {
  const e = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs)) {
    if (k === "class") e.className = v;
    else if (k === "text") e.textContent = v;
    else if (k.startsWith("on")) e.addEventListener(k.slice(2), v);
    else if (v !== undefined && v !== null && v !== false) e.setAttribute(k, v === true ? "" : v);
  }
  for (const c of children.flat()) if (c !== null && c !== undefined) e.append(c);
  return e;
}

export function fmt(x, digits = 4) {
  if (x === null || x === undefined) return "–";
  if (typeof x === "boolean") return x ? "yes" : "no";
  if (typeof x !== "number") return String(x);
  if (x === 0) return "0";
  const a = Math.abs(x);
  if (a >= 1e6 || a < 1e-3) return x.toExponential(digits - 1);
  return x.toLocaleString("en-US", { maximumSignificantDigits: digits, useGrouping: a >= 1e4 });
}

export function valueCell(id, value, digits = 4) {
  // A number as shown, with the API's exact value in data-value (the browser tests compare it).
  const c = el("td", { id, class: "num", text: fmt(value, digits) });
  c.dataset.value = value === null || value === undefined ? "" : String(value);
  return c;
}

export function table(columns, rows, attrs = {}) {
  // columns: [[key, heading, digits?]], rows: objects
  return el("table", attrs,
    el("thead", {}, el("tr", {}, columns.map(([, h]) => el("th", { text: h })))),
    el("tbody", {}, rows.map((r) => el("tr", {}, columns.map(([k, , d]) => {
      const v = r[k];
      const c = el("td", { class: typeof v === "number" ? "num" : "", text: fmt(v, d || 4) });
      c.dataset.value = v === null || v === undefined ? "" : String(v);
      return c;
    })))));
}

export function showError(box, err) {
  box.textContent = err ? String(err.message || err) : "";
  box.hidden = !err;
}

export async function busy(root, box, work) {
  // Run work() with the tab marked busy; an error is shown in box, and the results of the
  // run before are marked stale (dimmed: they are not those of the inputs shown any more).
  showError(box, null);
  root.classList.add("busy");
  try {
    await work();
    root.classList.remove("stale");
  } catch (e) {
    showError(box, e);
    root.classList.add("stale");
  } finally {
    root.classList.remove("busy");
  }
}

// ---- forms from a request schema --------------------------------------------------------------
export function field(key, prop, value, onchange, extra = {}) {
  // One input for a body field: a select for an enum, a checkbox for a boolean, else text (a
  // quantity with its unit, e.g. "0.1 s"; a bare number is in the unit shown).
  const { label, unit } = describe(prop);
  let input;
  if (prop.enum) {
    input = el("select", { id: key }, prop.enum.map((o) => el("option", { value: o, text: o })));
    input.value = value;
  } else if (prop.type === "boolean") {
    input = el("input", { id: key, type: "checkbox" });
    input.checked = value === true || value === "true";
  } else {
    input = el("input", { id: key, type: "text", value: value ?? "", placeholder: extra.placeholder || "" });
  }
  input.addEventListener("change", () => onchange(prop.type === "boolean" ? input.checked : input.value));
  return el("label", { class: "field", title: prop.description || "" },
    el("span", { class: "name", text: label }), input, el("span", { class: "unit", text: unit ? `[${unit}]` : "" }));
}

export function bodyValue(prop, text) {
  // The value a field sends: integers as numbers, empty optional fields left out.
  if (text === "" || text === null || text === undefined) return undefined;
  if (prop.type === "integer") return Number(text);
  if (prop.type === "boolean") return text === true || text === "true";
  return text;
}

// ---- plots --------------------------------------------------------------------------------
const CONFIG = { responsive: true, displaylogo: false, modeBarButtonsToRemove: ["sendDataToCloud"] };

export function plot(div, traces, layout) {
  // Draw (or redraw) a plot; data-redraws counts the draws (the browser tests read it).
  const base = {
    margin: { l: 70, r: 20, t: 50, b: 55 },
    font: { family: "system-ui, sans-serif", size: 12 },
    legend: { orientation: "h", y: -0.22 },
    hovermode: "closest",
    modebar: { orientation: "v" },
  };
  return Plotly.react(div, traces, { ...base, ...layout }, CONFIG).then(() => {
    div.dataset.redraws = String(Number(div.dataset.redraws || 0) + 1);
  });
}

export function axis(title, extra = {}) {
  return { title: { text: title }, zeroline: false, automargin: true, ...extra };
}

// ---- downloads ------------------------------------------------------------------------------
export function save(blob, name) {
  const a = el("a", { href: URL.createObjectURL(blob), download: name });
  document.body.append(a);
  a.click();
  setTimeout(() => { URL.revokeObjectURL(a.href); a.remove(); }, 1000);
}

async function fetchFile(path, body, name) {
  const r = await fetch(API + path, body === undefined ? {} : {
    method: "POST", headers: { "Content-Type": "application/json" }, body: JSON.stringify(body),
  });
  if (!r.ok) throw new ApiError(message(r.status, await r.json().catch(() => null)));
  save(await r.blob(), name);
}

export function downloads(what) {
  // Buttons: CSV, Parquet, JSON (what.file(format) -> [path, body] of an API download, or
  // what.table() -> {column: values} sent through /export), and PNG of what.plots.
  const bar = el("div", { class: "downloads", "data-name": what.name }, el("span", { text: `Download ${what.label || what.name}:` }));
  for (const f of ["csv", "parquet", "json"]) {
    bar.append(el("button", {
      type: "button", class: "dl", "data-format": f, text: f.toUpperCase(),
      onclick: async () => {
        try {
          if (what.file) {
            const [path, body] = what.file(f);
            await fetchFile(path, body, `${what.name}.${f}`);
          } else {
            await fetchFile(`/export/${what.name}?format=${f}`, { columns: what.table() }, `${what.name}.${f}`);
          }
        } catch (e) { alert(e.message); }
      },
    }));
  }
  for (const [div, name] of what.plots || []) {
    bar.append(el("button", {
      type: "button", class: "dl", "data-format": "png", text: `PNG ${name}`,
      onclick: () => Plotly.downloadImage(div, { format: "png", filename: `${what.name}-${name}`, width: 1100, height: 600 }),
    }));
  }
  return bar;
}

export function columnsOf(rows) {
  // Records -> {column: values} for /export.
  const cols = {};
  for (const r of rows) for (const k of Object.keys(r)) cols[k] = [];
  for (const r of rows) for (const k of Object.keys(cols)) cols[k].push(r[k] ?? null);
  return cols;
}

export async function readUpload(input, kind) {
  // An uploaded file, checked by the API (POST /files/{kind}): its keys, or an ApiError.
  const file = input.files[0];
  if (!file) return null;
  return api(`/files/${kind}`, { text: await file.text(), filename: file.name });
}

// ---- tabs -----------------------------------------------------------------------------------
export class Tab {
  // A tab of the page: its root element and the presets (GET /api/v1/presets).
  constructor(root, presets) {
    this.root = root;
    this.presets = presets;
  }

  resultParts(id, plots) {
    // The parts of a tab's results: the error line `${id}-error`, the summary `${id}-summary`,
    // the plots {name: extra class} as this.plots[name] (`${id}-${name}`), the downloads bar.
    this.error = el("div", { class: "error", hidden: true, id: `${id}-error` });
    this.summary = el("div", { id: `${id}-summary` });
    this.plots = Object.fromEntries(Object.entries(plots).map(([name, extra]) =>
      [name, el("div", { class: extra ? `plot ${extra}` : "plot", id: `${id}-${name}` })]));
    this.bar = el("div");
  }
}
