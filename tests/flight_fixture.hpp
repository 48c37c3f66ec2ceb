#pragma once
// Gain sets and scenario runs for the flight tests. The gain sets are
// exported once per build by the CTest fixture "gainsets" (tests/CMakeLists.txt)
// into HFC_TEST_GAINSET_DIR; a test run outside CTest exports what is missing.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "design/gain_set_export.hpp"
#include "design/json_io.hpp"
#include "flight/sil_scenario.hpp"
#include "helion_fixture.hpp"

namespace hfc::testing {

inline std::string exported_gain_set(const std::string& name) {
  const std::string path = std::string(HFC_TEST_GAINSET_DIR) + "/" + name + ".json";
  if (!std::filesystem::exists(path)) {
    std::filesystem::create_directories(HFC_TEST_GAINSET_DIR);
    const GainSetSpec spec = load_gain_set_spec(data_path("gainsets/" + name + ".json"));
    const ExportResult r = export_gain_set(spec, build_gain_set_candidate(spec), path, {});
    EXPECT_TRUE(r.written) << name;
  }
  return path;
}

inline const flight::GainSet& loaded_gain_set(const std::string& name) {
  static std::map<std::string, flight::GainSet> cache;
  auto it = cache.find(name);
  if (it == cache.end()) {
    flight::GainSetLoad l = flight::load_gain_set(exported_gain_set(name));
    EXPECT_TRUE(l) << l.error;
    it = cache.emplace(name, std::move(*l.set)).first;
  }
  return it->second;
}

inline flight::Scenario scenario(const std::string& name) {
  flight::ScenarioLoad s = flight::load_scenario(data_path("scenarios/" + name + ".json"));
  EXPECT_TRUE(s.error.empty()) << s.error;
  return s.scenario;
}

inline std::string run_dir(const std::string& name) {
  const auto d = std::filesystem::temp_directory_path() / ("hfc_test_flight_" + std::to_string(::getpid())) / name;
  std::filesystem::create_directories(d);
  return d.string();
}

}  // namespace hfc::testing
