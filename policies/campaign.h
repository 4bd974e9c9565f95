// A training campaign (campaigns/*.json, docs/evaluation.md): the ablation variants, the
// seeds each is trained at, the one recipe they all use, and the evaluation suite. `gear
// ablate train` trains every (variant, seed) whose policy is missing, `gear ablate eval`
// evaluates what is there and aggregates it across seeds (cli/cmd_ablate.cpp).
//
// Runs are ordered seed-major (every variant at the first seed, then every variant at the
// second, ...), so an interrupted campaign has as many seeds of every variant as it can.
#pragma once
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace gear::policies {

struct CampaignError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct CampaignRun {
  std::string variant;
  std::uint64_t seed = 0;
};

struct Campaign {
  std::string path, sha256;        // the file read
  std::string name, description;
  std::vector<std::string> variants;  // gear variants names, in table order
  std::vector<std::uint64_t> seeds;   // every variant is trained at each
  std::string recipe;                 // training recipe (policies/train_recipe.h), repo-relative
  std::vector<std::string> suite;     // scenario files of the evaluation
  int episodes = 0;                   // per scenario; 0: each scenario's own count
  int threads = 2;                    // training threads per run
  std::string policies_dir = "policies";    // finished runs: <dir>/<variant>/seed<S>/
  std::string work_dir = "runs/campaign";   // resumable runs in progress: <dir>/<variant>/seed<S>/

  std::vector<CampaignRun> runs() const;  // seed-major
  std::string policy_dir(const CampaignRun& r) const;
  std::string work_run_dir(const CampaignRun& r) const;
};

// strict: unknown keys, an unknown variant, a duplicate variant or seed (a duplicate
// (variant, seed) run), an empty list, a recipe or scenario file that is missing or does
// not load throw CampaignError naming the file and the key
Campaign load_campaign(const std::string& path);

}  // namespace gear::policies
