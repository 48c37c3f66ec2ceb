#pragma once
// Readable views of gain sets for the engineer (hfc-design gains verify | show | diff).
#include <string>

#include "flight/gain_set.hpp"

namespace hfc {

/// The loader's verdict and, for a sound file, its embedded validation summary.
std::string gain_set_verify_text(const std::string& path, const flight::GainSetLoad& load);
/// Per vehicle: per subsystem gains, gamma, K_p; formation partition and per label entry counts and margins; supervisor size.
std::string gain_set_show_text(const flight::GainSet& g);
/// What changed from a to b, entry by entry with the relative change, and which validation figures moved.
std::string gain_set_diff_text(const flight::GainSet& a, const flight::GainSet& b);

}  // namespace hfc
