#include "unfold/descriptor/kmeans.hpp"

#include <cstring>

#include "unfold/common/error.hpp"
#include "unfold/descriptor/opencv.hpp"

namespace unfold::descriptor {

RowMatrixXf kmeans_centers(const RowMatrixXf& data, int k, std::uint64_t seed, int max_iterations, double epsilon,
                           const std::string& context) {
  if (k < 1 || data.rows() < k) throw Error(context, "k-means needs at least k >= 1 rows");
  const int d = static_cast<int>(data.cols());
  // cv::Mat over our buffer: kmeans only reads it.
  const cv::Mat samples(static_cast<int>(data.rows()), d, CV_32F, const_cast<float*>(data.data()));
  cv::Mat labels, centers;
  cv::RNG& cv_rng = cv::theRNG();
  const cv::RNG saved = cv_rng;
  cv_rng = cv::RNG(seed);  // cv::RNG maps a zero state to a non-zero one
  try {
    cv::kmeans(samples, k, labels,
               cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, max_iterations, epsilon), 1,
               cv::KMEANS_PP_CENTERS, centers);
  } catch (const cv::Exception& e) {
    cv_rng = saved;
    throw Error(context, std::string("k-means failed: ") + e.what());
  }
  cv_rng = saved;
  RowMatrixXf C(k, d);
  for (int w = 0; w < k; ++w) std::memcpy(C.row(w).data(), centers.ptr<float>(w), d * sizeof(float));
  return C;
}

}  // namespace unfold::descriptor
