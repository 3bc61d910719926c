"""Shared IPOPT settings and reporting for the comparison scripts."""
import json
import os
import time

import casadi as ca
import numpy as np


def parse_args(argv, default_sizes):
    sizes = [int(a) for a in argv if a.isdigit()] or default_sizes
    opts = dict(amd="--amd" in argv, json="--json" in argv, repeat=1,
                hessian="--hessian" in argv, in_solve="--in-solve" in argv, calls=20)
    for a in argv:
        if a.startswith("--repeat="):
            opts["repeat"] = int(a.split("=")[1])
        if a.startswith("--calls="):
            opts["calls"] = int(a.split("=")[1])
    return sizes, opts


def solve_ipopt(name, nlp, data, opts):
    """IPOPT 3.14 with MUMPS, exact Hessian, tol 1e-8 (the Motus default); `--amd` asks MUMPS
    for AMD ordering. Reports IPOPT's own wall time (function evaluations included, CasADi's
    graph construction not) and CPU time (`t_proc_total`; on the shared machine the figure to
    compare), the run of least CPU time of `--repeat=k`."""
    ipopt = {"tol": 1e-8, "print_level": 0, "sb": "yes", "max_iter": 3000}
    if opts["amd"]:
        ipopt["mumps_pivot_order"] = 0
    solver = ca.nlpsol("s", "ipopt", nlp, {"ipopt": ipopt, "print_time": False, "record_time": True, "expand": True})
    best = None
    for _ in range(opts["repeat"]):
        sol = solver(**data)
        st = solver.stats()
        t = (st["t_wall_total"], st["t_proc_total"])
        if best is None or t[1] < best[0][1]:
            best = (t, st, sol)
    (t, cpu), st, sol = best
    n = int(data["x0"].shape[0])
    row = dict(problem=f"{name}_{n}", variables=n, status=st["return_status"],
               iterations=st["iter_count"], objective=float(sol["f"]), seconds=t, cpu_seconds=cpu,
               ordering="amd" if opts["amd"] else "default",
               blas_threads=os.environ.get("OMP_NUM_THREADS", "unset"))
    if opts["json"]:
        print(json.dumps(row), flush=True)
    else:
        print(f"{row['problem']:<18} {n:>7} {row['status']:<20} {row['iterations']:>5} "
              f"{row['objective']:>20.12e} {t:>9.3f} s wall {cpu:>9.3f} s CPU  ordering={row['ordering']}", flush=True)
    return row


def hessian_multipliers(m):
    """The constraint multipliers both Hessian timings evaluate at (`--hessian` here, the
    bench's `--hessian` in Motus): `lambda_i = sin(i + 1)`, deterministic and nonzero."""
    return np.sin(np.arange(1, m + 1, dtype=float))


def time_hessian(name, nlp, data, opts):
    """Times the Hessian of the Lagrangian alone, as IPOPT gets it: the solver's own
    `nlp_hess_l` function (expanded to SX, as in `solve_ipopt`) at the start point with
    `sigma = 1` and `hessian_multipliers` (converted to `DM` once, outside the timing);
    `calls` evaluations, each timed with `time.perf_counter` and `time.process_time`; the
    median is reported (seconds per call). With `--in-solve` also one IPOPT solve, and IPOPT's
    own accounting of the same function (`t_proc_nlp_hess_l / n_call_nlp_hess_l`)."""
    solver = ca.nlpsol("s", "ipopt", nlp, {"ipopt": {"print_level": 0, "sb": "yes", "tol": 1e-8},
                                            "print_time": False, "expand": True,
                                            "record_time": True})
    hess = solver.get_function("nlp_hess_l")
    m = nlp["g"].shape[0]
    lam = hessian_multipliers(m)
    args = [ca.DM(data["x0"]), ca.DM(), ca.DM(1.0), ca.DM(lam)]
    wall, cpu = [], []
    nnz = None
    for _ in range(opts["calls"] + 1):
        w0, c0 = time.perf_counter(), time.process_time()
        out = hess(*args)
        wall.append(time.perf_counter() - w0)
        cpu.append(time.process_time() - c0)
        nnz = out.nnz()
    # The first call builds the evaluation buffers; it is left out.
    wall, cpu = sorted(wall[1:]), sorted(cpu[1:])
    n = int(data["x0"].shape[0])
    row = dict(problem=f"{name}_{n}", variables=n, what="nlp_hess_l", calls=opts["calls"],
               hessian_nnz_lower=int(nnz), median_seconds=wall[len(wall) // 2],
               median_cpu_seconds=cpu[len(cpu) // 2], min_seconds=wall[0])
    if opts["in_solve"]:
        solver(**data)
        st = solver.stats()
        calls = st["n_call_nlp_hess_l"]
        row.update(in_solve_calls=calls, in_solve_seconds=st["t_wall_nlp_hess_l"] / calls,
                   in_solve_cpu_seconds=st["t_proc_nlp_hess_l"] / calls)
    if opts["json"]:
        print(json.dumps(row), flush=True)
    else:
        print(f"{row['problem']:<18} {n:>7} nlp_hess_l nnz {nnz:>8}  median {row['median_seconds']*1e3:8.3f} ms wall "
              f"{row['median_cpu_seconds']*1e3:8.3f} ms CPU  min {row['min_seconds']*1e3:8.3f} ms  ({opts['calls']} calls)", flush=True)
        if "in_solve_calls" in row:
            print(f"{'':<26} in IPOPT's solve: {row['in_solve_seconds']*1e3:8.3f} ms wall "
                  f"{row['in_solve_cpu_seconds']*1e3:8.3f} ms CPU per call ({row['in_solve_calls']} calls)", flush=True)
    return row
