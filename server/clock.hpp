#pragma once
// Wall-clock timestamps as RFC 3339 UTC strings with milliseconds, the form every job time takes.
#include <chrono>
#include <string>

namespace millkin::server {

std::string now_rfc3339();
// The same form for any time; these strings sort as the times do (the retention sweep compares them).
std::string to_rfc3339(std::chrono::system_clock::time_point t);

}  // namespace millkin::server
