"""A sparse LU by Intel MKL's PARDISO (through ``ctypes``), with the analysis kept across factorisations.

The implicit step factors a matrix of one fixed sparsity pattern hundreds of
times per cycle, and the pattern changes only at a T1. PARDISO splits the work
into an analysis (fill-reducing nested-dissection order and symbolic
factorisation, phase 11), a numeric factorisation (phase 22) and solves (phase
33); :class:`Pardiso` keeps the analysis while the pattern stays the same and
redoes it when the pattern changes. The matrix is taken as structurally
symmetric (PARDISO's ``mtype = 1``), which the augmented step matrix of
:mod:`solvers.dynamics.stiff` is, so no weighted matching is needed.

Only the newest factorisation of a :class:`Pardiso` is live (PARDISO holds one
factor per handle); solving with an older :class:`PardisoLU` raises. MKL comes
from the ``mkl`` wheel on x86-64; :func:`available` is false elsewhere and the
callers fall back to SuperLU.

Single precision (``iparm(28)``, with the solves refined in double) was measured on the augmented
step matrices and not kept: at 10^5 bubbles (``h`` = 0.05 s, one thread, CPU, load ~9) the
factorisation took 1.67 s against 2.92 s in double, but a single-precision solve was off by 3.5e-3
(and took 90 ms against 118 ms in double), so the 4-5 corrections a solve needs to reach the double
solve cost more than the factorisation saves at ~5 solves a factorisation; at 10^4 the factorisation
gained 5-45 % and a solve refined to 1e-10 took 48 ms against 17 ms.

The analysis's options were measured on the step matrices' Schur complements (``h`` = 0.05 s;
relaxed foams of 10^4 and 3*10^4 bubbles, 5*10^4 as ``foam bench step`` builds it; one thread, CPU
ms of a factorisation, medians of 3, two runs interleaved, load 5-8) and none is kept: METIS's order
(kept) 643, 3430, 6820 Mflop, 4.69, 16.1, 27.2 M factor entries, 112-134, 454-459, 758-884 ms; its
OpenMP version (``iparm(2)=3``) the same order, 120, 476, 785 ms; minimum degree (``iparm(2)=0``)
811, 4966, 10010 Mflop, 168, 692, 1194 ms; the optimisations of the later phases (``iparm(2)=52``)
0.6-1.2 % more entries, 115-129, 448-471, 724-834 ms; the improved two-level factorisation on one
thread (``iparm(24)=10``) 109-113, 424-443, 752-757 ms, within the noise; the variable-block format
(``iparm(37)=-80``) 128 against 130 ms at 10^4. A geometric nested dissection from the unknowns'
positions (median cuts along the longer side, one side's boundary as the separator, leaves of 8,
passed with ``iparm(5)=1``) needed 2.0-2.5x METIS's flops (1305, 7326, 17370 Mflop; 174, 749-825,
1392-1527 ms): straight cuts through the foam make longer separators than METIS's. The factorisation
runs at 5-9 Gflop/s against MKL's 40 Gflop/s in a 1000^2 dgemm on the same core (the supernodes of a
planar pattern are small), and its flops grow as n^1.5 (nested dissection on a planar graph), its
time as n^1.2 over this range. A solve is the factors' forward and back substitution (28 of its 30.5
ms at 3*10^4); at 10^4 its normwise backward error is 3e-19, one refinement step moves it by 8e-13
and SuperLU's solve differs by 8e-13 (the relative residual, 1e-5, reflects the entries' range).
"""

from __future__ import annotations

import contextlib
import ctypes
import glob
import os
import sys
from typing import Any

import numpy as np
import scipy.sparse as sp

_lib: Any = None  # the loaded library, False once it was not found
_controller: Any = None  # threadpoolctl's controller, made at the first quiet_blas


def _load():
    global _lib
    if _lib is None:
        names = sorted(glob.glob(os.path.join(sys.prefix, "lib", "libmkl_rt.so*")), key=len)
        for name in names + ["libmkl_rt.so"]:
            try:
                _lib = ctypes.CDLL(name)
                break
            except OSError:
                continue
        else:
            _lib = False
        if _lib:
            i32p = ctypes.POINTER(ctypes.c_int32)
            vp = ctypes.c_void_p
            # pt, maxfct, mnum, mtype, phase, n, a, ia, ja, perm, nrhs, iparm, msglvl, b, x, error
            _lib.pardiso.argtypes = [ctypes.POINTER(ctypes.c_int64), i32p, i32p, i32p, i32p, i32p, vp,
                                     i32p, i32p, i32p, i32p, i32p, i32p, vp, vp, i32p]  # fmt: skip
            _lib.pardiso.restype = None
    return _lib


def available() -> bool:
    """Whether MKL's PARDISO could be loaded (the ``mkl`` wheel is installed on x86-64)."""
    return bool(_load())


#: Unknowns from which :func:`threads_for` gives PARDISO MKL's default thread count (the
#: physical cores) instead of one thread; see :func:`threads_for`.
THREADS_FROM = 1_000_000


def threads_for(unknowns: int) -> int:
    """PARDISO's thread count for a matrix of ``unknowns`` rows: 1 below :data:`THREADS_FROM`, else 0 (MKL's).

    Measured (``foam bench step``, augmented step matrices, two cores shared with other
    work, load 6-7): one thread factors faster than two at 10^3 bubbles (wall 43 vs 134 ms,
    CPU 19 vs 56 ms) and at 10^4 (wall 0.57-0.62 vs 0.74-0.84 s, CPU 0.24 vs 0.34 s): the
    second thread waits at PARDISO's barriers for a core another process holds. On an idle
    machine two threads gained ~20% at 10^4. Again with five other processes running (load 5-8), one
    thread against two (with or without the two-level factorisation): 3*10^4 bubbles wall 1.01-1.41
    vs 1.37-1.97 s, CPU 0.40-0.41 vs 0.55-0.62 s; 5*10^4 wall 1.72-1.94 vs 2.46-2.69 s, CPU
    0.78-0.82 vs 1.06-1.11 s.
    """
    return 1 if unknowns < THREADS_FROM else 0


def quiet_blas() -> contextlib.AbstractContextManager:
    """A context in which OpenBLAS runs on one thread, so it does not fight PARDISO's OpenMP threads.

    Between factorisations MKL's threads spin-wait for the next parallel region; a
    multi-threaded OpenBLAS ``dot`` or norm in the meantime gets no core (measured:
    one cycle at 10^4 bubbles 71 s with both pools, 49 s with OpenBLAS on one thread).
    A null context where MKL is absent.
    """
    global _controller
    if not available():
        return contextlib.nullcontext()
    if _controller is None:
        # One controller for the process: scanning the loaded libraries anew at every call left
        # ~5000 objects in reference cycles per driven cycle (freed only by the cyclic collector).
        from threadpoolctl import ThreadpoolController  # type: ignore[import-untyped]

        _controller = ThreadpoolController()
    # threadpoolctl keys a limit by user API or library prefix (libopenblas, libscipy_openblas, ...)
    prefixes = {lib.prefix for lib in _controller.lib_controllers if lib.internal_api == "openblas"}
    return _controller.limit(limits=dict.fromkeys(prefixes, 1))


class PardisoError(RuntimeError):
    """PARDISO returned a nonzero error code (a zero pivot, out of memory, ...)."""


_DOMAIN_PARDISO = 4  # MKL_DOMAIN_PARDISO in mkl_service.h

_ERRORS = {-1: "input inconsistent", -2: "not enough memory", -3: "reordering problem",
           -4: "zero pivot, numerical factorisation failed", -7: "diagonal matrix is singular"}  # fmt: skip


class Pardiso:
    """One PARDISO handle bound to one structurally symmetric sparsity pattern (CSR, sorted, zero-based).

    The analysis is done here, once; :meth:`factor` does the numeric
    factorisation of a matrix with this pattern and the given values.

    Parameters
    ----------
    indptr, indices : ndarray
        The pattern (CSR). It must hold ``(j, i)`` wherever it holds ``(i, j)``
        (store zeros where needed), and the whole diagonal.
    threads : int
        OpenMP threads PARDISO uses for this pattern; 0 (default) is MKL's default, the
        physical cores. The analysis is made for this count, and each call sets it
        (factoring with another count than the analysis's gives NaNs).
    mtype : {1, -2}
        1: structurally symmetric (the full pattern). -2: real symmetric indefinite,
        ``indptr, indices`` the upper triangle (diagonal included); Bunch-Kaufman
        pivoting within supernodes, pivots perturbed to 1e-8 of the norm where they
        vanish, and :meth:`inertia` reports the signs of the factored matrix's eigenvalues.
    perm : ndarray, optional
        A fill-reducing order to use instead of METIS's (e.g. :attr:`perm` of a
        handle for a nearly equal pattern: a T1 changes a few entries, and the
        analysis then skips the nested dissection). :attr:`perm` holds the order used.
    """

    def __init__(self, indptr: np.ndarray, indices: np.ndarray, threads: int = 0, mtype: int = 1,
                 perm: np.ndarray | None = None) -> None:  # fmt: skip
        lib = _load()
        if not lib:
            raise RuntimeError("MKL's PARDISO is not available: install the 'mkl' package (x86-64)")
        self.pt = np.zeros(64, dtype=np.int64)
        self.iparm = np.zeros(64, dtype=np.int32)
        ip = self.iparm
        ip[0] = 1  # the settings below, not PARDISO's defaults
        ip[1] = 2  # METIS nested dissection
        ip[7] = 0  # no iterative refinement: Newton's iteration refines
        if mtype not in (1, -2):
            raise ValueError(f"Pardiso: mtype must be 1 or -2, got {mtype!r}")
        self.mtype = int(mtype)
        ip[9] = 13 if mtype == 1 else 8  # pivot perturbation 1e-13 (1e-8 symmetric indefinite)
        ip[10] = 0  # no scaling ...
        ip[12] = 0  # ... nor weighted matching (the step matrices are diagonally dominant)
        ip[17] = -1  # report the factors' size
        ip[34] = 1  # zero-based indices
        n0 = indptr.size - 1
        if perm is not None and np.asarray(perm).shape == (n0,):
            ip[4] = 1  # the caller's order
            self.perm = np.ascontiguousarray(perm, dtype=np.int32).copy()
        else:
            ip[4] = 2  # METIS's, returned in perm
            self.perm = np.zeros(n0, dtype=np.int32)
        n = indptr.size - 1
        pat = sp.csr_matrix((np.ones(indices.size), indices, indptr), shape=(n, n))
        if mtype == -2:
            if sp.tril(pat, -1).nnz or np.any(pat.diagonal() == 0):
                raise ValueError("Pardiso: a symmetric pattern must be the upper triangle with the whole diagonal")
        elif (pat != pat.T).nnz or np.any(pat.diagonal() == 0):
            raise ValueError("Pardiso: the pattern must be structurally symmetric and hold the whole diagonal")
        self.n = n
        self.threads = int(threads)
        # Two-level parallel factorisation: ~20% faster on two cores; with one thread it made the
        # cycle's implicit steps fail at a drive corner (measured), so it is off there.
        ip[23] = 0 if self.threads == 1 else 1
        self.indptr = np.ascontiguousarray(indptr, dtype=np.int32)
        self.indices = np.ascontiguousarray(indices, dtype=np.int32)
        self.generation = 0
        # Pointers made once: ndarray.ctypes.data_as leaves a small reference cycle at every call.
        i32p = ctypes.POINTER(ctypes.c_int32)
        self._pointers = (self.pt.ctypes.data_as(ctypes.POINTER(ctypes.c_int64)), self.indptr.ctypes.data_as(i32p),
                          self.indices.ctypes.data_as(i32p), self.iparm.ctypes.data_as(i32p),
                          self.perm.ctypes.data_as(i32p))  # fmt: skip
        self._data = np.ones(self.indices.size)
        self._live = False
        self._call(11, self._data)
        self._live = True

    def _call(self, phase: int, data: np.ndarray, b: np.ndarray | None = None) -> np.ndarray:
        """One PARDISO phase; returns the solution (phase 33) or a dummy.

        The thread count is set for PARDISO's domain and, for the duration of the call, on
        the calling thread (MKL's thread-local setting, restored after): the domain's alone
        did not hold. A one-thread handle's factorisation inside the coarsening predictor ran
        an OpenMP worker beside the main thread (measured on a 2000-bubble saddle matrix:
        0.10 s CPU, half of it the worker's, against 0.012 s with the thread-local setting;
        ~0.2 s wall at load 10 against 0.03 s).
        """
        _lib.MKL_Domain_Set_Num_Threads(ctypes.c_int(self.threads), ctypes.c_int(_DOMAIN_PARDISO))
        previous = _lib.MKL_Set_Num_Threads_Local(ctypes.c_int(self.threads))
        try:
            return self._phase(phase, data, b)
        finally:
            _lib.MKL_Set_Num_Threads_Local(ctypes.c_int(previous))

    def _phase(self, phase: int, data: np.ndarray, b: np.ndarray | None) -> np.ndarray:
        i32 = ctypes.c_int32
        err = i32(0)
        one = i32(1)
        rhs = np.zeros(1) if b is None else b
        nrhs = i32(rhs.shape[0] if rhs.ndim == 2 else 1)  # a (k, n) array: k right-hand sides, one per row
        x = np.zeros_like(rhs)
        _lib.pardiso(self._pointers[0], ctypes.byref(one), ctypes.byref(one),
                     ctypes.byref(i32(self.mtype)), ctypes.byref(i32(phase)), ctypes.byref(i32(self.n)),
                     data.ctypes.data, self._pointers[1], self._pointers[2], self._pointers[4], ctypes.byref(nrhs),
                     self._pointers[3], ctypes.byref(i32(0)), rhs.ctypes.data,
                     x.ctypes.data, ctypes.byref(err))  # fmt: skip
        if err.value != 0:
            raise PardisoError(f"PARDISO phase {phase}: error {err.value} ({_ERRORS.get(err.value, 'see MKL docs')})")
        return x

    def factor(self, data: np.ndarray) -> PardisoLU:
        """Factor the matrix of this pattern with values ``data`` (the CSR data array); the older factor dies."""
        data = np.ascontiguousarray(data, dtype=np.float64)
        if data.size != self.indices.size:
            raise ValueError(f"factor: {data.size} values for a pattern of {self.indices.size} entries")
        self.generation += 1  # even if this fails, the old factors are gone
        self._call(22, data)
        self._data = data  # PARDISO may read the matrix again in the solve phase
        return PardisoLU(self, self.generation)

    def inertia(self) -> tuple[int, int, int]:
        """``(positive, negative, perturbed)`` pivots of the last factorisation (``mtype=-2`` only).

        Without perturbed pivots these are the numbers of positive and negative
        eigenvalues of the matrix (Sylvester's law of inertia).
        """
        if self.mtype != -2:
            raise RuntimeError("Pardiso.inertia: only for symmetric indefinite matrices (mtype=-2)")
        return int(self.iparm[21]), int(self.iparm[22]), int(self.iparm[13])

    def nnz_factors(self) -> int:
        """Entries in the factors (PARDISO's ``iparm(18)``), after a factorisation."""
        return int(self.iparm[17])

    def __del__(self) -> None:
        if _lib and getattr(self, "_live", False):
            with contextlib.suppress(Exception):  # nothing to be done at interpreter shutdown
                self._call(-1, self._data)


class PardisoLU:
    """A factorisation held by a :class:`Pardiso` handle; valid until the handle factors again."""

    def __init__(self, owner: Pardiso, generation: int) -> None:
        self.owner, self.generation = owner, generation

    def solve(self, b: np.ndarray) -> np.ndarray:
        """``x`` with ``A x = b`` for the factored ``A``; ``b`` of shape ``(n,)``, or ``(k, n)`` for ``k``
        right-hand sides (one per row, solved in one call)."""
        if self.generation != self.owner.generation:
            raise RuntimeError("this PARDISO factorisation was replaced by a newer one")
        return self.owner._call(33, self.owner._data, np.ascontiguousarray(b, dtype=np.float64))
