# The DEM engine: one concept per file (see docs/dem.md).
add_library(millkin_dem STATIC
  contact/contact_table.cpp
  scene.cpp
  time_step.cpp
  cell_grid.cpp
  neighbor_list.cpp
  verlet_passes.cpp
  simulation.cpp
  setup.cpp
  bed.cpp
  cost_estimate.cpp
  events.cpp
  aggregates.cpp
  impact.cpp
  impact_record_json.cpp
  dem_process.cpp)
# breakage: the energy accounting of the result (its headers only use dem/contact_event.hpp, no dem code).
target_link_libraries(millkin_dem PUBLIC millkin_common millkin_breakage millkin_hdf5 OpenMP::OpenMP_CXX hdf5::hdf5)
