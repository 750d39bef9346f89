#include "unfold/solve/process_settings.hpp"

#include <cstdlib>
#if defined(__GLIBC__)
#include <malloc.h>
#endif
#include <dlfcn.h>

namespace unfold::solve {

void configure_process_for_solving() {
#if defined(__GLIBC__)
  // Keep freed memory in the process for the next allocation of the same size. glibc serves
  // blocks above its mmap threshold (at most 32 MiB by its own rule) with fresh pages and unmaps
  // them on free, so every factorization of a solve (MUMPS' workspace, the solver's 4n-vectors)
  // page-faulted its memory in again and the kernel zeroed it: 319K page faults and 5.2 s of
  // system time on a 22K-tet solve of 8.1 s, 24K and 3.6 s of 6.8 s with these settings.
  // Peak memory does not grow: the same blocks are reused.
  mallopt(M_MMAP_THRESHOLD, 1 << 30);
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
#endif
  // One OpenBLAS thread unless the user asks for more: the sparse factorizations' dense fronts
  // are too small for a second one to pay (gen-20k: the same wall time or 10 % less, with half the
  // CPU time: its thread spun in sched_yield). Looked up at run time: the BLAS behind
  // libblas.so.3 need not be OpenBLAS.
  if (std::getenv("OPENBLAS_NUM_THREADS") == nullptr)
    if (void* set_threads = dlsym(RTLD_DEFAULT, "openblas_set_num_threads"))
      reinterpret_cast<void (*)(int)>(set_threads)(1);
}

}  // namespace unfold::solve
