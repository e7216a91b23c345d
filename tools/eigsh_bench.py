#!/usr/bin/env python3
"""Reference run of SciPy's ``eigsh`` (ARPACK, shift-invert) on exported matrices.

Reads ``K`` and ``M`` from Matrix Market files (as written by
``catenary::modal::eigen::export_matrix_market``), computes the ``N`` modes
nearest ``sigma = 0`` with ``scipy.sparse.linalg.eigsh(K, k=N, M=M, sigma=0,
which='LM')``, writes their frequencies (Hz, ascending, one per line) and
prints the wall and CPU time. ``N`` is the number of modes below ``--fmax``:
give it with ``--nev``, or let it be read from the Rust frequency file given
with ``--compare`` (its line count, i.e. the inertia count of the Rust
solver), or, failing both, it is found by repeated ``eigsh`` calls with a
growing ``k`` (slow).

With ``--compare``, the maximum relative frequency difference against the
Rust results is printed.

Example::

    python3 tools/eigsh_bench.py K.mtx M.mtx --fmax 60 \\
        --compare freqs_rust.txt --out freqs_scipy.txt

Needs numpy and scipy (``pip install numpy scipy``).
"""

from __future__ import annotations

import argparse
import math
import sys
import time

import numpy as np
import scipy
import scipy.io
import scipy.sparse
import scipy.sparse.linalg


def load(path: str) -> scipy.sparse.csc_matrix:
    return scipy.sparse.csc_matrix(scipy.io.mmread(path))


def eigsh_freqs(k, m, nev: int) -> np.ndarray:
    vals = scipy.sparse.linalg.eigsh(k, k=nev, M=m, sigma=0.0, which="LM", return_eigenvectors=False)
    vals = np.sort(np.asarray(vals, dtype=float))
    return np.sqrt(np.maximum(vals, 0.0)) / (2.0 * math.pi)


def count_by_growth(k, m, fmax: float) -> int:
    """Smallest N such that eigsh(k=N) reaches past fmax (slow fallback)."""
    n = k.shape[0]
    nev = 32
    while True:
        nev = min(nev, n - 2)
        f = eigsh_freqs(k, m, nev)
        below = int(np.sum(f < fmax))
        if below < nev or nev >= n - 2:
            return below
        nev *= 2


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("k_file")
    ap.add_argument("m_file")
    ap.add_argument("--fmax", type=float, required=True, help="cut-off frequency (Hz)")
    ap.add_argument("--nev", type=int, help="number of modes below fmax")
    ap.add_argument("--compare", help="Rust frequencies (one per line)")
    ap.add_argument("--out", default="freqs_scipy.txt", help="output frequency file")
    args = ap.parse_args()

    k = load(args.k_file)
    m = load(args.m_file)
    print(f"scipy {scipy.__version__}, numpy {np.__version__}; n = {k.shape[0]}, nnz(K) = {k.nnz}, nnz(M) = {m.nnz}")
    try:
        from threadpoolctl import threadpool_info

        for info in threadpool_info():
            print(f"  BLAS: {info.get('internal_api')} {info.get('version')} threads={info.get('num_threads')} "
                  f"arch={info.get('architecture')}")
    except ImportError:
        pass

    rust = None
    if args.compare:
        rust = np.loadtxt(args.compare, ndmin=1)
    nev = args.nev
    if nev is None and rust is not None:
        nev = int(np.sum(rust < args.fmax))
    if nev is None:
        nev = count_by_growth(k, m, args.fmax)
    print(f"computing {nev} modes below {args.fmax} Hz")

    t0 = time.perf_counter()
    c0 = time.process_time()
    f = eigsh_freqs(k, m, nev)
    wall = time.perf_counter() - t0
    cpu = time.process_time() - c0
    np.savetxt(args.out, f, fmt="%.17e")
    below = int(np.sum(f < args.fmax))
    print(f"eigsh: {nev} modes ({below} below fmax), highest {f[-1]:.6f} Hz")
    print(f"eigsh wall time {wall:.3f} s, cpu time {cpu:.3f} s")
    if below != nev:
        print("warning: eigsh returned modes above fmax; the count may be wrong", file=sys.stderr)

    if rust is not None:
        if len(rust) != len(f):
            print(f"mode count differs: rust {len(rust)}, scipy {len(f)}")
        nn = min(len(rust), len(f))
        rel = np.abs(rust[:nn] - f[:nn]) / np.maximum(np.abs(f[:nn]), 1e-300)
        worst = int(np.argmax(rel))
        print(f"max relative frequency difference {rel[worst]:.3e} at mode {worst} "
              f"({rust[worst]:.12f} vs {f[worst]:.12f} Hz)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
