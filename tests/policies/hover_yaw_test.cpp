// What the paper's symmetry costs at Hover (docs/evaluation.md, "Why three EMLP variants
// fail Hover"): the SO(2) of SPEC §5 is the yaw of the drone's body about its own z axis
// (VariantSymmetry.ObservationPairsAreTheBodyYawOfAPhysicalState), and the paper's action is
// trivial, so a strictly equivariant actor commands the same thrust and body rates whatever
// the yaw error over the target: it cannot see it. Checked on the committed trained
// policies: the three equivariant variants give one action for every yaw error, GEAR
// (FiLM before grouping, not equivariant) turns against it.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "harness/observation.h"
#include "harness/task.h"
#include "policies/agent.h"

namespace gear::policies {
namespace {

namespace obs = harness::obs;

// level, exactly over the target, at rest, with the target's heading psi_err off the body's
Eigen::VectorXf hover_obs(double psi_err) {
  harness::RelativeState rel;
  rel.p_rel.setZero();
  rel.v_rel.setZero();
  rel.omega_rel.setZero();
  rel.R_rel = Eigen::AngleAxisd(psi_err, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  Eigen::VectorXf o(obs::kActorDim);
  harness::write_actor_obs(rel, Eigen::Vector4d::Zero(), harness::Task::hover, 0.0, o.data());
  return o;
}

Eigen::Vector4f mean_action(const Agent& a, double psi_err) {
  Eigen::MatrixXf act(obs::kActionDim, 1);
  a.act_mean(hover_obs(psi_err), act);
  return act.col(0);
}

const double kErrors[] = {-2.5, -1.0, -0.3, 0.3, 1.0, 2.5};

TEST(HoverYaw, EquivariantActorsCannotSeeTheYawErrorOverTheTarget) {
  for (const char* v : {"emlp-backbone", "emlp-multihead", "emlp-multihead-ifilm"}) {
    SCOPED_TRACE(v);
    const auto a = load_agent(std::string(GEAR_SOURCE_DIR) + "/policies/" + v + "/seed1/policy");
    const Eigen::Vector4f at0 = mean_action(*a, 0.0);
    for (double e : kErrors) EXPECT_LT((mean_action(*a, e) - at0).cwiseAbs().maxCoeff(), 1e-4f) << e;
  }
}

TEST(HoverYaw, GearTurnsAgainstTheYawError) {
  const auto a = load_agent(std::string(GEAR_SOURCE_DIR) + "/policies/emlp-multihead-film/seed1/policy");
  // R_rel = Rᵀ R_z(ψ_des): a positive psi_err means the target heading is ahead of the body
  // by psi_err about z, so the yaw rate command (row 3) must be positive to close it
  for (double e : kErrors) {
    const float wz = mean_action(*a, e)(3) - mean_action(*a, 0.0)(3);
    EXPECT_GT(wz * static_cast<float>(e), 0.0f) << e;
  }
}

}  // namespace
}  // namespace gear::policies
