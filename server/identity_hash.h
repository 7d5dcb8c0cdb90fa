#pragma once

#include <string>
#include <vector>

namespace edwards::server {

// 16 hex digits of FNV-1a (64 bits) over the fields joined by NUL, which none of them holds, so
// no two lists hash the same text. Stable across builds (std::hash is not); not a defence
// against crafted collisions, which the authors of jobs have no reason to make. For request_ids
// derived from a job's identity (merge, job folders).
std::string identity_hash(const std::vector<std::string>& fields);

}  // namespace edwards::server
