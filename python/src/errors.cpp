#include "errors.hpp"

#include <string>

#include "ban/error.hpp"

namespace py = pybind11;

namespace banpy {

namespace {

struct KindName {
  ban::ErrorKind kind;
  const char* name;
  const char* tag;  // .kind
};

constexpr KindName kKinds[] = {
    {ban::ErrorKind::Parse, "ParseError", "parse"},
    {ban::ErrorKind::Skeleton, "SkeletonError", "skeleton"},
    {ban::ErrorKind::Argument, "ArgumentError", "argument"},
    {ban::ErrorKind::Io, "IoError", "io"},
    {ban::ErrorKind::Checkpoint, "CheckpointError", "checkpoint"},
    {ban::ErrorKind::Limit, "LimitError", "limit"},
    {ban::ErrorKind::Data, "DataError", "data"},
    {ban::ErrorKind::Internal, "InternalError", "internal"},
};

const KindName& kind_name(ban::ErrorKind kind) {
  for (const KindName& k : kKinds)
    if (k.kind == kind) return k;
  return kKinds[7];  // Internal: an unknown kind is a libban bug
}

// Raises the Python class of `e` (looked up in ban._core) with its fields as attributes.
void raise(const ban::Error& e) {
  const KindName& k = kind_name(e.kind());
  py::object cls = py::module_::import("ban._core").attr(k.name);
  py::object exc = cls(e.what());
  exc.attr("kind") = k.tag;
  exc.attr("message") = e.message();
  exc.attr("file") = e.file().empty() ? py::none() : py::object(py::str(e.file()));
  exc.attr("line") = e.line() == 0 ? py::none() : py::object(py::int_(e.line()));
  PyErr_SetObject(cls.ptr(), exc.ptr());
}

void translate(std::exception_ptr p) {
  try {
    if (p) std::rethrow_exception(p);
  } catch (const ban::Error& e) {
    raise(e);
  }
}

// A new exception class ban.<name> deriving from `bases` (a tuple), documented.
py::object new_class(py::module_& module, const char* name, const py::tuple& bases, const char* doc) {
  const std::string qualified = std::string("ban.") + name;
  PyObject* cls = PyErr_NewExceptionWithDoc(qualified.c_str(), doc, bases.ptr(), nullptr);
  if (!cls) throw py::error_already_set();
  py::object out = py::reinterpret_steal<py::object>(cls);
  module.attr(name) = out;
  return out;
}

}  // namespace

void define_errors(py::module_& module) {
  py::object base = new_class(module, "Error", py::make_tuple(py::handle(PyExc_Exception)),
                              "Any error libban raises. Attributes: kind (str), message (without the file:line "
                              "prefix), file (str or None), line (1-based int or None).");
  const py::object value_error = py::reinterpret_borrow<py::object>(PyExc_ValueError);
  for (const KindName& k : kKinds) {
    // Bad arguments and unusable data are also ValueErrors, as Python code expects.
    const bool value = k.kind == ban::ErrorKind::Argument || k.kind == ban::ErrorKind::Data;
    new_class(module, k.name, value ? py::make_tuple(base, value_error) : py::make_tuple(base),
              "A ban.Error of this kind (see ban/error.hpp).");
  }
  py::register_exception_translator(&translate);
}

}  // namespace banpy
