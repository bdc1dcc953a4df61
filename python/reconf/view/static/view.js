// The live page: polls /state.json and draws it with DOM calls only.
// Every string from a message goes through textContent (never innerHTML),
// every attribute set is a number or a fixed word.
"use strict";
(function () {
  const POLL_MS = 400;
  const SVGNS = "http://www.w3.org/2000/svg";

  function el(tag, text, cls) {
    const e = document.createElement(tag);
    if (text !== undefined && text !== null) e.textContent = String(text);
    if (cls) e.className = cls;
    return e;
  }
  function svg(tag, attrs, text) {
    const e = document.createElementNS(SVGNS, tag);
    for (const k in attrs) e.setAttribute(k, String(attrs[k]));
    if (text !== undefined) e.textContent = String(text);
    return e;
  }
  function byId(id) { return document.getElementById(id); }
  function clear(e) { while (e.firstChild) e.removeChild(e.firstChild); return e; }
  function fmt(v, digits) {
    if (v === null || v === undefined) return "-";
    if (typeof v !== "number") return String(v);
    if (v !== 0 && (Math.abs(v) < 1e-3 || Math.abs(v) >= 1e6)) return v.toExponential(2);
    return v.toFixed(digits === undefined ? 3 : digits);
  }
  function color(c) {  // configuration index -> a fixed hue (golden angle)
    return c === null || c === undefined || c < 0 ? "#9e9e9e"
      : "hsl(" + ((c * 137.508) % 360).toFixed(0) + ",60%,48%)";
  }
  function configName(sys, c, fallback) {
    if (fallback) return fallback;
    if (c === null || c === undefined) return "?";
    if (c < 0) return "none";
    const n = sys.configurations[c];
    return n ? n : "#" + c;
  }
  function row(table, cells, cls) {
    const tr = el("tr", null, cls);
    for (const c of cells) {
      const td = el("td", c[0], c[1]);
      tr.appendChild(td);
    }
    table.appendChild(tr);
  }
  function header(table, names) {
    const tr = el("tr");
    for (const n of names) tr.appendChild(el("th", n[0], n[1]));
    table.appendChild(tr);
  }

  function drawTimeline(s) {
    const box = clear(byId("timeline"));
    const rows = s.timeline;
    const sys = s.system;
    const n = rows.length;
    box.dataset.steps = String(n);
    box.dataset.applied = String(rows.filter(r => r.kind === "applied").length);
    if (n === 0) { box.appendChild(el("p", "no mission heard yet")); return; }
    const W = 1200, left = 104, colW = (W - left - 6) / n;
    const hDemand = 60, hConf = 34, hRisk = 54, top = 8;
    const yConf = top + hDemand + 10, yRisk = yConf + hConf + 10, yStep = yRisk + hRisk + 14;
    const H = yStep + 8;
    const g = svg("svg", { viewBox: "0 0 " + W + " " + H, width: "100%", role: "img" });
    const maxSpeed = Math.max(1e-9, ...rows.map(r => (r.speed || 0) + (r.sd || 0)));
    const topRisk = Math.max(0, ...rows.map(r => r.risk || 0));
    const maxRisk = Math.max(1e-12, topRisk);
    g.appendChild(svg("text", { x: 0, y: top + 14 }, "demand (m/s)"));
    g.appendChild(svg("text", { x: 0, y: top + 28, class: "axis" }, "max " + fmt(maxSpeed, 2)));
    g.appendChild(svg("text", { x: 0, y: yConf + 21 }, "configuration"));
    g.appendChild(svg("text", { x: 0, y: yRisk + 14 }, "predicted risk"));
    g.appendChild(svg("text", { x: 0, y: yRisk + 28, class: "axis" }, topRisk > 0 ? "max " + fmt(topRisk, 4) : "all 0"));
    g.appendChild(svg("text", { x: 0, y: yStep }, "step"));
    const current = s.decision ? s.decision.step : -1;
    rows.forEach((r, i) => {
      const x = left + i * colW;
      if (r.speed !== null) {
        const h = hDemand * r.speed / maxSpeed;
        g.appendChild(svg("rect", { x: x + 2, y: top + hDemand - h, width: colW - 4, height: h,
                                    fill: "#8fb3d9" }));
        if (r.sd) {
          const hs = hDemand * (r.speed + r.sd) / maxSpeed;
          g.appendChild(svg("line", { x1: x + colW / 2, x2: x + colW / 2, y1: top + hDemand - hs,
                                      y2: top + hDemand - h, stroke: "#2f5f8f" }));
        }
      }
      const planned = r.kind === "planned";
      const known = r.kind !== "unknown";
      const cell = svg("rect", { x: x + 1, y: yConf, width: colW - 2, height: hConf, rx: 3,
        fill: known ? color(r.configuration) : "#eeeeee",
        "fill-opacity": planned ? 0.35 : 1,
        stroke: planned ? "#555" : (i === current ? "#000" : "none"),
        "stroke-width": i === current ? 2.5 : 1,
        "stroke-dasharray": planned ? "4 3" : "none" });
      cell.appendChild(svg("title", {}, "step " + r.step + ": " + r.kind + " " +
        (known ? configName(sys, r.configuration, r.name) : "") +
        (r.risk !== null ? ", risk " + fmt(r.risk, 5) : "")));
      g.appendChild(cell);
      if (known && colW >= 30) {
        // the name when it fits the cell (10 px type, about 6.5 px a
        // character; 8 px type for a longer one), else the index
        const label = configName(sys, r.configuration, r.name);
        const fits = label.length * 6.5 <= colW - 4, small = label.length * 5.3 <= colW - 4;
        g.appendChild(svg("text", { x: x + colW / 2, y: yConf + 21, "text-anchor": "middle",
                                    class: fits ? "cell" : "cell small" },
                          fits || small ? label : "#" + r.configuration));
      }
      const hr = r.risk !== null && r.risk > 0 ? Math.max(1, (hRisk - 12) * r.risk / maxRisk) : 0;
      if (hr > 0) {
        g.appendChild(svg("rect", { x: x + 4, y: yRisk + hRisk - hr, width: colW - 8, height: hr,
                                    fill: "#d9534f", "fill-opacity": planned ? 0.4 : 0.9 }));
      }
      if (r.risk !== null && colW >= 44) {  // the value above its bar
        g.appendChild(svg("text", { x: x + colW / 2, y: yRisk + hRisk - hr - 3,
                                    "text-anchor": "middle", class: "axis" }, fmt(r.risk, 4)));
      }
      g.appendChild(svg("text", { x: x + colW / 2, y: yStep, "text-anchor": "middle",
                                  class: i === current ? "" : "axis" }, r.step));
    });
    box.appendChild(g);
    const legend = clear(byId("legend"));
    const seen = new Map();
    rows.forEach(r => { if (r.kind !== "unknown") seen.set(r.configuration,
                                                           configName(sys, r.configuration, r.name)); });
    for (const [c, name] of [...seen.entries()].sort((a, b) => a[0] - b[0])) {
      const item = el("span");
      const sw = el("span", null, "swatch");
      sw.style.background = color(c);
      item.appendChild(sw);
      item.appendChild(document.createTextNode(name));
      legend.appendChild(item);
    }
  }

  function why(d, sys) {
    if (d.status_code !== 0) return "Fallback (status " + d.status_code + "): " + d.status_text;
    const alts = d.alternatives;
    if (!alts.length) return "The step allows one configuration only.";
    const chosen = alts.find(a => a.configuration === d.configuration);
    const others = alts.filter(a => a !== chosen && a.success !== null)
      .sort((a, b) => (b.success - a.success) || ((a.risk || 0) - (b.risk || 0)));
    let text = configName(sys, d.configuration, d.configuration_name) + " was chosen";
    if (chosen && chosen.success !== null) {
      text += ": it finishes the mission with probability " + fmt(chosen.success, 4) +
        " (summed risk " + fmt(chosen.risk, 4) + ")";
    }
    if (others.length) {
      const b = others[0];
      text += "; the best other, " + configName(sys, b.configuration) + ", " +
        fmt(b.success, 4) + " (risk " + fmt(b.risk, 4) + ")";
      if (chosen && chosen.success !== null && Math.abs(b.success - chosen.success) < 1e-12) {
        text += ": as likely to finish, and the search's value decided";
      }
    }
    return text + ". Objective: the best probability of no shortfall first.";
  }

  function drawDecision(s) {
    const d = s.decision, sys = s.system;
    const alts = clear(byId("alternatives"));
    const facts = clear(byId("decision-facts"));
    if (!d) { byId("step").textContent = "-"; byId("configuration").textContent = "-";
              byId("why").textContent = "no decision heard yet"; return; }
    byId("step").textContent = String(d.step);
    byId("configuration").textContent = d.configuration_name;
    facts.textContent = "estimate " + d.sequence + ", predicted step risk " +
      fmt(d.predicted_risk, 5) + ", " + d.iterations + " iterations in " +
      fmt(d.decision_s, 3) + " s" + (d.status_code ? ", status " + d.status_code : "");
    byId("why").textContent = why(d, sys);
    if (!d.alternatives.length) return;
    header(alts, [["configuration"], ["visits", "num"], ["value", "num"], ["summed risk", "num"],
                  ["success", "num"], ["exact"]]);
    for (const a of d.alternatives) {
      row(alts, [[configName(sys, a.configuration) + (a.configuration === d.configuration ? "  ◀ chosen" : "")],
                 [a.visits, "num"], [fmt(a.value, 4), "num"], [fmt(a.risk, 4), "num"],
                 [fmt(a.success, 4), "num"], [a.exact ? "yes" : "no"]],
          a.configuration === d.configuration ? "chosen" : "");
    }
  }

  function drawHealth(s) {
    const st = byId("health-state");
    const age = s.heartbeat_age_s;
    if (s.no_heartbeat) {
      st.textContent = "no heartbeat" + (age === null ? " (none heard yet)"
        : " for " + age.toFixed(1) + " s: reconfd is not running or not reachable");
      st.className = "big bad";
    } else {
      st.textContent = "alive: heartbeat " + age.toFixed(1) + " s ago";
      st.className = "big ok";
    }
    st.dataset.state = s.no_heartbeat ? "no-heartbeat" : "alive";
    const h = clear(byId("health")), c = clear(byId("counters"));
    const x = s.status;
    if (!x) { byId("last-error").textContent = "-"; return; }
    const rows = [
      ["instance", x.instance], ["mission", (x.mission_known ? x.mission_id : "(none known)")],
      ["accepted / rejected", x.accepted + " / " + x.rejected],
      ["estimates received", x.health_received],
      ["decisions (planned, fallbacks)", x.decisions + " (" + x.planned + ", " + x.fallbacks + ")"],
      ["decision latency, last / max", fmt(x.last_latency_ms, 1) + " / " + fmt(x.max_latency_ms, 1) + " ms"],
      ["deadline overruns", x.deadline_overruns],
      ["queued / planning", x.queued + " / " + (x.planning ? "yes" : "no")],
    ];
    for (const r of rows) row(h, [[r[0]], [r[1], "num"]]);
    header(c, [["rejected, per reason"], ["count", "num"]]);
    for (const k in x.counters) {
      row(c, [[k.replace(/^rejected_/, "").replace(/_/g, " ")],
              [x.counters[k], x.counters[k] ? "num nonzero" : "num"]]);
    }
    byId("last-error").textContent = x.last_error ? x.last_error : "none";
  }

  function drawUnits(s) {
    const box = clear(byId("units"));
    const sys = s.system;
    const steps = Object.keys(s.quartiles).map(Number).sort((a, b) => a - b);
    if (!steps.length) { box.appendChild(el("p", "no health estimate heard yet")); return; }
    const dims = s.quartiles[String(steps[steps.length - 1])].length;
    const total = Math.max(s.mission ? s.mission.total_steps : 0, steps[steps.length - 1] + 1);
    for (let d = 0; d < dims; d++) {
      const label = sys.state_labels[d] || "state " + (d + 1);
      const wr = sys.wear_ranges[d];
      const pts = steps.map(k => [k, s.quartiles[String(k)][d]]).filter(p => p[1] && p[1][1] !== null);
      const div = el("div", null, "unit");
      div.appendChild(el("div", label, "name"));
      const W = 300, H = 120, l = 34, r = 8, t = 8, b = 18;
      const g = svg("svg", { viewBox: "0 0 " + W + " " + H, width: W, height: H });
      let lo, hi, y;
      if (wr) {  // wear fraction: 0 new, 1 the failure level
        lo = 0; hi = 1.1;
        y = v => (v - wr[0]) / (wr[1] - wr[0]);
      } else {
        const vals = pts.flatMap(p => [p[1][0], p[1][2]]).filter(v => v !== null);
        lo = vals.length ? Math.min(...vals) : 0;
        hi = vals.length ? Math.max(...vals) : 1;
        if (hi <= lo) hi = lo + 1;
        y = v => v;
      }
      const X = k => l + (W - l - r) * (k + 0.5) / total;
      const Y = v => t + (H - t - b) * (1 - (Math.min(Math.max(y(v), lo), hi) - lo) / (hi - lo));
      g.appendChild(svg("line", { x1: l, x2: W - r, y1: H - b, y2: H - b, stroke: "#d2d2d7" }));
      if (wr) {
        const yf = t + (H - t - b) * (1 - (1 - lo) / (hi - lo));
        g.appendChild(svg("line", { x1: l, x2: W - r, y1: yf, y2: yf, stroke: "#b3261e",
                                    "stroke-dasharray": "5 3" }));
        g.appendChild(svg("text", { x: 2, y: yf + 4, class: "axis" }, "fails"));
        g.appendChild(svg("text", { x: 2, y: H - b + 4, class: "axis" }, "new"));
      } else {
        g.appendChild(svg("text", { x: 2, y: t + 8, class: "axis" }, fmt(hi, 2)));
        g.appendChild(svg("text", { x: 2, y: H - b, class: "axis" }, fmt(lo, 2)));
      }
      if (pts.length) {
        const upper = pts.map(p => X(p[0]).toFixed(1) + "," + Y(p[1][2]).toFixed(1));
        const lower = pts.slice().reverse().map(p => X(p[0]).toFixed(1) + "," + Y(p[1][0]).toFixed(1));
        g.appendChild(svg("polygon", { points: upper.concat(lower).join(" "), fill: "#e8a33d",
                                       "fill-opacity": 0.35, stroke: "#e8a33d" }));
        g.appendChild(svg("polyline", { points: pts.map(p => X(p[0]).toFixed(1) + "," +
          Y(p[1][1]).toFixed(1)).join(" "), fill: "none", stroke: "#8a4b00", "stroke-width": 2 }));
      }
      g.appendChild(svg("text", { x: l, y: H - 4, class: "axis" }, "step 0"));
      g.appendChild(svg("text", { x: W - r, y: H - 4, class: "axis", "text-anchor": "end" },
                        "step " + (total - 1)));
      div.appendChild(g);
      const q = pts.length ? pts[pts.length - 1][1] : null;
      let note = q ? "median " + fmt(q[1], 4) + " (q25 " + fmt(q[0], 4) + ", q75 " + fmt(q[2], 4) + ")" : "";
      if (q && wr) note += "; fails at " + fmt(wr[1], 4) + ": " +
        (100 * Math.max(0, y(q[1]))).toFixed(1) + "% worn";
      if (!wr) note += "; failure level: not a wear measure, or unknown without the scenario";
      div.appendChild(el("div", note, "note"));
      box.appendChild(div);
    }
  }

  function draw(s) {
    byId("mission-id").textContent = s.mission ? s.mission.id : "-";
    byId("mission-steps").textContent = s.mission ? "(" + s.mission.total_steps + " steps)" : "";
    const banner = byId("banner");
    if (s.silent) {
      banner.textContent = s.heard_age_s === null ? "nothing heard yet on LCM"
        : "nothing heard for " + s.heard_age_s.toFixed(1) + " s";
      banner.className = "banner bad";
    } else {
      banner.textContent = "live: last message " + s.heard_age_s.toFixed(1) + " s ago";
      banner.className = "banner ok";
    }
    banner.dataset.state = s.silent ? "silent" : "live";
    drawTimeline(s);
    drawDecision(s);
    drawHealth(s);
    drawUnits(s);
    byId("footer").textContent = "names from the " + s.system.source + "; packets: " +
      Object.entries(s.packets).map(e => e[0] + " " + e[1]).join(", ") +
      "; refused by the view: " + s.refused + (s.last_refusal ? " (" + s.last_refusal + ")" : "");
  }

  async function poll() {
    try {
      const r = await fetch("/state.json", { cache: "no-store" });
      if (!r.ok) throw new Error("HTTP " + r.status);
      draw(await r.json());
    } catch (err) {
      const banner = byId("banner");
      banner.textContent = "the view's server does not answer (" + err.message + ")";
      banner.className = "banner bad";
      banner.dataset.state = "unreachable";
    }
    setTimeout(poll, POLL_MS);
  }
  poll();
})();
