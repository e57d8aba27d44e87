"""Reading a run directory (docs/run-directory.md) for the report and compare scripts.

Only the Python standard library here, so `rig compare` works without matplotlib.
"""
import csv
import io
import json
import math
import os
import sys


class RunError(Exception):
    """A run directory that cannot be read; the message names the file (and line) and what is wrong."""


def run_main(command, main):
    """Exits with main()'s status. Whatever stops it ends in one line on stderr, never a traceback:
    a damaged run (RunError) or a file that cannot be written says what and where; anything else is
    a bug of these scripts, named as one ("internal error") with the exception's type."""
    try:
        status = main()
    except RunError as e:
        message = str(e)
    except OSError as e:  # reading goes through read_text, so this is writing the report
        message = f"{e.filename}: {e.strerror or e}" if e.filename else str(e)
    except Exception as e:  # the safety net: a bug of these scripts is not the run's damage
        message = f"internal error: {type(e).__name__}: {e}"
    else:
        sys.exit(status)
    print(f"{command}: " + " ".join(message.split()), file=sys.stderr)  # one line, whatever the text
    sys.exit(1)


def read_text(path):
    """A run file as text. The recorder writes UTF-8 (ASCII, in fact), so anything else is damage."""
    try:
        with open(path, "rb") as f:
            data = f.read()
    except FileNotFoundError:
        raise RunError(f"{path}: missing")
    except OSError as e:
        raise RunError(f"{path}: cannot read: {e.strerror}")
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as e:
        line = data.count(b"\n", 0, e.start) + 1
        raise RunError(f"{path}: line {line} is not UTF-8 text (byte 0x{data[e.start]:02x} at offset {e.start}): "
                       "binary or damaged")


def parse_json(text, path, line=None):
    """The JSON value in text, from path (at `line` for one line of a JSON Lines file)."""
    try:
        return json.loads(text)
    except json.JSONDecodeError as e:
        at = "column" if e.msg.endswith(" at") else "at column"  # "Unterminated string starting at"
        raise RunError(f"{path}: line {(line or 1) + e.lineno - 1} is not JSON ({e.msg} {at} {e.colno})")
    except (ValueError, RecursionError) as e:  # a number too long for int(), nesting too deep
        raise RunError(f"{path}: {f'line {line} ' if line else ''}cannot be read as JSON ({e})")


# --------------------------------------------------------------------------------------------
# The shape of the JSON the scripts read. Only what they read is described: other keys are left
# alone, so a writer may add fields without breaking the report. Numbers exclude booleans (JSON's
# true is not 1).


class _Mismatch(Exception):
    def __init__(self, path, problem):
        super().__init__(problem)
        self.path, self.problem = path, problem


class _Leaf:
    def __init__(self, description, test):
        self.description, self.matches = description, test

    def check(self, value, path):
        pass


def _is_number(value):
    return isinstance(value, (int, float)) and not isinstance(value, bool)


NUMBER = _Leaf("a number", _is_number)
# The writers write null for a number that does not exist (no samples) and for a NaN double.
NUMBER_OR_NULL = _Leaf("a number or null", lambda v: v is None or _is_number(v))
TEXT = _Leaf("a string", lambda v: isinstance(v, str))
BOOLEAN = _Leaf("true or false", lambda v: isinstance(v, bool))


class Obj:
    """An object: the named fields (where present) of their shapes, every other value of the shape
    `each` if given; `required` fields must be present."""
    description = "an object"

    def __init__(self, fields=None, each=None, required=()):
        self.fields, self.each, self.required = fields or {}, each, required

    @staticmethod
    def matches(value):
        return isinstance(value, dict)

    def check(self, value, path):
        for key in self.required:
            if key not in value:
                raise _Mismatch(_join(path, key), "is missing")
        for key, item in value.items():
            shape = self.fields.get(key, self.each)
            if shape is not None:
                _check(item, shape, _join(path, key))


class Seq:
    description = "a list"

    def __init__(self, item):
        self.item = item

    @staticmethod
    def matches(value):
        return isinstance(value, list)

    def check(self, value, path):
        for i, item in enumerate(value):
            _check(item, self.item, f"{path}[{i}]")


class Either:
    def __init__(self, *shapes):
        self.shapes = shapes
        self.description = " or ".join(s.description for s in shapes)

    def matches(self, value):
        return any(s.matches(value) for s in self.shapes)

    def check(self, value, path):
        next(s for s in self.shapes if s.matches(value)).check(value, path)


def _join(path, key):
    return f"{path}.{key}" if path else str(key)


def _json_kind(value):
    if value is None:
        return "null"
    if isinstance(value, bool):
        return "a boolean"
    return {int: "a number", float: "a number", str: "a string", list: "a list"}.get(type(value), "an object")


def _check(value, shape, path):
    if not shape.matches(value):
        raise _Mismatch(path, f"should be {shape.description}, is {_json_kind(value)}")
    shape.check(value, path)


def check_shape(value, shape, source, whole):
    """RunError naming source and the key path unless value has the shape; `whole` names the value
    itself in the message (its top level)."""
    try:
        _check(value, shape, "")
    except _Mismatch as m:
        where = f'"{m.path}"' if m.path else whole
        raise RunError(f"{source}: {where} {m.problem}")


_STATS = Obj({"max": NUMBER_OR_NULL, "rms": NUMBER_OR_NULL, "from_s": NUMBER, "samples": NUMBER,
              "not_measured": NUMBER})
_PERCENTILES = Obj({"p50": NUMBER_OR_NULL, "p99": NUMBER_OR_NULL, "max": NUMBER_OR_NULL})

# docs/run-directory.md, "summary.json": what the writers write (rig/cli/run_command.cpp,
# rig/run/src/in_process_runner.cpp, rig/run/src/bus_runner.cpp, rig/control/src/control_runner.cpp,
# rig/record/src/summary.cpp), as far as report.py and compare.py read it.
SUMMARY = Obj({
    "experiment": TEXT, "kind": TEXT, "status": TEXT, "started_utc": TEXT, "finished_utc": TEXT,
    "duration_s": NUMBER, "cycles": NUMBER, "deadline_misses": NUMBER,
    "mode": TEXT, "time": TEXT, "reason": TEXT, "contact_plan": TEXT,
    "force_tracking_error_n": _STATS,
    "object_position_error_mm": _STATS,
    "object_orientation_error_deg": _STATS,
    "object_estimate_error_mm": _STATS,
    "object_tracking_error_estimated_mm": _STATS,
    "contact_force_error_n": _STATS,
    "ft_measurement_error_n": _STATS,
    "truth": Obj({"cycles": NUMBER, "cycles_without": NUMBER, "source": TEXT, "complete": BOOLEAN, "problem": TEXT,
                  "plant_rows": NUMBER, "signal_rows": NUMBER, "rows_written": NUMBER}),
    "gfo": Obj({"algorithm": TEXT, "solve_time_us": _PERCENTILES,
                "iterations": Obj({"mean": NUMBER_OR_NULL, "max": NUMBER}), "infeasible_cycles": NUMBER}),
    # Per interface on a bus; in process a sentence saying there was none.
    "bus": Either(Obj(each=Obj({"frames": NUMBER, "errors": NUMBER, "drops": NUMBER})), TEXT),
    "faults_injected": Seq(Obj({"type": TEXT})),
    "end": Obj({"phase": TEXT, "cause": TEXT, "fault_finger": NUMBER, "time_s": NUMBER_OR_NULL,
                "object_position_m": Seq(NUMBER_OR_NULL), "fault_at_s": NUMBER_OR_NULL,
                "object_z_at_fault_m": NUMBER_OR_NULL}),
    "problem": Obj({"contacts": NUMBER, "radius_m": NUMBER, "wrench": Seq(NUMBER)}),
    "cases": Seq(Obj({"algorithm": TEXT, "representation": TEXT, "stopping": TEXT, "status": TEXT,
                      "iterations": NUMBER, "final_cost": NUMBER_OR_NULL, "solve_time_us": _PERCENTILES,
                      "forces": Seq(Obj({"contact_frame_n": Seq(NUMBER_OR_NULL)}, required=("contact_frame_n",)))},
                     required=("algorithm", "representation", "stopping", "status"))),
    "paper_table_iii_iterations": Obj(each=NUMBER),
}, required=("experiment", "kind", "status", "started_utc"))  # incomplete_summary() writes these first

# docs/run-directory.md, "events.jsonl" (rig/record/src/events.cpp: t_s is null when not finite).
EVENT = Obj({"t_s": NUMBER_OR_NULL, "kind": TEXT, "source": TEXT, "text": TEXT, "code": NUMBER, "node": NUMBER})


def load_summary(run_dir):
    if not os.path.isdir(run_dir):
        raise RunError(f"{run_dir}: not a directory")
    path = os.path.join(run_dir, "summary.json")
    if not os.path.exists(path) and os.path.exists(path + ".tmp"):
        # The first summary is written as summary.json.tmp and renamed (docs/run-directory.md,
        # "Kill-safety"): a kill before the rename leaves only the temporary, and nothing else.
        raise RunError(f"{run_dir}: a run killed as it started: summary.json.tmp but no summary.json, "
                       "nothing recorded")
    if not os.path.exists(path):
        raise RunError(f"{run_dir}: not a run directory (no summary.json)")
    summary = parse_json(read_text(path), path)
    check_shape(summary, SUMMARY, path, "the top level")
    return summary


def load_events(run_dir):
    """events.jsonl as a list of dicts (none when the file is missing or empty). The recorder
    writes whole lines only, so a line that is not an event is damage, not a torn write to skip;
    the trailing blanks of page padding are JSON whitespace."""
    path = os.path.join(run_dir, "events.jsonl")
    if not os.path.exists(path):
        return []
    lines = read_text(path).split("\n")
    if lines[-1] != "":
        raise RunError(f"{path}: line {len(lines)} is cut short (no newline at its end)")
    events = []
    for number, line in enumerate(lines[:-1], start=1):
        event = parse_json(line, path, number)
        check_shape(event, EVENT, f"{path}: line {number}", "the event")
        events.append(event)
    return events


def load_table(path, labels=()):
    """A CSV of the run as {column: [values]}: the `labels` columns as str (a label written as its
    index stays text), every other column as float (`nan` included); anything else is damage."""
    rows = csv.reader(io.StringIO(read_text(path), newline=""))
    try:
        header = [h.strip() for h in next(rows, [])]
        if not header:
            raise RunError(f"{path}: empty (no header)")
        if len(set(header)) != len(header):
            raise RunError(f"{path}: line 1 names a column twice")
        table = Table(path, ((h, []) for h in header))
        for row in rows:
            if not row:
                continue
            if len(row) != len(header):
                raise RunError(f"{path}: line {rows.line_num} has {len(row)} fields, the header {len(header)}")
            for h, v in zip(header, row):
                # Page padding leaves trailing blanks on some lines (docs/run-directory.md).
                v = v.strip()
                if h in labels:
                    table[h].append(v)
                    continue
                try:
                    table[h].append(float(v))
                except ValueError:
                    raise RunError(f'{path}: line {rows.line_num}, column "{h}": {v[:24]!r} is not a number')
    except csv.Error as e:
        raise RunError(f"{path}: line {rows.line_num} is not CSV ({e})")
    return table


class Table(dict):
    """A run's CSV by column; a column the report needs and the file lacks names the file."""

    def __init__(self, path, columns):
        super().__init__(columns)
        self.path = path

    def __missing__(self, column):
        raise RunError(f'{self.path}: no column "{column}"')


def finite(values):
    return [v for v in values if isinstance(v, float) and math.isfinite(v)]


def fmt(value):
    """How reports print a number: 6 significant digits (report tests compare at 1e-5)."""
    if value is None:
        return "-"
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        if not math.isfinite(value):
            return "-"
        return format(value, ".6g")
    return str(value)


def flat_metrics(summary):
    """The comparable numbers of a summary as an ordered list of (name, value)."""
    out = []
    kind = summary.get("kind")
    for key in ("status", "duration_s", "cycles"):
        if key in summary:
            out.append((key, summary[key]))
    if kind == "optimizer":
        for case in summary.get("cases", []):
            label = f"{case['algorithm']} ({case['representation']}, {case['stopping']})"
            out.append((f"{label} status", case.get("status")))
            out.append((f"{label} iterations", case.get("iterations")))
            out.append((f"{label} final cost", case.get("final_cost")))
            out.append((f"{label} solve time p50 [us]", case.get("solve_time_us", {}).get("p50")))
        return out
    for group, unit in (("force_tracking_error_n", "N"), ("object_position_error_mm", "mm"),
                        ("object_estimate_error_mm", "mm"), ("contact_force_error_n", "N")):
        g = summary.get(group, {})
        for stat in ("max", "rms"):
            if stat in g:
                out.append((f"{group} {stat} [{unit}]", g[stat]))
    gfo = summary.get("gfo", {})
    if gfo:
        out.append(("gfo algorithm", gfo.get("algorithm")))
        for stat in ("p50", "p99", "max"):
            out.append((f"gfo solve time {stat} [us]", gfo.get("solve_time_us", {}).get(stat)))
        for stat in ("mean", "max"):
            out.append((f"gfo iterations {stat}", gfo.get("iterations", {}).get(stat)))
        out.append(("gfo infeasible cycles", gfo.get("infeasible_cycles")))
    if "deadline_misses" in summary:
        out.append(("deadline misses", summary["deadline_misses"]))
    bus = summary.get("bus", {})
    if isinstance(bus, dict):
        for iface, counters in sorted(bus.items()):
            for stat in ("frames", "errors", "drops"):
                out.append((f"bus {iface} {stat}", counters.get(stat)))
    else:  # an in-process run says in words that there was no bus
        out.append(("bus", bus))
    faults = summary.get("faults_injected")
    if faults is not None:
        out.append(("faults injected", len(faults)))
    return out
