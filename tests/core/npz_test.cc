#include "core/npz.h"

#include <gtest/gtest.h>

#include "core/error.h"
#include "core/io.h"
#include "tests/test_util.h"

namespace janus {
namespace {

using testing_util::TempDir;

// Written by Python's zipfile exactly as numpy.savez_compressed does (deflate entries with
// ZIP64 extra fields): arr_0 = float32 [[1, 2, 3], [4, 5, 6.5]], idx = int64 [-1, 0, 7].
const char kNumpyStyleNpz[] = "\x50\x4b\x03\x04\x2d\x00\x00\x00\x08\x00\x00\x00\x21\x00\x2d\x8e\x1c\xe8\xff\xff\xff\xff\xff\xff\xff\xff\x09\x00\x14\x00\x61\x72\x72\x5f\x30\x2e\x6e\x70\x79\x01\x00\x10\x00\x98\x00\x00\x00\x00\x00\x00\x00\x58\x00\x00\x00\x00\x00\x00\x00\x9b\xec\x17\xea\x1b\x10\xc9\xc8\x50\xc6\x50\xad\x9e\x92\x5a\x9c\x5c\xa4\x6e\xa5\xa0\x6e\x93\x66\xa2\xae\xa3\xa0\x9e\x96\x5f\x54\x52\x94\x98\x17\x9f\x5f\x94\x92\x0a\x12\x77\x4b\xcc\x29\x4e\x05\x8a\x17\x67\x24\x16\xa4\x02\xf9\x1a\x46\x3a\x0a\xc6\x9a\x3a\x0a\xb5\x0a\x64\x03\x2e\x06\x86\x06\x7b\x06\x06\x06\x07\x20\x02\xe2\x06\x20\x5e\x00\xc4\x17\x1c\x00\x50\x4b\x03\x04\x2d\x00\x00\x00\x08\x00\x00\x00\x21\x00\xaf\x8e\x8e\xa0\xff\xff\xff\xff\xff\xff\xff\xff\x07\x00\x14\x00\x69\x64\x78\x2e\x6e\x70\x79\x01\x00\x10\x00\x98\x00\x00\x00\x00\x00\x00\x00\x4c\x00\x00\x00\x00\x00\x00\x00\x9b\xec\x17\xea\x1b\x10\xc9\xc8\x50\xc6\x50\xad\x9e\x92\x5a\x9c\x5c\xa4\x6e\xa5\xa0\x6e\x93\x69\xa1\xae\xa3\xa0\x9e\x96\x5f\x54\x52\x94\x98\x17\x9f\x5f\x94\x92\x0a\x12\x77\x4b\xcc\x29\x4e\x05\x8a\x17\x67\x24\x16\xa4\x02\xf9\x1a\xc6\x3a\x9a\x3a\x0a\xb5\x0a\x14\x00\xae\xff\x50\xc0\x00\x05\xec\x50\x1a\x00\x50\x4b\x01\x02\x2d\x03\x2d\x00\x00\x00\x08\x00\x00\x00\x21\x00\x2d\x8e\x1c\xe8\x58\x00\x00\x00\x98\x00\x00\x00\x09\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x80\x01\x00\x00\x00\x00\x61\x72\x72\x5f\x30\x2e\x6e\x70\x79\x50\x4b\x01\x02\x2d\x03\x2d\x00\x00\x00\x08\x00\x00\x00\x21\x00\xaf\x8e\x8e\xa0\x4c\x00\x00\x00\x98\x00\x00\x00\x07\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x80\x01\x93\x00\x00\x00\x69\x64\x78\x2e\x6e\x70\x79\x50\x4b\x05\x06\x00\x00\x00\x00\x02\x00\x02\x00\x6c\x00\x00\x00\x18\x01\x00\x00\x00\x00";

TEST(Npz, ReadsNumpyStyleZip64Deflate) {
  TempDir tmp;
  const auto p = tmp.path() / "a.npz";
  WriteFileAtomic(p, std::string(kNumpyStyleNpz, sizeof(kNumpyStyleNpz) - 1));
  const auto all = ReadNpz(p);
  ASSERT_EQ(all.size(), 2u);
  const NpyArray& a = all.at("arr_0");
  EXPECT_EQ(a.dtype, "f4");
  EXPECT_EQ(a.shape, (std::vector<int64_t>{2, 3}));
  EXPECT_EQ(a.ToFloat(), (std::vector<float>{1, 2, 3, 4, 5, 6.5f}));
  EXPECT_EQ(all.at("idx").ToDouble(), (std::vector<double>{-1, 0, 7}));
  EXPECT_THROW(ReadNpzArray(p, "nope"), InputError);
}

TEST(Npz, RoundTripStoredAndDeflated) {
  TempDir tmp;
  const std::vector<float> f = {0.5f, -1.25f, 3e-8f, 7, 8, 9};
  const std::vector<double> d = {1.0 / 3, -2};
  const std::vector<int32_t> i = {-5, 6, 7};
  for (bool compress : {false, true}) {
    const auto p = tmp.path() / (compress ? "c.npz" : "s.npz");
    WriteNpz(p, {{"arr_0", NpyArray::FromFloat({1, 2, 3}, f.data())},
                 {"d", NpyArray::FromDouble({2}, d.data())},
                 {"i", NpyArray::FromInt32({3, 1}, i.data())}},
             compress);
    const auto all = ReadNpz(p);
    EXPECT_EQ(all.at("arr_0").shape, (std::vector<int64_t>{1, 2, 3}));
    EXPECT_EQ(all.at("arr_0").ToFloat(), f);
    EXPECT_EQ(all.at("d").ToDouble(), d);
    EXPECT_EQ(all.at("i").ToDouble(), (std::vector<double>{-5, 6, 7}));
  }
  const auto npy = tmp.path() / "x.npy";
  WriteNpy(npy, NpyArray::FromFloat({6}, f.data()));
  EXPECT_EQ(ReadNpy(npy).ToFloat(), f);
}

TEST(Npz, PickledObjectsAndOddLayoutsAreRefused) {
  // An object array as numpy writes it with allow_pickle: '|O' then a pickle stream.
  const std::string obj = NpyHeaderBytes("{'descr': '|O', 'fortran_order': False, 'shape': (1,), }") +
                          "\x80\x04\x95\x05\x00\x00\x00\x00\x00\x00\x00]\x94.";
  try {
    ParseNpy(obj, "evil.npy");
    FAIL() << "object array accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("never unpickles"), std::string::npos) << e.what();
  }
  TempDir tmp;
  NpyArray pickled;
  pickled.dtype = "O";
  pickled.shape = {1};
  pickled.bytes = {0x80, 0x04, 0x5d, 0x2e};
  WriteNpz(tmp.path() / "obj.npz", {{"arr_0", pickled}}, true);
  EXPECT_THROW(ReadNpz(tmp.path() / "obj.npz"), InputError);
  EXPECT_THROW(ParseNpy(NpyHeaderBytes("{'descr': '>f4', 'fortran_order': False, 'shape': (1,), }") + "abcd", "be"), InputError);
  EXPECT_THROW(ParseNpy(NpyHeaderBytes("{'descr': '<f4', 'fortran_order': True, 'shape': (1,), }") + "abcd", "f"), InputError);
  EXPECT_THROW(ParseNpy(NpyHeaderBytes("{'descr': '<f4', 'fortran_order': False, 'shape': (4,), }") + "abcd", "short"), InputError);
  EXPECT_THROW(ParseNpy("garbage", "g"), InputError);
  WriteFileAtomic(tmp.path() / "trunc.npz", std::string(kNumpyStyleNpz, 200));
  EXPECT_THROW(ReadNpz(tmp.path() / "trunc.npz"), InputError);
}

}  // namespace
}  // namespace janus
