# The effectiveness-factor study: spec, bed sweep, executors, fit and PBM comparison.
add_library(millkin_study STATIC
  bed_analysis.cpp
  bed_sweep.cpp
  dem_runner.cpp
  dem_scene.cpp
  effectiveness_fit.cpp
  executor_kinds.cpp
  fidelity.cpp
  impact_cache.cpp
  local_impact_executor.cpp
  pbm_comparison.cpp
  packing_groups.cpp
  slurm_executor.cpp
  slurm_job_settings.cpp
  study_cost.cpp
  study_spec.cpp
  study_process.cpp
  study_result.cpp
  study_runner.cpp)
target_link_libraries(millkin_study PUBLIC millkin_common millkin_pbm millkin_dem millkin_breakage Threads::Threads)
