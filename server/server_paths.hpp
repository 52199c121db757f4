#pragma once
// No response says where the server keeps its files (issue 11 §3). Failure messages are made of texts the
// server does not control (an engine's exception, a runner's log, a program's output), so each one is
// passed through here before it is stored: a path under one of the server's roots (its data directory, the
// Slurm work directory) becomes its name relative to that root, the root itself a word for it. Only the
// roots are replaced, never anything else that looks like a path: the messages also hold JSON pointers.
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace millkin::server {

struct ServerRoot {
  std::filesystem::path path;
  std::string name;  // what the root itself is called in a message: "the data directory"
};

std::string without_server_paths(std::string text, const std::vector<ServerRoot>& roots);

}  // namespace millkin::server
