#!/usr/bin/python3
"""Prints the thesis's Table 6.2 (GT length, estimated length, mean and std ATE, map points)
for finished `vismap run` folders, with lost frames and frames as extra columns.

Usage: scripts/table62.py LABEL=RUN_DIR [LABEL=RUN_DIR ...] [--thesis ROW ...] [--markdown FILE]

Reads RUN_DIR/eval/metrics.json (length.gt, length.est, ate.mean, ate.std) and
RUN_DIR/keyframes/manifest.json (counts.map_points, counts.lost_frames, counts.frames); for a
run with loop correction (RUN_DIR/full_ba/manifest.json exists, and RUN_DIR/eval/ is then of
full_ba/) the map points are full_ba's, after the duplicates were merged.
--thesis ROW appends the thesis's own row of Table 6.2 (ROW: one of the experiment names of
SPEC.md, e.g. "Rawseeds loop closing") as a reference, its lost frames and frames as "-".
The figures are printed as the files hold them: nothing is filtered or corrected.
A missing file or key is one line naming the file and the key, exit status 2, and no
output (the markdown file is not written).
"""
import json
import os
import sys

# (column header, source file relative to the run folder, dotted key, format)
COLUMNS = [
    ("GT length [m]", "eval/metrics.json", "length.gt", "{:.2f}"),
    ("est. length [m]", "eval/metrics.json", "length.est", "{:.2f}"),
    ("mean ATE [m]", "eval/metrics.json", "ate.mean", "{:.3f}"),
    ("std ATE [m]", "eval/metrics.json", "ate.std", "{:.3f}"),
    ("map points", "keyframes/manifest.json", "counts.map_points", "{:,}"),
    ("lost frames", "keyframes/manifest.json", "counts.lost_frames", "{:,}"),
    ("frames", "keyframes/manifest.json", "counts.frames", "{:,}"),
]


# The thesis's Table 6.2 (SPEC.md): GT length, estimated length, mean ATE, std ATE, map points.
THESIS_ROWS = {
    "Rawseeds PTAM": ("83.36", "81.45", "0.88", "0.42", "31,450"),
    "Rawseeds SURF": ("75.08", "77.91", "0.54", "0.29", "9,749"),
    "Rawseeds loop closing": ("186.17", "181.50", "0.55", "0.29", "31,678"),
    "ICG SURF": ("272.84", "272.97", "0.23", "0.14", "45,350"),
    "ICG loop closing": ("272.95", "266.90", "0.22", "0.10", "31,678"),
}


class TableError(Exception):
    pass


def load_json(path, cache):
    if path not in cache:
        if not os.path.isfile(path):
            raise TableError(f"{path}: missing (has `vismap run` finished on this folder?)")
        try:
            with open(path) as f:
                cache[path] = json.load(f)
        except (OSError, ValueError) as e:
            raise TableError(f"{path}: not readable JSON ({e})")
    return cache[path]


def lookup(doc, path, dotted, fmt):
    """The number at DOTTED in DOC (read from PATH), checked: an integer where FMT is "{:,}"."""
    value = doc
    for part in dotted.split("."):
        if not isinstance(value, dict) or part not in value:
            raise TableError(f"{path}: missing key '{dotted}'")
        value = value[part]
    integral = fmt == "{:,}"
    if isinstance(value, bool) or not isinstance(value, (int, float)) or (integral and not isinstance(value, int)):
        wanted = "an integer" if integral else "a number"
        raise TableError(f"{path}: key '{dotted}' is {json.dumps(value)}, not {wanted}")
    return value


def read_values(run_dir):
    """The figures of COLUMNS for RUN_DIR, as the files hold them (the numbers, unformatted)."""
    cache = {}
    values = []
    for _, rel, key, fmt in COLUMNS:
        if key == "counts.map_points" and os.path.isfile(os.path.join(run_dir, "full_ba", "manifest.json")):
            rel = os.path.join("full_ba", "manifest.json")
        path = os.path.join(run_dir, rel)
        values.append(lookup(load_json(path, cache), path, key, fmt))
    return values


def format_values(values):
    return [fmt.format(v) for (_, _, _, fmt), v in zip(COLUMNS, values)]


def read_row(label, run_dir):
    return [label] + format_values(read_values(run_dir))


def parse_args(argv):
    pairs, markdown, thesis = [], None, []
    i = 0
    while i < len(argv):
        a = argv[i]
        if a == "--thesis":
            if i + 1 >= len(argv) or argv[i + 1] not in THESIS_ROWS:
                raise TableError("--thesis: needs one of " + ", ".join(f'"{k}"' for k in THESIS_ROWS))
            thesis.append(argv[i + 1])
            i += 2
            continue
        if a == "--markdown":
            if i + 1 >= len(argv):
                raise TableError("--markdown: needs a file name")
            markdown = argv[i + 1]
            i += 2
            continue
        if a in ("-h", "--help"):
            print(__doc__)
            sys.exit(0)
        label, sep, run_dir = a.partition("=")
        if not sep or not label or not run_dir:
            raise TableError(f"argument '{a}': expected LABEL=RUN_DIR")
        pairs.append((label, run_dir))
        i += 1
    if not pairs:
        raise TableError("no runs given (usage: table62.py LABEL=RUN_DIR ... [--thesis ROW] [--markdown FILE])")
    return pairs, markdown, thesis


def format_text(header, rows):
    widths = [max(len(r[c]) for r in [header] + rows) for c in range(len(header))]

    def line(cells):  # label left-aligned, figures right-aligned
        return "  ".join(cell.ljust(w) if c == 0 else cell.rjust(w) for c, (cell, w) in enumerate(zip(cells, widths)))

    return "\n".join([line(header), "  ".join("-" * w for w in widths)] + [line(r) for r in rows])


def format_markdown(header, rows):
    out = ["| " + " | ".join(header) + " |", "|:---|" + "---:|" * (len(header) - 1)]
    out += ["| " + " | ".join(r) + " |" for r in rows]
    return "\n".join(out) + "\n"


def main(argv):
    try:
        pairs, markdown, thesis = parse_args(argv)
        rows = [read_row(label, run_dir) for label, run_dir in pairs]
        rows += [[f"thesis: {name}", *THESIS_ROWS[name], "-", "-"] for name in thesis]
    except TableError as e:
        print(f"table62: {e}", file=sys.stderr)
        return 2
    header = ["experiment"] + [c[0] for c in COLUMNS]
    print(format_text(header, rows))
    if markdown:
        partial = markdown + ".partial"
        with open(partial, "w") as f:
            f.write(format_markdown(header, rows))
        os.replace(partial, markdown)  # never a half-written table
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
