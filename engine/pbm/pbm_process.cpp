#include "pbm/pbm_process.hpp"

#include <stdexcept>

// PLACEHOLDER until the pbm engine lands: refuses to run rather than pretend.
namespace millkin::pbm {
void validate_spec(const nlohmann::json&) { throw std::logic_error("pbm process is not implemented yet"); }
ProcessResult run_process(const nlohmann::json&, const JobContext&) {
  throw std::logic_error("pbm process is not implemented yet");
}
std::string text_report(const ProcessResult&) { return {}; }
}  // namespace millkin::pbm
