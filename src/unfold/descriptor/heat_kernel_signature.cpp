#include "unfold/descriptor/heat_kernel_signature.hpp"

#include <fmt/format.h>

#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>
#include <Spectra/SymEigsShiftSolver.h>
#include <algorithm>
#include <cmath>
#include <random>

#include "unfold/common/error.hpp"
#include "unfold/descriptor/kmeans.hpp"

namespace unfold::descriptor {
namespace {

const char* const kContext = "heat kernel signature";

// y = (A - sigma I)^-1 x for Spectra's shift-invert mode, by a sparse LDL^T (A - sigma I is
// positive definite for a Laplacian A and sigma < 0).
class ShiftSolve {
 public:
  using Scalar = double;
  explicit ShiftSolve(const Eigen::SparseMatrix<double>& A) : A_(A) {}
  Eigen::Index rows() const { return A_.rows(); }
  Eigen::Index cols() const { return A_.cols(); }
  void set_shift(double sigma) {
    Eigen::SparseMatrix<double> I(A_.rows(), A_.cols());
    I.setIdentity();
    ldlt_.compute(A_ - sigma * I);
    if (ldlt_.info() != Eigen::Success) throw Error(kContext, "factorization of the shifted Laplacian failed");
  }
  void perform_op(const double* x, double* y) const {
    Eigen::Map<Eigen::VectorXd>(y, A_.rows()) = ldlt_.solve(Eigen::Map<const Eigen::VectorXd>(x, A_.rows()));
  }

 private:
  const Eigen::SparseMatrix<double>& A_;
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> ldlt_;
};

}  // namespace

LaplacianEigenbasis laplacian_eigenbasis(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F, int count) {
  const Eigen::Index n = V.rows();
  if (count < 1 || count > n - 2) throw Error(kContext, fmt::format("{} eigenpairs asked of {} vertices", count, n));
  if (F.cols() != 3 || (F.size() > 0 && (F.minCoeff() < 0 || F.maxCoeff() >= n)))
    throw Error(kContext, "faces must be m x 3 vertex indices in range");
  // Cotangent stiffness: for the corner opposite edge (i, j), K_ij -= cot / 2, K_ii and K_jj += cot / 2.
  std::vector<Eigen::Triplet<double>> entries;
  Eigen::VectorXd mass = Eigen::VectorXd::Zero(n);
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    const Eigen::Vector3d p[3] = {V.row(F(f, 0)), V.row(F(f, 1)), V.row(F(f, 2))};
    const double twice_area = (p[1] - p[0]).cross(p[2] - p[0]).norm();
    if (!(twice_area > 0)) continue;
    for (int c = 0; c < 3; ++c) {
      const int i = F(f, (c + 1) % 3), j = F(f, (c + 2) % 3);
      const Eigen::Vector3d a = p[(c + 1) % 3] - p[c], b = p[(c + 2) % 3] - p[c];
      const double half_cot = 0.5 * a.dot(b) / twice_area;
      entries.emplace_back(i, j, -half_cot);
      entries.emplace_back(j, i, -half_cot);
      entries.emplace_back(i, i, half_cot);
      entries.emplace_back(j, j, half_cot);
      mass[F(f, c)] += twice_area / 6.0;
    }
  }
  for (Eigen::Index i = 0; i < n; ++i)
    if (!(mass[i] > 0)) throw Error(kContext, fmt::format("vertex {} is in no face of positive area", i));
  Eigen::SparseMatrix<double> K(n, n);
  K.setFromTriplets(entries.begin(), entries.end());
  // Symmetric standard form: A = M^-1/2 K M^-1/2, phi = M^-1/2 psi.
  const Eigen::VectorXd inv_sqrt_mass = mass.cwiseSqrt().cwiseInverse();
  const Eigen::SparseMatrix<double> A = inv_sqrt_mass.asDiagonal() * K * inv_sqrt_mass.asDiagonal();
  ShiftSolve op(A);
  // A shift just below 0 (relative to the spectrum's scale, the mean diagonal) keeps A - sigma I
  // definite and makes the lowest eigenvalues the largest of the inverse.
  const double sigma = -1e-8 * A.diagonal().mean();
  const Eigen::Index ncv = std::min<Eigen::Index>(n, std::max<Eigen::Index>(2 * count + 1, 20));
  Spectra::SymEigsShiftSolver<ShiftSolve> eigs(op, count, ncv, sigma);
  eigs.init();
  eigs.compute(Spectra::SortRule::LargestMagn, 1000, 1e-10, Spectra::SortRule::SmallestAlge);
  if (eigs.info() != Spectra::CompInfo::Successful)
    throw Error(kContext, fmt::format("the eigensolver did not converge ({} eigenpairs, {} vertices)", count, n));
  LaplacianEigenbasis basis;
  basis.values = eigs.eigenvalues();
  basis.vectors = inv_sqrt_mass.asDiagonal() * eigs.eigenvectors();
  basis.mass = mass;
  return basis;
}

Eigen::VectorXd log_spaced_times(double t_min, double t_max, int count) {
  if (!(t_min > 0) || !(t_max >= t_min) || count < 1) throw Error(kContext, "times need 0 < t_min <= t_max and count >= 1");
  Eigen::VectorXd t(count);
  for (int j = 0; j < count; ++j)
    t[j] = count == 1 ? t_min : t_min * std::pow(t_max / t_min, double(j) / double(count - 1));
  return t;
}

Eigen::MatrixXd heat_kernel_signature(const LaplacianEigenbasis& basis, const Eigen::VectorXd& times) {
  const Eigen::MatrixXd squared = basis.vectors.array().square();
  Eigen::MatrixXd H(squared.rows(), times.size());
  for (Eigen::Index j = 0; j < times.size(); ++j) {
    const Eigen::VectorXd decay = (-times[j] * basis.values.array().max(0.0)).exp();
    H.col(j) = squared * decay / decay.sum();
  }
  return H;
}

Eigen::MatrixXd train_feature_vocabulary(const std::vector<const Eigen::MatrixXd*>& descriptors, int words,
                                         std::uint64_t seed, int max_training) {
  std::vector<std::pair<int, int>> all;  // (shape, row)
  Eigen::Index d = -1;
  for (std::size_t s = 0; s < descriptors.size(); ++s) {
    if (descriptors[s] == nullptr) throw Error(kContext, "a training shape is null");
    if (d >= 0 && descriptors[s]->cols() != d) throw Error(kContext, "descriptors differ in length");
    d = descriptors[s]->cols();
    for (Eigen::Index r = 0; r < descriptors[s]->rows(); ++r) all.push_back({static_cast<int>(s), static_cast<int>(r)});
  }
  if (words < 1 || all.size() < static_cast<std::size_t>(words))
    throw Error(kContext, fmt::format("{} training descriptors for {} words", all.size(), words));
  std::mt19937_64 rng(seed);
  std::shuffle(all.begin(), all.end(), rng);
  all.resize(std::max<std::size_t>(words, std::min<std::size_t>(all.size(), max_training)));
  RowMatrixXf data(static_cast<Eigen::Index>(all.size()), d);
  for (std::size_t i = 0; i < all.size(); ++i)
    data.row(static_cast<Eigen::Index>(i)) = descriptors[all[i].first]->row(all[i].second).cast<float>();
  return kmeans_centers(data, words, rng(), 100, 1e-6, kContext).cast<double>();
}

double soft_quantization_sigma(const Eigen::MatrixXd& vocabulary) {
  std::vector<double> distances;
  for (Eigen::Index a = 0; a < vocabulary.rows(); ++a)
    for (Eigen::Index b = a + 1; b < vocabulary.rows(); ++b)
      distances.push_back((vocabulary.row(a) - vocabulary.row(b)).norm());
  if (distances.empty()) throw Error(kContext, "soft quantization needs at least 2 words");
  std::nth_element(distances.begin(), distances.begin() + distances.size() / 2, distances.end());
  return 2.0 * distances[distances.size() / 2];
}

Eigen::VectorXd bag_of_features(const Eigen::MatrixXd& descriptors, const Eigen::VectorXd& weights,
                                const Eigen::MatrixXd& vocabulary, double sigma) {
  if (descriptors.cols() != vocabulary.cols() || weights.size() != descriptors.rows() || !(sigma > 0))
    throw Error(kContext, "bag of features: mismatched descriptors, weights or vocabulary");
  Eigen::VectorXd bof = Eigen::VectorXd::Zero(vocabulary.rows());
  Eigen::VectorXd votes(vocabulary.rows());
  for (Eigen::Index x = 0; x < descriptors.rows(); ++x) {
    for (Eigen::Index w = 0; w < vocabulary.rows(); ++w)
      votes[w] = -(descriptors.row(x) - vocabulary.row(w)).squaredNorm() / (2 * sigma * sigma);
    votes = (votes.array() - votes.maxCoeff()).exp();  // stable: the largest vote is exp(0)
    bof += weights[x] * votes / votes.sum();
  }
  return bof / weights.sum();
}

}  // namespace unfold::descriptor
