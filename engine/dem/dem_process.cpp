#include "dem/dem_process.hpp"

#include <stdexcept>

// PLACEHOLDER until the dem engine lands: refuses to run rather than pretend.
namespace millkin::dem {
void validate_spec(const nlohmann::json&) { throw std::logic_error("dem process is not implemented yet"); }
ProcessResult run_process(const nlohmann::json&, const JobContext&) {
  throw std::logic_error("dem process is not implemented yet");
}
std::string text_report(const ProcessResult&) { return {}; }
}  // namespace millkin::dem
