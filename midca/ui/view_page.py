"""The run viewer's page: its style and its script, inlined into every page it writes.

The script reads the run's data from `<script type="application/json" id="run-data">`
and draws the page into the body as SVG and HTML.  `#cycle=N` in the address opens
cycle N, `#record=N` record N (its JSON in the side panel), as clicking would.
"""

CSS = r"""
:root { --ink:#1d2330; --soft:#667085; --line:#d0d5dd; --bg:#f7f8fa; --pick:#f59e0b;
        --obj:#7aa2d6; --meta:#a58bd1; --disc:#e5484d; --event:#f2a33a; --action:#2f9e44; }
* { box-sizing: border-box; }
body { margin: 0; font: 14px/1.4 system-ui, sans-serif; color: var(--ink); background: var(--bg); }
header { padding: 12px 20px; background: #fff; border-bottom: 1px solid var(--line); }
header h1 { font-size: 18px; margin: 0 0 4px; }
header p { margin: 2px 0; color: var(--soft); }
.layout { display: grid; grid-template-columns: minmax(0, 1fr) 380px; gap: 16px; padding: 16px 20px; }
section { background: #fff; border: 1px solid var(--line); border-radius: 6px; padding: 10px 14px; margin-bottom: 16px; }
section h2 { font-size: 15px; margin: 0 0 8px; }
aside section { position: sticky; top: 10px; max-height: calc(100vh - 20px); overflow: auto; }
.scroll { overflow-x: auto; }
.goals-scroll { max-height: 320px; overflow: auto; }
svg text { font: 11px system-ui, sans-serif; fill: var(--ink); }
rect.cell { fill: var(--obj); stroke: #fff; stroke-width: 1; cursor: pointer; }
rect.cell.meta { fill: var(--meta); }
rect.cell.flag-event { fill: var(--event); }
rect.cell.flag-discrepancy, rect.cell.flag-anomaly, rect.cell.flag-impasse, rect.cell.flag-failed { fill: var(--disc); }
rect.cell.flag-action { fill: var(--action); }
rect.cell.picked { stroke: var(--ink); stroke-width: 2; }
rect.column { fill: var(--pick); opacity: .25; pointer-events: none; }
rect.block { fill: #e9d8a6; stroke: #8a6d1f; }
rect.table-top { fill: #8a6d1f; }
rect.pic-cell { fill: #eef2f6; stroke: #c5ccd6; }
rect.goal-bar { fill: var(--obj); cursor: pointer; }
rect.goal-bar.meta { fill: var(--meta); }
rect.goal-bar.dropped { fill: #c0c4cc; }
circle.goal-current { fill: var(--ink); pointer-events: none; }
.legend span { display: inline-block; margin-right: 12px; color: var(--soft); }
.legend i { display: inline-block; width: 10px; height: 10px; margin-right: 4px; vertical-align: middle; }
button { font: inherit; padding: 2px 8px; }
pre { background: var(--bg); padding: 8px; border-radius: 4px; overflow: auto; font-size: 12px; margin: 6px 0; }
ul { margin: 4px 0; padding-left: 20px; }
li.discrepancy, li.anomaly, li.meta-action, li.impasse { margin-bottom: 8px; cursor: pointer; }
table { border-collapse: collapse; }
td, th { border-bottom: 1px solid var(--line); padding: 2px 8px; text-align: left; vertical-align: top; }
tr.event { cursor: pointer; }
.muted { color: var(--soft); }
code { font-size: 12px; }
"""

SCRIPT = r"""
"use strict";
(function () {
  const data = JSON.parse(document.getElementById("run-data").textContent);
  const SVG = "http://www.w3.org/2000/svg";
  const byIndex = new Map(data.records.map(r => [r.index, r]));
  const first = data.window.first, last = data.window.last;
  let cycle = first;

  function el(tag, attrs, ...kids) {
    const e = document.createElement(tag);
    for (const [k, v] of Object.entries(attrs || {})) e.setAttribute(k, v);
    for (const k of kids) e.append(k instanceof Node ? k : document.createTextNode(String(k)));
    return e;
  }
  function svg(tag, attrs, text) {
    const e = document.createElementNS(SVG, tag);
    for (const [k, v] of Object.entries(attrs || {})) e.setAttribute(k, v);
    if (text !== undefined) e.textContent = String(text);
    return e;
  }
  function section(id, title, ...kids) { return el("section", {id: id}, el("h2", {}, title), ...kids); }
  function list(items) { return items.length ? items.join(", ") : "none"; }

  // --- the page's frame ---------------------------------------------------------------
  const t = data.total, w = data.window;
  const header = el("header", {},
    el("h1", {}, "midca run: " + data.source),
    el("p", {id: "summary"}, `${t.records} records, cycles ${t.first}-${t.last}` +
      (data.files.length > 1 ? ` (${data.files.length} files of a rotated trace)` : "")),
    el("p", {id: "window"}, w.clipped
      ? `Shown: cycles ${w.first}-${w.last} of ${t.first}-${t.last} (${data.records.length} records); ` +
        "the page holds at most --max-cycles cycles from --first-cycle (midca view --help)."
      : `Shown: every cycle (${w.first}-${w.last}).`),
    el("p", {id: "domain-note"}, data.note));
  const main = el("div", {}), side = el("aside", {});
  document.body.append(header, el("div", {class: "layout"}, main, side));

  // --- the timeline: cycles by phases -------------------------------------------------
  const groups = new Map();                 // "cycle|level|phase" -> [records]
  for (const r of data.records) {
    const k = `${r.cycle}|${r.level}|${r.phase}`;
    if (!groups.has(k)) groups.set(k, []);
    groups.get(k).push(r);
  }
  const present = new Set(data.records.map(r => `${r.level}|${r.phase}`));
  const rows = [];
  for (const level of ["object", "meta"])
    for (const p of data.phases[level]) if (present.has(`${level}|${p}`)) rows.push([level, p]);
  for (const k of present) if (!rows.some(([l, p]) => `${l}|${p}` === k)) rows.push(k.split("|"));

  function flags(r) {
    const o = r.outputs || {}, f = [];
    if (r.level === "object") {
      if (r.phase === "simulate" && (o.events || []).length) f.push("flag-event");
      if (r.phase === "interpret" && o.discrepancy) f.push("flag-discrepancy");
      if (r.phase === "plan" && o.impasse) f.push("flag-impasse");
      if (r.phase === "act" && o.failed) f.push("flag-failed");
    } else {
      if (r.phase === "interpret" && (o.anomalies || []).length) f.push("flag-anomaly");
      if (r.phase === "control" && (o.done || []).length) f.push("flag-action");
    }
    return f;
  }

  const ncycles = last - first + 1;
  const cw = Math.max(6, Math.min(18, Math.floor(700 / ncycles))), ch = 16, left = 130, top = 18;
  const tl = svg("svg", {id: "timeline", width: left + ncycles * cw + 10, height: top + rows.length * ch + 4});
  const column = svg("rect", {class: "column", x: left, y: top, width: cw, height: rows.length * ch});
  rows.forEach(([level, p], i) =>
    tl.append(svg("text", {x: 4, y: top + i * ch + 12}, `${level} ${p}`)));
  const step = Math.max(1, Math.ceil(40 / cw));
  for (let c = first; c <= last; c++)
    if ((c - first) % step === 0) tl.append(svg("text", {x: left + (c - first) * cw, y: 12}, c));
  const cells = new Map();
  rows.forEach(([level, p], i) => {
    for (let c = first; c <= last; c++) {
      const rs = groups.get(`${c}|${level}|${p}`);
      if (!rs) continue;
      const cls = ["cell", level, ...new Set(rs.flatMap(flags))].join(" ");
      const cell = svg("rect", {class: cls, x: left + (c - first) * cw, y: top + i * ch, width: cw,
                                height: ch, "data-cycle": c, "data-records": rs.map(r => r.index).join(" ")});
      cell.append(svg("title", {}, `cycle ${c}, ${level} ${p}: ${rs.length} record(s)`));
      cell.addEventListener("click", () => { location.hash = "record=" + rs[0].index; });
      rs.forEach(r => cells.set(r.index, cell));
      tl.append(cell);
    }
  });
  tl.append(column);
  const legend = el("p", {class: "legend"},
    ...[["var(--obj)", "object level"], ["var(--meta)", "meta level"], ["var(--event)", "world event"],
        ["var(--disc)", "discrepancy, anomaly, impasse or failed action"], ["var(--action)", "meta action"]]
      .map(([c, s]) => el("span", {}, el("i", {style: "background:" + c}), s)));
  main.append(section("timeline-section", "Timeline: cycles by phases (click a record)",
                      el("div", {class: "scroll"}, tl), legend));

  // --- the state ----------------------------------------------------------------------
  const stateBox = el("div", {id: "state"});
  const stateTitle = el("span", {id: "state-cycle"});
  const nav = el("p", {},
    el("button", {id: "prev", type: "button"}, "◀ previous cycle"), " ", stateTitle, " ",
    el("button", {id: "next", type: "button"}, "next cycle ▶"));
  main.append(section("state-section", "The state", nav, stateBox));
  nav.querySelector("#prev").addEventListener("click", () => go(cycle - 1));
  nav.querySelector("#next").addEventListener("click", () => go(cycle + 1));

  function drawStacks(stacks) {
    const bw = 44, bh = 24, gap = 14;
    const sorted = stacks.slice().sort((a, b) => (a[0] < b[0] ? -1 : a[0] > b[0] ? 1 : 0));
    const height = Math.max(1, ...sorted.map(s => s.length));
    const s = svg("svg", {id: "state-svg", class: "stacks", width: Math.max(120, sorted.length * (bw + gap) + gap),
                          height: height * bh + 24});
    sorted.forEach((stack, i) => stack.forEach((name, level) => {
      const x = gap + i * (bw + gap), y = (height - 1 - level) * bh + 4;
      s.append(svg("rect", {class: "block", x: x, y: y, width: bw, height: bh - 2, rx: 3, "data-name": name}));
      s.append(svg("text", {x: x + bw / 2, y: y + bh / 2 + 3, "text-anchor": "middle"}, name));
    }));
    s.append(svg("rect", {class: "table-top", x: 0, y: height * bh + 4, width: s.getAttribute("width"), height: 6}));
    return s;
  }
  function drawPicture(lines) {
    const grid = lines.map(l => l.split(" "));
    const width = grid.length ? grid[0].length : 0;
    if (!grid.length || !grid.every(r => r.length === width && r.every(c => c.length === 1)))
      return el("pre", {id: "state-picture"}, lines.join("\n"));
    const size = 26;
    const s = svg("svg", {id: "state-svg", class: "picture", width: width * size + 2, height: grid.length * size + 2});
    grid.forEach((row, y) => row.forEach((c, x) => {
      s.append(svg("rect", {class: "pic-cell", x: 1 + x * size, y: 1 + y * size, width: size, height: size,
                            "data-char": c}));
      if (c !== ".") s.append(svg("text", {x: 1 + x * size + size / 2, y: 1 + y * size + size / 2 + 4,
                                           "text-anchor": "middle"}, c));
    }));
    return s;
  }
  function drawState() {
    stateTitle.textContent = `cycle ${cycle}, as Perceive saw it`;
    stateBox.replaceChildren();
    const s = data.states[String(cycle)];
    if (!s) { stateBox.append(el("p", {class: "muted"}, "No state for this cycle: " + data.note)); return; }
    if (s.kind === "stacks") stateBox.append(drawStacks(s.stacks));
    else if (s.kind === "picture") stateBox.append(drawPicture(s.lines));
    else stateBox.append(el("ul", {id: "state-atoms", class: "atoms"}, ...s.atoms.map(a => el("li", {}, a))));
    if ((s.rest || []).length) stateBox.append(el("p", {id: "state-rest"}, "also: " + s.rest.join(", ")));
  }

  // --- the goals ----------------------------------------------------------------------
  const lives = data.goals;
  const gh = 18, gleft = 220;
  const gs = svg("svg", {id: "goal-graph", width: gleft + ncycles * cw + 10, height: lives.length * gh + 6});
  const gcolumn = svg("rect", {class: "column", x: gleft, y: 0, width: cw, height: lives.length * gh + 6});
  lives.forEach((g, i) => {
    const a = Math.max(g.from, first), b = Math.min(g.to === null ? last : g.to, last);
    gs.append(svg("text", {x: 4, y: i * gh + 13}, (g.level === "meta" ? "meta: " : "") + g.goal));
    const bar = svg("rect", {class: `goal-bar ${g.level} ${g.end || "pending"}`, x: gleft + (a - first) * cw,
                             y: i * gh + 3, width: (b - a + 1) * cw, height: gh - 6, rx: 3, "data-goal": g.goal});
    bar.append(svg("title", {}, `${g.goal}: formulated in cycle ${g.from} (${g.source}: ${g.reason})` +
                               (g.end ? `, ${g.end} in cycle ${g.to}` : ", still pending at the end")));
    bar.addEventListener("click", () => go(g.from));
    gs.append(bar);
    for (const c of g.current) if (c >= first && c <= last)
      gs.append(svg("circle", {class: "goal-current", cx: gleft + (c - first) * cw + cw / 2, cy: i * gh + gh / 2, r: 2}));
  });
  gs.append(gcolumn);
  const goalsNow = el("ul", {id: "goals-now"});
  main.append(section("goals-section", "Goals: when each was formulated, current (dots), achieved or dropped",
                      el("div", {class: "scroll goals-scroll"}, gs), el("h3", {id: "goals-now-title"}), goalsNow));
  function drawGoals() {
    document.getElementById("goals-now-title").textContent = `Goals in cycle ${cycle}`;
    goalsNow.replaceChildren();
    for (const g of lives) {
      if (g.from > cycle || (g.to !== null && g.to < cycle)) continue;
      const how = g.to === cycle ? g.end : g.current.includes(cycle) ? "current" : "pending";
      goalsNow.append(el("li", {class: "goal " + how}, `${g.level === "meta" ? "meta: " : ""}${g.goal} — ${how}` +
                           ` (formulated in cycle ${g.from}, ${g.source}: ${g.reason})`));
    }
    if (!goalsNow.children.length) goalsNow.append(el("li", {class: "muted"}, "none"));
  }

  // --- discrepancies, events, the meta level -------------------------------------------
  const discs = el("ul", {id: "discrepancies"});
  for (const r of data.records) {
    if (r.level !== "object" || r.phase !== "interpret" || !r.outputs.discrepancy) continue;
    const o = r.outputs, [missing, seen] = o.discrepancy, ex = o.explanation;
    const li = el("li", {class: "discrepancy", "data-record": r.index},
      el("b", {}, `cycle ${r.cycle}: `), `expected ${list(missing)}, saw ${list(seen)}`);
    if (ex) li.append(el("div", {class: "explanation"}, "explained by " +
        list([...ex.hypotheses, ...ex.events.map(([c, e]) => `${e}@${c}`)]) +
        (ex.cycles.length > 1 ? ` (over the discrepancies of cycles ${ex.cycles.join(", ")})` : "")));
    else li.append(el("div", {class: "explanation muted"}, o.explained === false ? "not explained" : "no explanation asked"));
    if ((o.unexplained || []).length) li.append(el("div", {}, "unexplained: " + o.unexplained.map(u => u.join(" ")).join(", ")));
    const tr = data.trees[String(r.cycle)];
    if (tr && tr.same) for (const tree of tr.trees) li.append(el("pre", {class: "tree"}, tree.lines.join("\n")));
    else if (ex) li.append(el("div", {class: "muted"}, tr && tr.note ? "derivation: " + tr.note
        : "derivation tree: not reproduced here (" + (data.domain ? "the explainer found another explanation" : "no domain") + ")"));
    for (const f of o.formulated || []) li.append(el("div", {}, `→ goal ${f.goal.join(", ")} (${f.source}: ${f.reason})`));
    li.addEventListener("click", () => { location.hash = "record=" + r.index; });
    discs.append(li);
  }
  if (!discs.children.length) discs.append(el("li", {class: "muted"}, "none in the cycles shown"));
  main.append(section("discrepancy-section", "Discrepancies, their explanations and derivations", discs));

  const events = el("tbody", {});
  for (const r of data.records)
    if (r.level === "object" && r.phase === "simulate")
      for (const e of r.outputs.events || []) {
        const row = el("tr", {class: "event"}, el("td", {}, r.cycle), el("td", {}, e.event),
                       el("td", {}, list(e.del || [])), el("td", {}, list(e.add || [])));
        row.addEventListener("click", () => { location.hash = "record=" + r.index; });
        events.append(row);
      }
  main.append(section("event-section", "The world's events",
    events.children.length ? el("table", {id: "events"}, el("thead", {}, el("tr", {}, el("th", {}, "cycle"),
      el("th", {}, "event"), el("th", {}, "deleted"), el("th", {}, "added"))), events)
      : el("p", {class: "muted", id: "events"}, "none in the cycles shown")));

  const meta = el("ul", {id: "meta"});
  for (const r of data.records) {
    const o = r.outputs;
    let item = null;
    if (r.level === "meta" && r.phase === "interpret" && (o.anomalies || []).length)
      item = el("li", {class: "anomaly"}, el("b", {}, `cycle ${r.cycle} anomaly: `), list(o.anomalies),
        o.explanation ? ` — explained by ${list(o.explanation)}` : " — not explained",
        (o.goals || []).length ? `; meta goal ${list(o.goals)}` : "");
    else if (r.level === "meta" && r.phase === "plan" && o.plan)
      item = el("li", {class: "meta-plan"}, el("b", {}, `cycle ${r.cycle} meta plan: `), list(o.plan),
        o.goal ? ` for ${list(o.goal)}` : "");
    else if (r.level === "meta" && r.phase === "control" && (o.done || []).length)
      item = el("li", {class: "meta-action"}, el("b", {}, `cycle ${r.cycle} meta action: `), list(o.done));
    else if (r.level === "object" && r.phase === "plan" && o.impasse)
      item = el("li", {class: "impasse"}, el("b", {}, `cycle ${r.cycle} impasse: `), String(o.impasse));
    if (!item) continue;
    item.addEventListener("click", () => { location.hash = "record=" + r.index; });
    meta.append(item);
  }
  if (!meta.children.length) meta.append(el("li", {class: "muted"}, "none in the cycles shown"));
  main.append(section("meta-section", "Meta level: anomalies, plans and actions (and the object level's impasses)", meta));

  // --- a record's JSON ------------------------------------------------------------------
  const recTitle = el("p", {id: "record-title", class: "muted"}, "Click a cell of the timeline, a discrepancy, an event or a meta item.");
  const recList = el("p", {id: "record-list"});
  const recJson = el("pre", {id: "record-json"});
  side.append(section("record-section", "Record", recTitle, recList, recJson));
  function showRecord(index) {
    const r = byIndex.get(index);
    if (!r) { recTitle.textContent = `record ${index} is not on this page`; recJson.textContent = ""; return; }
    recTitle.textContent = `record #${r.index}: cycle ${r.cycle}, ${r.level} ${r.phase}`;
    recJson.textContent = JSON.stringify(r, null, 2);
    for (const c of document.querySelectorAll("rect.cell.picked")) c.classList.remove("picked");
    const cell = cells.get(index);
    recList.replaceChildren();
    if (cell) {
      cell.classList.add("picked");
      const all = cell.getAttribute("data-records").split(" ").map(Number);
      if (all.length > 1) {
        recList.append("records of this cell: ");
        for (const i of all) {
          const a = el("a", {href: "#record=" + i}, "#" + i);
          recList.append(a, " ");
        }
      }
    }
    go(r.cycle);
  }

  function go(c) {
    cycle = Math.max(first, Math.min(last, c));
    column.setAttribute("x", left + (cycle - first) * cw);
    gcolumn.setAttribute("x", gleft + (cycle - first) * cw);
    drawState();
    drawGoals();
  }
  function route() {
    const m = /^#(record|cycle)=(\d+)$/.exec(location.hash);
    if (m && m[1] === "record") showRecord(Number(m[2]));
    else go(m ? Number(m[2]) : cycle);
  }
  window.addEventListener("hashchange", route);
  route();
  document.body.setAttribute("data-ready", "yes");
})();
"""
