// Private to libban_core: the folder that holds libban_core itself, which the network backend
// and the shipped models are found next to.
#pragma once

#include <string>

namespace ban::detail {

// The canonical folder of the loaded libban_core, or empty when the loader cannot say.
std::string library_dir();

}  // namespace ban::detail
