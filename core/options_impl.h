// Template implementation of YamlMap (included by options.h).
#pragma once

#include <cmath>
#include <limits>
#include <string>
#include <type_traits>

namespace janus {

namespace internal {
template <typename T>
struct IsVector : std::false_type {};
template <typename T>
struct IsVector<std::vector<T>> : std::true_type {};
template <typename T>
const char* TypeName() {
  if constexpr (std::is_same_v<T, bool>) return "a boolean (true/false)";
  else if constexpr (std::is_integral_v<T>) return "an integer";
  else if constexpr (std::is_floating_point_v<T>) return "a number";
  else if constexpr (std::is_same_v<T, std::string>) return "a string";
  else return "a value";
}
}  // namespace internal

template <typename T>
T YamlMap::Convert(const std::string& key, const YAML::Node& node) const {
  if constexpr (internal::IsVector<T>::value) {
    using E = typename T::value_type;
    if (!node.IsSequence()) Fail(key, "expected a list, got '" + YAML::Dump(node) + "'");
    T out;
    for (const auto& item : node) out.push_back(Convert<E>(key, item));
    return out;
  } else {
    if (!node.IsScalar())
      Fail(key, std::string("expected ") + internal::TypeName<T>() + ", got a " +
                    (node.IsMap() ? "mapping" : node.IsSequence() ? "list" : "null"));
    T out{};
    if constexpr (std::is_integral_v<T> && !std::is_same_v<T, bool>) {
      // yaml-cpp accepts "3.5" as int silently in some versions; be strict.
      const std::string s = node.Scalar();
      size_t pos = 0;
      long long v = 0;
      try {
        v = std::stoll(s, &pos);
      } catch (...) {
        pos = 0;
      }
      if (pos != s.size() || s.empty())
        Fail(key, std::string("expected ") + internal::TypeName<T>() + ", got '" + s + "'");
      if constexpr (std::is_unsigned_v<T>) {
        if (v < 0) Fail(key, "expected a non-negative integer, got '" + s + "'");
        if (static_cast<unsigned long long>(v) > std::numeric_limits<T>::max())
          Fail(key, "integer '" + s + "' is out of range (at most " +
                        std::to_string(std::numeric_limits<T>::max()) + ")");
      } else {
        if (v < std::numeric_limits<T>::min() || v > std::numeric_limits<T>::max())
          Fail(key, "integer '" + s + "' is out of range (" +
                        std::to_string(std::numeric_limits<T>::min()) + " to " +
                        std::to_string(std::numeric_limits<T>::max()) + ")");
      }
      out = static_cast<T>(v);
    } else {
      try {
        out = node.as<T>();
      } catch (const YAML::Exception&) {
        Fail(key, std::string("expected ") + internal::TypeName<T>() + ", got '" +
                      node.Scalar() + "'");
      }
      if constexpr (std::is_floating_point_v<T>) {
        // No option means infinity or NaN (.inf, .nan, 1e999): refused at the key rather
        // than reaching an internal check or a loop that never ends.
        if (!std::isfinite(out))
          Fail(key, "expected a finite number, got '" + node.Scalar() + "'");
      }
    }
    return out;
  }
}

template <typename T>
void YamlMap::Get(const std::string& key, T* value) {
  known_.push_back(key);
  const YAML::Node& cn = node_;
  if (!cn.IsMap() || !cn[key]) return;
  used_.insert(key);
  *value = Convert<T>(key, cn[key]);
}

template <typename T>
void YamlMap::Require(const std::string& key, T* value) {
  known_.push_back(key);
  const YAML::Node& cn = node_;
  if (!cn.IsMap() || !cn[key]) Fail(key, "required key is missing");
  Get(key, value);
}

}  // namespace janus
