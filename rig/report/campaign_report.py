"""rig report CAMPAIGN_DIR: the maps of a campaign (rig sweep's directory, docs/campaigns.md).

From campaign.csv (one row per run) and campaign.yaml (the axes, the repeat key):
- each metric against each axis: the mean over the runs at each value, and the spread (min to
  max) over the other axes and the seeds;
- for each pair of axes, a heatmap of each limit metric (mean over the rest) and of the share of
  runs that pass;
- pass/fail against the paper's limits (Section VIII: force error < 1.0 N, object position error
  < 1.0 mm), a run passing only when it also completed;
- report.md: the counts, the figures, a table of every run.

The metrics are the runs' own summaries, graded against the plant's truth (docs/run-directory.md):
nothing here is recomputed.
"""
import csv
import math
import os

import runlib

# The paper's limits for its hand experiments (the lift and the regrasp: Figs. 15 and 19).
LIMITS = {"force_tracking_error_n.max": 1.0, "object_position_error_mm.max": 1.0}
METRICS = [
    ("force_tracking_error_n.max", "force error max [N] (vs truth)"),
    ("object_position_error_mm.max", "object position error max [mm] (truth)"),
    ("object_orientation_error_deg.max", "object orientation error max [deg] (truth)"),
    ("contact_force_error_n.max", "contact force error max [N]"),
    ("slip_speed_m_s.max", "slip speed max [m/s] (truth)"),
    ("object_estimate_error_mm.max", "controller's estimate error max [mm]"),
    ("gfo.iterations.mean", "optimizer iterations (mean)"),
]
MAX_HEATMAP_PAIRS = 6


def _number(text):
    try:
        v = float(text)
    except (TypeError, ValueError):
        return None
    return v if math.isfinite(v) else None


def load_campaign(directory):
    import yaml  # python3-yaml, which rig sweep needs too

    path = os.path.join(directory, "campaign.csv")
    text = runlib.read_text(path)
    rows = list(csv.DictReader(text.splitlines()))
    meta_path = os.path.join(directory, "campaign.yaml")
    try:
        meta = yaml.safe_load(runlib.read_text(meta_path))
    except yaml.YAMLError as e:
        raise runlib.RunError(f"{meta_path}: not YAML: {' '.join(str(e).split())}")
    if not isinstance(meta, dict) or "parameters" not in meta:
        raise runlib.RunError(f"{meta_path}: no parameters list (written by an older rig sweep?)")
    for i, row in enumerate(rows):
        for key in ["run", "status", *meta["parameters"]]:
            if key not in row:
                raise runlib.RunError(f"{path}: row {i + 2} has no column {key}")
    return meta, rows


def passes(row):
    if row["status"] != "completed":
        return False
    for key, limit in LIMITS.items():
        v = _number(row.get(key))
        if v is None or not v < limit:
            return False
    return True


def _axis_positions(values):
    """x positions for an axis's values: the numbers themselves, or 0..n-1 for names."""
    numbers = [_number(v) for v in values]
    if all(n is not None for n in numbers):
        return numbers, None
    return list(range(len(values))), values


def _values_in_order(rows, key):
    seen = []
    for r in rows:
        if r[key] not in seen:
            seen.append(r[key])
    numbers = [_number(v) for v in seen]
    if all(n is not None for n in numbers):
        return [v for _, v in sorted(zip(numbers, seen))]
    return seen


def plot_campaign(meta, rows, out_dir, plt, matplotlib):
    written = []
    axes = [k for k in meta["parameters"] if k != meta.get("repeat_key")]
    metrics = [(k, label) for k, label in METRICS if any(_number(r.get(k)) is not None for r in rows)]
    for key in axes:
        values = _values_in_order(rows, key)
        if len(values) < 2:
            continue
        xs, names = _axis_positions(values)
        columns = 4
        rows_of_panels = (len(metrics) + 1 + columns - 1) // columns
        fig, grid = plt.subplots(rows_of_panels, columns, figsize=(3.2 * columns, 2.9 * rows_of_panels), squeeze=False)
        panels = [ax for line in grid for ax in line]
        for ax in panels[len(metrics) + 1:]:
            ax.set_visible(False)
        for ax, (metric, label) in zip(panels, metrics):
            means, lows, highs = [], [], []
            for v in values:
                got = [_number(r.get(metric)) for r in rows if r[key] == v]
                got = [g for g in got if g is not None]
                means.append(sum(got) / len(got) if got else math.nan)
                lows.append(min(got) if got else math.nan)
                highs.append(max(got) if got else math.nan)
            ax.fill_between(xs, lows, highs, color="tab:blue", alpha=0.2, label="min to max")
            ax.plot(xs, means, "o-", color="tab:blue", markersize=3, label="mean")
            finite = [v for v in lows + highs if math.isfinite(v)]
            if finite and min(finite) > 0 and max(finite) / min(finite) > 100:
                ax.set_yscale("log")  # a held grasp's 0.1 mm beside a dropped object's metres
            if metric in LIMITS:
                ax.axhline(LIMITS[metric], color="tab:red", linestyle="--", linewidth=1.0, label="paper's limit")
            ax.set_title(label, fontsize=8)
            ax.set_xlabel(key, fontsize=8)
            ax.tick_params(labelsize=7)
            if names:
                ax.set_xticks(xs)
                ax.set_xticklabels(names, rotation=30, fontsize=6)
        ax = panels[len(metrics)]
        share = [sum(passes(r) for r in rows if r[key] == v) / max(1, sum(r[key] == v for r in rows)) for v in values]
        ax.bar(range(len(values)), share, color="tab:green")
        ax.set_xticks(range(len(values)))
        ax.set_xticklabels(values, rotation=30, fontsize=6)
        ax.set_ylim(0, 1.05)
        ax.set_title("share of runs within the paper's limits", fontsize=8)
        ax.set_xlabel(key, fontsize=8)
        panels[0].legend(fontsize=6)
        fig.tight_layout()
        name = f"axis-{key}.png"
        fig.savefig(os.path.join(out_dir, name), dpi=110)
        plt.close(fig)
        written.append((name, f"each metric against {key} (mean, spread over the other axes"
                              f"{' and the seeds' if meta.get('repeat_key') else ''})"))
    pairs = [(a, b) for i, a in enumerate(axes) for b in axes[i + 1:]
             if len(_values_in_order(rows, a)) >= 2 and len(_values_in_order(rows, b)) >= 2][:MAX_HEATMAP_PAIRS]
    for a, b in pairs:
        va, vb = _values_in_order(rows, a), _values_in_order(rows, b)
        panels = [(m, label) for m, label in metrics if m in LIMITS] + [("pass", "share within the paper's limits")]
        fig, grid = plt.subplots(1, len(panels), figsize=(4.2 * len(panels), 3.6), squeeze=False)
        for ax, (metric, label) in zip(grid[0], panels):
            cells = []
            for y in vb:
                line = []
                for x in va:
                    group = [r for r in rows if r[a] == x and r[b] == y]
                    if metric == "pass":
                        line.append(sum(passes(r) for r in group) / len(group) if group else math.nan)
                    else:
                        got = [g for g in (_number(r.get(metric)) for r in group) if g is not None]
                        line.append(sum(got) / len(got) if got else math.nan)
                cells.append(line)
            flat = [v for line in cells for v in line if math.isfinite(v)]
            # Errors span decades (a held grasp's 0.1 mm, a dropped object's metres): log colours.
            norm = None
            if metric != "pass" and flat and min(flat) > 0 and max(flat) / min(flat) > 100:
                norm = matplotlib.colors.LogNorm(vmin=min(flat), vmax=max(flat))
            image = ax.imshow(cells, origin="lower", aspect="auto", norm=norm,
                              cmap="RdYlGn" if metric == "pass" else "viridis_r")
            fig.colorbar(image, ax=ax)
            ax.set_xticks(range(len(va)))
            ax.set_xticklabels(va, rotation=30, fontsize=6)
            ax.set_yticks(range(len(vb)))
            ax.set_yticklabels(vb, fontsize=6)
            ax.set_xlabel(a, fontsize=8)
            ax.set_ylabel(b, fontsize=8)
            ax.set_title(label, fontsize=8)
        fig.tight_layout()
        name = f"map-{a}-{b}.png"
        fig.savefig(os.path.join(out_dir, name), dpi=110)
        plt.close(fig)
        written.append((name, f"{b} against {a}: the limit metrics (mean over the rest) and the share that passes"))
    return written


def campaign_markdown(meta, rows, written, directory):
    keys = meta["parameters"]
    status = {}
    for r in rows:
        status[r["status"]] = status.get(r["status"], 0) + 1
    passed = sum(passes(r) for r in rows)
    lines = [f"# Campaign {meta.get('campaign')}", "", str(meta.get("description") or "").strip(), "",
             f"- directory: `{directory}`", f"- base experiment: `{meta.get('experiment')}` ({meta.get('mode')})",
             f"- runs: {len(rows)} ({', '.join(f'{v} {k}' for k, v in sorted(status.items()))})",
             f"- within the paper's limits (completed, force error max < {LIMITS['force_tracking_error_n.max']} N, "
             f"object position error max < {LIMITS['object_position_error_mm.max']} mm, both against the "
             f"plant's truth): {passed} of {len(rows)}", ""]
    for name, caption in written:
        lines += [f"![{caption}]({name})", "", f"*{caption}*", ""]
    shown = [k for k, _ in METRICS[:3]]
    lines += ["| run | " + " | ".join(keys) + " | status | " + " | ".join(shown) + " | pass |",
              "|---" * (len(keys) + len(shown) + 3) + "|"]
    for r in rows:
        lines.append(f"| {r['run']} | " + " | ".join(r[k] for k in keys) + f" | {r['status']} | " +
                     " | ".join(runlib.fmt(_number(r.get(k))) for k in shown) + f" | {'yes' if passes(r) else 'no'} |")
    return lines
