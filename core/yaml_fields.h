// JANUS_YAML_FIELDS: an options struct's YAML keys, listed once as its field names
// (core/options.h reads and writes them: GetYamlFields, EmitYamlFields). No dependencies, so
// a header that declares options includes only this.
#pragma once

// JANUS_YAML_FIELDS(a, b, c), inside an options struct, defines
//   template <typename Self, typename F> static void ForEachYamlField(Self& o, F&& f)
// that calls f("a", o.a), f("b", o.b), f("c", o.c) in that order (Self is the struct or the
// const struct). A field's YAML key is its name, so the two cannot differ, and the list that
// GetYamlFields and EmitYamlFields (and any cache key built from it) go through is written
// once, in the struct beside the fields (as nlohmann::json's NLOHMANN_DEFINE_TYPE_INTRUSIVE).
#define JANUS_YAML_FIELDS(...)                      \
  template <typename Self, typename F>              \
  static void ForEachYamlField(Self& o, F&& f) {    \
    JANUS_FOR_EACH_(JANUS_YAML_FIELD_, __VA_ARGS__) \
  }
#define JANUS_YAML_FIELD_(field) f(#field, o.field);
// JANUS_FOR_EACH_(m, x, y, ...) expands to m(x) m(y) ... (C++20 __VA_OPT__; up to 256
// arguments through the rescans of JANUS_EXPAND_).
#define JANUS_FOR_EACH_(macro, ...) \
  __VA_OPT__(JANUS_EXPAND_(JANUS_FOR_EACH_STEP_(macro, __VA_ARGS__)))
#define JANUS_FOR_EACH_STEP_(macro, first, ...) \
  macro(first) __VA_OPT__(JANUS_FOR_EACH_AGAIN_ JANUS_PARENS_(macro, __VA_ARGS__))
#define JANUS_FOR_EACH_AGAIN_() JANUS_FOR_EACH_STEP_
#define JANUS_PARENS_ ()
#define JANUS_EXPAND_(...) \
  JANUS_EXPAND3_(JANUS_EXPAND3_(JANUS_EXPAND3_(JANUS_EXPAND3_(__VA_ARGS__))))
#define JANUS_EXPAND3_(...) \
  JANUS_EXPAND2_(JANUS_EXPAND2_(JANUS_EXPAND2_(JANUS_EXPAND2_(__VA_ARGS__))))
#define JANUS_EXPAND2_(...) \
  JANUS_EXPAND1_(JANUS_EXPAND1_(JANUS_EXPAND1_(JANUS_EXPAND1_(__VA_ARGS__))))
#define JANUS_EXPAND1_(...) \
  JANUS_EXPAND0_(JANUS_EXPAND0_(JANUS_EXPAND0_(JANUS_EXPAND0_(__VA_ARGS__))))
#define JANUS_EXPAND0_(...) __VA_ARGS__
