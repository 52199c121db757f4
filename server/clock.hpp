#pragma once
// Wall-clock timestamps as RFC 3339 UTC strings with milliseconds, the form every job time takes.
#include <string>

namespace millkin::server {

std::string now_rfc3339();

}  // namespace millkin::server
