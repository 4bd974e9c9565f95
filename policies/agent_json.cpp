// Agent files: "GEARAGNT" magic, a little-endian uint64 header length, a JSON header
// (format version, variant, AgentConfig, observation layout, parameter counts and block
// names, normaliser statistics, Adam state), the float32 payload θ | Adam m | Adam v, and
// a trailing FNV-1a 64 checksum of everything before it. The header makes a file
// readable by people and checkable field by field; the checksum refuses corruption and
// truncation; floats are stored as raw bytes so a reload is bit-identical.
#include <algorithm>
#include <limits>
#include <type_traits>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>

#include "harness/command.h"
#include "harness/json_limits.h"
#include "harness/observation.h"
#include "policies/agent_impl.h"

namespace gear::policies {

namespace obs = harness::obs;
using nlohmann::json;

namespace {

constexpr char kMagic[8] = {'G', 'E', 'A', 'R', 'A', 'G', 'N', 'T'};
// 1: no reflection; 2: the file has AgentConfig::mirror on (a build that reads only 1
// must refuse it rather than fly it without the reflection)
constexpr int kFormatVersion = 2;

std::uint64_t fnv1a(const std::string& bytes) {
  std::uint64_t h = 1469598103934665603ull;
  for (unsigned char ch : bytes) {
    h ^= ch;
    h *= 1099511628211ull;
  }
  return h;
}

void put_u64(std::string& out, std::uint64_t v) {
  for (int i = 0; i < 8; ++i) out.push_back(static_cast<char>((v >> (8 * i)) & 0xff));
}
std::uint64_t get_u64(const std::string& in, size_t at) {
  std::uint64_t v = 0;
  for (int i = 0; i < 8; ++i) v |= static_cast<std::uint64_t>(static_cast<unsigned char>(in[at + i])) << (8 * i);
  return v;
}

json normalizer_json(const Normalizer& n) {
  return {{"count", n.count()},
          {"mean", std::vector<double>(n.mean().data(), n.mean().data() + n.mean().size())},
          {"var", std::vector<double>(n.var().data(), n.var().data() + n.var().size())}};
}

[[noreturn]] void fail(const std::string& path, const std::string& what) {
  throw std::runtime_error("agent file '" + path + "': " + what);
}


// one header field by its dotted path ("config.hidden"), of the type asked for: a missing
// field or one of another type is named (a checksum-valid file can still be forged)
const json& field(const std::string& path, const json& h, const std::string& key) {
  const json* j = &h;
  std::size_t from = 0;
  while (true) {
    const std::size_t dot = key.find('.', from);
    const std::string part = key.substr(from, dot == std::string::npos ? std::string::npos : dot - from);
    if (!j->is_object() || !j->contains(part)) fail(path, "field '" + key + "' missing");
    j = &(*j)[part];
    if (dot == std::string::npos) return *j;
    from = dot + 1;
  }
}

template <class T>
T typed(const std::string& path, const json& h, const std::string& key) {
  const json& j = field(path, h, key);
  bool ok;
  const char* want;
  if constexpr (std::is_same_v<T, bool>) {
    ok = j.is_boolean(), want = "true or false";
  } else if constexpr (std::is_integral_v<T>) {
    ok = j.is_number_integer(), want = "an integer";
    // in T's range (a forged 1e12 would wrap round to a plausible-looking value)
    if (ok && j.is_number_unsigned()) ok = j.get<std::uint64_t>() <= static_cast<std::uint64_t>(std::numeric_limits<T>::max());
    else if (ok) ok = j.get<std::int64_t>() >= static_cast<std::int64_t>(std::numeric_limits<T>::min()) &&
                      j.get<std::int64_t>() <= static_cast<std::int64_t>(std::numeric_limits<T>::max());
    if (!ok && j.is_number_integer()) want = "an integer in range";
  } else if constexpr (std::is_floating_point_v<T>) {
    ok = j.is_number(), want = "a number";
  } else if constexpr (std::is_same_v<T, std::string>) {
    ok = j.is_string(), want = "a string";
  } else {
    ok = j.is_array() && std::all_of(j.begin(), j.end(), [](const json& x) { return x.is_number(); });
    want = "a list of numbers";
  }
  if (!ok) fail(path, "field '" + key + "' must be " + want + ", got " + j.dump().substr(0, 40));
  return j.get<T>();
}

// the header's objects hold only the keys the writer below puts there: anything else is a
// forged or foreign file, named rather than ignored
void only_keys(const std::string& path, const json& h, const std::string& key, std::initializer_list<const char*> keys) {
  const json& o = key.empty() ? h : field(path, h, key);
  if (!o.is_object()) fail(path, "field '" + key + "' must be an object");
  if (const auto k = harness::first_unknown_key(o, keys))
    fail(path, "field '" + (key.empty() ? *k : key + "." + *k) + "': unknown key");
}

}  // namespace

void to_json(json& j, const AgentConfig& c) {
  j = {{"hidden", c.hidden},
       {"layers", c.layers},
       {"film_hidden", c.film_hidden},
       {"init_log_std", c.init_log_std},
       {"mirror", c.mirror}};
}

void AgentImpl::save(const std::string& path) const {
  json blocks = json::array();
  for (const auto& b : actor_net().layout().blocks()) blocks.push_back("actor." + b.name);
  for (const auto& b : critic_net().layout().blocks()) blocks.push_back("critic." + b.name);
  json config;
  to_json(config, config_);
  const json header = {
      {"format", "gear-agent"},
      {"format_version", config_.mirror ? kFormatVersion : 1},
      {"variant", spec_.name},
      {"config", config},
      {"layout",
       {{"actor_dim", obs::kActorDim},
        {"critic_dim", obs::kCriticDim},
        {"action_dim", obs::kActionDim},
        {"task_count", harness::kTaskCount}}},
      {"params",
       {{"actor", actor_net().param_count()},
        {"critic", critic_net().param_count()},
        {"log_std", head().params},
        {"total", theta_.size()},
        {"blocks", blocks}}},
      {"normalizer", {{"actor", normalizer_json(actor_norm_)}, {"critic", normalizer_json(critic_norm_)}}},
      {"adam",
       {{"step", adam_.steps()},
        {"beta1", adam_.config().beta1},
        {"beta2", adam_.config().beta2},
        {"eps", adam_.config().eps}}},
      {"payload", "float32 little-endian: theta, adam.m, adam.v"},
  };
  const std::string h = header.dump();
  std::string bytes(kMagic, sizeof kMagic);
  put_u64(bytes, h.size());
  bytes += h;
  const auto put_floats = [&](const Eigen::VectorXf& v) {
    bytes.append(reinterpret_cast<const char*>(v.data()), sizeof(float) * v.size());
  };
  put_floats(theta_);
  put_floats(adam_.m());
  put_floats(adam_.v());
  put_u64(bytes, fnv1a(bytes));
  // write beside the target and rename, so a failed save never leaves a partial file
  const std::string tmp = path + ".tmp";
  {
    std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
    if (!f) throw std::runtime_error("agent file '" + path + "': cannot open for writing");
    f.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    if (!f) {
      std::remove(tmp.c_str());
      throw std::runtime_error("agent file '" + path + "': write failed");
    }
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    std::remove(tmp.c_str());
    throw std::runtime_error("agent file '" + path + "': cannot rename " + tmp);
  }
}

std::unique_ptr<Agent> load_agent(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) fail(path, "cannot open");
  std::stringstream ss;
  ss << f.rdbuf();
  const std::string bytes = ss.str();
  if (bytes.size() < sizeof kMagic + 16 || std::memcmp(bytes.data(), kMagic, sizeof kMagic) != 0)
    fail(path, "not a gear agent file (bad magic)");
  const std::uint64_t stored_sum = get_u64(bytes, bytes.size() - 8);
  if (fnv1a(bytes.substr(0, bytes.size() - 8)) != stored_sum)
    fail(path, "checksum mismatch: the file is corrupted or truncated");
  const std::uint64_t hlen = get_u64(bytes, sizeof kMagic);
  const size_t h0 = sizeof kMagic + 8;
  if (hlen > bytes.size() - h0 - 8) fail(path, "header length " + std::to_string(hlen) + " exceeds the file");
  json h;
  try {
    h = json::parse(bytes.substr(h0, hlen));
  } catch (const std::exception& e) {
    fail(path, std::string("header is not valid JSON: ") + e.what());
  }
  try {
    if (field(path, h, "format") != "gear-agent") fail(path, "field 'format' is not \"gear-agent\"");
    only_keys(path, h, "", {"format", "format_version", "variant", "config", "layout", "params", "normalizer", "adam", "payload"});
    only_keys(path, h, "config", {"hidden", "layers", "film_hidden", "init_log_std", "mirror"});
    only_keys(path, h, "layout", {"actor_dim", "critic_dim", "action_dim", "task_count"});
    only_keys(path, h, "params", {"actor", "critic", "log_std", "total", "blocks"});
    only_keys(path, h, "normalizer", {"actor", "critic"});
    only_keys(path, h, "normalizer.actor", {"count", "mean", "var"});
    only_keys(path, h, "normalizer.critic", {"count", "mean", "var"});
    only_keys(path, h, "adam", {"step", "beta1", "beta2", "eps"});
    const int version = typed<int>(path, h, "format_version");
    if (version < 1 || version > kFormatVersion)
      fail(path, "field 'format_version' is " + std::to_string(version) + ", this build reads 1 to " +
                     std::to_string(kFormatVersion));
    const std::string variant = typed<std::string>(path, h, "variant");
    const VariantSpec* spec = nullptr;
    try {
      spec = &variant_spec(variant);
    } catch (const std::invalid_argument& e) {
      fail(path, std::string("field 'variant': ") + e.what());
    }
    
    const auto check_dim = [&](const char* key, int want) {
      const int got = typed<int>(path, h, std::string("layout.") + key);
      if (got != want)
        fail(path, std::string("field 'layout.") + key + "' is " + std::to_string(got) +
                       ", this build uses " + std::to_string(want));
    };
    check_dim("actor_dim", obs::kActorDim);
    check_dim("critic_dim", obs::kCriticDim);
    check_dim("action_dim", obs::kActionDim);
    check_dim("task_count", harness::kTaskCount);
    AgentConfig cfg;
    const auto& c = h.at("config");
    cfg.hidden = typed<int>(path, h, "config.hidden");
    cfg.layers = typed<int>(path, h, "config.layers");
    cfg.film_hidden = typed<int>(path, h, "config.film_hidden");
    cfg.init_log_std = typed<double>(path, h, "config.init_log_std");
    // version 2 files have the key; version 1 files written between 1860c06 and f123b5a
    // (the mirror_h10 fine-tunes of docs/training.md) have it too, older ones none
    // (a non-boolean value there is refused naming the field, as in version 2)
    cfg.mirror = version >= 2 || c.contains("mirror") ? typed<bool>(path, h, "config.mirror") : false;
    // sizes are checked before anything is allocated: a forged header cannot ask for 2e9
    if (cfg.hidden < 1 || cfg.hidden > kMaxAgentWidth || cfg.film_hidden < 1 || cfg.film_hidden > kMaxAgentWidth ||
        cfg.layers < 1 || cfg.layers > kMaxAgentLayers)
      fail(path, "field 'config' (hidden " + std::to_string(cfg.hidden) + ", layers " + std::to_string(cfg.layers) +
                     ", film_hidden " + std::to_string(cfg.film_hidden) + ") outside the limits: hidden and " +
                     "film_hidden in [1, " + std::to_string(kMaxAgentWidth) + "], layers in [1, " +
                     std::to_string(kMaxAgentLayers) + "]");
    const long declared = typed<long>(path, h, "params.total");
    if (declared < 1 || static_cast<unsigned long>(declared) * 3 * sizeof(float) != bytes.size() - h0 - hlen - 8)
      fail(path, "field 'params.total' (" + std::to_string(declared) + ") does not match the payload of " +
                     std::to_string(bytes.size() - h0 - hlen - 8) + " bytes");
    std::unique_ptr<AgentImpl> a;
    try {
      a = std::make_unique<AgentImpl>(*spec, cfg);
    } catch (const std::invalid_argument& e) {
      fail(path, std::string("field 'config': ") + e.what());
    }
    const auto check_count = [&](const char* key, long want) {
      const long got = typed<long>(path, h, std::string("params.") + key);
      if (got != want)
        fail(path, std::string("field 'params.") + key + "' is " + std::to_string(got) +
                       ", variant " + variant + " with this config has " + std::to_string(want));
    };
    check_count("actor", a->actor_net().param_count());
    check_count("critic", a->critic_net().param_count());
    check_count("log_std", a->head().params);
    check_count("total", a->theta().size());
    const size_t n = static_cast<size_t>(a->theta().size());
    const size_t payload = bytes.size() - h0 - hlen - 8;
    if (payload != 3 * n * sizeof(float))
      fail(path, "payload is " + std::to_string(payload) + " bytes, expected " +
                     std::to_string(3 * n * sizeof(float)));
    const char* data = bytes.data() + h0 + hlen;
    std::memcpy(a->theta().data(), data, n * sizeof(float));
    std::memcpy(a->adam().m().data(), data + n * sizeof(float), n * sizeof(float));
    std::memcpy(a->adam().v().data(), data + 2 * n * sizeof(float), n * sizeof(float));
    if (!a->theta().allFinite()) fail(path, "parameters contain non-finite values");
    if (!a->adam().m().allFinite() || !a->adam().v().allFinite())
      fail(path, "Adam moments contain non-finite values");
    if ((a->adam().v().array() < 0).any()) fail(path, "Adam second moment has negative entries");
    const auto step = typed<std::int64_t>(path, h, "adam.step");
    if (step < 0) fail(path, "field 'adam.step' is " + std::to_string(step) + ", expected >= 0");
    a->adam().set_steps(step);
    const auto load_norm = [&](const char* key, Normalizer& norm) {
      const auto mean = typed<std::vector<double>>(path, h, std::string("normalizer.") + key + ".mean");
      const auto var = typed<std::vector<double>>(path, h, std::string("normalizer.") + key + ".var");
      try {
        norm.set_state(typed<double>(path, h, std::string("normalizer.") + key + ".count"),
                       Eigen::Map<const Eigen::VectorXd>(mean.data(), static_cast<Eigen::Index>(mean.size())),
                       Eigen::Map<const Eigen::VectorXd>(var.data(), static_cast<Eigen::Index>(var.size())));
      } catch (const std::invalid_argument& e) {
        fail(path, std::string("field 'normalizer.") + key + "': " + e.what());
      }
    };
    load_norm("actor", a->actor_normalizer());
    load_norm("critic", a->critic_normalizer());
    return a;
  } catch (const json::exception& e) {
    fail(path, std::string("header field missing or of the wrong type: ") + e.what());
  }
}

std::unique_ptr<Agent> load_agent(const std::string& path, const std::string& expected_variant) {
  auto a = load_agent(path);
  if (a->variant() != expected_variant)
    fail(path, "holds variant '" + a->variant() + "', expected '" + expected_variant + "'");
  return a;
}

}  // namespace gear::policies
