// NPY: the header dict (descr, fortran_order, shape) and the data size.
#include "core/npz.h"
#include "fuzz/fuzz_target.h"

JANUS_FUZZ_TARGET {
  const janus::NpyArray a = janus::ParseNpy(input, "fuzz.npy");
  const auto v = a.ToFloat();
  if (static_cast<int64_t>(v.size()) != a.size()) __builtin_trap();
}
