# Particle breakage (Vogel & Peukert), specific breakage rates from impact logs, mechanistic F,
# replicate statistics and the stopping rule.
add_library(millkin_breakage STATIC
  collision_energy.cpp
  energy_accounting_spec.cpp
  energy_balance.cpp
  contact_selection.cpp
  impact_breakage_rate.cpp
  mechanistic_effectiveness.cpp
  stopping_rule.cpp)
target_link_libraries(millkin_breakage PUBLIC millkin_common)
