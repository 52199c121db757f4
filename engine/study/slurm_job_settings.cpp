#include "study/slurm_job_settings.hpp"

#include <algorithm>

namespace millkin::study {

namespace {

// ASCII only, whatever the locale: these bytes go into a script.
bool is_digit(char c) { return c >= '0' && c <= '9'; }

bool all_digits(std::string_view s) { return !s.empty() && std::all_of(s.begin(), s.end(), is_digit); }

bool any_non_zero(std::string_view s) {
  return std::any_of(s.begin(), s.end(), [](char c) { return c >= '1' && c <= '9'; });
}

}  // namespace

bool is_slurm_time_limit(std::string_view s) {
  if (all_digits(s)) return s.size() <= 6 && any_non_zero(s);  // minutes
  std::string_view days, clock = s;
  if (const auto dash = s.find('-'); dash != std::string_view::npos) {
    days = s.substr(0, dash);
    clock = s.substr(dash + 1);
    if (!all_digits(days) || days.size() > 3) return false;
  }
  // HH:MM:SS, hours of one or two digits.
  if (clock.size() < 7 || clock.size() > 8) return false;
  const std::string_view hh = clock.substr(0, clock.size() - 6), mm = clock.substr(clock.size() - 5, 2),
                         ss = clock.substr(clock.size() - 2);
  if (clock[clock.size() - 6] != ':' || clock[clock.size() - 3] != ':') return false;
  if (!all_digits(hh) || !all_digits(mm) || !all_digits(ss) || mm[0] > '5' || ss[0] > '5') return false;
  return any_non_zero(days) || any_non_zero(clock);
}

bool is_slurm_partition(std::string_view s) {
  return !s.empty() && s.size() <= 64 && std::all_of(s.begin(), s.end(), [](char c) {
    return is_digit(c) || (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || c == '_' || c == '.' || c == '-';
  });
}

}  // namespace millkin::study
