// Small helpers shared by the network tests.
#pragma once
#include "grad_check.h"
#include "physics/rng.h"
#include "policies/networks.h"

namespace gear::policies::testing {

// randn: grad_check.h
inline Vec<double> init_params(const Network<double>& net, Rng& rng, double noise) {
  Vec<double> theta(net.param_count());
  net.init(theta.data(), rng);
  for (Eigen::Index i = 0; i < theta.size(); ++i) theta(i) += noise * rng.normal();
  return theta;
}

inline Mat<double> run(const Network<double>& net, const Vec<double>& theta, const Mat<double>& x,
                       const Eigen::VectorXi& task) {
  auto c = net.make_cache();
  Mat<double> y(net.out_dim(), x.cols());
  net.forward(theta.data(), x, task, *c, y);
  return y;
}

inline std::vector<int> iota(int lo, int hi) {
  std::vector<int> r;
  for (int i = lo; i < hi; ++i) r.push_back(i);
  return r;
}

}  // namespace gear::policies::testing
