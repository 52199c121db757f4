#pragma once
// HDF5 from several threads. Packings settle in parallel (a study's workers, the server's job pool) and each
// caches its bed in HDF5 (dem/bed.cpp), while the server writes result files (server/result_file.cpp). A
// thread-safe HDF5 build serialises its own API calls; one that is not must be called from one thread at a
// time, across every file. Each of millkin's HDF5 users holds an Hdf5Section around its calls: one
// process-wide lock, taken only when the linked library says it is not thread-safe
// (H5is_library_threadsafe). Debian 12's libhdf5 1.10.8 (serial) is built thread-safe; its OpenMPI variant is not.
#include <mutex>

namespace millkin {

// What the linked HDF5 reports, asked once.
bool hdf5_is_threadsafe();

class Hdf5Section {
 public:
  Hdf5Section();
  Hdf5Section(const Hdf5Section&) = delete;
  Hdf5Section& operator=(const Hdf5Section&) = delete;

 private:
  std::unique_lock<std::mutex> lock_;  // empty with a thread-safe library
};

}  // namespace millkin
