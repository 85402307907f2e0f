// NPZ: the zip container (central directory, ZIP64, deflate) and the NPY entries.
#include "core/npz.h"
#include "fuzz/fuzz_target.h"

JANUS_FUZZ_TARGET {
  janus::NpzLimits limits;
  limits.max_array_bytes = 64 << 20;  // keep a single execution cheap
  limits.max_total_bytes = 128 << 20;
  for (const auto& [name, a] : janus::ParseNpz(input, "fuzz.npz", limits)) {
    const auto v = a.ToDouble();
    if (static_cast<int64_t>(v.size()) != a.size()) __builtin_trap();
  }
}
