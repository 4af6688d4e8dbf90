"""runs.json (written by `vismap study report`) and the figures each run folder holds.

runs.json: {"study": NAME, "study_file": ABS_PATH, "runs": [{"id", "dataset", "preset",
"seed", "variant", "overrides", "run_dir", "status", "error"}]} (docs/report.md). A malformed
runs.json is a ReportError (the caller prints one line and exits 2); a run folder that says
"done" but whose files cannot be read becomes a row with that error, so one broken run never
hides the others.
"""
import json
import os
import re

import table62

RUN_KEYS = {  # key -> (accepted types, may be null)
    "id": (str, False), "dataset": (str, False), "preset": (str, True), "seed": (int, True),
    "variant": (str, False), "overrides": (dict, False), "run_dir": (str, False),
    "status": (str, False), "error": (str, True),
}
STATUSES = ("done", "failed", "missing")
# Stage folders of a `vismap run --out R` and the manifest timing that is the stage's wall time.
STAGE_WALL = [("features", "features", ("total",)), ("track", "local_ba", ("total",)),
              ("loops", "loop_candidates", ("total",)), ("full_ba", "full_ba", ("total",)),
              ("eval", "eval", ("read", "evaluate"))]


class ReportError(Exception):
    """Bad input of the report: str(e) is `FILE[:LINE]: what`."""


def _check_type(path, where, value, types, nullable):
    if value is None and nullable:
        return
    if isinstance(value, bool) or not isinstance(value, types):
        wanted = {str: "a string", int: "an integer", dict: "an object"}[types]
        raise ReportError(f"{path}: {where}: {json.dumps(value)} is not {wanted}" + (" or null" if nullable else ""))


def load_study(path):
    """Reads and checks runs.json; returns its dict (runs in the file's order)."""
    try:
        with open(path) as f:
            text = f.read()
    except OSError as e:
        raise ReportError(f"{path}: cannot read ({e.strerror})")
    try:
        doc = json.loads(text)
    except ValueError as e:
        raise ReportError(f"{path}:{getattr(e, 'lineno', 0)}: not JSON ({getattr(e, 'msg', e)})")
    if not isinstance(doc, dict):
        raise ReportError(f"{path}: not a JSON object")
    for key in doc:
        if key not in ("study", "study_file", "runs"):
            raise ReportError(f"{path}: key '{key}': unknown key (known: study, study_file, runs)")
    for key, types in (("study", str), ("study_file", str), ("runs", list)):
        if key not in doc:
            raise ReportError(f"{path}: key '{key}': missing")
        if not isinstance(doc[key], types):
            raise ReportError(f"{path}: key '{key}': {json.dumps(doc[key])[:60]} is not "
                              f"{'a list' if types is list else 'a string'}")
    ids = set()
    for i, run in enumerate(doc["runs"]):
        where = f"runs[{i}]"
        if not isinstance(run, dict):
            raise ReportError(f"{path}: {where}: not an object")
        for key in run:
            if key not in RUN_KEYS:
                raise ReportError(f"{path}: {where}: key '{key}': unknown key")
        for key, (types, nullable) in RUN_KEYS.items():
            if key not in run:
                raise ReportError(f"{path}: {where}: key '{key}': missing")
            _check_type(path, f"{where}.{key}", run[key], types, nullable)
        if run["status"] not in STATUSES:
            raise ReportError(f"{path}: {where}.status: \"{run['status']}\" is not one of {', '.join(STATUSES)}")
        if not run["id"] or run["id"] in ids:
            raise ReportError(f"{path}: {where}.id: \"{run['id']}\" is empty or not unique")
        ids.add(run["id"])
    return doc


def folder_name(run_id):
    """A file-system name for a run id (its figures' folder in the report)."""
    return re.sub(r"[^A-Za-z0-9._-]", "_", run_id)


def _manifest(run_dir, stage_dir, name="manifest.json"):
    path = os.path.join(run_dir, stage_dir, name)
    if not os.path.isfile(path):
        return None
    try:
        with open(path) as f:
            return json.load(f)
    except (OSError, ValueError) as e:
        raise table62.TableError(f"{path}: not readable JSON ({e})")


def is_real_rawseeds(descriptor):
    """True for a descriptor of recorded Rawseeds data: reader "rawseeds" and not written by
    `vismap synth`, whose descriptors use the same reader and name their world.json."""
    try:
        with open(descriptor) as f:
            doc = json.load(f)
        return doc.get("reader") == "rawseeds" and "world" not in doc.get("extra_files", {})
    except (OSError, ValueError, AttributeError):
        return False


class RunFigures:
    """One row of the report: the runs.json entry and the figures read from its run folder.

    problem: None when every figure below was read; otherwise the run's error (failed or
    missing) or what could not be read. table62: the values of table62.COLUMNS. loops: the
    loops stage's counts (None when the run has no loops stage). stage_wall_s: stage -> wall
    seconds from its manifest (absent stages are missing keys).
    """

    def __init__(self, entry):
        self.entry = entry
        self.id = entry["id"]
        self.run_dir = entry["run_dir"]
        self.problem = None
        self.table62 = None
        self.reinitializations = None
        self.loops = None
        self.metrics = None  # eval/metrics.json
        self.stage_wall_s = {}
        self.dataset_name = entry["dataset"]
        self.descriptor = None
        self.segment = ""
        self.real_rawseeds = False

    @property
    def ok(self):
        return self.problem is None

    def eval_dir(self):
        return os.path.join(self.run_dir, "eval")


def read_run(entry):
    """The RunFigures of one runs.json entry (never raises for a run folder's content)."""
    r = RunFigures(entry)
    if entry["status"] != "done":
        r.problem = f"{entry['status']}: {entry['error'] or 'no error recorded'}"
        return r
    try:
        r.table62 = table62.read_values(r.run_dir)
        r.metrics = _manifest(r.run_dir, "eval", "metrics.json")  # read_values checked it exists
        keyframes = _manifest(r.run_dir, "keyframes")  # read_values checked it exists
        counts = keyframes.get("counts", {})
        r.reinitializations = counts.get("reinitializations")
        dataset = keyframes.get("extra", {}).get("dataset", {})
        r.descriptor = dataset.get("descriptor")
        r.segment = keyframes.get("extra", {}).get("config", {}).get("segment", "") or ""
        r.real_rawseeds = bool(r.descriptor) and is_real_rawseeds(r.descriptor)
        loops = _manifest(r.run_dir, "loop_candidates")
        if loops is not None:
            c = loops.get("counts", {})
            r.loops = {k: c.get(k) for k in ("accepted_loops", "true_accepted", "false_accepted")}
        for stage, folder, keys in STAGE_WALL:
            m = _manifest(r.run_dir, folder)
            if m is not None and all(k in m.get("timings_s", {}) for k in keys):
                r.stage_wall_s[stage] = sum(m["timings_s"][k] for k in keys)
    except table62.TableError as e:
        r.problem = f"unreadable: {e}"
    return r
