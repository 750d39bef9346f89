#include "unfold/mds/smacof.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "unfold/common/error.hpp"
#include "unfold/mds/classical_mds.hpp"

namespace unfold::mds {
namespace {

// Symmetrized copy of a k x k matrix, zero diagonal.
Eigen::MatrixXd symmetrized(const Eigen::MatrixXd& M) {
  Eigen::MatrixXd S = 0.5 * (M + M.transpose());
  S.diagonal().setZero();
  return S;
}

// Distances and weights checked and symmetrized; W empty means all ones. Entries with weight 0
// are set to 0 so they can be non-finite in the input.
void prepare(const Eigen::MatrixXd& D, const Eigen::MatrixXd& W, Eigen::MatrixXd& Ds, Eigen::MatrixXd& Ws,
             const char* who) {
  const Eigen::Index k = D.rows();
  if (D.cols() != k) throw Error(std::string(who) + ": distance matrix must be square");
  if (W.size() != 0 && (W.rows() != k || W.cols() != k))
    throw Error(std::string(who) + ": weight matrix must be " + std::to_string(k) + " x " + std::to_string(k));
  if (W.size() != 0) {
    if (!W.allFinite() || (W.array() < 0).any()) throw Error(std::string(who) + ": weights must be finite and >= 0");
    Ws = symmetrized(W);
    Eigen::MatrixXd Dm = D;
    for (Eigen::Index j = 0; j < k; ++j)
      for (Eigen::Index i = 0; i < k; ++i)
        if (Ws(i, j) == 0) Dm(i, j) = 0;
    Ds = symmetrized(Dm);
  } else {
    Ds = symmetrized(D);
  }
  if (!Ds.allFinite()) throw Error(std::string(who) + ": distance matrix has non-finite entries (with weight > 0)");
  if ((Ds.array() < 0).any()) throw Error(std::string(who) + ": distance matrix has negative entries");
}

// One pass over all pairs at X (stored transposed, dims x k, a point per column): the stress of X
// and BX = B(X) X (transposed). Rows in parallel, each row's partial stress stored and summed in
// order, so the result does not depend on the thread schedule.
template <int Dim>
double pass(const Eigen::MatrixXd& Ds, const Eigen::MatrixXd& Ws, const Eigen::MatrixXd& Xt, Eigen::MatrixXd* BXt) {
  using Vec = Eigen::Matrix<double, Dim, 1>;
  const Eigen::Index k = Ds.rows(), dims = Xt.rows();
  const bool weighted = Ws.size() != 0;
  Eigen::VectorXd row_stress(k);
  tbb::parallel_for(tbb::blocked_range<Eigen::Index>(0, k, 16), [&](const tbb::blocked_range<Eigen::Index>& r) {
    Vec acc(dims), diff(dims), xi(dims);
    for (Eigen::Index i = r.begin(); i != r.end(); ++i) {
      acc.setZero();
      xi = Xt.col(i);
      double s = 0;
      const double* dcol = Ds.col(i).data();
      const double* wcol = weighted ? Ws.col(i).data() : nullptr;
      for (Eigen::Index j = 0; j < k; ++j) {
        if (j == i) continue;
        const double w = weighted ? wcol[j] : 1.0;
        if (w == 0) continue;
        diff = xi - Xt.col(j);
        const double d = diff.norm();
        const double e = d - dcol[j];
        if (j > i) s += w * e * e;
        if (d > 0) acc += (w * dcol[j] / d) * diff;
      }
      row_stress[i] = s;
      if (BXt) BXt->col(i) = acc;
    }
  });
  return row_stress.sum();
}

double stress_and_guttman(const Eigen::MatrixXd& Ds, const Eigen::MatrixXd& Ws, const Eigen::MatrixXd& Xt,
                          Eigen::MatrixXd* BXt) {
  switch (Xt.rows()) {
    case 2: return pass<2>(Ds, Ws, Xt, BXt);
    case 3: return pass<3>(Ds, Ws, Xt, BXt);
    default: return pass<Eigen::Dynamic>(Ds, Ws, Xt, BXt);
  }
}

// True when the graph of positive weights connects all k points.
bool weights_connected(const Eigen::MatrixXd& Ws) {
  const Eigen::Index k = Ws.rows();
  if (k == 0) return true;
  std::vector<char> seen(static_cast<size_t>(k), 0);
  std::vector<Eigen::Index> stack{0};
  seen[0] = 1;
  Eigen::Index count = 1;
  while (!stack.empty()) {
    const Eigen::Index i = stack.back();
    stack.pop_back();
    for (Eigen::Index j = 0; j < k; ++j)
      if (!seen[j] && Ws(j, i) > 0) {
        seen[j] = 1;
        ++count;
        stack.push_back(j);
      }
  }
  return count == k;
}

}  // namespace

double stress(const Eigen::MatrixXd& D, const Eigen::MatrixXd& X, const Eigen::MatrixXd& W) {
  Eigen::MatrixXd Ds, Ws;
  prepare(D, W, Ds, Ws, "stress");
  if (X.rows() != D.rows()) throw Error("stress: embedding rows do not match the distance matrix");
  return stress_and_guttman(Ds, Ws, X.transpose(), nullptr);
}

SmacofResult smacof(const Eigen::MatrixXd& D, const Eigen::MatrixXd& X0, const SmacofOptions& options) {
  Eigen::MatrixXd Ds, Ws;
  prepare(D, options.weights, Ds, Ws, "SMACOF");
  const Eigen::Index k = Ds.rows();
  Eigen::MatrixXd X = X0.rows() == 0 ? classical_mds(Ds, 3) : X0;
  if (X.rows() != k) throw Error("SMACOF: X0 has " + std::to_string(X.rows()) + " rows for " + std::to_string(k) + " points");
  if (X.cols() < 1) throw Error("SMACOF: X0 needs at least one column");
  if (!X.allFinite()) throw Error("SMACOF: X0 has non-finite entries");
  const bool weighted = Ws.size() != 0;
  SmacofResult result;
  if (k == 0) {
    result.X = X;
    result.converged = true;
    return result;
  }
  X.rowwise() -= X.colwise().mean();

  // Weighted case: V = sum_{i<j} w_ij (e_i - e_j)(e_i - e_j)^T; V^+ y for a centred y is the
  // solution of (V + 11^T / k) z = y, which is positive definite when the weights connect all points.
  Eigen::LLT<Eigen::MatrixXd> vfactor;
  if (weighted) {
    Eigen::MatrixXd Vm = -Ws;
    Vm.diagonal() = Ws.rowwise().sum();
    Vm.array() += 1.0 / static_cast<double>(k);
    if (!weights_connected(Ws)) throw Error("SMACOF: the positive weights do not connect all points");
    vfactor.compute(Vm);
    if (vfactor.info() != Eigen::Success) throw Error("SMACOF: Cholesky factorization of V failed");
  }
  const double eta2 = weighted ? 0.5 * (Ws.array() * Ds.array().square()).sum() : 0.5 * Ds.array().square().sum();
  const double zero_stress = 1e-24 * eta2;

  Eigen::MatrixXd Xt = X.transpose();
  Eigen::MatrixXd BXt(Xt.rows(), k);
  for (int it = 0;; ++it) {
    const double s = stress_and_guttman(Ds, Ws, Xt, &BXt);
    result.stress.push_back(s);
    const size_t h = result.stress.size();
    if (s <= zero_stress || (h >= 2 && result.stress[h - 2] - s <= options.tolerance * result.stress[h - 2])) {
      result.converged = true;
      break;
    }
    if (it >= options.max_iterations) break;
    // Guttman transform.
    if (weighted) {
      Xt = vfactor.solve(BXt.transpose()).transpose();
    } else {
      Xt = BXt / static_cast<double>(k);
    }
    // B(X) X has zero column sums; remove the rounding drift of the centroid.
    Xt.colwise() -= Xt.rowwise().mean();
    ++result.iterations;
  }
  result.X = Xt.transpose();
  return result;
}

namespace {

template <int Dim>
void out_of_sample(const Eigen::MatrixXd& Yt, const Eigen::MatrixXd& DL, Eigen::MatrixXd& Xt, int max_iterations,
                   double tolerance) {
  using Vec = Eigen::Matrix<double, Dim, 1>;
  const Eigen::Index m = Yt.cols(), n = Xt.cols(), dims = Yt.rows();
  tbb::parallel_for(tbb::blocked_range<Eigen::Index>(0, n, 64), [&](const tbb::blocked_range<Eigen::Index>& r) {
    Vec x(dims), acc(dims), diff(dims);
    for (Eigen::Index a = r.begin(); a != r.end(); ++a) {
      x = Xt.col(a);
      const double* d = DL.col(a).data();
      double previous = -1;
      for (int it = 0;; ++it) {
        acc.setZero();
        double s = 0;
        for (Eigen::Index k = 0; k < m; ++k) {
          diff = x - Yt.col(k);
          const double len = diff.norm();
          s += (len - d[k]) * (len - d[k]);
          acc += Yt.col(k);
          if (len > 0) acc += (d[k] / len) * diff;
        }
        if ((previous >= 0 && previous - s <= tolerance * previous) || it >= max_iterations) break;
        previous = s;
        x = acc / static_cast<double>(m);
      }
      Xt.col(a) = x;
    }
  });
}

}  // namespace

Eigen::MatrixXd smacof_out_of_sample(const Eigen::MatrixXd& Y, const Eigen::MatrixXd& D_landmarks_to_all,
                                     const Eigen::MatrixXd& X0, int max_iterations, double tolerance) {
  const Eigen::Index m = Y.rows(), n = D_landmarks_to_all.cols();
  if (D_landmarks_to_all.rows() != m || X0.rows() != n || X0.cols() != Y.cols())
    throw Error("out-of-sample SMACOF: Y must be m x dims, distances m x n and X0 n x dims");
  if (m == 0) throw Error("out-of-sample SMACOF: no landmarks");
  if (!Y.allFinite() || !D_landmarks_to_all.allFinite() || !X0.allFinite())
    throw Error("out-of-sample SMACOF: non-finite input");
  const Eigen::MatrixXd Yt = Y.transpose();
  Eigen::MatrixXd Xt = X0.transpose();
  switch (Y.cols()) {
    case 2: out_of_sample<2>(Yt, D_landmarks_to_all, Xt, max_iterations, tolerance); break;
    case 3: out_of_sample<3>(Yt, D_landmarks_to_all, Xt, max_iterations, tolerance); break;
    default: out_of_sample<Eigen::Dynamic>(Yt, D_landmarks_to_all, Xt, max_iterations, tolerance); break;
  }
  return Xt.transpose();
}

}  // namespace unfold::mds
