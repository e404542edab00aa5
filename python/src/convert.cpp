// SPDX-License-Identifier: MIT
#include "convert.hpp"

#include <pythread.h>

#include <cmath>
#include <exception>
#include <limits>

#include "grainflow/core/errors.hpp"
#include "grainflow/core/numeric.hpp"
#include "grainflow/tracking/image_io.hpp"

namespace grainflow::python {

namespace {

extern "C" void on_sigint(int) { set_interrupt_requested(true); }

// A column as a contiguous array of T (numpy casts it, e.g. int → float, when it can do so safely).
template <class T>
std::vector<T> column(const py::dict& columns, const char* name, std::size_t rows, const std::string& what) {
  // ensure() gives an empty array (and no Python error) when the column cannot be converted.
  const auto a = py::array_t<T, py::array::c_style | py::array::forcecast>::ensure(columns[name]);
  if (!a || a.ndim() != 1) throw InputError(what + ": column '" + name + "' is not a numeric column");
  if (std::size_t(a.size()) != rows)
    throw InputError(what + ": column '" + name + "' has " + std::to_string(a.size()) + " rows, column 'x' has " +
                     std::to_string(rows));
  return std::vector<T>(a.data(), a.data() + a.size());
}

// A whole-number column held as floats (NaN-free), e.g. `particle` after a pandas merge.
std::vector<long long> id_column(const py::dict& columns, const char* name, std::size_t rows, const std::string& what) {
  const std::vector<double> v = column<double>(columns, name, rows, what);
  std::vector<long long> out(v.size());
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (!std::isfinite(v[i]) || v[i] != std::floor(v[i]) || std::abs(v[i]) > 1e15)
      throw InputError(what + ": column '" + name + "', row " + std::to_string(i) + ": " + std::to_string(v[i]) +
                       " is not a whole number");
    out[i] = static_cast<long long>(v[i]);
  }
  return out;
}
}  // namespace

std::filesystem::path to_path(const py::handle& path) {
  return std::filesystem::path(py::module_::import("os").attr("fsdecode")(path).cast<std::string>());
}

ConfigDocument config_document(const py::handle& config, const std::string& dict_name) {
  if (config.is_none()) return ConfigDocument(dict_name);
  if (py::isinstance<py::dict>(config)) {
    // indent: one key per line, so that the reader's line numbers point at a key. NaN and ±inf are written as
    // the words NaN/Infinity, which the reader rejects naming the key (as .nan in a file).
    py::object text;
    try {
      text = py::module_::import("json").attr("dumps")(config, py::arg("indent") = 1);
    } catch (py::error_already_set& e) {
      throw InputError(dict_name + ": the config holds a value that is not a number, string, bool, list or dict (" +
                       std::string(py::str(e.value())) + ")");
    }
    return ConfigDocument::from_string(text.cast<std::string>(), dict_name);
  }
  if (py::isinstance<py::str>(config) || py::hasattr(config, "__fspath__"))
    return ConfigDocument::load_file(to_path(config));
  throw InputError(dict_name + ": config must be None, a dict of blocks or the path of a YAML file, not a " +
                   std::string(py::str(py::type::handle_of(config).attr("__name__"))));
}

tracking::Image image_from_numpy(const py::handle& image, int bit_depth, const std::string& what) {
  py::array a = py::array::ensure(image);
  if (!a) throw InputError(what + ": the image must be a 2D numpy array (or convertible to one)");
  if (a.ndim() != 2)
    throw InputError(what + ": the image must be 2D (rows, columns), not " + std::to_string(a.ndim()) +
                     "D; convert colour images to grey first");
  tracking::GreyType type;
  if (py::isinstance<py::array_t<std::uint8_t>>(a)) {
    type = tracking::GreyType::u8;
  } else if (py::isinstance<py::array_t<std::uint16_t>>(a)) {
    type = tracking::GreyType::u16;
  } else if (a.dtype().kind() == 'f' || a.dtype().kind() == 'i' || a.dtype().kind() == 'u' || a.dtype().kind() == 'b') {
    type = tracking::GreyType::f32;
    a = py::array_t<float, py::array::c_style | py::array::forcecast>::ensure(a);
  } else {
    throw InputError(what + ": unsupported pixel type " + std::string(py::str(a.dtype())) +
                     "; pass uint8, uint16 or float intensities in [0, 1]");
  }
  // Rows must be contiguous within themselves; a C-contiguous copy only when they are not (a transposed view).
  if (a.strides(1) != a.itemsize()) {
    if (type == tracking::GreyType::u8)
      a = py::array_t<std::uint8_t, py::array::c_style>::ensure(a);
    else if (type == tracking::GreyType::u16)
      a = py::array_t<std::uint16_t, py::array::c_style>::ensure(a);
    else
      a = py::array_t<float, py::array::c_style>::ensure(a);
  }
  if (a.strides(0) < 0) throw InputError(what + ": rows in reverse order (a negative stride); pass a copy");
  return tracking::image_from_grey(a.data(), int(a.shape(1)), int(a.shape(0)), std::size_t(a.strides(0)), type, what,
                                   bit_depth);
}

py::dict track_columns_dict(TrackTable&& table) {
  table.check_consistent();
  py::dict out;
  out["frame"] = to_numpy(std::move(table.frame));
  out["particle"] = to_numpy(std::move(table.particle));
  for (const auto& [name, member] : track_double_columns()) out[name] = to_numpy(std::move(table.*member));
  py::dict attrs;
  attrs["pixel_size_mm"] = table.pixel_size_mm;
  attrs["fps"] = table.fps;
  attrs["punch_speed_mm_s"] = table.punch_speed_mm_s;
  attrs["config"] = table.config;
  out["attrs"] = attrs;
  return out;
}

TrackTable track_table_from_columns(const py::dict& columns, const std::string& what) {
  for (const char* required : {"frame", "x", "y"})
    if (!columns.contains(required))
      throw InputError(what + ": no column '" + required +
                       "'; tracks need columns frame, x, y (particle to be "
                       "linked)");
  TrackTable t;
  t.x = column<double>(columns, "x", py::len(columns["x"]), what);
  const std::size_t rows = t.x.size();
  t.frame = id_column(columns, "frame", rows, what);
  t.particle =
      columns.contains("particle") ? id_column(columns, "particle", rows, what) : std::vector<long long>(rows, -1);
  for (const auto& [name, member] : track_double_columns()) {
    if (std::string(name) == "x") continue;
    t.*member = columns.contains(name) ? column<double>(columns, name, rows, what) : std::vector<double>(rows, kNaN);
  }
  return t;
}

LongCall::LongCall() {
  // Only the main thread receives Python's SIGINT; elsewhere the call runs as any C function would.
  const auto main_ident = py::module_::import("threading").attr("main_thread")().attr("ident").cast<unsigned long>();
  if (PyThread_get_thread_ident() == main_ident) {
    set_interrupt_requested(false);
    struct sigaction ours {};
    ours.sa_handler = on_sigint;
    sigemptyset(&ours.sa_mask);
    handler_installed_ = sigaction(SIGINT, &ours, &previous_) == 0;
  }
  release_.emplace();
}

LongCall::~LongCall() {
  release_.reset();  // the GIL back first: Python's handler must not run before it is reinstalled
  if (!handler_installed_) return;
  sigaction(SIGINT, &previous_, nullptr);
  // Ctrl-C after the library's last poll: hand it to Python, which raises KeyboardInterrupt at its next check.
  if (interrupt_requested() && std::uncaught_exceptions() == 0) PyErr_SetInterrupt();
  set_interrupt_requested(false);
}

}  // namespace grainflow::python
