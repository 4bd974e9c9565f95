// Tests of policies/equivariant.cpp: the equivariant linear map and the gated-norm block
// commute with rotations (random angles), their scalar outputs see ρ₁ inputs, and their
// gradients match central finite differences (double).
#include "policies/equivariant.h"

#include <gtest/gtest.h>

#include <cmath>

#include "grad_check.h"

namespace gear::policies {
namespace {

using testing::expect_close_grad;
using testing::numeric_grad;
using testing::randn;

// pairs of an n-field [x; y] feature matrix
std::vector<PairRows> field_pairs(int n) {
  std::vector<PairRows> p;
  for (int k = 0; k < n; ++k) p.push_back({k, n + k});
  return p;
}

Vec<double> random_angles(int n, Rng& rng) {
  Vec<double> a(n);
  for (int i = 0; i < n; ++i) a(i) = rng.uniform(-M_PI, M_PI);
  return a;
}

TEST(EquiLinear, CommutesWithRotation) {
  Rng rng(1);
  ParamLayout L;
  EquiLinear<double> lin(L, "e", 4, 3);
  Vec<double> theta(L.size());
  lin.init(theta.data(), rng, 1.0);
  const int B = 100;
  const Mat<double> z = randn(8, B, rng);
  const Vec<double> ang = random_angles(B, rng);
  Mat<double> zr = z;
  rotate_pairs<double>(zr, field_pairs(4), ang);
  typename EquiLinear<double>::Cache c;
  Mat<double> v, vr;
  lin.forward(theta.data(), z, c, v);
  lin.forward(theta.data(), zr, c, vr);
  rotate_pairs<double>(v, field_pairs(3), ang);  // ρ(θ) f(z)
  EXPECT_LT((vr - v).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(EquiLinear, IsAComplexMultiplication) {
  ParamLayout L;
  EquiLinear<double> lin(L, "e", 1, 1);
  Vec<double> theta(2);
  theta << 2.0, 3.0;  // a = 2, b = 3
  Mat<double> z(2, 1);
  z << 1.0, -1.0;  // 1 − i
  typename EquiLinear<double>::Cache c;
  Mat<double> v;
  lin.forward(theta.data(), z, c, v);
  // (2 + 3i)(1 − i) = 5 + i
  EXPECT_DOUBLE_EQ(v(0), 5.0);
  EXPECT_DOUBLE_EQ(v(1), 1.0);
}

struct BlockFixture {
  ParamLayout L;
  EquiBlock<double> block;
  Vec<double> theta;
  BlockFixture(int s_in, int z_in, int n0, int n1, Rng& rng)
      : block(L, "b", s_in, z_in, n0, n1), theta(L.size()) {
    block.init(theta.data(), rng);
    for (Eigen::Index i = 0; i < theta.size(); ++i) theta(i) += 0.2 * rng.normal();
  }
};

// with and without IFiLM (random, non-identity modulation)
void check_block_equivariance(bool modulated) {
  Rng rng(2);
  BlockFixture f(3, 4, 5, 6, rng);
  const int B = 100;
  const Mat<double> s = randn(3, B, rng), z = randn(8, B, rng);
  // IFiLM factors are invariant: the same for a state and its rotation
  const Mat<double> mod = randn(f.block.ifilm_rows(), B, rng) * 0.5;
  const Vec<double> ang = random_angles(B, rng);
  Mat<double> zr = z;
  rotate_pairs<double>(zr, field_pairs(4), ang);
  typename EquiBlock<double>::Cache c1, c2;
  f.block.forward(f.theta.data(), s, z, c1, modulated ? &mod : nullptr, 0);
  f.block.forward(f.theta.data(), s, zr, c2, modulated ? &mod : nullptr, 0);
  // scalars invariant, fields rotate
  EXPECT_LT((c1.s_out - c2.s_out).cwiseAbs().maxCoeff(), 1e-12);
  Mat<double> z1 = c1.z_out;
  rotate_pairs<double>(z1, field_pairs(6), ang);
  EXPECT_LT((z1 - c2.z_out).cwiseAbs().maxCoeff(), 1e-12);
  // ... and the scalars do depend on the fields (through the norms)
  Mat<double> z3 = z * 1.7;
  typename EquiBlock<double>::Cache c3;
  f.block.forward(f.theta.data(), s, z3, c3, modulated ? &mod : nullptr, 0);
  EXPECT_GT((c3.s_out - c1.s_out).cwiseAbs().maxCoeff(), 1e-3);
}

TEST(EquiBlock, ScalarsInvariantFieldsEquivariant) { check_block_equivariance(false); }
TEST(EquiBlock, WithIFilmStillEquivariant) { check_block_equivariance(true); }

void check_block_gradients(bool modulated) {
  Rng rng(3);
  BlockFixture f(3, 2, 4, 3, rng);
  const int B = 4;
  Mat<double> s = randn(3, B, rng), z = randn(4, B, rng);
  Mat<double> mod = randn(f.block.ifilm_rows(), B, rng) * 0.5;
  const Mat<double> ws = randn(7, B, rng), wz = randn(6, B, rng);
  typename EquiBlock<double>::Cache c;
  const auto loss = [&] {
    f.block.forward(f.theta.data(), s, z, c, modulated ? &mod : nullptr, 0);
    return (c.s_out.array() * ws.array()).sum() + (c.z_out.array() * wz.array()).sum();
  };
  loss();
  Mat<double> ds_out = ws, dz_out = wz, ds, dz, dmod(mod.rows(), B);
  Vec<double> g = Vec<double>::Zero(f.theta.size());
  f.block.backward(f.theta.data(), s, z, ds_out, dz_out, c, g.data(), &ds, &dz,
                   modulated ? &mod : nullptr, &dmod, 0);
  expect_close_grad(g, numeric_grad(f.theta, loss), "block parameters");
  Vec<double> sv = Eigen::Map<Vec<double>>(s.data(), s.size());
  const Mat<double> s0 = s;
  expect_close_grad(Eigen::Map<Vec<double>>(ds.data(), ds.size()), numeric_grad(sv, [&] {
                      s = Eigen::Map<Mat<double>>(sv.data(), 3, B);
                      return loss();
                    }),
                    "block scalars");
  s = s0;
  Vec<double> zv = Eigen::Map<Vec<double>>(z.data(), z.size());
  const Mat<double> z0 = z;
  expect_close_grad(Eigen::Map<Vec<double>>(dz.data(), dz.size()), numeric_grad(zv, [&] {
                      z = Eigen::Map<Mat<double>>(zv.data(), 4, B);
                      return loss();
                    }),
                    "block fields");
  z = z0;
  if (modulated) {
    Vec<double> mv = Eigen::Map<Vec<double>>(mod.data(), mod.size());
    expect_close_grad(Eigen::Map<Vec<double>>(dmod.data(), dmod.size()), numeric_grad(mv, [&] {
                        mod = Eigen::Map<Mat<double>>(mv.data(), mod.rows(), B);
                        return loss();
                      }),
                      "IFiLM factors");
  }
}

TEST(EquiBlock, GradientsMatchFiniteDifferences) { check_block_gradients(false); }
TEST(EquiBlock, GradientsWithIFilmMatchFiniteDifferences) { check_block_gradients(true); }

TEST(EquiBlock, NormIsSmoothAtZero) {
  Rng rng(4);
  BlockFixture f(2, 2, 2, 2, rng);
  Mat<double> s = randn(2, 1, rng), z = Mat<double>::Zero(4, 1);
  typename EquiBlock<double>::Cache c;
  f.block.forward(f.theta.data(), s, z, c, nullptr, 0);
  EXPECT_NEAR(c.s_out(2), 0.0, 1e-15);  // ‖0‖_ε = 0
  Mat<double> ds_out = Mat<double>::Ones(4, 1), dz_out = Mat<double>::Zero(4, 1), ds, dz;
  Vec<double> g = Vec<double>::Zero(f.theta.size());
  f.block.backward(f.theta.data(), s, z, ds_out, dz_out, c, g.data(), &ds, &dz, nullptr, nullptr, 0);
  EXPECT_TRUE(g.allFinite());
  EXPECT_TRUE(dz.allFinite());
}

}  // namespace
}  // namespace gear::policies
