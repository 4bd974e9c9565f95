// Tests of policies/layers.cpp: dense and activations against central finite differences
// (double), and the dense layer's shape checks.
#include "policies/layers.h"

#include <gtest/gtest.h>

#include "grad_check.h"

namespace gear::policies {
namespace {

using testing::expect_close_grad;
using testing::numeric_grad;
using testing::randn;

TEST(Dense, GradientsMatchFiniteDifferences) {
  Rng rng(1);
  ParamLayout L;
  Dense<double> d(L, "d", 5, 3);
  Vec<double> theta(L.size());
  d.init(theta.data(), rng, 1.0);
  for (Eigen::Index i = 0; i < theta.size(); ++i) theta(i) += 0.1 * rng.normal();  // bias ≠ 0
  Mat<double> x = randn(5, 4, rng), w = randn(3, 4, rng), y;
  const auto loss = [&] {
    d.forward(theta.data(), x, y);
    return (y.array() * w.array()).sum();
  };
  loss();
  Vec<double> g = Vec<double>::Zero(theta.size());
  Mat<double> dx;
  d.backward(theta.data(), x, w, g.data(), &dx);
  expect_close_grad(g, numeric_grad(theta, loss), "dense parameters");
  Vec<double> xv = Eigen::Map<Vec<double>>(x.data(), x.size());
  const auto loss_x = [&] {
    x = Eigen::Map<Mat<double>>(xv.data(), 5, 4);
    return loss();
  };
  expect_close_grad(Eigen::Map<Vec<double>>(dx.data(), dx.size()), numeric_grad(xv, loss_x),
                    "dense inputs");
}

TEST(Dense, AccumulatesAndChecksShapes) {
  Rng rng(2);
  ParamLayout L;
  Dense<double> d(L, "d", 2, 2);
  EXPECT_EQ(L.size(), 6);
  EXPECT_NE(L.find("d.w"), nullptr);
  Vec<double> theta(L.size());
  d.init(theta.data(), rng, 1.0);
  Mat<double> x = randn(2, 3, rng), y, dy = randn(2, 3, rng);
  d.forward(theta.data(), x, y);
  Vec<double> g1 = Vec<double>::Zero(6), g2 = Vec<double>::Zero(6);
  d.backward(theta.data(), x, dy, g1.data(), nullptr);
  d.backward(theta.data(), x, dy, g2.data(), nullptr);
  d.backward(theta.data(), x, dy, g2.data(), nullptr);
  EXPECT_LT((g2 - 2 * g1).norm(), 1e-12);
  Mat<double> bad = randn(3, 3, rng);
  EXPECT_THROW(d.forward(theta.data(), bad, y), std::invalid_argument);
  EXPECT_THROW(Dense<double>(L, "z", 0, 2), std::invalid_argument);
}

// an activation's backward against finite differences of its forward
template <class Fwd, class Bwd>
void check_activation(Fwd fwd, Bwd bwd, const char* what) {
  Rng rng(3);
  Mat<double> x = randn(4, 6, rng) * 2.0, w = randn(4, 6, rng), y;
  fwd(x, y);
  Mat<double> d = w;
  bwd(y, d);
  Vec<double> xv = Eigen::Map<Vec<double>>(x.data(), x.size());
  const auto loss = [&] {
    Mat<double> xm = Eigen::Map<Mat<double>>(xv.data(), 4, 6), ym;
    fwd(xm, ym);
    return (ym.array() * w.array()).sum();
  };
  expect_close_grad(Eigen::Map<Vec<double>>(d.data(), d.size()), numeric_grad(xv, loss), what);
}

TEST(Activations, GradientsMatchFiniteDifferences) {
  check_activation([](const Mat<double>& x, Mat<double>& y) { elu_forward<double>(x, y); },
                   [](const Mat<double>& y, Mat<double>& d) { elu_backward<double>(y, d); }, "elu");
  check_activation([](const Mat<double>& x, Mat<double>& y) { tanh_forward<double>(x, y); },
                   [](const Mat<double>& y, Mat<double>& d) { tanh_backward<double>(y, d); }, "tanh");
  check_activation([](const Mat<double>& x, Mat<double>& y) { sigmoid_forward<double>(x, y); },
                   [](const Mat<double>& y, Mat<double>& d) { sigmoid_backward<double>(y, d); },
                   "sigmoid");
}

TEST(Activations, EluValues) {
  Mat<double> x(1, 3), y;
  x << -1.0, 0.0, 2.0;
  elu_forward<double>(x, y);
  EXPECT_NEAR(y(0), std::exp(-1.0) - 1.0, 1e-15);
  EXPECT_EQ(y(1), 0.0);
  EXPECT_EQ(y(2), 2.0);
}

}  // namespace
}  // namespace gear::policies
