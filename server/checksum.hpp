#pragma once
// FNV-1a 64-bit (engine/common/fnv1a64.hpp): the hash of canonical specs (job reuse, idempotency) and the
// checksum of result files.
#include <filesystem>
#include <string>

#include "engine/common/fnv1a64.hpp"

namespace millkin::server {

using millkin::Fnv1a64;
using millkin::fnv1a64_hex;

// "fnv1a64:<hex>" of a file's bytes; throws std::runtime_error when it cannot be read.
std::string file_checksum(const std::filesystem::path& path);

}  // namespace millkin::server
