#pragma once
// Runs another program (Graphviz's dot, Chromium) without a shell, so that no
// file name is ever parsed as shell syntax.
#include <string>
#include <vector>

namespace hfc::common {

/// Runs argv (argv[0] searched on PATH) with stdout to /dev/null and stderr to
/// `err_file`, and waits for it. Returns its exit status; 128 + the signal if a
/// signal ended it; -1 if it could not be started.
int run_program(const std::vector<std::string>& argv, const std::string& err_file);

}  // namespace hfc::common
