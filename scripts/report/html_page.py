"""report.html: every table and figure of the study on one page, no script, no network.

Images are PNG files next to the page (figures/<run>/*.png), referenced by relative paths: the
report folder is self-contained and can be moved or served as a whole, the page stays small
(a study of a few dozen runs has hundreds of figures; base64 would make it tens of MB and
every figure would exist twice), and each PNG can be used on its own in a thesis or README.
"""
import html
import json
import os
import urllib.parse

STYLE = """
body { font-family: DejaVu Sans, Helvetica, Arial, sans-serif; margin: 1.5em auto; max-width: 1400px;
       padding: 0 1em; color: #222; }
h1 { font-size: 1.5em; } h2 { font-size: 1.25em; margin-top: 1.6em; border-bottom: 1px solid #ccc; }
h3 { font-size: 1.05em; margin-bottom: 0.3em; }
table { border-collapse: collapse; font-size: 0.8em; margin: 0.5em 0; }
th, td { border: 1px solid #ccc; padding: 0.2em 0.4em; }
td:first-child { white-space: nowrap; } td:last-child { min-width: 10em; max-width: 24em; overflow-wrap: anywhere; }
th { background: #f0f0f0; } td.num { text-align: right; font-variant-numeric: tabular-nums; }
tr.bad td { background: #fde8e8; } tr.ref td { color: #666; font-style: italic; }
p.note, figcaption, p.meta { font-size: 0.85em; color: #555; }
.figs { display: flex; flex-wrap: wrap; gap: 1em; }
figure { margin: 0; max-width: 560px; } figure img { max-width: 100%; border: 1px solid #ddd; }
img.matrix { image-rendering: pixelated; width: 400px; }
.error { color: #a00; font-weight: bold; }
"""


def _href(path):
    return urllib.parse.quote(path.replace(os.sep, "/"))


def _cell(cell, numeric, anchor):
    text = html.escape(cell.text)
    if cell.href:
        text = f'<a href="{_href(cell.href)}/">{text}</a>'
        if anchor:
            text += f' <a href="#{anchor}" title="figures">&darr;</a>'
    cls = ' class="num"' if numeric else ""
    return f"<td{cls}>{text}</td>"


def table_html(table, files, anchors):
    """TABLE as an HTML table; FILES: its Markdown/CSV/LaTeX file names; ANCHORS: run id -> section id."""
    out = [f"<h2 id=\"{table.name}\">{html.escape(table.title)}</h2>",
           "<p class=\"meta\">" + " · ".join(f'<a href="{_href(f)}">{html.escape(f)}</a>' for f in files) + "</p>",
           "<table>", "<tr>" + "".join(f"<th>{html.escape(h)}</th>" for h in table.header) + "</tr>"]
    for row, kind in zip(table.rows, table.kinds):
        anchor = anchors.get(row[0].text) if kind in ("run", "bad") else None
        cells = "".join(_cell(c, table.numeric[i], anchor if i == 0 else None) for i, c in enumerate(row))
        out.append(f"<tr class=\"{kind}\">{cells}</tr>")
    out.append("</table>")
    out += [f"<p class=\"note\">{html.escape(n)}</p>" for n in table.notes]
    return "\n".join(out)


def run_section(run, anchor, figures, fig_rel, out_dir):
    e = run.entry
    rel = os.path.relpath(run.run_dir, out_dir)
    meta = (f"dataset {html.escape(e['dataset'])} · variant {html.escape(e['variant'])} · "
            f"preset {html.escape(str(e['preset']))} · seed {html.escape(str(e['seed']))} · "
            f"overrides <code>{html.escape(json.dumps(e['overrides'], sort_keys=True))}</code> · "
            f"run folder <a href=\"{_href(rel)}/\">{html.escape(rel)}</a>")
    out = [f"<h3 id=\"{anchor}\">{html.escape(run.id)}</h3>", f"<p class=\"meta\">{meta}</p>"]
    if not run.ok:
        out.append(f"<p class=\"error\">{html.escape(run.problem)}</p>")
        return "\n".join(out)
    out.append("<div class=\"figs\">")
    for fig in figures:
        if fig.file is None:
            out.append(f"<figure><figcaption><b>{html.escape(fig.title)}</b>: {html.escape(fig.caption)}"
                       "</figcaption></figure>")
            continue
        src = _href(f"{fig_rel}/{fig.file}")
        cls = ' class="matrix"' if fig.key == "nn_matrix" else ""
        out.append(f"<figure><a href=\"{src}\"><img src=\"{src}\" alt=\"{html.escape(fig.title)}\"{cls}></a>"
                   f"<figcaption><b>{html.escape(fig.title)}</b>. {html.escape(fig.caption)}</figcaption></figure>")
    out.append("</div>")
    return "\n".join(out)


def page(study, runs, tables, table_files, figures_of, fig_rel_of, anchors, out_dir):
    n = {s: sum(r.entry["status"] == s for r in runs) for s in ("done", "failed", "missing")}
    unreadable = sum(1 for r in runs if r.entry["status"] == "done" and not r.ok)
    head = (f"<h1>Study {html.escape(study['study'])}</h1>\n<p class=\"meta\">study file "
            f"<code>{html.escape(study['study_file'])}</code> · {len(runs)} runs: {n['done']} done"
            + (f" ({unreadable} unreadable)" if unreadable else "")
            + f", {n['failed']} failed, {n['missing']} missing · "
            + " · ".join(f'<a href="#{t.name}">{html.escape(t.title.split(":")[0])}</a>' for t in tables)
            + ' · <a href="#runs">figures per run</a></p>')
    body = [head] + [table_html(t, table_files[t.name], anchors) for t in tables]
    body.append("<h2 id=\"runs\">Figures per run</h2>")
    body += [run_section(r, anchors[r.id], figures_of.get(r.id, []), fig_rel_of[r.id], out_dir) for r in runs]
    return ("<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
            f"<title>vismap study {html.escape(study['study'])}</title>\n<style>{STYLE}</style>\n</head>\n<body>\n"
            + "\n".join(body) + "\n</body>\n</html>\n")

