// What the farm's job runner, status reader and engines share.
#pragma once

#include <string>

namespace svolod::farm {

// Now, as "2026-12-17T07:32:17Z", for the logs.
std::string UtcNow();

// This machine's name, as the logs record it and the status compares it ("" when unknown).
std::string HostName();

}  // namespace svolod::farm
