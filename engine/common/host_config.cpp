#include "common/host_config.hpp"

#include <mutex>

namespace millkin {

namespace {

std::mutex& config_mutex() {
  static std::mutex m;
  return m;
}

std::shared_ptr<const HostConfig>& current() {
  static std::shared_ptr<const HostConfig> c = std::make_shared<const HostConfig>();
  return c;
}

}  // namespace

void set_host_config(HostConfig config) {
  auto next = std::make_shared<const HostConfig>(std::move(config));
  std::lock_guard lock(config_mutex());
  current() = std::move(next);
}

std::shared_ptr<const HostConfig> host_config() {
  std::lock_guard lock(config_mutex());
  return current();
}

}  // namespace millkin
