#pragma once
// The two ways the paper compares canonical poses (Sec. 4.2.3): CM-BOF histograms (Table III, IV)
// and the correspondence cost of Eq. 10 (Table II), behind one interface for query and benchmark.
#include <Eigen/Core>
#include <functional>
#include <string>
#include <vector>

#include "unfold/descriptor/cmbof.hpp"
#include "unfold/retrieval/correspondence_cost.hpp"
#include "unfold/retrieval/shape_database.hpp"

namespace unfold::retrieval {

/// The two matchers of Sec. 4.2.3: CM-BOF histograms or the correspondence cost (Eq. 10).
enum class Matcher { cmbof, correspondence };

/// "cmbof" or "corr"; throws unfold::Error otherwise.
Matcher matcher_from_string(const std::string& name);
std::string to_string(Matcher matcher);  ///< "cmbof" or "corr", as matcher_from_string reads

/// How CM-BOF weighs the words of its view distance: idf = the database's inverse view
/// frequencies (descriptor::inverse_view_frequency), none = every word 1, as Lian et al.
enum class WordWeighting { idf, none };
/// "idf" or "none"; throws unfold::Error otherwise.
WordWeighting word_weighting_from_string(const std::string& name);
std::string to_string(WordWeighting weighting);  ///< "idf" or "none", as word_weighting_from_string reads

/// What a matcher needs of one shape: its CM-BOF histograms or its correspondence samples.
struct MatchingDescriptor {
  descriptor::ViewHistograms histograms;  ///< Matcher::cmbof
  Eigen::MatrixXd samples;                ///< Matcher::correspondence: k x 3, see correspondence_samples
};

/// The columns of a ShapeRecord a matcher reads (histograms, or the geometry).
Columns matcher_columns(Matcher matcher);

/// The descriptor of a stored shape (record loaded with matcher_columns). Throws
/// unfold::Error(record name, ...) when the record lacks it (CM-BOF histograms not computed).
MatchingDescriptor matching_descriptor(const ShapeRecord& record, Matcher matcher);

/// Distance of one descriptor to another (CM-BOF clock-matching distance in [0, 1], with the
/// view distance's words weighted by word_weights, or unweighted when it is empty; or the
/// correspondence cost, which ignores word_weights).
double matching_distance(const MatchingDescriptor& a, const MatchingDescriptor& b, Matcher matcher,
                         const descriptor::WordWeights& word_weights);

/// Distances from the query to every model, in parallel (oneTBB).
std::vector<double> query_distances(const MatchingDescriptor& query, const std::vector<MatchingDescriptor>& models,
                                    Matcher matcher, const descriptor::WordWeights& word_weights);

/// The N x N matrix of matching_distance(i, j), diagonal 0. CM-BOF distances are symmetric and
/// computed once per pair; correspondence costs likewise (correspondence_cost_matrix). `progress`
/// gets (pairs done, pairs in all).
Eigen::MatrixXf distance_matrix(const std::vector<MatchingDescriptor>& shapes, Matcher matcher,
                                const descriptor::WordWeights& word_weights,
                                const std::function<void(std::int64_t, std::int64_t)>& progress = {});

/// The successfully indexed shapes of a database, ready to match, in the database's order.
struct MatchableShapes {
  std::vector<std::string> names, labels, sources;
  std::vector<MatchingDescriptor> descriptors;
  /// CM-BOF with WordWeighting::idf: the inverse view frequencies of these shapes' histograms;
  /// empty otherwise (unweighted). A property of the database, like its vocabulary: a query is
  /// matched with the weights of the database it is matched against.
  descriptor::WordWeights word_weights;
  /// CM-BOF: a hash of the word weighting and of every shape's name and stored histograms, in name
  /// order, so it does not depend on the database's row order: equal fingerprints mean equal
  /// distances between the same shapes. Empty for the correspondence cost.
  std::string fingerprint;
  int failed = 0;  ///< shapes recorded as failed, left out
};

/// Loads and decodes (in parallel) what `matcher` needs of every ok shape of db, and the word
/// weights `weighting` asks for (CM-BOF only). Throws unfold::Error("DB: NAME: ...") for a stored
/// descriptor that cannot be decoded.
MatchableShapes load_matchable_shapes(const ShapeDatabase& db, Matcher matcher,
                                      WordWeighting weighting = WordWeighting::idf);

}  // namespace unfold::retrieval
