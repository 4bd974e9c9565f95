// Shared vocabulary of the hand-written networks: Eigen aliases (column-major, batch as
// columns), and the flat parameter layout every layer indexes into. One flat vector per
// network keeps Adam, gradient summing across threads, clipping and save/load trivial.
#pragma once
#include <Eigen/Core>
#include <string>
#include <vector>

namespace gear::policies {

template <class T>
using Mat = Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic>;
template <class T>
using Vec = Eigen::Matrix<T, Eigen::Dynamic, 1>;
// read-only view of a matrix or of a contiguous-column block of one
template <class T>
using CRef = Eigen::Ref<const Mat<T>>;
template <class T>
using MatMap = Eigen::Map<Mat<T>>;
template <class T>
using CMatMap = Eigen::Map<const Mat<T>>;

// a named, column-major rows × cols range of the flat parameter vector
struct ParamBlock {
  std::string name;
  int offset = 0;
  int rows = 0;
  int cols = 0;
  int size() const { return rows * cols; }
};

// hands out consecutive ranges of one flat parameter vector
class ParamLayout {
 public:
  int add(const std::string& name, int rows, int cols) {
    blocks_.push_back({name, size_, rows, cols});
    size_ += rows * cols;
    return blocks_.back().offset;
  }
  int size() const { return size_; }
  const std::vector<ParamBlock>& blocks() const { return blocks_; }
  // the block of that exact name, or nullptr
  const ParamBlock* find(const std::string& name) const {
    for (const auto& b : blocks_)
      if (b.name == name) return &b;
    return nullptr;
  }

 private:
  std::vector<ParamBlock> blocks_;
  int size_ = 0;
};

}  // namespace gear::policies
