"""``sinew report RUN_DIR``: one self-contained HTML page of a run, comparison or study directory.

The page (``report.html``, the only file written; atomically, by rename) embeds everything it
shows, so it can be mailed or archived alone: the problem as the run resolved it (run.yaml's
copy, not the problem file as it may read today), the outcome and the summary.json tables,
every figure and the animation (PNG/GIF as ``data:`` URIs), Ipopt's convergence (primal and dual
infeasibility per iteration, read from each ``ipopt*.log``, drawn as inline SVG), and for a
study its ``study.csv`` table. No script, no external resource.
"""
from __future__ import annotations

import base64
import csv
import html
import json
import math
import os
import re
from pathlib import Path

import yaml

from ..errors import InputError

#: the file name of the page in the run directory
REPORT_FILE = "report.html"

#: logs named in the convergence plot's legend (a study may have hundreds; all are drawn)
MAX_LEGEND = 12

#: Ipopt's iteration line: iter (with 'r' in restoration), objective, inf_pr, inf_du, lg(mu), ...
_ITER = re.compile(r"^\s*(\d+)r?\s+(\S+)\s+(\S+)\s+(\S+)\s+(\S+|-)\s+")

_STYLE = """
body { font-family: system-ui, sans-serif; margin: 2em auto; max-width: 70em; color: #222; }
h1 { font-size: 1.5em; } h2 { font-size: 1.2em; border-bottom: 1px solid #ccc; margin-top: 2em; }
table { border-collapse: collapse; margin: 0.5em 0; font-size: 0.9em; }
td, th { border: 1px solid #ccc; padding: 0.2em 0.6em; text-align: left; vertical-align: top; }
th { background: #f0f0f0; } td.num { text-align: right; font-variant-numeric: tabular-nums; }
pre { background: #f7f7f7; padding: 1em; overflow: auto; max-height: 40em; font-size: 0.85em; }
figure { display: inline-block; margin: 0.5em; max-width: 47%; vertical-align: top; } img { max-width: 100%; }
.failed { color: #a00; font-weight: bold; } .ok { color: #070; font-weight: bold; }
"""


def run_kind(folder: Path) -> str:
    """'study' (study.yaml), 'compare', 'static' or 'solve' (summary.json's ``kind``, default
    solve); raises InputError when `folder` is not a sinew run directory."""
    if not folder.is_dir():
        raise InputError(str(folder), "no such run directory")
    if (folder / "study.yaml").is_file():
        return "study"
    if not (folder / "summary.json").is_file():
        raise InputError(str(folder), "not a sinew run directory (expected summary.json, or study.yaml for a study)")
    return str(_read_json(folder / "summary.json").get("kind", "solve"))


def read_summary(folder: Path) -> dict:
    """A run's summary.json, a study's study.json (its overview), or {} when it has neither."""
    for name in ("summary.json", "study.json"):
        if (folder / name).is_file():
            return _read_json(folder / name)
    return {}


def run_success(summary: dict) -> bool | None:
    """Whether a run (``status`` success/failed), static or comparison (``success``) or study
    (every point written and converged) succeeded; None when the summary does not say."""
    if "success" in summary:
        return bool(summary["success"])
    if "status" in summary:
        return summary["status"] == "success"
    if "failed" in summary and "points" in summary:
        return summary["failed"] == 0 and summary.get("written") == summary["points"]
    return None


def _read_json(path: Path) -> dict:
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise InputError(str(path), f"unreadable summary: {exc}") from None
    if not isinstance(data, dict):
        raise InputError(str(path), "expected a JSON object")
    return data


def ipopt_iterations(log: Path) -> list[tuple[int, float, float]]:
    """(iteration, inf_pr, inf_du) of each iteration line of an Ipopt log (every solve the log
    holds, in order; a restoration iteration ``12r`` counts as iteration 12)."""
    rows = []
    for line in log.read_text(encoding="utf-8", errors="replace").splitlines():
        m = _ITER.match(line)
        if m is None:
            continue
        try:
            it, _, pr, du = int(m[1]), float(m[2]), float(m[3]), float(m[4])
        except ValueError:  # a header or another table's row
            continue
        rows.append((it, pr, du))
    return rows


def convergence_svg(series: dict[str, list[tuple[int, float, float]]], width: int = 640, height: int = 300) -> str:
    """An inline SVG of primal (solid) and dual (dashed) infeasibility against iteration, one
    colour per log, log10 axis."""
    colours = ["#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b", "#17becf"]
    points = [(i, v) for rows in series.values() for i, pr, du in rows for v in (pr, du) if v > 0]
    if not points:
        return "<p>No Ipopt iterations found in the logs.</p>"
    x_max = max(1, max(i for i, _ in points))
    lo = math.floor(min(math.log10(v) for _, v in points))
    hi = max(lo + 1, math.ceil(max(math.log10(v) for _, v in points)))
    left, bottom, right, top = 60, 40, 20, 20
    w, h = width - left - right, height - top - bottom

    def xy(i, v):
        return left + w * i / x_max, top + h * (hi - math.log10(v)) / (hi - lo)

    legend = min(len(series), MAX_LEGEND)
    parts = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{width}" height="{height + 20 * (legend + 1)}" '
             f'role="img" aria-label="Ipopt convergence">',
             f'<rect x="{left}" y="{top}" width="{w}" height="{h}" fill="none" stroke="#999"/>']
    for e in range(lo, hi + 1):
        _, y = xy(0, 10.0 ** e)
        parts.append(f'<line x1="{left}" x2="{left + w}" y1="{y:.1f}" y2="{y:.1f}" stroke="#eee"/>'
                     f'<text x="{left - 6}" y="{y + 4:.1f}" font-size="11" text-anchor="end">1e{e}</text>')
    for k in range(6):
        it = round(x_max * k / 5)
        x, _ = xy(it, 10.0 ** hi)
        parts.append(f'<text x="{x:.1f}" y="{top + h + 15}" font-size="11" text-anchor="middle">{it}</text>')
    parts.append(f'<text x="{left + w / 2}" y="{top + h + 32}" font-size="12" text-anchor="middle">iteration</text>')
    for n, (name, rows) in enumerate(series.items()):
        c = colours[n % len(colours)]
        for col, dash in ((1, ""), (2, ' stroke-dasharray="5,3"')):
            pts = " ".join("%.1f,%.1f" % xy(r[0], r[col]) for r in rows if r[col] > 0)
            if pts:
                parts.append(f'<polyline fill="none" stroke="{c}" stroke-width="1.5"{dash} points="{pts}"/>')
        if n < legend:
            y = height + 20 * n + 5
            parts.append(f'<line x1="{left}" x2="{left + 30}" y1="{y}" y2="{y}" stroke="{c}" stroke-width="2"/>'
                         f'<text x="{left + 36}" y="{y + 4}" font-size="12">{html.escape(name)}: primal (solid), '
                         f'dual (dashed) infeasibility</text>')
    if len(series) > legend:
        parts.append(f'<text x="{left}" y="{height + 20 * legend + 9}" font-size="12">… and {len(series) - legend} '
                     f'more logs (colours repeat)</text>')
    parts.append("</svg>")
    return "".join(parts)


def _cell(value) -> str:
    if isinstance(value, bool) or value is None:
        return f"<td>{html.escape(str(value))}</td>"
    if isinstance(value, (int, float)):
        return f'<td class="num">{value:.6g}</td>'
    if isinstance(value, (list, tuple)) and all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in value):
        text = ", ".join(f"{v:.4g}" for v in value[:12]) + (f", … ({len(value)} values)" if len(value) > 12 else "")
        return f"<td>[{html.escape(text)}]</td>"
    if isinstance(value, (dict, list, tuple)):
        return f"<td><code>{html.escape(json.dumps(value)[:400])}</code></td>"
    return f"<td>{html.escape(str(value))}</td>"


def table(rows: list[dict], columns: list[str] | None = None) -> str:
    """An HTML table of rows (dicts), columns in first-seen order unless given."""
    columns = columns or list(dict.fromkeys(k for r in rows for k in r))
    head = "".join(f"<th>{html.escape(str(c))}</th>" for c in columns)
    body = "".join("<tr>" + "".join(_cell(r.get(c, "")) for c in columns) + "</tr>" for r in rows)
    return f"<table><tr>{head}</tr>{body}</table>"


def summary_tables(summary: dict) -> str:
    """summary.json as tables: the scalar entries in one key/value table, then each mapping
    entry in its own section (a mapping of mappings, e.g. per-muscle numbers, as one row per
    key; a list of mappings, e.g. multi-start or continuation stages, as one row per item)."""
    scalars = {k: v for k, v in summary.items() if not isinstance(v, dict)
               and not (isinstance(v, list) and v and all(isinstance(i, dict) for i in v))}
    out = [table([{"key": k, "value": v} for k, v in scalars.items()])]
    for key, value in summary.items():
        if key in scalars or not value:
            continue
        out.append(f"<h3>{html.escape(key)}</h3>")
        if isinstance(value, list):
            out.append(table(value))
        elif all(isinstance(v, dict) for v in value.values()):
            out.append(table([{"": k, **v} for k, v in value.items()]))
        else:
            out.append(table([{"key": k, "value": v} for k, v in value.items()]))
    return "".join(out)


def _image(path: Path, root: Path) -> str:
    mime = {".png": "image/png", ".gif": "image/gif", ".jpg": "image/jpeg", ".svg": "image/svg+xml"}[path.suffix]
    data = base64.b64encode(path.read_bytes()).decode("ascii")
    name = html.escape(path.relative_to(root).as_posix())
    return f'<figure><img src="data:{mime};base64,{data}" alt="{name}"><figcaption>{name}</figcaption></figure>'


def _figures(folder: Path) -> list[Path]:
    """The run's figures: figures/ of the run (and, for a study, none of its points'), animation last."""
    found = sorted(p for p in (folder / "figures").rglob("*") if p.suffix in (".png", ".gif", ".jpg", ".svg"))
    return sorted(found, key=lambda p: p.suffix == ".gif")


def _logs(folder: Path) -> dict[str, list]:
    """Iterations of each Ipopt log in the run: the coarse meshes of a continuation first, the
    final solve (ipopt.log) last; a study's from each point's run."""
    logs = sorted(folder.glob("ipopt_*_intervals.log"), key=lambda p: int(p.stem.split("_")[1]))
    logs += [p for p in [folder / "ipopt.log"] if p.is_file()]
    if (folder / "points").is_dir():
        logs += sorted((folder / "points").glob("*/ipopt.log"))
    return {p.relative_to(folder).as_posix(): rows for p in logs if (rows := ipopt_iterations(p))}


def _problem_text(folder: Path) -> tuple[str, str]:
    """(source, YAML text) of the problem as the run resolved it."""
    for name in ("run.yaml", "study.yaml"):
        path = folder / name
        if path.is_file():
            try:
                data = yaml.safe_load(path.read_text(encoding="utf-8"))
            except (OSError, yaml.YAMLError, UnicodeDecodeError) as exc:
                raise InputError(str(path), f"unreadable: {exc}") from None
            return name, yaml.safe_dump(data, sort_keys=False, allow_unicode=True)
    return "", ""


def _study_rows(folder: Path) -> list[dict]:
    path = folder / "study.csv"
    if not path.is_file():
        return []
    with open(path, newline="", encoding="utf-8") as f:
        rows = list(csv.DictReader(f))

    def num(v):
        for kind in (int, float):
            try:
                return kind(v)
            except ValueError:
                pass
        return v
    return [{k: num(v) for k, v in r.items()} for r in rows]


def render(folder: str | Path) -> str:
    """The report page of a run, comparison, static or study directory, as HTML text."""
    folder = Path(folder)
    kind = run_kind(folder)
    summary = read_summary(folder)
    name = summary.get("problem") or summary.get("study") or folder.name
    success = run_success(summary) if kind != "study" else None  # a study's points say for themselves
    status = summary.get("ipopt_status") or summary.get("status", "")
    verdict = ("" if success is None else f'<p class="{"ok" if success else "failed"}">'
               f'{"solved" if success else "FAILED (the numbers are the last iterate, not a solution)"}'
               f'{": " + html.escape(str(status)) if status else ""}'
               f'{" (interrupted by " + html.escape(str(summary["interrupted"])) + ")" if "interrupted" in summary else ""}'
               "</p>")
    body = [f"<h1>sinew {html.escape(kind)}: {html.escape(str(name))}</h1>",
            f"<p>Run directory <code>{html.escape(str(folder))}</code></p>", verdict]
    if summary:
        body += ["<h2>Summary</h2>", summary_tables(summary)]
    rows = _study_rows(folder)
    if rows:
        body += [f"<h2>Study points ({len(rows)})</h2>", table(rows)]
    logs = _logs(folder)
    if logs:
        body += ["<h2>Ipopt convergence</h2>", convergence_svg(logs)]
    figures = _figures(folder)
    if figures:
        body += ["<h2>Figures</h2>", *(_image(p, folder) for p in figures)]
    source, text = _problem_text(folder)
    if text:
        body += [f"<h2>Problem (as run, from {source})</h2>", f"<pre>{html.escape(text)}</pre>"]
    return (f'<!DOCTYPE html>\n<html lang="en"><head><meta charset="utf-8"><title>sinew: {html.escape(str(name))}'
            f"</title><style>{_STYLE}</style></head><body>\n" + "\n".join(body) + "\n</body></html>\n")


def write_report(folder: str | Path) -> Path:
    """Write ``report.html`` into the run directory (atomically: a temporary file renamed over
    an older report); nothing else there changes. Returns its path."""
    folder = Path(folder)
    page = render(folder)
    path = folder / REPORT_FILE
    tmp = folder / f".{REPORT_FILE}.{os.getpid()}.tmp"
    try:
        tmp.write_text(page, encoding="utf-8")
        os.replace(tmp, path)
    except OSError as exc:
        tmp.unlink(missing_ok=True)
        raise InputError(str(path), f"cannot write the report: {exc}") from None
    return path
