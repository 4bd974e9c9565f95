// Table I across seeds (reports/table1_seeds.h): grouping, the paper's claims, Markdown.
#include "reports/table1_seeds.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace gear::reports {

namespace {

using harness::Task;
using metrics::MeanCI;
using metrics::Split;

std::string pct(double x) {
  char b[32];
  std::snprintf(b, sizeof b, "%.2f", 100 * x);
  return b;
}
std::string num(double x, const char* f = "%.4f") {
  char b[32];
  std::snprintf(b, sizeof b, f, x);
  return b;
}
// "91.74 [90.10, 93.38]" (percent), or "91.74" for one seed
std::string pct_ci(const MeanCI& m) {
  if (m.n < 2) return pct(m.mean);
  return pct(m.mean) + " [" + pct(m.lo) + ", " + pct(m.hi) + "]";
}
std::string num_ci(const MeanCI& m) {
  if (m.n < 2) return num(m.mean);
  return num(m.mean) + " ±" + num((m.hi - m.lo) / 2);
}

const VariantSeeds* find_variant(const Table1& t, const std::string& v) {
  for (const auto& x : t.variants)
    if (x.variant == v) return &x;
  return nullptr;
}

// the quantity a claim compares: one task's success rate in one split, or the four-task mean
struct Quantity {
  bool mean = true;
  Task task = Task::hover;
  Split split = Split::all;
};

std::string quantity_name(const Quantity& q) {
  if (q.mean) return "mean SR";
  return std::string(harness::to_string(q.task)) + (q.split == Split::ood ? " OOD" : q.split == Split::id ? " ID" : "") +
         " SR";
}

const MeanCI* value_of(const VariantSeeds& v, const Quantity& q) {
  if (q.mean) return &v.mean_success;
  const metrics::SeedAggregate* a = v.find(q.task, q.split);
  return a ? &a->success_rate : nullptr;
}

// the paper's number for a quantity (percent), NaN where the paper has none (OOD splits)
double paper_value(const PaperTable* paper, const std::string& variant, const Quantity& q) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  if (!paper) return nan;
  const PaperRow* r = paper->find(variant);
  if (!r) return nan;
  if (q.mean) {
    double s = 0;
    for (const auto& c : r->task) {
      if (!c.present) return nan;
      s += c.success_pct;
    }
    return s / harness::kTaskCount;
  }
  if (q.split != Split::all || !r->task[static_cast<int>(q.task)].present) return nan;
  return r->task[static_cast<int>(q.task)].success_pct;
}

Verdict compare(const MeanCI* a, const MeanCI* b) {
  if (!a || !b) return Verdict::missing;
  if (a->n < 2 || b->n < 2) return Verdict::not_enough_seeds;
  if (a->lo > b->hi) return Verdict::supported;
  if (a->hi < b->lo) return Verdict::contradicted;
  return Verdict::cannot_tell;
}

std::string side(const Table1& t, const PaperTable* paper, const std::string& v, const Quantity& q) {
  const VariantSeeds* vs = find_variant(t, v);
  std::string s = "`" + v + "` ";
  const MeanCI* m = vs ? value_of(*vs, q) : nullptr;
  s += m ? pct_ci(*m) + " % (" + std::to_string(m->n) + (m->n == 1 ? " seed)" : " seeds)") : "not trained";
  const double p = paper_value(paper, v, q);
  if (std::isfinite(p)) s += ", paper " + num(p, "%.2f") + " %";
  return s;
}

// "A beats B on q"
Finding pairwise(const Table1& t, const PaperTable* paper, std::string claim, const std::string& a,
                 const std::string& b, const Quantity& q) {
  Finding f;
  f.claim = std::move(claim);
  const VariantSeeds *va = find_variant(t, a), *vb = find_variant(t, b);
  f.verdict = compare(va ? value_of(*va, q) : nullptr, vb ? value_of(*vb, q) : nullptr);
  f.evidence = quantity_name(q) + ": " + side(t, paper, a, q) + " against " + side(t, paper, b, q);
  return f;
}

// "A is above (best) or below (worst) every other variant on q"
Finding extreme(const Table1& t, const PaperTable* paper, std::string claim, const std::string& a, bool best,
                const std::vector<std::string>& others, const Quantity& q) {
  Finding f;
  f.claim = std::move(claim);
  const VariantSeeds* va = find_variant(t, a);
  const MeanCI* ma = va ? value_of(*va, q) : nullptr;
  f.evidence = quantity_name(q) + ": " + side(t, paper, a, q);
  bool all_sure = true, any_against = false, any_missing = !ma, any_few = ma && ma->n < 2;
  for (const std::string& o : others) {
    if (o == a) continue;
    const VariantSeeds* vo = find_variant(t, o);
    const MeanCI* mo = vo ? value_of(*vo, q) : nullptr;
    if (!mo) {
      any_missing = true;
      continue;
    }
    if (mo->n < 2) any_few = true;
    const Verdict v = best ? compare(ma, mo) : compare(mo, ma);
    if (v != Verdict::supported) all_sure = false;
    if (v == Verdict::contradicted) {
      any_against = true;
      f.evidence += "; `" + o + "` " + pct_ci(*mo) + " % is " + (best ? "above" : "below") + " it";
    }
  }
  // one variant wholly on the wrong side decides it, whatever else is missing
  if (any_against) f.verdict = Verdict::contradicted;
  else if (any_missing) f.verdict = Verdict::missing;
  else if (any_few) f.verdict = Verdict::not_enough_seeds;
  else f.verdict = all_sure ? Verdict::supported : Verdict::cannot_tell;
  return f;
}

// the paper's row of a variant under ours (nothing when the table has none)
void paper_row(std::ostringstream& out, const PaperTable* paper, const std::string& variant) {
  const PaperRow* p = paper ? paper->find(variant) : nullptr;
  if (!p) return;
  out << "| " << variant << " | paper |";
  double s = 0;
  bool all = true;
  for (const auto& c : p->task) {
    if (c.present) out << " " << num(c.success_pct, "%.2f") << " | " << num(c.scd) << " | " << num(c.error) << " |";
    else out << " — | — | — |";
    s += c.success_pct;
    all = all && c.present;
  }
  out << " " << (all ? num(s / harness::kTaskCount, "%.2f") : std::string("—")) << " |\n";
}

const std::vector<std::string> kTen = {"mlp-backbone",   "mlp-film",        "mlp-multihead",
                                       "mlp-multihead-film", "mlp-baseline-xing", "emlp-backbone",
                                       "emlp-film",      "emlp-multihead",  "emlp-multihead-ifilm",
                                       "emlp-multihead-film"};

}  // namespace

const char* to_string(Verdict v) {
  switch (v) {
    case Verdict::supported: return "supported";
    case Verdict::contradicted: return "contradicted";
    case Verdict::cannot_tell: return "cannot tell (intervals overlap)";
    case Verdict::not_enough_seeds: return "not enough seeds (fewer than 2)";
    case Verdict::missing: return "not trained yet";
  }
  return "?";
}

const metrics::SeedAggregate* VariantSeeds::find(harness::Task t, metrics::Split s) const {
  for (const auto& r : rows)
    if (r.task == t && r.split == s) return &r;
  return nullptr;
}

Table1 make_table1(const std::vector<SeedRun>& runs, const std::vector<std::string>& order) {
  Table1 t;
  t.runs = runs;
  for (const std::string& v : order) {
    VariantSeeds vs;
    vs.variant = v;
    std::vector<std::vector<metrics::SplitMetrics>> per_seed;
    std::vector<double> means;
    for (const SeedRun& r : runs) {
      if (r.variant != v) continue;
      vs.seeds.push_back(r.seed);
      per_seed.push_back(r.metrics);
      double s = 0;
      int n = 0;
      for (const auto& m : r.metrics)
        if (m.split == Split::all) s += m.success_rate, ++n;
      if (n == 0) throw std::invalid_argument("make_table1: " + r.policy + " has no 'all' split");
      means.push_back(s / n);
    }
    if (per_seed.empty()) {
      t.untrained.push_back(v);
      continue;
    }
    vs.rows = metrics::aggregate_seeds(per_seed);
    vs.mean_success = metrics::mean_ci(means);
    if (per_seed.size() >= 3) {
      Rng rng(kIqmSeed);
      vs.iqm_success = metrics::success_rate_iqm(per_seed, Split::all, rng, kIqmReps);
    }
    auto clip = [](MeanCI& m, double lo, double hi) {
      m.lo = std::clamp(m.lo, lo, hi);
      m.hi = std::clamp(m.hi, lo, hi);
    };
    const double inf = std::numeric_limits<double>::infinity();
    clip(vs.mean_success, 0, 1);
    for (auto& r : vs.rows) {
      clip(r.success_rate, 0, 1);
      clip(r.scd, 0, inf);
      clip(r.error_mean, 0, inf);
    }
    t.variants.push_back(std::move(vs));
  }
  return t;
}

std::vector<Finding> judge_claims(const Table1& t, const PaperTable* paper) {
  const Quantity mean{};
  const Quantity roll{false, Task::roll, Split::all}, roll_ood{false, Task::roll, Split::ood};
  std::vector<Finding> f;
  f.push_back(extreme(t, paper, "GEAR (`emlp-multihead-film`) has the highest mean success of the ten variants (§V-B)",
                      "emlp-multihead-film", true, kTen, mean));
  f.push_back(pairwise(t, paper, "GEAR beats the Xing et al. multi-task baseline (§V-B: 98.85 % against 84.16 %)",
                       "emlp-multihead-film", "mlp-baseline-xing", mean));
  f.push_back(pairwise(t, paper,
                       "Equivariance helps Roll beyond the training range: the EMLP actor over the MLP with the same "
                       "FiLM and multi-head critic",
                       "emlp-multihead-film", "mlp-multihead-film", roll_ood));
  f.push_back(pairwise(t, paper, "Equivariance helps overall: GEAR over the same network with an MLP backbone",
                       "emlp-multihead-film", "mlp-multihead-film", mean));
  f.push_back(pairwise(t, paper, "The multi-head critic is what makes the MLP learn Roll (mlp-multihead over mlp-backbone)",
                       "mlp-multihead", "mlp-backbone", roll));
  f.push_back(pairwise(t, paper, "… and with FiLM (mlp-multihead-film over mlp-film)", "mlp-multihead-film",
                       "mlp-film", roll));
  f.push_back(pairwise(t, paper, "FiLM conditioning beats IFiLM on the multi-head EMLP", "emlp-multihead-film",
                       "emlp-multihead-ifilm", mean));
  f.push_back(pairwise(t, paper, "FiLM is what makes the multi-head EMLP work (emlp-multihead-film over emlp-multihead)",
                       "emlp-multihead-film", "emlp-multihead", mean));
  f.push_back(extreme(t, paper, "The EMLP backbone alone (`emlp-backbone`) is the worst of the ten", "emlp-backbone",
                      false, kTen, mean));
  return f;
}

std::string table1_markdown(const Table1& t, const PaperTable* paper, const std::string& provenance) {
  std::ostringstream out;
  out << "# Table I across training seeds\n\n"
         "Per variant and task: mean over training seeds with the 95 % Student-t interval across seeds "
         "(success rate in %, [lo, hi], clipped to [0, 100]; SCD and primary error ± half the interval, clipped at 0). "
         "One seed: the value alone. `paper` rows: the paper's Table I (one training run).\n\n";
  out << "| variant | seeds |";
  for (Task k : harness::kAllTasks) out << " " << harness::to_string(k) << " SR | SCD | err |";
  out << " mean SR |\n|---|---|";
  for (int k = 0; k < harness::kTaskCount; ++k) out << "---:|---:|---:|";
  out << "---:|\n";
  for (const VariantSeeds& v : t.variants) {
    out << "| **" << v.variant << "** | " << v.seeds.size() << " |";
    for (Task k : harness::kAllTasks) {
      const metrics::SeedAggregate* a = v.find(k, Split::all);
      if (!a) {
        out << " — | — | — |";
        continue;
      }
      out << " " << pct_ci(a->success_rate) << " | " << num_ci(a->scd) << " | " << num_ci(a->error_mean) << " |";
    }
    out << " " << pct_ci(v.mean_success) << " |\n";
    paper_row(out, paper, v.variant);
  }

  for (const std::string& v : t.untrained) {
    out << "| **" << v << "** | 0 | not trained yet |";
    for (int k = 1; k < 3 * harness::kTaskCount + 1; ++k) out << " |";
    out << "\n";
    paper_row(out, paper, v);
  }
  out << "\n## Interquartile mean across seeds and tasks\n\n"
         "Variants with at least 3 seeds: the success rates (split all) of every (seed, task) pair together, "
         "the middle half averaged (IQM, Agarwal et al. 2021, as rliable), with the 95 % percentile interval of a "
         "stratified bootstrap (seeds resampled within each task, "
      << kIqmReps << " replicates, bootstrap seed " << kIqmSeed
      << "). Less swayed than the mean by one seed that fails a task.\n\n"
         "| variant | seeds | IQM SR | mean SR |\n|---|---:|---:|---:|\n";
  int n_iqm = 0;
  for (const VariantSeeds& v : t.variants) {
    if (!v.has_iqm()) continue;
    ++n_iqm;
    out << "| " << v.variant << " | " << v.seeds.size() << " | " << pct(v.iqm_success.iqm) << " ["
        << pct(v.iqm_success.lo) << ", " << pct(v.iqm_success.hi) << "] | " << pct_ci(v.mean_success) << " |\n";
  }
  if (n_iqm == 0) out << "| (no variant has 3 seeds yet) | | | |\n";

  out << "\n## Findings: the paper's ablation claims against our numbers\n\n"
         "A claim \"A > B\" is *supported* when A's 95 % interval across seeds lies wholly above B's, "
         "*contradicted* when wholly below, and *cannot tell* when the intervals overlap.\n\n"
         "| claim | our numbers | verdict |\n|---|---|---|\n";
  for (const Finding& f : t.findings) out << "| " << f.claim << " | " << f.evidence << " | " << to_string(f.verdict) << " |\n";

  out << "\n## Out of distribution (commands outside the training range)\n\n| variant |";
  for (Task k : {Task::flip, Task::roll, Task::rotate}) out << " " << harness::to_string(k) << " ID SR | OOD SR |";
  out << "\n|---|";
  for (int k = 0; k < 3; ++k) out << "---:|---:|";
  out << "\n";
  for (const VariantSeeds& v : t.variants) {
    out << "| " << v.variant << " |";
    for (Task k : {Task::flip, Task::roll, Task::rotate}) {
      for (Split s : {Split::id, Split::ood}) {
        const metrics::SeedAggregate* a = v.find(k, s);
        out << " " << (a ? pct_ci(a->success_rate) : std::string("—")) << " |";
      }
    }
    out << "\n";
  }

  out << "\n## Per seed\n\n| variant | seed |";
  for (Task k : harness::kAllTasks) out << " " << harness::to_string(k) << " SR |";
  out << " mean | policy sha256 |\n|---|---:|";
  for (int k = 0; k < harness::kTaskCount; ++k) out << "---:|";
  out << "---:|---|\n";
  for (const SeedRun& r : t.runs) {
    out << "| " << r.variant << " | " << r.seed << " |";
    double s = 0;
    int n = 0;
    for (Task k : harness::kAllTasks) {
      std::string cell = "—";
      for (const auto& m : r.metrics)
        if (m.task == k && m.split == Split::all) cell = pct(m.success_rate), s += m.success_rate, ++n;
      out << " " << cell << " |";
    }
    out << " " << (n ? pct(s / n) : std::string("—")) << " | `" << r.policy_sha256.substr(0, 12) << "` |\n";
  }
  out << "\n" << provenance;
  return out.str();
}

}  // namespace gear::reports
