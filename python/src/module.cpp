// ban._core: libban for Python, linked to the torch-free core (ban/__init__.py re-exports it). The
// network methods load libban's network backend (and LibTorch) on first use, as the C++ facade does.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "ban/error.hpp"
#include "ban/fill/gap_policy.hpp"
#include "ban/fill/gap_report.hpp"
#include "ban/io/manifest.hpp"
#include "ban/recover/model_pick.hpp"
#include "ban/version.hpp"
#include "damage.hpp"
#include "errors.hpp"
#include "methods.hpp"
#include "motion.hpp"

namespace py = pybind11;

namespace banpy {

namespace {

// The result of ban.recover.
struct Recovery {
  py::object motion;  // ban.Motion
  py::array filled;   // bool [frames, joints]
  py::list gaps;      // one dict per gap of the damaged clip
  std::string method;
  std::string mapping;
  std::string model;
};

ban::Motion read_clip(const std::string& path, const std::optional<std::string>& asf, const std::optional<double>& fps,
                      const std::string& end_sites) {
  ban::io::LoadOptions options;
  if (end_sites != "named" && end_sites != "all" && end_sites != "none")
    throw ban::ArgumentError("end_sites must be 'named', 'all' or 'none', got '" + end_sites + "'", path);
  options.include_end_sites = end_sites == "all";
  options.convention_end_sites = end_sites == "named";
  if (asf) options.asf = *asf;
  if (fps) {
    if (!(*fps > 0.0) || !std::isfinite(*fps)) throw ban::ArgumentError("fps must be positive and finite", path);
    options.fps = *fps;
  }
  py::gil_scoped_release release;
  return ban::io::read_motion(path, options);
}

void write_clip(const ban::Motion& motion, const std::string& path) {
  py::gil_scoped_release release;
  ban::io::write_motion(motion, path);
}

double max_gap_of(const py::object& max_gap) {
  if (max_gap.is_none()) return std::numeric_limits<double>::infinity();
  double v = 0.0;
  try {
    v = py::float_(max_gap).cast<double>();
  } catch (const py::error_already_set&) {
    throw ban::ArgumentError("max_gap must be None or a number of seconds");
  }
  if (!(v > 0.0))
    throw ban::ArgumentError("max_gap must be None (no limit) or positive seconds, got " + std::to_string(v));
  return v;
}

// The gap report (ban::gap_report, what `ban recover --report` writes) as one dict per gap of
// `damaged`, in ban::find_gaps order.
py::list gap_report(const ban::Motion& damaged, const std::vector<ban::GapOutcome>& outcome,
                    const ban::MethodFill& fill) {
  py::list out;
  for (const ban::GapReportRow& row : ban::gap_report(damaged, fill, outcome)) {
    py::dict d;
    d["joint"] = row.joint;
    d["joint_index"] = row.joint_index;
    d["first"] = row.first;
    d["length"] = row.length;
    d["seconds"] = row.seconds;
    d["filled"] = row.filled;
    d["method"] = row.filled ? py::object(py::str(row.method)) : py::none();
    d["why_open"] = row.filled ? py::object(py::none()) : py::object(py::str(ban::to_string(row.reason)));
    d["expected_rmse"] = std::isfinite(row.expected_rmse) ? py::object(py::float_(row.expected_rmse)) : py::none();
    if (!row.weights.empty()) {
      py::dict w;
      for (const auto& [name, value] : row.weights) w[py::str(name)] = value;
      d["weights"] = w;
    }
    out.append(d);
  }
  return out;
}

Recovery recover(const ban::Motion& damaged, const std::string& method, const std::optional<std::string>& model,
                 const py::object& max_gap, const std::map<std::string, std::string>& joint_map,
                 bool allow_unmatched_joints, const std::optional<double>& blend_seconds,
                 const std::optional<std::string>& up, bool use_models, bool fill_unseen) {
  MethodOptions options;
  options.use_models = use_models;
  if (up) options.up = *up;
  options.method = method;
  if (model) options.model = *model;
  options.joint_map = joint_map;
  options.allow_unmatched_joints = allow_unmatched_joints;
  if (blend_seconds) {
    if (!(*blend_seconds >= 0.0) || !std::isfinite(*blend_seconds)) {
      throw ban::ArgumentError("blend_seconds must be a non-negative number of seconds");
    }
    options.blend_seconds = *blend_seconds;
  }
  const double limit = max_gap_of(max_gap);
  if (damaged.frames() == 0) throw ban::DataError("the clip has no frames", damaged.source);
  if (damaged.observed_count() == 0)
    throw ban::DataError("every sample is missing: nothing to recover from", damaged.source);
  ban::MethodFill fill;
  std::vector<ban::GapOutcome> outcome;
  {
    py::gil_scoped_release release;
    fill = fill_with(damaged, options);
    fill.motion.source = damaged.source;
    outcome = ban::both_filled(ban::leave_unfillable_open(damaged, fill.motion, fill.knows, fill_unseen),
                               ban::leave_long_gaps_open(damaged, fill.motion, limit));
  }
  std::vector<std::uint8_t> filled(damaged.observed.size());
  for (std::size_t i = 0; i < filled.size(); ++i) filled[i] = !damaged.observed[i] && fill.motion.observed[i];
  Recovery r;
  r.gaps = gap_report(damaged, outcome, fill);
  r.filled = bool_array(filled, damaged.frames(), damaged.joints());
  r.method = fill.used;
  r.mapping = fill.mapping;
  r.model = fill.model;
  r.motion = py::cast(std::move(fill.motion));
  return r;
}

}  // namespace

}  // namespace banpy

PYBIND11_MODULE(_core, m) {
  using namespace banpy;
  m.doc() = "libban's torch-free API: reading, writing and filling the gaps of motion-capture clips";
  define_errors(m);
  define_motion(m);
  define_damage(m);
  m.attr("__version__") = ban::version();
  m.attr("methods") = py::cast(method_names());

  py::class_<Recovery>(m, "Recovery", "What ban.recover returns.")
      .def_readonly("motion", &Recovery::motion, "the filled ban.Motion (long gaps left open stay NaN)")
      .def_readonly("filled", &Recovery::filled, "bool [frames, joints]: True where a missing sample was filled")
      .def_readonly("gaps", &Recovery::gaps,
                    "one dict per gap of the input: joint, joint_index, first (frame index), length (frames), "
                    "seconds, filled, method (None when left open) and, for the ensemble, weights")
      .def_readonly("method", &Recovery::method, "the method as `ban recover` reports it")
      .def_readonly("mapping", &Recovery::mapping,
                    "for a clip whose joints are not the model's: its naming convention and which joints went "
                    "through the model, or why it could not be mapped ('' when the names are the model's)")
      .def_readonly("model", &Recovery::model,
                    "the installed model set picked for the clip and why, or why none fits ('' when a model "
                    "file was given or the method uses none)")
      .def("__repr__", [](const Recovery& r) {
        std::size_t filled = 0;
        for (const auto& g : r.gaps) filled += g["filled"].cast<bool>();
        return "<ban.Recovery " + r.method + ": " + std::to_string(filled) + " of " + std::to_string(r.gaps.size()) +
               " gaps filled>";
      });

  m.def(
      "_installed_models",
      [] {
        auto text_or_none = [](const std::string& text) {  // an empty field is None
          return text.empty() ? py::object(py::none()) : py::object(py::str(text));
        };
        py::list out;
        for (const ban::InstalledModel& s : ban::installed_models()) {
          py::dict d;
          d["tag"] = s.tag;
          d["network"] = s.ban;
          d["lstm"] = text_or_none(s.lstm);
          d["dictionary"] = text_or_none(s.dictionary);
          d["joints"] = s.skeleton.names();
          d["fps"] = s.fps;
          d["clip_fills"] = s.card.clip_fills;
          d["name"] = text_or_none(s.card.name);
          d["data"] = text_or_none(s.card.data);
          d["licence"] = text_or_none(s.card.licence);
          d["held_out"] = text_or_none(s.card.held_out);
          out.append(std::move(d));
        }
        return out;
      },
      "The installed model sets with their cards (ban.models()).");
  m.def("read", &banpy::read_clip, py::arg("path"), py::arg("asf") = py::none(), py::arg("fps") = py::none(),
        py::arg("end_sites") = "named",
        "Reads any clip libban reads, by extension: .amc (with asf, else <subject>.asf nearby), .bvh, .csv, "
        ".c3d, .trc. fps: AMC's frame rate (default 120), or a CSV's when it has no '# fps=' line. end_sites "
        "(BVH): 'named' keeps the End Sites a naming convention names where their offset is not zero (the "
        "CMU BVH's tips, as joints '<parent>_end'), 'all' every End Site, 'none' none.");
  m.def("write", &banpy::write_clip, py::arg("motion"), py::arg("path"),
        "Writes by extension: .csv, .trc, .c3d (atomically: nothing is written on error).");
  m.def("recover", &banpy::recover, py::arg("motion"), py::arg("method") = "ensemble", py::arg("model") = py::none(),
        py::arg("max_gap") = py::none(), py::kw_only(), py::arg("joint_map") = std::map<std::string, std::string>{},
        py::arg("allow_unmatched_joints") = false, py::arg("blend_seconds") = py::none(), py::arg("up") = py::none(),
        py::arg("use_models") = true, py::arg("fill_unseen") = false,
        "Fills the gaps of `motion` with `method` (one of ban.methods; the default is the ensemble, as "
        "`ban recover`). max_gap: seconds; longer gaps stay missing and are reported as left open. up: the clip's "
        "up axis ('+z', 'y', ...; default: as the file states it, else +y for a known skeleton, else detected). "
        "use_models=False: no installed model (`ban recover --no-model`): ensemble and auto use their classical "
        "members only. fill_unseen=True (`--fill-unseen`) also fills joints the clip never observes where no "
        "model knows them (left missing by default, with why_open in their gap). "
        "The GIL is released while filling.");
}
