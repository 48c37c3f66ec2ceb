#pragma once
// The thesis's flight-test gain set as exported by the "gainsets" CTest
// fixture, and helpers to make deliberately corrupted copies of it (flight
// library and nlohmann only: the flight tests link no design code).
#include <fstream>
#include <functional>
#include <iterator>
#include <nlohmann/json.hpp>
#include <string>

#include "common/json.hpp"
#include "flight/gain_set.hpp"
#include "flight_fixture.hpp"

namespace hfc::testing {

/// The exported file text of the flight-test gain set (its checks all pass):
/// the file the "gainsets" CTest fixture exported for this run, so the loader
/// tests read what the flight tests fly instead of each rebuilding the design.
inline const std::string& flight_test_gain_set_text() {
  static const std::string text = [] {
    std::ifstream in(exported_gain_set("flight_test_2d"), std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
  }();
  return text;
}

/// Edits a gain-set file and recomputes both digests, as a careless (or
/// malicious) tool would: what is left must be caught by the loader's own checks.
inline std::string edit_and_reseal(const std::string& text, const std::function<void(nlohmann::json&)>& edit) {
  nlohmann::json doc = nlohmann::json::parse(text);
  edit(doc);
  doc.erase("digest");
  const auto parsed = common::json::parse(doc.dump(-1, ' ', true));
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
