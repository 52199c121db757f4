#include "server/checksum.hpp"

#include <fstream>
#include <stdexcept>
#include <vector>

namespace millkin::server {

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
