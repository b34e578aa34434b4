// ban.corrupt and ban.score, as `ban corrupt` / `ban score` compute them, from the torch-free
// masking (ban/masking.hpp) and metrics (ban/metrics.hpp).
#include "damage.hpp"

#include <pybind11/pybind11.h>

#include <cmath>
#include <cstdint>
#include <string>

#include "ban/error.hpp"
#include "ban/masking.hpp"
#include "ban/metrics.hpp"

namespace py = pybind11;

namespace banpy {

namespace {

ban::Motion corrupt(const ban::Motion& motion, const std::string& protocol, long long seed) {
  if (seed < 0) throw ban::ArgumentError("seed must be a non-negative integer");
  const ban::MaskProtocol p = ban::parse_mask_protocol(protocol);
  py::gil_scoped_release release;
  motion.validate();
  return ban::apply_mask(motion, ban::make_mask(p, motion, static_cast<std::uint64_t>(seed)));
}

py::object number(double v) { return std::isnan(v) ? py::none() : py::object(py::float_(v)); }

py::dict score(const ban::Motion& truth, const ban::Motion& recovered, const ban::Motion& damaged) {
  ban::Scores s;
  {
    py::gil_scoped_release release;
    const ban::Motion r = recovered.unit == truth.unit ? recovered : ban::convert_units(recovered, truth.unit);
    const ban::Motion d = damaged.unit == truth.unit ? damaged : ban::convert_units(damaged, truth.unit);
    s = ban::score(truth, r, d);
  }
  if (s.entries == 0) {
    throw ban::DataError("nothing to score: the damaged clip has no missing sample where the truth is observed");
  }
  py::dict out;
  out["rmse"] = number(s.rmse);
  out["mean_position_error"] = number(s.mean_position_error);
  out["bone_length_error"] = number(s.bone_length_error);
  out["bone_error"] = number(s.bone_error);
  out["entries"] = s.entries;
  out["frames"] = s.frames;
  out["units"] = ban::to_string(truth.unit);
  return out;
}

}  // namespace

void define_damage(py::module_& m) {
  m.def("corrupt", &corrupt, py::arg("motion"), py::arg("protocol") = "random", py::kw_only(), py::arg("seed"),
        "A copy of `motion` damaged by a seeded protocol, as `ban corrupt` does: random, random:0.2, long-gap, "
        "long-gap:1.5, long-gap:1.5:lhumerus, extremity:1.5, long-random:0.4 or observed (ban/masking.hpp). "
        "Already-missing samples stay missing.");
  m.def("score", &score, py::arg("truth"), py::arg("recovered"), py::arg("damaged"),
        "Recovery errors over the samples `damaged` lacks and `truth` has, in the truth's units, as `ban score` "
        "reports them: rmse, mean_position_error, bone_length_error and bone_error (None when not defined), "
        "entries, frames, units.");
}

}  // namespace banpy
