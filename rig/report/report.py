#!/usr/bin/python3
"""rig report RUN_DIR: the paper's figures from a run, one PNG per figure, and report.md.

Optimizer runs (paper-simulation): for every algorithm, representation and stopping rule, the
cost, best step size and Tr((P(k+1) - P(k))^2) per iteration (the paper's Figs. 4, 6, 8, 10, 13)
and the finger forces per iteration (Figs. 5, 7, 9, 11, 14), with a table of iterations beside
the paper's Table III. Manipulation runs: each finger's z-force, desired and measured (Fig. 15),
the object's trajectory and its error (Fig. 19) and, where the run recorded contact coordinates,
each finger's desired and actual contact coordinates (Figs. 16-18).
"""
import argparse
import math
import os
import sys

sys.dont_write_bytecode = True  # no __pycache__ in the source tree, which rig runs from

import matplotlib

matplotlib.use("Agg")  # files only, no display
import matplotlib.pyplot as plt  # noqa: E402

import runlib  # noqa: E402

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


def save(fig, out_dir, name, written):
    path = os.path.join(out_dir, name)
    fig.tight_layout()
    fig.savefig(path, dpi=DPI)
    plt.close(fig)
    written.append(name)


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


def optimizer_markdown(summary, figures, run_dir):
    paper = summary.get("paper_table_iii_iterations", {})
    lines = [f"# {summary.get('experiment')}: report", ""]
    lines += status_lines(summary, run_dir)
    problem = summary.get("problem", {})
    if problem:
        lines += [f"Problem: {problem.get('contacts')} contacts on a sphere of radius "
                  f"{runlib.fmt(1000 * problem.get('radius_m', float('nan')))} mm, "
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
              "from an initial force it does not give; see docs/gfo.md for why the counts differ. "
              "The paper's Fig. 12 (the inner recursion of Algorithm 4's step) is not drawn: "
              "the optimizer does not record the inner recursion.", ""]
    lines += ["## Final forces (contact frame: x, y tangential, z normal) [N]", "",
              "| algorithm | representation | stopping | finger 1 | finger 2 | finger 3 |", "|---|---|---|---|---|---|"]
    for case in summary.get("cases", []):
        cells = []
        for force in case.get("forces", []):
            cells.append("(" + ", ".join(format(v, ".4f") for v in force["contact_frame_n"]) + ")")
        while len(cells) < 3:
            cells.append("-")
        lines.append(f"| {case['algorithm']} | {case['representation']} | {case['stopping']} | "
                     + " | ".join(cells[:3]) + " |")
    lines += ["", "## Figures", ""]
    for (algorithm, representation, stopping), (conv, forces) in figures.items():
        lines += [f"### {PAPER_NAMES.get(algorithm, algorithm)}, {representation.upper()}, {stopping}", "",
                  f"![cost, step size, Tr(dP^2)]({conv})", "", f"![finger forces]({forces})", ""]
    return lines


# --------------------------------------------------------------------------------------------
# Manipulation runs


def plot_manipulation(summary, table, out_dir):
    written = []
    t = table["time_s"]
    # Fig. 15: each finger's z (normal) force, desired and measured.
    fig, axes = plt.subplots(3, 1, figsize=(6.4, 7.2), sharex=True)
    fig.suptitle("Fig. 15: trajectory tracking of the normal contact forces f_zi", fontsize=10)
    for f in range(3):
        ax = axes[f]
        ax.plot(t, table[f"finger{f + 1}_force_desired_z_n"], "--", label="desired (optimizer)")
        ax.plot(t, table[f"finger{f + 1}_force_z_n"], "-", label="measured")
        ax.set_ylabel(f"({'abc'[f]}) f_z{f + 1} [N]")
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=7, loc="best")
    axes[2].set_xlabel("time [s]")
    save(fig, out_dir, "fig15-finger-z-forces.png", written)

    # Fig. 19: the object's trajectory and its error.
    fig, axes = plt.subplots(2, 1, figsize=(6.4, 6.0), sharex=True)
    fig.suptitle("Fig. 19: object trajectory tracking", fontsize=10)
    errors = []
    for axis, color in (("x", "tab:blue"), ("y", "tab:orange"), ("z", "tab:green")):
        desired = [1000 * v for v in table[f"object_desired_{axis}_m"]]
        actual = [1000 * v for v in table[f"object_actual_{axis}_m"]]
        axes[0].plot(t, desired, "--", color=color, label=f"{axis} desired")
        axes[0].plot(t, actual, "-", color=color, label=f"{axis} actual")
    for i in range(len(t)):
        e2 = sum((table[f"object_desired_{a}_m"][i] - table[f"object_actual_{a}_m"][i]) ** 2 for a in "xyz")
        errors.append(1000 * math.sqrt(e2))
    axes[0].set_ylabel("(a) object position [mm]")
    axes[0].legend(fontsize=7, ncol=3, loc="best")
    axes[1].plot(t, errors, "-", color="tab:red")
    axes[1].set_ylabel("(b) position error |p_d - p| [mm]")
    axes[1].set_xlabel("time [s]")
    for ax in axes:
        ax.grid(True, alpha=0.3)
    save(fig, out_dir, "fig19-object-trajectory.png", written)

    # Figs. 16-18: contact coordinates, if the run recorded them.
    if runlib.finite(table["finger1_object_v_desired_rad"]):
        for f in range(3):
            p = f"finger{f + 1}_"
            fig, axes = plt.subplots(2, 1, figsize=(6.4, 6.0), sharex=True)
            fig.suptitle(f"Fig. {16 + f}: finger {f + 1} contact coordinates", fontsize=10)
            axes[0].plot(t, table[p + "object_u_desired_rad"], "--", label="u_o desired")
            axes[0].plot(t, table[p + "object_v_desired_rad"], "--", label="v_o desired")
            axes[0].plot(t, table[p + "object_u_rad"], "-", label="u_o actual")
            axes[0].plot(t, table[p + "object_v_rad"], "-", label="v_o actual")
            axes[0].set_ylabel(f"(a) on the object [rad]")
            axes[1].plot(t, table[p + "finger_u_desired_rad"], "--", label="u_f desired")
            axes[1].plot(t, table[p + "finger_v_desired_rad"], "--", label="v_f desired")
            axes[1].plot(t, table[p + "finger_u_rad"], "-", label="u_f actual (tactile)")
            axes[1].plot(t, table[p + "finger_v_rad"], "-", label="v_f actual (tactile)")
            axes[1].set_ylabel(f"(b) on the fingertip [rad]")
            axes[1].set_xlabel("time [s]")
            for ax in axes:
                ax.grid(True, alpha=0.3)
                ax.legend(fontsize=7, ncol=2, loc="best")
            save(fig, out_dir, f"fig{16 + f}-finger{f + 1}-contact-coordinates.png", written)
    return written


def manipulation_markdown(summary, written, run_dir):
    lines = [f"# {summary.get('experiment')}: report", ""]
    lines += status_lines(summary, run_dir)
    lines += ["## Metrics", "", "| metric | value |", "|---|---|"]
    for name, value in runlib.flat_metrics(summary):
        lines.append(f"| {name} | {runlib.fmt(value)} |")
    faults = summary.get("faults_injected") or []
    if faults:
        lines += ["", "## Faults injected", ""]
        for fault in faults:
            lines.append(f"- {fault}")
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
    return lines + [""]


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("run_dir")
    parser.add_argument("--out", help="where to write the figures and report.md (default RUN_DIR/report)")
    args = parser.parse_args()
    run_dir = args.run_dir
    out_dir = args.out or os.path.join(run_dir, "report")
    try:
        summary = runlib.load_summary(run_dir)
        kind = summary.get("kind")
        os.makedirs(out_dir, exist_ok=True)
        if kind == "optimizer":
            table = runlib.load_table(os.path.join(run_dir, "iterations.csv"))
            written, figures = plot_optimizer(summary, table, out_dir)
            lines = optimizer_markdown(summary, figures, run_dir)
        elif kind == "manipulation":
            table = runlib.load_table(os.path.join(run_dir, "signals.csv"))
            written = plot_manipulation(summary, table, out_dir)
            lines = manipulation_markdown(summary, written, run_dir)
        else:
            raise runlib.RunError(f"{run_dir}/summary.json: unknown kind {kind!r}")
    except runlib.RunError as e:
        print(f"rig report: {e}", file=sys.stderr)
        return 1
    except KeyError as e:
        print(f"rig report: {run_dir}: a column or field the report needs is missing: {e}", file=sys.stderr)
        return 1
    with open(os.path.join(out_dir, "report.md"), "w", encoding="utf-8") as f:
        f.write("\n".join(lines) + "\n")
    print(f"rig report: {len(written)} figures and report.md in {out_dir}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
