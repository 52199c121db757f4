#pragma once
// FNV-1a 64-bit: the hash of canonical specs (job reuse, idempotency) and the checksum of result files.
// Not cryptographic: it detects corruption and identical inputs, it does not resist a forger.
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>

namespace millkin::server {

class Fnv1a64 {
 public:
  void update(std::string_view bytes);
  std::uint64_t value() const { return state_; }
  std::string hex() const;  // 16 lower-case hex digits

 private:
  std::uint64_t state_ = 0xcbf29ce484222325ULL;  // FNV-1a offset basis (Fowler, Noll, Vo)
};

std::string fnv1a64_hex(std::string_view bytes);
// "fnv1a64:<hex>" of a file's bytes; throws std::runtime_error when it cannot be read.
std::string file_checksum(const std::filesystem::path& path);

}  // namespace millkin::server
