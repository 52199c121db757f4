# PBM benchmarks: bench/pbm/run.sh builds and runs them (not part of CI).
add_executable(pbm-bench pbm_bench.cpp)
target_link_libraries(pbm-bench PRIVATE millkin_pbm)
# The batch-milling fit by its two Jacobians (sensitivities, central differences).
add_executable(pbm-fit-bench fit_bench.cpp)
target_link_libraries(pbm-fit-bench PRIVATE millkin_pbm)
