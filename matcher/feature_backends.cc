#include "matcher/feature_backends.h"

#include <mutex>

#include "matcher/builtin_features.h"
#include "matcher/dnn_features.h"
#include "matcher/learned_features.h"
#include "matcher/npz_features.h"

namespace janus {

void RegisterBuiltinFeatureExtractors() {
  static std::once_flag once;
  // Registration order is the order FeatureExtractorBackends() lists them in, and the order
  // ReadFeatureExtractorOptions reads their sub-maps in.
  std::call_once(once, [] {
    RegisterBuiltinFeatures();
    RegisterDnnFeatures();
    RegisterNpzFeatures();
    RegisterLearnedFeatures();
  });
}

}  // namespace janus
