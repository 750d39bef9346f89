// TetGen in a child process. TetGen 1.5.0 (Debian's libtet) crashes with SIGSEGV in its memory
// clean-up after some errors (e.g. intersecting facets) instead of throwing, so it never runs in
// the caller's process.
#include "unfold/tet/tetgen_process.hpp"

#include <fcntl.h>
#include <poll.h>
#include <sys/wait.h>
#include <tetgen.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <vector>

#include "unfold/common/timing.hpp"

namespace unfold::tet::detail {
namespace {

using Clock = std::chrono::steady_clock;

std::string tetgen_error_text(int code) {
  switch (code) {
    case 1: return "out of memory";
    case 2: return "internal error";
    case 3: return "intersecting facets";
    case 4: return "very small input feature";
    case 5: return "two very close input facets";
    case 10: return "invalid input";
    default: return "error code " + std::to_string(code);
  }
}

bool write_all(int fd, const void* data, size_t bytes) {
  const char* p = static_cast<const char*>(data);
  while (bytes > 0) {
    const ssize_t k = write(fd, p, bytes);
    if (k < 0 && errno == EINTR) continue;
    if (k <= 0) return false;
    p += k;
    bytes -= static_cast<size_t>(k);
  }
  return true;
}

// Child side: runs TetGen and writes [int32 status][int64 points][int64 tets][points][tets].
[[noreturn]] void tetgen_child(int fd, const Eigen::MatrixXd& P, const Eigen::MatrixXi* F, const std::string& switches,
                               bool verbose) {
  // TetGen prints its log and its errors on stdout, even with -Q; stdout is the caller's data
  // (`unfold query --json`), so the log goes to stderr when asked for, else nowhere.
  if (verbose) {
    dup2(STDERR_FILENO, STDOUT_FILENO);
  } else {
    const int null = open("/dev/null", O_WRONLY);
    if (null >= 0) dup2(null, STDOUT_FILENO);
  }
  tetgenio in, res;
  in.firstnumber = 0;
  in.numberofpoints = static_cast<int>(P.rows());
  in.pointlist = new REAL[3 * P.rows()];
  for (Eigen::Index i = 0; i < P.rows(); ++i)
    for (int j = 0; j < 3; ++j) in.pointlist[3 * i + j] = P(i, j);
  if (F) {
    in.numberoffacets = static_cast<int>(F->rows());
    in.facetlist = new tetgenio::facet[F->rows()];
    for (Eigen::Index f = 0; f < F->rows(); ++f) {
      tetgenio::facet& fc = in.facetlist[f];
      tetgenio::init(&fc);
      fc.numberofpolygons = 1;
      fc.polygonlist = new tetgenio::polygon[1];
      tetgenio::init(&fc.polygonlist[0]);
      fc.polygonlist[0].numberofvertices = 3;
      fc.polygonlist[0].vertexlist = new int[3];
      for (int j = 0; j < 3; ++j) fc.polygonlist[0].vertexlist[j] = (*F)(f, j);
    }
  }
  tetgenbehavior b;
  std::vector<char> sw(switches.begin(), switches.end());
  sw.push_back('\0');
  std::int32_t status = 0;
  if (!b.parse_commandline(sw.data())) {
    status = 10;
  } else {
    try {
      tetrahedralize(&b, &in, &res);
    } catch (int code) {
      status = code == 0 ? 2 : code;
    } catch (...) {
      status = 2;
    }
  }
  std::fflush(stdout);
  bool ok = write_all(fd, &status, sizeof status);
  if (status == 0) {
    const std::int64_t np = res.numberofpoints, nt = res.numberoftetrahedra, nc = res.numberofcorners;
    ok = ok && write_all(fd, &np, sizeof np) && write_all(fd, &nt, sizeof nt);
    ok = ok && write_all(fd, res.pointlist, sizeof(REAL) * 3 * np);
    // One write for all tets: one 16-byte write per tet woke the parent for each (0.13 s at 45K
    // tets against 9 ms).
    std::vector<std::int32_t> tets(static_cast<std::size_t>(4 * nt));
    for (std::int64_t t = 0; t < nt; ++t)
      for (int j = 0; j < 4; ++j) tets[4 * t + j] = res.tetrahedronlist[t * nc + j] - res.firstnumber;
    ok = ok && write_all(fd, tets.data(), sizeof(std::int32_t) * tets.size());
  }
  close(fd);
  _exit(ok ? 0 : 1);  // no destructors: TetGen's clean-up is where it crashes
}

}  // namespace

// Runs TetGen on points P (with facets F when given, else a Delaunay tetrahedralization) in a
// child process: TetGen 1.5 crashes (SIGSEGV in its memory clean-up) after some errors instead
// of throwing, and a crash there must not take the caller down. Returns an empty string on
// success, else why it failed.
std::string run_tetgen(const Eigen::MatrixXd& P, const Eigen::MatrixXi* F, const std::string& switches,
                       bool verbose, TetgenMesh& out, int timeout_seconds) {
  int fds[2];
  if (pipe(fds) != 0) return std::string("pipe failed: ") + std::strerror(errno);
  std::fflush(stdout);
  std::fflush(stderr);
  const pid_t pid = fork();
  if (pid < 0) {
    close(fds[0]);
    close(fds[1]);
    return std::string("fork failed: ") + std::strerror(errno);
  }
  if (pid == 0) {
    close(fds[0]);
    tetgen_child(fds[1], P, F, switches, verbose);
  }
  close(fds[1]);
  std::string data;
  char buf[1 << 16];
  const auto start = Clock::now();
  bool timed_out = false;
  while (true) {
    pollfd p{fds[0], POLLIN, 0};
    const int left_ms = static_cast<int>(1000 * (timeout_seconds - seconds_since(start)));
    if (left_ms <= 0) {
      timed_out = true;
      break;
    }
    const int r = poll(&p, 1, std::min(left_ms, 60000));
    if (r < 0 && errno == EINTR) continue;
    if (r < 0) break;
    if (r == 0) continue;
    const ssize_t k = read(fds[0], buf, sizeof buf);
    if (k < 0 && errno == EINTR) continue;
    if (k <= 0) break;
    data.append(buf, static_cast<size_t>(k));
  }
  close(fds[0]);
  if (timed_out) kill(pid, SIGKILL);
  int wstatus = 0;
  while (waitpid(pid, &wstatus, 0) < 0 && errno == EINTR) {
  }
  if (timed_out) return "TetGen took longer than " + std::to_string(timeout_seconds) + " s";
  if (WIFSIGNALED(wstatus)) {
    // The crash comes after TetGen reported an error; its code is not known then.
    return std::string("TetGen crashed (") + strsignal(WTERMSIG(wstatus)) + ")";
  }
  std::int32_t status = -1;
  if (data.size() < sizeof status) return "TetGen process returned nothing";
  std::memcpy(&status, data.data(), sizeof status);
  if (status != 0) return "TetGen: " + tetgen_error_text(status);
  std::int64_t np = 0, nt = 0;
  size_t off = sizeof status;
  if (data.size() < off + 2 * sizeof(std::int64_t)) return "TetGen output truncated";
  std::memcpy(&np, data.data() + off, sizeof np);
  std::memcpy(&nt, data.data() + off + sizeof np, sizeof nt);
  off += 2 * sizeof(std::int64_t);
  if (np < 0 || nt < 0 || data.size() != off + sizeof(double) * 3 * np + sizeof(std::int32_t) * 4 * nt)
    return "TetGen output truncated";
  if (nt == 0) return "TetGen produced no tets";
  out.V.resize(np, 3);
  // Copied row by row: the points start 20 bytes into the message, so reading them in place as
  // doubles would be a misaligned access (undefined behaviour, and UBSan reports it).
  for (std::int64_t i = 0; i < np; ++i) {
    double row[3];
    std::memcpy(row, data.data() + off + sizeof row * i, sizeof row);
    for (int j = 0; j < 3; ++j) out.V(i, j) = row[j];
  }
  off += sizeof(double) * 3 * np;
  out.T.resize(nt, 4);
  for (std::int64_t t = 0; t < nt; ++t) {
    std::int32_t tet[4];
    std::memcpy(tet, data.data() + off + sizeof tet * t, sizeof tet);
    for (int j = 0; j < 4; ++j) out.T(t, j) = tet[j];
  }
  return {};
}

}  // namespace unfold::tet::detail
