// A libFuzzer-compatible driver for builds without libFuzzer (the ctest `fuzz/<target>`
// tests): runs every seed in the corpus folders, then mutates seeds (bit flips, special
// bytes, inserts, deletions, duplications, truncations, splices) for --seconds, with a
// fixed seed so a run is reproducible. A crash or sanitizer report kills the process and
// fails the test; a signal handler saves the input that did it as <target>.crash-input.
//
//   fuzz_npz [--seconds S] [--seed N] [--max-len N] CORPUS_DIR_OR_FILE...
#include <algorithm>
#include <fcntl.h>
#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size);

namespace fs = std::filesystem;

namespace {

// The input being run, written to the crash file by the signal handler (a crash, an
// abort from a CHECK or an uncaught exception) so the finding can be replayed.
const char* g_input = nullptr;
size_t g_size = 0;
int g_crash_fd = -1;

extern "C" void OnFatalSignal(int sig) {
  if (g_crash_fd >= 0 && g_input) {
    ssize_t ignored = ::write(g_crash_fd, g_input, g_size);
    (void)ignored;
    ::close(g_crash_fd);
  }
  ::signal(sig, SIG_DFL);
  ::raise(sig);
}

std::string Read(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string Mutate(std::string s, const std::vector<std::string>& seeds, std::mt19937_64& rng,
                   size_t max_len) {
  auto uniform = [&](size_t n) { return n == 0 ? size_t{0} : static_cast<size_t>(rng() % n); };
  static const unsigned char kSpecial[] = {0x00, 0x01, 0x7f, 0x80, 0xff, 0xfe, '\n', ':',
                                           '-', '[', '{', '\'', '"', ',', '.', '9'};
  const int n = 1 + static_cast<int>(uniform(8));
  for (int k = 0; k < n; ++k) {
    switch (uniform(8)) {
      case 0:
        if (!s.empty()) s[uniform(s.size())] ^= static_cast<char>(1u << uniform(8));
        break;
      case 1:
        if (!s.empty()) s[uniform(s.size())] = static_cast<char>(kSpecial[uniform(sizeof(kSpecial))]);
        break;
      case 2:
        s.insert(uniform(s.size() + 1), 1, static_cast<char>(rng()));
        break;
      case 3:
        if (!s.empty()) {
          const size_t p = uniform(s.size());
          s.erase(p, 1 + uniform(std::min<size_t>(16, s.size() - p)));
        }
        break;
      case 4:
        if (!s.empty()) {
          const size_t p = uniform(s.size()), len = 1 + uniform(std::min<size_t>(64, s.size() - p));
          s.insert(uniform(s.size() + 1), s.substr(p, len));
        }
        break;
      case 5:
        s.resize(uniform(s.size() + 1));
        break;
      case 6:
        if (!seeds.empty()) {
          const std::string& o = seeds[uniform(seeds.size())];
          s = s.substr(0, uniform(s.size() + 1)) + o.substr(uniform(o.size() + 1));
        }
        break;
      default:
        if (s.size() >= 4) {  // overwrite 4 bytes with a boundary integer
          static const uint32_t kInts[] = {0, 1, 0x7fffffff, 0x80000000u, 0xffffffffu, 0xffff, 46, 30};
          const uint32_t v = kInts[uniform(8)];
          std::memcpy(s.data() + uniform(s.size() - 3), &v, 4);
        }
        break;
    }
  }
  if (s.size() > max_len) s.resize(max_len);
  return s;
}

}  // namespace

int main(int argc, char** argv) {
  double seconds = 2;
  uint64_t seed = 1;
  size_t max_len = 1 << 16;
  std::vector<fs::path> inputs;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--seconds" && i + 1 < argc) seconds = std::atof(argv[++i]);
    else if (a == "--seed" && i + 1 < argc) seed = std::strtoull(argv[++i], nullptr, 10);
    else if (a == "--max-len" && i + 1 < argc) max_len = std::strtoull(argv[++i], nullptr, 10);
    else inputs.push_back(a);
  }
  std::vector<std::string> seeds;
  for (const auto& in : inputs) {
    if (fs::is_directory(in)) {
      std::vector<fs::path> files;
      for (const auto& e : fs::directory_iterator(in))
        if (e.is_regular_file()) files.push_back(e.path());
      std::sort(files.begin(), files.end());
      for (const auto& f : files) seeds.push_back(Read(f));
    } else if (fs::is_regular_file(in)) {
      seeds.push_back(Read(in));
    } else {
      std::fprintf(stderr, "fuzz: no such corpus '%s'\n", in.c_str());
      return 2;
    }
  }
  if (seeds.empty()) seeds.push_back("");
  const std::string crash_file = fs::path(argv[0]).filename().string() + ".crash-input";
  g_crash_fd = ::open(crash_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  for (int sig : {SIGSEGV, SIGABRT, SIGBUS, SIGFPE, SIGILL}) ::signal(sig, OnFatalSignal);
  auto run = [&](const std::string& s) {
    g_input = s.data();
    g_size = s.size();
    LLVMFuzzerTestOneInput(reinterpret_cast<const uint8_t*>(s.data()), s.size());
  };
  long execs = 0;
  for (const auto& s : seeds) run(s), ++execs;
  std::mt19937_64 rng(seed);
  const auto t0 = std::chrono::steady_clock::now();
  while (std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() < seconds) {
    for (int k = 0; k < 64; ++k) run(Mutate(seeds[rng() % seeds.size()], seeds, rng, max_len)), ++execs;
  }
  ::close(g_crash_fd);
  g_crash_fd = -1;
  std::remove(crash_file.c_str());
  std::printf("%s: %ld executions (%zu seeds + mutations, %.1f s, seed %llu), no crash\n",
              argv[0], execs, seeds.size(), seconds, static_cast<unsigned long long>(seed));
  return 0;
}
