#pragma once
// The thesis's flight-test gain set (data/gainsets/flight_test_2d.json), built
// once per test binary, and helpers to make deliberately corrupted copies.
#include <functional>
#include <nlohmann/json.hpp>
#include <string>

#include "design/gain_set_export.hpp"
#include "flight/gain_set.hpp"
#include "helion_fixture.hpp"

namespace hfc::testing {

inline const GainSetSpec& flight_test_gain_set_spec() {
  static const GainSetSpec s = load_gain_set_spec(data_path("gainsets/flight_test_2d.json"));
  return s;
}

inline const GainSetCandidate& flight_test_candidate() {
  static const GainSetCandidate c = build_gain_set_candidate(flight_test_gain_set_spec());
  return c;
}

inline ExportOptions fixed_time(const std::string& utc = "2026-01-01T00:00:00Z") {
  ExportOptions o;
  o.created_utc = utc;
  return o;
}

/// The exported file text of the flight-test gain set (its checks all pass).
inline const std::string& flight_test_gain_set_text() {
  static const std::string text = [] {
    const auto& c = flight_test_candidate();
    return gain_set_document(flight_test_gain_set_spec(), c, check_gain_set_candidate(c, fixed_time()), fixed_time());
  }();
  return text;
}

/// Edits a gain-set file and recomputes both digests, as a careless (or
/// malicious) tool would: what is left must be caught by the loader's own checks.
inline std::string edit_and_reseal(const std::string& text, const std::function<void(nlohmann::json&)>& edit) {
  nlohmann::json doc = nlohmann::json::parse(text);
  edit(doc);
  doc.erase("digest");
  const auto parsed = flight::json::parse(doc.dump(-1, ' ', true));
  doc["digest"] = {{"algorithm", "sha256"},
                   {"value", flight::gain_set_digest(*parsed.value).value_or("")},
                   {"document", flight::gain_set_document_digest(*parsed.value).value_or("")}};
  return doc.dump(1);
}

/// Edits without resealing: the digests no longer match.
inline std::string edit_only(const std::string& text, const std::function<void(nlohmann::json&)>& edit) {
  nlohmann::json doc = nlohmann::json::parse(text);
  edit(doc);
  return doc.dump(1);
}

}  // namespace hfc::testing
