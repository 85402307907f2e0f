// The built-in feature backends: registers "builtin", "dnn", "npz" and "learned"
// (matcher/{builtin,dnn,npz,learned}_features.h) with the registry of
// matcher/feature_extractor.h.
//
// Explicit rather than static-initialiser registration, which the linker drops from
// static libraries. The registry's functions call it, so callers need not.
#pragma once

namespace janus {

// Registers every built-in backend once; further calls do nothing (thread-safe).
void RegisterBuiltinFeatureExtractors();

}  // namespace janus
