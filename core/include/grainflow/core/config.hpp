// SPDX-License-Identifier: MIT
#pragma once
#include <cstddef>
#include <filesystem>
#include <initializer_list>
#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace grainflow {

class ConfigBlock;

/// A parsed YAML config (or scenario) file. Each stage reads its blocks into its own parameter structs through
/// `block()`; every `get` records the value actually used (given or default), so `effective_yaml()` returns the
/// complete configuration a run used, for storing with its output.
///
/// Errors are `ConfigError`s naming the file and line: unknown blocks and keys list the valid ones, wrong types
/// say the expected type.
class ConfigDocument {
 public:
  /// An empty document: every block takes its defaults. `source_name` is used in messages.
  explicit ConfigDocument(std::string source_name = "<defaults>");
  /// Largest config or scenario file read (they are a few kB; a larger one is refused with a message).
  static constexpr std::size_t kMaxBytes = 1u << 20;
  /// Parse a YAML file; throws ConfigError (file missing, a directory, larger than kMaxBytes, syntax error with
  /// its line, a key that is not a plain name, a key given twice).
  static ConfigDocument load_file(const std::filesystem::path& path);
  /// Parse YAML text; `source_name` stands for the file in messages.
  static ConfigDocument from_string(const std::string& text, const std::string& source_name);

  ConfigDocument(ConfigDocument&&) noexcept;
  ConfigDocument& operator=(ConfigDocument&&) noexcept;
  ~ConfigDocument();

  /// Reject top-level keys not in `valid_blocks` (call once per command with the blocks it understands).
  void allow_blocks(std::initializer_list<const char*> valid_blocks) const;
  void allow_blocks(const std::vector<std::string>& valid_blocks) const;
  bool has_block(const std::string& name) const;
  /// The block `name`; an absent block reads as empty, so every key takes its default.
  ConfigBlock block(const std::string& name) const;
  /// The configuration actually used, as YAML: every key that was read, with its value or default.
  std::string effective_yaml() const;
  const std::string& source_name() const;

 private:
  friend class ConfigBlock;
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Reads one block. Call `get` for every key the block defines, then `finish()`, which rejects keys that no
/// `get` asked for and lists the valid ones.
class ConfigBlock {
 public:
  ~ConfigBlock();
  ConfigBlock(ConfigBlock&&) noexcept;

  /// If `key` is present, parse it into `value` (type-checked); otherwise keep `value` (the default).
  /// Numbers must be finite (.inf, .nan are errors) and, for the overloads with `lo, hi`, in [lo, hi]
  /// (checked by finish(), after the reader's own, more specific checks): the message names key and range.
  ConfigBlock& get(const char* key, double& value, double lo, double hi);
  ConfigBlock& get(const char* key, int& value, double lo, double hi);
  ConfigBlock& get(const char* key, long& value, double lo, double hi);
  ConfigBlock& get(const char* key, std::vector<double>& value, double lo, double hi);
  ConfigBlock& get(const char* key, double& value);
  ConfigBlock& get(const char* key, int& value);
  ConfigBlock& get(const char* key, long& value);
  ConfigBlock& get(const char* key, bool& value);
  ConfigBlock& get(const char* key, std::string& value);
  ConfigBlock& get(const char* key, std::vector<double>& value);
  /// A string that must be one of `choices`.
  ConfigBlock& get_choice(const char* key, std::string& value, std::initializer_list<const char*> choices);
  /// A choice parsed once into an enum: `names` pairs each accepted string with its value. An absent key keeps
  /// `value` (the default, one of them); a string not among them is a ConfigError listing the names.
  template <class Enum>
  ConfigBlock& get_enum(const char* key, Enum& value, std::initializer_list<std::pair<const char*, Enum>> names) {
    std::vector<const char*> choices;
    std::size_t index = 0;
    for (const auto& [name, v] : names) {
      if (v == value) index = choices.size();
      choices.push_back(name);
    }
    value = std::data(names)[choice_index(key, choices, index)].second;
    return *this;
  }
  /// A nested block (a mapping under `key`).
  ConfigBlock sub(const char* key);
  /// Throw ConfigError for a value that parsed but is out of range; `why` says what is allowed.
  [[noreturn]] void fail(const char* key, const std::string& why) const;
  /// Reject unknown keys.
  void finish();

  /// "file:line: block.key" for messages.
  std::string where(const char* key) const;

  struct Impl;  // opaque; public only so that the implementation's helpers can name it

 private:
  friend class ConfigDocument;
  explicit ConfigBlock(std::unique_ptr<Impl> impl);
  /// get_enum's untyped part: the index among `choices` of the key's string (absent: `default_index`).
  std::size_t choice_index(const char* key, const std::vector<const char*>& choices, std::size_t default_index);
  std::unique_ptr<Impl> impl_;
};

}  // namespace grainflow
