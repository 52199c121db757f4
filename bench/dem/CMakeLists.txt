# DEM tools and benchmarks (not part of CI's pass/fail).
add_executable(dem-make-bed make_bed.cpp)
target_link_libraries(dem-make-bed PRIVATE millkin_dem)
add_executable(dem-bench dem_bench.cpp)
target_link_libraries(dem-bench PRIVATE millkin_dem)
add_executable(core-latency core_latency.cpp)
find_package(Threads REQUIRED)
target_link_libraries(core-latency PRIVATE Threads::Threads)
