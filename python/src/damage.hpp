// ban.corrupt (the damage protocols of `ban corrupt`) and ban.score (the scores of `ban score`).
#pragma once

#include <pybind11/pybind11.h>

namespace banpy {

// Defines ban.corrupt and ban.score in `module`.
void define_damage(pybind11::module_& module);

}  // namespace banpy
