// Tests of policies/film.cpp: FiLM starts as the identity, and the generator and the
// modulation match central finite differences (double).
#include "policies/film.h"

#include <gtest/gtest.h>

#include "grad_check.h"

namespace gear::policies {
namespace {

using testing::expect_close_grad;
using testing::numeric_grad;
using testing::randn;

TEST(Film, FreshGeneratorIsIdentity) {
  Rng rng(1);
  ParamLayout L;
  FilmGenerator<double> gen(L, "film", 5, 8, 2 * 6);
  Vec<double> theta(L.size());
  gen.init(theta.data(), rng);
  typename FilmGenerator<double>::Cache c;
  const Mat<double> cmd = randn(5, 4, rng), x = randn(6, 4, rng);
  gen.forward(theta.data(), cmd, c);
  EXPECT_EQ(c.g.norm(), 0.0);
  Mat<double> y(6, 4);
  film_forward<double>(x, c.g.topRows(6), c.g.bottomRows(6), y);
  EXPECT_EQ(y, x);
}

// y = FiLM(x, gen(c)) — gradients w.r.t. generator parameters, x and c
TEST(Film, GradientsMatchFiniteDifferences) {
  Rng rng(2);
  ParamLayout L;
  const int F = 6, B = 3;
  FilmGenerator<double> gen(L, "film", 5, 7, 2 * F);
  Vec<double> theta(L.size());
  gen.init(theta.data(), rng);
  for (Eigen::Index i = 0; i < theta.size(); ++i) theta(i) += 0.3 * rng.normal();
  Mat<double> cmd = randn(5, B, rng), x = randn(F, B, rng), w = randn(F, B, rng);
  typename FilmGenerator<double>::Cache c;
  Mat<double> y(F, B);
  const auto loss = [&] {
    gen.forward(theta.data(), cmd, c);
    film_forward<double>(x, c.g.topRows(F), c.g.bottomRows(F), y);
    return (y.array() * w.array()).sum();
  };
  loss();
  Mat<double> dg(2 * F, B), dx, dc;
  film_backward<double>(x, c.g.topRows(F), w, dg.topRows(F), dg.bottomRows(F), &dx);
  Vec<double> g = Vec<double>::Zero(theta.size());
  gen.backward(theta.data(), cmd, dg, c, g.data(), &dc);
  expect_close_grad(g, numeric_grad(theta, loss), "generator parameters");
  Vec<double> xv = Eigen::Map<Vec<double>>(x.data(), x.size());
  expect_close_grad(Eigen::Map<Vec<double>>(dx.data(), dx.size()), numeric_grad(xv, [&] {
                      x = Eigen::Map<Mat<double>>(xv.data(), F, B);
                      return loss();
                    }),
                    "FiLM input");
  x = Eigen::Map<Mat<double>>(xv.data(), F, B);
  Vec<double> cv = Eigen::Map<Vec<double>>(cmd.data(), cmd.size());
  expect_close_grad(Eigen::Map<Vec<double>>(dc.data(), dc.size()), numeric_grad(cv, [&] {
                      cmd = Eigen::Map<Mat<double>>(cv.data(), 5, B);
                      return loss();
                    }),
                    "command");
}

}  // namespace
}  // namespace gear::policies
