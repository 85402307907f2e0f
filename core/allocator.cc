#include "core/allocator.h"

#include <cstdlib>  // Defines __GLIBC__ where glibc is the C library.

#if defined(__GLIBC__)
#include <malloc.h>
#endif

#if defined(__SANITIZE_ADDRESS__)
#define JANUS_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define JANUS_ASAN 1
#endif
#endif

namespace janus {
namespace {
bool kept = false;
}  // namespace

void KeepFreedMemoryForReuse() {
#if defined(__GLIBC__) && !defined(JANUS_ASAN)
  constexpr int kTrimThreshold = 1 << 30;  // Return the heap's top to the kernel above 1 GB free.
  kept = mallopt(M_MMAP_MAX, 0) == 1 && mallopt(M_TRIM_THRESHOLD, kTrimThreshold) == 1;
#endif
}

bool FreedMemoryIsKeptForReuse() { return kept; }

}  // namespace janus
