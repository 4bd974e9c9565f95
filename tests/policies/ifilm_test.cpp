// Tests of policies/ifilm.cpp: one scale per ρ₁ field (both components), shift on ρ₀
// only, identity at zero, and gradients against central finite differences (double).
#include "policies/ifilm.h"

#include <gtest/gtest.h>

#include "grad_check.h"

namespace gear::policies {
namespace {

using testing::expect_close_grad;
using testing::numeric_grad;
using testing::randn;

TEST(IFilm, ScalesEachFieldAsAWholeAndShiftsOnlyScalars) {
  Mat<double> u(1, 1), v(2, 1), dg0(1, 1), b0(1, 1), dg1(1, 1), uo(1, 1), vo(2, 1);
  u << 2.0;
  v << 3.0, 4.0;  // one field (3, 4)
  dg0 << 0.5;
  b0 << -1.0;
  dg1 << 1.0;
  ifilm_forward<double>(u, v, dg0, b0, dg1, uo, vo);
  EXPECT_DOUBLE_EQ(uo(0), 2.0 * 1.5 - 1.0);
  EXPECT_DOUBLE_EQ(vo(0), 6.0);  // the direction of the field is kept
  EXPECT_DOUBLE_EQ(vo(1), 8.0);
  dg0.setZero();
  b0.setZero();
  dg1.setZero();
  ifilm_forward<double>(u, v, dg0, b0, dg1, uo, vo);
  EXPECT_EQ(uo, u);
  EXPECT_EQ(vo, v);
}

TEST(IFilm, GradientsMatchFiniteDifferences) {
  Rng rng(1);
  const int m = 3, n = 2, B = 4;
  // all inputs in one vector so one numeric gradient covers them
  Vec<double> p(m * B + 2 * n * B + 2 * m * B + n * B);
  for (Eigen::Index i = 0; i < p.size(); ++i) p(i) = rng.normal();
  const Mat<double> wu = randn(m, B, rng), wv = randn(2 * n, B, rng);
  const auto unpack = [&](int at, int rows) { return Eigen::Map<Mat<double>>(p.data() + at, rows, B); };
  const int ou = 0, ov = m * B, og0 = ov + 2 * n * B, ob0 = og0 + m * B, og1 = ob0 + m * B;
  const auto loss = [&] {
    Mat<double> uo(m, B), vo(2 * n, B);
    ifilm_forward<double>(unpack(ou, m), unpack(ov, 2 * n), unpack(og0, m), unpack(ob0, m),
                          unpack(og1, n), uo, vo);
    return (uo.array() * wu.array()).sum() + (vo.array() * wv.array()).sum();
  };
  Mat<double> dg0(m, B), db0(m, B), dg1(n, B), du(m, B), dv(2 * n, B);
  ifilm_backward<double>(unpack(ou, m), unpack(ov, 2 * n), unpack(og0, m), unpack(og1, n), wu, wv,
                         dg0, db0, dg1, du, dv);
  Vec<double> g(p.size());
  g << Eigen::Map<Vec<double>>(du.data(), du.size()), Eigen::Map<Vec<double>>(dv.data(), dv.size()),
      Eigen::Map<Vec<double>>(dg0.data(), dg0.size()), Eigen::Map<Vec<double>>(db0.data(), db0.size()),
      Eigen::Map<Vec<double>>(dg1.data(), dg1.size());
  expect_close_grad(g, numeric_grad(p, loss), "ifilm");
}

}  // namespace
}  // namespace gear::policies
