#pragma once

#include "ban/export.hpp"

namespace ban {
// The library version, "MAJOR.MINOR.PATCH".
BAN_API const char* version() noexcept;
}  // namespace ban
