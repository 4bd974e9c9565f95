// SHA-256 (FIPS 180-4) of byte strings and files, as lowercase hex: scenario and policy
// file hashes recorded in every result file.
#pragma once
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

namespace gear::harness {

class Sha256 {
 public:
  Sha256();
  void update(const void* data, std::size_t size);
  // finishes the hash; the object must not be updated afterwards
  std::string hex_digest();

 private:
  void block(const std::uint8_t* p);
  std::uint32_t h_[8];
  std::uint8_t buf_[64];
  std::size_t buf_len_ = 0;
  std::uint64_t total_ = 0;
};

std::string sha256_hex(std::string_view bytes);
// throws std::runtime_error naming the file when it cannot be read
std::string sha256_file(const std::string& path);

}  // namespace gear::harness
