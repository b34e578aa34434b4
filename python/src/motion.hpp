// ban.Motion: a ban::Motion held by Python, with NumPy views of its arrays.
//
// The NaN convention: positions are float64 [frames, joints, 3]; a missing sample is NaN in all
// three coordinates. ban::Motion keeps an observed mask beside the positions; the binding derives
// it from the NaNs when a Motion is made from an array and keeps both in step (the arrays Python
// sees are read-only views, so they cannot drift apart).
#pragma once

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <string>
#include <vector>

#include "ban/motion.hpp"

namespace banpy {

// Builds a Motion from Python values. positions: anything NumPy turns into a float64 array of
// shape [frames, joints, 3] (other dtypes are an ArgumentError: no silent casts); joints: a
// sequence of unique non-empty names, one per positions[:, j]; fps: a positive finite number;
// units: "mm", "cm", "m", "in" or "file"; parents: None (no bones) or one index per joint (-1 for a
// root, parents first). A sample with some but not all coordinates NaN, or an infinite
// coordinate, is a DataError naming the frame and joint. quantities: joint names (Motion::quantities;
// ArgumentError for a name that is not a joint).
ban::Motion make_motion(const pybind11::object& positions, const pybind11::object& joints, const pybind11::object& fps,
                        const std::string& units, const pybind11::object& parents, long long first_frame,
                        double file_unit_metres, const std::vector<std::string>& quantities = {});

// Read-only NumPy views of `motion`'s arrays, kept alive by `owner` (the Python object holding
// the Motion): positions float64 [frames, joints, 3], observed bool [frames, joints].
pybind11::array positions_view(const ban::Motion& motion, const pybind11::handle& owner);
pybind11::array observed_view(const ban::Motion& motion, const pybind11::handle& owner);

// A read-only bool [frames, joints] array holding `mask` (copied).
pybind11::array bool_array(const std::vector<std::uint8_t>& mask, std::size_t frames, std::size_t joints);

// Defines ban.Motion in `module`.
void define_motion(pybind11::module_& module);

}  // namespace banpy
