// Staging beside DIR, then swap by rename (see staged_dir.h).
#include "reports/staged_dir.h"

#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>
#include <system_error>

#include "harness/json_limits.h"

namespace gear::reports {
namespace {

namespace fs = std::filesystem;

// removes a staging directory unless released
struct StagingDir {
  fs::path path;
  bool keep = false;
  ~StagingDir() {
    std::error_code ec;
    if (!keep && !path.empty()) fs::remove_all(path, ec);
  }
};

// a name beside `dir` that no one else uses
fs::path sibling(const fs::path& dir, const std::string& tag) {
  const auto stamp = std::chrono::steady_clock::now().time_since_epoch().count();
  std::string name(1, '.');  // hidden; appended piecewise (GCC 12 -Wrestrict false positive)
  name.append(dir.filename().string()).append(1, '.').append(tag).append(1, '-');
  name.append(std::to_string(::getpid())).append(1, '-').append(std::to_string(stamp));
  return dir.parent_path() / name;
}

// staging and set-aside folders beside `dir` left by runs that were killed (their pid is
// gone): a killed 10M-episode evaluation left gigabytes in a hidden folder
void remove_stale_siblings(const fs::path& dir) {
  std::error_code ec;
  std::string prefix(1, '.');  // appended piecewise (GCC 12 -Wrestrict false positive)
  prefix.append(dir.filename().string()).append(1, '.');
  for (const auto& e : fs::directory_iterator(dir.parent_path(), ec)) {
    const std::string name = e.path().filename().string();
    if (name.rfind(prefix, 0) != 0) continue;
    std::string rest = name.substr(prefix.size());
    for (const char* tag : {"staging-", "old-"}) {
      if (rest.rfind(tag, 0) != 0) continue;
      rest = rest.substr(std::string(tag).size());
      const std::size_t dash = rest.find('-');
      if (dash == std::string::npos || dash == 0 || rest.find_first_not_of("0123456789") != dash) break;
      const long pid = std::stol(rest.substr(0, dash));
      if (pid > 0 && ::kill(static_cast<pid_t>(pid), 0) != 0 && errno == ESRCH) fs::remove_all(e.path(), ec);
      break;
    }
  }
}

}  // namespace

fs::path normalised_dir(const std::string& dir) {
  fs::path p = fs::absolute(dir).lexically_normal();
  if (p.filename().empty()) p = p.parent_path();  // "out/" -> "out"
  return p;
}

std::string shown_path(const std::string& path) {
  if (path.size() <= 80) return path;
  return path.substr(0, 38) + "..." + path.substr(path.size() - 39);
}

void check_out_path(const std::string& dir) {
  if (dir.empty()) throw std::runtime_error("--out: no output directory given");
  const std::string shown = shown_path(dir);
  // too long a name would fail at the first write, after the work
  const fs::path p = normalised_dir(dir);
  if (p.string().size() >= 4000) throw std::runtime_error(shown + ": --out: the path is longer than 4000 bytes");
  for (const auto& part : p)
    if (part.string().size() > 200)
      throw std::runtime_error(shown + ": --out: a folder name is longer than 200 bytes (with its staging "
                               "suffix it would exceed the file system's 255)");
  std::error_code ec;
  // replacing the working directory (or a folder above it) would pull the caller's files away
  const fs::path cwd = fs::weakly_canonical(fs::current_path(ec), ec), target = fs::weakly_canonical(p, ec);
  if (!target.empty() && !cwd.empty()) {
    const auto [t_end, c_it] = std::mismatch(target.begin(), target.end(), cwd.begin(), cwd.end());
    if (t_end == target.end())
      throw std::runtime_error(shown + ": --out is the working directory or a folder above it (give a folder of its own)");
  }
  // a parent that is a file, or a path that cannot be created, fails now, not after the run
  for (fs::path up = p.parent_path().empty() ? fs::path(".") : p.parent_path(); !up.empty();
       up = up.parent_path()) {
    if (fs::exists(up, ec)) {
      if (!fs::is_directory(up, ec)) throw std::runtime_error(shown + ": --out: " + shown_path(up.string()) + " is not a directory");
      // the staging folder will be made here (or below): try it now (/proc, a read-only
      // mount, no permission)
      const fs::path probe = up / (".gear-probe-" + std::to_string(::getpid()));
      fs::remove_all(probe, ec);  // a probe a killed run of this pid left
      if (!fs::create_directory(probe, ec) || ec)
        throw std::runtime_error(shown + ": --out: cannot create folders in " + shown_path(up.string()) +
                                 (ec ? " (" + ec.message() + ")" : std::string()));
      fs::remove(probe, ec);
      break;
    }
    if (up == up.parent_path()) break;
  }
}

void check_replaceable(const std::string& dir, const std::string& marker, const std::string& format,
                       const std::string& what) {
  check_out_path(dir);
  const fs::path p = normalised_dir(dir);
  std::error_code ec;
  // replacing a link by a folder would leave the folder it points to stale
  if (fs::is_symlink(p, ec))
    throw std::runtime_error(shown_path(dir) + ": --out is a symbolic link (give the folder it points to)");
  if (!fs::exists(p, ec)) return;
  if (!fs::is_directory(p, ec)) throw std::runtime_error(shown_path(dir) + ": --out exists and is not a directory");
  if (fs::is_empty(p, ec)) return;
  if (!fs::exists(p / marker, ec))
    throw std::runtime_error(shown_path(dir) + ": --out is a non-empty directory without " + marker + " (not " + what +
                             "; refusing to replace it)");
  std::ifstream in(p / marker, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  if (!harness::json_text_says(text.str(), "format", format))
    throw std::runtime_error(shown_path(dir) + ": --out holds a " + marker + " that does not say \"format\": \"" + format +
                             "\" (not " + what + "; refusing to replace it)");
}

void check_inputs_outside(const std::string& dir, const std::vector<std::string>& inputs) {
  const fs::path out = normalised_dir(dir);
  std::error_code ec;
  for (std::string in : inputs) {
    if (in.rfind("c:", 0) == 0) in = in.substr(2);  // a C-export policy, c:FILE.so
    if (in.empty() || !fs::exists(in, ec)) continue;
    const fs::path p = fs::weakly_canonical(fs::absolute(in), ec);
    if (ec) continue;
    const fs::path rel = p.lexically_relative(fs::weakly_canonical(out, ec));
    if (!ec && !rel.empty() && *rel.begin() != ".." && rel != ".")
      throw std::runtime_error(shown_path(dir) + ": --out holds the input " + shown_path(in) +
                               ", which replacing it would delete: write the results elsewhere");
  }
}

void write_staged(const std::string& dir, const std::function<void(const fs::path& stage)>& fill) {
  const fs::path out = normalised_dir(dir);
  fs::create_directories(out.parent_path());
  remove_stale_siblings(out);
  StagingDir stage{sibling(out, "staging")};
  fs::create_directory(stage.path);
  fill(stage.path);
  std::error_code ec;
  fs::path old;
  if (fs::exists(out, ec)) {
    old = sibling(out, "old");
    fs::rename(out, old);
  }
  fs::rename(stage.path, out, ec);
  if (ec) {
    if (!old.empty()) fs::rename(old, out);
    throw std::runtime_error(dir + ": cannot move the results into place: " + ec.message());
  }
  stage.keep = true;
  if (!old.empty()) fs::remove_all(old, ec);
}

}  // namespace gear::reports
