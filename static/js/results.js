// Reading a posture result (issue 4 item 3) into tables for people.

import { h, fmt, humanKey } from "./dom.js";

export const ANGLES = [
  ["knee_flexion", "Knee flexion", "flexion +"],
  ["hip_flexion", "Hip flexion", "flexion +"],
  ["ankle_dorsiflexion", "Ankle dorsiflexion", "dorsiflexion +"],
  ["shank_to_vertical", "Shank to vertical", "forward lean +"],
];
export const TRUNK_ANGLES = [
  ["pelvic_tilt", "Pelvic tilt", "anterior +"],
  ["pelvic_obliquity", "Pelvic obliquity", ""],
  ["trunk_inclination", "Trunk inclination", "forward +"],
];

// The 15 leg groups of Table 2.1 (key without side suffix) and their names.
export const LEG_GROUPS = [
  ["1_dorsiflexors", "Dorsiflexors"],
  ["2_gastrocnemius", "Gastrocnemius"],
  ["3_other_plantarflexors", "Other plantarflexors (soleus, ...)"],
  ["4_hamstrings_biart", "Hamstrings"],
  ["5_glut_max23", "Gluteus maximus 2, 3"],
  ["6_rect_fem", "Rectus femoris"],
  ["7_vasti", "Vasti"],
  ["8_adductors", "Adductors"],
  ["9_gmed1_gmin1_sar_tfl", "Gluteus med./min. 1, sartorius, TFL"],
  ["10_add_mag", "Adductor magnus"],
  ["11_gmed3_gmax1_gmin3", "Gluteus med. 3, max. 1, min. 3"],
  ["12_gmed2_gmin2_peri", "Gluteus med./min. 2, piriformis"],
  ["13_quadfem_gem", "Quadratus femoris, gemelli"],
  ["14_bifemsh", "Biceps femoris short head"],
  ["15_iliopsoas", "Iliopsoas"],
];

export const STATUS_TEXT = {
  queued: "Waiting to start",
  running: "Running",
  succeeded: "Finished",
  failed: "Failed",
  infeasible: "No possible posture",
  cancelled: "Cancelled",
  waiting: "Waiting for neighbour",
  partial: "Finished, some points without result",
  optimal: "Optimal",
  acceptable: "Acceptable",
};

export function statusText(s) {
  return STATUS_TEXT[s] || (s ? humanKey(s) : "");
}

/** Rows [label, right, left] or [label, value] of the clinical angles. */
export function angleRows(result) {
  const a = (result && result.clinical_angles_deg) || {};
  const rows = [];
  const used = new Set();
  for (const [key, label, sign] of ANGLES) {
    if (a[key + "_r"] !== undefined || a[key + "_l"] !== undefined) {
      rows.push({ key, label, sign, right: a[key + "_r"], left: a[key + "_l"] });
      used.add(key + "_r");
      used.add(key + "_l");
    }
  }
  for (const [key, label, sign] of TRUNK_ANGLES) {
    if (a[key] !== undefined) {
      rows.push({ key, label, sign, value: a[key] });
      used.add(key);
    }
  }
  for (const [key, v] of Object.entries(a)) {
    if (!used.has(key)) rows.push({ key, label: humanKey(key), sign: "", value: v });
  }
  return rows;
}

/** Activation rows {label, right, left} in Table 2.1 order, then any other groups. */
export function activationRows(result) {
  const acts = (result && result.activations) || {};
  const rows = [];
  const used = new Set();
  for (const [key, label] of LEG_GROUPS) {
    const r = acts[key + "_r"];
    const l = acts[key + "_l"];
    if (r !== undefined || l !== undefined) rows.push({ label, right: r, left: l });
    used.add(key + "_r");
    used.add(key + "_l");
  }
  const rest = Object.keys(acts).filter((k) => !used.has(k)).sort();
  const pairs = new Map();
  for (const k of rest) {
    let m = k.match(/^(.*?)(?:_(r|l)|_(right|left))$/);
    let base = m ? m[1] : k;
    let side = m ? (m[2] || m[3]).charAt(0) : null;
    const mid = k.match(/^(.*?)_(right|left)_(.*)$/);
    if (!m && mid) {
      base = `${mid[1]}_${mid[3]}`;
      side = mid[2].charAt(0);
    }
    if (!pairs.has(base)) pairs.set(base, { label: humanKey(base), right: undefined, left: undefined, value: undefined });
    const row = pairs.get(base);
    if (side === "r") row.right = acts[k];
    else if (side === "l") row.left = acts[k];
    else row.value = acts[k];
  }
  for (const row of pairs.values()) {
    if (row.value !== undefined && row.right === undefined && row.left === undefined) {
      row.right = row.value;
      row.midline = true;
    }
    rows.push(row);
  }
  return rows;
}

/**
 * Joint moments by source: accepts `{coordinate: {muscle, passive, orthosis}}` or
 * `{muscle: {coordinate: v}, passive: {...}, ...}` under any key starting with `joint_moments`.
 * Returns {unit, sources, rows: [{label, values: {source: v}}]}.
 */
export function momentRows(result) {
  if (!result) return null;
  const key = Object.keys(result).find((k) => k.startsWith("joint_moments"));
  if (!key || typeof result[key] !== "object" || result[key] === null) return null;
  const m = result[key];
  const unit = key.endsWith("_nm") ? "N m" : "N m";
  const SOURCES = ["muscle", "passive", "orthosis", "total"];
  const outer = Object.keys(m);
  const bySource = outer.length > 0 && outer.every((k) => SOURCES.includes(k) || k === "net");
  const table = new Map();
  const sources = new Set();
  if (bySource) {
    for (const [src, coords] of Object.entries(m)) {
      if (!coords || typeof coords !== "object") continue;
      sources.add(src);
      for (const [c, v] of Object.entries(coords)) {
        if (!table.has(c)) table.set(c, {});
        table.get(c)[src] = v;
      }
    }
  } else {
    for (const [c, srcs] of Object.entries(m)) {
      if (typeof srcs === "number") {
        sources.add("total");
        table.set(c, { total: srcs });
        continue;
      }
      if (!srcs || typeof srcs !== "object") continue;
      for (const [src, v] of Object.entries(srcs)) {
        if (typeof v === "number") {
          sources.add(src);
          if (!table.has(c)) table.set(c, {});
          table.get(c)[src] = v;
        }
      }
    }
  }
  const order = [...sources].sort((a, b) => SOURCES.indexOf(a) - SOURCES.indexOf(b));
  const JOINTS = ["lumbar", "hip", "knee", "ankle", "subtalar", "mtp"];
  const rank = (c) => {
    const j = JOINTS.findIndex((x) => c.startsWith(x));
    return (j < 0 ? 99 : j) * 10 + (c.endsWith("_r") ? 0 : c.endsWith("_l") ? 1 : 0);
  };
  const entries = [...table.entries()].sort((a, b) => rank(a[0]) - rank(b[0]) || a[0].localeCompare(b[0]));
  return {
    unit,
    sources: order,
    rows: entries.map(([c, values]) => ({ key: c, label: humanKey(c), values })),
  };
}

export function sum(values) {
  let s = 0;
  let n = 0;
  for (const v of values) if (typeof v === "number") { s += v; n++; }
  return n ? s : null;
}

export function totalActivation(result) {
  return sum(Object.values((result && result.activations) || {}));
}

/** A bar for an activation 0..1, with the number. */
export function activationCell(v) {
  if (typeof v !== "number") return h("td", { class: "num" }, "\u2013");
  const pct = Math.max(0, Math.min(1, v)) * 100;
  return h(
    "td",
    { class: "act" },
    h("span", { class: "barval" }, fmt(v * 100, 0) + " %"),
    h("span", { class: "track", "aria-hidden": "true" }, h("span", { class: "bar", style: `width:${pct.toFixed(1)}%` })),
  );
}

/** Flattens an input to {path: value} for comparison. */
export function flatten(obj, prefix = "", out = {}) {
  for (const [k, v] of Object.entries(obj || {})) {
    const p = prefix ? `${prefix}.${k}` : k;
    if (v && typeof v === "object" && !Array.isArray(v)) flatten(v, p, out);
    else out[p] = v;
  }
  return out;
}
