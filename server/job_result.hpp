#pragma once
// The last step of every job that ran to its end, wherever it ran (a local worker or a Slurm job): the
// HDF5 result file, the storage limits, the checksum and the job's successful state, in that order.
#include "common/process_result.hpp"
#include "server/job_store.hpp"
#include "server/result_storage.hpp"

namespace millkin::server {

// True when the job is now successful; false when it was cancelled after its last safe point (the user
// asked for no result: the job gets its cancel time and the file is removed). Throws StorageRefused when
// the file cannot be written or is over a limit (no file stays behind).
bool store_job_result(JobStore& store, ResultStorage& storage, const JobRecord& job, const ProcessResult& result);

}  // namespace millkin::server
