// Hostile input through the CLI: exit 2, one line naming file and key, nothing
// written, in seconds.
#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <map>

#include <sys/stat.h>
#include <sys/wait.h>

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

// Output paths typed on the command line are the user's choice (they may climb with '..'),
// but one that exists as something janus cannot write a folder or file into is exit 2 with
// one line naming the option, before any work.
TEST(CliHostile, OutputPathsOnTheCommandLineAreChecked) {
  TempDir tmp;
  std::ofstream(tmp.path() / "file") << "x";
  ASSERT_EQ(mkfifo((tmp.path() / "fifo").c_str(), 0600), 0);
  std::ofstream(tmp.path() / "s.yaml")
      << "name: x\ndataset: /nonexistent\nqueries: [{traverse: q, camera: front}]\n";
  const std::string file = (tmp.path() / "file").string(), fifo = (tmp.path() / "fifo").string();
  struct Case {
    std::string args, expected;
  };
  const Case cases[] = {
      {"sweep " + (tmp.path() / "s.yaml").string() + " -o " + file,
       "janus sweep --output: output folder '" + file + "' is a file. Violated constraint: a "
       "folder (or absent)"},
      {"report " + (tmp.path() / "s.yaml").string() + " -o " + fifo,
       "janus report --output: output folder '" + fifo + "' is a FIFO"},
      {"extract /nonexistent --store " + file, "--store: feature store root '" + file + "' is a file"},
      {"match --ref /nonexistent --query /nonexistent -o " + tmp.path().string(),
       "janus match --output: matches CSV '" + tmp.path().string() + "' is a folder. Violated "
       "constraint: a regular file (or absent)"},
      {"evaluate-depth /nonexistent --out " + fifo, "janus evaluate-depth --out: summary CSV '" +
                                                         fifo + "' is a FIFO"},
  };
  for (const Case& c : cases) {
    const auto r = RunJanus(c.args);
    EXPECT_EQ(r.exit_code, 2) << c.args << ": " << r.err;
    EXPECT_THAT(r.err, HasSubstr(c.expected)) << c.args;
    EXPECT_EQ(Lines(r.err), 1) << r.err;
  }
  EXPECT_EQ(ReadFile(tmp.path() / "file"), "x");
}

// Every regular file under `root`, relative path -> contents.
std::map<std::string, std::string> Files(const fs::path& root) {
  std::map<std::string, std::string> out;
  for (const auto& e : fs::recursive_directory_iterator(root))
    if (e.is_regular_file()) out[fs::relative(e.path(), root).string()] = ReadFile(e.path());
  return out;
}

// janus under a file-size limit of `kib` KiB (`ulimit -f`, what a full disk looks like to
// a write: it fails, here with EFBIG, as janus ignores SIGXFSZ).
testing_util::CommandResult RunJanusWithFileSizeLimit(int kib, const std::string& args) {
  TempDir tmp;
  const fs::path out = tmp.path() / "out", err = tmp.path() / "err";
  const std::string cmd = "ulimit -f " + std::to_string(kib) + " && exec " + testing_util::JanusCommand(args) +
                          " >" + out.string() + " 2>" + err.string();
  const int status = std::system(cmd.c_str());
  testing_util::CommandResult r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = ReadFile(out);
  r.err = ReadFile(err);
  return r;
}

// Disk full (docs/reliability.md promise 9): the write fails, janus exits 1 with one line
// naming the file and the reason, the temporary is removed and no file is left half
// written: into a fresh folder, nothing is left; over an existing dataset, every file is
// either its old version or its complete new one, and the file that failed is the old one.
TEST(CliHostile, DiskFullIsExitOneAndLeavesNothingPartial) {
  TempDir tmp;
  const std::string world = (testing_util::SourceDir() / "scenes/tiny.yaml").string();
  auto r = RunJanusWithFileSizeLimit(16, "-q generate " + world + " -o " +
                                             (tmp.path() / "fresh").string() + " --no-render");
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_THAT(r.err, HasSubstr(": write failed (File too large); not written, the temporary removed"));
  EXPECT_EQ(Lines(r.err), 1) << r.err;
  EXPECT_FALSE(fs::exists(tmp.path() / "fresh"));

  const fs::path a = tmp.path() / "a", b = tmp.path() / "b";
  ASSERT_EQ(RunJanus("-q generate " + world + " -o " + a.string() + " --no-render").exit_code, 0);
  ASSERT_EQ(RunJanus("-q generate " + world + " --seed 8 -o " + b.string() + " --no-render").exit_code, 0);
  const auto before = Files(a), after = Files(b);
  ASSERT_NE(before, after);
  r = RunJanusWithFileSizeLimit(16, "-q generate " + world + " --seed 8 -o " + a.string() +
                                        " --overwrite --no-render");
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_THAT(r.err, HasSubstr(": write failed (File too large)"));
  EXPECT_EQ(Lines(r.err), 1) << r.err;
  const auto now = Files(a);
  for (const auto& [name, bytes] : now) {
    EXPECT_EQ(name.find(".tmp."), std::string::npos) << "temporary left: " << name;
    const bool was = before.count(name) && before.at(name) == bytes;
    const bool is_new = after.count(name) && after.at(name) == bytes;
    EXPECT_TRUE(was || is_new) << name << " is neither its old nor its new version";
  }
  EXPECT_EQ(now.size(), before.size());
  // The file that failed is named and kept its old contents.
  const size_t end = r.err.find(": write failed");
  ASSERT_NE(end, std::string::npos) << r.err;
  const size_t start = r.err.rfind(' ', end) + 1;
  const std::string failed = fs::relative(r.err.substr(start, end - start), a).string();
  ASSERT_TRUE(before.count(failed) && after.count(failed)) << r.err;
  ASSERT_NE(before.at(failed), after.at(failed)) << failed << " is the same for both seeds";
  EXPECT_EQ(now.at(failed), before.at(failed));
}

}  // namespace
}  // namespace janus
