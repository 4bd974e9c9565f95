// Tests of policies/film.cpp: FiLM starts as the identity, the generator and the
// modulation match central finite differences (double), and a batch that repeats commands
// gives what its columns give one by one.
#include "policies/film.h"

#include <gtest/gtest.h>

#include <utility>
#include <vector>

#include "grad_check.h"

namespace gear::policies {
namespace {

using testing::expect_close_grad;
using testing::numeric_grad;
using testing::randn;

// initialised, then every parameter moved (a fresh output layer is all zero)
Vec<double> trained_like(const FilmGenerator<double>& gen, const ParamLayout& L, Rng& rng) {
  Vec<double> theta(L.size());
  gen.init(theta.data(), rng);
  for (Eigen::Index i = 0; i < theta.size(); ++i) theta(i) += 0.3 * rng.normal();
  return theta;
}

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
  Vec<double> theta = trained_like(gen, L, rng);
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

// a batch whose commands repeat (as a PPO minibatch's do): the generator runs on the
// distinct columns only, and its outputs and gradients are those of the columns taken one
// at a time
TEST(Film, RepeatedCommandsMatchColumnByColumn) {
  Rng rng(3);
  ParamLayout L;
  const int F = 6, B = 9;
  FilmGenerator<double> gen(L, "film", 5, 7, 2 * F);
  const Vec<double> theta = trained_like(gen, L, rng);
  const Mat<double> distinct = randn(5, 3, rng);
  const int pick[B] = {0, 1, 0, 2, 2, 0, 1, 0, 2};
  Mat<double> cmd(5, B);
  for (int j = 0; j < B; ++j) cmd.col(j) = distinct.col(pick[j]);
  const Mat<double> dg = randn(2 * F, B, rng);

  typename FilmGenerator<double>::Cache c;
  gen.forward(theta.data(), cmd, c);
  EXPECT_EQ(c.distinct, 3);
  Vec<double> g_batch = Vec<double>::Zero(theta.size());
  gen.backward(theta.data(), cmd, dg, c, g_batch.data(), nullptr);
  Vec<double> g_dc = Vec<double>::Zero(theta.size());  // asking for dL/dc: per-column path
  Mat<double> dc;
  gen.backward(theta.data(), cmd, dg, c, g_dc.data(), &dc);
  ASSERT_EQ(dc.cols(), B);

  Vec<double> g_cols = Vec<double>::Zero(theta.size());
  for (int j = 0; j < B; ++j) {
    typename FilmGenerator<double>::Cache one;
    gen.forward(theta.data(), cmd.col(j), one);
    EXPECT_LT((one.g.col(0) - c.g.col(j)).norm(), 1e-12) << "column " << j;
    Mat<double> dc_j;
    gen.backward(theta.data(), cmd.col(j), dg.col(j), one, g_cols.data(), &dc_j);
    EXPECT_LT((dc_j.col(0) - dc.col(j)).norm(), 1e-12 * dc_j.norm()) << "column " << j;
  }
  EXPECT_GT(g_cols.norm(), 1e-6);
  EXPECT_LT((g_batch - g_cols).norm(), 1e-12 * g_cols.norm());
  EXPECT_LT((g_dc - g_cols).norm(), 1e-12 * g_cols.norm());

  // an empty batch: nothing generated, no gradient
  typename FilmGenerator<double>::Cache none;
  gen.forward(theta.data(), Mat<double>(5, 0), none);
  EXPECT_EQ(none.g.cols(), 0);
  Vec<double> g_none = Vec<double>::Zero(theta.size());
  gen.backward(theta.data(), Mat<double>(5, 0), Mat<double>(2 * F, 0), none, g_none.data(), nullptr);
  EXPECT_EQ(g_none.norm(), 0.0);
}


// in float, as the agent runs: a column's generated [Δγ; β] is bitwise the same whatever
// else its batch holds (how many distinct commands, and where it sits), for the widths the
// variants use and ragged ones, so evaluation does not depend on how episodes are split
TEST(Film, ColumnOutputDoesNotDependOnItsBatch) {
  for (const auto& [hidden, out] : std::vector<std::pair<int, int>>{
           {64, 2 * 128 * 2}, {64, 2 * 27}, {64, 2 * 40}, {64, 2 * 9}, {64, 100}, {7, 54}, {3, 10}, {1, 2}}) {
    Rng rng(4);
    ParamLayout L;
    FilmGenerator<float> gen(L, "film", 5, hidden, out);
    Vec<float> theta(L.size());
    for (Eigen::Index i = 0; i < theta.size(); ++i) theta(i) = static_cast<float>(0.3 * rng.normal());
    const Mat<float> all = randn(5, 11, rng).cast<float>();
    typename FilmGenerator<float>::Cache full;
    gen.forward(theta.data(), all, full);
    for (int n = 1; n <= 11; ++n) {
      // the last n columns, the first of them repeated
      Mat<float> part(5, n + 1);
      part.leftCols(n) = all.rightCols(n);
      part.col(n) = all.col(11 - n);
      typename FilmGenerator<float>::Cache c;
      gen.forward(theta.data(), part, c);
      for (int j = 0; j < n; ++j)
        EXPECT_TRUE(c.g.col(j) == full.g.col(11 - n + j))
            << "hidden " << hidden << ", out " << out << ", n " << n << ", column " << j;
      EXPECT_EQ(c.distinct, n);
    }
  }
}

}  // namespace
}  // namespace gear::policies
