#include "server/job.h"

#include <array>
#include <cstddef>

namespace edwards::server {
namespace {

constexpr std::array<std::pair<JobState, std::string_view>, 5> kNames{{
    {JobState::kQueued, "QUEUED"},
    {JobState::kRunning, "RUNNING"},
    {JobState::kSucceeded, "SUCCEEDED"},
    {JobState::kFailed, "FAILED"},
    {JobState::kCancelled, "CANCELLED"},
}};

constexpr std::size_t kMaxLabelLength = 63;

}  // namespace

bool valid_label_text(const std::string& s, bool allow_empty) {
  if (s.size() > kMaxLabelLength || (s.empty() && !allow_empty)) return false;
  for (const char ch : s) {
    if (!((ch >= 'a' && ch <= 'z') || (ch >= '0' && ch <= '9') || ch == '_' || ch == '-')) {
      return false;
    }
  }
  return true;
}

std::string_view to_string(JobState state) {
  for (const auto& [s, name] : kNames) {
    if (s == state) return name;
  }
  return "STATE_UNSPECIFIED";
}

std::optional<JobState> job_state_from_string(std::string_view name) {
  for (const auto& [s, n] : kNames) {
    if (n == name) return s;
  }
  return std::nullopt;
}

}  // namespace edwards::server
