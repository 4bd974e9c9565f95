// Variant table and network builder (see variants.h).
#include "policies/variants.h"

#include <numeric>
#include <stdexcept>

#include "harness/command.h"
#include "harness/observation.h"

namespace gear::policies {

namespace obs = harness::obs;

const std::vector<VariantSpec>& variant_specs() {
  using B = Backbone;
  using C = Conditioning;
  using K = CriticKind;
  static const std::vector<VariantSpec> specs = {
      {"mlp-backbone", "MLP, cmd concatenated, single-head critic", true, B::mlp, C::concat,
       K::single, false},
      {"mlp-film", "MLP with FiLM on every hidden layer, single-head critic", true, B::mlp,
       C::film, K::single, false},
      {"mlp-multihead", "MLP, cmd concatenated, one value head per task", true, B::mlp,
       C::concat, K::multi_head, false},
      {"mlp-multihead-film", "MLP with FiLM, one value head per task", true, B::mlp, C::film,
       K::multi_head, false},
      {"mlp-baseline-xing",
       "Xing et al.: shared + per-task encoders merged into actor and one critic per task",
       true, B::xing, C::none, K::per_task, false},
      {"emlp-backbone", "SO(2)-equivariant MLP, cmd as trivial inputs, single-head critic",
       true, B::emlp, C::concat, K::single, false},
      {"emlp-film", "EMLP with FiLM before grouping (breaks symmetry), single-head critic",
       true, B::emlp, C::film_before_grouping, K::single, false},
      {"emlp-multihead", "EMLP, cmd as trivial inputs, one value head per task", true, B::emlp,
       C::concat, K::multi_head, false},
      {"emlp-multihead-ifilm", "EMLP with IFiLM (equivariant FiLM), one value head per task",
       true, B::emlp, C::ifilm, K::multi_head, false},
      {"emlp-multihead-film", "GEAR: EMLP with FiLM before grouping, one value head per task",
       true, B::emlp, C::film_before_grouping, K::multi_head, false},
      {"emlp-vec-multihead-film",
       "GEAR with ω_cmd x-y as a ρ₁ pair (equivariant action), multi-head critic", false,
       B::emlp, C::film_before_grouping, K::multi_head, true},
      {"emlp-vec-multihead-ifilm",
       "EMLP with IFiLM and ω_cmd x-y as a ρ₁ pair: exactly equivariant, multi-head critic",
       false, B::emlp, C::ifilm, K::multi_head, true},
  };
  return specs;
}

const VariantSpec& variant_spec(const std::string& name) {
  for (const auto& v : variant_specs())
    if (v.name == name) return v;
  std::string names;
  for (const auto& v : variant_specs()) names += (names.empty() ? "" : ", ") + v.name;
  throw std::invalid_argument("unknown variant '" + name + "'; valid variants: " + names);
}

const std::vector<VariantInfo>& variants() {
  static const std::vector<VariantInfo> infos = [] {
    std::vector<VariantInfo> out;
    for (const auto& v : variant_specs()) out.push_back({v.name, v.description, v.in_paper});
    return out;
  }();
  return infos;
}

std::vector<PairRows> observation_pairs(const VariantSpec& v) {
  std::vector<PairRows> p = {{obs::kPRel, obs::kPRel + 1},         {obs::kVRel, obs::kVRel + 1},
                             {obs::kOmegaRel, obs::kOmegaRel + 1}, {obs::kRRel, obs::kRRel + 1},
                             {obs::kRRel + 3, obs::kRRel + 4},     {obs::kRRel + 6, obs::kRRel + 7}};
  if (v.vector_action) p.push_back({obs::kPrevAction + 1, obs::kPrevAction + 2});
  return p;
}

std::vector<PairRows> action_pairs(const VariantSpec& v) {
  if (!v.vector_action) return {};
  return {{1, 2}};
}

namespace {

std::vector<int> range(int lo, int hi) {
  std::vector<int> r(hi - lo);
  std::iota(r.begin(), r.end(), lo);
  return r;
}

// all non-cmd rows of an observation of `dim` rows (state, previous action, privileged)
std::vector<int> state_rows(int dim) {
  std::vector<int> r = range(0, obs::kCmd);
  for (int i = obs::kActorDim; i < dim; ++i) r.push_back(i);
  return r;
}

template <class T>
std::unique_ptr<Network<T>> build_one(const VariantSpec& v, const AgentConfig& cfg, bool actor) {
  const int dim = actor ? obs::kActorDim : obs::kCriticDim;
  const HeadKind head = actor ? HeadKind::mean
                        : v.critic == CriticKind::single ? HeadKind::value
                                                         : HeadKind::multi_value;
  const int out_dim = actor ? obs::kActionDim : 1;
  // small initial actor mean (actions start near 0 = mid thrust / zero rates)
  const double out_gain = actor ? 0.01 : 1.0;
  switch (v.backbone) {
    case Backbone::mlp: {
      MlpSpec s;
      s.in_dim = dim;
      s.hidden = cfg.hidden;
      s.layers = cfg.layers;
      s.film_hidden = cfg.film_hidden;
      s.out_dim = out_dim;
      s.head = head;
      s.heads = harness::kTaskCount;
      s.out_gain = out_gain;
      if (v.cond == Conditioning::film) {
        s.x_rows = state_rows(dim);
        s.c_rows = range(obs::kCmd, obs::kCmd + 5);
      } else {
        s.x_rows = range(0, dim);
      }
      return make_mlp<T>(s);
    }
    case Backbone::xing: {
      XingSpec s;
      s.in_dim = dim;
      s.hidden = cfg.hidden;
      s.layers = cfg.layers;
      s.tasks = harness::kTaskCount;
      s.actor = actor;
      s.out_dim = out_dim;
      s.out_gain = out_gain;
      return make_xing<T>(s);
    }
    case Backbone::emlp: {
      EmlpSpec s;
      s.in_dim = dim;
      s.z_pairs = observation_pairs(v);
      std::vector<int> in_pair(dim, 0);
      for (const auto& p : s.z_pairs) in_pair[p.x] = in_pair[p.y] = 1;
      for (int r : state_rows(dim))
        if (!in_pair[r]) s.s_rows.push_back(r);
      if (v.cond == Conditioning::concat) {
        for (int r = obs::kCmd; r < obs::kCmd + 5; ++r) s.s_rows.push_back(r);
      } else {
        s.c_rows = range(obs::kCmd, obs::kCmd + 5);
      }
      if (v.cond == Conditioning::film_before_grouping) {
        s.cond = EmlpConditioning::film_before_grouping;
        s.film_rows = state_rows(dim);
      } else if (v.cond == Conditioning::ifilm) {
        s.cond = EmlpConditioning::ifilm;
      }
      // the hidden width is split: half ELU scalars, half (a quarter as many) ρ₁ fields
      s.scalars = std::max(1, cfg.hidden / 2);
      s.fields = std::max(1, cfg.hidden / 4);
      s.blocks = cfg.layers;
      s.film_hidden = cfg.film_hidden;
      s.head = head;
      s.heads = harness::kTaskCount;
      s.out_dim = out_dim;
      s.out_gain = out_gain;
      if (head == HeadKind::multi_value) {
        s.out_s_rows = range(0, harness::kTaskCount);
      } else if (actor && v.vector_action) {
        s.out_s_rows = {0, 3};  // f_sum, ω_z
        s.out_z_pairs = action_pairs(v);
      } else {
        s.out_s_rows = range(0, out_dim);
      }
      return make_emlp<T>(s);
    }
  }
  throw std::logic_error("build_networks: unhandled backbone");
}

}  // namespace

template <class T>
NetworkPair<T> build_networks(const VariantSpec& v, const AgentConfig& config) {
  if (config.hidden < 4 || config.layers < 1 || config.film_hidden < 1)
    throw std::invalid_argument("AgentConfig: hidden must be ≥ 4, layers ≥ 1, film_hidden ≥ 1 (got " +
                                std::to_string(config.hidden) + ", " +
                                std::to_string(config.layers) + ", " +
                                std::to_string(config.film_hidden) + ")");
  NetworkPair<T> p;
  p.actor = build_one<T>(v, config, true);
  p.critic = build_one<T>(v, config, false);
  if (v.vector_action) {
    p.head.param_of_action = {0, 1, 1, 2};  // ω_x and ω_y share one log-std
    p.head.params = 3;
  } else {
    p.head.param_of_action = {0, 1, 2, 3};
    p.head.params = 4;
  }
  return p;
}

template NetworkPair<float> build_networks<float>(const VariantSpec&, const AgentConfig&);
template NetworkPair<double> build_networks<double>(const VariantSpec&, const AgentConfig&);

}  // namespace gear::policies
