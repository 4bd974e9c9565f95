// Strict JSON loader of maneuver sequences (layout in harness/sequence.h): unknown and
// missing keys, wrong types and out-of-range values throw SequenceError naming the file,
// the key as a path with the step index (steps[2].trigger.at_time), the value and what
// was expected.
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "harness/json_limits.h"
#include "harness/sequence.h"
#include "harness/sha256.h"
#include "physics/quad_params.h"

namespace gear::harness {
namespace {

using nlohmann::json;
constexpr double kPi = 3.141592653589793;

std::string fmt(double x) {
  std::ostringstream os;
  os.precision(10);
  os << x;
  return os.str();
}

class Reader {
 public:
  explicit Reader(std::string file) : file_(std::move(file)) {}

  [[noreturn]] void fail(const std::string& key, const json* value,
                         const std::string& expected) const {
    std::string msg = file_ + ": " + key;
    if (value) msg += " = " + json_excerpt(*value);
    throw SequenceError(msg + ": " + expected);
  }

  static std::string join(const std::string& where, const std::string& key) {
    return where.empty() ? key : where + "." + key;
  }

  void keys(const json& j, const std::string& where, const std::set<std::string>& required,
            const std::set<std::string>& optional = {}) const {
    if (!j.is_object()) fail(where.empty() ? "(top level)" : where, &j, "expected an object");
    std::set<std::string> allowed = required;
    allowed.insert(optional.begin(), optional.end());
    for (auto it = j.begin(); it != j.end(); ++it) {
      if (allowed.count(it.key())) continue;
      std::string list;
      for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
      throw SequenceError(file_ + ": " + join(where, it.key()) +
                          ": unknown key (allowed here: " + list + ")");
    }
    for (const auto& r : required)
      if (!j.contains(r)) throw SequenceError(file_ + ": " + join(where, r) + ": missing key");
  }

  double number(const json& v, const std::string& key, double lo, double hi,
                bool lo_open = false) const {
    const std::string range = std::string(lo_open ? "(" : "[") + fmt(lo) + ", " + fmt(hi) + "]";
    if (!v.is_number()) fail(key, &v, "expected a number in " + range);
    const double x = v.get<double>();
    if (!std::isfinite(x) || (lo_open ? x <= lo : x < lo) || x > hi)
      fail(key, &v, "expected a number in " + range);
    return x;
  }

  Eigen::Vector3d vec3(const json& v, const std::string& key, double lo, double hi) const {
    if (!v.is_array() || v.size() != 3)
      fail(key, &v, "expected [x, y, z] with each in [" + fmt(lo) + ", " + fmt(hi) + "] m");
    Eigen::Vector3d out;
    for (int k = 0; k < 3; ++k) out[k] = number(v[k], key + "[" + std::to_string(k) + "]", lo, hi);
    return out;
  }

  std::string string(const json& v, const std::string& key) const {
    if (!v.is_string()) fail(key, &v, "expected a string");
    return v.get<std::string>();
  }

  const std::string& file() const { return file_; }

 private:
  std::string file_;
};

constexpr double kPosMax = 100;  // m, any coordinate
constexpr double kZMinStart = kMinStartAltitudeM;

Trigger read_trigger(const Reader& rd, const json& v, const std::string& key) {
  Trigger tr;
  if (v.is_string()) {
    const std::string s = v.get<std::string>();
    if (s == "start")
      tr.kind = TriggerKind::start;
    else if (s == "after_previous")
      tr.kind = TriggerKind::after_previous;
    else if (s == "manual")
      tr.kind = TriggerKind::manual;
    else
      rd.fail(key, &v,
              "expected \"start\", \"after_previous\", \"manual\" or "
              "{\"at_time\": s, \"since\": \"previous\"|\"start\"}");
    return tr;
  }
  if (!v.is_object())
    rd.fail(key, &v,
            "expected \"after_previous\", \"manual\" or {\"at_time\": s, \"since\": "
            "\"previous\"|\"start\"}");
  rd.keys(v, key, {"at_time"}, {"since"});
  tr.kind = TriggerKind::at_time;
  tr.at_s = rd.number(v["at_time"], key + ".at_time", 0, 600);
  if (v.contains("since")) {
    const std::string s = rd.string(v["since"], key + ".since");
    if (s == "previous")
      tr.since = TimeBase::previous;
    else if (s == "start")
      tr.since = TimeBase::start;
    else
      rd.fail(key + ".since", &v["since"], "expected \"previous\" or \"start\"");
  }
  return tr;
}

SequenceStep read_step(const Reader& rd, const json& j, int index) {
  const std::string w = "steps[" + std::to_string(index) + "]";
  if (!j.is_object()) rd.fail(w, &j, "expected an object");
  if (!j.contains("task")) throw SequenceError(rd.file() + ": " + w + ".task: missing key");
  SequenceStep st;
  try {
    st.cmd.task = task_from_string(rd.string(j["task"], w + ".task"));
  } catch (const std::invalid_argument& e) {
    rd.fail(w + ".task", &j["task"], e.what());
  }
  const std::set<std::string> common = {"name", "trigger", "timeout_s"};
  std::set<std::string> required, optional = common;
  switch (st.cmd.task) {
    case Task::hover:
      required = {"target"};
      optional.insert("yaw");
      break;
    case Task::rotate:
      required = {"scalar", "centre"};
      break;
    case Task::flip:
    case Task::roll:
      required = {"scalar"};
      optional.insert({"start", "plane_yaw"});
      break;
  }
  required.insert("task");
  rd.keys(j, w, required, optional);

  st.name =
      j.contains("name") ? rd.string(j["name"], w + ".name") : std::string(to_string(st.cmd.task));
  // command scalar, in the ranges the tasks are defined for
  switch (st.cmd.task) {
    case Task::hover:
      st.cmd.scalar = 0;
      break;
    case Task::flip:
      st.cmd.scalar = rd.number(j["scalar"], w + ".scalar", 0, 20, true);
      break;
    case Task::roll: {
      st.cmd.scalar = rd.number(j["scalar"], w + ".scalar", -10, 10);
      if (st.cmd.scalar == 0) rd.fail(w + ".scalar", &j["scalar"], "expected non-zero turns N");
      break;
    }
    case Task::rotate:
      st.cmd.scalar = rd.number(j["scalar"], w + ".scalar", -10, 10);
      break;
  }

  // geometry: a point (or the position when the step starts) and a yaw (or the heading)
  const auto yaw_or_current = [&](const char* key, bool& from_state, double& psi) {
    const json& v = j[key];
    if (v.is_string() && v.get<std::string>() == "current") {
      from_state = true;
    } else if (v.is_number()) {
      psi = rd.number(v, w + "." + key, -2 * kPi, 2 * kPi);
    } else {
      rd.fail(w + "." + key, &v, "expected a yaw in [-2π, 2π] rad or \"current\"");
    }
  };
  switch (st.cmd.task) {
    case Task::hover:
      st.geometry.anchor_w = rd.vec3(j["target"], w + ".target", -kPosMax, kPosMax);
      if (st.geometry.anchor_w.z() < kZMinStart)
        rd.fail(w + ".target[2]", &j["target"][2],
                "expected a hover altitude ≥ " + fmt(kZMinStart) + " m");
      st.geometry.psi_w = 0;
      if (j.contains("yaw")) yaw_or_current("yaw", st.psi_from_state, st.geometry.psi_w);
      break;
    case Task::rotate:
      st.geometry.anchor_w = rd.vec3(j["centre"], w + ".centre", -kPosMax, kPosMax);
      if (st.geometry.anchor_w.z() < kZMinStart)
        rd.fail(w + ".centre[2]", &j["centre"][2],
                "expected a circle altitude ≥ " + fmt(kZMinStart) + " m");
      st.psi_from_state = true;
      break;
    case Task::flip:
    case Task::roll:
      st.anchor_from_state = true;
      st.psi_from_state = true;
      if (j.contains("start")) {
        const json& v = j["start"];
        if (v.is_string() && v.get<std::string>() == "current") {
          st.anchor_from_state = true;
        } else {
          if (!v.is_array()) rd.fail(w + ".start", &v, "expected [x, y, z] (m) or \"current\"");
          st.geometry.anchor_w = rd.vec3(v, w + ".start", -kPosMax, kPosMax);
          st.anchor_from_state = false;
        }
      }
      if (j.contains("plane_yaw")) {
        st.psi_from_state = false;
        yaw_or_current("plane_yaw", st.psi_from_state, st.geometry.psi_w);
      }
      break;
  }

  if (j.contains("trigger")) {
    st.trigger = read_trigger(rd, j["trigger"], w + ".trigger");
  } else if (index == 0) {
    st.trigger.kind = TriggerKind::start;
  } else {
    throw SequenceError(rd.file() + ": " + w +
                        ".trigger: missing key (expected \"after_previous\", \"manual\" or "
                        "{\"at_time\": s, \"since\": \"previous\"|\"start\"})");
  }
  if (index == 0 && st.trigger.kind != TriggerKind::start)
    rd.fail(w + ".trigger", &j["trigger"], "the first step starts the sequence: \"start\" or none");
  if (index > 0 && st.trigger.kind == TriggerKind::start)
    rd.fail(w + ".trigger", &j["trigger"], "only the first step may use \"start\"");
  if (j.contains("timeout_s"))
    st.timeout_s = rd.number(j["timeout_s"], w + ".timeout_s", 0, 600, true);
  return st;
}

}  // namespace

Sequence parse_sequence(const std::string& text, const std::string& path) {
  const Reader rd(path);
  json j = parse_json_checked<SequenceError>(text, path);
  rd.keys(j, "", {"name", "start", "hold_last_s", "steps"},
          {"description", "seed", "preset", "randomize"});
  Sequence seq;
  seq.path = path;
  seq.name = rd.string(j["name"], "name");
  if (seq.name.empty()) rd.fail("name", &j["name"], "expected a non-empty name");
  if (j.contains("description")) seq.description = rd.string(j["description"], "description");
  if (j.contains("seed")) {
    const json& v = j["seed"];
    if (!v.is_number_unsigned()) rd.fail("seed", &v, "expected an integer ≥ 0");
    seq.seed = v.get<std::uint64_t>();
  }
  if (j.contains("preset")) {
    seq.preset = rd.string(j["preset"], "preset");
    try {
      (void)physics::preset(seq.preset);
    } catch (const std::exception& e) {
      rd.fail("preset", &j["preset"], e.what());
    }
  }

  const json& s = j["start"];
  rd.keys(s, "start", {"position"}, {"velocity", "yaw"});
  seq.start.p_w = rd.vec3(s["position"], "start.position", -kPosMax, kPosMax);
  if (seq.start.p_w.z() < kZMinStart)
    rd.fail("start.position[2]", &s["position"][2],
            "expected a start altitude ≥ " + fmt(kZMinStart) + " m (SPEC §2)");
  if (s.contains("velocity")) seq.start.v_w = rd.vec3(s["velocity"], "start.velocity", -10, 10);
  if (s.contains("yaw")) seq.start.yaw_rad = rd.number(s["yaw"], "start.yaw", -2 * kPi, 2 * kPi);

  if (j.contains("randomize")) {
    const json& r = j["randomize"];
    rd.keys(r, "randomize", {},
            {"position_m", "velocity_m_s", "yaw_rad", "tilt_rad", "rate_rad_s", "physics_level"});
    SequenceRandomization& z = seq.randomize;
    if (r.contains("position_m"))
      z.position_m = rd.number(r["position_m"], "randomize.position_m", 0, 1);
    if (r.contains("velocity_m_s"))
      z.velocity_m_s = rd.number(r["velocity_m_s"], "randomize.velocity_m_s", 0, 2);
    if (r.contains("yaw_rad")) z.yaw_rad = rd.number(r["yaw_rad"], "randomize.yaw_rad", 0, kPi);
    if (r.contains("tilt_rad")) z.tilt_rad = rd.number(r["tilt_rad"], "randomize.tilt_rad", 0, 0.5);
    if (r.contains("rate_rad_s"))
      z.rate_rad_s = rd.number(r["rate_rad_s"], "randomize.rate_rad_s", 0, 2);
    if (r.contains("physics_level"))
      z.physics_level = rd.number(r["physics_level"], "randomize.physics_level", 0, 1);
  }

  seq.hold_last_s = rd.number(j["hold_last_s"], "hold_last_s", 0, 60, true);

  const json& steps = j["steps"];
  if (!steps.is_array() || steps.empty())
    rd.fail("steps", &steps, "expected a non-empty list of steps");
  for (int i = 0; i < int(steps.size()); ++i) seq.steps.push_back(read_step(rd, steps[i], i));

  // triggers that could never fire, or would fire only after the previous step gave up
  for (int i = 1; i < int(seq.steps.size()); ++i) {
    const SequenceStep& prev = seq.steps[i - 1];
    const Trigger& tr = seq.steps[i].trigger;
    const std::string w = "steps[" + std::to_string(i) + "].trigger";
    if (tr.kind == TriggerKind::after_previous && prev.cmd.task == Task::rotate)
      throw SequenceError(path + ": " + w + ": \"after_previous\" follows a rotate step (steps[" +
                          std::to_string(i - 1) +
                          "]), whose completion predicate never holds; use at_time or manual");
    const double timeout = step_timeout_s(prev, seq.task_params);
    if (tr.kind == TriggerKind::at_time && tr.since == TimeBase::previous && tr.at_s >= timeout)
      throw SequenceError(path + ": " + w + ".at_time = " + fmt(tr.at_s) + ": steps[" +
                          std::to_string(i - 1) + "] times out after " + fmt(timeout) +
                          " s; raise its timeout_s");
  }
  // a flight log is kept in memory (~20 KB per second of flight): the longest the sequence
  // can fly, every step to its timeout and the hold, is bounded
  double longest = seq.hold_last_s;
  for (const SequenceStep& st : seq.steps) longest += step_timeout_s(st, seq.task_params);
  constexpr double kMaxFlightS = 3600;
  if (longest > kMaxFlightS)
    rd.fail("steps", nullptr,
            "the sequence can fly for " + fmt(longest) + " s (every step to its timeout_s, then hold_last_s), above " +
                fmt(kMaxFlightS) + " s");
  return seq;
}

Sequence load_sequence(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw SequenceError(path + ": cannot open the sequence file");
  std::stringstream ss;
  ss << in.rdbuf();
  Sequence seq = parse_sequence(ss.str(), path);
  seq.sha256 = sha256_hex(ss.str());
  return seq;
}

}  // namespace gear::harness
