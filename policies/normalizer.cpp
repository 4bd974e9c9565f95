// Symmetry-preserving running normaliser (see normalizer.h).
#include "policies/normalizer.h"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace gear::policies {

Normalizer::Normalizer(int dim, std::vector<PairRows> pairs) : pairs_(std::move(pairs)) {
  is_pair_.assign(dim, 0);
  for (const auto& p : pairs_) {
    if (p.x < 0 || p.y < 0 || p.x >= dim || p.y >= dim || p.x == p.y || is_pair_[p.x] ||
        is_pair_[p.y])
      throw std::invalid_argument("Normalizer: invalid or overlapping pair (" +
                                  std::to_string(p.x) + ", " + std::to_string(p.y) + ")");
    is_pair_[p.x] = is_pair_[p.y] = 1;
  }
  mean_.setZero(dim);
  var_.setOnes(dim);
  refresh();
}

void Normalizer::update(const CRef<float>& x) {
  if (x.rows() != dim())
    throw std::invalid_argument("Normalizer::update: " + std::to_string(x.rows()) +
                                " rows, expected " + std::to_string(dim()));
  const double n = static_cast<double>(x.cols());
  if (n == 0) return;
  if (!x.allFinite()) throw std::invalid_argument("Normalizer::update: non-finite observation");
  const Eigen::MatrixXd xd = x.cast<double>();
  const double tot = count_ + n;
  const bool fresh = count_ == 0.0;
  for (int r = 0; r < dim(); ++r) {
    if (is_pair_[r]) continue;
    const double mb = xd.row(r).mean();
    const double vb = (xd.row(r).array() - mb).square().mean();
    if (fresh) {
      mean_(r) = mb;
      var_(r) = vb;
    } else {
      const double delta = mb - mean_(r);
      const double m2 = var_(r) * count_ + vb * n + delta * delta * count_ * n / tot;
      mean_(r) += delta * n / tot;
      var_(r) = m2 / tot;
    }
  }
  for (const auto& p : pairs_) {
    const double sb = 0.5 * (xd.row(p.x).array().square() + xd.row(p.y).array().square()).mean();
    const double v = fresh ? sb : (var_(p.x) * count_ + sb * n) / tot;
    mean_(p.x) = mean_(p.y) = 0.0;
    var_(p.x) = var_(p.y) = v;
  }
  count_ = tot;
  refresh();
}

int Normalizer::trace(Graph& g, int x) const {
  return g.affine(x, -shift_, scale_);
}

void Normalizer::apply(const CRef<float>& x, Mat<float>& y) const {
  if (x.rows() != dim())
    throw std::invalid_argument("Normalizer::apply: " + std::to_string(x.rows()) +
                                " rows, expected " + std::to_string(dim()));
  y.resize(x.rows(), x.cols());
  y.array() = (x.array().colwise() - shift_.array()).colwise() * scale_.array();
}

void Normalizer::set_state(double count, const Eigen::VectorXd& mean, const Eigen::VectorXd& var) {
  if (mean.size() != dim() || var.size() != dim())
    throw std::invalid_argument("normaliser: " + std::to_string(mean.size()) + "/" +
                                std::to_string(var.size()) + " statistics, expected " +
                                std::to_string(dim()));
  if (!(count >= 0) || !mean.allFinite() || !var.allFinite() || (var.array() < 0).any())
    throw std::invalid_argument("normaliser: negative or non-finite statistics");
  // the statistics are applied in float: a mean beyond float's range would become ±inf
  constexpr double kFloatMax = std::numeric_limits<float>::max();
  if ((mean.array().abs() > kFloatMax).any() || (var.array() > kFloatMax).any())
    throw std::invalid_argument("normaliser: statistics beyond float's range (|x| > 3.4e38)");
  // a rotating pair is normalised by a scaling of its plane (SPEC §4): statistics that
  // shift it or scale its two rows apart would break the symmetry the network relies on
  for (const auto& p : pairs_)
    if (mean(p.x) != 0.0 || mean(p.y) != 0.0 || var(p.x) != var(p.y))
      throw std::invalid_argument("normaliser: rows " + std::to_string(p.x) + " and " + std::to_string(p.y) +
                                  " form a rotating pair and need mean 0 and one shared variance (SPEC §4)");
  count_ = count;
  mean_ = mean;
  var_ = var;
  refresh();
}

void Normalizer::refresh() {
  shift_ = mean_.cast<float>();
  scale_.resize(dim());
  for (int r = 0; r < dim(); ++r)
    scale_(r) = static_cast<float>(1.0 / std::max(std::sqrt(var_(r)), kMinStd));
}

}  // namespace gear::policies
