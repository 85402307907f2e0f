// How janus asks glibc's malloc to treat large blocks.
#pragma once

namespace janus {

// Keeps freed memory in the process for reuse instead of handing it back to the kernel.
// By default glibc serves every block above its mmap threshold (at most 32 MB) with a fresh
// mmap and unmaps it on free. A training step of `janus train features` allocates
// activations and gradients of 20-200 MB each, so each step the kernel faulted in and
// zeroed every page of them again. Disabling mmap for the main heap and raising the trim
// threshold to 1 GB lets the next step reuse those pages. On the 2-core VM the keypoint
// recipe runs 2.1 times as fast, with byte-identical weights and a peak resident set 2 %
// larger (docs/performance.md). Results do not depend on it: only where blocks live changes.
// Called once at the start of main(); a no-op without glibc and under AddressSanitizer, whose
// allocator is its own.
void KeepFreedMemoryForReuse();

// True once KeepFreedMemoryForReuse() has set glibc's parameters (false where it is a no-op).
bool FreedMemoryIsKeptForReuse();

}  // namespace janus
