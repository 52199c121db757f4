# The PBM engine. Ceres is used only by the fitting .cpp files (it compiles slowly).
add_library(millkin_pbm STATIC
  grid.cpp breakage_rate.cpp breakage_distribution.cpp geometric_breakage.cpp effectiveness_factor.cpp tabulated_effectiveness.cpp bounded_effectiveness.cpp
  austin_model.cpp austin_sensitivities.cpp sensitivity_equations.cpp problem.cpp axpy.cpp power_avx2.cpp kinetics.cpp solution.cpp exact_solver.cpp cvode_solver.cpp vectorised_serial_ops.cpp eigen_linear_solver.cpp structured_linear_solver.cpp solver.cpp spec.cpp
  fit_statistics.cpp fit_effectiveness.cpp fit_batch_milling.cpp fit_report_json.cpp
  pbm_process.cpp)
target_link_libraries(millkin_pbm PUBLIC millkin_common Eigen3::Eigen
  SUNDIALS::cvodes_shared SUNDIALS::nvecserial_shared SUNDIALS::sunmatrixdense_shared SUNDIALS::sunlinsoldense_shared
  Ceres::ceres)
# power_avx2.cpp: the power-law F's exp and log four wide, picked at run time (power_avx2.hpp). Only for the
# portable build on x86-64 GCC (a build for one CPU has its own packets).
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64" AND NOT MILLKIN_ARCH)
  set_source_files_properties(power_avx2.cpp PROPERTIES COMPILE_OPTIONS "-mavx2;-mno-fma"
                              COMPILE_DEFINITIONS MILLKIN_POWER_AVX2)
endif()
