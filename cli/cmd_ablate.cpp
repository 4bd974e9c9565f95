// gear ablate: the Table I campaign (policies/campaign.h).
//   gear ablate train --campaign FILE [--variant V ...] [--snapshots K]  trains every
//     (variant, seed) whose policy is missing or was trained with another recipe than the
//     campaign's (by sha256; of the named variants only, with --variant),
//     one after the other, in a resumable run directory under the campaign's work_dir; a
//     finished run is published to <policies_dir>/<variant>/seed<S>/ (policy, config.json,
//     train_log.csv, curves/, TRAINING.md). A killed campaign continues, on the next call,
//     from the checkpoint of the run it was in. A run in work_dir made with another recipe
//     file whose stages are the same (resolved, for its seed and threads) is the same
//     training: it is kept and ends with the campaign recipe's `select`; other stale runs
//     start again.
//   gear ablate eval --campaign FILE --out DIR  evaluates every published policy of the
//     campaign made with its recipe (the others are listed, left out) and `geometric` on its suite and writes the report of `gear eval` plus
//     table1.md / table1.json (Table I across seeds, findings) and plots/table1_success.png.
//   Under mpirun -np K (docs/scaling.md) train gives rank r the runs r, r + K, ... and eval
//   splits every scenario's episodes over the ranks.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "cli/commands.h"
#include "cli/text_file.h"
#include "comm/comm.h"
#include "cli/eval_run.h"
#include "cli/train_run.h"
#include "harness/sha256.h"
#include "policies/agent.h"
#include "policies/campaign.h"
#include "reports/paper_table.h"
#include "reports/table1_seeds.h"

namespace gear::cli {

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

policies::Campaign load_campaign_checked(const std::string& path) {
  try {
    return policies::load_campaign(path);
  } catch (const policies::CampaignError& e) {
    throw std::runtime_error(e.what());
  }
}

// a run folder (published or in work_dir) made with the campaign's recipe file, as it is now
bool made_with(const fs::path& dir, const std::string& recipe_sha) {
  if (!fs::exists(dir / "config.json")) return false;
  const json rec = read_run_record(dir / "config.json");
  return rec.is_object() && rec.value("config_sha256", std::string()) == recipe_sha;
}

// A work run started from another recipe file (or an older version of it): when its stages
// are the campaign recipe's, resolved for its seed and threads, it is the same training, and
// its record is moved to the campaign recipe (file, sha256, select; the old ones kept under
// "recipe_changed") so that finishing it ends as the recipe says. A finished run loses its
// policy, so that --resume redoes the end (the selection). same_training checks, adopt
// moves the record.
std::string training_mismatch(const policies::Campaign& c, const policies::CampaignRun& r, const fs::path& work) {
  if (!fs::exists(work / "config.json")) return "no run";
  const json rec = read_run_record(work / "config.json");
  try {
  if (!rec.contains("stages")) return "a one-stage run";
  policies::TrainRecipe recipe = policies::load_train_recipe(c.recipe);
  if (!recipe.staged) return "the recipe has no stages";
  policies::set_run_seed(recipe, r.seed);
  policies::set_run_threads(recipe, c.threads);
  const json want = stage_records(recipe);
  if (rec.at("stages").size() != want.size()) return "other stages";
  for (std::size_t i = 0; i < want.size(); ++i) {
    // compared as this build writes them (a run recorded by an earlier build still matches)
    const json had = json::parse(policies::canonical_train_config_text(
        rec["stages"][i].at("train_config").dump(),
        (work / "config.json").string() + " stages[" + std::to_string(i) + "].train_config"));
    if (rec["stages"][i].at("name") != want[i].at("name") || had != want[i].at("train_config"))
      return "other stages";
  }
  if (recipe.select.on) {
    const int k_count = rec.value("snapshots", 0);
    if (k_count != recipe.select.snapshots)
      return "it keeps " + std::to_string(k_count) + " snapshots, the recipe's select chooses among " +
             std::to_string(recipe.select.snapshots);
    // a finished run chooses among all its snapshots: every one must still be there
    if (train_run_finished(work.string()))
      for (int k = 1; k < k_count; ++k)
        for (const char* ext : {".json", ".policy"})
          if (!fs::exists(snapshot_file(work, k, ext))) return "snapshots missing";
  }
  return "";
  } catch (const json::exception& e) {
    throw std::runtime_error((work / "config.json").string() + ": " + e.what());
  }
}

bool same_training(const policies::Campaign& c, const policies::CampaignRun& r, const fs::path& work) {
  return training_mismatch(c, r, work).empty();
}

void adopt_work_run(const policies::Campaign& c, const fs::path& work) {
  json rec = read_run_record(work / "config.json");
  const policies::TrainRecipe recipe = policies::load_train_recipe(c.recipe);
  // the end is undone first: a crash before the record moves just adopts again
  fs::remove(work / "policy");
  fs::remove(work / "selection.json");
  rec["recipe_changed"].push_back({{"from", rec.at("config_file")},
                                   {"from_sha256", rec.value("config_sha256", std::string())},
                                   {"git_rev", git_rev()},
                                   {"build", build_record()}});
  rec["config_file"] = c.recipe;
  rec["config_sha256"] = harness::sha256_file(c.recipe);
  rec.erase("select");
  if (recipe.select.on) rec["select"] = select_record(recipe, c.recipe);
  write_text(work / "config.json.tmp", rec.dump(2) + "\n");
  fs::rename(work / "config.json.tmp", work / "config.json");
}

// what a train_log.csv says about the compute a run spent
struct Cost {
  long long iterations = 0, steps = 0;
  double wall_s = 0, cpu_s = 0, sps_median = 0;
};

Cost cost_of(const fs::path& log) {
  std::istringstream in(read_text(log));
  std::string line;
  std::getline(in, line);
  const std::vector<std::string> head = split_csv_line(line);
  auto col = [&](const char* name) {
    const auto it = std::find(head.begin(), head.end(), name);
    if (it == head.end()) throw std::runtime_error(log.string() + ": no column " + name);
    return static_cast<std::size_t>(it - head.begin());
  };
  const std::size_t it_c = col("iteration"), st_c = col("steps"), wall_c = col("wall_s"), cpu_c = col("cpu_s"),
                    sps_c = col("sps");
  Cost c;
  std::vector<double> sps;
  while (std::getline(in, line)) {
    const std::vector<std::string> cells = split_csv_line(line);
    if (cells.size() < head.size()) continue;
    c.iterations = std::stoll(cells[it_c]);
    c.steps = std::stoll(cells[st_c]);
    c.wall_s = std::stod(cells[wall_c]);
    c.cpu_s += std::stod(cells[cpu_c]);
    sps.push_back(std::stod(cells[sps_c]));
  }
  if (!sps.empty()) {
    std::nth_element(sps.begin(), sps.begin() + sps.size() / 2, sps.end());
    c.sps_median = sps[sps.size() / 2];
  }
  return c;
}

// a work folder with a record but nothing to resume from (no checkpoint of the run or of
// any stage, no finished stage): stopped before its first checkpoint, it starts again
bool stopped_before_first_checkpoint(const fs::path& work) {
  if (!fs::exists(work / "config.json") || train_run_finished(work.string()) || has_checkpoint(work)) return false;
  if (!fs::is_directory(work / "stages")) return true;
  for (const auto& e : fs::directory_iterator(work / "stages"))
    if (has_checkpoint(e.path()) || fs::exists(e.path() / "policy")) return false;
  return true;
}

// what differs between the build a run started with and a resumed part's ("" when nothing
// recorded does; two builds of one revision's modified working tree look the same)
std::string build_difference(const json& start, const json& part) {
  if (!start.is_object() || !part.is_object()) return "its build is not recorded";
  std::vector<std::string> d;
  const std::string rev0 = start.value("git_rev", ""), rev1 = part.value("git_rev", "");
  if (rev0 != rev1) d.push_back("another revision (" + rev1 + ")");
  for (const char* key : {"cpu", "libc", "compiler", "simd", "build_type"})
    if (start.value(key, "") != part.value(key, ""))
      d.push_back(std::string("another ") + key + " (" + part.value(key, "") + ")");
  std::string out;
  for (const std::string& x : d) out += (out.empty() ? "" : ", ") + x;
  return out;
}

std::string training_md(const policies::Campaign& c, const policies::CampaignRun& r, const fs::path& work,
                        const Cost& cost) {
  const json rec = read_run_record(work / "config.json");
  std::ostringstream md;
  char buf[256];
  md << "# " << r.variant << " seed " << r.seed << " — how `policy` was made\n\n"
     << "Trained by the campaign `" << c.path << "` (" << c.name << ", sha256 " << c.sha256.substr(0, 12)
     << "…) with the recipe `" << c.recipe << "` (sha256 "
     << (rec.contains("config_sha256") ? rec["config_sha256"].get<std::string>().substr(0, 12) + "…, at the start"
                                       : harness::sha256_file(c.recipe).substr(0, 12) + "…, at publication")
     << "), the same for every variant, at git revision " << rec.value("git_rev", std::string("?")) << ":\n\n"
     << "```bash\nbuild/gear ablate train --campaign " << c.path << "\n# which runs, for this policy:\n"
     << "build/gear train --variant " << r.variant << " --config " << c.recipe << " --seed " << r.seed
     << " --threads " << c.threads
     << (rec.value("snapshots", 0) > 0 ? " --snapshots " + std::to_string(rec.value("snapshots", 0)) : std::string())
     << " --out " << c.work_run_dir(r) << "\n```\n\n";
  std::snprintf(buf, sizeof buf,
                "- Compute: %lld env steps, %lld iterations, %.0f s of training wall time (last `train_log.csv` "
                "row), %.0f CPU seconds, log `sps` median %.0f, on %d threads of a %u-core machine.\n",
                cost.steps, cost.iterations, cost.wall_s, cost.cpu_s, cost.sps_median, c.threads,
                std::thread::hardware_concurrency());
  md << buf;
  if (rec.contains("build")) {  // runs from before 2026-12-18 did not record it
    const json& b = rec["build"];
    md << "- Machine at the start: " << b.value("cpu", "?") << ", " << b.value("libc", "?") << "; build "
       << b.value("compiler", "?") << ", " << b.value("simd", "?") << ". The run repeats bit for bit with this "
       << "build on this kind of CPU and " << c.threads << " threads (docs/training.md, \"Reproducing a run\").\n";
  }
  if (rec.contains("resumed") && !rec["resumed"].empty()) {
    std::string differ;
    for (std::size_t i = 0; i < rec["resumed"].size(); ++i) {
      const std::string d = build_difference(rec.value("build", json()), rec["resumed"][i].value("build", json()));
      if (!d.empty()) differ += (differ.empty() ? "" : "; ") + ("part " + std::to_string(i + 2) + ": " + d);
    }
    md << "- Resumed " << rec["resumed"].size() << " time(s) (`config.json` lists them); "
       << (differ.empty() ? "with the same build on the same CPU, so the resumed rows equal the uninterrupted run's.\n"
                          : differ + " — so the rows after such a resume can depart from an uninterrupted run's, "
                                     "and the difference grows with training.\n");
  }
  if (rec.contains("stages")) {
    md << "- Stages (`config.json` holds each stage's resolved config):";
    for (const json& s : rec["stages"]) {
      md << " " << s.at("name").get<std::string>() << " "
         << s.at("train_config").at("total_steps").get<long long>() / 1000000.0 << "M steps"
         << (s.contains("start") ? " from step " + std::to_string(s["start"].at("steps").get<long long>()) : "")
         << ";";
    }
    md << "\n";
  }
  if (fs::exists(work / "selection.json")) {
    const json sel = json::parse(read_text(work / "selection.json"));
    const json& ch = sel.at("chosen");
    const json& cands = sel.at("candidates");
    std::string chosen = ch.at("policy") == "final" ? "the final policy" : "snapshot " + ch.at("k").dump();
    for (const json& k : cands)
      if (k.value("k", -1) == ch.value("k", -2) && k.contains("steps")) {
        std::snprintf(buf, sizeof buf, " (%lld steps)", k["steps"].get<long long>());
        chosen += buf;
      }
    std::string among;  // "snapshots 4–9 and the final policy"
    std::vector<int> snaps;
    bool final_one = false;
    for (const json& k : cands) {
      if (k.value("policy", "") == "final") final_one = true;
      else snaps.push_back(k.value("k", 0));
    }
    const bool run = !snaps.empty() && std::is_sorted(snaps.begin(), snaps.end()) &&
                     snaps.back() - snaps.front() + 1 == static_cast<int>(snaps.size());
    if (snaps.size() == 1) {
      among = "snapshot " + std::to_string(snaps[0]);
    } else if (run) {
      among = "snapshots " + std::to_string(snaps.front()) + "–" + std::to_string(snaps.back());
    } else if (!snaps.empty()) {
      among = "snapshots";
      for (std::size_t i = 0; i < snaps.size(); ++i) among += (i ? ", " : " ") + std::to_string(snaps[i]);
    }
    if (final_one) among += among.empty() ? "the final policy" : " and the final policy";
    const std::string of = cands.size() == 1 ? "the only candidate"
                           : cands.empty()   ? "no candidates recorded"
                                             : "the best of " + std::to_string(cands.size()) + " candidates (" + among + ")";
    std::snprintf(buf, sizeof buf, "%.2f", 100 * ch.at("mean_success").get<double>());
    md << "- Selection (the recipe's `select`, `selection.json`): " << chosen << ", " << of << ", mean success " << buf
       << " % on " << sel.at("select").at("scenarios").size() << " scenarios at "
       << sel.at("select").at("episodes").get<int>() << " episodes each ("
       << std::lround(sel.at("eval_seconds").get<double>()) << " s of evaluation).\n";
  }
  if (rec.contains("recipe_changed")) {
    md << "- Trained with `" << rec["recipe_changed"][0].at("from").get<std::string>()
       << "`, whose stages are this recipe's; adopted by the campaign when the recipe changed (`config.json` "
          "recipe_changed), so only the end (the selection) was run with this recipe.\n";
  }
  md << "- File: sha256 " << harness::sha256_file((work / "policy").string()) << "\n"
     << "- `train_log.csv`: the whole run, stages end to end; `curves/`: its training curves.\n";
  return md.str();
}

// copy a finished run's deliverables into the campaign's policies folder, all or nothing
void publish(const policies::Campaign& c, const policies::CampaignRun& r) {
  const fs::path work = c.work_run_dir(r), dest = c.policy_dir(r);
  const fs::path stage = dest.string() + ".tmp";
  fs::remove_all(stage);
  fs::create_directories(stage);
  for (const char* f : {"policy", "config.json", "train_log.csv"}) fs::copy_file(work / f, stage / f);
  if (fs::exists(work / "selection.json")) fs::copy_file(work / "selection.json", stage / "selection.json");
  if (fs::exists(work / "curves")) fs::copy(work / "curves", stage / "curves", fs::copy_options::recursive);
  write_text(stage / "TRAINING.md", training_md(c, r, work, cost_of(work / "train_log.csv")));
  fs::remove_all(dest);
  fs::rename(stage, dest);
}

struct AblateTrainArgs {
  std::string campaign;
  std::vector<std::string> variants;  // --variant: only these of the campaign's (default all)
  int snapshots = 0;  // --snapshots K for the runs this call starts (resumed runs keep theirs)
  int max_runs = 0;  // 0: all missing
  bool dry_run = false;
};

std::string fmt_duration(double s) {
  if (!std::isfinite(s) || s < 0) return "--";
  const long long t = static_cast<long long>(s + 0.5);
  char buf[32];
  std::snprintf(buf, sizeof buf, "%lldh%02lldm%02llds", t / 3600, (t / 60) % 60, t % 60);
  return buf;
}

void run_ablate_train(const AblateTrainArgs& a) {
  const policies::Campaign c = load_campaign_checked(a.campaign);
  for (const auto& v : a.variants)
    if (std::find(c.variants.begin(), c.variants.end(), v) == c.variants.end())
      throw std::runtime_error("--variant " + v + ": not a variant of " + c.path);
  const std::vector<policies::CampaignRun> runs = c.runs();
  std::vector<policies::CampaignRun> todo;
  std::vector<double> done_wall;  // recorded wall time of every finished run (for the ETA)
  const std::string recipe_sha = harness::sha256_file(c.recipe);
  {
    const policies::TrainRecipe recipe = policies::load_train_recipe(c.recipe);
    if (recipe.select.on && a.snapshots > 0 && a.snapshots != recipe.select.snapshots)
      throw std::runtime_error("--snapshots " + std::to_string(a.snapshots) + ": " + c.recipe +
                               " chooses among select.snapshots = " + std::to_string(recipe.select.snapshots));
  }
  std::size_t stale = 0;
  for (const auto& r : runs) {
    const fs::path pub = c.policy_dir(r);
    if (fs::exists(pub / "policy") && !fs::is_regular_file(pub / "policy"))
      throw std::runtime_error(c.path + ": " + (pub / "policy").string() + " is not a file");
    const bool published = fs::is_regular_file(pub / "policy");
    if (published && made_with(pub, recipe_sha)) {
      try {  // a damaged file or one of another variant is not a finished run of this campaign
        policies::load_agent((pub / "policy").string(), r.variant);
      } catch (const std::exception& ex) {
        throw std::runtime_error(c.path + ": variants: " + (pub / "policy").string() + ": " + ex.what() +
                                 " (restore it, or remove " + pub.string() + " to train the run again)");
      }
      done_wall.push_back(cost_of(pub / "train_log.csv").wall_s);
      continue;
    }
    if (published) ++stale;
    if (a.variants.empty() ||
        std::find(a.variants.begin(), a.variants.end(), r.variant) != a.variants.end()) {
      todo.push_back(r);
    }
  }
  // what is started and can go on (this recipe's runs, and runs of the same training) first:
  // no half-trained run waits for hours behind new ones. Not under mpirun: every rank
  // computes the list itself, and a work folder another rank has just created would
  // reorder it for one rank only
  if (comm::size() == 1) {
    std::stable_partition(todo.begin(), todo.end(), [&](const policies::CampaignRun& r) {
      const fs::path w = c.work_run_dir(r);
      return made_with(w, recipe_sha) || same_training(c, r, w);
    });
  }
  const std::size_t done = static_cast<std::size_t>(done_wall.size());
  std::printf("ablate: %s: %zu runs (%zu variants x %zu seeds), %zu done, %zu to train", c.path.c_str(),
              runs.size(), c.variants.size(), c.seeds.size(), done, todo.size());
  if (stale > 0) std::printf(" (%zu of them published with another recipe than %s)", stale, c.recipe.c_str());
  if (runs.size() - done > todo.size())
    std::printf(" (%zu left out by --variant)", runs.size() - done - todo.size());
  std::printf("\n");
  for (const auto& r : todo) {
    const fs::path w = c.work_run_dir(r);
    const std::string what = !fs::exists(w / "config.json") ? "new"
                             : stopped_before_first_checkpoint(w)
                                 ? "starts again (" + w.string() + " stopped before its first checkpoint)"
                             : made_with(w, recipe_sha) ? "resumes " + w.string()
                             : same_training(c, r, w)       ? "keeps the training of " + w.string() + ", ends as the recipe says"
                                                            : "starts again (" + w.string() + ": " + training_mismatch(c, r, w) + ")";
    std::printf("  %-24s seed %-4llu %s\n", r.variant.c_str(), static_cast<unsigned long long>(r.seed), what.c_str());
  }
  std::fflush(stdout);
  if (a.dry_run) return;
  const int n = a.max_runs > 0 ? std::min<int>(a.max_runs, static_cast<int>(todo.size())) : static_cast<int>(todo.size());
  // under mpirun each rank trains every K-th run (each run on the campaign's threads);
  // every rank prints its own progress, tagged
  const int K = comm::size(), R = comm::rank();
  const std::string tag = K > 1 ? "[rank " + std::to_string(R) + "] " : "";
  for (int i = R; i < n; i += K) {
    const policies::CampaignRun& r = todo[i];
    const fs::path work = c.work_run_dir(r);
    TrainArgs t;
    t.variant = r.variant;
    t.out = work.string();
    if (stopped_before_first_checkpoint(work)) {
      // stopped before its first checkpoint: nothing to resume, so it starts again (and its
      // record names the build that trains it, not the one that began)
      fs::remove_all(work);
    }
    if (fs::exists(work / "config.json") && !made_with(work, recipe_sha)) {
      if (same_training(c, r, work)) {
        adopt_work_run(c, work);
      } else {
        std::printf("%sablate: %s is not a run of %s (%s): starting again\n", tag.c_str(), work.string().c_str(),
                    c.recipe.c_str(), training_mismatch(c, r, work).c_str());
        fs::remove_all(work);
      }
    }
    if (fs::exists(work / "config.json")) {
      t.resume = true;
    } else {
      t.config = c.recipe;
      t.seed = static_cast<long long>(r.seed);
      t.threads = c.threads;
      t.snapshots = a.snapshots;
    }
    const auto t0 = std::chrono::steady_clock::now();
    std::printf("%sablate: run %d/%d: %s seed %llu (%s)\n", tag.c_str(), i + 1, n, r.variant.c_str(),
                static_cast<unsigned long long>(r.seed), t.resume ? "resuming" : "from scratch");
    std::fflush(stdout);
    if (!(t.resume && train_run_finished(t.out))) run_train(t);
    publish(c, r);
    const double wall = cost_of(work / "train_log.csv").wall_s;
    done_wall.push_back(wall);
    double mean = 0;
    for (double w : done_wall) mean += w;
    mean /= static_cast<double>(done_wall.size());
    const double session = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const int left = (static_cast<int>(todo.size()) - 1 - i) / K;  // this rank's share still to train
    std::printf("%sablate: run %d/%d done: %s seed %llu, %s recorded (%s this call) -> %s; %d runs left, ETA %s\n",
                tag.c_str(), i + 1, n, r.variant.c_str(), static_cast<unsigned long long>(r.seed),
                fmt_duration(wall).c_str(), fmt_duration(session).c_str(), c.policy_dir(r).c_str(), left,
                fmt_duration(mean * left).c_str());
    std::fflush(stdout);
  }
}

struct AblateEvalArgs {
  std::string campaign, out, paper_table;
  int episodes = -1, threads = 0;
  bool plots = true;
};

void run_ablate_eval(const AblateEvalArgs& a) {
  const policies::Campaign c = load_campaign_checked(a.campaign);
  EvalArgs e;
  e.policies = {"geometric"};
  e.labels = {"classical control"};
  e.scenarios = c.suite;
  e.episodes = a.episodes > 0 ? a.episodes : (c.episodes > 0 ? c.episodes : -1);
  e.threads = a.threads;
  e.out = a.out;
  e.paper_table = a.paper_table;
  e.plots = a.plots;
  e.command_line = "gear ablate eval --campaign " + a.campaign + " --out " + a.out +
                   (a.episodes > 0 ? " --episodes " + std::to_string(a.episodes) : "") +
                   (a.threads > 0 ? " --threads " + std::to_string(a.threads) : "") + (a.plots ? "" : " --no-plots");
  struct Found {
    policies::CampaignRun run;
    std::string policy;
  };
  std::vector<Found> found;
  std::vector<std::string> missing, stale;
  const std::string recipe_sha = harness::sha256_file(c.recipe);
  for (const std::string& v : c.variants) {
    for (std::uint64_t s : c.seeds) {
      const policies::CampaignRun r{v, s};
      const std::string p = (fs::path(c.policy_dir(r)) / "policy").string();
      if (fs::is_regular_file(p) && !made_with(c.policy_dir(r), recipe_sha)) {
        stale.push_back(v + " seed " + std::to_string(s));  // Table I compares one recipe
      } else if (fs::is_regular_file(p)) {
        try {
          policies::load_agent(p, v);  // a file of another variant fails now, not after hours
        } catch (const std::exception& ex) {
          throw std::runtime_error(c.path + ": variants: " + p + ": " + ex.what());
        }
        found.push_back({r, p});
        e.policies.push_back(p);
        e.labels.push_back(v + " seed " + std::to_string(s));
      } else {
        missing.push_back(v + " seed " + std::to_string(s));
      }
    }
  }
  if (found.empty()) {
    throw std::runtime_error(c.path + ": no policy trained with " + c.recipe + " yet" +
                             (stale.empty() ? std::string()
                                            : " (" + std::to_string(stale.size()) +
                                                  " made with another recipe; gear ablate train retrains them)") +
                             " (gear ablate train)");
  }
  std::printf("ablate eval: %zu of %zu policies trained with %s", found.size(),
              found.size() + missing.size() + stale.size(), c.recipe.c_str());
  if (!missing.empty()) std::printf(" (missing: %zu)", missing.size());
  if (!stale.empty()) std::printf(" (left out, made with another recipe: %zu)", stale.size());
  std::printf("\n");
  const reports::EvalReport report = evaluate(e, "ablate eval");

  std::vector<reports::SeedRun> runs;
  for (std::size_t i = 0; i < found.size(); ++i) {
    const reports::PolicyRecord& p = report.policies[i + 1];  // [0] is geometric
    if (p.variant != found[i].run.variant) {
      throw std::runtime_error(found[i].policy + ": holds variant " + p.variant + ", the campaign expects " +
                               found[i].run.variant);
    }
    reports::SeedRun r{p.variant, found[i].run.seed, p.policy, p.policy_sha256, {}};
    for (const auto& run : p.runs) r.metrics.insert(r.metrics.end(), run.metrics.begin(), run.metrics.end());
    runs.push_back(std::move(r));
  }
  reports::Table1 table = reports::make_table1(runs, c.variants);
  std::optional<reports::PaperTable> paper;
  if (const auto path = reports::find_paper_table(a.paper_table)) paper = reports::load_paper_table(*path);
  const reports::PaperTable* pp = paper ? &*paper : nullptr;
  table.findings = reports::judge_claims(table, pp);

  std::ostringstream prov;
  prov << "## Provenance\n\n- Campaign `" << c.path << "` (sha256 " << c.sha256 << "), recipe `" << c.recipe
       << "` (sha256 " << harness::sha256_file(c.recipe) << ")\n- Command: `" << report.command_line
       << "`\n- git revision " << report.build.git_rev << ", " << report.threads << " threads, "
       << report.env_steps << " env steps in " << report.wall_s << " s\n- Scenarios:";
  for (const auto& s : report.scenarios) prov << " `" << s.path << "` (seed " << s.seed << ", " << s.episodes << " episodes, sha256 " << s.sha256.substr(0, 12) << "…)";
  prov << "\n";
  if (!missing.empty()) {
    prov << "- Not trained yet (left out):";
    for (const auto& m : missing) prov << " " << m << ";";
    prov << "\n";
  }
  if (!stale.empty()) {
    prov << "- Made with another recipe than `" << c.recipe << "` (left out until `gear ablate train` retrains them):";
    for (const auto& m : stale) prov << " " << m << ";";
    prov << "\n";
  }
  std::vector<std::pair<std::string, std::string>> extra = {
      {"table1.md", reports::table1_markdown(table, pp, prov.str())},
      {"table1.json", reports::table1_json(table, pp)}};
  if (a.plots) extra.push_back({"plots/table1_success.png", reports::table1_chart_png(table, pp)});
  write(report, e, extra);
  std::printf("ablate eval: Table I across seeds in %s/table1.md\n", a.out.c_str());
  for (const auto& f : table.findings) std::printf("  %-32s %s\n", reports::to_string(f.verdict), f.claim.c_str());
}

}  // namespace

void add_ablate(CLI::App& app) {
  auto* ablate = app.add_subcommand("ablate", "the Table I campaign: train every variant and seed, evaluate them all");
  ablate->require_subcommand(1);

  auto t = std::make_shared<AblateTrainArgs>();
  auto* train = ablate->add_subcommand("train", "train every (variant, seed) of the campaign whose policy is missing or of another recipe");
  train->add_option("--campaign", t->campaign, "campaign JSON (e.g. campaigns/table1.json)")->required();
  train->add_option("--variant", t->variants, "train only this variant of the campaign (repeatable; default all)");
  train->add_option("--max-runs", t->max_runs, "stop after this many runs (default: all)")->check(CLI::Range(1, 100000));
  train->add_option("--snapshots", t->snapshots,
                    "K policy snapshots over each run this call starts, kept in work_dir (gear quality reads them)")
      ->check(CLI::Range(1, 100));
  train->add_flag("--dry-run", t->dry_run, "list the runs to do and stop");
  train->callback([t] { run_ablate_train(*t); });

  auto e = std::make_shared<AblateEvalArgs>();
  auto* eval = ablate->add_subcommand("eval", "evaluate the campaign's policies; Table I across seeds");
  eval->add_option("--campaign", e->campaign, "campaign JSON (e.g. campaigns/table1.json)")->required();
  eval->add_option("--out", e->out, "report directory (replaced as a whole on success)")->required()->check(kNonEmpty);
  eval->add_option("--episodes", e->episodes, "episodes per scenario (default: the campaign's)")
      ->check(CLI::Range(1, 10000000));
  eval->add_option("--threads", e->threads, "worker threads (default 0 = all cores)")->check(CLI::Range(0, 256));
  eval->add_option("--paper-table", e->paper_table, "the paper's Table I JSON (default: searched)");
  eval->add_flag_callback("--no-plots", [e] { e->plots = false; }, "skip the PNG figures");
  eval->callback([e] { run_ablate_eval(*e); });
}

}  // namespace gear::cli
