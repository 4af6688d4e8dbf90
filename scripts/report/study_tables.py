"""The report's tables from the runs' figures: Table 6.1 (the Rawseeds peers and our runs on
the thesis segment), Table 6.2 (per run, table62.py's columns plus re-initializations and
loops) and the wall time per stage."""
import os

import table62
from report.tables import DASH, Cell, Table

# Solution names of results/baselines/rawseeds_peers.json -> the thesis's names (Table 6.1).
PEER_NAMES = {"CI-GRAPH_Stereo": "CI-Stereo Graph", "H-SLAM_Trinocular": "H-Trinocular SLAM",
              "GraphSLAM_Laser": "GraphSLAM (laser)"}
THESIS_OURS = (0.55, 0.30)  # Table 6.1, "Our approach" (SURF PTAM with loop closing)
STAGES = ["features", "track", "loops", "full_ba", "eval"]


def run_link(run, out_dir):
    return Cell(run.id, href=os.path.relpath(run.run_dir, out_dir))


def _num(value, fmt):
    return Cell(fmt.format(value), value=value) if value is not None else Cell(DASH)


def loops_cells(loops):
    """Accepted, true and false loops of the loops stage (the last two need its ground truth)."""
    if loops is None:
        return [Cell(DASH)] * 3
    return [_num(loops[k], "{:,}") for k in ("accepted_loops", "true_accepted", "false_accepted")]


def _thesis_cell(text):
    """A figure of the thesis as printed ("31,450"), its number for CSV."""
    number = text.replace(",", "")
    return Cell(text, value=int(number) if number.isdigit() else float(number))


def table_6_2(runs, out_dir):
    names = [c[0] for c in table62.COLUMNS]
    header = ["run", "dataset", "variant", "seed"] + names + ["re-inits", "loops accepted", "true loops",
                                                              "false loops", "status"]
    t = Table("table_6_2", "Table 6.2: results of all runs", header, [False] * 3 + [True] * (len(names) + 5) + [False])
    for r in runs:
        head = [run_link(r, out_dir), Cell(r.dataset_name), Cell(r.entry["variant"]),
                _num(r.entry["seed"], "{}")]
        if not r.ok:
            t.add(head + [Cell(DASH)] * (len(names) + 4) + [Cell(r.problem)], "bad")
            continue
        cells = [Cell(text, value=v) for text, v in zip(table62.format_values(r.table62), r.table62)]
        t.add(head + cells + [_num(r.reinitializations, "{:,}")] + loops_cells(r.loops) + [Cell("done")], "run")
    for name, row in table62.THESIS_ROWS.items():
        t.add([Cell(f"thesis: {name}"), Cell(DASH), Cell(DASH), Cell(DASH)] + [_thesis_cell(x) for x in row]
              + [Cell(DASH)] * 6 + [Cell("thesis (SPEC.md)")], "ref")
    t.notes.append("Map points: full_ba's (after the duplicates were merged) for a run with loop correction; "
                   "lengths and ATE from eval/metrics.json (of full_ba/ when it exists).")
    return t


def table_runtime(runs, out_dir):
    header = ["run"] + [f"{s} [s]" for s in STAGES] + ["total [s]", "status"]
    t = Table("table_runtime", "Wall time per stage (from each stage's manifest)", header,
              [False] + [True] * (len(STAGES) + 1) + [False])
    for r in runs:
        if not r.ok:
            t.add([run_link(r, out_dir)] + [Cell(DASH)] * (len(STAGES) + 1) + [Cell(r.problem)], "bad")
            continue
        total = sum(r.stage_wall_s.values())
        t.add([run_link(r, out_dir)] + [_num(r.stage_wall_s.get(s), "{:.2f}") for s in STAGES]
              + [_num(total, "{:.2f}"), Cell("done")], "run")
    t.notes.append("A stage that was skipped (its manifest matched) shows the time of the run that wrote it; "
                   "eval is read + evaluate; track is the local_ba manifest's total.")
    return t


def table_6_1(runs, peers, peers_path, out_dir):
    header = ["method", "source", "matched", "mean ATE [m]", "std ATE [m]", "RMSE [m]", "GT length [m]",
              "est. length [m]", "thesis Table 6.1 [m]"]
    t = Table("table_6_1", "Table 6.1: Rawseeds Bicocca 2009-02-25b, thesis segment, SE(2)-aligned", header,
              [False, False] + [True] * 7)
    published = peers.get("thesis_table_6_1", {})
    for key, figures in sorted(peers.get("runs", {}).items(), key=lambda kv: -kv[1]["thesis_segment"]["ate_mean"]):
        s = figures["thesis_segment"]
        thesis = published.get(key)
        t.add([Cell(PEER_NAMES.get(key, key)), Cell(f"published trajectory ({os.path.basename(peers_path)})"),
               _num(s["matched"], "{:,}"), _num(s["ate_mean"], "{:.3f}"), _num(s["ate_std"], "{:.3f}"),
               _num(s["ate_rmse"], "{:.3f}"), _num(s["length_gt"], "{:.2f}"), _num(s["length_est"], "{:.2f}"),
               Cell(f"{thesis['mean']:.2f} ± {thesis['std']:.2f}") if thesis else Cell(DASH)], "peer")
    t.add([Cell("Our approach (thesis)"), Cell("thesis Table 6.1")] + [Cell(DASH)] * 6
          + [Cell(f"{THESIS_OURS[0]:.2f} ± {THESIS_OURS[1]:.2f}")], "ref")
    ours = [r for r in runs if r.real_rawseeds and r.segment == "thesis_segment"]
    for r in ours:
        if not r.ok:
            t.add([run_link(r, out_dir), Cell(f"vismap run, {r.entry['variant']}")] + [Cell(DASH)] * 6
                  + [Cell(r.problem)], "bad")
            continue
        m = r.metrics
        t.add([run_link(r, out_dir), Cell(f"vismap run, {r.entry['variant']}"), _num(m["matched"], "{:,}"),
               _num(m["ate"]["mean"], "{:.3f}"), _num(m["ate"]["std"], "{:.3f}"), _num(m["ate"]["rmse"], "{:.3f}"),
               _num(m["length"]["gt"], "{:.2f}"), _num(m["length"]["est"], "{:.2f}"), Cell(DASH)], "run")
    if not ours:
        t.notes.append("No run of this study is on the real Rawseeds Bicocca thesis segment (a dataset whose "
                       "descriptor has reader \"rawseeds\" and is not synthetic, segment \"thesis_segment\"): only the "
                       "peers are shown.")
    return t
