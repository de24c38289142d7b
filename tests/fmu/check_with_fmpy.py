"""Checks a mannhil test FMU with fmpy, an importer mannhil did not write.

    python check_with_fmpy.py FMU b747|b747_airframe|pendulum

fmpy validates the model description, then simulates 2 s of Co-Simulation
at 1 ms steps (a Model-Exchange-only FMU: with fmpy's CVode at a relative
tolerance of 1e-12, output every 1 ms) from x0 with u = s = 0 and the uncertainty off (b747: C_f0 = 0)
or a small angle (pendulum: sin(theta) ~ theta to 1e-13 relative). That
motion is linear, x(t) = expm(A t) x0, with A the model's Jacobian at 0,
computed here by numpy from the model's equations as written in the FMU's
documentation (tests/fmu/c/*.c headers). Prints the largest error; exits 1
when it exceeds the tolerance.
"""
import sys

import numpy as np
from fmpy import read_model_description, simulate_fmu

TOLERANCE = 1e-9


def expm(m):
    """Matrix exponential by scaling and squaring of the Taylor series."""
    k = max(0, int(np.ceil(np.log2(max(np.linalg.norm(m, 1), 1e-16)))) + 1)
    s = m / 2.0**k
    term, total = np.eye(len(m)), np.eye(len(m))
    for i in range(1, 30):
        term = term @ s / i
        total = total + term
    for _ in range(k):
        total = total @ total
    return total


def main():
    path, model = sys.argv[1], sys.argv[2]
    if model == "b747":
        names = ["e_I", "alpha", "q"]
        a = np.array([[0.0, 1.0, 0.0], [0.0, -0.32, 0.86], [0.0, -0.93, -0.43]])
        x0 = np.array([0.0, 0.05, 0.01])
        start = {"C_f0": 0.0}
    elif model == "b747_airframe":
        names = ["alpha", "q"]
        a = np.array([[-0.32, 0.86], [-0.93, -0.43]])
        x0 = np.array([0.05, 0.01])
        start = {"C_f0": 0.0}
    elif model == "pendulum":
        names = ["e_I", "theta", "omega"]
        g_over_l, d = 9.81, 0.5
        a = np.array([[0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [0.0, -g_over_l, -d]])
        x0 = np.array([0.0, 1e-5, 0.0])
        start = {}
    else:
        sys.exit(f"unknown model {model}")
    start.update(dict(zip(names, x0)))
    cs = read_model_description(path).coSimulation is not None
    result = simulate_fmu(
        path,
        fmi_type="CoSimulation" if cs else "ModelExchange",
        solver="CVode",
        relative_tolerance=1e-12,
        start_time=0.0,
        stop_time=2.0,
        step_size=1e-3,
        output_interval=1e-3,
        start_values=start,
        output=names,
        validate=True,
    )
    worst = 0.0
    for row in result:
        x = np.array([row[n] for n in names])
        want = expm(a * row["time"]) @ x0
        worst = max(worst, float(np.max(np.abs(x - want))) / float(np.max(np.abs(x0))))
    kind = "Co-Simulation" if cs else "Model Exchange"
    print(f"fmpy {path} ({kind}): {len(result)} rows, largest relative error vs expm(A t) x0 = {worst:.3e}")
    sys.exit(0 if worst <= TOLERANCE and len(result) >= 2000 else 1)


if __name__ == "__main__":
    main()
