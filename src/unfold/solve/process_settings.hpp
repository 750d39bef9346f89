#pragma once
// Process-wide settings under which the sparse solves run fastest on this kind of machine. A
// program that solves calls this once at the start of main (the unfold CLI and the bench tools
// that solve in-process do), before any thread or large allocation exists.

namespace unfold::solve {

/// Keeps freed memory in the process (glibc: mmap and trim thresholds raised to 1 GiB) and gives
/// OpenBLAS one thread unless OPENBLAS_NUM_THREADS is set. Both change the iterates by rounding
/// only. Safe to call more than once; does nothing where the C library or BLAS differ.
void configure_process_for_solving();

}  // namespace unfold::solve
