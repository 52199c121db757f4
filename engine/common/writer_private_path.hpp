#pragma once
// A file written whole under a name of its writer's own, then renamed over its real name, so a reader sees the
// old file, the new one or none, never half of one. The name holds the process id and the thread, because
// workers and Slurm array tasks sharing a cache entry write it at the same time (same content: the last
// rename wins). Used by the settled-bed cache (dem/bed.cpp) and the impact cache (study/impact_cache.cpp).
#include <unistd.h>

#include <functional>
#include <string>
#include <thread>

namespace millkin {

inline std::string writer_private_path(const std::string& path) {
  return path + ".tmp." + std::to_string(::getpid()) + "." +
         std::to_string(std::hash<std::thread::id>{}(std::this_thread::get_id()));
}

}  // namespace millkin
