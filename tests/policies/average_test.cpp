// Tests of policies/average.cpp: the average of K agents is the elementwise mean of their
// parameters, normaliser statistics and Adam moments; averaging copies of one agent gives
// it back bit for bit; files of another variant or config, or an empty list, are refused
// with a message naming the file and the field.
#include <gtest/gtest.h>

#include <filesystem>
#include <unistd.h>

#include "harness/observation.h"
#include "perturbed_agent.h"
#include "policies/average.h"

namespace gear::policies {
namespace {

namespace obs = harness::obs;

struct AverageTest : ::testing::Test {
  std::filesystem::path dir;
  Eigen::MatrixXf actor_obs;
  void SetUp() override {
    dir = std::filesystem::temp_directory_path() / ("gear_average_test_" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir);
    Rng rng(3);
    actor_obs.resize(obs::kActorDim, 16);
    for (Eigen::Index i = 0; i < actor_obs.size(); ++i) actor_obs.data()[i] = static_cast<float>(rng.normal(0.2, 1.5));
  }
  void TearDown() override { std::filesystem::remove_all(dir); }
  // an agent with perturbed weights and normaliser statistics from obs scaled by `scale`
  std::string saved(const std::string& name, const std::string& variant, std::uint64_t seed, float scale = 1.f,
                    bool mirror = true) {
    auto a = perturbed_agent(variant, mirror, actor_obs * scale, seed);
    a->adam().m().setConstant(static_cast<float>(seed));
    a->adam().v().setConstant(static_cast<float>(2 * seed));
    a->adam().set_steps(static_cast<std::int64_t>(10 * seed));
    const std::string p = (dir / name).string();
    a->save(p);
    return p;
  }
  static const AgentImpl& impl(const Agent& a) { return static_cast<const AgentImpl&>(a); }
};

TEST_F(AverageTest, IsTheElementwiseMean) {
  const auto pa = saved("a", "emlp-multihead-film", 1, 1.f), pb = saved("b", "emlp-multihead-film", 2, 3.f);
  const auto avg = average_agents({pa, pb});
  const auto a = load_agent(pa), b = load_agent(pb);
  const Eigen::VectorXf want = 0.5f * (impl(*a).theta() + impl(*b).theta());
  EXPECT_LT((impl(*avg).theta() - want).cwiseAbs().maxCoeff(), 1e-6f);
  EXPECT_GT((impl(*avg).theta() - impl(*a).theta()).cwiseAbs().maxCoeff(), 1e-3f);
  const auto& na = impl(*a).actor_normalizer();
  const auto& nb = impl(*b).actor_normalizer();
  EXPECT_LT((impl(*avg).actor_normalizer().mean() - 0.5 * (na.mean() + nb.mean())).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT((impl(*avg).actor_normalizer().var() - 0.5 * (na.var() + nb.var())).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_GT((na.var() - nb.var()).cwiseAbs().maxCoeff(), 0.1);  // the two really differ
  EXPECT_FLOAT_EQ(impl(*avg).adam().m()(0), 1.5f);
  EXPECT_FLOAT_EQ(impl(*avg).adam().v()(0), 3.f);
  EXPECT_EQ(impl(*avg).adam().steps(), 20);
  EXPECT_EQ(avg->variant(), "emlp-multihead-film");
  EXPECT_TRUE(avg->config().mirror);
}

TEST_F(AverageTest, CopiesOfOneAgentGiveItBack) {
  const auto p = saved("a", "mlp-multihead-film", 5);
  const auto avg = average_agents({p, p, p});
  const auto a = load_agent(p);
  Eigen::MatrixXf m1(obs::kActionDim, actor_obs.cols()), m2(obs::kActionDim, actor_obs.cols());
  a->act_mean(actor_obs, m1);
  avg->act_mean(actor_obs, m2);
  EXPECT_EQ(m1, m2);
  EXPECT_EQ(impl(*a).theta(), impl(*avg).theta());
}

TEST_F(AverageTest, RefusesAnotherVariantOrConfigOrNothing) {
  const auto pa = saved("a", "emlp-multihead-film", 1);
  const auto other = saved("other", "mlp-multihead-film", 2);
  const auto plain = saved("plain", "emlp-multihead-film", 3, 1.f, /*mirror=*/false);
  const auto message = [](const std::vector<std::string>& paths) {
    try {
      average_agents(paths);
    } catch (const std::runtime_error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  const std::string v = message({pa, other});
  EXPECT_NE(v.find("'" + other + "'"), std::string::npos) << v;
  EXPECT_NE(v.find("field 'variant'"), std::string::npos) << v;
  const std::string c = message({pa, plain});
  EXPECT_NE(c.find("'" + plain + "'"), std::string::npos) << c;
  EXPECT_NE(c.find("field 'config.mirror'"), std::string::npos) << c;
  EXPECT_NE(message({}).find("no agent files"), std::string::npos);
  const std::string missing = message({pa, (dir / "none").string()});
  EXPECT_NE(missing.find("none"), std::string::npos) << missing;
}

}  // namespace
}  // namespace gear::policies
