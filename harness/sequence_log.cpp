// CSV writer and strict reader of the flight log (see sequence_log.h).
#include "harness/sequence_log.h"

#include <charconv>
#include <cmath>
#include <fstream>
#include <map>
#include <sstream>

namespace gear::harness {
namespace {

const char* const kColumns[] = {"t",  "px", "py",   "pz",   "vx",     "vy",     "vz",     "qw",
                                "qx", "qy", "qz",   "wx",   "wy",     "wz",     "f1",     "f2",
                                "f3", "f4", "step", "task", "scalar", "px_des", "py_des", "pz_des",
                                "repetition"};
const char* const kRequired[] = {"t",  "px", "py", "pz", "qw", "qx",  "qy",
                                 "qz", "f1", "f2", "f3", "f4", "step"};

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::string cell;
  std::istringstream ss(line);
  while (std::getline(ss, cell, ',')) out.push_back(cell);
  if (!line.empty() && line.back() == ',') out.emplace_back();
  return out;
}

}  // namespace

void write_flight_csv(std::ostream& out, const std::vector<FlightSample>& samples) {
  write_flight_csv(out, std::vector<std::vector<FlightSample>>{samples});
}

void write_flight_csv(std::ostream& out, const std::vector<std::vector<FlightSample>>& logs) {
  for (std::size_t i = 0; i < std::size(kColumns); ++i) out << (i ? "," : "") << kColumns[i];
  out << "\n";
  char buf[64];
  const auto num = [&](double v) {
    // shortest representation that reads back to the same double
    auto r = std::to_chars(buf, buf + sizeof buf, v);
    out.write(buf, r.ptr - buf);
  };
  for (std::size_t r = 0; r < logs.size(); ++r)
  for (const auto& s : logs[r]) {
    num(s.t_s);
    for (int k = 0; k < 3; ++k) out << ',', num(s.p_w[k]);
    for (int k = 0; k < 3; ++k) out << ',', num(s.v_w[k]);
    out << ',', num(s.q_wb.w());
    out << ',', num(s.q_wb.x());
    out << ',', num(s.q_wb.y());
    out << ',', num(s.q_wb.z());
    for (int k = 0; k < 3; ++k) out << ',', num(s.omega_b[k]);
    for (int k = 0; k < 4; ++k) out << ',', num(s.motor_thrust_n[k]);
    out << ',' << s.step << ',' << to_string(s.cmd.task) << ',';
    num(s.cmd.scalar);
    for (int k = 0; k < 3; ++k) out << ',', num(s.p_des_w[k]);
    out << ',' << r << "\n";
  }
}

std::vector<FlightSample> read_flight_csv(const std::string& path, int repetition) {
  std::ifstream in(path);
  if (!in) throw FlightLogError(path + ": cannot open the flight log");
  std::string line;
  if (!std::getline(in, line)) throw FlightLogError(path + ": empty file (expected a header)");
  const std::vector<std::string> header = split(line);
  std::map<std::string, int> col;
  for (int i = 0; i < int(header.size()); ++i) {
    if (col.count(header[i]))
      throw FlightLogError(path + ":1: column '" + header[i] + "' appears twice");
    col[header[i]] = i;
  }
  for (const char* name : kRequired)
    if (!col.count(name))
      throw FlightLogError(path + ":1: missing column '" + name +
                           "' (required: t, px, py, pz, qw, qx, qy, qz, f1..f4, step)");
  const auto has = [&](const char* name) { return col.count(name) > 0; };

  std::vector<FlightSample> out;
  std::map<int, int> held;  // repetition -> rows
  int line_no = 1;
  while (std::getline(in, line)) {
    ++line_no;
    if (line.empty()) continue;
    const std::vector<std::string> cells = split(line);
    if (cells.size() != header.size())
      throw FlightLogError(path + ":" + std::to_string(line_no) + ": " +
                           std::to_string(cells.size()) + " cells, header has " +
                           std::to_string(header.size()));
    const auto where = [&](const char* name) {
      return path + ":" + std::to_string(line_no) + ": column '" + name + "'";
    };
    const auto number = [&](const char* name) {
      const std::string& c = cells[col.at(name)];
      double v = 0;
      const auto r = std::from_chars(c.data(), c.data() + c.size(), v);
      if (r.ec != std::errc() || r.ptr != c.data() + c.size() || !std::isfinite(v))
        throw FlightLogError(where(name) + ": '" + c + "' is not a finite number");
      return v;
    };
    if (has("repetition")) {
      const double r = number("repetition");
      if (r < 0 || r != std::floor(r) || r > 1e9)
        throw FlightLogError(where("repetition") + ": '" + cells[col.at("repetition")] +
                             "' (expected a repetition index ≥ 0)");
      ++held[int(r)];
      if (int(r) != repetition) continue;
    } else {
      ++held[0];
    }
    FlightSample s;
    s.t_s = number("t");
    s.p_w = {number("px"), number("py"), number("pz")};
    if (has("vx") && has("vy") && has("vz")) s.v_w = {number("vx"), number("vy"), number("vz")};
    s.q_wb = Eigen::Quaterniond(number("qw"), number("qx"), number("qy"), number("qz"));
    const double qn = s.q_wb.norm();
    if (std::abs(qn - 1) > 1e-3)
      throw FlightLogError(where("qw") + ": quaternion norm " + std::to_string(qn) +
                           " (expected a unit quaternion)");
    s.q_wb.normalize();
    if (has("wx") && has("wy") && has("wz")) s.omega_b = {number("wx"), number("wy"), number("wz")};
    s.motor_thrust_n = {number("f1"), number("f2"), number("f3"), number("f4")};
    const double step = number("step");
    if (step < 0 || step != std::floor(step))
      throw FlightLogError(where("step") + ": '" + cells[col.at("step")] +
                           "' (expected a step index ≥ 0)");
    s.step = int(step);
    if (has("task")) {
      try {
        s.cmd.task = task_from_string(cells[col.at("task")]);
      } catch (const std::invalid_argument& e) {
        throw FlightLogError(where("task") + ": " + e.what());
      }
    }
    if (has("scalar")) s.cmd.scalar = number("scalar");
    if (has("px_des") && has("py_des") && has("pz_des"))
      s.p_des_w = {number("px_des"), number("py_des"), number("pz_des")};
    if (!out.empty() && s.t_s <= out.back().t_s)
      throw FlightLogError(where("t") + ": time " + cells[col.at("t")] + " does not increase");
    out.push_back(s);
  }
  if (held.empty()) throw FlightLogError(path + ": no samples after the header");
  if (out.empty()) {
    std::string list;
    for (const auto& [r, n] : held) list += (list.empty() ? "" : ", ") + std::to_string(r);
    throw FlightLogError(path + ": no repetition " + std::to_string(repetition) + " (the log holds repetitions " + list + ")");
  }
  return out;
}

}  // namespace gear::harness
