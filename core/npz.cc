#include "core/npz.h"

#include <zlib.h>

#include <algorithm>
#include <cerrno>
#include <climits>
#include <cstring>
#include <fstream>
#include <sstream>

#include "core/error.h"
#include "core/io.h"

namespace fs = std::filesystem;

namespace janus {

namespace {

int ItemSize(const std::string& dtype, const std::string& what) {
  static const char* const kKnown[] = {"f4", "f8", "i1", "i2", "i4", "i8",
                                       "u1", "u2", "u4", "u8", "b1"};
  for (const char* k : kKnown)
    if (dtype == k) return dtype[1] - '0';
  JANUS_INPUT_ERROR(what << ": unsupported dtype '" << dtype.substr(0, 64)
                         << "' (supported: float32/64, int8-64, uint8-64, bool)");
}

// a + b and a * b, or an InputError naming `what` when the result does not fit.
uint64_t Add(uint64_t a, uint64_t b, const std::string& what) {
  uint64_t r;
  if (__builtin_add_overflow(a, b, &r)) JANUS_INPUT_ERROR(what << ": size overflows");
  return r;
}

// True when [offset, offset + len) lies inside a buffer of `size` bytes (no wrap-around).
bool InBounds(uint64_t offset, uint64_t len, uint64_t size) {
  return offset <= size && len <= size - offset;
}

template <typename T>
T Load(const uint8_t* p) {
  T v;
  std::memcpy(&v, p, sizeof(T));
  return v;
}

template <typename Out>
std::vector<Out> Convert(const NpyArray& a) {
  const int64_t n = a.size();
  std::vector<Out> out(n);
  const uint8_t* p = a.bytes.data();
  const std::string& t = a.dtype;
  for (int64_t i = 0; i < n; ++i) {
    const uint8_t* e = p + i * a.item_size();
    double v = 0;
    if (t == "f4") v = Load<float>(e);
    else if (t == "f8") v = Load<double>(e);
    else if (t == "i1") v = Load<int8_t>(e);
    else if (t == "i2") v = Load<int16_t>(e);
    else if (t == "i4") v = Load<int32_t>(e);
    else if (t == "i8") v = static_cast<double>(Load<int64_t>(e));
    else if (t == "u1" || t == "b1") v = Load<uint8_t>(e);
    else if (t == "u2") v = Load<uint16_t>(e);
    else if (t == "u4") v = Load<uint32_t>(e);
    else if (t == "u8") v = static_cast<double>(Load<uint64_t>(e));
    if constexpr (std::is_same_v<Out, float>) {
      if (t == "f4") {
        out[i] = Load<float>(e);
        continue;
      }
    }
    out[i] = static_cast<Out>(v);
  }
  return out;
}

// The value of 'key' in a numpy header dict: "{'descr': '<f4', 'fortran_order': False, 'shape': (2, 3), }"
std::string DictValue(const std::string& h, const std::string& key, const std::string& what) {
  const std::string k = "'" + key + "'";
  size_t p = h.find(k);
  if (p == std::string::npos) JANUS_INPUT_ERROR(what << ": NPY header has no '" << key << "': " << h);
  p = h.find(':', p + k.size());
  if (p == std::string::npos) JANUS_INPUT_ERROR(what << ": malformed NPY header: " << h);
  ++p;
  while (p < h.size() && h[p] == ' ') ++p;
  if (p >= h.size()) JANUS_INPUT_ERROR(what << ": malformed NPY header: " << h);
  size_t e;
  if (h[p] == '\'') {
    e = h.find('\'', p + 1);
    if (e == std::string::npos) JANUS_INPUT_ERROR(what << ": malformed NPY header: " << h);
    return h.substr(p + 1, e - p - 1);
  }
  if (h[p] == '(') {
    e = h.find(')', p);
    if (e == std::string::npos) JANUS_INPUT_ERROR(what << ": malformed NPY header: " << h);
    return h.substr(p, e - p + 1);
  }
  if (h[p] == '[' || h[p] == '{')
    JANUS_INPUT_ERROR(what << ": NPY '" << key
                           << "' is a structured/record dtype, which janus does not read");
  e = h.find_first_of(",}", p);
  return h.substr(p, e - p);
}

}  // namespace

int64_t NpyArray::size() const {
  int64_t n = 1;
  for (int64_t s : shape)
    if (s < 0 || __builtin_mul_overflow(n, s, &n))
      JANUS_INPUT_ERROR("NPY shape: element count overflows int64");
  return n;
}
int NpyArray::item_size() const { return ItemSize(dtype, "array"); }
std::vector<float> NpyArray::ToFloat() const { return Convert<float>(*this); }
std::vector<double> NpyArray::ToDouble() const { return Convert<double>(*this); }

NpyArray NpyArray::FromFloat(std::vector<int64_t> shape, const float* data) {
  NpyArray a;
  a.dtype = "f4";
  a.shape = std::move(shape);
  a.bytes.resize(a.size() * 4);
  if (!a.bytes.empty()) std::memcpy(a.bytes.data(), data, a.bytes.size());
  return a;
}
NpyArray NpyArray::FromDouble(std::vector<int64_t> shape, const double* data) {
  NpyArray a;
  a.dtype = "f8";
  a.shape = std::move(shape);
  a.bytes.resize(a.size() * 8);
  if (!a.bytes.empty()) std::memcpy(a.bytes.data(), data, a.bytes.size());
  return a;
}
NpyArray NpyArray::FromInt32(std::vector<int64_t> shape, const int32_t* data) {
  NpyArray a;
  a.dtype = "i4";
  a.shape = std::move(shape);
  a.bytes.resize(a.size() * 4);
  if (!a.bytes.empty()) std::memcpy(a.bytes.data(), data, a.bytes.size());
  return a;
}

namespace {

// The largest NPY header janus reads (numpy's own default limit is 10 000 bytes).
constexpr uint64_t kMaxNpyHeader = 1 << 20;

// Parses the NPY header at the start of `b` (which may hold only a prefix of the file):
// dtype and shape into *a (bytes left empty); returns the offset of the data and sets
// *data_bytes to the exact size the shape needs. Every product is checked.
size_t ParseNpyHeader(const std::string& b, const std::string& what, NpyArray* a,
                      uint64_t* data_bytes) {
  if (b.size() < 10 || b.compare(0, 6, "\x93NUMPY") != 0)
    JANUS_INPUT_ERROR(what << ": not an NPY array (bad magic)");
  const int major = static_cast<uint8_t>(b[6]);
  uint64_t header_len, offset;
  if (major == 1) {
    header_len = static_cast<uint8_t>(b[8]) | (static_cast<uint8_t>(b[9]) << 8);
    offset = 10;
  } else if (major == 2 || major == 3) {
    if (b.size() < 12) JANUS_INPUT_ERROR(what << ": truncated NPY header");
    header_len = Load<uint32_t>(reinterpret_cast<const uint8_t*>(b.data()) + 8);
    offset = 12;
  } else {
    JANUS_INPUT_ERROR(what << ": unsupported NPY version " << major);
  }
  if (header_len > kMaxNpyHeader)
    JANUS_INPUT_ERROR(what << ": NPY header of " << header_len
                           << " bytes. Violated constraint: at most " << kMaxNpyHeader);
  if (!InBounds(offset, header_len, b.size())) JANUS_INPUT_ERROR(what << ": truncated NPY header");
  const std::string h = b.substr(offset, header_len);
  const std::string descr = DictValue(h, "descr", what);
  if (descr.find('O') != std::string::npos)
    JANUS_INPUT_ERROR(what << ": object array (dtype '" << descr
                           << "', stored with pickle); janus never unpickles. Save numeric "
                              "arrays (e.g. float32) instead");
  if (descr.size() < 2) JANUS_INPUT_ERROR(what << ": unsupported dtype '" << descr << "'");
  const char order = descr[0];
  if (order == '>')
    JANUS_INPUT_ERROR(what << ": big-endian dtype '" << descr << "' is not supported");
  a->dtype = (order == '<' || order == '|' || order == '=') ? descr.substr(1) : descr;
  const int item = ItemSize(a->dtype, what);
  const std::string fortran = DictValue(h, "fortran_order", what);
  if (fortran.find("True") != std::string::npos)
    JANUS_INPUT_ERROR(what << ": Fortran-order array; janus reads C-order arrays only");
  const std::string shape_text = DictValue(h, "shape", what);
  std::string shape = shape_text;
  for (char& c : shape)
    if (c == '(' || c == ')' || c == ',') c = ' ';
  std::istringstream s(shape);
  std::string tok;
  uint64_t bytes = static_cast<uint64_t>(item);
  while (s >> tok) {
    if (!tok.empty() && tok.back() == 'L') tok.pop_back();
    char* end = nullptr;
    errno = 0;
    const long long v = std::strtoll(tok.c_str(), &end, 10);
    if (tok.empty() || *end != '\0' || v < 0 || errno == ERANGE)
      JANUS_INPUT_ERROR(what << ": bad NPY shape " << shape_text);
    if (a->shape.size() >= 32)
      JANUS_INPUT_ERROR(what << ": NPY shape " << shape_text
                             << ". Violated constraint: at most 32 dimensions");
    if (__builtin_mul_overflow(bytes, static_cast<uint64_t>(v), &bytes) ||
        bytes > static_cast<uint64_t>(INT64_MAX))
      JANUS_INPUT_ERROR(what << ": NPY shape " << shape_text << " overflows (more than 2^63 bytes)");
    a->shape.push_back(v);
  }
  *data_bytes = bytes;
  return static_cast<size_t>(offset + header_len);
}

}  // namespace

NpyArray ParseNpy(const std::string& b, const std::string& what) {
  NpyArray a;
  uint64_t data_bytes = 0;
  const size_t start = ParseNpyHeader(b, what, &a, &data_bytes);
  if (b.size() - start < data_bytes)
    JANUS_INPUT_ERROR(what << ": truncated NPY data (" << b.size() - start << " bytes, expected "
                           << data_bytes << ")");
  a.bytes.assign(b.begin() + start, b.begin() + start + data_bytes);
  return a;
}

std::string NpyHeaderBytes(const std::string& dict) {
  std::string header = dict;
  const size_t total = 10 + header.size() + 1;
  header.append((64 - total % 64) % 64, ' ');
  header.push_back('\n');
  std::string out = "\x93NUMPY";
  out.push_back(1);
  out.push_back(0);
  out.push_back(static_cast<char>(header.size() & 0xff));
  out.push_back(static_cast<char>((header.size() >> 8) & 0xff));
  return out + header;
}

std::string SerializeNpy(const NpyArray& a) {
  std::ostringstream h;
  h << "{'descr': '" << (a.dtype == "u1" || a.dtype == "i1" || a.dtype == "b1" ? "|" : "<")
    << a.dtype << "', 'fortran_order': False, 'shape': (";
  for (size_t i = 0; i < a.shape.size(); ++i) h << a.shape[i] << (a.shape.size() == 1 || i + 1 < a.shape.size() ? "," : "") << (i + 1 < a.shape.size() ? " " : "");
  h << "), }";
  std::string out = NpyHeaderBytes(h.str());
  out.append(reinterpret_cast<const char*>(a.bytes.data()), a.bytes.size());
  return out;
}

NpyArray ReadNpy(const fs::path& path) { return ParseNpy(ReadFile(path), path.string()); }

void WriteNpy(const fs::path& path, const NpyArray& a) { WriteFileAtomic(path, SerializeNpy(a)); }

namespace {

uint16_t U16(const std::string& b, size_t p) { return Load<uint16_t>(reinterpret_cast<const uint8_t*>(b.data()) + p); }
uint32_t U32(const std::string& b, size_t p) { return Load<uint32_t>(reinterpret_cast<const uint8_t*>(b.data()) + p); }
uint64_t U64(const std::string& b, size_t p) { return Load<uint64_t>(reinterpret_cast<const uint8_t*>(b.data()) + p); }

// Inflates a raw deflate stream that must produce exactly `out_size` bytes. The NPY header
// is inflated first and checked (`check`) before the full size is allocated, so a small
// file that declares a huge array fails before the allocation.
std::string Inflate(const std::string& in, size_t out_size, const std::string& what,
                    const std::function<void(const std::string& prefix)>& check) {
  std::string out(std::min<size_t>(out_size, kMaxNpyHeader + 12), '\0');
  z_stream z{};
  if (inflateInit2(&z, -MAX_WBITS) != Z_OK) JANUS_FAILURE("zlib inflateInit2 failed");
  struct End {
    z_stream* z;
    ~End() { inflateEnd(z); }
  } end{&z};
  z.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(in.data()));
  size_t in_left = in.size();
  size_t produced = 0;
  bool checked = false;
  int rc = Z_OK;
  while (true) {
    if (produced == out.size()) {
      if (!checked) {
        check(out);
        checked = true;
      }
      if (out.size() == out_size) {
        // Everything expected is there: the stream must end here.
        unsigned char extra;
        z.next_out = &extra;
        z.avail_out = 1;
        if (z.avail_in == 0 && in_left > 0) {
          z.avail_in = static_cast<uInt>(std::min<size_t>(in_left, 1u << 30));
          in_left -= z.avail_in;
        }
        rc = inflate(&z, Z_FINISH);
        if (rc != Z_STREAM_END || z.avail_out == 0)
          JANUS_INPUT_ERROR(what << ": corrupt deflate data (does not end at the declared "
                                    "size of " << out_size << " bytes)");
        break;
      }
      out.resize(out_size);
    }
    if (z.avail_in == 0 && in_left > 0) {
      z.avail_in = static_cast<uInt>(std::min<size_t>(in_left, 1u << 30));
      in_left -= z.avail_in;
    }
    const size_t room = std::min<size_t>(out.size() - produced, 1u << 30);
    z.next_out = reinterpret_cast<Bytef*>(out.data() + produced);
    z.avail_out = static_cast<uInt>(room);
    rc = inflate(&z, Z_NO_FLUSH);
    produced += room - z.avail_out;
    if (rc == Z_STREAM_END) {
      if (produced != out_size)
        JANUS_INPUT_ERROR(what << ": corrupt deflate data (" << produced
                               << " bytes, declared " << out_size << ")");
      if (!checked) check(out);
      break;
    }
    if (rc != Z_OK && rc != Z_BUF_ERROR)
      JANUS_INPUT_ERROR(what << ": corrupt deflate data (zlib " << rc << ")");
    if (rc == Z_BUF_ERROR && z.avail_in == 0 && in_left == 0)
      JANUS_INPUT_ERROR(what << ": truncated deflate data");
  }
  return out;
}

std::string Deflate(const std::string& in) {
  z_stream z{};
  if (deflateInit2(&z, 6, Z_DEFLATED, -MAX_WBITS, 8, Z_DEFAULT_STRATEGY) != Z_OK)
    JANUS_FAILURE("zlib deflateInit2 failed");
  std::string out(deflateBound(&z, in.size()), '\0');
  z.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(in.data()));
  z.avail_in = static_cast<uInt>(in.size());
  z.next_out = reinterpret_cast<Bytef*>(out.data());
  z.avail_out = static_cast<uInt>(out.size());
  const int rc = deflate(&z, Z_FINISH);
  out.resize(z.total_out);
  deflateEnd(&z);
  if (rc != Z_STREAM_END) JANUS_FAILURE("zlib deflate failed");
  return out;
}

}  // namespace

namespace {

// One entry of the zip central directory, bounds-checked against the file.
struct ZipEntry {
  std::string name;       // As stored ("arr_0.npy").
  uint16_t method = 0;    // 0 stored, 8 deflate.
  uint64_t data = 0;      // Offset of the compressed bytes in the file.
  uint64_t csize = 0;     // Compressed bytes.
  uint64_t usize = 0;     // Declared uncompressed bytes.
  uint64_t local = 0;     // Offset of the local header.
};

// deflate cannot expand more than 1032:1; a declared size beyond that is a lie.
constexpr uint64_t kMaxDeflateRatio = 1032;

std::vector<ZipEntry> ReadZipDirectory(const std::string& b, const std::string& what,
                                       const NpzLimits& limits) {
  // End of central directory: the last "PK\5\6" within the final 64 KiB + 22 bytes.
  if (b.size() < 22) JANUS_INPUT_ERROR(what << ": not an NPZ (zip) file (too short)");
  size_t eocd = std::string::npos;
  const size_t lo = b.size() > 65557 ? b.size() - 65557 : 0;
  for (size_t p = b.size() - 22 + 1; p-- > lo;)
    if (U32(b, p) == 0x06054b50) {
      eocd = p;
      break;
    }
  if (eocd == std::string::npos)
    JANUS_INPUT_ERROR(what << ": not an NPZ (zip) file or truncated (no end of central directory)");
  uint64_t entries = U16(b, eocd + 10);
  uint64_t cd_offset = U32(b, eocd + 16);
  // One disk, and its entry count the total: readers that take one field where janus takes
  // the other would see another directory (fuzz/model, session 32: a total of 0 beside 56
  // entries on the disk).
  if (U16(b, eocd + 4) != 0 || U16(b, eocd + 6) != 0 || U16(b, eocd + 8) != entries)
    JANUS_INPUT_ERROR(what << ": zip end of central directory on disk " << U16(b, eocd + 4) << " with "
                           << U16(b, eocd + 8) << " entries on the disk and " << entries
                           << " in all. Violated constraint: one disk, whose entries are all of them");
  if ((cd_offset == 0xffffffffu || entries == 0xffff) && eocd >= 20 &&
      U32(b, eocd - 20) == 0x07064b50) {
    const uint64_t z64 = U64(b, eocd - 20 + 8);
    if (!InBounds(z64, 56, b.size()) || U32(b, z64) != 0x06064b50)
      JANUS_INPUT_ERROR(what << ": bad ZIP64 end of central directory");
    entries = U64(b, z64 + 32);
    cd_offset = U64(b, z64 + 48);
  }
  // Every directory entry takes at least 46 bytes of the file.
  if (entries > b.size() / 46)
    JANUS_INPUT_ERROR(what << ": zip directory declares " << entries
                           << " entries, more than the file can hold");
  std::vector<ZipEntry> out;
  uint64_t p = cd_offset, total = 0;
  for (uint64_t i = 0; i < entries; ++i) {
    if (!InBounds(p, 46, b.size()) || U32(b, p) != 0x02014b50)
      JANUS_INPUT_ERROR(what << ": corrupt zip central directory (entry " << i << ")");
    ZipEntry e;
    e.method = U16(b, p + 10);
    e.csize = U32(b, p + 20);
    e.usize = U32(b, p + 24);
    const uint16_t name_len = U16(b, p + 28), extra_len = U16(b, p + 30),
                   comment_len = U16(b, p + 32);
    e.local = U32(b, p + 42);
    if (!InBounds(p + 46, uint64_t{name_len} + extra_len, b.size()))
      JANUS_INPUT_ERROR(what << ": truncated zip directory");
    e.name = b.substr(p + 46, name_len);
    // ZIP64 extended information: the fields that are 0xffffffff, in order, each read
    // only when it lies inside the field.
    const uint64_t extra_end = p + 46 + name_len + extra_len;
    for (uint64_t x = p + 46 + name_len; x + 4 <= extra_end;) {
      const uint16_t id = U16(b, x), len = U16(b, x + 2);
      const uint64_t field_end = x + 4 + len;
      if (field_end > extra_end)
        JANUS_INPUT_ERROR(what << ": zip extra field of '" << e.name << "' runs past its end");
      if (id == 0x0001) {
        uint64_t q = x + 4;
        auto next = [&](uint64_t* v) {
          if (q + 8 > field_end)
            JANUS_INPUT_ERROR(what << ": ZIP64 extra field of '" << e.name << "' is too short");
          *v = U64(b, q);
          q += 8;
        };
        if (e.usize == 0xffffffffu) next(&e.usize);
        if (e.csize == 0xffffffffu) next(&e.csize);
        if (e.local == 0xffffffffu) next(&e.local);
      }
      x = field_end;
    }
    p = extra_end + comment_len;
    if (!InBounds(e.local, 30, b.size()) || U32(b, e.local) != 0x04034b50)
      JANUS_INPUT_ERROR(what << ": corrupt zip local header for '" << e.name << "'");
    e.data = e.local + 30 + U16(b, e.local + 26) + U16(b, e.local + 28);
    if (!InBounds(e.data, e.csize, b.size()))
      JANUS_INPUT_ERROR(what << ": truncated entry '" << e.name << "'");
    if (e.method == 0 && e.usize != e.csize)
      JANUS_INPUT_ERROR(what << ": stored entry '" << e.name << "' declares " << e.usize
                             << " bytes but holds " << e.csize);
    if (e.method == 8 && e.usize > e.csize * kMaxDeflateRatio + 64)
      JANUS_INPUT_ERROR(what << ": entry '" << e.name << "' declares " << e.usize
                             << " bytes from " << e.csize
                             << " compressed. Violated constraint: at most the deflate limit "
                                "of 1032:1");
    if (e.usize > limits.max_array_bytes)
      JANUS_INPUT_ERROR(what << ": entry '" << e.name << "' declares " << e.usize
                             << " bytes. Violated constraint: at most " << limits.max_array_bytes);
    total = Add(total, e.usize, what);
    if (total > limits.max_total_bytes)
      JANUS_INPUT_ERROR(what << ": entries declare " << total
                             << " bytes in all. Violated constraint: at most "
                             << limits.max_total_bytes);
    for (const auto& o : out)
      if (o.name == e.name) JANUS_INPUT_ERROR(what << ": entry '" << e.name << "' appears twice");
    out.push_back(e);
  }
  // Entries may not share bytes (overlapping entries are how small zip bombs multiply).
  std::vector<const ZipEntry*> sorted;
  for (const auto& e : out) sorted.push_back(&e);
  std::sort(sorted.begin(), sorted.end(),
            [](const ZipEntry* a, const ZipEntry* b) { return a->local < b->local; });
  for (size_t i = 1; i < sorted.size(); ++i)
    if (sorted[i]->local < sorted[i - 1]->data + sorted[i - 1]->csize)
      JANUS_INPUT_ERROR(what << ": zip entries '" << sorted[i - 1]->name << "' and '"
                             << sorted[i]->name << "' overlap");
  return out;
}

std::string KeyOf(std::string name) {
  if (name.size() > 4 && name.compare(name.size() - 4, 4, ".npy") == 0)
    name.resize(name.size() - 4);
  return name;
}

NpyArray ReadEntry(const std::string& b, const ZipEntry& e, const std::string& file,
                   const NpzLimits& limits) {
  const std::string what = file + ":" + e.name;
  const std::string key = KeyOf(e.name);
  // The NPY header must need exactly the declared bytes, and pass the caller's check.
  auto check = [&](const std::string& prefix) {
    NpyArray header;
    uint64_t data_bytes = 0;
    const size_t start = ParseNpyHeader(prefix, what, &header, &data_bytes);
    if (start + data_bytes != e.usize)
      JANUS_INPUT_ERROR(what << ": NPY header needs " << start + data_bytes
                             << " bytes, the zip entry declares " << e.usize);
    if (limits.check_header) limits.check_header(key, header);
  };
  std::string npy;
  if (e.method == 0) {
    npy = b.substr(e.data, e.csize);
    check(npy.substr(0, std::min<size_t>(npy.size(), kMaxNpyHeader + 12)));
  } else if (e.method == 8) {
    npy = Inflate(b.substr(e.data, e.csize), e.usize, what, check);
  } else {
    JANUS_INPUT_ERROR(file << ": entry '" << e.name << "' uses zip method " << e.method
                           << " (supported: stored, deflate)");
  }
  return ParseNpy(npy, what);
}

}  // namespace

std::map<std::string, NpyArray> ReadNpz(const fs::path& path, const NpzLimits& limits) {
  return ParseNpz(ReadFile(path), path.string(), limits);
}

std::map<std::string, NpyArray> ParseNpz(const std::string& b, const std::string& what,
                                         const NpzLimits& limits) {
  std::map<std::string, NpyArray> out;
  for (const auto& e : ReadZipDirectory(b, what, limits)) {
    const std::string key = KeyOf(e.name);
    if (out.count(key)) JANUS_INPUT_ERROR(what << ": array '" << key << "' appears twice");
    out[key] = ReadEntry(b, e, what, limits);
  }
  return out;
}

std::map<std::string, std::string> ReadZipEntries(const std::string& b, const std::string& what,
                                                  const NpzLimits& limits,
                                                  const std::function<bool(const std::string& name)>& wanted) {
  std::map<std::string, std::string> out;
  for (const auto& e : ReadZipDirectory(b, what, limits)) {
    if (!wanted(e.name)) continue;
    if (e.method == 0)
      out[e.name] = b.substr(e.data, e.csize);
    else if (e.method == 8)
      out[e.name] = Inflate(b.substr(e.data, e.csize), e.usize, what + ":" + e.name, [](const std::string&) {});
    else
      JANUS_INPUT_ERROR(what << ": entry '" << e.name << "' uses zip method " << e.method
                             << " (supported: stored, deflate)");
  }
  return out;
}

NpyArray ReadNpzArray(const fs::path& path, const std::string& name, const NpzLimits& limits) {
  const std::string b = ReadFile(path);
  const auto entries = ReadZipDirectory(b, path.string(), limits);
  std::string keys;
  for (const auto& e : entries) {
    if (KeyOf(e.name) == name) return ReadEntry(b, e, path.string(), limits);
    keys += (keys.empty() ? "" : ", ") + KeyOf(e.name);
  }
  JANUS_INPUT_ERROR(path.string() << ": no array '" << name << "' (has: " << keys << ")");
}

void WriteNpz(const fs::path& path, const std::vector<std::pair<std::string, NpyArray>>& arrays,
              bool compress) {
  std::string zip, cd;
  auto put16 = [](std::string& s, uint16_t v) { s.append(reinterpret_cast<const char*>(&v), 2); };
  auto put32 = [](std::string& s, uint32_t v) { s.append(reinterpret_cast<const char*>(&v), 4); };
  for (const auto& [key, array] : arrays) {
    const std::string name = key + ".npy";
    const std::string npy = SerializeNpy(array);
    const std::string body = compress ? Deflate(npy) : npy;
    if (npy.size() >= 0xffffffffu || zip.size() + body.size() >= 0xffffffffu)
      JANUS_FAILURE(path.string() << ": NPZ larger than 4 GiB is not supported by the writer");
    const uint32_t crc = crc32(0, reinterpret_cast<const Bytef*>(npy.data()), npy.size());
    const uint32_t offset = static_cast<uint32_t>(zip.size());
    const uint16_t method = compress ? 8 : 0;
    put32(zip, 0x04034b50); put16(zip, 20); put16(zip, 0); put16(zip, method);
    put16(zip, 0); put16(zip, 0x21);  // time, date (1980-01-01): reproducible bytes
    put32(zip, crc); put32(zip, body.size()); put32(zip, npy.size());
    put16(zip, name.size()); put16(zip, 0);
    zip += name;
    zip += body;
    put32(cd, 0x02014b50); put16(cd, 20); put16(cd, 20); put16(cd, 0); put16(cd, method);
    put16(cd, 0); put16(cd, 0x21); put32(cd, crc); put32(cd, body.size()); put32(cd, npy.size());
    put16(cd, name.size()); put16(cd, 0); put16(cd, 0); put16(cd, 0); put16(cd, 0);
    put32(cd, 0); put32(cd, offset);
    cd += name;
  }
  const uint32_t cd_offset = static_cast<uint32_t>(zip.size());
  zip += cd;
  put32(zip, 0x06054b50); put16(zip, 0); put16(zip, 0);
  put16(zip, arrays.size()); put16(zip, arrays.size());
  put32(zip, cd.size()); put32(zip, cd_offset); put16(zip, 0);
  WriteFileAtomic(path, zip);
}

}  // namespace janus
