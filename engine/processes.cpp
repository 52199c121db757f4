#include "processes.hpp"

#include "dem/dem_process.hpp"
#include "pbm/pbm_process.hpp"
#include "study/study_cost.hpp"
#include "study/study_process.hpp"

namespace millkin {

const std::vector<ProcessInfo>& processes() {
  static const std::vector<ProcessInfo> registry = {
      {"pbm", "Batch-milling population balance",
       "Linear (LTINV) or non-linear PBM of a batch mill: PSD evolution from breakage rates, breakage "
       "distribution and an effectiveness factor.",
       "pbm.schema.json", pbm::validate_spec, pbm::run_process, pbm::text_report},
      {"dem-impact", "DEM impact of a grinding ball on an unconfined particle bed",
       "Settles a bed (or reuses a stored one), drops a ball on it and records every contact event.",
       "dem-impact.schema.json", dem::validate_spec, dem::run_process, dem::text_report, dem::estimate_cost},
      {"study", "Mechanistic effectiveness-factor study",
       "DEM sweep of mono/binary/ternary/polydispersed beds, mechanistic F, phenomenological fit, and the "
       "non-linear PBM against LTINV.",
       "study.schema.json", study::validate_spec, study::run_process, study::text_report, study::estimate_cost},
  };
  return registry;
}

const ProcessInfo* find_process(std::string_view id) {
  for (const auto& p : processes())
    if (p.id == id) return &p;
  return nullptr;
}

}  // namespace millkin
