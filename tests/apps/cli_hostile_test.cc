// Hostile input through the CLI (issue 13): exit 2, one line naming file and key, nothing
// written, in seconds.
#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "core/io.h"
#include "core/npz.h"
#include "tests/test_util.h"

namespace janus {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using testing_util::RunJanus;
using testing_util::TempDir;

int Lines(const std::string& s) { return static_cast<int>(std::count(s.begin(), s.end(), '\n')); }

TEST(CliHostile, GenerateRefusesBadWorldsBeforeWritingAnything) {
  TempDir tmp;
  std::ofstream(tmp.path() / "empty.yaml") << "";
  auto r = RunJanus("generate " + (tmp.path() / "empty.yaml").string() + " -o " +
                    (tmp.path() / "out").string() + " --no-render");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_THAT(r.err, HasSubstr("key 'traverses': the world has no traverses"));
  EXPECT_EQ(Lines(r.err), 1) << r.err;
  EXPECT_FALSE(fs::exists(tmp.path() / "out"));
  for (const std::string bad : {"name: a\n    speed_mps: 1e-308", "name: a\n    gps_noise_m: .inf",
                                "name: \"..\""}) {
    std::ofstream(tmp.path() / "w.yaml")
        << "traverses:\n  - frame_spacing_m: 5\n    " << bad << "\n";
    r = RunJanus("generate " + (tmp.path() / "w.yaml").string() + " -o " +
                 (tmp.path() / "out").string() + " --no-render");
    EXPECT_EQ(r.exit_code, 2) << bad << ": " << r.err;
    EXPECT_THAT(r.err, HasSubstr("w.yaml:")) << r.err;
    EXPECT_EQ(Lines(r.err), 1) << r.err;
    EXPECT_FALSE(fs::exists(tmp.path() / "out")) << bad;
    EXPECT_FALSE(fs::exists(tmp.path() / "a")) << bad;
  }
}

// A seq2single folder whose tensor is a crafted NPZ: the ZIP64 locator points its record
// at 2^64 - 16, which wrapped past the old bounds check (a read before the buffer).
TEST(CliHostile, CraftedNpzInMatchIsExitTwo) {
  TempDir tmp;
  const fs::path dir = tmp.path() / "s2s/kpDesc_C5Tensor/t";
  std::vector<float> v(4 * 5 * 8, 0.5f);
  WriteNpz(dir / "0000000.npz", {{"arr_0", NpyArray::FromFloat({4, 5, 8}, v.data())}});
  std::string z = ReadFile(dir / "0000000.npz");
  const std::string eocd = z.substr(z.size() - 22);
  z.resize(z.size() - 22);
  auto put = [&](uint64_t x, int n) { z.append(reinterpret_cast<const char*>(&x), n); };
  put(0x07064b50, 4);
  put(0, 4);
  put(~uint64_t{0} - 15, 8);
  put(1, 4);
  z += eocd.substr(0, 8);
  put(0xffff, 2);
  put(0xffff, 2);
  z += eocd.substr(12, 4);
  put(0xffffffffu, 4);
  put(0, 2);
  WriteFileAtomic(dir / "0000000.npz", z);
  const auto t0 = std::chrono::steady_clock::now();
  const auto r = RunJanus("match --ref " + (tmp.path() / "s2s").string() + " --query " +
                          (tmp.path() / "s2s").string() + " -o " + (tmp.path() / "m.csv").string());
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_THAT(r.err, HasSubstr("bad ZIP64 end of central directory"));
  EXPECT_EQ(Lines(r.err), 1) << r.err;
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 30);
}

}  // namespace
}  // namespace janus
