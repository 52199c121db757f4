#include "common/hdf5_section.hpp"

#include <hdf5.h>

namespace millkin {

bool hdf5_is_threadsafe() {
  static const bool threadsafe = [] {
    hbool_t is = 0;
    return H5is_library_threadsafe(&is) >= 0 && is;
  }();
  return threadsafe;
}

namespace {
std::mutex& hdf5_mutex() {
  static std::mutex m;
  return m;
}
}  // namespace

Hdf5Section::Hdf5Section() {
  if (!hdf5_is_threadsafe()) lock_ = std::unique_lock<std::mutex>(hdf5_mutex());
}

}  // namespace millkin
