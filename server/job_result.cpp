#include "server/job_result.hpp"

#include "server/checksum.hpp"
#include "server/json_text.hpp"
#include "server/result_file.hpp"

namespace millkin::server {

bool store_job_result(JobStore& store, ResultStorage& storage, const JobRecord& job, const ProcessResult& result) {
  const std::string relative = ResultStorage::relative_path(job.id);
  try {
    write_result_file(storage.absolute(relative), result,
                      {job.id, job.process, job.engine_version, job.input_hash, job.spec});
  } catch (const std::exception& e) {  // a full disk, most likely: no half-written file stays behind
    std::error_code ec;
    std::filesystem::remove(storage.absolute(relative), ec);
    throw StorageRefused(std::string("the result could not be stored: ") + e.what());
  }
  storage.admit(relative);  // over the per-file limit or the quota: removed, StorageRefused
  const std::string checksum = file_checksum(storage.absolute(relative));
  if (store.finish_successful(job.id, to_json_text(result.summary), to_json_text(describe_arrays(result)), relative,
                              checksum))
    return true;
  store.finish_cancelled(job.id);
  storage.remove(relative);
  return false;
}

}  // namespace millkin::server
