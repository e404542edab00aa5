// SPDX-License-Identifier: MIT
#pragma once
// gnuplot by fork/exec (an argument vector, never a shell line): the report's and the reproduction study's plots.
#include <filesystem>
#include <string>

namespace grainflow::compare {

/// Run gnuplot on `script` in `dir` (saved as dir/<name>.gp for the reader to redraw); throws
/// std::runtime_error with gnuplot's messages if it fails (and says how to install it when it is missing).
void run_gnuplot(const std::filesystem::path& dir, const std::string& name, const std::string& script);

/// The same plot `body` drawn twice, as dir/<id>.png (pngcairo) and dir/<id>.svg, so that both show one figure;
/// the script is kept as dir/<id>.gp.
void plot_png_svg(const std::filesystem::path& dir, const std::string& id, int width, int height,
                  const std::string& body);

}  // namespace grainflow::compare
