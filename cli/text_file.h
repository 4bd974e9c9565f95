// Whole-file text reads and writes for the subcommands, with errors that name the file, and
// the cells of a CSV line.
#pragma once
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace gear::cli {

inline std::string read_text(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  if (!in) throw std::runtime_error(p.string() + ": cannot open");
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// refuses a path that is not a readable regular file, naming the flag (bad input: exit 1)
inline void require_file(const std::string& flag, const std::filesystem::path& p) {
  if (!std::filesystem::is_regular_file(p)) throw std::runtime_error(flag + " " + p.string() + ": no such file");
}

// a JSON file; a parse error names the file
inline nlohmann::json read_json(const std::filesystem::path& p) {
  try {
    return nlohmann::json::parse(read_text(p));
  } catch (const nlohmann::json::exception& e) {
    throw std::runtime_error(p.string() + ": not valid JSON: " + e.what());
  }
}

// the cells of one line of the project's CSV files (plain commas: no quoting)
inline std::vector<std::string> split_csv_line(const std::string& line) {
  std::vector<std::string> cells;
  std::string cell;
  for (std::istringstream in(line); std::getline(in, cell, ',');) cells.push_back(cell);
  return cells;
}

inline void write_text(const std::filesystem::path& p, const std::string& text) {
  std::ofstream out(p, std::ios::binary);
  out << text;
  if (!out) throw std::runtime_error("cannot write " + p.string());
}

}  // namespace gear::cli
