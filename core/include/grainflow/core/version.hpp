// SPDX-License-Identifier: MIT
// What build this is: the release version and the git revision of the source tree it was built from.
#pragma once

namespace grainflow {

/// The release version, "MAJOR.MINOR.PATCH" (CMake's project version).
inline constexpr const char* kVersion = GRAINFLOW_VERSION;

/// The git revision the library was built from: 12 hex digits, "-dirty" when tracked files had uncommitted
/// changes, or "unknown" for a tree without git. Refreshed at every build (cmake/write_revision.cmake).
const char* source_revision();

}  // namespace grainflow
