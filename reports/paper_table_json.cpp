// JSON parsing and lookup of the paper's Table I.
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>
#include <system_error>

#include "harness/json_limits.h"
#include "reports/paper_table.h"

namespace gear::reports {
namespace fs = std::filesystem;
using nlohmann::json;

const PaperRow* PaperTable::find(const std::string& variant) const {
  for (const auto& r : rows)
    if (r.variant == variant) return &r;
  return nullptr;
}

PaperTable load_paper_table(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot open the paper table");
  std::ostringstream text;
  text << in.rdbuf();
  json j = harness::parse_json_checked<std::runtime_error>(text.str(), path);
  auto fail = [&](const std::string& key, const std::string& why) {
    throw std::runtime_error(path + ": " + key + ": " + why);
  };
  if (!j.is_object() || !j.contains("rows") || !j["rows"].is_array())
    fail("rows", "expected a list of rows");
  PaperTable t;
  t.path = path;
  if (j.contains("source") && j["source"].is_string()) t.source = j["source"];
  for (std::size_t i = 0; i < j["rows"].size(); ++i) {
    const json& r = j["rows"][i];
    const std::string where = "rows[" + std::to_string(i) + "]";
    if (!r.is_object() || !r.contains("variant") || !r["variant"].is_string())
      fail(where + ".variant", "expected a string");
    PaperRow row;
    row.variant = r["variant"];
    for (harness::Task task : harness::kAllTasks) {
      const std::string key(harness::to_string(task));
      if (!r.contains(key)) continue;
      const json& v = r[key];
      if (!v.is_array() || v.size() != 3 || !v[0].is_number() || !v[1].is_number() ||
          !v[2].is_number())
        fail(where + "." + key, "expected [success_rate_pct, scd, error], got " + harness::json_excerpt(v));
      row.task[static_cast<int>(task)] = {true, v[0].get<double>(), v[1].get<double>(),
                                          v[2].get<double>()};
    }
    t.rows.push_back(std::move(row));
  }
  return t;
}

std::optional<std::string> find_paper_table(const std::string& explicit_path) {
  if (!explicit_path.empty()) {
    if (!fs::is_regular_file(explicit_path))
      throw std::runtime_error(explicit_path + ": paper table not found (--paper-table)");
    return explicit_path;
  }
  std::vector<fs::path> roots{fs::current_path()};
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) roots.push_back(exe.parent_path().parent_path());  // build/gear -> repo root
  for (const auto& root : roots)
    for (const char* rel : {"../shared/paper/table1.json", "reports/paper_table1.json"}) {
      const fs::path p = root / rel;
      // relative to the working directory where it can be, so reports carry no machine's paths
      if (fs::is_regular_file(p, ec)) {
        const fs::path rel_to_cwd = p.lexically_normal().lexically_relative(fs::current_path());
        return rel_to_cwd.empty() ? p.lexically_normal().string() : rel_to_cwd.string();
      }
    }
  return std::nullopt;
}

}  // namespace gear::reports
