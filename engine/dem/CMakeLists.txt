add_library(millkin_dem STATIC dem_process.cpp)
target_link_libraries(millkin_dem PUBLIC millkin_common OpenMP::OpenMP_CXX hdf5::hdf5)
