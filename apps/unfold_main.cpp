// unfold: detail-preserving canonical poses of articulated shapes. Thin front end over the
// library: each command is in apps/commands/, shared conventions in cli_common.
#include <cstdio>
#include <exception>
#if defined(__GLIBC__)
#include <malloc.h>
#endif
#include <dlfcn.h>

#include <cstdlib>

#include "cli_common.hpp"
#include "unfold/common/error.hpp"

int main(int argc, char** argv) {
  using namespace unfold::cli;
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
  CLI::App app{"unfold: detail-preserving mesh unfolding for non-rigid shape retrieval", "unfold"};
  app.require_subcommand(1);
  app.fallthrough();
  auto& g = global_options();
  app.add_flag("-q,--quiet", g.quiet, "no progress or warnings on stderr");
  app.add_flag("-v,--verbose", g.verbose, "more detail on stderr (solver iterations)");
  app.add_option("--threads", g.threads, "worker threads (0 = all cores)")->check(CLI::NonNegativeNumber);
  add_pose_command(app);
  add_tetrahedralize_command(app);
  add_example_command(app);
  add_evaluate_command(app);
  add_render_command(app);
  add_correspond_command(app);
  add_check_command(app);
  add_index_command(app);
  add_simplify_command(app);
  add_query_command(app);
  add_benchmark_command(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::RuntimeError& e) {  // a command's own exit code, its messages already printed
    return e.get_exit_code();
  } catch (const CLI::ParseError& e) {
    std::fprintf(stderr, "unfold: error: %s\n", e.what());
    return 2;
  } catch (const unfold::Error& e) {
    unfold::cli::end_progress();
    std::fprintf(stderr, "unfold: error: %s\n", e.what());
    return 1;
  } catch (const std::exception& e) {
    unfold::cli::end_progress();
    std::fprintf(stderr, "unfold: error: internal: %s\n", e.what());
    return 1;
  }
  return 0;
}
