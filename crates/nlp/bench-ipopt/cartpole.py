"""Cart-pole swing-up by trapezoidal collocation, the NLP of
`crates/nlp/src/problems/collocation.rs` (same variables, rows, bounds, start), solved by
IPOPT through CasADi. Not run in CI; see README.md here.

    /work/venv-nlp/bin/python cartpole.py 10000 100000 [--amd] [--json]
    /work/venv-nlp/bin/python cartpole.py 10000 100000 --hessian [--calls=20] [--in-solve] [--json]
"""
import sys
import time

import casadi as ca
import numpy as np

from common import solve_ipopt, parse_args, time_hessian

M1, M2, L, G = 1.0, 0.3, 0.5, 9.81
DURATION, DISTANCE, UMAX, QMAX = 2.0, 1.0, 20.0, 2.0


def dynamics(s):
    theta, dq, dtheta, u = s[1], s[2], s[3], s[4]
    sin, cos = ca.sin(theta), ca.cos(theta)
    denom = -cos * cos * M2 + (M1 + M2)
    ddq = (sin * dtheta * dtheta * (L * M2) + u + sin * cos * (M2 * G)) / denom
    ddtheta = -(sin * cos * dtheta * dtheta * (L * M2) + u * cos + sin * ((M1 + M2) * G)) / (denom * L)
    return ca.vertcat(dq, dtheta, ddq, ddtheta)


def build(variables):
    nodes = max(variables // 5, 2)
    h = DURATION / (nodes - 1)
    a = ca.SX.sym("a", 5)
    b = ca.SX.sym("b", 5)
    defect = b[:4] - a[:4] - (dynamics(a) + dynamics(b)) * (0.5 * h)
    cost = (a[4] ** 2 + b[4] ** 2) * (0.5 * h)
    interval = ca.Function("interval", [a, b], [defect, cost])
    x = ca.MX.sym("x", 5 * nodes)
    xs = ca.reshape(x, 5, nodes)
    d, c = interval.map(nodes - 1, "serial")(xs[:, :-1], xs[:, 1:])
    g = ca.reshape(d, -1, 1)  # row 4 e + r, as in the Rust problem
    f = ca.sum2(c)
    lbx = np.tile([-QMAX, -np.inf, -np.inf, -np.inf, -UMAX], nodes)
    ubx = np.tile([QMAX, np.inf, np.inf, np.inf, UMAX], nodes)
    lbx[:4] = ubx[:4] = 0.0
    last = 5 * (nodes - 1)
    lbx[last:last + 4] = ubx[last:last + 4] = [DISTANCE, np.pi, 0.0, 0.0]
    x0 = np.zeros(5 * nodes)
    s = np.arange(nodes) / (nodes - 1)
    x0[0::5] = s * DISTANCE
    x0[1::5] = s * np.pi
    return dict(x=x, f=f, g=g), dict(x0=x0, lbx=lbx, ubx=ubx, lbg=0.0, ubg=0.0)


if __name__ == "__main__":
    sizes, opts = parse_args(sys.argv[1:], [1000, 10000, 100000])
    for n in sizes:
        nlp, data = build(n)
        if opts["hessian"]:
            time_hessian("cartpole", nlp, data, opts)
        else:
            solve_ipopt("cartpole", nlp, data, opts)
