// Crafted NPZ files: every one must be an InputError, never a crash,
// an over-read or a huge allocation. Run under ASan (./janus test --sanitize) the
// over-reads of the old reader are reported; without it the wrapped offsets segfaulted.
#include <zlib.h>

#include <chrono>
#include <cstring>
#include <optional>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "core/error.h"
#include "core/io.h"
#include "core/npz.h"
#include "tests/test_util.h"

namespace janus {
namespace {

using testing_util::TempDir;
using ::testing::HasSubstr;

void Put16(std::string& s, uint16_t v) { s.append(reinterpret_cast<const char*>(&v), 2); }
void Put32(std::string& s, uint32_t v) { s.append(reinterpret_cast<const char*>(&v), 4); }
void Put64(std::string& s, uint64_t v) { s.append(reinterpret_cast<const char*>(&v), 8); }

std::string RawDeflate(const std::string& in) {
  z_stream z{};
  deflateInit2(&z, 9, Z_DEFLATED, -MAX_WBITS, 9, Z_DEFAULT_STRATEGY);
  std::string out(deflateBound(&z, in.size()), '\0');
  z.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(in.data()));
  z.avail_in = static_cast<uInt>(in.size());
  z.next_out = reinterpret_cast<Bytef*>(out.data());
  z.avail_out = static_cast<uInt>(out.size());
  deflate(&z, Z_FINISH);
  out.resize(z.total_out);
  deflateEnd(&z);
  return out;
}

// One zip entry as it goes into the central directory (fields written verbatim, so a
// test can lie in any of them).
struct Entry {
  std::string name = "arr_0.npy";
  uint16_t method = 0;
  std::string body;          // Bytes after the local header.
  uint32_t csize = 0, usize = 0;
  int64_t local = -1;        // -1: where the local header actually is.
  std::string extra;         // Central-directory extra field.
};

struct Zip64Eocd {
  uint64_t record_offset = 0;  // Where the locator says the ZIP64 record is (-1: real).
  bool real = true;
  uint64_t entries = 0, cd_offset = 0;
};

// Local headers + bodies, central directory, optional ZIP64 record + locator, EOCD.
std::string BuildZip(std::vector<Entry> entries, std::optional<Zip64Eocd> z64 = {},
                     uint32_t eocd_cd_offset = 0, bool fix_cd_offset = true) {
  std::string zip, cd;
  for (auto& e : entries) {
    const uint64_t here = zip.size();
    Put32(zip, 0x04034b50); Put16(zip, 20); Put16(zip, 0); Put16(zip, e.method);
    Put16(zip, 0); Put16(zip, 0x21); Put32(zip, 0); Put32(zip, e.csize); Put32(zip, e.usize);
    Put16(zip, e.name.size()); Put16(zip, 0);
    zip += e.name + e.body;
    Put32(cd, 0x02014b50); Put16(cd, 20); Put16(cd, 20); Put16(cd, 0); Put16(cd, e.method);
    Put16(cd, 0); Put16(cd, 0x21); Put32(cd, 0); Put32(cd, e.csize); Put32(cd, e.usize);
    Put16(cd, e.name.size()); Put16(cd, e.extra.size()); Put16(cd, 0); Put16(cd, 0);
    Put16(cd, 0); Put32(cd, 0);
    Put32(cd, e.local < 0 ? static_cast<uint32_t>(here) : static_cast<uint32_t>(e.local));
    cd += e.name + e.extra;
  }
  const uint64_t cd_offset = zip.size();
  zip += cd;
  uint16_t n16 = static_cast<uint16_t>(entries.size());
  uint32_t off32 = fix_cd_offset ? static_cast<uint32_t>(cd_offset) : eocd_cd_offset;
  if (z64) {
    const uint64_t rec = zip.size();
    Put32(zip, 0x06064b50); Put64(zip, 44); Put16(zip, 45); Put16(zip, 45);
    Put32(zip, 0); Put32(zip, 0); Put64(zip, z64->entries); Put64(zip, z64->entries);
    Put64(zip, cd.size()); Put64(zip, z64->cd_offset ? z64->cd_offset : cd_offset);
    Put32(zip, 0x07064b50); Put32(zip, 0);
    Put64(zip, z64->real ? rec : z64->record_offset);
    Put32(zip, 1);
    n16 = 0xffff;
    off32 = 0xffffffffu;
  }
  Put32(zip, 0x06054b50); Put16(zip, 0); Put16(zip, 0); Put16(zip, n16); Put16(zip, n16);
  Put32(zip, cd.size()); Put32(zip, off32); Put16(zip, 0);
  return zip;
}

Entry Stored(const std::string& npy) {
  Entry e;
  e.body = npy;
  e.csize = e.usize = static_cast<uint32_t>(npy.size());
  return e;
}

std::string FloatNpy(int n) {
  return NpyHeaderBytes("{'descr': '<f4', 'fortran_order': False, 'shape': (" + std::to_string(n) +
                   ",), }") +
         std::string(4 * n, '\0');
}

std::string ErrorOf(const std::string& bytes, NpzLimits limits = {}) {
  TempDir tmp;
  const auto p = tmp.path() / "evil.npz";
  WriteFileAtomic(p, bytes);
  try {
    ReadNpz(p, limits);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(NpzHostile, BuilderMakesAValidFile) {
  TempDir tmp;
  WriteFileAtomic(tmp.path() / "ok.npz", BuildZip({Stored(FloatNpy(3))}));
  EXPECT_EQ(ReadNpz(tmp.path() / "ok.npz").at("arr_0").shape, std::vector<int64_t>{3});
  Entry d;
  d.method = 8;
  d.body = RawDeflate(FloatNpy(1000));
  d.csize = d.body.size();
  d.usize = FloatNpy(1000).size();
  WriteFileAtomic(tmp.path() / "d.npz", BuildZip({d}, Zip64Eocd{0, true, 1, 0}));
  EXPECT_EQ(ReadNpzArray(tmp.path() / "d.npz", "arr_0").size(), 1000);
}

// The end-of-directory record's counts must agree: a total of 0 beside the entries on the disk
// is a directory janus would read as empty while another reader lists the entries (fuzz/model
// found libtorch's reader taking the other field, session 32).
TEST(NpzHostile, EndOfDirectoryCountsThatDisagreeAreRefused) {
  const std::string ok = BuildZip({Stored(FloatNpy(3))});
  EXPECT_EQ(ErrorOf(ok), "");
  const size_t eocd = ok.rfind(std::string("PK\5\6", 4));
  ASSERT_NE(eocd, std::string::npos);
  std::string zero = ok;
  zero[eocd + 10] = 0;  // The total count, low byte: 1 -> 0.
  EXPECT_THAT(ErrorOf(zero), HasSubstr("one disk, whose entries are all of them"));
  std::string disk = ok;
  disk[eocd + 4] = 7;  // The number of this disk.
  EXPECT_THAT(ErrorOf(disk), HasSubstr("on disk 7"));
}

TEST(NpzHostile, Zip64RecordOffsetThatWrapsIsRefused) {
  // The locator points the ZIP64 record at 2^64 - 16: z64 + 56 wrapped past the check.
  EXPECT_THAT(ErrorOf(BuildZip({Stored(FloatNpy(3))}, Zip64Eocd{~uint64_t{0} - 15, false, 1, 0})),
              HasSubstr("bad ZIP64 end of central directory"));
}

TEST(NpzHostile, Zip64DirectoryOffsetAndEntryCountAreBounded) {
  EXPECT_THAT(ErrorOf(BuildZip({Stored(FloatNpy(3))}, Zip64Eocd{0, true, 1, ~uint64_t{0} - 20})),
              HasSubstr("corrupt zip central directory"));
  EXPECT_THAT(ErrorOf(BuildZip({Stored(FloatNpy(3))}, Zip64Eocd{0, true, ~uint64_t{0}, 0})),
              HasSubstr("more than the file can hold"));
}

TEST(NpzHostile, Zip64LocalOffsetThatWrapsIsRefused) {
  Entry e = Stored(FloatNpy(3));
  e.local = 0xffffffff;
  Put16(e.extra, 0x0001);
  Put16(e.extra, 8);
  Put64(e.extra, ~uint64_t{0} - 10);  // local + 30 wrapped past the check
  EXPECT_THAT(ErrorOf(BuildZip({e})), HasSubstr("corrupt zip local header"));
}

TEST(NpzHostile, Zip64SizeThatWrapsIsRefused) {
  Entry e = Stored(FloatNpy(3));
  e.csize = 0xffffffff;
  Put16(e.extra, 0x0001);
  Put16(e.extra, 8);
  Put64(e.extra, ~uint64_t{0} - 60);  // data + csize wrapped past the check
  EXPECT_THAT(ErrorOf(BuildZip({e})), HasSubstr("truncated entry"));
}

TEST(NpzHostile, ShortZip64ExtraFieldIsNotReadPastItsEnd) {
  Entry e = Stored(FloatNpy(3));
  e.usize = e.csize = 0xffffffff;
  Put16(e.extra, 0x0001);
  Put16(e.extra, 4);  // claims 4 bytes: too short for the two 8-byte sizes
  Put32(e.extra, 7);
  EXPECT_THAT(ErrorOf(BuildZip({e})), HasSubstr("ZIP64 extra field of 'arr_0.npy' is too short"));
  Entry f = Stored(FloatNpy(3));
  Put16(f.extra, 0x0001);
  Put16(f.extra, 200);  // runs past the extra field (and the file)
  EXPECT_THAT(ErrorOf(BuildZip({f})), HasSubstr("runs past its end"));
}

TEST(NpzHostile, ShapeProductOverflowIsRefused) {
  const std::string npy =
      NpyHeaderBytes("{'descr': '<f8', 'fortran_order': False, 'shape': (4294967296, 4294967296, 2), }");
  EXPECT_THAT(ErrorOf(BuildZip({Stored(npy)})), HasSubstr("overflows"));
  EXPECT_THROW(ParseNpy(npy, "x.npy"), InputError);
  EXPECT_THROW(ParseNpy(NpyHeaderBytes("{'descr': '<f4', 'fortran_order': False, 'shape': "
                                  "(99999999999999999999,), }"),
                        "x.npy"),
               InputError);
}

TEST(NpzHostile, UnknownDtypeDescrIsAnError) {
  for (const char* d : {"<f4xyz", "<f3", "<c8", "<U10", "<M8", "|V4", "<f"}) {
    const std::string npy =
        NpyHeaderBytes(std::string("{'descr': '") + d + "', 'fortran_order': False, 'shape': (1,), }") +
        std::string(16, '\0');
    EXPECT_THROW(ParseNpy(npy, "x.npy"), InputError) << d;
  }
}

TEST(NpzHostile, DeclaredSizeBeyondTheDeflateLimitFailsBeforeAllocating) {
  // A 16 KB file that declares 3 GB uncompressed.
  Entry e;
  e.method = 8;
  e.body = RawDeflate(std::string(16000, 'x')) + std::string(16000, 'y');
  e.csize = e.body.size();
  e.usize = 3000000000u;
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_THAT(ErrorOf(BuildZip({e})), HasSubstr("deflate limit"));
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 1.0);
}

TEST(NpzHostile, HeaderMustNeedExactlyTheDeclaredBytes) {
  // A legitimate-ratio bomb: 8 MB of zeros deflate to ~8 KB, but the header asks for 4
  // floats; refused after inflating only the header.
  std::string big = FloatNpy(4) + std::string(8 << 20, '\0');
  Entry e;
  e.method = 8;
  e.body = RawDeflate(big);
  e.csize = e.body.size();
  e.usize = big.size();
  EXPECT_THAT(ErrorOf(BuildZip({e})), HasSubstr("NPY header needs"));
  // A stored entry whose header asks for more than is there.
  const std::string full = FloatNpy(4);
  Entry s = Stored(full.substr(0, full.size() - 12));
  EXPECT_THAT(ErrorOf(BuildZip({s})), HasSubstr("NPY header needs"));
}

TEST(NpzHostile, OverlappingEntriesAreRefused) {
  // Two directory entries sharing one local header: how small zip bombs multiply.
  Entry a = Stored(FloatNpy(3));
  Entry b = a;
  b.name = "arr_0.npy";
  b.local = 0;
  std::string zip = BuildZip({a, b});
  EXPECT_THAT(ErrorOf(zip), HasSubstr("appears twice"));
  // Different names, same data.
  Entry c = a;
  c.name = "arr_1.npy";
  c.local = 0;
  std::string zip2 = BuildZip({a, c});
  EXPECT_FALSE(ErrorOf(zip2).empty());
}

TEST(NpzHostile, LimitsAndTheLayoutCheckApplyBeforeInflating) {
  const std::string npy = FloatNpy(1 << 16);
  Entry e;
  e.method = 8;
  e.body = RawDeflate(npy);
  e.csize = e.body.size();
  e.usize = npy.size();
  const std::string zip = BuildZip({e});
  NpzLimits small;
  small.max_array_bytes = 1000;
  EXPECT_THAT(ErrorOf(zip, small), HasSubstr("Violated constraint: at most 1000"));
  NpzLimits layout;
  int calls = 0;
  layout.check_header = [&](const std::string& key, const NpyArray& h) {
    ++calls;
    EXPECT_EQ(key, "arr_0");
    EXPECT_TRUE(h.bytes.empty());
    if (h.shape[0] > 100) JANUS_INPUT_ERROR("layout: too many");
  };
  EXPECT_THAT(ErrorOf(zip, layout), HasSubstr("layout: too many"));
  EXPECT_EQ(calls, 1);
  EXPECT_EQ(ErrorOf(zip), "");
}

TEST(NpzHostile, TruncationsAndBitFlipsOfAValidFileNeverCrash) {
  // Every prefix and every single-byte corruption of a small valid NPZ: an InputError or a
  // successful read, never a crash (ASan turns an over-read into a failure).
  Entry d;
  d.method = 8;
  d.body = RawDeflate(FloatNpy(8));
  d.csize = d.body.size();
  d.usize = FloatNpy(8).size();
  const std::string zip = BuildZip({Stored(FloatNpy(2)), d}, Zip64Eocd{0, true, 2, 0});
  int errors = 0;
  auto parse = [&](const std::string& z) {
    try {
      ParseNpz(z, "f.npz");
    } catch (const InputError&) {
      ++errors;
    }
  };
  for (size_t n = 0; n < zip.size(); ++n) parse(zip.substr(0, n));
  for (size_t i = 0; i < zip.size(); ++i)
    for (unsigned char v : {0x00, 0xff, 0x7f, 0x80}) {
      std::string z = zip;
      z[i] = static_cast<char>(v);
      parse(z);
    }
  EXPECT_GT(errors, static_cast<int>(zip.size()));
}

}  // namespace
}  // namespace janus
