// SPDX-License-Identifier: MIT
// grainflow._core: the compiled half of `import grainflow`. Each function binds one library entry point, the
// one the CLI's subcommand calls; grainflow/__init__.py turns the columns it returns into DataFrames.
#include <pybind11/pybind11.h>

#include "bindings.hpp"
#include "grainflow/core/errors.hpp"
#include "grainflow/core/version.hpp"

namespace py = pybind11;

PYBIND11_MODULE(_core, m) {
  m.doc() = "grainflow's C++ stages (use the grainflow package, which wraps these in DataFrames)";
  // Bad input is the caller's to fix, as exit code 2 is for the CLI: ValueError with the CLI's message. An
  // interrupted long call (Ctrl-C) is a KeyboardInterrupt, as for any Python code.
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const grainflow::InputError& e) {
      PyErr_SetString(PyExc_ValueError, e.what());
    } catch (const grainflow::Interrupted&) {
      PyErr_SetNone(PyExc_KeyboardInterrupt);
    }
  });
  m.attr("__version__") = grainflow::kVersion;
  m.attr("source_revision") = grainflow::source_revision();
  grainflow::python::bind_tracking(m);
  grainflow::python::bind_kinematics(m);
  grainflow::python::bind_simulation(m);
}
