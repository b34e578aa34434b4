// libban's ban::Error kinds as Python exceptions: ban.Error and one subclass per ErrorKind
// (ban.ParseError, ban.SkeletonError, ban.ArgumentError, ban.IoError, ban.CheckpointError,
// ban.LimitError, ban.DataError, ban.InternalError), each instance carrying .kind, .message,
// .file and .line (None when the error is not about a file or line).
#pragma once

#include <pybind11/pybind11.h>

namespace banpy {

// Creates the exception classes in `module` (the ban._core module) and registers the
// translator that raises them for any ban::Error thrown through a binding.
void define_errors(pybind11::module_& module);

}  // namespace banpy
