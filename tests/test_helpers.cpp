#include "test_helpers.hpp"

#include <sys/wait.h>

#include <cmath>
#include <cstdio>
#include <map>
#include <numbers>
#include <random>
#include <vector>

#include "unfold/common/error.hpp"
#include "unfold/energy/tet_volume.hpp"
#include "unfold/example/articulated_shape.hpp"

namespace unfold::testing {

void articulated_example(int vertices, unsigned pose_seed, Eigen::MatrixXd& V, Eigen::MatrixXi& F) {
  example::ArticulatedShapeOptions o;
  o.target_vertices = vertices;
  o.pose_seed = pose_seed;
  example::articulated_shape(o, V, F);
}

void cube_tet_mesh(int k, double jitter, Eigen::MatrixXd& V, Eigen::MatrixXi& T) {
  const int m = k + 1;
  auto id = [m](int x, int y, int z) { return x + m * (y + m * z); };
  V.resize(m * m * m, 3);
  std::mt19937 rng(7);
  for (int z = 0; z < m; ++z)
    for (int y = 0; y < m; ++y)
      for (int x = 0; x < m; ++x) {
        Eigen::RowVector3d p(x, y, z);
        for (int c = 0; c < 3; ++c) p[c] += jitter * (static_cast<double>(rng()) / rng.max() - 0.5);
        V.row(id(x, y, z)) = p / k;
      }
  // Kuhn subdivision: 6 tets around the cell diagonal 0 -> 7.
  const int perms[6][3] = {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}};
  T.resize(6 * k * k * k, 4);
  int t = 0;
  for (int z = 0; z < k; ++z)
    for (int y = 0; y < k; ++y)
      for (int x = 0; x < k; ++x)
        for (const auto& p : perms) {
          int c[3] = {x, y, z};
          int tet[4];
          tet[0] = id(c[0], c[1], c[2]);
          for (int s = 0; s < 3; ++s) {
            ++c[p[s]];
            tet[s + 1] = id(c[0], c[1], c[2]);
          }
          const double vol = energy::tet_volume(V.row(tet[0]), V.row(tet[1]), V.row(tet[2]), V.row(tet[3]));
          if (vol < 0) std::swap(tet[2], tet[3]);
          T.row(t++) << tet[0], tet[1], tet[2], tet[3];
        }
}

void unit_square_grid(int k, Eigen::MatrixXd& V, Eigen::MatrixXi& F, bool alternate_diagonals) {
  V.resize((k + 1) * (k + 1), 3);
  F.resize(2 * k * k, 3);
  for (int y = 0; y <= k; ++y)
    for (int x = 0; x <= k; ++x) V.row(y * (k + 1) + x) << double(x) / k, double(y) / k, 0;
  int f = 0;
  for (int y = 0; y < k; ++y)
    for (int x = 0; x < k; ++x) {
      const int a = y * (k + 1) + x, b = a + 1, c = a + k + 1, d = c + 1;
      if (!alternate_diagonals || (x + y) % 2 == 0) {
        F.row(f++) << a, b, d;
        F.row(f++) << a, d, c;
      } else {
        F.row(f++) << a, b, c;
        F.row(f++) << b, d, c;
      }
    }
}

void unit_icosphere(int levels, Eigen::MatrixXd& V, Eigen::MatrixXi& F) {
  const double t = (1.0 + std::sqrt(5.0)) / 2.0;
  std::vector<Eigen::Vector3d> P = {{-1, t, 0}, {1, t, 0}, {-1, -t, 0}, {1, -t, 0}, {0, -1, t}, {0, 1, t},
                                    {0, -1, -t}, {0, 1, -t}, {t, 0, -1}, {t, 0, 1}, {-t, 0, -1}, {-t, 0, 1}};
  for (auto& p : P) p.normalize();
  std::vector<Eigen::Vector3i> T = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11},
                                    {1, 5, 9},  {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
                                    {3, 9, 4},  {3, 4, 2},  {3, 2, 6},   {3, 6, 8},  {3, 8, 9},
                                    {4, 9, 5},  {2, 4, 11}, {6, 2, 10},  {8, 6, 7},  {9, 8, 1}};
  for (int l = 0; l < levels; ++l) {
    std::map<std::pair<int, int>, int> mid;
    auto midpoint = [&](int a, int b) {
      const auto key = std::minmax(a, b);
      auto it = mid.find(key);
      if (it != mid.end()) return it->second;
      P.push_back((P[a] + P[b]).normalized());
      return mid[key] = static_cast<int>(P.size()) - 1;
    };
    std::vector<Eigen::Vector3i> next;
    for (const auto& tri : T) {
      const int a = midpoint(tri[0], tri[1]), b = midpoint(tri[1], tri[2]), c = midpoint(tri[2], tri[0]);
      next.push_back({tri[0], a, c});
      next.push_back({tri[1], b, a});
      next.push_back({tri[2], c, b});
      next.push_back({a, b, c});
    }
    T = next;
  }
  V.resize(static_cast<Eigen::Index>(P.size()), 3);
  for (size_t i = 0; i < P.size(); ++i) V.row(static_cast<Eigen::Index>(i)) = P[i].transpose();
  F.resize(static_cast<Eigen::Index>(T.size()), 3);
  for (size_t i = 0; i < T.size(); ++i) F.row(static_cast<Eigen::Index>(i)) = T[i].transpose();
}

std::pair<int, int> fold_vertex_over_neighbour(Eigen::MatrixXd& V, const Eigen::MatrixXi& F) {
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    if (F(f, 0) > 12 && F(f, 1) > 12) {
      const int v = F(f, 0), u = F(f, 1);
      const Eigen::RowVector3d pu = V.row(u), pv = V.row(v);
      V.row(v) = (pu + 0.5 * (pu - pv)).normalized();
      return {v, u};
    }
  return {-1, -1};
}

void box(double a, double b, double c, Eigen::MatrixXd& V, Eigen::MatrixXi& F) {
  V.resize(8, 3);
  for (int i = 0; i < 8; ++i) V.row(i) << (i & 1 ? a : 0), (i & 2 ? b : 0), (i & 4 ? c : 0);
  F.resize(12, 3);
  F << 0, 2, 1, 1, 2, 3, 4, 5, 6, 5, 7, 6, 0, 1, 4, 1, 5, 4, 2, 6, 3, 3, 6, 7, 0, 4, 2, 2, 4, 6, 1, 3, 5, 3, 7, 5;
}

void torus(double R, double r, int nu, int nv, Eigen::MatrixXd& V, Eigen::MatrixXi& F) {
  V.resize(nu * nv, 3);
  F.resize(2 * nu * nv, 3);
  for (int i = 0; i < nu; ++i)
    for (int j = 0; j < nv; ++j) {
      const double u = 2 * std::numbers::pi * i / nu, v = 2 * std::numbers::pi * j / nv;
      V.row(i * nv + j) << (R + r * std::cos(v)) * std::cos(u), (R + r * std::cos(v)) * std::sin(u), r * std::sin(v);
      const int a = i * nv + j, b = ((i + 1) % nu) * nv + j, c = ((i + 1) % nu) * nv + (j + 1) % nv,
                d = i * nv + (j + 1) % nv;
      F.row(2 * a) << a, b, c;
      F.row(2 * a + 1) << a, c, d;
    }
}

Eigen::VectorXd central_difference_gradient(const std::function<double(const Eigen::VectorXd&)>& f,
                                            const Eigen::VectorXd& x, double h) {
  Eigen::VectorXd g(x.size());
  for (Eigen::Index i = 0; i < x.size(); ++i) {
    Eigen::VectorXd xp = x, xm = x;
    xp[i] += h;
    xm[i] -= h;
    g[i] = (f(xp) - f(xm)) / (2 * h);
  }
  return g;
}

Eigen::MatrixXd central_difference_jacobian(const std::function<Eigen::VectorXd(const Eigen::VectorXd&)>& f,
                                            const Eigen::VectorXd& x, double h) {
  Eigen::MatrixXd J;
  for (Eigen::Index j = 0; j < x.size(); ++j) {
    Eigen::VectorXd xp = x, xm = x;
    xp[j] += h;
    xm[j] -= h;
    const Eigen::VectorXd column = (f(xp) - f(xm)) / (2 * h);
    if (j == 0) J.resize(column.size(), x.size());
    J.col(j) = column;
  }
  return J;
}

std::string run_command(const std::string& command, int& status, bool merge_stderr) {
  std::string out;
  FILE* pipe = ::popen((merge_stderr ? command + " 2>&1" : command).c_str(), "r");
  if (!pipe) {
    status = -1;
    return out;
  }
  char buffer[4096];
  size_t got;
  while ((got = std::fread(buffer, 1, sizeof buffer, pipe)) > 0) out.append(buffer, got);
  const int raw = ::pclose(pipe);
  status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  return out;
}

std::string shared_data_dir() {
#ifdef UNFOLD_DATA_DIR
  if (std::filesystem::is_directory(UNFOLD_DATA_DIR)) return UNFOLD_DATA_DIR;
#endif
  return {};
}

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const unfold::Error& e) {
    return e.what();
  }
  return "(no error)";
}

}  // namespace unfold::testing
