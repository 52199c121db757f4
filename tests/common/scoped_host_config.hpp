#pragma once
// Tests: sets the process-wide host configuration (common/host_config.hpp) for one scope and puts the
// previous one back.
#include "common/host_config.hpp"

namespace millkin::testing {

class ScopedHostConfig {
 public:
  explicit ScopedHostConfig(HostConfig c) : previous_(*host_config()) { set_host_config(std::move(c)); }
  ~ScopedHostConfig() { set_host_config(previous_); }
  ScopedHostConfig(const ScopedHostConfig&) = delete;
  ScopedHostConfig& operator=(const ScopedHostConfig&) = delete;

 private:
  HostConfig previous_;
};

}  // namespace millkin::testing
