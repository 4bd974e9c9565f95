// Tests of policies/agent_json.cpp: save → load is bit-identical (outputs, normaliser,
// optimiser state), and wrong-variant, wrong-version, corrupted and truncated files are
// refused with a message naming the file.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstring>
#include <limits>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "harness/observation.h"
#include "policies/agent_impl.h"

namespace gear::policies {
namespace {

namespace obs = harness::obs;

std::string tmp_path(const std::string& name) {
  return (std::filesystem::temp_directory_path() /
          ("gear_agent_json_test_" + std::to_string(::getpid()) + "_" + name))
      .string();
}

std::string read(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}
void write(const std::string& path, const std::string& bytes) {
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  f.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

// a trained-looking agent: normaliser updated, one Adam step taken
std::unique_ptr<Agent> used_agent(const std::string& variant, Eigen::MatrixXf& ao,
                                  Eigen::MatrixXf& co, Eigen::VectorXi& task) {
  AgentConfig cfg;
  cfg.hidden = 16;
  cfg.film_hidden = 8;
  auto a = make_agent(variant, cfg, 11);
  Rng rng(4);
  const int B = 12;
  co.resize(obs::kCriticDim, B);
  for (Eigen::Index i = 0; i < co.size(); ++i) co.data()[i] = static_cast<float>(rng.normal(0.3, 2.0));
  task.resize(B);
  for (int j = 0; j < B; ++j) {
    task(j) = j % 4;
    for (int k = 0; k < 4; ++k) co(obs::kCmd + k, j) = k == task(j) ? 1.f : 0.f;
  }
  ao = co.topRows(obs::kActorDim);
  a->update_normalizer(ao, co);
  auto ws = a->make_workspace();
  a->zero_grad(*ws);
  Eigen::MatrixXf mean;
  Eigen::VectorXf value;
  a->forward_train(*ws, ao, co, task, mean, value);
  a->backward_train(*ws, Eigen::MatrixXf::Constant(4, B, 0.1f), Eigen::VectorXf::Constant(B, 0.2f),
                    Eigen::VectorXf::Constant(4, 0.3f));
  a->apply_gradients({ws.get()}, 1e-3, 1.0);
  return a;
}

TEST(AgentJson, SaveLoadIsBitIdenticalForEveryVariant) {
  for (const auto& v : variants()) {
    SCOPED_TRACE(v.name);
    Eigen::MatrixXf ao, co;
    Eigen::VectorXi task;
    auto a = used_agent(v.name, ao, co, task);
    const std::string path = tmp_path(v.name);
    a->save(path);
    auto b = load_agent(path, v.name);
    std::remove(path.c_str());
    EXPECT_EQ(b->variant(), v.name);
    EXPECT_EQ(b->config().hidden, 16);
    Eigen::MatrixXf ma(4, ao.cols()), mb(4, ao.cols());
    Eigen::VectorXf va(ao.cols()), vb(ao.cols());
    a->act_mean(ao, ma);
    b->act_mean(ao, mb);
    a->value(co, task, va);
    b->value(co, task, vb);
    EXPECT_EQ(ma, mb);
    EXPECT_EQ(va, vb);
    EXPECT_EQ(a->log_std(), b->log_std());
    const auto& ia = dynamic_cast<const AgentImpl&>(*a);
    const auto& ib = dynamic_cast<const AgentImpl&>(*b);
    EXPECT_EQ(ia.theta(), ib.theta());
    EXPECT_EQ(ia.adam().m(), ib.adam().m());
    EXPECT_EQ(ia.adam().v(), ib.adam().v());
    EXPECT_EQ(ia.adam().steps(), ib.adam().steps());
    EXPECT_EQ(ia.actor_normalizer().mean(), ib.actor_normalizer().mean());
    EXPECT_EQ(ia.critic_normalizer().var(), ib.critic_normalizer().var());
    EXPECT_EQ(ia.critic_normalizer().count(), ib.critic_normalizer().count());
  }
}

// the reflection flag travels with the file (format version 2 when on); a file written
// before the option has none and loads with it off
TEST(AgentJson, MirrorFlagRoundTripsAndDefaultsToOff) {
  Eigen::MatrixXf ao, co;
  Eigen::VectorXi task;
  auto a = used_agent("emlp-multihead-film", ao, co, task);
  a->set_mirror(true);
  const std::string path = tmp_path("mirror");
  a->save(path);
  EXPECT_TRUE(load_agent(path)->config().mirror);
  const auto header_of = [&] {
    std::ifstream in(path, std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(in)), {});
    return bytes.substr(0, 4096);
  };
  // a build that reads only version 1 refuses the file instead of flying it unreflected
  EXPECT_NE(header_of().find("\"format_version\":2"), std::string::npos);
  a->set_mirror(false);
  a->save(path);
  EXPECT_NE(header_of().find("\"format_version\":1"), std::string::npos);
  EXPECT_FALSE(load_agent(path)->config().mirror);
  std::remove(path.c_str());
  // written before the option existed
  auto b = load_agent(std::string(GEAR_SOURCE_DIR) + "/policies/emlp-multihead-film/base/policy");
  EXPECT_FALSE(b->config().mirror);
}

// rewrite the trailing FNV-1a checksum, as a writer of the edited file would
void resign(std::string& bytes) {
  std::uint64_t h = 1469598103934665603ull;
  for (size_t i = 0; i + 8 < bytes.size(); ++i) {
    h ^= static_cast<unsigned char>(bytes[i]);
    h *= 1099511628211ull;
  }
  for (int i = 0; i < 8; ++i) bytes[bytes.size() - 8 + i] = static_cast<char>((h >> (8 * i)) & 0xff);
}

void expect_refused(const std::string& path, const std::string& fragment,
                    const std::string& expected_variant = "") {
  try {
    if (expected_variant.empty()) load_agent(path);
    else load_agent(path, expected_variant);
    ADD_FAILURE() << "loaded a bad file, expected: " << fragment;
  } catch (const std::runtime_error& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find(path), std::string::npos) << msg;
    EXPECT_NE(msg.find(fragment), std::string::npos) << msg;
  }
}

TEST(AgentJson, RefusesOtherVariantVersionCorruptionAndTruncation) {
  Eigen::MatrixXf ao, co;
  Eigen::VectorXi task;
  auto a = used_agent("emlp-multihead-film", ao, co, task);
  const std::string path = tmp_path("refuse");
  a->save(path);
  expect_refused(path, "expected 'mlp-multihead-film'", "mlp-multihead-film");
  const std::string good = read(path);

  // one flipped payload byte
  std::string bad = good;
  bad[bad.size() / 2] ^= 0x10;
  write(path, bad);
  expect_refused(path, "checksum");
  // truncated
  write(path, good.substr(0, good.size() - 100));
  expect_refused(path, "checksum");
  write(path, good.substr(0, 10));
  expect_refused(path, "not a gear agent file");
  // another format version, with a valid checksum (as a future writer would make it)
  std::string other = good;
  const auto at = other.find("\"format_version\":1");
  ASSERT_NE(at, std::string::npos);
  other[at + std::string("\"format_version\":").size()] = '7';
  resign(other);
  write(path, other);
  expect_refused(path, "format_version");
  // a forged size with a valid length field and checksum is refused before allocating
  std::string forged = good;
  const std::size_t h0 = forged.find('{');
  const auto hid = forged.find("\"hidden\":");
  ASSERT_NE(hid, std::string::npos);
  const std::size_t num0 = hid + 9, num1 = forged.find_first_not_of("0123456789", num0);
  forged.replace(num0, num1 - num0, "2000000000");
  std::uint64_t hlen = 0;
  for (int i = 0; i < 8; ++i) hlen |= std::uint64_t(static_cast<unsigned char>(forged[h0 - 8 + i])) << (8 * i);
  hlen += 10 - (num1 - num0);
  for (int i = 0; i < 8; ++i) forged[h0 - 8 + i] = static_cast<char>((hlen >> (8 * i)) & 0xff);
  resign(forged);
  write(path, forged);
  expect_refused(path, "hidden 2000000000");
  // a field of the wrong type is named by its path: "hidden":128 → "hidden":"128"
  {
    const std::size_t at = good.find("\"hidden\":") + 9;
    const std::size_t end = good.find_first_not_of("0123456789", at);
    std::string typed = good.substr(0, at) + "\"" + good.substr(at, end - at) + "\"" + good.substr(end);
    std::uint64_t hl = 0;
    for (int i = 0; i < 8; ++i) hl |= std::uint64_t(static_cast<unsigned char>(typed[h0 - 8 + i])) << (8 * i);
    hl += 2;
    for (int i = 0; i < 8; ++i) typed[h0 - 8 + i] = static_cast<char>((hl >> (8 * i)) & 0xff);
    resign(typed);
    write(path, typed);
    expect_refused(path, "field 'config.hidden' must be an integer");
  }
  // a version-1 file's optional mirror flag of the wrong type ("mirror":false → "mirror":"no!",
  // the same length) is named as well, not read as a default
  {
    std::string m = good;
    const auto at = m.find("\"mirror\":false");
    ASSERT_NE(at, std::string::npos);
    m.replace(at + 9, 5, "\"no!\"");
    resign(m);
    write(path, m);
    expect_refused(path, "field 'config.mirror' must be true or false");
  }
  // non-finite Adam state, or a negative Adam step, with valid checksums
  {
    std::uint64_t hl = 0;
    for (int i = 0; i < 8; ++i) hl |= std::uint64_t(static_cast<unsigned char>(good[h0 - 8 + i])) << (8 * i);
    const std::size_t n = (good.size() - h0 - hl - 8) / (3 * sizeof(float));
    std::string nan_m = good;
    const float nan = std::numeric_limits<float>::quiet_NaN();
    std::memcpy(&nan_m[h0 + hl + n * sizeof(float) + 4], &nan, sizeof nan);
    resign(nan_m);
    write(path, nan_m);
    expect_refused(path, "Adam moments contain non-finite values");
    std::string neg_v = good;
    const float minus = -1.0f;
    std::memcpy(&neg_v[h0 + hl + 2 * n * sizeof(float) + 8], &minus, sizeof minus);
    resign(neg_v);
    write(path, neg_v);
    expect_refused(path, "Adam second moment has negative entries");
    std::string neg_step = good;
    const auto st = neg_step.find("\"step\":1");
    ASSERT_NE(st, std::string::npos);
    neg_step = neg_step.substr(0, st) + "\"step\":-1" + neg_step.substr(st + 8);  // "step":1 → "step":-1
    std::uint64_t hn = hl + 1;
    for (int i = 0; i < 8; ++i) neg_step[h0 - 8 + i] = static_cast<char>((hn >> (8 * i)) & 0xff);
    resign(neg_step);
    write(path, neg_step);
    expect_refused(path, "field 'adam.step' is -1");
  }
  // header edits with the length field and checksum made good: an out-of-range integer
  // (no wrap-round into a plausible value) and keys no writer puts there
  const auto edited = [&](const std::string& from, const std::string& to) {
    std::string e = good;
    const std::size_t at = e.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    e.replace(at, from.size(), to);
    std::uint64_t hl = 0;
    for (int i = 0; i < 8; ++i) hl |= std::uint64_t(static_cast<unsigned char>(e[h0 - 8 + i])) << (8 * i);
    hl += to.size() - from.size();
    for (int i = 0; i < 8; ++i) e[h0 - 8 + i] = static_cast<char>((hl >> (8 * i)) & 0xff);
    resign(e);
    write(path, e);
  };
  const std::size_t hid0 = good.find("\"hidden\":");
  const std::string hidden = good.substr(hid0, good.find_first_not_of("0123456789", hid0 + 9) - hid0);
  edited(hidden, "\"hidden\":1000000000000");
  expect_refused(path, "field 'config.hidden' must be an integer in range, got 1000000000000");
  edited("\"payload\":", "\"extra\":1,\"payload\":");
  expect_refused(path, "field 'extra': unknown key");
  edited(hidden, "\"surprise\":1," + hidden);
  expect_refused(path, "field 'config.surprise': unknown key");
  edited("\"beta1\":", "\"gamma\":0,\"beta1\":");
  expect_refused(path, "field 'adam.gamma': unknown key");
  // normaliser statistics that shift a rotating pair (rows 0, 1: p_rel's x-y) break SO(2)
  const std::size_t mean0 = good.find("\"mean\":[");
  ASSERT_NE(mean0, std::string::npos);
  const std::string first = good.substr(mean0, good.find(',', mean0) + 1 - mean0);
  ASSERT_EQ(first, "\"mean\":[0.0,");
  edited(first, "\"mean\":[0.5,");
  expect_refused(path, "field 'normalizer.actor': normaliser: rows 0 and 1 form a rotating pair");
  std::remove(path.c_str());
  expect_refused(path, "cannot open");
}

TEST(AgentJson, ResumedTrainingContinuesIdentically) {
  Eigen::MatrixXf ao, co;
  Eigen::VectorXi task;
  auto a = used_agent("mlp-multihead-film", ao, co, task);
  const std::string path = tmp_path("resume");
  a->save(path);
  auto b = load_agent(path);
  std::remove(path.c_str());
  for (auto* ag : {a.get(), b.get()}) {
    auto ws = ag->make_workspace();
    ag->zero_grad(*ws);
    Eigen::MatrixXf mean;
    Eigen::VectorXf value;
    ag->forward_train(*ws, ao, co, task, mean, value);
    ag->backward_train(*ws, mean, value, Eigen::VectorXf::Ones(4));
    ag->apply_gradients({ws.get()}, 1e-3, 1.0);
  }
  EXPECT_EQ(dynamic_cast<AgentImpl&>(*a).theta(), dynamic_cast<AgentImpl&>(*b).theta());
}

}  // namespace
}  // namespace gear::policies
