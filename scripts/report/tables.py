"""A table (header, rows of cells) and its Markdown, CSV and LaTeX forms.

A cell shows `text`; CSV takes `value` when there is one (the number at full precision, as the
file held it) so a spreadsheet gets numbers, not "15,509"; Markdown and HTML link `href`.
"""
import csv
import io

# LaTeX specials (text mode) and the few non-ASCII signs the tables use.
_LATEX = {"\\": r"\textbackslash{}", "&": r"\&", "%": r"\%", "$": r"\$", "#": r"\#", "_": r"\_",
          "{": r"\{", "}": r"\}", "~": r"\textasciitilde{}", "^": r"\textasciicircum{}",
          "±": r"$\pm$", "—": "--", "–": "--", "×": r"$\times$", "σ": r"$\sigma$", "|": r"\textbar{}"}


DASH = "—"  # no figure: empty in CSV


class Cell:
    def __init__(self, text, value=None, href=None):
        self.text = str(text)
        self.value = value
        self.href = href

    def csv(self):
        if self.value is None:
            return "" if self.text == DASH else self.text
        return repr(self.value) if isinstance(self.value, float) else str(self.value)


class Table:
    """header: column names; rows: lists of Cell (or str); numeric: which columns align right."""

    def __init__(self, name, title, header, numeric, caption=""):
        self.name, self.title, self.header, self.numeric, self.caption = name, title, header, numeric, caption
        self.rows = []
        # per row: "run", "bad" (a failed, missing or unreadable run), "peer" (a published trajectory
        # scored by vismap eval) or "ref" (a figure printed in the thesis)
        self.kinds = []
        self.notes = []

    def add(self, cells, kind):
        if len(cells) != len(self.header):
            raise ValueError(f"table {self.name}: row of {len(cells)} cells, header has {len(self.header)}")
        self.rows.append([c if isinstance(c, Cell) else Cell(c) for c in cells])
        self.kinds.append(kind)


def _md_text(cell, links):
    text = cell.text.replace("|", "\\|").replace("\n", " ")
    return f"[{text}]({cell.href})" if links and cell.href else text


def to_markdown(table, links=True):
    out = [f"**{table.title}**", ""] if table.title else []
    out.append("| " + " | ".join(table.header) + " |")
    out.append("|" + "".join("---:|" if n else ":---|" for n in table.numeric))
    out += ["| " + " | ".join(_md_text(c, links) for c in row) + " |" for row in table.rows]
    out += [""] + [f"{n}" for n in table.notes] if table.notes else []
    return "\n".join(out) + "\n"


def to_csv(table):
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(table.header)
    for row in table.rows:
        w.writerow([c.csv() for c in row])
    return buf.getvalue()


def latex_escape(text):
    return "".join(_LATEX.get(ch, ch) for ch in text)


def to_latex(table):
    spec = "".join("r" if n else "l" for n in table.numeric)
    out = [r"\begin{table}[htbp]", r"\centering", r"\small", rf"\begin{{tabular}}{{{spec}}}", r"\hline",
           " & ".join(latex_escape(h) for h in table.header) + r" \\", r"\hline"]
    out += [" & ".join(latex_escape(c.text) for c in row) + r" \\" for row in table.rows]
    out.append(r"\hline")
    out.append(r"\end{tabular}")
    caption = " ".join([table.title + "."] + table.notes)
    if caption:
        out.append(rf"\caption{{{latex_escape(caption)}}}")
    out.append(rf"\label{{tab:{table.name.replace('_', '-')}}}")  # labels take no escapes
    out.append(r"\end{table}")
    return "\n".join(out) + "\n"
