#include "server/result_storage.hpp"

#include <sys/stat.h>
#include <sys/statvfs.h>

#include <set>
#include <utility>

namespace millkin::server {

namespace {

struct FileInfo {
  std::uint64_t bytes = 0;
  std::uint64_t links = 0;
  bool exists = false;
};

FileInfo info(const std::filesystem::path& file) {
  struct stat st {};
  if (::stat(file.c_str(), &st) != 0 || !S_ISREG(st.st_mode)) return {};
  return {static_cast<std::uint64_t>(st.st_size), static_cast<std::uint64_t>(st.st_nlink), true};
}

}  // namespace

ResultStorage::ResultStorage(std::filesystem::path data_dir, StorageLimits limits)
    : data_dir_(std::move(data_dir)), limits_(limits) {
  recount();
}

void ResultStorage::recount() {
  std::uint64_t used = 0;
  std::set<std::pair<dev_t, ino_t>> seen;  // hard links count once
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator(data_dir_ / "results", ec)) {
    struct stat st {};
    if (::stat(entry.path().c_str(), &st) != 0 || !S_ISREG(st.st_mode)) continue;
    if (seen.emplace(st.st_dev, st.st_ino).second) used += static_cast<std::uint64_t>(st.st_size);
  }
  std::lock_guard lock(mutex_);
  used_ = used;
}

void ResultStorage::admit(const std::string& relative) {
  const auto file = absolute(relative);
  const FileInfo f = info(file);
  std::lock_guard lock(mutex_);
  if (limits_.max_file_bytes > 0 && f.bytes > limits_.max_file_bytes) {
    std::filesystem::remove(file);
    throw StorageRefused("the result file is " + std::to_string(f.bytes) + " bytes, over the server's limit of " +
                         std::to_string(limits_.max_file_bytes) + " bytes per job (--max-result-bytes)");
  }
  if (limits_.quota_bytes > 0 && used_ + f.bytes > limits_.quota_bytes) {
    std::filesystem::remove(file);
    throw StorageRefused("storing the " + std::to_string(f.bytes) + "-byte result would take the results to " +
                         std::to_string(used_ + f.bytes) + " bytes, over the server's quota of " +
                         std::to_string(limits_.quota_bytes) +
                         " bytes (--result-quota-bytes); dismiss finished jobs to free space");
  }
  if (limits_.min_free_bytes > 0 && free_bytes() < limits_.min_free_bytes) {
    std::filesystem::remove(file);
    throw StorageRefused("storing the " + std::to_string(f.bytes) + "-byte result would leave " +
                         std::to_string(free_bytes()) + " bytes free on the data directory's disk, below the server's reserve of " +
                         std::to_string(limits_.min_free_bytes) + " bytes (--min-free-bytes)");
  }
  used_ += f.bytes;
}

std::uint64_t ResultStorage::free_bytes() const {
  struct statvfs fs {};
  if (::statvfs(data_dir_.c_str(), &fs) != 0) return UINT64_MAX;
  return static_cast<std::uint64_t>(fs.f_bavail) * fs.f_frsize;
}

bool ResultStorage::link(const std::string& from_relative, const std::string& to_relative) {
  std::error_code ec;
  std::filesystem::create_hard_link(absolute(from_relative), absolute(to_relative), ec);
  return !ec;
}

void ResultStorage::remove(const std::string& relative) {
  const auto file = absolute(relative);
  const FileInfo f = info(file);
  std::error_code ec;
  if (!f.exists || !std::filesystem::remove(file, ec)) return;
  if (f.links > 1) return;  // another job's name still holds the data
  std::lock_guard lock(mutex_);
  used_ = used_ > f.bytes ? used_ - f.bytes : 0;
}

std::string ResultStorage::full_reason() const {
  if (limits_.min_free_bytes > 0 && free_bytes() < limits_.min_free_bytes)
    return "the data directory's disk has " + std::to_string(free_bytes()) + " bytes free, below the server's reserve of " +
           std::to_string(limits_.min_free_bytes) + " bytes (--min-free-bytes); dismiss finished jobs (DELETE /jobs/{id}) or free disk space";
  std::lock_guard lock(mutex_);
  if (limits_.quota_bytes > 0 && used_ >= limits_.quota_bytes)
    return "the stored results hold " + std::to_string(used_) + " bytes, the server's quota of " +
           std::to_string(limits_.quota_bytes) + " bytes (--result-quota-bytes); dismiss finished jobs (DELETE /jobs/{id}) to free space";
  return "";
}

std::uint64_t ResultStorage::used_bytes() const {
  std::lock_guard lock(mutex_);
  return used_;
}

}  // namespace millkin::server
