#include "study/study_process.hpp"

#include <stdexcept>

// PLACEHOLDER until the study engine lands: refuses to run rather than pretend.
namespace millkin::study {
void validate_spec(const nlohmann::json&) { throw std::logic_error("study process is not implemented yet"); }
ProcessResult run_process(const nlohmann::json&, const JobContext&) {
  throw std::logic_error("study process is not implemented yet");
}
std::string text_report(const ProcessResult&) { return {}; }
}  // namespace millkin::study
