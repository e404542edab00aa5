// SPDX-License-Identifier: MIT
#include "grainflow/core/memory.hpp"

#include <cstdint>
#include <cstdlib>  // defines __GLIBC__ on glibc systems
#include <fstream>
#include <string>

#if defined(__GLIBC__)
#include <malloc.h>
#include <sys/mman.h>
#endif

namespace grainflow {

namespace {

#if defined(__GLIBC__)
/// The heap's virtual reservation: the frames, band-pass buffers and track tables of a job live in it.
constexpr std::size_t kHeapReserveBytes = std::size_t{512} << 20;
constexpr std::uintptr_t kHugePageBytes = std::uintptr_t{2} << 20;

/// The [heap] mapping of this process, from /proc/self/maps; false if there is none.
bool heap_range(std::uintptr_t& lo, std::uintptr_t& hi) {
  std::ifstream maps("/proc/self/maps");
  std::string line;
  while (std::getline(maps, line)) {
    if (line.size() < 6 || line.compare(line.size() - 6, 6, "[heap]") != 0) continue;
    const auto dash = line.find('-');
    lo = std::stoull(line.substr(0, dash), nullptr, 16);
    hi = std::stoull(line.substr(dash + 1), nullptr, 16);
    return hi > lo;
  }
  return false;
}

/// Extends the heap by kHeapReserveBytes of untouched address space and asks the kernel for transparent huge
/// pages there (THP in "madvise" mode, Debian's default). A 2000 x 830 float frame is 1,620 pages of 4 kB, each
/// a page fault at its first touch, about 10 us of CPU on this project's virtual machines: 11,900 faults and a
/// fifth of a 20-frame `grainflow track` job (docs/BENCHMARKS.md, "huge pages"). glibc's own switch for this
/// (the glibc.malloc.hugetlb tunable) is read only from the environment at start-up.
void advise_huge_pages_on_heap() {
  mallopt(M_TOP_PAD, static_cast<int>(kHeapReserveBytes));
  // Beyond the top of the start-up heap, so sbrk grows it by the pad; volatile, or the compiler drops the pair.
  void* volatile grow = std::malloc(1 << 20);
  std::free(grow);        // kept: trimming is off (M_TRIM_THRESHOLD above)
  mallopt(M_TOP_PAD, 0);  // later growth as usual
  std::uintptr_t lo = 0, hi = 0;
  if (!heap_range(lo, hi)) return;
  lo = (lo + kHugePageBytes - 1) & ~(kHugePageBytes - 1);
  if (hi > lo) ::madvise(reinterpret_cast<void*>(lo), hi - lo, MADV_HUGEPAGE);  // advice: failure is harmless
}
#endif

}  // namespace

void retain_freed_memory() {
#if defined(__GLIBC__)
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
  // 32 MiB is glibc's upper bound on 64-bit systems (a larger value is refused, and the default of 128 kB, raised
  // dynamically, stayed in force): larger blocks, rare, are mapped on their own.
  mallopt(M_MMAP_THRESHOLD, 32 << 20);
  advise_huge_pages_on_heap();
#endif
}

}  // namespace grainflow
