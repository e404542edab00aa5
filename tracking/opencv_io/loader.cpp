// SPDX-License-Identifier: MIT
#include <dlfcn.h>

#include <filesystem>
#include <stdexcept>

#include "opencv_io.hpp"

namespace grainflow::opencv_io {

namespace {
constexpr const char* module_name = "libgrainflow_opencv_io.so";

// Beside the running program (build/bin, or an installation's bin), beside the shared object this loader is
// linked into (the Python module: the program is then python3), then where the build put it, then the loader's
// search path (LD_LIBRARY_PATH, an installation's lib).
std::vector<std::string> candidates() {
  std::vector<std::string> out;
  std::error_code ec;
  const auto exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (!ec) out.push_back((exe.parent_path() / module_name).string());
  Dl_info self{};
  if (dladdr(reinterpret_cast<const void*>(&candidates), &self) != 0 && self.dli_fname) {
    const auto here = std::filesystem::path(self.dli_fname).parent_path() / module_name;
    if (out.empty() || here.string() != out.front()) out.push_back(here.string());
  }
  out.push_back(GRAINFLOW_OPENCV_IO_BUILT);
  out.push_back(module_name);
  return out;
}

const Table* load() {
  std::string tried;
  for (const auto& path : candidates()) {
    void* handle = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (!handle) {
      const char* why = dlerror();
      tried += "\n  " + path + ": " + (why ? why : "not found");
      continue;
    }
    using Entry = const Table* (*)();
    if (auto entry = reinterpret_cast<Entry>(dlsym(handle, "grainflow_opencv_io_table"))) return entry();
    tried += "\n  " + path + ": no grainflow_opencv_io_table in it";
    dlclose(handle);
  }
  throw std::runtime_error(std::string("cannot load ") + module_name +
                           " (OpenCV's image codecs and video back-ends, needed for this file); rebuild or "
                           "reinstall grainflow. Tried:" +
                           tried);
}
}  // namespace

const Table& table() {
  static const Table* const t = load();  // a failed load throws, and the next call tries again
  return *t;
}

Video::Video(const std::string& path) : handle_(table().video_open(path)) {}
bool Video::grab() { return table().video_grab(handle_.get()); }
bool Video::read(cv::Mat& out) { return table().video_read(handle_.get(), out); }
double Video::frame_count() { return table().video_frame_count(handle_.get()); }
void Video::Close::operator()(void* v) const { table().video_close(v); }

}  // namespace grainflow::opencv_io
