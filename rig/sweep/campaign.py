"""A campaign file (docs/campaigns.md) read and expanded into its runs.

Only the standard library, PyYAML and numpy (the random samples' generator) here: no Dask, so the
file can be checked and expanded without a cluster. Every error names the file, the key and its
line, as the experiment reader does:

    rig sweep: lift-mu.yaml: axes.plant.mu (line 9): an empty list has no value to run

What this module refuses: an unknown or duplicate key, an axis without values, a range whose step
is zero or moves away from its end, a sample count or seed that is not a whole number, a key set
twice (in `set`, the axes, the samples and the repeats), and a campaign of more runs than the
limits below. What the keys mean for the experiment (an unknown KEY, a wrong type) is `rig run
--check`'s to say, on every run, before any task starts (sweep.py).
"""
import itertools
import json
import math
import os

import yaml

# More runs than this need --yes: a typo in a range should not start a day of work.
RUNS_WITHOUT_YES = 1000
# More runs than this are refused even with --yes: the plan, the checks and campaign.csv are held
# in memory (about 1 kB per run).
MAX_RUNS = 1_000_000
MODES = ("in-process", "virtual-bus", "bus")
TOP_KEYS = ("campaign", "description", "experiment", "mode", "time_limit_s", "set", "axes", "samples", "repeats")
DISTRIBUTIONS = ("uniform", "log_uniform", "choice")


class CampaignError(Exception):
    """A campaign that cannot be run; the message names the file, the key and the line."""


class _Loader(yaml.SafeLoader):
    """PyYAML's safe loader, refusing a key given twice in a mapping (PyYAML keeps the last)."""


def _construct_mapping(loader, node, deep=False):
    seen = {}
    for key_node, _ in node.value:
        key = loader.construct_object(key_node, deep=deep)
        if key in seen:
            raise CampaignError(f"{loader.name}: {key} (line {key_node.start_mark.line + 1}): given twice "
                                f"(first on line {seen[key] + 1})")
        seen[key] = key_node.start_mark.line
    return yaml.SafeLoader.construct_mapping(loader, node, deep)


_Loader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, _construct_mapping)


def _load(path):
    try:
        with open(path, "r", encoding="utf-8") as f:
            text = f.read()
    except FileNotFoundError:
        raise CampaignError(f"{path}: missing")
    except (OSError, UnicodeDecodeError) as e:
        raise CampaignError(f"{path}: cannot read: {e}")
    loader = _Loader(text)
    loader.name = path
    try:
        node = loader.get_single_node()
        if node is None:
            raise CampaignError(f"{path}: empty (a campaign names its campaign, experiment and axes)")
        lines = {}
        _collect_lines(node, "", lines)
        return loader.construct_document(node), lines
    except yaml.YAMLError as e:
        raise CampaignError(f"{path}: not YAML: {' '.join(str(e).split())}")
    finally:
        loader.dispose()


def _collect_lines(node, prefix, lines):
    """lines[dotted key] = the line of that key in the file (1-based). Axis keys keep their dots."""
    if isinstance(node, yaml.MappingNode):
        for key_node, value_node in node.value:
            key = f"{prefix}{key_node.value}"
            lines[key] = key_node.start_mark.line + 1
            _collect_lines(value_node, key + ".", lines)


class _Reader:
    def __init__(self, path, lines):
        self.path, self.lines = path, lines

    def fail(self, key, message):
        line = self.lines.get(key)
        raise CampaignError(f"{self.path}: {key}{f' (line {line})' if line else ''}: {message}")

    def only_keys(self, value, key, allowed):
        if not isinstance(value, dict):
            self.fail(key, f"must be a mapping (of {', '.join(allowed)})")
        for k in value:
            if k not in allowed:
                self.fail(f"{key}.{k}" if key else str(k), f"unknown key (allowed: {', '.join(allowed)})")

    def number(self, value, key):
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
            self.fail(key, f"must be a finite number, not {value!r}")
        return value

    def whole(self, value, key, least):
        if isinstance(value, bool) or not isinstance(value, int) or value < least:
            self.fail(key, f"must be a whole number >= {least}, not {value!r}")
        return value

    def text(self, value, key):
        if not isinstance(value, str) or not value.strip():
            self.fail(key, "must be a non-empty string")
        return value


def set_value(value):
    """A value as `--set KEY=VALUE` gives it: numbers exactly (repr round-trips a double), lists as
    flow YAML, the rest as text."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return repr(value)
    if isinstance(value, (list, dict)):
        return json.dumps(value)
    return str(value)


def _range_values(r, spec, key):
    r.only_keys(spec, key, ("from", "to", "step", "count"))
    for k in ("from", "to"):
        if k not in spec:
            r.fail(f"{key}", f"a range needs from and to (and step or count)")
    start, stop = r.number(spec["from"], f"{key}.from"), r.number(spec["to"], f"{key}.to")
    if ("step" in spec) == ("count" in spec):
        r.fail(key, "a range needs exactly one of step and count")
    if "count" in spec:
        n = r.whole(spec["count"], f"{key}.count", 2 if start != stop else 1)
        if n > MAX_RUNS:
            r.fail(f"{key}.count", f"more than {MAX_RUNS} values")
        values = [start + (stop - start) * i / (n - 1) for i in range(n)] if n > 1 else [start]
    else:
        step = r.number(spec["step"], f"{key}.step")
        if step == 0:
            r.fail(f"{key}.step", "a zero step never reaches `to`")
        if (stop - start) * step < 0:
            r.fail(f"{key}.step", f"{step} moves away from to ({stop}): the range would be empty")
        # Both ends included; the end is reached within a billionth of a step (0.1 steps add up).
        n = math.floor((stop - start) / step + 1e-9) + 1
        if n > MAX_RUNS:
            r.fail(f"{key}.step", f"{n} values: more than {MAX_RUNS}")
        values = [start + i * step for i in range(n)]
    # Short decimals for short ranges (0.2 + 0.1 * 3 is 0.5, not 0.5000000000000001); integers stay.
    if all(isinstance(v, int) for v in (spec["from"], spec["to"], spec.get("step", 1))) and "count" not in spec:
        return [int(v) for v in values]
    return [float(f"{v:.12g}") for v in values]


def _axis_values(r, value, key):
    if isinstance(value, list):
        if not value:
            r.fail(key, "an empty list has no value to run")
        return value
    if isinstance(value, dict):
        return _range_values(r, value, key)
    r.fail(key, "must be a list of values or a range {from, to, step | count}")


def _samples(r, spec):
    r.only_keys(spec, "samples", ("count", "seed", "axes"))
    for k in ("count", "seed", "axes"):
        if k not in spec:
            r.fail("samples", f"needs {k}")
    count = r.whole(spec["count"], "samples.count", 1)
    if count > MAX_RUNS:
        r.fail("samples.count", f"more than {MAX_RUNS} samples")
    seed = r.whole(spec["seed"], "samples.seed", 0)
    axes = spec["axes"]
    if not isinstance(axes, dict) or not axes:
        r.fail("samples.axes", "must map at least one key to its distribution")
    draws = []
    for key, dist in axes.items():
        k = f"samples.axes.{key}"
        if not isinstance(dist, dict) or len(dist) != 1 or next(iter(dist)) not in DISTRIBUTIONS:
            r.fail(k, f"must be one of {{{': ..., '.join(DISTRIBUTIONS)}: ...}}")
        (kind, args), = dist.items()
        if kind == "choice":
            if not isinstance(args, list) or not args:
                r.fail(f"{k}.choice", "must be a non-empty list")
        else:
            if not isinstance(args, list) or len(args) != 2:
                r.fail(f"{k}.{kind}", "must be [low, high]")
            lo, hi = (r.number(a, f"{k}.{kind}") for a in args)
            if not lo < hi:
                r.fail(f"{k}.{kind}", f"low ({lo}) must be below high ({hi})")
            if kind == "log_uniform" and lo <= 0:
                r.fail(f"{k}.{kind}", "log_uniform needs low > 0")
        draws.append((str(key), kind, args))
    import numpy  # only where a campaign samples

    rng = numpy.random.default_rng(seed)
    rows = []
    for _ in range(count):
        row = []
        for key, kind, args in draws:  # in file order: the same seed gives the same samples
            if kind == "uniform":
                row.append((key, float(rng.uniform(args[0], args[1]))))
            elif kind == "log_uniform":
                row.append((key, float(math.exp(rng.uniform(math.log(args[0]), math.log(args[1]))))))
            else:
                row.append((key, args[int(rng.integers(len(args)))]))
        rows.append(row)
    return [key for key, _, _ in draws], rows


def read_campaign(path):
    """The campaign at `path` as a dict: name, description, experiment (an absolute path), mode,
    time_limit_s, set [(key, value)], axes [(key, [values])], sample_keys, samples [[(key, value)]],
    repeat_key, seeds. Raises CampaignError."""
    data, lines = _load(path)
    r = _Reader(path, lines)
    if not isinstance(data, dict):
        raise CampaignError(f"{path}: must be a mapping ({', '.join(TOP_KEYS)})")
    r.only_keys(data, "", TOP_KEYS)
    for k in ("campaign", "experiment"):
        if k not in data:
            raise CampaignError(f"{path}: {k}: missing")
    c = {"name": r.text(data["campaign"], "campaign"), "description": data.get("description", "")}
    if not all(ch.isalnum() or ch in "-_." for ch in c["name"]):
        r.fail("campaign", "letters, digits, '-', '_' and '.' only (it names the campaign's directory)")
    experiment = r.text(data["experiment"], "experiment")
    c["experiment"] = os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(path)), experiment))
    if not os.path.isfile(c["experiment"]):
        r.fail("experiment", f"{c['experiment']}: no such file (a path relative to the campaign file)")
    c["mode"] = data.get("mode", "in-process")
    if c["mode"] not in MODES:
        r.fail("mode", f"must be one of {', '.join(MODES)}, not {c['mode']!r}")
    c["time_limit_s"] = r.number(data.get("time_limit_s", 600), "time_limit_s")
    if c["time_limit_s"] <= 0:
        r.fail("time_limit_s", "must be > 0")
    owner = {}

    def claim(key, where):
        if key in owner:
            r.fail(where, f"{key} is also set by {owner[key]}: a key has one source")
        owner[key] = where

    fixed = data.get("set", {})
    if not isinstance(fixed, dict):
        r.fail("set", "must map keys to values")
    c["set"] = []
    for key, value in fixed.items():
        claim(str(key), f"set.{key}")
        c["set"].append((str(key), value))
    axes = data.get("axes", {})
    if not isinstance(axes, dict):
        r.fail("axes", "must map keys to their values")
    c["axes"] = []
    for key, value in axes.items():
        claim(str(key), f"axes.{key}")
        c["axes"].append((str(key), _axis_values(r, value, f"axes.{key}")))
    c["sample_keys"], c["samples"] = [], []
    if "samples" in data:
        c["sample_keys"], c["samples"] = _samples(r, data["samples"])
        for key in c["sample_keys"]:
            claim(key, f"samples.axes.{key}")
    c["repeat_key"], c["seeds"] = None, []
    if "repeats" in data:
        rep = data["repeats"]
        r.only_keys(rep, "repeats", ("key", "seeds", "count"))
        if "key" not in rep:
            r.fail("repeats", "needs key (the experiment's seed key)")
        c["repeat_key"] = r.text(rep["key"], "repeats.key")
        claim(c["repeat_key"], "repeats.key")
        if ("seeds" in rep) == ("count" in rep):
            r.fail("repeats", "needs exactly one of seeds (a list) and count (seeds 1 to count)")
        if "seeds" in rep:
            if not isinstance(rep["seeds"], list) or not rep["seeds"]:
                r.fail("repeats.seeds", "must be a non-empty list")
            c["seeds"] = [r.whole(s, "repeats.seeds", 0) for s in rep["seeds"]]
        else:
            c["seeds"] = list(range(1, r.whole(rep["count"], "repeats.count", 1) + 1))
    if not c["axes"] and not c["samples"] and not c["seeds"]:
        r.fail("axes", "a campaign needs axes, samples or repeats: what varies between its runs?")
    return c


def run_count(c):
    n = 1
    for _, values in c["axes"]:
        n *= len(values)
    return n * max(1, len(c["samples"])) * max(1, len(c["seeds"]))


def parameter_keys(c):
    """The columns that vary, in order: the axes, the sampled keys, the repeat key."""
    return [k for k, _ in c["axes"]] + c["sample_keys"] + ([c["repeat_key"]] if c["repeat_key"] else [])


def expand(c):
    """The runs: a list of [(key, value)], every combination of the axes (the last axis fastest),
    crossed with the samples, crossed with the seeds. The fixed `set` is not in them."""
    grid = itertools.product(*[[(key, v) for v in values] for key, values in c["axes"]])
    samples = c["samples"] or [[]]
    seeds = [[(c["repeat_key"], s)] for s in c["seeds"]] or [[]]
    return [list(g) + list(s) + list(rep) for g in grid for s in samples for rep in seeds]


def resolved_text(c, runs):
    """The campaign as it was expanded, for the campaign directory's campaign.yaml."""
    doc = {
        "campaign": c["name"],
        "description": c["description"],
        "experiment": c["experiment"],
        "mode": c["mode"],
        "time_limit_s": c["time_limit_s"],
        "set": {k: v for k, v in c["set"]},
        "axes": {k: v for k, v in c["axes"]},
        "runs": len(runs),
        # campaign.csv's parameter columns, and which of them repeats the runs over seeds (the
        # report draws the spread over it).
        "parameters": parameter_keys(c),
        "repeat_key": c["repeat_key"],
    }
    if c["samples"]:
        doc["samples"] = [{k: v for k, v in s} for s in c["samples"]]
    if c["repeat_key"]:
        doc["repeats"] = {"key": c["repeat_key"], "seeds": c["seeds"]}
    return ("# the campaign as rig sweep expanded it: every axis's values listed\n" +
            yaml.safe_dump(doc, sort_keys=False, default_flow_style=None, width=110))
