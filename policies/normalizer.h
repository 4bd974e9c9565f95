// Running observation normaliser (SPEC §4): y = (x − mean) / std, with statistics merged
// batch by batch (Chan et al.). Rows that form a ρ₁ pair keep mean 0 and share one
// variance, the pair's second moment E[(x² + y²)/2], so normalisation is a scaling of the
// plane and commutes with rotations. No clipping: clipping each coordinate would cut the
// rotation-invariant disc into a square.
#pragma once
#include <vector>

#include "policies/equivariant.h"

namespace gear::policies {

class Normalizer {
 public:
  static constexpr double kMinStd = 1e-2;  // floor so near-constant rows stay bounded

  Normalizer() = default;
  Normalizer(int dim, std::vector<PairRows> pairs);
  int dim() const { return static_cast<int>(mean_.size()); }
  const std::vector<PairRows>& pairs() const { return pairs_; }

  // merges the statistics of a batch (dim × B, raw observations)
  void update(const CRef<float>& x);
  // y = (x − mean) / std with the current statistics (identity before any update)
  void apply(const CRef<float>& x, Mat<float>& y) const;
  // appends apply() for one column to an inference graph
  int trace(Graph& g, int x) const;

  double count() const { return count_; }
  const Eigen::VectorXd& mean() const { return mean_; }
  const Eigen::VectorXd& var() const { return var_; }
  // restores saved statistics; throws std::invalid_argument on a size or value mismatch
  void set_state(double count, const Eigen::VectorXd& mean, const Eigen::VectorXd& var);

 private:
  void refresh();
  std::vector<PairRows> pairs_;
  std::vector<int> is_pair_;  // 1 on rows that belong to a pair
  double count_ = 0.0;
  Eigen::VectorXd mean_, var_;
  Eigen::VectorXf shift_, scale_;  // float copies used by apply()
};

}  // namespace gear::policies
