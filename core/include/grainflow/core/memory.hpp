// SPDX-License-Identifier: MIT
#pragma once

namespace grainflow {

/// Ask the C library's allocator to keep freed memory for reuse instead of returning it to the system after
/// every frame (glibc: no heap trimming, no mmap for blocks below 32 MB), and back the heap with transparent huge
/// pages where the kernel allows it (madvise), so that a frame buffer's first touch is a few faults, not 1,600.
/// Per-frame work that allocates and frees tens of MB (a CGAL triangulation of 10^5 points) otherwise pays a page fault
/// for every page of every frame: on this project's virtual machines that was half of the kinematics step's time.
/// Process-wide; call once at the start of a command, never from library code. No effect on other C libraries.
void retain_freed_memory();

}  // namespace grainflow
