// Central finite-difference gradient checks shared by the policies tests (double).
#pragma once
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <string>

#include "physics/rng.h"
#include "policies/tensor.h"

namespace gear::policies::testing {

// an r × c matrix of standard normal draws
inline Mat<double> randn(int r, int c, Rng& rng) {
  Mat<double> m(r, c);
  for (Eigen::Index i = 0; i < m.size(); ++i) m.data()[i] = rng.normal();
  return m;
}

// element-wise: |analytic − numeric| ≤ rel · max(|analytic|, |numeric|) + abs_floor
inline void expect_close_grad(const Vec<double>& analytic, const Vec<double>& numeric,
                              const std::string& what, double rel = 1e-3,
                              double abs_floor = 1e-8) {
  ASSERT_EQ(analytic.size(), numeric.size()) << what;
  int bad = 0;
  for (Eigen::Index i = 0; i < analytic.size(); ++i) {
    const double a = analytic(i), n = numeric(i);
    const double tol = rel * std::max(std::abs(a), std::abs(n)) + abs_floor;
    if (!(std::abs(a - n) <= tol)) {
      if (++bad <= 5)
        ADD_FAILURE() << what << ": element " << i << " analytic " << a << " numeric " << n;
    }
  }
  EXPECT_EQ(bad, 0) << what << ": " << bad << " of " << analytic.size() << " elements off";
  // and the gradient is not trivially zero
  EXPECT_GT(analytic.norm(), 1e-6) << what << ": gradient is zero, the check proves nothing";
}

// numeric gradient of f at v by central differences with step h
inline Vec<double> numeric_grad(Vec<double>& v, const std::function<double()>& f,
                                double h = 1e-6) {
  Vec<double> g(v.size());
  for (Eigen::Index i = 0; i < v.size(); ++i) {
    const double keep = v(i);
    v(i) = keep + h;
    const double fp = f();
    v(i) = keep - h;
    const double fm = f();
    v(i) = keep;
    g(i) = (fp - fm) / (2 * h);
  }
  return g;
}

}  // namespace gear::policies::testing
