// Why common/hdf5_section.hpp exists, by hand (not built by CMake: it needs an HDF5 that is NOT thread-safe,
// Debian's OpenMPI variant, which millkin does not link). Four threads write and read back files of their own
// at once, as the bed cache does; built plain it crashes, built with -DSERIALISE (Hdf5Section) it does not:
//   I=/usr/include/hdf5/openmpi L=/usr/lib/x86_64-linux-gnu/hdf5/openmpi
//   g++ -O1 -std=c++20 [-DSERIALISE] -I$I $(mpicc.openmpi --showme:incdirs | tr " " "\n" | sed "s/^/-I/") -Iengine \
//       tests/hdf5/threadsafety_hammer.cpp engine/common/hdf5_section.cpp -o /tmp/hammer -L$L -Wl,-rpath,$L -lhdf5
// Measured Dec 2026 (HDF5 1.10.8): plain, segmentation fault 3 runs of 3; -DSERIALISE, 0 failed round trips
// 3 of 3; plain against the serial (thread-safe) library millkin links, 0 failed 3 of 3.
#include <hdf5.h>
#include <cstdio>
#include <string>
#include <thread>
#include <vector>
#include "common/hdf5_section.hpp"

struct Guard {
#ifdef SERIALISE
  millkin::Hdf5Section section;
#endif
};

int round_trip(const std::string& path, const std::vector<double>& v) {
  {
    Guard g;
    hid_t f = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
    if (f < 0) return 1;
    hsize_t n = v.size();
    hid_t sp = H5Screate_simple(1, &n, nullptr);
    hid_t d = H5Dcreate2(f, "x", H5T_NATIVE_DOUBLE, sp, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    H5Dwrite(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data());
    H5Dclose(d); H5Sclose(sp); H5Fclose(f);
  }
  Guard g;
  hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (f < 0) return 1;
  hid_t d = H5Dopen2(f, "x", H5P_DEFAULT);
  std::vector<double> back(v.size());
  herr_t r = H5Dread(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, back.data());
  H5Dclose(d); H5Fclose(f);
  return r < 0 || back != v;
}

int main() {
  std::printf("threadsafe library: %d\n", millkin::hdf5_is_threadsafe());
  std::vector<int> bad(4, 0);
  std::vector<std::thread> ts;
  for (int t = 0; t < 4; ++t)
    ts.emplace_back([&, t] {
      std::vector<double> v(20000);
      for (std::size_t i = 0; i < v.size(); ++i) v[i] = t * 1e6 + i;
      for (int k = 0; k < 200; ++k) bad[t] += round_trip("/tmp/millkin_hdf5_hammer_" + std::to_string(t) + ".h5", v);
    });
  for (auto& t : ts) t.join();
  std::printf("failed round trips: %d %d %d %d\n", bad[0], bad[1], bad[2], bad[3]);
  return bad[0] + bad[1] + bad[2] + bad[3] ? 1 : 0;
}
