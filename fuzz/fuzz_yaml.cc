// YAML option loading (every configuration file goes through it): parse, duplicate keys,
// typed reads of scalars and lists, unknown keys.
#include "core/options.h"
#include "fuzz/fuzz_target.h"

JANUS_FUZZ_TARGET {
  janus::YamlMap map(janus::LoadYamlString(input, "fuzz.yaml"), "fuzz.yaml");
  int i = 0;
  unsigned u = 0;
  double d = 0;
  std::string s;
  std::vector<double> v;
  std::vector<int> vi;
  map.Get("i", &i);
  map.Get("u", &u);
  map.Get("d", &d);
  map.Get("s", &s);
  map.Get("v", &v);
  map.Get("vi", &vi);
  janus::YamlMap child = map.Child("c");
  child.Get("d", &d);
  for (const auto& k : child.Keys()) child.Raw(k);
  child.Finish();
  map.Finish();
}
