// SPDX-License-Identifier: MIT
#pragma once
// What the bindings share: C++ columns handed to numpy without a copy, configs from dicts or files, numpy
// images, and the scope of a long call (the GIL released, Ctrl-C turned into KeyboardInterrupt).
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>  // lists of strings (notes, warnings, names)

#include <csignal>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "grainflow/core/config.hpp"
#include "grainflow/core/tracks.hpp"
#include "grainflow/tracking/image.hpp"

namespace grainflow::python {

namespace py = pybind11;

/// `values` as a numpy array that owns them: the vector's buffer is moved, not copied, and freed with the array.
/// `shape` (row-major) defaults to one dimension of values.size().
template <class T>
py::array_t<T> to_numpy(std::vector<T>&& values, std::vector<py::ssize_t> shape = {}) {
  if (shape.empty()) shape = {py::ssize_t(values.size())};
  auto owned = std::make_unique<std::vector<T>>(std::move(values));
  T* data = owned->data();
  py::capsule owner(owned.get(), [](void* p) { delete static_cast<std::vector<T>*>(p); });
  owned.release();  // the capsule owns it now
  return py::array_t<T>(shape, data, owner);
}

/// The same for a vector of another element type (uint32 flags, bool as uint8): one copy, cast per element.
template <class T, class U>
py::array_t<T> to_numpy_as(const std::vector<U>& values) {
  return to_numpy(std::vector<T>(values.begin(), values.end()));
}

/// The config a Python call passes: None (every key at its default), a path (str or os.PathLike) to a YAML file,
/// or a dict of blocks ({"tracking": {"diameter_px": 9}}). A dict is written as JSON text, which is YAML, and
/// read by the same reader as a file, so keys, types and ranges are checked by the same code with the same
/// messages (the source is named `dict_name`, lines count in the JSON).
ConfigDocument config_document(const py::handle& config, const std::string& dict_name);

/// A path argument (str, bytes or os.PathLike) as a filesystem path.
std::filesystem::path to_path(const py::handle& path);

/// A 2D numpy array as a pipeline image, converted as a file's pixels are (tracking::image_from_grey): uint8
/// / 255, uint16 / (2^bit_depth − 1), float32 as they are; other float types are cast to float32 first.
tracking::Image image_from_numpy(const py::handle& image, int bit_depth, const std::string& what);

/// The columns of a track table (name → numpy array), the buffers moved out of `table`; the attributes
/// (pixel_size_mm, fps, punch_speed_mm_s, config) go into the dict under "attrs".
py::dict track_columns_dict(TrackTable&& table);
/// A TrackTable from a dict of columns (frame, x, y required; particle, u, v and the detection columns
/// optional: −1 / NaN) and its attributes. Throws InputError naming a missing column or a length mismatch.
TrackTable track_table_from_columns(const py::dict& columns, const std::string& what);

/// One long call into the libraries: releases the GIL, and while it runs on the main thread, SIGINT sets the
/// libraries' interrupt flag (which their loops poll) instead of Python's, whose handler could not run until the
/// call returned. Restores Python's handler and clears the flag at the end; the libraries' Interrupted becomes
/// KeyboardInterrupt (module.cpp).
class LongCall {
 public:
  LongCall();
  ~LongCall();
  LongCall(const LongCall&) = delete;
  LongCall& operator=(const LongCall&) = delete;

 private:
  bool handler_installed_ = false;
  struct sigaction previous_ {};
  std::optional<py::gil_scoped_release> release_;  // released after the handler is installed, taken back first
};

}  // namespace grainflow::python
