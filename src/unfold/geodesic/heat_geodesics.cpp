#include "unfold/geodesic/heat_geodesics.hpp"

#include <cholmod.h>
#include <fmt/format.h>
#include <tbb/parallel_for.h>

#include <Eigen/Geometry>
#include <Eigen/SparseCore>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <mutex>

#include "unfold/common/error.hpp"
#include "unfold/common/incidence.hpp"

namespace unfold::geodesic {
namespace {

// A symmetric positive definite matrix factorized once by CHOLMOD; solve() is const and
// thread-safe: it reads the factor only and works with its own cholmod_common.
class CholmodFactor {
 public:
  CholmodFactor(const Eigen::SparseMatrix<double>& A, const char* what) {
    cholmod_start(&common_);
    common_.print = 0;  // failures are reported through the exception below
    const int n = static_cast<int>(A.rows());
    // Lower triangle, column-major (stype = -1).
    int nnz = 0;
    for (int j = 0; j < n; ++j)
      for (Eigen::SparseMatrix<double>::InnerIterator it(A, j); it; ++it)
        if (it.row() >= j) ++nnz;
    cholmod_sparse* S = cholmod_allocate_sparse(n, n, nnz, 1, 1, -1, CHOLMOD_REAL, &common_);
    if (!S) fail(what, "out of memory");
    auto* p = static_cast<int*>(S->p);
    auto* i = static_cast<int*>(S->i);
    auto* x = static_cast<double*>(S->x);
    int k = 0;
    for (int j = 0; j < n; ++j) {
      p[j] = k;
      for (Eigen::SparseMatrix<double>::InnerIterator it(A, j); it; ++it)
        if (it.row() >= j) {
          i[k] = static_cast<int>(it.row());
          x[k] = it.value();
          ++k;
        }
    }
    p[n] = k;
    factor_ = cholmod_analyze(S, &common_);
    const bool ok = factor_ && cholmod_factorize(S, factor_, &common_) && common_.status == CHOLMOD_OK;
    cholmod_free_sparse(&S, &common_);
    if (!ok) fail(what, common_.status == CHOLMOD_NOT_POSDEF ? "matrix not positive definite" : "factorization failed");
  }
  ~CholmodFactor() {
    if (factor_) cholmod_free_factor(&factor_, &common_);
    cholmod_finish(&common_);
  }
  CholmodFactor(const CholmodFactor&) = delete;
  CholmodFactor& operator=(const CholmodFactor&) = delete;

  Eigen::MatrixXd solve(Eigen::MatrixXd B) const {
    cholmod_common c;
    cholmod_start(&c);
    c.print = 0;
    cholmod_dense b{};
    b.nrow = static_cast<size_t>(B.rows());
    b.ncol = static_cast<size_t>(B.cols());
    b.nzmax = b.nrow * b.ncol;
    b.d = b.nrow;
    b.x = B.data();
    b.z = nullptr;
    b.xtype = CHOLMOD_REAL;
    b.dtype = CHOLMOD_DOUBLE;
    cholmod_dense* X = cholmod_solve(CHOLMOD_A, factor_, &b, &c);
    if (!X) {
      cholmod_finish(&c);
      throw Error("heat geodesics: CHOLMOD solve failed");
    }
    Eigen::MatrixXd result = Eigen::Map<const Eigen::MatrixXd>(static_cast<const double*>(X->x), B.rows(), B.cols());
    cholmod_free_dense(&X, &c);
    cholmod_finish(&c);
    return result;
  }

 private:
  [[noreturn]] void fail(const char* what, const char* why) {
    if (factor_) cholmod_free_factor(&factor_, &common_);
    cholmod_finish(&common_);
    throw Error(fmt::format("heat geodesics: {} system: {}", what, why));
  }
  mutable cholmod_common common_;
  cholmod_factor* factor_ = nullptr;
};

constexpr int kBlockColumns = 16;  // right-hand sides per solve

// The heat from a unit spike falls off exponentially with d / sqrt(t): about 400 sqrt(t) from the
// source (400 mean edge lengths at t = h^2) it is below the smallest double and exactly 0, and the
// distances stopped growing there without a word (a 600-ring tube: 4.69 for 6.28). A column whose
// heat is below this fraction of its peak on a whole face of the source's component is solved
// again with the heat time raised by kLongerHeat per level, up to kLongerHeatLevels levels.
constexpr double kHeatUnderflow = 1e-290;
constexpr double kLongerHeat = 16.0;  // sqrt(t) x 4: four times as far per level
constexpr int kLongerHeatLevels = 4;

}  // namespace

struct HeatGeodesics::Impl {
  int n = 0;
  SurfaceComponents comps;
  // Per usable face: its vertices, area and the gradients of the three hat functions.
  std::vector<Eigen::Vector3i> faces;
  std::vector<double> areas;
  std::vector<Eigen::Matrix3d> grads;  // column k = gradient of the hat function of corner k
  std::vector<int> pinned;             // vertices held at phi = 0 (one per component with faces)
  std::vector<char> fixed;             // per vertex: pinned or unreferenced (identity row in K)
  double t = 0.0;
  std::unique_ptr<CholmodFactor> heat, poisson;
  std::unique_ptr<CholmodFactor> heat_dirichlet;  // only for surfaces with boundary
  std::vector<char> boundary;                      // per vertex: on a boundary edge
  // M, K and the identity rows of unreferenced vertices, for the longer heat times (built when a
  // source first needs one; the const solves share them, hence the mutex).
  Eigen::SparseMatrix<double> mass, stiffness, unreferenced_identity;
  mutable std::mutex longer_mutex;
  mutable std::array<std::unique_ptr<CholmodFactor>, kLongerHeatLevels> longer;

  const CholmodFactor& longer_heat(int level) const {
    std::lock_guard<std::mutex> lock(longer_mutex);
    if (!longer[level]) {
      const double factor = std::pow(kLongerHeat, level + 1);
      longer[level] = std::make_unique<CholmodFactor>(mass + (factor * t) * stiffness + unreferenced_identity, "longer heat");
    }
    return *longer[level];
  }

  // True when the heat u of a source in component `label` is below kHeatUnderflow of its peak in
  // magnitude at all three corners of some face of that component: underflow, which leaves the
  // face without a direction (the distances beyond would be flat). Heat that is small or negative
  // at a vertex here and there (obtuse triangles) is not that.
  bool heat_underflows(const Eigen::Ref<const Eigen::VectorXd>& u, int label) const {
    const double tiny = kHeatUnderflow * u.maxCoeff();
    if (!(tiny > 0.0)) return false;
    for (const Eigen::Vector3i& v : faces)
      if (comps.label[v[0]] == label && std::abs(u[v[0]]) < tiny && std::abs(u[v[1]]) < tiny && std::abs(u[v[2]]) < tiny)
        return true;
    return false;
  }

  Eigen::MatrixXd solve_block(const int* sources, int count) const {
    Eigen::MatrixXd B = Eigen::MatrixXd::Zero(n, count);
    for (int j = 0; j < count; ++j)
      if (comps.referenced[sources[j]]) B(sources[j], j) = 1.0;
    Eigen::MatrixXd U;
    if (heat_dirichlet) {
      // Mean of the Neumann and Dirichlet solutions; the Dirichlet one has u = 0 on the boundary
      // (and vanishes for a source on the boundary, leaving the Neumann solution).
      Eigen::MatrixXd Bd = B;
      for (int i = 0; i < n; ++i)
        if (boundary[i]) Bd.row(i).setZero();
      U = heat->solve(std::move(B)) + heat_dirichlet->solve(std::move(Bd));
    } else {
      U = heat->solve(std::move(B));
    }
    // Sources whose heat underflowed in their own component: Neumann heat at a longer time (the
    // distances are smoother there, but they keep growing to the far end).
    for (int j = 0; j < count; ++j) {
      const int s = sources[j];
      if (!comps.referenced[s]) continue;
      for (int level = 0; level < kLongerHeatLevels && heat_underflows(U.col(j), comps.label[s]); ++level) {
        Eigen::MatrixXd spike = Eigen::MatrixXd::Zero(n, 1);
        spike(s, 0) = 1.0;
        U.col(j) = longer_heat(level).solve(std::move(spike)).col(0);
      }
    }
    // Weak divergence of X = -grad u / |grad u|: b_i = sum_f area_f X_f . grad(hat_i)_f, so that
    // K phi = b is the least-squares fit grad phi ~ X (natural boundary conditions). The entries
    // of b sum to zero on each component, so pinning one vertex per component is consistent.
    Eigen::MatrixXd Bp = Eigen::MatrixXd::Zero(n, count);
    tbb::parallel_for(0, count, [&](int j) {
      auto u = U.col(j);
      auto b = Bp.col(j);
      for (size_t f = 0; f < faces.size(); ++f) {
        const Eigen::Vector3i& v = faces[f];
        const Eigen::Vector3d g = grads[f] * Eigen::Vector3d(u[v[0]], u[v[1]], u[v[2]]);
        const double norm = g.norm();
        if (!(norm > 0.0) || !std::isfinite(norm)) continue;  // no heat here (other component)
        const Eigen::Vector3d w = grads[f].transpose() * (-areas[f] / norm * g);
        for (int k = 0; k < 3; ++k) b[v[k]] += w[k];
      }
      for (int i = 0; i < n; ++i)
        if (fixed[i]) b[i] = 0.0;
    });
    Eigen::MatrixXd D = poisson->solve(std::move(Bp));
    const double inf = std::numeric_limits<double>::infinity();
    tbb::parallel_for(0, count, [&](int j) {
      const int s = sources[j];
      auto d = D.col(j);
      const double offset = d[s];
      const int label = comps.label[s];
      for (int i = 0; i < n; ++i) d[i] = comps.label[i] == label ? std::max(0.0, d[i] - offset) : inf;
      d[s] = 0.0;
    });
    return D;
  }
};

HeatGeodesics::HeatGeodesics(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F, const HeatGeodesicsOptions& options)
    : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.comps = surface_components(V, F);
  m.n = static_cast<int>(V.rows());
  const int n = m.n;
  double edge_sum = 0.0;
  std::vector<Eigen::Triplet<double>> stiffness, mass;
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    if (!m.comps.usable_face[f]) continue;
    const Eigen::Vector3i v(F(f, 0), F(f, 1), F(f, 2));
    const Eigen::Vector3d p[3] = {V.row(v[0]), V.row(v[1]), V.row(v[2])};
    const Eigen::Vector3d cross = (p[1] - p[0]).cross(p[2] - p[0]);
    const double twice_area = cross.norm();
    const Eigen::Vector3d normal = cross / twice_area;
    Eigen::Matrix3d g;
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d opposite = p[(k + 2) % 3] - p[(k + 1) % 3];
      g.col(k) = normal.cross(opposite) / twice_area;
      edge_sum += opposite.norm();
    }
    const double area = 0.5 * twice_area;
    for (int a = 0; a < 3; ++a) {
      mass.emplace_back(v[a], v[a], area / 3.0);
      for (int b = 0; b < 3; ++b) stiffness.emplace_back(v[a], v[b], area * g.col(a).dot(g.col(b)));
    }
    m.faces.push_back(v);
    m.areas.push_back(area);
    m.grads.push_back(g);
  }
  const double h = m.faces.empty() ? 1.0 : edge_sum / (3.0 * static_cast<double>(m.faces.size()));
  m.t = options.t_factor * h * h;
  if (!(m.t > 0.0) || !std::isfinite(m.t)) throw Error("heat geodesics: heat time must be positive");

  m.fixed.assign(n, 0);
  for (int v = 0; v < n; ++v)
    if (!m.comps.referenced[v]) m.fixed[v] = 1;
  for (int k = 0; k < m.comps.count; ++k)
    if (m.comps.referenced[m.comps.first_vertex[k]]) {
      m.pinned.push_back(m.comps.first_vertex[k]);
      m.fixed[m.comps.first_vertex[k]] = 1;
    }

  Eigen::SparseMatrix<double> K(n, n), M(n, n);
  K.setFromTriplets(stiffness.begin(), stiffness.end());
  M.setFromTriplets(mass.begin(), mass.end());
  // Heat system M + tK; unreferenced vertices get an identity row below (their u stays 0).
  Eigen::SparseMatrix<double> A = M + m.t * K;
  // Poisson system: K with the rows and columns of pinned and unreferenced vertices replaced by
  // the identity (K is singular: constants per component).
  Eigen::SparseMatrix<double> P = K;
  P.prune([&m](Eigen::Index r, Eigen::Index c, double) { return !m.fixed[r] && !m.fixed[c]; });
  std::vector<Eigen::Triplet<double>> identity;
  for (int v = 0; v < n; ++v)
    if (m.fixed[v]) identity.emplace_back(v, v, 1.0);
  Eigen::SparseMatrix<double> I(n, n);
  I.setFromTriplets(identity.begin(), identity.end());
  P += I;
  std::vector<Eigen::Triplet<double>> unreferenced;
  for (int v = 0; v < n; ++v)
    if (!m.comps.referenced[v]) unreferenced.emplace_back(v, v, 1.0);
  Eigen::SparseMatrix<double> Iu(n, n);
  Iu.setFromTriplets(unreferenced.begin(), unreferenced.end());
  A += Iu;
  m.heat = std::make_unique<CholmodFactor>(A, "heat");
  m.mass = M;
  m.stiffness = K;
  m.unreferenced_identity = Iu;
  // Boundary vertices: endpoints of edges with exactly one usable face.
  m.boundary.assign(n, 0);
  {
    Eigen::MatrixXi usable(static_cast<Eigen::Index>(m.faces.size()), 3);
    for (size_t f = 0; f < m.faces.size(); ++f)
      for (int k = 0; k < 3; ++k) usable(static_cast<Eigen::Index>(f), k) = m.faces[f][k];
    for (const FaceEdge& e : face_edges(usable))
      if (e.faces == 1) m.boundary[e.a] = m.boundary[e.b] = 1;
  }
  if (options.average_boundary_conditions && std::find(m.boundary.begin(), m.boundary.end(), 1) != m.boundary.end()) {
    Eigen::SparseMatrix<double> Ad = A;
    Ad.prune([&m](Eigen::Index r, Eigen::Index c, double) { return !m.boundary[r] && !m.boundary[c]; });
    std::vector<Eigen::Triplet<double>> ones;
    for (int v = 0; v < n; ++v)
      if (m.boundary[v]) ones.emplace_back(v, v, 1.0);
    Eigen::SparseMatrix<double> Ib(n, n);
    Ib.setFromTriplets(ones.begin(), ones.end());
    Ad += Ib;
    m.heat_dirichlet = std::make_unique<CholmodFactor>(Ad, "Dirichlet heat");
  }
  m.poisson = std::make_unique<CholmodFactor>(P, "Poisson");
}

HeatGeodesics::~HeatGeodesics() = default;
HeatGeodesics::HeatGeodesics(HeatGeodesics&&) noexcept = default;
HeatGeodesics& HeatGeodesics::operator=(HeatGeodesics&&) noexcept = default;

int HeatGeodesics::vertex_count() const { return impl_->n; }
const SurfaceComponents& HeatGeodesics::components() const { return impl_->comps; }
double HeatGeodesics::time_step() const { return impl_->t; }

Eigen::VectorXd HeatGeodesics::distances(int source) const {
  if (source < 0 || source >= impl_->n)
    throw Error(fmt::format("geodesic source vertex {} out of range (mesh has {} vertices)", source, impl_->n));
  return impl_->solve_block(&source, 1).col(0);
}

Eigen::MatrixXd HeatGeodesics::distances(const std::vector<int>& sources) const {
  for (int s : sources)
    if (s < 0 || s >= impl_->n)
      throw Error(fmt::format("geodesic source vertex {} out of range (mesh has {} vertices)", s, impl_->n));
  Eigen::MatrixXd D(impl_->n, static_cast<Eigen::Index>(sources.size()));
  for (size_t j0 = 0; j0 < sources.size(); j0 += kBlockColumns) {
    const int count = static_cast<int>(std::min<size_t>(kBlockColumns, sources.size() - j0));
    D.middleCols(static_cast<Eigen::Index>(j0), count) = impl_->solve_block(sources.data() + j0, count);
  }
  return D;
}

Eigen::VectorXd heat_geodesic_distances(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F, int source) {
  if (source < 0 || source >= V.rows())
    throw Error(fmt::format("geodesic source vertex {} out of range (mesh has {} vertices)", source, V.rows()));
  return HeatGeodesics(V, F).distances(source);
}

}  // namespace unfold::geodesic
