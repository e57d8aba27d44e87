#!/usr/bin/python3
"""rig report RUN_DIR: the paper's figures from a run, one PNG per figure, and report.md.
(rig report CAMPAIGN_DIR: a campaign's maps, campaign_report.py.)

Optimizer runs (paper-simulation): for every algorithm, representation and stopping rule, the
cost, best step size and Tr((P(k+1) - P(k))^2) per iteration (the paper's Figs. 4, 6, 8, 10, 13)
and the finger forces per iteration (Figs. 5, 7, 9, 11, 14), with a table of iterations beside
the paper's Table III. Manipulation runs: each finger's z-force, desired and measured (Fig. 15),
the object's trajectory and its error (Fig. 19) and, where the run recorded contact coordinates,
each finger's desired and actual contact coordinates (Figs. 16-18); runs on the in-process bus
(timing.csv) also the latency histograms and the per-cycle timeline with the misses marked.
"""
import argparse
import math
import os
import sys

sys.dont_write_bytecode = True  # no __pycache__ in the source tree, which rig runs from

import runlib  # noqa: E402

try:
    import matplotlib

    matplotlib.use("Agg")  # files only, no display
    import matplotlib.pyplot as plt
except ImportError as e:  # one line, as every other failure of rig report
    print(f"rig report: needs matplotlib for {sys.executable} (Debian: python3-matplotlib): {e}", file=sys.stderr)
    sys.exit(1)

PAPER_FIGURES = {  # algorithm -> (convergence figure, forces figure) in the paper
    "dikin-euclidean": (4, 5),
    "dikin-riemannian": (6, 7),
    "newton-estimated": (8, 9),
    "newton-recursive": (10, 11),
    "interior-point": (13, 14),
}
PAPER_NAMES = {
    "dikin-euclidean": "Algorithm 1 (Dikin, Euclidean gradient)",
    "dikin-riemannian": "Algorithm 2 (Dikin, Riemannian gradient)",
    "newton-estimated": "Algorithm 3 (Newton, estimated step)",
    "newton-recursive": "Algorithm 4 (Newton, recursive step)",
    "interior-point": "Algorithm 5 (interior point)",
    "dual-newton": "dual Newton (not in the paper)",
}
DPI = 110
CASE_LABELS = ("algorithm", "representation", "stopping")  # the word columns of iterations.csv, step_recursion.csv


def save(fig, out_dir, name, written):
    path = os.path.join(out_dir, name)
    fig.tight_layout()
    fig.savefig(path, dpi=DPI)
    plt.close(fig)
    written.append(name)


def mm(metres):
    """A length in metres as report.md prints it in mm (null, a length that was not finite: "-")."""
    return runlib.fmt(None if metres is None else 1000 * metres)


def positive_or_none(values):
    return [v if (isinstance(v, float) and math.isfinite(v) and v > 0) else float("nan") for v in values]


# --------------------------------------------------------------------------------------------
# Optimizer runs


def optimizer_cases(table):
    cases = {}
    n = len(table["iteration"])
    for i in range(n):
        key = (table["algorithm"][i], table["representation"][i], table["stopping"][i])
        cases.setdefault(key, []).append(i)
    return cases


def figure_names(algorithm, representation, stopping):
    suffix = f"{algorithm}-{representation}-{stopping}.png"
    if algorithm in PAPER_FIGURES:
        conv, forces = PAPER_FIGURES[algorithm]
        return f"fig{conv:02d}-convergence-{suffix}", f"fig{forces:02d}-forces-{suffix}"
    return f"extra-convergence-{suffix}", f"extra-forces-{suffix}"


def plot_optimizer(summary, table, out_dir):
    written = []
    figures = {}
    for (algorithm, representation, stopping), rows in optimizer_cases(table).items():
        k = [table["iteration"][i] for i in rows]
        title = f"{PAPER_NAMES.get(algorithm, algorithm)}, {representation.upper()}, {stopping} tolerance"
        conv_name, forces_name = figure_names(algorithm, representation, stopping)

        fig, axes = plt.subplots(3, 1, figsize=(6.4, 7.2), sharex=True)
        fig.suptitle(title, fontsize=10)
        axes[0].plot(k, [table["cost"][i] for i in rows], "o-")
        axes[0].set_ylabel("(a) cost Phi(P(k)) [-]")
        # The last row is the solution: no step was taken from it.
        steps = [table["step"][i] for i in rows]
        axes[1].plot(k, steps, "s-", color="tab:orange")
        axes[1].set_ylabel("(b) best step size alpha_k [-]")
        delta = positive_or_none([table["delta_p2"][i] for i in rows])
        if runlib.finite(delta):
            axes[2].semilogy(k, delta, "^-", color="tab:green")
        axes[2].set_ylabel("(c) Tr((P(k+1)-P(k))^2) [N^2]")
        axes[2].set_xlabel("iteration k")
        for ax in axes:
            ax.grid(True, alpha=0.3)
            ax.xaxis.set_major_locator(matplotlib.ticker.MaxNLocator(integer=True))
        save(fig, out_dir, conv_name, written)

        fig, axes = plt.subplots(3, 1, figsize=(6.4, 7.2), sharex=True)
        fig.suptitle(title + ": finger forces", fontsize=10)
        for f in range(3):
            ax = axes[f]
            for axis, style in (("x", "o-"), ("y", "s-"), ("z", "^-")):
                column = f"finger{f + 1}_force_{axis}_n"
                values = [table[column][i] for i in rows]
                if runlib.finite(values):
                    ax.plot(k, values, style, label=f"x_{f + 1}{axis}" + (" (normal)" if axis == "z" else ""))
            ax.set_ylabel(f"({'abc'[f]}) finger {f + 1} force [N]")
            ax.grid(True, alpha=0.3)
            ax.legend(fontsize=7, loc="best")
            ax.xaxis.set_major_locator(matplotlib.ticker.MaxNLocator(integer=True))
        axes[2].set_xlabel("iteration k (contact frame: x, y tangential, z normal)")
        save(fig, out_dir, forces_name, written)
        figures[(algorithm, representation, stopping)] = (conv_name, forces_name)
    return written, figures


def plot_step_recursion(table, out_dir):
    """Fig. 12: alpha_1(l) and lambda_1(l), Algorithm 4's inner recursion in the first step."""
    written = []
    n = len(table["iteration"])
    cases = {}
    for i in range(n):
        if table["iteration"][i] == 0:
            cases.setdefault((table["representation"][i], table["stopping"][i]), []).append(i)
    for (representation, stopping), rows in cases.items():
        l = [table["inner"][i] for i in rows]
        fig, axes = plt.subplots(2, 1, figsize=(6.4, 5.6), sharex=True)
        fig.suptitle(f"Algorithm 4, {representation.upper()}, {stopping} tolerance: the first step's recursion",
                     fontsize=10)
        axes[0].plot(l, [table["alpha"][i] for i in rows], "o-")
        axes[0].set_ylabel("(a) alpha_1(l) [-]")
        axes[1].plot(l, [table["lambda"][i] for i in rows], "s-", color="tab:orange")
        axes[1].set_ylabel("(b) lambda_1(l) [-]")
        axes[1].set_xlabel("term l of the recursion (l = -1: alpha = 0)")
        for ax in axes:
            ax.grid(True, alpha=0.3)
            ax.xaxis.set_major_locator(matplotlib.ticker.MaxNLocator(integer=True))
        save(fig, out_dir, f"fig12-step-recursion-{representation}-{stopping}.png", written)
    return written


def optimizer_markdown(summary, figures, run_dir, recursion_figures=()):
    paper = summary.get("paper_table_iii_iterations", {})
    lines = [f"# {summary.get('experiment')}: report", ""]
    lines += status_lines(summary, run_dir)
    problem = summary.get("problem", {})
    if problem:
        lines += [f"Problem: {problem.get('contacts')} contacts on a sphere of radius "
                  f"{mm(problem.get('radius_m'))} mm, "
                  f"wrench f_o = {problem.get('wrench')} (N, N m).", ""]
    lines += ["## Iterations, cost and time per algorithm", "",
              "| algorithm | representation | stopping | status | iterations | paper Table III | "
              "final cost | solve time p50 [us] | p99 [us] |",
              "|---|---|---|---|---|---|---|---|---|"]
    for case in summary.get("cases", []):
        t = case.get("solve_time_us", {})
        lines.append(
            f"| {case['algorithm']} | {case['representation']} | {case['stopping']} | {case['status']} | "
            f"{runlib.fmt(case.get('iterations'))} | {runlib.fmt(paper.get(case['algorithm']))} | "
            f"{runlib.fmt(case.get('final_cost'))} | {runlib.fmt(t.get('p50'))} | {runlib.fmt(t.get('p99'))} |")
    lines += ["", "The paper's Table III counts iterations under its own stopping rule (Table II), "
              "from an initial force it does not give; see docs/gfo.md for why the counts differ.", ""]
    lines += ["## Final forces (contact frame: x, y tangential, z normal) [N]", "",
              "| algorithm | representation | stopping | finger 1 | finger 2 | finger 3 |", "|---|---|---|---|---|---|"]
    for case in summary.get("cases", []):
        cells = []
        for force in case.get("forces", []):
            components = ("-" if v is None else format(v, ".4f") for v in force["contact_frame_n"])
            cells.append("(" + ", ".join(components) + ")")
        while len(cells) < 3:
            cells.append("-")
        lines.append(f"| {case['algorithm']} | {case['representation']} | {case['stopping']} | "
                     + " | ".join(cells[:3]) + " |")
    lines += ["", "## Figures", ""]
    for name in recursion_figures:
        lines += [f"![Fig. 12: Algorithm 4's first-step recursion]({name})", ""]
    for (algorithm, representation, stopping), (conv, forces) in figures.items():
        lines += [f"### {PAPER_NAMES.get(algorithm, algorithm)}, {representation.upper()}, {stopping}", "",
                  f"![cost, step size, Tr(dP^2)]({conv})", "", f"![finger forces]({forces})", ""]
    return lines


# --------------------------------------------------------------------------------------------
# Manipulation runs


def phase_marks(events):
    """(time, label, colour) for the controller's phase changes and the faults injected."""
    marks = []
    for e in events:
        text = e.get("text", "").strip()
        t = e.get("t_s", 0.0)
        if t is None:  # the recorder's null for a time that was not finite: nowhere to draw it
            continue
        if e.get("kind") == "state_change" and e.get("source") == "controller" and "->" in text:
            to = text.split("->")[-1].strip()
            if to in ("manipulating", "holding", "fault"):
                marks.append((t, to, "tab:red" if to == "fault" else "0.45"))
        elif e.get("kind") == "fault_injected":
            marks.append((t, f"{e.get('source', '')} fault injected", "tab:purple"))
    return marks


def draw_marks(axes, marks, label_top=True):
    """Dotted lines at the marks; their labels above the first axes (marks at one time share one)."""
    labels = {}
    for t, label, colour in marks:
        for ax in axes:
            ax.axvline(t, color=colour, linestyle=":", linewidth=0.9)
        key = round(t, 6)
        text, first_colour = labels.get(key, ("", colour))
        labels[key] = ((text + " / " if text else "") + label, first_colour)
    if label_top and len(axes) > 0:
        for t, (text, colour) in labels.items():
            axes[0].annotate(text, (t, 1.0), xycoords=("data", "axes fraction"), xytext=(2, 2),
                             textcoords="offset points", fontsize=6, color=colour, annotation_clip=False)


def padded_limits(values, minimum_span):
    """y limits around the finite values, at least minimum_span wide."""
    v = runlib.finite(values)
    if not v:
        return None
    low, high = min(v), max(v)
    span = max(high - low, minimum_span)
    middle = 0.5 * (low + high)
    return middle - 0.6 * span, middle + 0.6 * span


def joined_truth(table, truth):
    """plant.csv's columns on signals.csv's rows, joined by sync ({column: [values]}, nan where the
    plant has no row for a cycle's sync); None without a plant record."""
    if truth is None:
        return None
    where = {int(s): i for i, s in enumerate(truth["sync"]) if math.isfinite(s)}
    rows = [where.get(int(s)) if math.isfinite(s) else None for s in table["sync"]]
    return {name: [values[i] if i is not None else math.nan for i in rows] for name, values in truth.items()}


def plot_manipulation(summary, table, out_dir, run_dir=None, truth=None):
    written = []
    t = table["time_s"]
    truth = joined_truth(table, truth)
    marks = phase_marks(runlib.load_events(run_dir)) if run_dir else []
    settle = summary.get("force_tracking_error_n", {}).get("from_s", 0.5)
    after = [i for i, ti in enumerate(t) if ti >= settle]

    # Fig. 15: each finger's z (normal) force, desired and measured. The y range is that of the
    # tracking (t >= from_s): the first grasp's transient from the initial squeeze would
    # otherwise flatten the curves the figure is about; it is noted, not hidden silently.
    fig, axes = plt.subplots(3, 1, figsize=(7.0, 7.6), sharex=True)
    fig.suptitle("Fig. 15: trajectory tracking of the normal contact forces f_zi", fontsize=10)
    for f in range(3):
        ax = axes[f]
        desired = table[f"finger{f + 1}_force_desired_z_n"]
        measured = table[f"finger{f + 1}_force_z_n"]
        ax.plot(t, measured, "-", color="tab:orange", linewidth=0.8, label="measured (F/T sensor)")
        if truth is not None:
            ax.plot(t, truth[f"finger{f + 1}_force_z_n"], "-", color="tab:green", linewidth=0.8,
                    label="true (plant)")
        ax.plot(t, desired, "--", color="tab:blue", linewidth=1.4, label="desired (optimizer)", zorder=3)
        limits = padded_limits([desired[i] for i in after] + [measured[i] for i in after], 0.5)
        if limits:
            ax.set_ylim(*limits)
            early = runlib.finite([measured[i] for i in range(len(t)) if t[i] < settle])
            if early and (max(early) > limits[1] or min(early) < limits[0]):
                ax.annotate(f"t < {runlib.fmt(settle)} s: first grasp, off scale ({runlib.fmt(min(early))} to "
                            f"{runlib.fmt(max(early))} N)", (0.01, 0.04), xycoords="axes fraction", fontsize=6,
                            color="0.35")
        missing = sum(1 for i in after if not math.isfinite(measured[i]))
        if missing:
            ax.annotate(f"measured not used in {missing} cycles (sensor lost or stale)", (0.99, 0.04),
                        xycoords="axes fraction", ha="right", fontsize=6, color="tab:red")
        ax.set_ylabel(f"({'abc'[f]}) f_z{f + 1} [N]")
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=7, loc="upper right")
    draw_marks(axes, marks)
    force = summary.get("force_tracking_error_n", {})
    axes[2].set_xlabel(f"time [s]    (|x_d - x| after {runlib.fmt(settle)} s: max {runlib.fmt(force.get('max'))} N, "
                       f"rms {runlib.fmt(force.get('rms'))} N; paper: < 1.0 N)")
    save(fig, out_dir, "fig15-finger-z-forces.png", written)

    # Fig. 19: the object's trajectory and its error. The axes the object moves along get their
    # own panel; the others (which it should hold) another, at their own (mm) scale.
    fig, axes = plt.subplots(3, 1, figsize=(7.0, 8.0), sharex=True)
    fig.suptitle("Fig. 19: object trajectory tracking (palm frame)", fontsize=10)
    colours = {"x": "tab:blue", "y": "tab:orange", "z": "tab:green"}
    spans = {}
    for axis in "xyz":
        d = runlib.finite(table[f"object_desired_{axis}_m"])
        spans[axis] = (max(d) - min(d)) if d else 0.0
    moving = [a for a in "xyz" if spans[a] > 1e-3] or [max("xyz", key=lambda a: spans[a])]
    still = [a for a in "xyz" if a not in moving]
    for panel, group in ((0, moving), (1, still)):
        for axis in group:
            desired = [1000 * v for v in table[f"object_desired_{axis}_m"]]
            estimate = [1000 * v for v in table[f"object_estimate_{axis}_m"]]
            if truth is not None:
                axes[panel].plot(t, [1000 * v for v in truth[f"object_{axis}_m"]], "-", color=colours[axis],
                                 linewidth=1.0, label=f"{axis} true (plant)")
            axes[panel].plot(t, estimate, ":", color=colours[axis], linewidth=1.0, label=f"{axis} estimate")
            axes[panel].plot(t, desired, "--", color="k", linewidth=0.9, label=f"{axis} desired", zorder=3)
        if group:  # an object moving along all three axes leaves panel (b) empty
            axes[panel].legend(fontsize=7, ncol=2, loc="best")
    axes[0].set_ylabel(f"(a) {', '.join(moving)} [mm]")
    axes[1].set_ylabel(f"(b) {', '.join(still) or '-'} [mm]")
    def distance_mm(a, a_prefix, b, b_prefix, i):
        # hypot, not a sum of squares: a huge (damaged) value gives inf, not an OverflowError.
        return 1000 * math.hypot(*(a[f"{a_prefix}_{x}_m"][i] - b[f"{b_prefix}_{x}_m"][i] for x in "xyz"))
    if truth is not None:
        axes[2].plot(t, [distance_mm(table, "object_desired", truth, "object", i) for i in range(len(t))], "-",
                     color="tab:red", label="|p_d - p_true| (tracking)")
        axes[2].plot(t, [distance_mm(table, "object_estimate", truth, "object", i) for i in range(len(t))], ":",
                     color="tab:purple", label="|p_estimate - p_true| (the estimate's error)")
        axes[2].legend(fontsize=7, loc="best")
        axes[2].set_ylabel("(c) error [mm]")
        position = summary.get("object_position_error_mm", {})
        axes[2].set_xlabel(f"time [s]    (against the plant's truth: max {runlib.fmt(position.get('max'))} mm, "
                           f"rms {runlib.fmt(position.get('rms'))} mm; paper: < 1.0 mm)")
    else:
        axes[2].plot(t, [distance_mm(table, "object_desired", table, "object_estimate", i) for i in range(len(t))],
                     "-", color="tab:red")
        axes[2].set_ylabel("(c) |p_d - p_estimate| [mm]")
        axes[2].annotate("no plant.csv: the controller's own estimate, not the truth", (0.99, 0.9),
                         xycoords="axes fraction", ha="right", fontsize=7, color="tab:red")
        tracking = summary.get("object_tracking_error_estimated_mm", {})
        axes[2].set_xlabel(f"time [s]    (against the estimate: max {runlib.fmt(tracking.get('max'))} mm)")
    for ax in axes:
        ax.grid(True, alpha=0.3)
    draw_marks(axes, marks)
    save(fig, out_dir, "fig19-object-trajectory.png", written)

    # Figs. 16-18: contact coordinates, when the run planned them to move (the regrasp); a run
    # that holds its contacts (the lift) has nothing to track there, as in the paper. The
    # summary's contact_plan says which; without it, whether the desired coordinates move.
    planned = []
    for f in range(3):
        for c in ("object_u", "object_v"):
            planned += [max(v) - min(v) for v in [runlib.finite(table[f"finger{f + 1}_{c}_desired_rad"])] if v]
    plan = summary.get("contact_plan")  # "regrasp" or "hold" (rig run --in-process says which)
    if plan == "regrasp" or (plan is None and planned and max(planned) > 1e-3):
        for f in range(3):
            p = f"finger{f + 1}_"
            fig, axes = plt.subplots(3, 2, figsize=(9.0, 7.6), sharex=True)
            fig.suptitle(f"Fig. {16 + f}: finger {f + 1} contact coordinates, desired (dashed) and actual", fontsize=10)
            panels = (("object_u", "(a) u_o on the object"), ("object_v", "(b) v_o on the object"),
                      ("finger_u", "(c) u_f on the fingertip"), ("finger_v", "(d) v_f on the fingertip"),
                      ("psi", "(e) contact angle psi"))
            for k, (name, label) in enumerate(panels):
                ax = axes[k // 2][k % 2]
                ax.plot(t, table[p + name + "_rad"], "-", color="tab:green", linewidth=1.0,
                        label="actual" + (" (tactile)" if name.startswith("finger") else ""))
                ax.plot(t, table[p + name + "_desired_rad"], "--", color="k", linewidth=0.9, label="desired",
                        zorder=3)
                limits = padded_limits(table[p + name + "_rad"] + table[p + name + "_desired_rad"], 0.01)
                if limits:
                    ax.set_ylim(*limits)
                ax.set_ylabel(label + " [rad]", fontsize=8)
                ax.grid(True, alpha=0.3)
                ax.legend(fontsize=7, loc="best")
                draw_marks([ax], marks, label_top=False)
            # (f): the distance to the plan on the object's surface, R |alpha_o - alpha_o^d|.
            ax = axes[2][1]
            gap = []
            for i in range(len(t)):
                du = table[p + "object_u_rad"][i] - table[p + "object_u_desired_rad"][i]
                dv = math.remainder(table[p + "object_v_rad"][i] - table[p + "object_v_desired_rad"][i], 2 * math.pi) \
                    if math.isfinite(table[p + "object_v_rad"][i] - table[p + "object_v_desired_rad"][i]) else float("nan")
                gap.append(math.hypot(du, dv))
            ax.plot(t, gap, "-", color="tab:red", linewidth=1.0)
            ax.set_ylabel("(f) |alpha_o - alpha_o^d| [rad]", fontsize=8)
            ax.grid(True, alpha=0.3)
            draw_marks([ax], marks, label_top=False)
            axes[2][0].set_xlabel("time [s]")
            axes[2][1].set_xlabel("time [s]")
            save(fig, out_dir, f"fig{16 + f}-finger{f + 1}-contact-coordinates.png", written)
    return written


def plot_timing(summary, timing, out_dir):
    """timing.csv (--virtual-bus): the latency histograms and the per-cycle timeline, misses marked."""
    written = []
    period = (summary.get("timing") or {}).get("period_us") or 1000.0
    stepped = [i for i, s in enumerate(timing["stepped"]) if s == 1.0]
    if not stepped:
        return written
    t = [timing["sync_due_s"][i] for i in stepped]
    command = [timing["command_us"][i] for i in stepped]
    feedback = [timing["feedback_us"][i] for i in stepped]
    late = [timing["sync_late_us"][i] for i in stepped]
    compute = [timing["compute_us"][i] for i in stepped]
    real_time = summary.get("mode") == "virtual-bus-realtime"
    clock = "steady clock, real time" if real_time else "bus clock, lockstep"

    fig, axes = plt.subplots(1, 2, figsize=(10, 3.6))
    finite_command = [v for v in command if math.isfinite(v)]
    top = max(finite_command + feedback + [period]) * 1.05
    bins = [top * k / 80 for k in range(81)]
    axes[0].hist(finite_command, bins=bins, color="tab:blue", alpha=0.7, label="SYNC to last command")
    axes[0].hist(feedback, bins=bins, color="tab:green", alpha=0.5, label="SYNC to feedback in")
    axes[0].axvline(period, color="tab:red", linestyle="--", linewidth=1.0, label="period (next SYNC)")
    axes[0].set_yscale("log")
    axes[0].set_xlabel("latency [us]")
    axes[0].set_ylabel("cycles")
    axes[0].legend(fontsize=7)
    axes[0].set_title(f"latency per cycle ({clock})", fontsize=9)
    axes[1].hist(late, bins=80, color="tab:orange", alpha=0.7, label="SYNC late (wake-up)" if real_time else "SYNC late")
    axes[1].hist(compute, bins=80, color="tab:purple", alpha=0.5, label="compute (wall clock)")
    axes[1].set_yscale("log")
    axes[1].set_xlabel("[us]")
    axes[1].legend(fontsize=7)
    axes[1].set_title("lateness and compute", fontsize=9)
    fig.tight_layout()
    save(fig, out_dir, "timing-latency-histogram.png", written)

    fig, ax = plt.subplots(figsize=(10, 3.6))
    ax.plot(t, command, ",", color="tab:blue", label="SYNC to last command [us]")
    ax.plot(t, late, ",", color="tab:orange", label="SYNC late [us]")
    ax.axhline(period, color="tab:red", linestyle="--", linewidth=0.8, label="period")
    missed = [i for i in stepped if timing["command_late"][i] == 1.0]
    ax.plot([timing["sync_due_s"][i] for i in missed],
            [timing["command_us"][i] if math.isfinite(timing["command_us"][i]) else period for i in missed],
            "x", color="tab:red", markersize=3, label=f"command late ({len(missed)})")
    stale = [i for i in stepped if timing["complete"][i] == 0.0]
    ax.plot([timing["sync_due_s"][i] for i in stale], [period * 0.02] * len(stale), "|", color="tab:green",
            markersize=6, label=f"feedback incomplete ({len(stale)})")
    ax.set_yscale("symlog", linthresh=10.0)
    ax.set_xlabel("time [s]")
    ax.legend(fontsize=7, loc="upper right", markerscale=4)
    ax.set_title(f"per cycle, misses marked ({clock})", fontsize=9)
    fig.tight_layout()
    save(fig, out_dir, "timing-timeline.png", written)
    return written


def timing_markdown(summary):
    timing = summary.get("timing")
    if not isinstance(timing, dict):
        return []
    lines = ["## Timing", "", f"Clock: {timing.get('clock')}.", "", "| figure | p50 | p99 | p99.9 | max |", "|---|---|---|---|---|"]
    for key in ("sync_to_last_command_us", "sync_to_feedback_us", "sync_lateness_us", "controller_compute_us"):
        v = timing.get(key) or {}
        lines.append(f"| {key} | " + " | ".join(runlib.fmt(v.get(p)) for p in ("p50", "p99", "p99_9", "max")) + " |")
    misses = timing.get("deadline_misses") or {}
    lines += ["", "Misses: " + ", ".join(f"{k} {v}" for k, v in misses.items() if k != "rule") + ".",
              "", f"Rule: {misses.get('rule', '')}", ""]
    return lines


def manipulation_markdown(summary, written, run_dir):
    lines = [f"# {summary.get('experiment')}: report", ""]
    lines += status_lines(summary, run_dir)
    lines += ["## Metrics", "", "| metric | value |", "|---|---|"]
    for name, value in runlib.flat_metrics(summary):
        lines.append(f"| {name} | {runlib.fmt(value)} |")
    lines += ["", "The paper (Sec. VIII-C) reports a contact-force tracking error under 1.0 N and an object "
              "displacement error under 1.0 mm on the HKUST hand."]
    end = summary.get("end")
    if isinstance(end, dict):
        lines += ["", f"Ended in phase `{end.get('phase')}` at t = {runlib.fmt(end.get('time_s'))} s"
                  + (f" (cause `{end.get('cause')}`, finger index {end.get('fault_finger')})"
                     if end.get("cause") not in (None, "none") else "")
                  + "; object at " + ", ".join(mm(v) for v in end.get("object_position_m", []))
                  + " mm" + (f"; at the fault its height was {mm(end['object_z_at_fault_m'])} mm"
                             if "object_z_at_fault_m" in end else "") + "."]
    faults = summary.get("faults_injected") or []
    if faults:
        lines += ["", "## Faults injected", ""]
        for fault in faults:
            lines.append(f"- `{fault.get('type')}` at t = {runlib.fmt(fault.get('at_s'))} s, finger index "
                         f"{fault.get('finger')}: {fault.get('effect', '')}")
    lines += [""] + timing_markdown(summary)
    lines += ["", "## Figures", ""]
    for name in written:
        lines += [f"![{name}]({name})", ""]
    return lines


def status_lines(summary, run_dir):
    status = summary.get("status")
    lines = [f"- run directory: `{run_dir}`", f"- status: **{status}**"]
    if status == "incomplete":
        lines.append("- the run ended before writing its summary (killed or crashed): "
                     "the figures show the record up to that moment")
    for key in ("started_utc", "finished_utc"):
        if key in summary:
            lines.append(f"- {key.replace('_utc', '')}: {summary[key]}")
    if "duration_s" in summary:
        lines.append(f"- duration: {runlib.fmt(summary['duration_s'])} s")
    if "cycles" in summary:
        lines.append(f"- cycles: {runlib.fmt(summary['cycles'])}")
    if summary.get("mode") == "in-process":
        lines.append("- mode: **in-process**: the controller and the plant in one process, no bus "
                     "(simulated lockstep time); the plant's truth in plant.csv")
    elif summary.get("mode") in ("virtual-bus", "virtual-bus-realtime"):
        lines.append(f"- mode: **{summary['mode']}**: the controller and the emulated devices in one process over the "
                     "in-process CAN bus with the wire's timing ("
                     + ("real time, each on its own threads" if summary["mode"].endswith("realtime") else "lockstep")
                     + "); the plant's truth is the emulator's plant.csv; each cycle's timing in timing.csv")
    elif summary.get("mode") == "bus":
        interfaces = ", ".join(summary.get("bus", {}))
        lines.append(f"- mode: **bus** ({summary.get('time', 'lockstep')}, {interfaces}): `rig emulate` and "
                     "`rig control` as processes on SocketCAN; the plant's truth is the emulator's plant.csv, "
                     "joined by sync; the bus log is bus.log (candump -L)")
    if summary.get("reason"):
        lines.append(f"- ended: {summary['reason']}")
    return lines + [""]


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("run_dir")
    parser.add_argument("--out", help="where to write the figures and report.md (default RUN_DIR/report)")
    args = parser.parse_args()
    run_dir = args.run_dir
    out_dir = args.out or os.path.join(run_dir, "report")
    if os.path.isfile(os.path.join(run_dir, "campaign.csv")):  # a campaign directory (rig sweep)
        import campaign_report

        meta, rows = campaign_report.load_campaign(run_dir)
        os.makedirs(out_dir, exist_ok=True)
        written = campaign_report.plot_campaign(meta, rows, out_dir, plt, matplotlib)
        with open(os.path.join(out_dir, "report.md"), "w", encoding="utf-8") as f:
            f.write("\n".join(campaign_report.campaign_markdown(meta, rows, written, run_dir)) + "\n")
        print(f"rig report: {len(written)} figures and report.md in {out_dir}")
        return 0
    summary = runlib.load_summary(run_dir)
    kind = summary["kind"]
    os.makedirs(out_dir, exist_ok=True)
    if kind == "optimizer":
        table = runlib.load_table(os.path.join(run_dir, "iterations.csv"), CASE_LABELS)
        written, figures = plot_optimizer(summary, table, out_dir)
        recursion = []
        recursion_csv = os.path.join(run_dir, "step_recursion.csv")
        if os.path.exists(recursion_csv):  # newton-recursive was among the algorithms
            recursion = plot_step_recursion(runlib.load_table(recursion_csv, CASE_LABELS), out_dir)
            written += recursion
        lines = optimizer_markdown(summary, figures, run_dir, recursion)
    elif kind == "manipulation":
        if str((summary.get("record") or {}).get("tables", "")).startswith("none"):
            raise runlib.RunError(f"{run_dir}: the run kept no per-cycle tables (run.record: summary), so there is "
                                  "nothing to draw; rig compare reads its summary")
        table = runlib.load_table(os.path.join(run_dir, "signals.csv"), ("gfo_status",))
        plant = os.path.join(run_dir, "plant.csv")
        truth = runlib.load_table(plant) if os.path.exists(plant) else None
        written = plot_manipulation(summary, table, out_dir, run_dir, truth)
        timing_csv = os.path.join(run_dir, "timing.csv")
        if os.path.exists(timing_csv):
            written += plot_timing(summary, runlib.load_table(timing_csv), out_dir)
        lines = manipulation_markdown(summary, written, run_dir)
    else:
        raise runlib.RunError(f'{os.path.join(run_dir, "summary.json")}: "kind" should be optimizer or manipulation, '
                              f"is {kind!r}")
    with open(os.path.join(out_dir, "report.md"), "w", encoding="utf-8") as f:
        f.write("\n".join(lines) + "\n")
    print(f"rig report: {len(written)} figures and report.md in {out_dir}")
    return 0


if __name__ == "__main__":
    runlib.run_main("rig report", main)
