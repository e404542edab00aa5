// SPDX-License-Identifier: MIT
#pragma once
// Per-frame row ranges of a FieldsTable, shared by the per-frame kinematics and the windowed flow features.
#include <string>
#include <vector>

#include "grainflow/core/errors.hpp"
#include "grainflow/kinematics/fields_io.hpp"

namespace grainflow::kinematics {

/// Rows [begin, end) of one frame.
struct FrameRows {
  long long frame;
  std::size_t begin, end;
};

/// The frames of `t` in order; throws InputError if the rows are not sorted by frame.
inline std::vector<FrameRows> frame_rows(const FieldsTable& t) {
  std::vector<FrameRows> out;
  for (std::size_t i = 0; i < t.rows();) {
    std::size_t j = i;
    while (j < t.rows() && t.frame[j] == t.frame[i]) ++j;
    if (!out.empty() && t.frame[i] < out.back().frame)
      throw InputError("fields rows are not sorted by frame (frame " + std::to_string(t.frame[i]) + ")");
    out.push_back({t.frame[i], i, j});
    i = j;
  }
  return out;
}

}  // namespace grainflow::kinematics
