"""An experiment's report: one self-contained HTML page beside its CSV and PNG.

`write_report(rows, experiment, csv_path, png_path, html_path)` writes the table of mean ±
sd of the experiment's metric by strategy and value, the figure (the PNG, embedded), and
every run's row (click a column's head to sort by it); no file but the page is needed to
read it.  Nothing there is overwritten unless `force`.
"""
from __future__ import annotations

import base64
import os
from html import escape
from pathlib import Path

from midca.errors import UsageError

_CSS = """
body { font: 14px/1.4 system-ui, sans-serif; color: #1d2330; margin: 20px; }
h1 { font-size: 18px; } h2 { font-size: 15px; margin-top: 24px; }
table { border-collapse: collapse; } td, th { border-bottom: 1px solid #d0d5dd; padding: 3px 10px; }
td.n, th.n { text-align: right; } th.sort { cursor: pointer; user-select: none; }
th.sort::after { content: " \\2195"; color: #98a2b3; } img { max-width: 100%; border: 1px solid #d0d5dd; }
.muted { color: #667085; }
"""

_SCRIPT = """
"use strict";
(function () {
  const table = document.getElementById("runs"), body = table.tBodies[0];
  table.querySelectorAll("th.sort").forEach((th, col) => th.addEventListener("click", () => {
    const down = th.getAttribute("data-order") === "up";
    table.querySelectorAll("th.sort").forEach(h => h.removeAttribute("data-order"));
    th.setAttribute("data-order", down ? "down" : "up");
    const key = tr => { const t = tr.cells[col].textContent, n = Number(t); return t !== "" && !isNaN(n) ? n : t; };
    const rows = Array.from(body.rows).sort((a, b) => {
      const x = key(a), y = key(b), c = x < y ? -1 : x > y ? 1 : 0;
      return down ? -c : c;
    });
    body.append(...rows);
  }));
  document.body.setAttribute("data-ready", "yes");
})();
"""


def _number(value) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool)


def _shown(value) -> str:
    return f"{value:g}" if isinstance(value, float) else str(value)


def report_html(rows: list[dict], experiment, csv_path, png_path) -> str:
    """The page, as text."""
    from midca.experiment import table
    exp = experiment
    cells = table(rows, exp)
    values = sorted({x for _, x in cells})
    seeds = sorted({r.get("seed") for r in rows if "seed" in r})
    cycles = sorted({r.get("cycles") for r in rows if "cycles" in r})
    head = "".join(f"<th class=\"n\">{escape(s)}</th>" for s in exp.strategies)
    body = "".join(
        f"<tr><td class=\"n\">{escape(_shown(x))}</td>" + "".join(
            f"<td class=\"n cell\" data-strategy=\"{escape(s)}\" data-value=\"{escape(_shown(x))}\">"
            f"{c[0]:.1f} ± {c[1]:.1f}</td>" if (c := cells.get((s, x))) else "<td></td>"
            for s in exp.strategies) + "</tr>"
        for x in values)
    png = Path(png_path)
    if png.is_file():
        figure = (f"<img id=\"figure\" alt=\"{escape(exp.title)}\" src=\"data:image/png;base64,"
                  f"{base64.b64encode(png.read_bytes()).decode()}\">")
    else:
        figure = f"<p class=\"muted\" id=\"figure\">no figure: {escape(str(png))} is not there</p>"
    columns = list(rows[0]) if rows else []
    numeric = {k for k in columns if all(_number(r.get(k)) for r in rows)}
    run_head = "".join(f"<th class=\"sort{' n' if k in numeric else ''}\">{escape(k)}</th>" for k in columns)
    right = ' class="n"'
    run_rows = "".join("<tr>" + "".join(f"<td{right if k in numeric else ''}>"
                                        f"{escape(_shown(r.get(k, '')))}</td>" for k in columns) + "</tr>"
                       for r in rows)
    about = (f"mean {escape(exp.metric)} ± sd over {len(seeds)} seed(s)"
             f"{', ' + '/'.join(map(str, cycles)) + ' cycles' if cycles else ''}, by {escape(exp.parameter)}; "
             f"{len(rows)} runs. The runs' rows are also in <code>{escape(Path(csv_path).name)}</code>, "
             f"the figure in <code>{escape(png.name)}</code>.")
    return ("<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">"
            f"<title>{escape(exp.title)}</title><style>{_CSS}</style></head><body>\n"
            f"<h1>{escape(exp.title)}</h1>\n<p id=\"about\">{about}</p>\n"
            f"<h2>{escape(exp.metric)} by {escape(exp.parameter)} and strategy</h2>\n"
            f"<table id=\"summary\"><thead><tr><th class=\"n\">{escape(exp.parameter)}</th>{head}</tr></thead>"
            f"<tbody>{body}</tbody></table>\n<h2>Figure</h2>\n{figure}\n"
            f"<h2>Every run (click a column's head to sort)</h2>\n"
            f"<table id=\"runs\"><thead><tr>{run_head}</tr></thead><tbody>{run_rows}</tbody></table>\n"
            f"<script>{_SCRIPT}</script>\n</body></html>\n")


def write_report(rows: list[dict], experiment, csv_path, png_path, html_path, force: bool = False) -> Path:
    """Write the report page of an experiment's runs to `html_path`; a file there already is a
    UsageError unless `force`."""
    out = Path(html_path)
    if out.is_dir():
        raise UsageError(f"{out} is a folder; not writing the report there")
    if (out.exists() or out.is_symlink()) and not force:
        raise UsageError(f"{out} exists; not overwriting it (choose another --out)")
    text = report_html(rows, experiment, csv_path, png_path)
    tmp = out.with_name(f".{out.name}.{os.getpid()}.tmp")
    tmp.write_text(text, encoding="utf-8")
    os.replace(tmp, out)
    return out
