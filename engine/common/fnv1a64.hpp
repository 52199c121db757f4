#pragma once
// FNV-1a 64-bit (Fowler, Noll, Vo; the standard offset basis and prime of draft-eastlake-fnv): the hash of settled-bed
// definitions (dem/bed.cpp, server/bed_from_job.cpp), of canonical specs and of result files (server/checksum).
// Not cryptographic: it detects corruption and identical inputs, it does not resist a forger. Header-only, so
// the client's checksum needs no engine library.
#include <cstdint>
#include <cstdio>
#include <string>
#include <string_view>

namespace millkin {

inline constexpr std::uint64_t kFnv1a64OffsetBasis = 0xcbf29ce484222325ULL;  // 14695981039346656037
inline constexpr std::uint64_t kFnv1a64Prime = 0x100000001b3ULL;             // 1099511628211

class Fnv1a64 {
 public:
  constexpr void update(std::string_view bytes) {
    for (const char c : bytes) {
      state_ ^= static_cast<unsigned char>(c);
      state_ *= kFnv1a64Prime;
    }
  }
  constexpr std::uint64_t value() const { return state_; }
  std::string hex() const {  // 16 lower-case hex digits
    char buf[17];
    std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(state_));
    return buf;
  }

 private:
  std::uint64_t state_ = kFnv1a64OffsetBasis;
};

constexpr std::uint64_t fnv1a64(std::string_view bytes) {
  Fnv1a64 h;
  h.update(bytes);
  return h.value();
}

inline std::string fnv1a64_hex(std::string_view bytes) {
  Fnv1a64 h;
  h.update(bytes);
  return h.hex();
}

}  // namespace millkin
