// Training curves (SPEC §8) from train_log.csv files written by gear train: per-task
// episode return and success rate versus env steps and versus wall time, as PNGs. With
// several logs (seeds of one config) the curve is their mean and the shaded band its
// 95 % confidence interval (Student t over seeds), rows aligned by index.
#pragma once
#include <string>
#include <vector>

namespace gear::reports {

// a parsed train_log.csv: columns by name, rows of numbers ("nan" allowed)
struct TrainingLog {
  std::string path;
  std::vector<std::string> columns;
  std::vector<std::vector<double>> rows;
  // index of a column, -1 when absent
  int column(const std::string& name) const;
  // one column as a vector; throws std::runtime_error naming the file when absent
  std::vector<double> values(const std::string& name) const;
};

// throws std::runtime_error naming the file and line of a malformed row
TrainingLog read_training_log(const std::string& path);

// writes into out_dir (created): return_vs_steps.png, success_vs_steps.png,
// return_vs_wall.png, success_vs_wall.png and diagnostics.png (losses, KL, entropy, lr,
// sps, curriculum); returns the paths. Every log must have the train_log columns.
std::vector<std::string> write_training_curves(const std::vector<std::string>& logs,
                                               const std::string& out_dir,
                                               const std::string& title);

}  // namespace gear::reports
