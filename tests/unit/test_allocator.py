"""The allocator setting sinew applies before Ipopt runs (ocp.solver.keep_freed_memory): glibc
keeps freed memory at the top of its heap, so MUMPS's per-factorization workspace is not faulted
in afresh each time. Its effect is measured in docs/performance.md ("Memory allocation"); here
only that glibc accepts it."""
import platform

import pytest

from ocp import solver


@pytest.mark.skipif(platform.system() != "Linux" or platform.libc_ver()[0] != "glibc", reason="glibc only")
def test_glibc_accepts_the_heap_top_pad():
    assert solver.keep_freed_memory()
