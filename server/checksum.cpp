#include "server/checksum.hpp"

#include <cstdio>
#include <fstream>
#include <stdexcept>
#include <vector>

namespace millkin::server {

void Fnv1a64::update(std::string_view bytes) {
  constexpr std::uint64_t kPrime = 0x100000001b3ULL;  // FNV 64-bit prime
  for (unsigned char c : bytes) {
    state_ ^= c;
    state_ *= kPrime;
  }
}

std::string Fnv1a64::hex() const {
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(state_));
  return buf;
}

std::string fnv1a64_hex(std::string_view bytes) {
  Fnv1a64 h;
  h.update(bytes);
  return h.hex();
}

std::string file_checksum(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read " + path.string() + " to checksum it");
  Fnv1a64 h;
  std::vector<char> buf(1 << 16);
  while (in) {
    in.read(buf.data(), static_cast<std::streamsize>(buf.size()));
    h.update(std::string_view(buf.data(), static_cast<std::size_t>(in.gcount())));
  }
  return "fnv1a64:" + h.hex();
}

}  // namespace millkin::server
