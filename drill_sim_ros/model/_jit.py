"""The one JIT decorator of the kernel: cached, numpy error model (no zero-division checks in
the hot loop; a division by zero gives inf or nan, which the health check reports)."""

from numba import njit


def kernel_jit(func):
    """Compile `func` with numba (a no-op under NUMBA_DISABLE_JIT=1)."""
    return njit(cache=True, error_model="numpy")(func)
