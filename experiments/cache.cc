#include "experiments/cache.h"

#include <unistd.h>

#include <cstdio>
#include <cstring>
#include <sstream>

#include "core/error.h"
#include "core/io.h"
#include "core/rng.h"

namespace fs = std::filesystem;

namespace janus::experiments {

std::string ContentHash(const std::string& text) {
  // Two independent FNV-1a streams folded together (64 bits is plenty for cache keys).
  const uint64_t h = HashString(text) ^ (HashString(text, 0x84222325cbf29ce4ULL) << 1);
  char buf[24];
  std::snprintf(buf, sizeof(buf), "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

fs::path StageCache::Entry(const std::string& stage, const std::string& key) const {
  return root_ / stage / ContentHash(key);
}

bool StageCache::Has(const std::string& stage, const std::string& key) const {
  return fs::exists(Entry(stage, key) / "key.txt");
}

fs::path StageCache::GetOrBuild(const std::string& stage, const std::string& key,
                                const std::function<void(const fs::path&)>& build) {
  const fs::path entry = Entry(stage, key);
  if (fs::exists(entry / "key.txt")) {
    if (ReadFile(entry / "key.txt") != key)
      JANUS_FAILURE(entry.string() << ": cache key collision (different key.txt)");
    return entry;
  }
  fs::create_directories(entry.parent_path());
  RemoveStaleTemporaries(entry.parent_path());  // What a killed run left behind.
  static int counter = 0;
  const fs::path tmp = entry.parent_path() /
                       ("." + entry.filename().string() + ".tmp." + std::to_string(::getpid()) +
                        "." + std::to_string(counter++));
  fs::remove_all(tmp);
  fs::create_directories(tmp);
  try {
    build(tmp);
    WriteFileAtomic(tmp / "key.txt", key);
    std::error_code ec;
    fs::rename(tmp, entry, ec);
    if (ec) {  // Another process finished first: keep theirs.
      fs::remove_all(tmp);
      if (!fs::exists(entry / "key.txt")) JANUS_FAILURE(entry.string() << ": " << ec.message());
    }
  } catch (...) {
    std::error_code ec;
    fs::remove_all(tmp, ec);
    throw;
  }
  return entry;
}

namespace {

template <typename T>
void WriteArray(const fs::path& path, const char* dtype, const std::vector<size_t>& shape,
                const std::vector<T>& data) {
  size_t n = 1;
  for (size_t s : shape) n *= s;
  JANUS_CHECK(n == data.size());
  std::ostringstream h;
  h << "janus-array " << dtype << " " << shape.size();
  for (size_t s : shape) h << " " << s;
  h << "\n";
  std::string bytes = h.str();
  if (!data.empty()) bytes.append(reinterpret_cast<const char*>(data.data()), data.size() * sizeof(T));
  WriteFileAtomic(path, bytes);
}

template <typename T>
std::vector<T> ReadArray(const fs::path& path, const char* dtype, std::vector<size_t>* shape) {
  const std::string bytes = ReadFile(path);
  const size_t nl = bytes.find('\n');
  if (nl == std::string::npos) JANUS_INPUT_ERROR(path.string() << ": not a janus array");
  // A cache may come with a downloaded dataset (cache/stages): the header is outside data.
  std::istringstream h(bytes.substr(0, nl));
  std::string magic, type;
  long long dims = -1;
  h >> magic >> type >> dims;
  if (magic != "janus-array" || type != dtype)
    JANUS_INPUT_ERROR(path.string() << ": not a janus " << dtype << " array");
  if (!h || dims < 0 || dims > 8)
    JANUS_INPUT_ERROR(path.string() << ": janus array header: dimensions must be 0..8");
  shape->assign(static_cast<size_t>(dims), 0);
  const size_t data_bytes = bytes.size() - nl - 1;
  size_t n = 1;
  bool overflow = false;
  for (auto& s : *shape) {
    long long v = -1;
    h >> v;
    if (!h || v < 0)
      JANUS_INPUT_ERROR(path.string() << ": janus array header: every extent must be an integer >= 0");
    s = static_cast<size_t>(v);
    overflow = overflow || __builtin_mul_overflow(n, s, &n);
  }
  std::string rest;
  if (h >> rest) JANUS_INPUT_ERROR(path.string() << ": janus array header: unexpected '" << rest << "'");
  if (overflow) JANUS_INPUT_ERROR(path.string() << ": janus array header: the extents' product overflows");
  if (n > data_bytes / sizeof(T) || data_bytes != n * sizeof(T))
    JANUS_INPUT_ERROR(path.string() << ": truncated array (expected " << n << " values of "
                                    << sizeof(T) << " bytes, found " << data_bytes << " bytes of data)");
  std::vector<T> out(n);
  if (n > 0) std::memcpy(out.data(), bytes.data() + nl + 1, n * sizeof(T));  // An empty vector's data() may be null.
  return out;
}

}  // namespace

void WriteFloatArray(const fs::path& p, const std::vector<size_t>& s, const std::vector<float>& d) {
  WriteArray(p, "float32", s, d);
}
std::vector<float> ReadFloatArray(const fs::path& p, std::vector<size_t>* s) {
  return ReadArray<float>(p, "float32", s);
}
void WriteIntArray(const fs::path& p, const std::vector<size_t>& s, const std::vector<int>& d) {
  WriteArray(p, "int32", s, d);
}
std::vector<int> ReadIntArray(const fs::path& p, std::vector<size_t>* s) {
  return ReadArray<int>(p, "int32", s);
}

}  // namespace janus::experiments
