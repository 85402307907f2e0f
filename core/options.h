// Reading options structs from YAML with precise errors.
//
//   YAML::Node root = LoadYamlFile(path);           // parse errors name file:line:col
//   YamlMap map(root, path.string());
//   map.Get("depth_threshold_m", &opts.depth_threshold_m);
//   YamlMap sub = map.Child("retrieval");          // nested mapping (optional)
//   map.Finish();                                   // unknown keys -> did-you-mean
//   CheckAt(map, [&] { opts.Check(); });            // OptionViolation -> file:line of the key
//
// Every error is an InputError of the form
//   "<file>:<line>: key 'a.b': <what>"
#pragma once

#include <filesystem>
#include <functional>
#include <map>
#include <set>
#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "core/error.h"
#include "core/yaml_fields.h"

namespace janus {

// Parses a YAML file; InputError with file:line:col on a syntax error or missing file.
YAML::Node LoadYamlFile(const std::filesystem::path& path);
// Parses YAML text; `name` is used in messages.
YAML::Node LoadYamlString(const std::string& text, const std::string& name);

// Closest candidate by edit distance (for did-you-mean), or "" if none is close.
std::string DidYouMean(const std::string& word, const std::vector<std::string>& candidates);

class YamlMap {
 public:
  // `node` must be a map (or null, which reads as empty); `file` names the source;
  // `prefix` is the dotted path of this map within the file ("" at the root).
  YamlMap(const YAML::Node& node, std::string file, std::string prefix = "");

  bool Has(const std::string& key) const;
  // Reads an optional scalar key into *value (unchanged when absent). Supports bool,
  // int, long, unsigned long long, double, float, std::string, and vectors of those.
  template <typename T>
  void Get(const std::string& key, T* value);
  // Reads a required key; error if absent.
  template <typename T>
  void Require(const std::string& key, T* value);
  // A nested map (empty if absent); marks the key as used.
  YamlMap Child(const std::string& key);
  // The raw node of a key (marks it used).
  YAML::Node Raw(const std::string& key);
  // All keys of this map in file order.
  std::vector<std::string> Keys() const;
  // Throws for the first key never read, with a did-you-mean among the read keys.
  // `allowed` adds keys that are valid even if not read.
  void Finish(const std::vector<std::string>& allowed = {}) const;

  // "file:line" of a key (or of the map when key is absent / "").
  std::string Where(const std::string& key = "") const;
  std::string Path(const std::string& key) const;  // dotted key path
  [[noreturn]] void Fail(const std::string& key, const std::string& what) const;

  const std::string& file() const { return file_; }

 private:
  template <typename T>
  T Convert(const std::string& key, const YAML::Node& node) const;

  YAML::Node node_;
  std::string file_;
  std::string prefix_;
  std::set<std::string> used_;
  std::vector<std::string> known_;  // keys queried (for did-you-mean)
};

// Reads every field of an options struct that its ForEachYamlField lists (f(key, field) per
// field) from `map`; an absent key leaves its field as it is.
template <typename Options>
void GetYamlFields(YamlMap* map, Options* options) {
  Options::ForEachYamlField(*options, [map](const char* key, auto& field) { map->Get(key, &field); });
}

// The same, each key required (InputError naming the file, line and key when one is absent).
template <typename Options>
void RequireYamlFields(YamlMap* map, Options* options) {
  Options::ForEachYamlField(*options, [map](const char* key, auto& field) { map->Require(key, &field); });
}

// Writes the same fields as `key: value` entries of the emitter's current map, in that order.
template <typename Options>
void EmitYamlFields(YAML::Emitter& e, const Options& options) {
  Options::ForEachYamlField(options, [&e](const char* key, const auto& field) {
    e << YAML::Key << key << YAML::Value << field;
  });
}

// Runs `check` (an options Check()); an OptionViolation is rethrown as InputError
// prefixed with the file:line of the offending field within `map` (field names are the
// YAML keys).
void CheckAt(const YamlMap& map, const std::function<void()>& check);

}  // namespace janus

#include "core/options_impl.h"
