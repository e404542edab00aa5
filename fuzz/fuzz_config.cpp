// SPDX-License-Identifier: MIT
// libFuzzer target: the YAML config reader (parse, key checks, the shared blocks' readers).
#include <cstddef>
#include <cstdint>
#include <string>

#include "grainflow/core/config.hpp"
#include "grainflow/core/errors.hpp"
#include "grainflow/core/params.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace grainflow;
  try {
    const ConfigDocument doc =
        ConfigDocument::from_string(std::string(reinterpret_cast<const char*>(data), size), "fuzz.yaml");
    doc.allow_blocks({"camera", "punch", "tracking"});
    read_camera(doc);
    read_punch(doc);
    ConfigBlock b = doc.block("tracking");
    double d = 15;
    int i = 0;
    long l = 0;
    std::vector<double> v;
    b.get("diameter_px", d, 3, 1001).get("memory", i, 0, 1000).get("first", l, 0, 1e9).get("roi", v, 0, 1e6);
    b.sub("look").finish();
    b.finish();
    (void)doc.effective_yaml();
  } catch (const InputError&) {
    // bad input is expected; anything else (a crash, another exception) is a finding
  }
  return 0;
}
