// The shape of every fuzz target: one function that hands `data` to a reader of outside
// data. A reader may accept the input or throw janus::InputError; anything else (a crash,
// a sanitizer report, another exception, an abort from an internal CHECK) is a finding.
//
// Built two ways (fuzz/CMakeLists.txt): with clang and libFuzzer by `./janus fuzz`, and
// with the project's compiler and fuzz/standalone_main.cc (seed corpus + a few seconds
// of mutations) as a ctest test `fuzz/<target>` in `./janus test`.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>

#include "core/error.h"

namespace janus::fuzz {

// Runs the target body; swallows InputError only.
template <typename F>
int Run(F&& body) {
  try {
    body();
  } catch (const InputError&) {
  }
  return 0;
}

// A per-process scratch folder for targets whose readers take paths.
const std::filesystem::path& ScratchDir();
// Writes `bytes` to ScratchDir()/name and returns the path.
std::filesystem::path WriteScratch(const std::string& name, const std::string& bytes);

}  // namespace janus::fuzz

#define JANUS_FUZZ_TARGET                                                             \
  static void JanusFuzzBody(const std::string& input);                                \
  extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {           \
    const std::string input(reinterpret_cast<const char*>(data), size);               \
    return ::janus::fuzz::Run([&] { JanusFuzzBody(input); });                         \
  }                                                                                   \
  static void JanusFuzzBody(const std::string& input)
