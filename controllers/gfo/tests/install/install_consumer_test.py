#!/usr/bin/python3
"""`cmake --install` of the optimizer, used by a project of its own (docs/gfo.md, "Using the
optimizer in another project").

usage: install_consumer_test.py CMAKE BUILD_DIR CONSUMER_SOURCE_DIR REFERENCE_CASES_JSON

Installs the gfo component of BUILD_DIR into a fresh prefix, then, as a user would:
- checks what was installed and that the exported target carries none of handrig's flags;
- builds consumer/ with find_package(handrig COMPONENTS gfo) and the compiler's default flags,
  runs it on the paper's grasp and compares with the independent numpy/cvxopt reference;
- checks the refusals: a version the package is not compatible with, a component it lacks;
- builds the same program from the pkg-config file alone.
"""
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile

CMAKE, BUILD, CONSUMER, REFERENCE = sys.argv[1:5]
failures = []


def check(condition, message):
    if not condition:
        failures.append(message)
        print("FAIL:", message)
    return condition


def run(*args, env=None, expect=0):
    r = subprocess.run(list(args), capture_output=True, text=True, env=env, timeout=900)
    check(r.returncode == expect if expect is not None else r.returncode != 0,
          f"{' '.join(args)}: exit {r.returncode}, expected {expect if expect is not None else 'failure'}\n"
          f"{r.stdout[-2000:]}\n{r.stderr[-2000:]}")
    return r


def compare_with_reference(output, label):
    paper = next(c for c in json.load(open(REFERENCE, encoding="utf-8")) if c["name"] == "paper")["expected"]["hhm"]
    lines = dict(line.split(" ", 1) for line in output.splitlines() if line.startswith(("status", "objective")))
    xs = [float(line.split()[1]) for line in output.splitlines() if line.startswith("x ")]
    expected_x = [v for contact in paper["contacts"] for v in contact["x"]]
    check(lines.get("status") == "optimal", f"{label}: status {lines.get('status')}")
    objective = float(lines.get("objective", "nan"))
    check(abs(objective - paper["objective"]) <= 1e-9 * abs(paper["objective"]),
          f"{label}: objective {objective}, reference {paper['objective']}")
    check(len(xs) == len(expected_x) and all(abs(a - b) <= 1e-6 for a, b in zip(xs, expected_x)),
          f"{label}: forces {xs}, reference {expected_x}")


tmp = tempfile.mkdtemp(prefix="gfo-install-")
try:
    prefix = os.path.join(tmp, "prefix")
    run(CMAKE, "--install", BUILD, "--prefix", prefix, "--component", "gfo")
    installed = sorted(os.path.relpath(os.path.join(d, f), prefix) for d, _, fs in os.walk(prefix) for f in fs)
    libdir = next((os.path.dirname(p) for p in installed if p.endswith("libhandrig_gfo.a")), None)
    check(libdir is not None, f"no libhandrig_gfo.a among {installed}")
    libdir = libdir or "lib"
    for wanted in ("include/handrig/gfo/solver.hpp", "include/handrig/gfo/formulation.hpp",
                   "include/handrig/gfo/grasp.hpp", f"{libdir}/cmake/handrig/handrig-config.cmake",
                   f"{libdir}/cmake/handrig/handrig-config-version.cmake",
                   f"{libdir}/cmake/handrig/handrig-gfo-targets.cmake", f"{libdir}/pkgconfig/handrig-gfo.pc"):
        check(wanted in installed, f"{wanted} not installed ({installed})")
    # Nothing of the rig but the optimizer: no other library, no private header.
    check(all(p.startswith(("include/handrig/gfo/", libdir)) for p in installed), f"installed more than gfo: {installed}")
    targets = open(os.path.join(prefix, libdir, "cmake/handrig/handrig-gfo-targets.cmake"), encoding="utf-8").read()
    for flag in ("-march", "-W", "build_options", "-fsanitize", "EIGEN_MAX_ALIGN"):
        check(flag not in targets, f"the exported target carries {flag!r}")

    # A user's project, the compiler's default flags.
    consumer_build = os.path.join(tmp, "consumer")
    run(CMAKE, "-S", CONSUMER, "-B", consumer_build, f"-DCMAKE_PREFIX_PATH={prefix}", "-DCMAKE_BUILD_TYPE=Release")
    run(CMAKE, "--build", consumer_build)
    program = os.path.join(consumer_build, "paper_grasp")
    if check(os.path.isfile(program), "the consumer was not built"):
        compare_with_reference(run(program).stdout, "find_package")

    # Refusals that name what is wrong.
    r = run(CMAKE, "-S", CONSUMER, "-B", os.path.join(tmp, "too-new"), f"-DCMAKE_PREFIX_PATH={prefix}",
            "-DHANDRIG_VERSION=99.0", expect=None)
    check("99.0" in r.stderr and "handrig" in r.stderr, f"version 99.0: {r.stderr[-600:]}")
    r = run(CMAKE, "-S", CONSUMER, "-B", os.path.join(tmp, "no-such"), f"-DCMAKE_PREFIX_PATH={prefix}",
            "-DHANDRIG_COMPONENT=plant", expect=None)
    check("no component 'plant'" in r.stderr, f"component plant: {r.stderr[-600:]}")

    # pkg-config alone: the flags it gives are enough to build and link.
    env = dict(os.environ, PKG_CONFIG_PATH=os.path.join(prefix, libdir, "pkgconfig"))
    flags = run("pkg-config", "--cflags", "--libs", "handrig-gfo", env=env).stdout.split()
    check(any(f.startswith("-I") and f.endswith("/include") and os.path.isdir(f[2:]) for f in flags), f"pkg-config: {flags}")
    check(not any(re.match(r"-march|-W", f) for f in flags), f"pkg-config gives handrig's flags: {flags}")
    pc_program = os.path.join(tmp, "paper_grasp_pc")
    run(os.environ.get("CXX", "c++"), "-O2", os.path.join(CONSUMER, "paper_grasp.cpp"), "-o", pc_program, *flags)
    if check(os.path.isfile(pc_program), "the pkg-config build made no program"):
        compare_with_reference(run(pc_program).stdout, "pkg-config")
finally:
    shutil.rmtree(tmp, ignore_errors=True)

if failures:
    print(f"{len(failures)} failures")
    sys.exit(1)
print("install_consumer_test: all checks passed")
