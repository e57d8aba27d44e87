#!/usr/bin/python3
"""Algorithm 5 with strongly active normal-force limits on the reference grasps.

For every grasp of data/gfo_reference_cases.json with an optimum, in both
representations: the largest normal force limited to 90 % or 99 % of its
unconstrained value, or the two largest to 95 %; each problem solved by
`gfo solve --algorithm interior-point` and counted by status and reason
(docs/gfo.md, "Force limits and the certificate").

Run: /usr/bin/python3 limits_sweep.py BUILD/controllers/gfo_cli/gfo
"""

import json
import os
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
CASES = os.path.join(HERE, "..", "data", "gfo_reference_cases.json")
VARIANTS = ((0.9, 1), (0.95, 2), (0.99, 1))  # (fraction, how many of the largest limited)


def main(argv):
    gfo = argv[1]
    with open(CASES) as fh:
        cases = json.load(fh)
    counts = {}
    with tempfile.TemporaryDirectory() as tmp:
        path = os.path.join(tmp, "problem.json")
        for case in cases:
            for rep in ("hhm", "bhm"):
                expected = case["expected"][rep]
                if expected["status"] != "optimal":
                    continue
                normal = [c["normal_force"] for c in expected["contacts"]]
                largest = sorted(range(len(normal)), key=lambda i: -normal[i])
                for fraction, count in VARIANTS:
                    problem = json.loads(json.dumps(case["problem"]))
                    for i in largest[:count]:
                        problem["contacts"][i]["max_normal_force"] = fraction * normal[i]
                    with open(path, "w") as fh:
                        json.dump(problem, fh)
                    run = subprocess.run([gfo, "solve", path, "--algorithm", "interior-point",
                                          "--representation", rep],
                                         capture_output=True, text=True, check=False)
                    out = json.loads(run.stdout)
                    key = (out["status"], out.get("reason", ""))
                    counts[key] = counts.get(key, 0) + 1
    for (status, reason), n in sorted(counts.items()):
        print("%4d  %s  %s" % (n, status, reason))
    print("%4d  solves" % sum(counts.values()))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
