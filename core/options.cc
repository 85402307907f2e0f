#include "core/options.h"

#include <algorithm>

#include "core/io.h"

namespace janus {

namespace {
// yaml-cpp keeps the first of two equal keys silently; a duplicate is an error here.
void RejectDuplicateKeys(const YAML::Node& node, const std::string& name, int depth) {
  if (depth > 64)
    JANUS_INPUT_ERROR(name << ":" << node.Mark().line + 1 << ": YAML nested deeper than 64 levels");
  if (node.IsMap()) {
    std::set<std::string> seen;
    for (auto it = node.begin(); it != node.end(); ++it) {
      if (it->first.IsScalar() && !seen.insert(it->first.Scalar()).second)
        JANUS_INPUT_ERROR(name << ":" << it->first.Mark().line + 1 << ": key '"
                               << it->first.Scalar()
                               << "' appears twice in one mapping. Violated constraint: "
                                  "unique keys");
      RejectDuplicateKeys(it->second, name, depth + 1);
    }
  } else if (node.IsSequence()) {
    for (const auto& item : node) RejectDuplicateKeys(item, name, depth + 1);
  }
}
}  // namespace

YAML::Node LoadYamlString(const std::string& text, const std::string& name) {
  try {
    YAML::Node root = YAML::Load(text);
    RejectDuplicateKeys(root, name, 0);
    return root;
  } catch (const YAML::ParserException& e) {
    JANUS_INPUT_ERROR(name << ":" << e.mark.line + 1 << ":" << e.mark.column + 1
                           << ": malformed YAML: " << e.msg);
  }
}

YAML::Node LoadYamlFile(const std::filesystem::path& path) {
  if (!std::filesystem::exists(path))
    JANUS_INPUT_ERROR(path.string() << ": file does not exist");
  return LoadYamlString(ReadFile(path), path.string());
}

namespace {
size_t EditDistance(const std::string& a, const std::string& b) {
  std::vector<size_t> prev(b.size() + 1), cur(b.size() + 1);
  for (size_t j = 0; j <= b.size(); ++j) prev[j] = j;
  for (size_t i = 1; i <= a.size(); ++i) {
    cur[0] = i;
    for (size_t j = 1; j <= b.size(); ++j)
      cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + (a[i - 1] != b[j - 1])});
    std::swap(prev, cur);
  }
  return prev[b.size()];
}
}  // namespace

std::string DidYouMean(const std::string& word, const std::vector<std::string>& candidates) {
  std::string best;
  size_t best_d = std::max<size_t>(3, word.size() / 3) + 1;
  for (const auto& c : candidates) {
    const size_t d = EditDistance(word, c);
    if (d < best_d) {
      best_d = d;
      best = c;
    }
  }
  return best;
}

YamlMap::YamlMap(const YAML::Node& node, std::string file, std::string prefix)
    : node_(node), file_(std::move(file)), prefix_(std::move(prefix)) {
  if (node_ && !node_.IsNull() && !node_.IsMap())
    JANUS_INPUT_ERROR(Where() << ": " << (prefix_.empty() ? "document" : "key '" + prefix_ + "'")
                              << ": expected a mapping of key: value");
}

bool YamlMap::Has(const std::string& key) const {
  const YAML::Node& cn = node_;
  return cn.IsMap() && cn[key];
}

std::string YamlMap::Path(const std::string& key) const {
  return prefix_.empty() ? key : prefix_ + "." + key;
}

std::string YamlMap::Where(const std::string& key) const {
  const YAML::Node& cn = node_;
  YAML::Mark mark = cn.Mark();
  if (!key.empty() && cn.IsMap()) {
    for (auto it = cn.begin(); it != cn.end(); ++it)
      if (it->first.Scalar() == key) mark = it->first.Mark();
  }
  if (mark.line < 0) return file_;
  return file_ + ":" + std::to_string(mark.line + 1);
}

void YamlMap::Fail(const std::string& key, const std::string& what) const {
  throw InputError(Where(key) + ": key '" + Path(key) + "': " + what);
}

YamlMap YamlMap::Child(const std::string& key) {
  known_.push_back(key);
  const YAML::Node& cn = node_;
  if (!cn.IsMap() || !cn[key]) return YamlMap(YAML::Node(), file_, Path(key));
  used_.insert(key);
  YAML::Node child = cn[key];
  if (!child.IsMap() && !child.IsNull()) Fail(key, "expected a mapping of key: value");
  return YamlMap(child, file_, Path(key));
}

YAML::Node YamlMap::Raw(const std::string& key) {
  known_.push_back(key);
  const YAML::Node& cn = node_;
  if (!cn.IsMap() || !cn[key]) return YAML::Node();
  used_.insert(key);
  return cn[key];
}

std::vector<std::string> YamlMap::Keys() const {
  std::vector<std::string> keys;
  const YAML::Node& cn = node_;
  if (cn.IsMap())
    for (auto it = cn.begin(); it != cn.end(); ++it) keys.push_back(it->first.Scalar());
  return keys;
}

void YamlMap::Finish(const std::vector<std::string>& allowed) const {
  std::vector<std::string> candidates = known_;
  candidates.insert(candidates.end(), allowed.begin(), allowed.end());
  for (const auto& key : Keys()) {
    if (used_.count(key) || std::find(allowed.begin(), allowed.end(), key) != allowed.end())
      continue;
    std::string msg = "unknown key";
    const std::string guess = DidYouMean(key, candidates);
    if (!guess.empty()) msg += " (did you mean '" + guess + "'?)";
    Fail(key, msg);
  }
}

void CheckAt(const YamlMap& map, const std::function<void()>& check) {
  try {
    check();
  } catch (const OptionViolation& v) {
    throw InputError(map.Where(v.field()) + ": key '" + map.Path(v.field()) + "': " + v.what());
  }
}

}  // namespace janus
