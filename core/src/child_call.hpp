// SPDX-License-Identifier: MIT
#pragma once
// Runs one risky library call in a forked child with a time limit, for the few libhdf5 paths that loop or
// crash on crafted files and cannot be validated from outside (variable-length strings in the global heap).
#include <chrono>
#include <functional>
#include <string>

namespace grainflow::detail {

/// Calls `work` in a child process and returns its string. An InputError thrown in the child is rethrown
/// here with its message; a child that runs past `limit` is killed, and one that dies by a signal or exits
/// abnormally becomes an InputError naming `what`. The parent's state is never touched by `work`.
std::string call_in_child(const std::function<std::string()>& work, std::chrono::milliseconds limit,
                          const std::string& what);

}  // namespace grainflow::detail
