#!/usr/bin/python3
"""The study report: Tables 6.1 and 6.2 and the run times (Markdown, CSV, LaTeX), the figures of
Ch. 6 per run (PNG) and one report.html, from the runs.json `vismap study report` writes.

Usage: scripts/report.py RUNS_JSON --out DIR [--peers rawseeds_peers.json]
Writes: DIR/table_6_1.{md,csv,tex}, DIR/table_6_2.{md,csv,tex}, DIR/table_runtime.{md,csv,tex},
DIR/figures/<run>/{topview,histogram,nn_matrix,timing,map_points}.png and DIR/report.html.
Reads each run's figures from its run folder (docs/report.md lists the files). Everything is
written into DIR/.report.partial first and moved into place at the end: a bad runs.json or
peers file is one line `vismap: error: FILE[:LINE]: what`, exit status 2, and nothing is
written. A failed, missing or unreadable run is a row that says so (with its error).
Same runs.json and run folders -> same bytes.
"""
import argparse
import json
import os
import shutil
import sys

from report import figures, html_page, study_runs, study_tables, tables

HERE = os.path.dirname(os.path.abspath(__file__))
DEFAULT_PEERS = os.path.join(HERE, "..", "results", "baselines", "rawseeds_peers.json")
STAGING = ".report.partial"


def load_peers(path):
    try:
        with open(path) as f:
            peers = json.load(f)
    except OSError as e:
        raise study_runs.ReportError(f"{path}: cannot read ({e.strerror})")
    except ValueError as e:
        raise study_runs.ReportError(f"{path}:{getattr(e, 'lineno', 0)}: not JSON ({getattr(e, 'msg', e)})")
    runs = peers.get("runs") if isinstance(peers, dict) else None
    if not isinstance(runs, dict):
        raise study_runs.ReportError(f"{path}: key 'runs': missing or not an object (scripts/rawseeds_peers.sh --baseline)")
    keys = ("matched", "ate_mean", "ate_std", "ate_rmse", "length_gt", "length_est")
    for name, figs in runs.items():
        seg = figs.get("thesis_segment") if isinstance(figs, dict) else None
        if not isinstance(seg, dict) or any(not isinstance(seg.get(k), (int, float)) for k in keys):
            raise study_runs.ReportError(f"{path}: runs.{name}.thesis_segment: needs the numbers {', '.join(keys)}")
    return peers


def write_table(table, stage_dir):
    names = []
    for ext, fmt in (("md", tables.to_markdown), ("csv", tables.to_csv), ("tex", tables.to_latex)):
        name = f"{table.name}.{ext}"
        with open(os.path.join(stage_dir, name), "w") as f:
            f.write(fmt(table))
        names.append(name)
    return names


def build(study, peers, peers_path, out_dir, stage_dir):
    """Writes every output into STAGE_DIR (links are relative to OUT_DIR, where they will be)."""
    runs = [study_runs.read_run(e) for e in study["runs"]]
    table_list = [study_tables.table_6_1(runs, peers, peers_path, out_dir), study_tables.table_6_2(runs, out_dir),
                  study_tables.table_runtime(runs, out_dir)]
    table_files = {t.name: write_table(t, stage_dir) for t in table_list}
    figures_of, fig_rel_of, anchors, used = {}, {}, {}, set()
    for r in runs:
        folder = study_runs.folder_name(r.id)
        while folder in used:  # "a/b" and "a_b" are two runs: the later one gets a suffix
            folder += "_"
        used.add(folder)
        anchors[r.id] = "run-" + folder
        fig_rel_of[r.id] = f"figures/{folder}"
        if r.ok:
            fig_dir = os.path.join(stage_dir, "figures", folder)
            os.makedirs(fig_dir, exist_ok=True)
            figures_of[r.id] = figures.draw_run(r, fig_dir)
    with open(os.path.join(stage_dir, "report.html"), "w") as f:
        f.write(html_page.page(study, runs, table_list, table_files, figures_of, fig_rel_of, anchors, out_dir))


def commit(stage_dir, out_dir):
    """Moves the staged outputs over the previous report's (figures/ as a whole)."""
    for name in sorted(os.listdir(stage_dir)):
        src, dst = os.path.join(stage_dir, name), os.path.join(out_dir, name)
        if os.path.isdir(src):
            old = dst + ".old"
            if os.path.isdir(dst):
                os.replace(dst, old)
            os.replace(src, dst)
            shutil.rmtree(old, ignore_errors=True)
        else:
            os.replace(src, dst)
    os.rmdir(stage_dir)


def main(argv):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0], epilog="Writes: " + __doc__.split("Writes: ")[1])
    ap.add_argument("runs_json")
    ap.add_argument("--out", required=True, help="report folder (created)")
    ap.add_argument("--peers", default=DEFAULT_PEERS, help="Table 6.1's peer figures (results/baselines/rawseeds_peers.json)")
    args = ap.parse_args(argv)
    try:
        study = study_runs.load_study(args.runs_json)
        peers = load_peers(args.peers)
    except study_runs.ReportError as e:
        print(f"vismap: error: {e}", file=sys.stderr)
        return 2
    out_dir = os.path.abspath(args.out)
    stage_dir = os.path.join(out_dir, STAGING)
    os.makedirs(out_dir, exist_ok=True)
    shutil.rmtree(stage_dir, ignore_errors=True)  # our own leftover of an interrupted report
    os.makedirs(stage_dir)
    try:
        build(study, peers, os.path.relpath(args.peers), out_dir, stage_dir)
    except BaseException:
        shutil.rmtree(stage_dir, ignore_errors=True)
        raise
    commit(stage_dir, out_dir)
    print(f"report: {len(study['runs'])} runs -> {os.path.join(out_dir, 'report.html')}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
