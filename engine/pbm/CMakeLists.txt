add_library(millkin_pbm STATIC pbm_process.cpp)
target_link_libraries(millkin_pbm PUBLIC millkin_common Eigen3::Eigen
  SUNDIALS::cvode_shared SUNDIALS::nvecserial_shared SUNDIALS::sunmatrixdense_shared SUNDIALS::sunlinsoldense_shared
  Ceres::ceres)
