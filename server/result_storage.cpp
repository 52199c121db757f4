#include "server/result_storage.hpp"

#include <sys/stat.h>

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
  used_ += f.bytes;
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

bool ResultStorage::full() const {
  std::lock_guard lock(mutex_);
  return limits_.quota_bytes > 0 && used_ >= limits_.quota_bytes;
}

std::uint64_t ResultStorage::used_bytes() const {
  std::lock_guard lock(mutex_);
  return used_;
}

}  // namespace millkin::server
