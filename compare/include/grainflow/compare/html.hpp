// SPDX-License-Identifier: MIT
#pragma once
// Pieces of the self-contained (offline) HTML reports: text escaping and figures embedded as data URIs.
#include <string>

namespace grainflow::compare {

/// `s` with & < > " ' replaced by their entities.
std::string html_escape(const std::string& s);
/// RFC 4648 base64 of `bytes` (for data: URIs).
std::string base64(const std::string& bytes);

}  // namespace grainflow::compare
