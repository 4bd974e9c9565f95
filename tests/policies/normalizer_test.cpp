// Tests of policies/normalizer.cpp: batch-merged statistics equal the statistics of the
// concatenated data, ρ₁ pairs keep zero mean and one shared scale so that normalising
// commutes with rotations, and bad input is refused.
#include "policies/normalizer.h"

#include <gtest/gtest.h>

#include <cmath>

namespace gear::policies {
namespace {

Mat<float> randn(int r, int c, Rng& rng, double mean, double sd) {
  Mat<float> m(r, c);
  for (Eigen::Index i = 0; i < m.size(); ++i) m.data()[i] = static_cast<float>(rng.normal(mean, sd));
  return m;
}

TEST(Normalizer, MergedBatchesEqualOneBatch) {
  Rng rng(1);
  const Mat<float> a = randn(4, 50, rng, 2.0, 3.0), b = randn(4, 70, rng, -1.0, 0.5);
  Normalizer n1(4, {{0, 1}}), n2(4, {{0, 1}});
  n1.update(a);
  n1.update(b);
  Mat<float> ab(4, 120);
  ab << a, b;
  n2.update(ab);
  EXPECT_EQ(n1.count(), 120);
  EXPECT_LT((n1.mean() - n2.mean()).norm(), 1e-9);
  EXPECT_LT((n1.var() - n2.var()).norm(), 1e-9);
  // scalar rows: plain mean and population variance
  const Eigen::RowVectorXd r2 = ab.row(2).cast<double>();
  EXPECT_NEAR(n1.mean()(2), r2.mean(), 1e-9);
  EXPECT_NEAR(n1.var()(2), (r2.array() - r2.mean()).square().mean(), 1e-9);
  // pair rows: zero mean, shared second moment
  EXPECT_EQ(n1.mean()(0), 0.0);
  EXPECT_EQ(n1.mean()(1), 0.0);
  EXPECT_EQ(n1.var()(0), n1.var()(1));
  const double m2 = 0.5 * (ab.row(0).cast<double>().array().square() +
                           ab.row(1).cast<double>().array().square()).mean();
  EXPECT_NEAR(n1.var()(0), m2, 1e-9);
}

TEST(Normalizer, CommutesWithRotationOfPairs) {
  Rng rng(2);
  Normalizer n(5, {{0, 1}, {3, 4}});
  n.update(randn(5, 200, rng, 1.5, 2.0));  // off-centre data: a naive mean would break it
  const Mat<float> x = randn(5, 100, rng, 0.5, 1.0);
  Vec<float> ang(100);
  for (int i = 0; i < 100; ++i) ang(i) = static_cast<float>(rng.uniform(-M_PI, M_PI));
  Mat<float> xr = x, y, yr;
  rotate_pairs<float>(xr, n.pairs(), ang);
  n.apply(x, y);
  n.apply(xr, yr);
  rotate_pairs<float>(y, n.pairs(), ang);
  EXPECT_LT((y - yr).cwiseAbs().maxCoeff(), 1e-5f);
}

TEST(Normalizer, IdentityBeforeUpdatesAndRefusesBadInput) {
  Normalizer n(3, {});
  Rng rng(3);
  const Mat<float> x = randn(3, 4, rng, 0, 1);
  Mat<float> y;
  n.apply(x, y);
  EXPECT_EQ(x, y);
  Mat<float> bad = x;
  bad(1, 1) = NAN;
  EXPECT_THROW(n.update(bad), std::invalid_argument);
  EXPECT_THROW(n.update(randn(2, 4, rng, 0, 1)), std::invalid_argument);
  EXPECT_THROW(Normalizer(3, {{0, 0}}), std::invalid_argument);
  EXPECT_THROW(Normalizer(3, {{0, 1}, {1, 2}}), std::invalid_argument);
  EXPECT_THROW(n.set_state(1, Eigen::VectorXd::Zero(2), Eigen::VectorXd::Ones(2)), std::invalid_argument);
  EXPECT_THROW(n.set_state(1, Eigen::VectorXd::Zero(3), -Eigen::VectorXd::Ones(3)), std::invalid_argument);
  // finite as doubles but ±inf once applied in float
  EXPECT_THROW(n.set_state(1, Eigen::VectorXd::Constant(3, 1e300), Eigen::VectorXd::Ones(3)),
               std::invalid_argument);
  EXPECT_THROW(n.set_state(1, Eigen::VectorXd::Zero(3), Eigen::VectorXd::Constant(3, 1e39)),
               std::invalid_argument);
  n.set_state(1, Eigen::VectorXd::Constant(3, 3e38), Eigen::VectorXd::Ones(3));  // float's range
  // a rotating pair's saved statistics must keep it a scaling of its plane (SPEC §4): a
  // shifted or unevenly scaled pair (a forged or foreign file) is refused, naming its rows
  Normalizer paired(3, {{0, 2}});
  const Eigen::Vector3d var(2.0, 1.0, 2.0);
  paired.set_state(5, Eigen::Vector3d(0.0, 0.7, 0.0), var);
  EXPECT_EQ(paired.mean()(1), 0.7);
  const auto refused = [&](const Eigen::Vector3d& mean, const Eigen::Vector3d& v) {
    try {
      paired.set_state(5, mean, v);
      ADD_FAILURE() << "accepted";
    } catch (const std::invalid_argument& e) {
      EXPECT_STREQ(e.what(), "normaliser: rows 0 and 2 form a rotating pair and need mean 0 and one shared variance (SPEC §4)");
    }
  };
  refused(Eigen::Vector3d(0.1, 0.7, 0.0), var);
  refused(Eigen::Vector3d(0.0, 0.7, -0.1), var);
  refused(Eigen::Vector3d(0.0, 0.7, 0.0), Eigen::Vector3d(2.0, 1.0, 2.5));
  // the refused states changed nothing: the state is still the accepted one
  EXPECT_EQ(paired.mean(), Eigen::VectorXd(Eigen::Vector3d(0.0, 0.7, 0.0)));
  EXPECT_EQ(paired.var(), Eigen::VectorXd(var));
}

TEST(Normalizer, ConstantRowStaysBounded) {
  Normalizer n(1, {});
  Mat<float> zeros = Mat<float>::Zero(1, 10), one = Mat<float>::Ones(1, 1), y;
  n.update(zeros);
  n.apply(one, y);
  EXPECT_FLOAT_EQ(y(0), static_cast<float>(1.0 / Normalizer::kMinStd));
}

}  // namespace
}  // namespace gear::policies
