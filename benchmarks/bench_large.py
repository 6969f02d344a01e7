"""Large state counts: the recursive engine against a modal O(n) floor, and flutter onsets.

What is measured, in one run:

* **forced response**, ``--steps`` (10^6) steps of random generalised forces on bridges
  of heave/torsion sine modes with the streamlined section's properties and model (4
  states per mode: 44, 100, 400 states), streamed in chunks (the record of 10^6 steps
  x 300 outputs would be 2.4 GB): the engine (``indicial.stream``, modal from
  ``MODAL_MIN`` states) against

  - the **floor** written here: the modal recursion any method producing the same
    outputs must do, with nothing else - the inputs projected onto the complex modal
    coordinates (one BLAS product per piece), the diagonal recursion
    ``xi[k+1] = lambda xi[k] + w[k]`` (O(n) per step, a blocked elementwise scan) and
    the outputs ``Re(Z xi)`` (one BLAS product); the eigen-decomposition is not timed;
  - the **dense** engine (``MODAL_MIN`` raised), whose outputs the engine's must equal
    to 1e-9 relative to the peak of each record (q, q', forces) on ``--check-steps``
    steps (also reported: each output row relative to its own peak, harsher for the
    barely excited high modes);

* **flutter onset** at 100 and 400 states (the same bridges) and on the shipped IABSE
  2a bridge (56 states with its fitted rational model): ``flutter_onset`` (eigenpairs
  followed in U) against the dense sweep (``_continuation.MIN_STATES`` raised), same
  onset to 1e-6, with ``track`` on (the default) and off.

Both BLAS settings are reported by running twice: the library's own thread control
(the default) and ``--blas off`` (the library leaves BLAS alone).

Usage: ``python benchmarks/bench_large.py [--steps 1000000] [--states 44,100,400]
[--check-steps 100000] [--flutter-states 100,400] [--blas on|off] [--json FILE]``
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import time

import numpy as np

from indicial import flutter_onset, presets
from indicial.analysis import continuation as _continuation, response
from indicial._support import threads as _threads
from indicial.analysis.response import stream
from indicial.analysis.statespace import assemble
from indicial.structure.modal import ModalStructure

RHO = 1.25
U_FORCED = 10.0  # m/s, below the onset (15.27 m/s)
DT = 1e-3


def bridge(n_modes: int, span: float = 10.0) -> ModalStructure:
    """Heave and torsion sine modes with the streamlined section's properties."""
    import warnings

    sec = presets.STREAMLINED_SECTION
    x = np.linspace(0.0, span, 101)
    shapes = np.zeros((n_modes, 3, x.size))
    f, mass = [], []
    for j in range(n_modes):
        k = j // 2 + 1
        shapes[j, 1 + j % 2] = np.sin(k * np.pi * x / span)
        f.append((sec.f_heave if j % 2 == 0 else sec.f_torsion) * (1 + 0.15 * (k - 1)))
        mass.append((sec.m if j % 2 == 0 else sec.I) * span / 2)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # frequencies above 50 Hz at 400 states
        return ModalStructure.from_modes(x, shapes, f, 0.003, mass, sec.B)


# --------------------------------------------------------------------------- the floor


def _scan(mu, s0, w, out, L=16):
    """out[0] = s0, out[k+1] = mu out[k] + w[k] (elementwise, in place), blocked by L."""
    count, n = w.shape
    if count <= 2 * L:
        out[0] = s0
        for k in range(count):
            np.multiply(out[k], mu, out=out[k + 1])
            out[k + 1] += w[k]
        return
    nb = count // L
    wb = w[:nb * L].reshape(nb, L, n)
    E = wb[:, 0].copy()
    for i in range(1, L):
        E *= mu
        E += wb[:, i]
    starts = np.empty((nb + 1, n), out.dtype)
    _scan(mu ** L, s0, E, starts, L)
    ob = out[:nb * L].reshape(nb, L, n)
    ob[:, 0] = starts[:nb]
    for j in range(L - 1):
        np.multiply(ob[:, j], mu, out=ob[:, j + 1])
        ob[:, j + 1] += wb[:, j]
    out[nb * L] = starts[nb]
    for k in range(nb * L, count):
        np.multiply(out[k], mu, out=out[k + 1])
        out[k + 1] += w[k]


class Floor:
    """The modal recursion with the engine's inputs and outputs and nothing else.

    Complex modal coordinates (one of each conjugate pair, its real part counted
    twice) and real ones for real eigenvalues; per piece: the inputs projected (one
    real BLAS product onto interleaved (re, im) columns), the diagonal recursion, the
    outputs (one real BLAS product).
    """

    def __init__(self, disc, rows):
        lam, V = np.linalg.eig(disc.Phi)
        Vinv = np.linalg.inv(V)
        cp, re = np.flatnonzero(lam.imag > 0), np.flatnonzero(lam.imag == 0)
        self.mu_c, self.mu_r = lam[cp], lam[re].real
        nc, nr = cp.size, re.size
        Gc, Gre = Vinv[cp] @ disc.Gamma, (Vinv[re] @ disc.Gamma).real
        Zc, Zre = 2.0 * (rows @ V[:, cp]), (rows @ V[:, re]).real
        m, p = disc.Gamma.shape[1], rows.shape[0]
        self.G = np.empty((m, 2 * nc + nr))  # columns: re, im of each pair, then reals
        self.G[:, 0:2 * nc:2], self.G[:, 1:2 * nc:2], self.G[:, 2 * nc:] = Gc.real.T, Gc.imag.T, Gre.T
        self.Z = np.empty((2 * nc + nr, p))  # Re(Zc xi) = Re Zc Re xi - Im Zc Im xi
        self.Z[0:2 * nc:2], self.Z[1:2 * nc:2], self.Z[2 * nc:] = Zc.real.T, -Zc.imag.T, Zre.T
        self.T_c, self.T_r = Vinv[cp], Vinv[re].real
        self.nc, self.n = nc, 2 * nc + nr

    def run(self, x0, u, piece=2048):
        """Outputs (steps, p) for inputs u (steps, m) from state x0."""
        steps, nc = u.shape[0], self.nc
        Y = np.empty((steps, self.Z.shape[1]))
        s = np.empty(self.n)
        s[:2 * nc].view(complex)[:] = self.T_c @ x0
        s[2 * nc:] = self.T_r @ x0
        W = np.empty((piece, self.n))
        X = np.empty((piece + 1, self.n))
        for a in range(0, steps, piece):
            k = min(piece, steps - a)
            np.matmul(u[a:a + k], self.G, out=W[:k])
            _scan(self.mu_c, s[:2 * nc].view(complex), W[:k, :2 * nc].view(complex),
                  X[:k + 1, :2 * nc].view(complex))
            _scan(self.mu_r, s[2 * nc:], W[:k, 2 * nc:], X[:k + 1, 2 * nc:])
            np.matmul(X[:k], self.Z, out=Y[a:a + k])
            s = X[k].copy()
        return Y


# --------------------------------------------------------------------------- forced runs


def _forces(N, steps, seed=1):
    return 1e-2 * np.random.default_rng(seed).standard_normal((N, steps + 1))


def _engine(st, f, steps, chunk=1 << 16):
    """Time of the streamed engine; returns (seconds, sum of squares per output)."""
    t0 = time.perf_counter()
    acc = 0.0
    for piece in stream(st, presets.STREAMLINED_MODEL, U_FORCED, RHO, steps * DT, DT,
                        forces=f, chunk=chunk):
        acc += float(np.einsum("ij,ij->", piece.forces, piece.forces))
    return time.perf_counter() - t0, acc


def _floor(disc, rows, f, steps, chunk=1 << 16):
    floor = Floor(disc, rows)
    N = disc.n_coordinates
    t0 = time.perf_counter()
    x = np.zeros(disc.Phi.shape[0])
    acc = 0.0
    for a in range(0, steps + 1, chunk):
        b = min(a + chunk, steps + 1)
        fc = f[:, a:min(b + 1, steps + 1)]
        u = np.empty((b - a, 2 * N))
        u[:, :N] = fc[:, :b - a].T
        nxt = fc[:, 1:b - a + 1].T
        u[:nxt.shape[0], N:] = nxt
        u[nxt.shape[0]:, N:] = fc[:, -1]
        with _threads.limited():  # the same BLAS setting as the engine's
            Y = floor.run(x, u)
        acc += float(np.einsum("ij,ij->", Y[:, 2 * N:], Y[:, 2 * N:]))
        # (the state carried between chunks is not needed for a cost measurement)
    return time.perf_counter() - t0, floor


def _compare(st, f, steps, chunk=1 << 15):
    """Largest difference of engine and dense outputs, relative to each output's peak."""
    args = (st, presets.STREAMLINED_MODEL, U_FORCED, RHO, steps * DT, DT)
    fast = stream(*args, forces=f[:, :steps + 1], chunk=chunk)
    saved = response.MODAL_MIN
    response.MODAL_MIN = 10**9
    try:
        t0 = time.perf_counter()
        dense_pieces = list(stream(*args, forces=f[:, :steps + 1], chunk=chunk))
        t_dense = time.perf_counter() - t0
    finally:
        response.MODAL_MIN = saved
    diff = peak = None
    for a, b in zip(fast, dense_pieces):
        ya = np.vstack([a.q, a.qdot, a.forces])
        yb = np.vstack([b.q, b.qdot, b.forces])
        d = np.abs(ya - yb).max(axis=1)
        p = np.abs(yb).max(axis=1)
        diff = d if diff is None else np.maximum(diff, d)
        peak = p if peak is None else np.maximum(peak, p)
    N = diff.size // 3
    # relative to the peak of each record (q, q', forces: the record's own scale) ...
    groups = [float(diff[g * N:(g + 1) * N].max() / max(peak[g * N:(g + 1) * N].max(), 1e-300))
              for g in range(3)]
    # ... and, harsher, to each row's own peak (a barely excited high mode's row)
    rows = float((diff / np.maximum(peak, 1e-300)).max())
    return max(groups), rows, t_dense


def forced(states, steps, check_steps, say):
    rows_out = []
    for n in states:
        N = n // 4
        st = bridge(N)
        disc = response.discretise(st, presets.STREAMLINED_MODEL, U_FORCED, RHO, DT)
        assert disc.Phi.shape[0] == n, disc.Phi.shape
        f = _forces(N, steps)
        rows = np.zeros((3 * N, n))
        rows[:2 * N, :2 * N] = np.eye(2 * N)
        rows[2 * N:] = disc.C[N:]
        _engine(st, f[:, :2001], 2000)  # warm up
        t_eng, _ = _engine(st, f, steps)
        say(f"forced {n} states: engine {1e6 * t_eng / steps:.3g} us/step")
        t_floor, floor = _floor(disc, rows, f, steps)
        say(f"forced {n} states: floor {1e6 * t_floor / steps:.3g} us/step")
        m = min(check_steps, steps)
        rel, rel_rows, t_dense = _compare(st, f, m)
        say(f"forced {n} states: dense {1e6 * t_dense / m:.3g} us/step, max rel diff {rel:.2g} "
            f"(per row {rel_rows:.2g})")
        plan = response._plan_for(disc.Phi, rows, disc.Gamma, response._BLOCK)
        rows_out.append({
            "states": n, "modes": N, "inputs": 2 * N, "outputs": 3 * N, "steps": steps,
            "engine_path": "modal" if plan.modal else "dense",
            "modal_basis_condition": getattr(plan, "cond", None),
            "engine_s": t_eng, "engine_us_per_step": 1e6 * t_eng / steps,
            "floor_s": t_floor, "floor_us_per_step": 1e6 * t_floor / steps,
            "engine_over_floor": t_eng / t_floor,
            "floor_multiply_adds_per_step": int(floor.G.size + floor.Z.size + floor.n),
            "check_steps": m, "dense_us_per_step": 1e6 * t_dense / m,
            "dense_over_engine": (t_dense / m) / (t_eng / steps),
            "max_relative_difference_vs_dense": rel,
            "max_row_relative_difference_vs_dense": rel_rows,
        })
    return rows_out


# --------------------------------------------------------------------------- flutter


def _time(fn, repeat):
    times, out = [], None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times), out


def flutter(states, repeat, say, iabse=True):
    cases = [(f"sine-mode bridge, {n} states", bridge(n // 4), presets.STREAMLINED_MODEL, RHO)
             for n in states]
    if iabse:
        import warnings

        from indicial.cases.sections import read_case
        from indicial.identify.rational import fit_rational

        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            c = read_case("iabse-2a")
            lo, hi = c.bridge.measured_range
            fit = fit_rational(c.derivatives, 2, U_red_range=(lo, hi))
        cases.append(("IABSE 2a (fitted rational model)", c.section, fit.model, c.rho))
    out = []
    for label, st, model, rho in cases:
        n = assemble(st, model, rho).n_states
        for track in (True, False):
            fast_t, fast = _time(lambda: flutter_onset(st, model, rho, track=track), repeat)
            saved = _continuation.MIN_STATES
            _continuation.MIN_STATES = 10**9
            try:
                dense_t, dense = _time(lambda: flutter_onset(st, model, rho, track=track), 1)
            finally:
                _continuation.MIN_STATES = saved
            rel = abs(fast.U - dense.U) / dense.U if fast.found and dense.found else None
            say(f"flutter {label}, track={track}: {1e3 * fast_t:.4g} ms vs dense "
                f"{1e3 * dense_t:.4g} ms ({dense_t / fast_t:.3g}x), dU/U {rel}")
            out.append({"case": label, "states": n, "track": track,
                        "continuation_s": fast_t, "dense_s": dense_t,
                        "speedup": dense_t / fast_t, "U": fast.U, "U_dense": dense.U,
                        "f": fast.f, "f_dense": dense.f, "relative_difference": rel,
                        "branch": fast.branch, "branch_dense": dense.branch})
    return out


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=10**6)
    parser.add_argument("--states", default="44,100,400")
    parser.add_argument("--check-steps", type=int, default=10**5,
                        help="steps of the equality check against the dense engine")
    parser.add_argument("--flutter-states", default="100,400")
    parser.add_argument("--repeat", type=int, default=1, help="repeats of the fast onsets")
    parser.add_argument("--blas", choices=("on", "off"), default="on",
                        help="on: the library's BLAS thread control (default); off: BLAS "
                             "left alone (its default threads)")
    parser.add_argument("--skip-forced", action="store_true")
    parser.add_argument("--skip-flutter", action="store_true")
    parser.add_argument("--json", help="write the results to this JSON file")
    args = parser.parse_args(argv)
    if args.blas == "off":
        _threads.set_blas_threads(None)

    def say(msg):
        print(msg, file=sys.stderr, flush=True)

    res = {"blas": args.blas, "blas_pools": _threads.info()}
    if not args.skip_forced:
        res["forced"] = forced([int(s) for s in args.states.split(",")], args.steps,
                               args.check_steps, say)
    if not args.skip_flutter:
        res["flutter"] = flutter([int(s) for s in args.flutter_states.split(",") if s],
                                 args.repeat, say)
    for r in res.get("forced", []):
        print(f"forced {r['steps']} steps, {r['states']:>3} states ({r['engine_path']}): "
              f"engine {r['engine_us_per_step']:.3g} us/step, floor "
              f"{r['floor_us_per_step']:.3g} us/step ({r['floor_multiply_adds_per_step']} "
              f"multiply-adds), ratio {r['engine_over_floor']:.2f}; dense "
              f"{r['dense_us_per_step']:.3g} us/step; max rel diff vs dense "
              f"{r['max_relative_difference_vs_dense']:.2g} (each row to its own peak "
              f"{r['max_row_relative_difference_vs_dense']:.2g}) over {r['check_steps']} steps")
    for r in res.get("flutter", []):
        print(f"flutter {r['case']} ({r['states']} states, track={r['track']}): "
              f"{1e3 * r['continuation_s']:.4g} ms vs dense {1e3 * r['dense_s']:.4g} ms, "
              f"{r['speedup']:.3g}x; U {r['U']!r} vs {r['U_dense']!r} "
              f"(rel {r['relative_difference']})")
    if args.json:
        with open(args.json, "w", encoding="utf-8") as fh:
            json.dump(res, fh, indent=2, default=str)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
