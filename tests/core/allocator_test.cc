#include "core/allocator.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <cstring>

#if defined(__GLIBC__)
#include <malloc.h>
#endif

#if defined(__SANITIZE_ADDRESS__)
#define JANUS_TEST_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define JANUS_TEST_ASAN 1
#endif
#endif

namespace janus {
namespace {

TEST(Allocator, LargeBlocksComeFromTheHeapAndAreReusedOnceFreedMemoryIsKept) {
#if !defined(__GLIBC__)
  GTEST_SKIP() << "not glibc: KeepFreedMemoryForReuse is a no-op";
#elif defined(JANUS_TEST_ASAN)
  GTEST_SKIP() << "AddressSanitizer's allocator: KeepFreedMemoryForReuse is a no-op";
#else
  KeepFreedMemoryForReuse();
  ASSERT_TRUE(FreedMemoryIsKeptForReuse());
  constexpr size_t kBlock = 96u << 20;  // Above glibc's largest default mmap threshold (32 MB).
  const size_t mapped_before = mallinfo2().hblks;  // Blocks served by their own mmap.
  auto allocate_touch = [] {
    void* p = std::malloc(kBlock);
    if (p) std::memset(p, 1, kBlock);
    return p;
  };
  void* p = allocate_touch();
  ASSERT_NE(p, nullptr);
  EXPECT_EQ(mallinfo2().hblks, mapped_before) << "the 96 MB block was served by mmap";
  std::free(p);
  // Freed, its pages stay in the heap (below the 1 GB trim threshold)...
  const size_t heap = mallinfo2().arena;
  EXPECT_GE(heap, kBlock);
  // ... and the next block of the same size takes them: the heap does not grow.
  void* q = allocate_touch();
  ASSERT_NE(q, nullptr);
  EXPECT_EQ(mallinfo2().arena, heap);
  EXPECT_EQ(mallinfo2().hblks, mapped_before);
  std::free(q);
#endif
}

}  // namespace
}  // namespace janus
