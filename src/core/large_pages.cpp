// SPDX-License-Identifier: GPL-3.0-or-later
// The program's operator new: blocks of 4 MiB and more on 2 MiB boundaries, marked for transparent
// huge pages before anything touches them. Meshes, masks and volumes are arrays of tens of
// megabytes, each written once; in 4 KiB pages their first touch faulted a page at a time, which
// was two fifths of a million-vertex deformation (docs/architecture.md, "Memory"). Linked into the
// executables (the command, the benchmarks) and the Python module, whose definitions stay inside
// it (Python loads extension modules with RTLD_LOCAL); never into the libraries, which must not
// replace their host's allocator. Everything still ends in malloc and free, so memory from either
// side may be freed by the other. Not built with the sanitizers, whose own operator new checks
// the pairing of new and delete.

#if defined(__has_feature)
#if __has_feature(address_sanitizer)
#define SERPENTINE_SANITIZED 1
#endif
#endif
#if defined(__SANITIZE_ADDRESS__)
#define SERPENTINE_SANITIZED 1
#endif

#if !defined(SERPENTINE_SANITIZED)

#include <sys/mman.h>

#include <cstdlib>
#include <new>

namespace {

constexpr std::size_t kHugePage = std::size_t(2) << 20;
constexpr std::size_t kLarge = 2 * kHugePage;

void* allocate(std::size_t bytes) {
  if (bytes >= kLarge) {
    const std::size_t rounded = (bytes + kHugePage - 1) / kHugePage * kHugePage;
    if (void* p = std::aligned_alloc(kHugePage, rounded)) {
      madvise(p, rounded, MADV_HUGEPAGE);  // advice only: without huge pages it changes nothing
      return p;
    }
  }
  for (;;) {
    if (void* p = std::malloc(bytes > 0 ? bytes : 1)) return p;
    if (const std::new_handler handler = std::get_new_handler())
      handler();
    else
      throw std::bad_alloc();
  }
}

}  // namespace

void* operator new(std::size_t bytes) { return allocate(bytes); }
void* operator new[](std::size_t bytes) { return allocate(bytes); }

#endif
