// SPDX-License-Identifier: MIT
#include "grainflow/core/config.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <set>
#include <sstream>
#include <type_traits>

#include "grainflow/core/errors.hpp"

namespace grainflow {

struct ConfigDocument::Impl {
  std::string source;
  YAML::Node root;
  // Shared with blocks: the values actually used, keyed by block path.
  std::shared_ptr<YAML::Node> effective = std::make_shared<YAML::Node>(YAML::NodeType::Map);
};

struct ConfigBlock::Impl {
  std::string source;
  std::string path;  // "tracking" or "scenario.box"
  YAML::Node node;   // may be undefined/null: all defaults
  YAML::Node effective;
  std::set<std::string> asked;
  // Ranges of the keys read with one, checked by finish(): after the readers' own checks, whose advice is more
  // specific ("must be > 0 (paper: 0.06)"), so that the range catches what they let through (1e300).
  struct Range {
    std::string key;
    std::vector<double> values;
    double lo, hi;
  };
  std::vector<Range> ranges;
};

namespace {

std::string line_of(const YAML::Node& node) {
  if (!node.IsDefined() || node.Mark().line < 0) return "";
  return ":" + std::to_string(node.Mark().line + 1);
}

// Shortest text that reads back to the same double, so the stored config says 0.06, not 0.059999999999999998.
std::string shortest(double v) {
  char buf[32];
  auto res = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, res.ptr);
}

std::string join(const std::vector<std::string>& items) {
  std::string out;
  for (size_t i = 0; i < items.size(); ++i) out += (i ? ", " : "") + items[i];
  return out;
}

std::string range_text(double lo, double hi) { return "[" + shortest(lo) + ", " + shortest(hi) + "]"; }

/// Every mapping key is a plain scalar and appears once (yaml-cpp keeps the first of duplicates silently).
void check_keys(const YAML::Node& node, const std::string& source, int depth = 0) {
  if (depth > 32) throw ConfigError(source + line_of(node) + ": nested more than 32 levels deep");
  if (node.IsMap()) {
    std::set<std::string> seen;
    for (const auto& kv : node) {
      if (!kv.first.IsScalar())
        throw ConfigError(source + line_of(kv.first) + ": a key must be a plain name, not a " +
                          (kv.first.IsMap()        ? "mapping"
                           : kv.first.IsSequence() ? "list"
                                                   : "null"));
      const std::string key = kv.first.Scalar();
      if (!seen.insert(key).second)
        throw ConfigError(source + line_of(kv.first) + ": '" + key +
                          "' is given twice; keep one (the values "
                          "would not be merged)");
      check_keys(kv.second, source, depth + 1);
    }
  } else if (node.IsSequence()) {
    for (const auto& item : node) check_keys(item, source, depth + 1);
  }
}

}  // namespace

ConfigDocument::ConfigDocument(std::string source_name) : impl_(std::make_unique<Impl>()) {
  impl_->source = std::move(source_name);
  impl_->root = YAML::Node(YAML::NodeType::Map);
}
ConfigDocument::ConfigDocument(ConfigDocument&&) noexcept = default;
ConfigDocument& ConfigDocument::operator=(ConfigDocument&&) noexcept = default;
ConfigDocument::~ConfigDocument() = default;

ConfigDocument ConfigDocument::from_string(const std::string& text, const std::string& source_name) {
  ConfigDocument doc(source_name);
  if (text.size() > kMaxBytes)
    throw ConfigError(source_name + ": " + std::to_string(text.size()) + " bytes is larger than a config can be (" +
                      std::to_string(kMaxBytes) + "); a config holds a few blocks of keys, check the file");
  try {
    YAML::Node root = YAML::Load(text);
    if (root.IsNull() || !root.IsDefined()) root = YAML::Node(YAML::NodeType::Map);
    if (!root.IsMap())
      throw ConfigError(source_name + line_of(root) + ": the top level must be a mapping of blocks (e.g. 'tracking:')");
    check_keys(root, source_name);
    doc.impl_->root = root;
  } catch (const YAML::Exception& e) {
    throw ConfigError(source_name + ":" + std::to_string(e.mark.line + 1) + ": YAML syntax error: " + e.msg);
  }
  return doc;
}

ConfigDocument ConfigDocument::load_file(const std::filesystem::path& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec))
    throw ConfigError("config file '" + path.string() + "' is a directory; give a YAML file with -c/--config");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ConfigError("cannot read config file '" + path.string() + "'; check the path given with -c/--config");
  // Read at most one byte past the cap, whatever the file's size (it may be a pipe).
  std::string text(kMaxBytes + 1, '\0');
  in.read(text.data(), static_cast<std::streamsize>(text.size()));
  text.resize(static_cast<std::size_t>(in.gcount()));
  if (text.size() > kMaxBytes)
    throw ConfigError("config file '" + path.string() + "' is larger than " + std::to_string(kMaxBytes) +
                      " bytes; a config holds a few blocks of keys, check that this is the right file");
  return from_string(text, path.string());
}

void ConfigDocument::allow_blocks(std::initializer_list<const char*> valid_blocks) const {
  allow_blocks(std::vector<std::string>(valid_blocks.begin(), valid_blocks.end()));
}

void ConfigDocument::allow_blocks(const std::vector<std::string>& valid) const {
  for (const auto& kv : impl_->root) {
    const auto key = kv.first.as<std::string>();
    if (std::find(valid.begin(), valid.end(), key) == valid.end())
      throw ConfigError(impl_->source + line_of(kv.first) + ": unknown block '" + key +
                        "'; valid blocks: " + join(valid));
  }
}

bool ConfigDocument::has_block(const std::string& name) const { return bool(impl_->root[name]); }

ConfigBlock ConfigDocument::block(const std::string& name) const {
  auto b = std::make_unique<ConfigBlock::Impl>();
  b->source = impl_->source;
  b->path = name;
  YAML::Node node = impl_->root[name];
  if (node && !node.IsNull() && !node.IsMap())
    throw ConfigError(impl_->source + line_of(node) + ": '" + name + "' must be a mapping of keys");
  b->node = node;
  YAML::Node eff = (*impl_->effective)[name];
  if (!eff.IsMap()) {
    (*impl_->effective)[name] = YAML::Node(YAML::NodeType::Map);
    eff = (*impl_->effective)[name];
  }
  b->effective = eff;
  return ConfigBlock(std::move(b));
}

std::string ConfigDocument::effective_yaml() const {
  YAML::Emitter out;
  out << *impl_->effective;
  return std::string(out.c_str()) + "\n";
}

const std::string& ConfigDocument::source_name() const { return impl_->source; }

ConfigBlock::ConfigBlock(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
ConfigBlock::~ConfigBlock() = default;
ConfigBlock::ConfigBlock(ConfigBlock&&) noexcept = default;

std::string ConfigBlock::where(const char* key) const {
  YAML::Node n = impl_->node && impl_->node.IsMap() ? impl_->node[key] : YAML::Node();
  std::string line = n ? line_of(n) : line_of(impl_->node);
  return impl_->source + line + ": " + impl_->path + "." + key;
}

void ConfigBlock::fail(const char* key, const std::string& why) const { throw ConfigError(where(key) + ": " + why); }

namespace {
template <class T>
bool read_scalar(ConfigBlock::Impl& b, const char* key, T& value, const char* type_name, const ConfigBlock& self) {
  b.asked.insert(key);
  if (b.node && b.node.IsMap() && b.node[key]) {
    YAML::Node n = b.node[key];
    if (!n.IsScalar())
      self.fail(key, std::string("expected ") + type_name + ", got a " + (n.IsMap() ? "mapping" : "list"));
    try {
      value = n.as<T>();
    } catch (const YAML::Exception&) {
      self.fail(key, std::string("expected ") + type_name + ", got '" + n.Scalar() + "'");
    }
    if constexpr (std::is_same_v<T, double>)
      if (!std::isfinite(value)) self.fail(key, "must be a finite number, got '" + n.Scalar() + "'");
  }
  if constexpr (std::is_same_v<T, double>)
    b.effective[key] = shortest(value);
  else
    b.effective[key] = value;
  return true;
}
}  // namespace

ConfigBlock& ConfigBlock::get(const char* key, double& value, double lo, double hi) {
  get(key, value);
  impl_->ranges.push_back({key, {value}, lo, hi});
  return *this;
}
ConfigBlock& ConfigBlock::get(const char* key, int& value, double lo, double hi) {
  get(key, value);
  impl_->ranges.push_back({key, {double(value)}, lo, hi});
  return *this;
}
ConfigBlock& ConfigBlock::get(const char* key, long& value, double lo, double hi) {
  get(key, value);
  impl_->ranges.push_back({key, {double(value)}, lo, hi});
  return *this;
}
ConfigBlock& ConfigBlock::get(const char* key, std::vector<double>& value, double lo, double hi) {
  get(key, value);
  impl_->ranges.push_back({key, value, lo, hi});
  return *this;
}
ConfigBlock& ConfigBlock::get(const char* key, double& value) {
  read_scalar(*impl_, key, value, "a number", *this);
  return *this;
}
ConfigBlock& ConfigBlock::get(const char* key, int& value) {
  read_scalar(*impl_, key, value, "an integer", *this);
  return *this;
}
ConfigBlock& ConfigBlock::get(const char* key, long& value) {
  read_scalar(*impl_, key, value, "an integer", *this);
  return *this;
}
ConfigBlock& ConfigBlock::get(const char* key, bool& value) {
  read_scalar(*impl_, key, value, "true or false", *this);
  return *this;
}
ConfigBlock& ConfigBlock::get(const char* key, std::string& value) {
  read_scalar(*impl_, key, value, "a string", *this);
  return *this;
}
ConfigBlock& ConfigBlock::get(const char* key, std::vector<double>& value) {
  impl_->asked.insert(key);
  if (impl_->node && impl_->node.IsMap() && impl_->node[key]) {
    YAML::Node n = impl_->node[key];
    if (!n.IsSequence()) fail(key, "expected a list of numbers like [1, 2, 3]");
    if (n.size() > 64) fail(key, "expected a short list of numbers like [1, 2, 3], got " + std::to_string(n.size()));
    try {
      value = n.as<std::vector<double>>();
    } catch (const YAML::Exception&) {
      fail(key, "expected a list of numbers like [1, 2, 3]");
    }
    for (double v : value)
      if (!std::isfinite(v)) fail(key, "must hold finite numbers");
  }
  YAML::Node list(YAML::NodeType::Sequence);
  for (double v : value) list.push_back(shortest(v));
  list.SetStyle(YAML::EmitterStyle::Flow);
  impl_->effective[key] = list;
  return *this;
}

ConfigBlock& ConfigBlock::get_choice(const char* key, std::string& value, std::initializer_list<const char*> choices) {
  const std::vector<const char*> valid(choices.begin(), choices.end());
  const auto is_default = [&](const char* c) { return value == c; };
  const auto def = std::find_if(valid.begin(), valid.end(), is_default);
  if (def == valid.end()) throw std::logic_error(where(key) + ": the default '" + value + "' is not a choice");
  value = valid[choice_index(key, valid, static_cast<std::size_t>(def - valid.begin()))];
  return *this;
}

std::size_t ConfigBlock::choice_index(const char* key, const std::vector<const char*>& choices,
                                      std::size_t default_index) {
  std::string value = choices.at(default_index);
  get(key, value);
  for (std::size_t i = 0; i < choices.size(); ++i)
    if (value == choices[i]) return i;
  fail(key, "'" + value + "' is not one of: " + join(std::vector<std::string>(choices.begin(), choices.end())));
}

ConfigBlock ConfigBlock::sub(const char* key) {
  impl_->asked.insert(key);
  auto b = std::make_unique<Impl>();
  b->source = impl_->source;
  b->path = impl_->path + "." + key;
  YAML::Node n = impl_->node && impl_->node.IsMap() ? impl_->node[key] : YAML::Node();
  if (n && !n.IsNull() && !n.IsMap()) fail(key, "expected a mapping of keys");
  b->node = n;
  if (!impl_->effective[key].IsMap()) impl_->effective[key] = YAML::Node(YAML::NodeType::Map);
  b->effective = impl_->effective[key];
  return ConfigBlock(std::move(b));
}

void ConfigBlock::finish() {
  for (const auto& r : impl_->ranges)
    for (double v : r.values)
      if (!(v >= r.lo && v <= r.hi))
        fail(r.key.c_str(), shortest(v) + " is outside its range " + range_text(r.lo, r.hi));
  impl_->ranges.clear();
  if (!impl_->node || !impl_->node.IsMap()) return;
  std::vector<std::string> valid(impl_->asked.begin(), impl_->asked.end());
  for (const auto& kv : impl_->node) {
    const auto key = kv.first.as<std::string>();
    if (!impl_->asked.count(key))
      throw ConfigError(impl_->source + line_of(kv.first) + ": unknown key '" + impl_->path + "." + key +
                        "'; valid keys in '" + impl_->path + "': " + join(valid));
  }
}

}  // namespace grainflow

// ---- shared blocks -------------------------------------------------------------------------------------
#include "grainflow/core/params.hpp"

namespace grainflow {

const std::vector<std::string>& pipeline_config_blocks() {
  static const std::vector<std::string> blocks = {"camera",   "punch",     "input",  "tracking", "linking",
                                                  "velocity", "gradients", "strain", "geometry", "stagnation",
                                                  "vortices", "layers",    "grid",   "slab3d",   "foreign"};
  return blocks;
}

CameraParams read_camera(const ConfigDocument& doc) {
  CameraParams p;
  auto b = doc.block("camera");
  b.get("pixel_size_mm", p.pixel_size_mm, 1e-6, 1e3).get("fps", p.fps, 1e-6, 1e7);
  if (!(p.pixel_size_mm > 0)) b.fail("pixel_size_mm", "must be > 0 (mm per pixel, paper: 0.06)");
  if (!(p.fps > 0)) b.fail("fps", "must be > 0 (frames per second)");
  b.finish();
  return p;
}

void read_camera_spec(const ConfigDocument& doc, CameraSpec& c, CameraRate rate) {
  auto b = doc.block("camera");
  b.get("pixel_size_mm", c.pixel_size_mm, 1e-6, 1000)
      .get("fps", c.fps, rate == CameraRate::file_rate_allowed ? 0.0 : 1e-6, 1e7)
      .get("field_of_view_mm", c.field_of_view_mm, 1e-3, 1e5)
      .get("center_mm", c.center_mm, -1e5, 1e5)
      .get_enum("frame", c.frame, {{"lab", CameraFrame::lab}, {"punch", CameraFrame::punch}})
      .get_enum("view", c.view, {{"glass", CameraView::glass}, {"slab", CameraView::slab}})
      .get("slab_center_mm", c.slab_center_mm, -1e5, 1e5)
      .get("slab_thickness_mm", c.slab_thickness_mm, 1e-3, 1e5);
  const auto positive = [&b](const char* key, double v, const char* what) {
    if (!(v > 0) || !std::isfinite(v)) b.fail(key, std::string("must be > 0 (") + what + ")");
  };
  positive("pixel_size_mm", c.pixel_size_mm, "mm per pixel, paper: 0.06");
  if (rate == CameraRate::recording_only)
    positive("fps", c.fps, "frames per second");
  else if (!(c.fps >= 0) || !std::isfinite(c.fps))
    b.fail("fps", "must be >= 0 (frames per second; 0 = one image per sim.h5 frame)");
  if (c.field_of_view_mm.size() != 2 || !(c.field_of_view_mm[0] > 0) || !(c.field_of_view_mm[1] > 0))
    b.fail("field_of_view_mm", "expected [width, height] in mm, both > 0 (paper: [120, 50])");
  if (c.center_mm.size() != 2) b.fail("center_mm", "expected [x, y] in mm");
  positive("slab_thickness_mm", c.slab_thickness_mm, "mm");
  b.finish();
}

PunchParams read_punch(const ConfigDocument& doc) {
  PunchParams p;
  auto b = doc.block("punch");
  b.get("speed_mm_s", p.speed_mm_s, 0, 1e4)
      .get("width_mm", p.width_mm, 1e-3, 1e5)
      .get_enum("align", p.align,
                {{"none", PunchAlign::none}, {"shift", PunchAlign::shift}, {"template", PunchAlign::template_match}});
  if (!(p.speed_mm_s >= 0)) b.fail("speed_mm_s", "must be >= 0 (mm/s)");
  if (!(p.width_mm > 0)) b.fail("width_mm", "must be > 0 (mm)");
  b.finish();
  return p;
}

}  // namespace grainflow
