#pragma once
// Readable views of gain sets for the engineer (hfc-design gains verify | show | diff).
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "common/json.hpp"
#include "design/gain_set_reach_time.hpp"
#include "flight/gain_set.hpp"

namespace hfc {

/// The loader's verdict and, for a sound file, its embedded validation summary;
/// with `rederived`, the time-to-ring-1 check re-derived from the file and
/// whether it agrees with the sealed one.
std::string gain_set_verify_text(const std::string& path, const flight::GainSetLoad& load, const ReachTimeRecheck* rederived = nullptr);
/// The same verdict for programs (`gains verify --json`; fields in
/// docs/gain-set.md, schema "hfc.gain_set_verdict/1"). `airframe`: the model
/// file a binding was judged against ("" for none) and `binding_error` its
/// refusal ("" when bound). With `rederived`: `rederived` {`check`, `certified`,
/// `bound_s`, `worst_start`, `sealed`, `agrees`}; a disagreement makes the verdict "refused".
nlohmann::json gain_set_verify_json(const std::string& path, const flight::GainSetLoad& load, const std::string& airframe = "",
                                    const std::string& binding_error = "", const ReachTimeRecheck* rederived = nullptr);
/// Per vehicle: per subsystem gains, gamma, K_p; formation partition and per label entry counts and margins; supervisor size.
std::string gain_set_show_text(const flight::GainSet& g);
/// What changed from a to b: every field of the vehicles' content tree (a
/// number with its relative change, a packed table as how many values moved
/// and by how much at most), the provenance apart, and which validation
/// figures moved. `content_a`, `content_b`: the files' "content" members
/// (the loaded sets a, b came from them).
struct GainSetDiff {
  struct Change {
    std::string path, what;
  };
  struct Check {
    std::string kind;  ///< "new", "moved" or "dropped"
    std::string check, a, b;  ///< the figure in a and in b ("" where absent)
  };
  std::string digest_a, digest_b;
  std::vector<Change> gains, provenance;
  std::vector<Check> checks;
};
GainSetDiff gain_set_diff(const flight::GainSet& a, const flight::GainSet& b, const common::json::Value& content_a,
                          const common::json::Value& content_b);
std::string gain_set_diff_text(const GainSetDiff& d);
/// `gains diff --json` (schema "hfc.gain_set_diff/1", docs/gain-set.md).
nlohmann::json gain_set_diff_json(const GainSetDiff& d);
/// `gains show --json` (schema "hfc.gain_set_summary/1", docs/gain-set.md).
nlohmann::json gain_set_show_json(const flight::GainSet& g);

}  // namespace hfc
