#!/usr/bin/env python3
"""Side-by-side: the Rust engine against an independent NumPy implementation of the same job.

The job: the Innoshima bridge of the paper (Table 3: hinged-span girder, cable hinged to the
towers, N = 10455.6 t; tonne-force, metre, second), Timoshenko girder (shear deformation and
rotary inertia on, the exact self-adjoint model), 12 modes, a unit force crossing at
v = 20 m/s, deflection at the centre of span 2 (x = 385 m): the dynamic and static maxima and
Eq. (33)'s amplification.

NumPy side (nothing shared with the engine but the bridge data):
  * finite elements: two-node interdependent-interpolation Timoshenko elements (cubic deflection,
    quadratic slope, tied by the static equations, so no shear locking), consistent mass with
    rotary inertia, the geometric stiffness of the dead-load tension H_w, the cable as the
    condensed stiffness B^T F^-1 B of Eqs. (6)-(9) (virtual lengths of Eq. (5) integrated here,
    tower flexibilities of Eqs. (8)-(9)); generalised eigenproblem by Cholesky + numpy.linalg.eigh;
  * modal time stepping: each mass-normalised mode's q'' + w^2 q = P V(vt) integrated exactly for
    a load interpolated linearly over each step (the "interpolation of excitation" recurrence),
    the maximum over the step grid; the static curve sum V(x_r) V(vt) / w^2 on the same grid.

Rust side: `examples/compare_response.rs` (release build), the same job through the engine
(frequency equation + closed-form modal response).

Usage: scripts/compare_numpy.py [--reps N] [--out scripts/results/compare_numpy.txt]
Needs numpy (pip install numpy) and cargo.
"""

import argparse
import json
import os
import subprocess
import sys
import time

# One thread for BLAS, as the engine uses one core for one response: a like-for-like timing
# (and threaded BLAS on a loaded 2-core machine is slower, not faster).
for _v in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_v, "1")

import numpy as np  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

# --- the bridge (reference/innoshima.json as Table 3 used it) --------------------------------
G = 9.81
AREA = 0.0827121
K_SHEAR = 0.518519
SPANS = [  # length, dead load w, E, G, I
    (250.0, 21.09, 2.1e7, 8.1e6, 4.216),
    (770.0, 20.31, 2.1e7, 8.1e6, 4.904),
    (250.0, 21.09, 2.1e7, 8.1e6, 4.216),
]
H_W = 19806.0
E_C, A_C = 2.0e7, 0.4562
SEGMENTS = [(8.319, 0.32398), (76.0, 0.0), (8.319, -0.32398)]  # sag, chord slope
TOWERS = [(135.9491, 2.1e7, 6.64, 10455.6)] * 2  # height, E, I, N
FORCE, SPEED, POINT_SPAN, POINT_X, MODES = 1.0, 20.0, 1, 385.0, 12


def gauss(n):
    t, w = np.polynomial.legendre.leggauss(n)
    return 0.5 * (t + 1.0), 0.5 * w


def virtual_length(length, sag, slope):
    """Eq. (5): int_0^L (1 + y'^2)^(3/2) dx, y = slope x - 4 sag x (L - x) / L^2."""
    t, w = gauss(40)
    x = t * length
    dy = slope - 4.0 * sag * (length - 2.0 * x) / length**2
    return length * np.sum(w * (1.0 + dy * dy) ** 1.5)


def tower_flexibility(height, e, i, n):
    """Top deflection per unit horizontal force, Eqs. (8)-(9)."""
    ei = e * i
    if n == 0.0:
        return height**3 / (3.0 * ei)
    kl = np.sqrt(n / ei) * height
    return height / n * (np.tan(kl) / kl - 1.0)


def cable_flexibility():
    """F of F h = B q (hinged connection: one H_p per span, towers couple neighbours)."""
    n = len(SPANS)
    f = np.zeros((n, n))
    for i, ((length, *_), (sag, slope)) in enumerate(zip(SPANS, SEGMENTS)):
        f[i, i] = virtual_length(length, sag, slope) / (E_C * A_C)
    for j, t in enumerate(TOWERS):
        ft = tower_flexibility(*t)
        f[j, j] += ft
        f[j + 1, j + 1] += ft
        f[j, j + 1] -= ft
        f[j + 1, j] -= ft
    return f


def element_coefficients(h, c6):
    """Polynomial coefficients of the four shape functions (columns: eta0, theta0, eta1, theta1).
    eta = a0 + a1 x + a2 x^2 + a3 x^3, theta = a1 + 2 a2 x + 3 a3 x^2 + c6 a3, c6 = 6 EI/kAG."""
    t = np.array(
        [
            [1.0, 0.0, 0.0, 0.0],
            [0.0, 1.0, 0.0, c6],
            [1.0, h, h * h, h**3],
            [0.0, 1.0, 2.0 * h, 3.0 * h * h + c6],
        ]
    )
    return np.linalg.inv(t)


def element_matrices(h, ei, kag, rho, j, tension):
    c = element_coefficients(h, 6.0 * ei / kag)
    t, w = gauss(5)
    x = t * h
    p = np.stack([np.ones_like(x), x, x * x, x**3])  # (4, q)
    dp = np.stack([0 * x, np.ones_like(x), 2 * x, 3 * x * x])
    ddp = np.stack([0 * x, 0 * x, 2 * np.ones_like(x), 6 * x])
    eta = c.T @ p  # (4 dofs, q)
    deta = c.T @ dp
    theta = deta + (6.0 * ei / kag) * c[3][:, None]
    dtheta = c.T @ ddp
    gamma = deta - theta
    wq = w * h
    k = (ei * dtheta * wq) @ dtheta.T + (kag * gamma * wq) @ gamma.T + (tension * deta * wq) @ deta.T
    m = (rho * eta * wq) @ eta.T + (j * theta * wq) @ theta.T
    load = eta @ wq
    return k, m, load, c


def assemble(per_metre):
    """Dense K, M, the DOF maps and per-span element data; `per_metre` elements per metre."""
    spans = []
    ndof = 0
    for length, w, e, g, i in SPANS:
        ne = max(4, int(round(length * per_metre)))
        eta = [None] + list(range(ndof, ndof + ne - 1)) + [None]
        ndof += ne - 1
        theta = list(range(ndof, ndof + ne + 1))  # hinged-span girder: own slopes at the towers
        ndof += ne + 1
        spans.append(dict(length=length, w=w, e=e, g=g, i=i, ne=ne, eta=eta, theta=theta))
    k = np.zeros((ndof, ndof))
    m = np.zeros((ndof, ndof))
    b = np.zeros((len(SPANS), ndof))
    for s_idx, s in enumerate(spans):
        h = s["length"] / s["ne"]
        rho = s["w"] / G
        ke, me, le, c = element_matrices(
            h, s["e"] * s["i"], K_SHEAR * AREA * s["g"], rho, s["w"] * s["i"] / (G * AREA), H_W
        )
        s["h"], s["coef"] = h, c
        for el in range(s["ne"]):
            dofs = [s["eta"][el], s["theta"][el], s["eta"][el + 1], s["theta"][el + 1]]
            keep = [a for a, d in enumerate(dofs) if d is not None]
            idx = np.array([dofs[a] for a in keep])
            k[np.ix_(idx, idx)] += ke[np.ix_(keep, keep)]
            m[np.ix_(idx, idx)] += me[np.ix_(keep, keep)]
            b[s_idx, idx] += (s["w"] / H_W) * le[keep]
    f = cable_flexibility()
    k += b.T @ np.linalg.solve(f, b)
    return k, m, spans


def eigen(k, m, count):
    lo = np.linalg.cholesky(m)
    x = np.linalg.solve(lo, k)
    c = np.linalg.solve(lo, x.T)
    c = 0.5 * (c + c.T)
    lam, y = np.linalg.eigh(c)
    phi = np.linalg.solve(lo.T, y[:, :count])  # M-orthonormal
    return np.sqrt(lam[:count]), phi


def deflection_operator(spans, span, x):
    """Rows mapping the DOF vector to eta at points x (array) of one span."""
    s = spans[span]
    x = np.asarray(x, dtype=float)
    el = np.minimum((x / s["h"]).astype(int), s["ne"] - 1)
    xl = x - el * s["h"]
    p = np.stack([np.ones_like(xl), xl, xl * xl, xl**3])
    vals = (s["coef"].T @ p).T  # (points, 4)
    ndof = max(max(d for d in sp["theta"]) for sp in spans) + 1
    out = np.zeros((len(x), ndof))
    for a in range(4):
        node = el + (a // 2)
        if a % 2 == 0:
            dof = np.array([s["eta"][n] if s["eta"][n] is not None else -1 for n in node])
        else:
            dof = np.array([s["theta"][n] for n in node])
        ok = dof >= 0
        out[np.nonzero(ok)[0], dof[ok]] += vals[ok, a]
    return out


def modal_step(omega, dt, f):
    """Exact response of q'' + w^2 q = f(t) from rest, f linear between the samples (columns:
    modes). Returns q at the samples."""
    wd = omega * dt
    k = omega * omega
    cos, sin = np.cos(wd), np.sin(wd)
    a, bb = cos, sin / omega
    c = (sin / wd - cos) / k
    d = (1.0 - sin / wd) / k
    a1, b1 = -omega * sin, cos
    c1 = (-1.0 / dt + omega * sin + cos / dt) / k
    d1 = (1.0 - cos) / (k * dt)
    q = np.zeros_like(f)
    qi = np.zeros(f.shape[1])
    vi = np.zeros(f.shape[1])
    for n in range(f.shape[0] - 1):
        fi, fj = f[n], f[n + 1]
        qn = a * qi + bb * vi + c * fi + d * fj
        vi = a1 * qi + b1 * vi + c1 * fi + d1 * fj
        qi = qn
        q[n + 1] = qi
    return q


def numpy_job(per_metre, steps):
    """The whole job; returns the results and the time it took."""
    t0 = time.perf_counter()
    k, m, spans = assemble(per_metre)
    omega, phi = eigen(k, m, MODES)
    t1 = time.perf_counter()
    total = sum(s[0] for s in SPANS)
    duration = total / SPEED
    t = np.linspace(0.0, duration, steps + 1)
    pos = SPEED * t
    # The load position's span and local x; modal forces P V_m(vt).
    ends = np.cumsum([0.0] + [s[0] for s in SPANS])
    modal_force = np.zeros((len(t), MODES))
    for s_idx in range(len(SPANS)):
        on = (pos >= ends[s_idx]) & (pos <= ends[s_idx + 1])
        if s_idx > 0:
            on &= pos > ends[s_idx]
        if np.any(on):
            rows = deflection_operator(spans, s_idx, pos[on] - ends[s_idx])
            modal_force[on] = FORCE * rows @ phi
    q = modal_step(omega, t[1] - t[0], modal_force)
    at_point = deflection_operator(spans, POINT_SPAN, [POINT_X])[0] @ phi  # V_m(x_r)
    dynamic = q @ at_point
    static = modal_force @ (at_point / omega**2)
    # Exact static (all DOFs): K^-1 at the point's load vector is the influence line.
    line = np.linalg.solve(k, deflection_operator(spans, POINT_SPAN, [POINT_X])[0])
    static_exact = np.zeros_like(t)
    for s_idx in range(len(SPANS)):
        on = (pos >= ends[s_idx]) & (pos <= ends[s_idx + 1])
        if s_idx > 0:
            on &= pos > ends[s_idx]
        if np.any(on):
            static_exact[on] = FORCE * deflection_operator(spans, s_idx, pos[on] - ends[s_idx]) @ line
    t2 = time.perf_counter()
    dmax, smax = dynamic.max(), static.max()
    return dict(
        ndof=k.shape[0],
        elements=[s["ne"] for s in spans],
        steps=steps,
        omega=omega,
        time=t,
        dynamic=dynamic,
        dynamic_max=dmax,
        static_max=smax,
        static_exact_max=static_exact.max(),
        amplification=100.0 * (dmax - smax) / smax,
        t_modes_s=t1 - t0,
        t_response_s=t2 - t1,
        t_total_s=t2 - t0,
    )


def rust_job(reps, model):
    subprocess.run(
        ["cargo", "build", "--release", "--quiet", "--example", "compare_response"],
        cwd=ROOT,
        check=True,
    )
    exe = os.path.join(ROOT, "target", "release", "examples", "compare_response")
    out = subprocess.run(
        [exe, "--reps", str(reps), "--model", model], capture_output=True, text=True, check=True
    )
    return json.loads(out.stdout)


def median_run(fn, reps):
    runs = [fn() for _ in range(reps)]
    times = sorted(r["t_total_s"] for r in runs)
    best = runs[-1]
    best["t_total_s"] = times[len(times) // 2]
    best["t_modes_s"] = sorted(r["t_modes_s"] for r in runs)[len(runs) // 2]
    best["t_response_s"] = sorted(r["t_response_s"] for r in runs)[len(runs) // 2]
    return best


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--reps", type=int, default=5)
    ap.add_argument("--out", default=os.path.join(ROOT, "scripts", "results", "compare_numpy.txt"))
    args = ap.parse_args()

    rust = rust_job(max(args.reps, 20), "exact")
    rust_paper = rust_job(3, "paper")
    # The NumPy solution at its working resolution (elements of about 6 m, 0.01 s steps), and
    # at twice the resolution in space and time, for its discretisation error.
    coarse = median_run(lambda: numpy_job(1 / 6.25, 6350), args.reps)
    fine = numpy_job(2 / 6.25, 12700)

    w_r = np.array(rust["omega"])
    rel = lambda a, b: abs(a - b) / abs(b)
    lines = []
    say = lines.append
    say("# Rust engine vs an independent NumPy implementation, one run of scripts/compare_numpy.py")
    say(f"# {time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}, {os.cpu_count()} cores, "
        f"numpy {np.__version__}, python {sys.version.split()[0]}")
    say("")
    say("Job: Innoshima (hinged-span girder, cable hinged to the towers, N != 0), Timoshenko girder")
    say("(exact model), 12 modes, unit force at v = 20 m/s, deflection at x = 385 m in span 2.")
    say("")
    say("Timing (median; the Rust engine in-process, release build; NumPy end to end):")
    say(f"  Rust   modes {rust['t_modes_s']*1e3:8.2f} ms  response {rust['t_response_s']*1e3:8.2f} ms"
        f"  total {rust['t_total_s']*1e3:8.2f} ms  ({rust['reps']} reps)")
    say(f"  NumPy  modes {coarse['t_modes_s']*1e3:8.2f} ms  response {coarse['t_response_s']*1e3:8.2f} ms"
        f"  total {coarse['t_total_s']*1e3:8.2f} ms  ({args.reps} reps; {coarse['ndof']} DOFs, "
        f"elements {coarse['elements']}, {coarse['steps']} steps)")
    ratio = coarse["t_total_s"] / rust["t_total_s"]
    say(f"  ratio NumPy / Rust (total): {ratio:.1f}x   (modes {coarse['t_modes_s']/rust['t_modes_s']:.1f}x, "
        f"response {coarse['t_response_s']/rust['t_response_s']:.1f}x)")
    say("")
    say("Agreement (Rust exact model vs NumPy FE; 'disc.' = NumPy coarse vs NumPy fine, its own")
    say("discretisation error):")
    say("  mode  omega Rust [rad/s]  omega NumPy      rel. diff   disc.")
    for i in range(MODES):
        say(f"  {i+1:4d}  {w_r[i]:16.8f}  {coarse['omega'][i]:14.8f}  {rel(coarse['omega'][i], w_r[i]):10.2e}"
            f"  {rel(coarse['omega'][i], fine['omega'][i]):8.1e}")
    for key, label in [
        ("dynamic_max", "dynamic max [m]"),
        ("static_max", "static max, 12 modes [m]"),
        ("static_exact_max", "static max, exact [m]"),
    ]:
        say(f"  {label:26s} Rust {rust[key]:.8e}  NumPy {coarse[key]:.8e}  rel. diff "
            f"{rel(coarse[key], rust[key]):.2e}  disc. {rel(coarse[key], fine[key]):.1e}")
    say(f"  {'amplification [%]':26s} Rust {rust['amplification']:.6f}  NumPy {coarse['amplification']:.6f}"
        f"  diff {abs(coarse['amplification'] - rust['amplification']):.2e}"
        f"  disc. {abs(coarse['amplification'] - fine['amplification']):.1e}")
    hist = np.interp(rust["time"], coarse["time"], coarse["dynamic"])
    dev = np.max(np.abs(hist - np.array(rust["dynamic"]))) / np.max(np.abs(rust["dynamic"]))
    say(f"  dynamic history, largest difference over the forced phase / its peak: {dev:.2e}")
    # The NumPy error estimate: an O(h^2) FE error e gives coarse - fine = 3/4 e, so Rust and
    # NumPy agree to the NumPy discretisation when |coarse - Rust| is about 4/3 |coarse - fine|.
    ratios = [rel(coarse["omega"][i], w_r[i]) / rel(coarse["omega"][i], fine["omega"][i]) for i in range(MODES)]
    above = all(coarse["omega"][i] >= w_r[i] for i in range(MODES))
    say(f"  |NumPy - Rust| / |NumPy coarse - fine| for the 12 frequencies: {min(ratios):.2f} to {max(ratios):.2f}")
    say("  (4/3 for an O(h^2) error: the NumPy model converges to the Rust values; FE frequencies")
    say(f"  are upper bounds of the exact ones, and every NumPy omega lies above the Rust one: {above})")
    say("")
    say("Paper model (Eq. 16 as printed, the service's default) for reference: the FE model solves")
    say("the exact (self-adjoint) model, so it is not compared with it:")
    say(f"  omega_1 {rust_paper['omega'][0]:.6f} rad/s, dynamic max {rust_paper['dynamic_max']:.6e} m, "
        f"amplification {rust_paper['amplification']:.4f} %")
    text = "\n".join(lines) + "\n"
    print(text, end="")
    os.makedirs(os.path.dirname(args.out), exist_ok=True)
    with open(args.out, "w") as f:
        f.write(text)


if __name__ == "__main__":
    main()
