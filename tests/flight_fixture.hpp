#pragma once
// Gain sets and scenario runs for the flight tests, which link the flight
// library alone. The gain sets are exported once per test run by the CTest
// fixture "gainsets" (tests/CMakeLists.txt) into HFC_TEST_GAINSET_DIR.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <map>
#include <stdexcept>
#include <string>

#include "data_path.hpp"
#include "flight/sil_scenario.hpp"
#include "flight/telemetry_log.hpp"

namespace hfc::testing {

/// The exported gain set `name` (data/gainsets/NAME.json exported by the fixture).
inline std::string exported_gain_set(const std::string& name) {
  const std::string path = std::string(HFC_TEST_GAINSET_DIR) + "/" + name + ".json";
  if (!std::filesystem::exists(path))
    ADD_FAILURE() << path << " is missing: the gain sets come from the CTest fixture; run `ctest -R '^gainsets.export$'` "
                  << "in the build folder first (ctest adds it by itself to any test that needs it)";
  return path;
}

inline const flight::GainSet& loaded_gain_set(const std::string& name) {
  static std::map<std::string, flight::GainSet> cache;
  auto it = cache.find(name);
  if (it == cache.end()) {
    flight::GainSetLoad l = flight::load_gain_set(exported_gain_set(name));
    if (!l) throw std::runtime_error(l.error);  // the test fails with the loader's message
    it = cache.emplace(name, std::move(*l)).first;
  }
  return it->second;
}

inline flight::Scenario scenario(const std::string& name) {
  return flight::load_scenario(data_path("scenarios/" + name + ".json")).get();  // a refusal throws its reason
}

inline std::string run_dir(const std::string& name) {
  const auto d = std::filesystem::temp_directory_path() / ("hfc_test_flight_" + std::to_string(::getpid())) / name;
  std::filesystem::create_directories(d);
  return d.string();
}

/// The index of a telemetry log's column; a missing one fails the test (and gives 0).
inline std::size_t column(const flight::TelemetryRead& r, const std::string& name) {
  for (std::size_t i = 0; i < r.fields.size(); ++i)
    if (r.fields[i].name == name) return i;
  ADD_FAILURE() << "no column " << name;
  return 0;
}

}  // namespace hfc::testing
