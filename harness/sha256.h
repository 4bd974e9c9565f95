// SHA-256 of byte strings and files, as lowercase hex: scenario and policy file hashes
// recorded in every result file. OpenSSL's EVP digest does the hashing (libssl-dev).
#pragma once
#include <cstddef>
#include <memory>
#include <string>
#include <string_view>

namespace gear::harness {

class Sha256 {
 public:
  Sha256();
  ~Sha256();
  Sha256(const Sha256&) = delete;
  Sha256& operator=(const Sha256&) = delete;
  void update(const void* data, std::size_t size);
  // finishes the hash; the object must not be updated afterwards
  std::string hex_digest();

 private:
  struct Ctx;
  std::unique_ptr<Ctx> ctx_;
};

std::string sha256_hex(std::string_view bytes);
// throws std::runtime_error naming the file when it cannot be read
std::string sha256_file(const std::string& path);

}  // namespace gear::harness
