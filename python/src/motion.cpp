#include "motion.hpp"

#include <pybind11/stl.h>

#include <cmath>
#include <string>

#include "ban/error.hpp"

namespace py = pybind11;

namespace banpy {

namespace {

std::string type_name(const py::handle& h) { return py::str(py::type::handle_of(h).attr("__name__")); }

py::array as_float64(const py::object& positions) {
  py::array a = py::module_::import("numpy").attr("asarray")(positions);
  if (!a.dtype().is(py::dtype::of<double>())) {
    throw ban::ArgumentError("positions must be a float64 array (NaN where missing), got dtype " +
                             std::string(py::str(a.dtype())) + "; convert with .astype(numpy.float64)");
  }
  if (a.ndim() != 3 || a.shape(2) != 3) {
    std::string shape;
    for (py::ssize_t d = 0; d < a.ndim(); ++d) shape += (d ? ", " : "") + std::to_string(a.shape(d));
    throw ban::ArgumentError("positions must have shape [frames, joints, 3], got [" + shape + "]");
  }
  return a;
}

std::vector<std::string> names_of(const py::object& joints) {
  if (py::isinstance<py::str>(joints) || !py::isinstance<py::sequence>(joints)) {
    throw ban::ArgumentError("joints must be a sequence of names, got " + type_name(joints));
  }
  std::vector<std::string> names;
  for (const py::handle& n : joints) {
    if (!py::isinstance<py::str>(n)) throw ban::ArgumentError("joint names must be str, got " + type_name(n));
    names.push_back(n.cast<std::string>());
  }
  return names;
}

std::vector<int> parents_of(const py::object& parents, std::size_t joints) {
  if (parents.is_none()) return std::vector<int>(joints, -1);
  if (!py::isinstance<py::sequence>(parents)) throw ban::ArgumentError("parents must be None or a sequence of ints");
  std::vector<int> out;
  for (const py::handle& p : parents) {
    if (!py::isinstance<py::int_>(p)) throw ban::ArgumentError("parent indices must be int, got " + type_name(p));
    out.push_back(p.cast<int>());
  }
  if (out.size() != joints) {
    throw ban::ArgumentError(std::to_string(out.size()) + " parents for " + std::to_string(joints) + " joints");
  }
  return out;
}

double fps_of(const py::object& fps) {
  double v = 0.0;
  try {
    v = py::float_(fps).cast<double>();
  } catch (const py::error_already_set&) {
    throw ban::ArgumentError("fps must be a number, got " + type_name(fps));
  }
  if (!(v > 0.0) || !std::isfinite(v))
    throw ban::ArgumentError("fps must be positive and finite, got " + std::to_string(v));
  return v;
}

}  // namespace

ban::Motion make_motion(const py::object& positions, const py::object& joints, const py::object& fps,
                        const std::string& units, const py::object& parents, long long first_frame,
                        double file_unit_metres, const std::vector<std::string>& quantities) {
  const py::array raw = as_float64(positions);
  const std::vector<std::string> names = names_of(joints);
  const auto frames = static_cast<std::size_t>(raw.shape(0));
  if (static_cast<std::size_t>(raw.shape(1)) != names.size()) {
    throw ban::ArgumentError("positions have " + std::to_string(raw.shape(1)) + " joints but " +
                             std::to_string(names.size()) + " joint names were given");
  }
  ban::Motion m;
  m.skeleton = ban::Skeleton(names, parents_of(parents, names.size()));
  m.fps = fps_of(fps);
  m.unit = ban::parse_unit(units);
  if (!(file_unit_metres >= 0.0) || !std::isfinite(file_unit_metres)) {
    throw ban::ArgumentError("file_unit_metres must be a non-negative number");
  }
  m.file_unit_metres = m.unit == ban::Unit::File ? file_unit_metres : 0.0;
  m.first_frame = first_frame;
  m.source = "<array>";
  for (const std::string& q : quantities)
    if (!m.skeleton.find(q)) throw ban::ArgumentError("quantities: '" + q + "' is not one of the joints");
  m.quantities = quantities;
  const auto c = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(raw);
  const double* data = c.data();
  m.positions.assign(data, data + frames * names.size() * 3);
  m.observed.assign(frames * names.size(), 1);
  for (std::size_t i = 0; i < m.observed.size(); ++i) {
    const double* p = &m.positions[i * 3];
    const int nans = std::isnan(p[0]) + std::isnan(p[1]) + std::isnan(p[2]);
    const std::string where = "frame " + std::to_string(i / names.size()) + ", joint '" + names[i % names.size()] + "'";
    if (nans == 3) {
      m.observed[i] = 0;
    } else if (nans > 0) {
      throw ban::DataError(where + " has " + std::to_string(nans) +
                           " NaN coordinates: a missing sample is NaN in all three");
    } else if (!std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2])) {
      throw ban::DataError(where + " has an infinite coordinate");
    }
  }
  m.validate();
  return m;
}

py::array positions_view(const ban::Motion& motion, const py::handle& owner) {
  const auto J = static_cast<py::ssize_t>(motion.joints());
  py::array a(py::dtype::of<double>(), {static_cast<py::ssize_t>(motion.frames()), J, py::ssize_t{3}},
              {J * 3 * static_cast<py::ssize_t>(sizeof(double)), 3 * static_cast<py::ssize_t>(sizeof(double)),
               static_cast<py::ssize_t>(sizeof(double))},
              motion.positions.data(), owner);
  py::detail::array_proxy(a.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
  return a;
}

py::array observed_view(const ban::Motion& motion, const py::handle& owner) {
  // numpy.bool_ is one byte holding 0 or 1, which is what the mask stores.
  const auto J = static_cast<py::ssize_t>(motion.joints());
  py::array a(py::dtype("bool"), {static_cast<py::ssize_t>(motion.frames()), J}, {J, py::ssize_t{1}},
              motion.observed.data(), owner);
  py::detail::array_proxy(a.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
  return a;
}

py::array bool_array(const std::vector<std::uint8_t>& mask, std::size_t frames, std::size_t joints) {
  py::array a(py::dtype("bool"), {static_cast<py::ssize_t>(frames), static_cast<py::ssize_t>(joints)});
  std::copy(mask.begin(), mask.end(), static_cast<std::uint8_t*>(a.mutable_data()));
  py::detail::array_proxy(a.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
  return a;
}

void define_motion(py::module_& module) {
  py::class_<ban::Motion>(module, "Motion",
                          "A motion clip: joint positions [frames, joints, 3] (float64, NaN where missing), joint "
                          "names, frame rate and units. Immutable: positions and observed are read-only views.")
      .def(py::init([](const py::object& positions, const py::object& joints, const py::object& fps,
                       const std::string& units, const py::object& parents, long long first_frame,
                       double file_unit_metres, const std::vector<std::string>& quantities) {
             return make_motion(positions, joints, fps, units, parents, first_frame, file_unit_metres, quantities);
           }),
           py::arg("positions"), py::arg("joints"), py::arg("fps"), py::arg("units") = "cm",
           py::arg("parents") = py::none(), py::arg("first_frame") = 0, py::arg("file_unit_metres") = 0.0,
           py::arg("quantities") = std::vector<std::string>{},
           "positions: float64 [frames, joints, 3], NaN (all three coordinates) where a sample is missing; "
           "joints: names; fps > 0; units: mm, cm, m, in or file; parents: None or one index per joint "
           "(-1 = root, parents first), giving the bones; first_frame: the number of frame 0 in files "
           "written from it; quantities: names of joints that hold other quantities than positions (a C3D's "
           "angles, forces, moments, powers): never filled and never used to fill.")
      .def_property_readonly(
          "positions", [](const py::object& self) { return positions_view(self.cast<const ban::Motion&>(), self); },
          "float64 [frames, joints, 3], NaN where missing (a read-only view: no copy)")
      .def_property_readonly(
          "observed", [](const py::object& self) { return observed_view(self.cast<const ban::Motion&>(), self); },
          "bool [frames, joints], True where the sample is observed (a read-only view)")
      .def_property_readonly("joints", [](const ban::Motion& m) { return m.skeleton.names(); })
      .def_property_readonly("parents", [](const ban::Motion& m) { return m.skeleton.parents(); })
      .def_property_readonly("fps", [](const ban::Motion& m) { return m.fps; })
      .def_property_readonly("units", [](const ban::Motion& m) { return std::string(ban::to_string(m.unit)); })
      .def_property_readonly(
          "up", [](const ban::Motion& m) { return std::string(ban::to_string(m.up)); },
          "the up axis the file states ('+z', '+y', ...), or 'unknown'")
      .def_property_readonly(
          "file_unit_metres", [](const ban::Motion& m) { return m.file_unit_metres; },
          "metres per file unit when units == 'file' and the size is known, else 0")
      .def_property_readonly("frames", &ban::Motion::frames)
      .def_property_readonly("first_frame", [](const ban::Motion& m) { return m.first_frame; })
      .def_property_readonly("source", [](const ban::Motion& m) { return m.source; })
      .def_property_readonly(
          "quantities", [](const ban::Motion& m) { return m.quantities; },
          "joints that hold other quantities than positions (a C3D's POINT:ANGLES, FORCES, MOMENTS, POWERS): "
          "ban.recover leaves them as they are")
      .def_property_readonly(
          "missing", [](const ban::Motion& m) { return m.observed.size() - m.observed_count(); },
          "the number of missing (frame, joint) samples")
      .def(
          "to_units",
          [](const ban::Motion& m, const std::string& units) { return ban::convert_units(m, ban::parse_unit(units)); },
          py::arg("units"), "A copy in other units (ArgumentError for 'file' clips of unknown size).")
      .def("__len__", &ban::Motion::frames)
      .def("__copy__", [](const ban::Motion& m) { return ban::Motion(m); })
      .def("__deepcopy__", [](const ban::Motion& m, const py::object&) { return ban::Motion(m); })
      .def("__repr__", [](const ban::Motion& m) {
        return "<ban.Motion " + std::to_string(m.frames()) + " frames x " + std::to_string(m.joints()) + " joints at " +
               std::string(py::str(py::float_(m.fps))) + " fps, " + ban::to_string(m.unit) + ", " +
               std::to_string(m.observed.size() - m.observed_count()) + " missing>";
      });
}

}  // namespace banpy
