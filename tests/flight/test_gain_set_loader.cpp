// The flight loader against a corpus of corrupted gain sets: each is refused
// with a message naming the file and what is wrong, none crashes, and the
// vehicle keeps flying its previous set. A sound set offered mid-mission waits
// until the vehicle is idle.
#include <gtest/gtest.h>

#include <sodium.h>

#include <functional>

#include "common/packed_array.hpp"
#include "common/read_file.hpp"
#include "flight/active_gain_set.hpp"
#include "flight/airframe.hpp"
#include "gain_set_edits.hpp"

namespace hfc::flight {

namespace json = common::json;
using common::read_file;
using common::pack_float64;
using common::unpack_float64;
namespace {

using testing::edit_and_reseal;
using testing::edit_only;
using testing::flight_test_gain_set_text;

// These tests are about content, not provenance: the vehicle takes unsigned sets (development keys).
const GainSetTrust kDevelopment{std::nullopt, true};

nlohmann::json& subsystem(nlohmann::json& d, int vehicle, int k) { return d["content"]["vehicles"][vehicle]["subsystems"][k]; }

struct Corruption {
  std::string name;
  std::function<std::string(const std::string&)> make;
  std::string expected;  ///< part of the refusal message
};

std::string replace_first(std::string s, const std::string& from, const std::string& to) {
  const auto p = s.find(from);
  EXPECT_NE(p, std::string::npos) << from;
  return p == std::string::npos ? s : s.replace(p, from.size(), to);
}

// Any value of the follower's vertex table (row-major, 2 per vertex): the 9th vertex's second component.
constexpr std::size_t kCorruptedVertexValue = 17;

// The flight test set with position hold on `axes` in every vehicle (band in m), as the export writes it.
void hold(nlohmann::json& d, const char* axes, double band) {
  for (auto& v : d["content"]["vehicles"]) {
    v["coordination"]["hold_band"] = {{"value", band}, {"unit", "m"}};
    v["coordination"]["hold_axes"] = axes;
  }
}

std::vector<Corruption> corpus() {
  return {
      {"hold_band_without_hold_axes",
       [](const std::string& t) {
         return edit_and_reseal(t, [](nlohmann::json& d) { d["content"]["vehicles"][0]["coordination"]["hold_band"] = {{"value", 1.0}, {"unit", "m"}}; });
       },
       "/content/vehicles/0/coordination/hold_axes: a hold band needs hold_axes"},
      {"heading_hold_without_its_band",
       [](const std::string& t) { return edit_and_reseal(t, [](nlohmann::json& d) { hold(d, "zh", 1.0); }); },
       "/content/vehicles/0/coordination/hold_heading_band: heading hold (\"h\") needs hold_heading_band"},
      {"heading_band_without_h",
       [](const std::string& t) {
         return edit_and_reseal(t, [](nlohmann::json& d) {
           hold(d, "z", 1.0);
           d["content"]["vehicles"][0]["coordination"]["hold_heading_band"] = {{"value", 0.3}, {"unit", "rad"}};
         });
       },
       "/content/vehicles/0/coordination/hold_heading_band: a heading band without \"h\" in hold_axes"},
      {"position_band_with_heading_hold_only",
       [](const std::string& t) {
         return edit_and_reseal(t, [](nlohmann::json& d) {
           hold(d, "h", 1.0);
           for (auto& v : d["content"]["vehicles"]) v["coordination"]["hold_heading_band"] = {{"value", 0.3}, {"unit", "rad"}};
         });
       },
       "/content/vehicles/0/coordination/hold_band: a hold band without a held position axis"},
      {"heading_band_in_degrees",
       [](const std::string& t) {
         return edit_and_reseal(t, [](nlohmann::json& d) {
           hold(d, "zh", 1.0);
           for (auto& v : d["content"]["vehicles"]) v["coordination"]["hold_heading_band"] = {{"value", 17.0}, {"unit", "deg"}};
         });
       },
       "/content/vehicles/0/coordination/hold_heading_band"},
      {"emergency_hold_band_without_hold",
       [](const std::string& t) {
         return edit_and_reseal(t, [](nlohmann::json& d) {
           d["content"]["vehicles"][0]["coordination"]["emergency_hold_band"] = {{"value", 5.0}, {"unit", "m"}};
         });
       },
       "/content/vehicles/0/coordination/emergency_hold_band: an emergency hold band needs position hold"},
      {"emergency_hold_band_negative",
       [](const std::string& t) {
         return edit_and_reseal(t, [](nlohmann::json& d) {
           hold(d, "z", 1.0);
           d["content"]["vehicles"][0]["coordination"]["emergency_hold_band"] = {{"value", -5.0}, {"unit", "m"}};
         });
       },
       "/content/vehicles/0/coordination/emergency_hold_band"},
      {"hold_axes_out_of_order",
       [](const std::string& t) { return edit_and_reseal(t, [](nlohmann::json& d) { hold(d, "zx", 1.0); }); },
       "/content/vehicles/0/coordination/hold_axes: \"zx\": expected held axes in order"},
      {"hold_band_in_feet",
       [](const std::string& t) {
         return edit_and_reseal(t, [](nlohmann::json& d) {
           hold(d, "z", 1.0);
           d["content"]["vehicles"][0]["coordination"]["hold_band"]["unit"] = "ft";
         });
       },
       "/content/vehicles/0/coordination/hold_band"},
      {"truncated_half", [](const std::string& t) { return t.substr(0, t.size() / 2); }, "not valid JSON"},
      {"truncated_to_10_bytes", [](const std::string& t) { return t.substr(0, 10); }, "not valid JSON"},
      {"truncated_last_byte", [](const std::string& t) { return t.substr(0, t.size() - 2); }, "not valid JSON"},
      {"empty", [](const std::string&) { return std::string(); }, "not valid JSON"},
      {"wrong_schema_version",
       [](const std::string& t) { return edit_and_reseal(t, [](nlohmann::json& d) { d["schema"] = "hfc.gain_set/5"; }); },
       "unsupported schema \"hfc.gain_set/5\""},
      {"reference_missing",
       [](const std::string& t) { return edit_and_reseal(t, [](nlohmann::json& d) { d["content"]["vehicles"][1]["formation"].erase("reference"); }); },
       "/content/vehicles/1/formation: missing field \"reference\""},
      {"reference_to_itself",
       [](const std::string& t) { return edit_and_reseal(t, [](nlohmann::json& d) { d["content"]["vehicles"][1]["formation"]["reference"] = "follower"; }); },
       "/content/vehicles/1/formation/reference: \"follower\": a follower cannot be its own reference"},
      {"reference_unknown",
       [](const std::string& t) { return edit_and_reseal(t, [](nlohmann::json& d) { d["content"]["vehicles"][1]["formation"]["reference"] = "f9"; }); },
       "/content/vehicles/1/formation/reference: \"f9\": no vehicle of this set"},
      {"reference_to_the_leader_by_id",  // only "leader" names the formation's leader; a leader's id is no follower
       [](const std::string& t) {
         return edit_and_reseal(t, [](nlohmann::json& d) {
           d["content"]["vehicles"][0]["id"] = "boss";
           d["content"]["vehicles"][1]["formation"]["reference"] = "boss";
         });
       },
       "/content/vehicles/1/formation/reference: \"boss\" is a leader; a reference other than \"leader\" must be a follower of the set"},
      {"reference_cycle",  // two followers, each the other's reference: neither reaches the leader
       [](const std::string& t) {
         return edit_and_reseal(t, [](nlohmann::json& d) {
           nlohmann::json second = d["content"]["vehicles"][1];
           second["id"] = "f2";
           second["formation"]["reference"] = "follower";
           d["content"]["vehicles"][1]["formation"]["reference"] = "f2";
           d["content"]["vehicles"].push_back(second);
         });
       },
       "/content/vehicles/1/formation/reference: a reference cycle: follower -> f2 -> follower"},
      {"detection_band_missing",
       [](const std::string& t) { return edit_and_reseal(t, [](nlohmann::json& d) { d["content"]["vehicles"][1]["formation"].erase("detection_band"); }); },
       "/content/vehicles/1/formation: missing field \"detection_band\""},
      {"detection_band_negative",
       [](const std::string& t) {
         return edit_and_reseal(t, [](nlohmann::json& d) { d["content"]["vehicles"][1]["formation"]["detection_band"]["value"] = -0.1; });
       },
       "detection_band/value: must be at least 0 and less than the ring width 5 m"},
      {"detection_band_a_ring_wide",
       [](const std::string& t) {
         return edit_and_reseal(t, [](nlohmann::json& d) { d["content"]["vehicles"][1]["formation"]["detection_band"]["value"] = 5.0; });
       },
       "detection_band/value: must be at least 0 and less than the ring width"},
      {"detection_band_in_feet",
       [](const std::string& t) {
         return edit_and_reseal(t, [](nlohmann::json& d) { d["content"]["vehicles"][1]["formation"]["detection_band"]["unit"] = "ft"; });
       },
       "detection_band/unit: expected unit \"m\""},
      {"nan_literal", [](const std::string& t) { return replace_first(t, "\"gamma\": {\n", "\"gamma\": {\"value\": NaN, \"x\":\n"); },
       "not valid JSON"},
      {"inf_literal", [](const std::string& t) { return replace_first(t, "\"gamma\": {\n", "\"gamma\": {\"value\": 1e999, \"x\":\n"); },
       "number out of range"},
      {"nan_resealed",  // nlohmann writes NaN as null
       [](const std::string& t) {
         return edit_and_reseal(t, [](nlohmann::json& d) { subsystem(d, 0, 1)["F"]["value"][0][3] = std::nan(""); });
       },
       "/content/vehicles/0/subsystems/1/F/value/0/3: expected a number"},
      {"nan_in_packed_vertex_values",
       [](const std::string& t) {
         return edit_and_reseal(t, [](nlohmann::json& d) {
           auto& values = d["content"]["vehicles"][1]["formation"]["vertex_table"]["values"]["data"];
           auto v = *unpack_float64(values.get<std::string>());
           v.at(kCorruptedVertexValue) = std::numeric_limits<double>::infinity();  // at(): a table too short fails here
           values = pack_float64(v);
         });
       },
       "/vertex_table/values/data: value " + std::to_string(kCorruptedVertexValue) + " is not finite"},
      {"wrong_dimensions",
       [](const std::string& t) { return edit_and_reseal(t, [](nlohmann::json& d) { subsystem(d, 0, 1)["F"]["value"][1].erase(7); }); },
       "/content/vehicles/0/subsystems/1/F/value/1: expected 8 elements, found 7"},
      {"role_in_another_unit",  // a role fixes the unit: V_xb read as body velocity u must be in m/s
       [](const std::string& t) { return edit_and_reseal(t, [](nlohmann::json& d) { subsystem(d, 0, 1)["states"][0]["unit"] = "ft/s"; }); },
       "/content/vehicles/0/subsystems/1/states/0: role \"u\" is read in m/s, but V_xb is in \"ft/s\""},
      {"unknown_role",
       [](const std::string& t) { return edit_and_reseal(t, [](nlohmann::json& d) { subsystem(d, 0, 1)["states"][2]["role"] = "roll_rate"; }); },
       "role \"roll_rate\" of omega_xb is not a known role"},
      {"airframe_digest_not_hex",
       [](const std::string& t) {
         return edit_and_reseal(t, [](nlohmann::json& d) { d["content"]["vehicles"][0]["airframe"]["model_digest"] = "helion"; });
       },
       "/content/vehicles/0/airframe/model_digest: expected 64 lowercase hex digits"},
      {"duplicate_subsystem",
       [](const std::string& t) {
         return edit_and_reseal(t, [](nlohmann::json& d) { subsystem(d, 0, 1)["key"] = subsystem(d, 0, 0)["key"]; });
       },
       "/content/vehicles/0/subsystems/1/key: \"subsystem_1\" appears twice"},
      {"missing_field",
       [](const std::string& t) { return edit_and_reseal(t, [](nlohmann::json& d) { subsystem(d, 1, 0).erase("G"); }); },
       "/content/vehicles/1/subsystems/0: missing field \"G\""},
      {"unknown_field",
       [](const std::string& t) { return edit_and_reseal(t, [](nlohmann::json& d) { subsystem(d, 1, 0)["Gain"] = 1; }); },
       "/content/vehicles/1/subsystems/0/Gain: unknown field"},
      {"digest_mismatch",
       [](const std::string& t) {
         return edit_only(t, [](nlohmann::json& d) {
           auto& f = subsystem(d, 0, 0)["F"]["value"][0][0];
           f = f.get<double>() * 1.001;
         });
       },
       "its content hashes to"},  // the content digest's own message (the document digest would catch it too)
      {"creation_time_altered",
       [](const std::string& t) { return edit_only(t, [](nlohmann::json& d) { d["created_utc"] = "2020-01-01T00:00:00Z"; }); },
       "the document hashes to"},
      {"unstable_F_resealed",
       [](const std::string& t) {
         return edit_and_reseal(t, [](nlohmann::json& d) {
           auto& s = subsystem(d, 1, 1);
           const auto& B = s["B"]["value"];
           for (std::size_t i = 0; i < 2; ++i)
             for (std::size_t j = 0; j < 8; ++j) s["F"]["value"][i][j] = 10 * B[j][i].get<double>();  // positive feedback
         });
       },
       "/content/vehicles/1/subsystems/1/F: A + B F is not Hurwitz"},
      {"vertex_value_beyond_the_velocity_bound",
       [](const std::string& t) {
         return edit_and_reseal(t, [](nlohmann::json& d) {
           auto& values = d["content"]["vehicles"][1]["formation"]["vertex_table"]["values"]["data"];
           auto v = *unpack_float64(values.get<std::string>());
           v[0] = 1.5, v[1] = 0;
           values = pack_float64(v);
         });
       },
       "exceeds the velocity bound"},
      {"failed_validation_check",
       [](const std::string& t) { return edit_and_reseal(t, [](nlohmann::json& d) { d["content"]["validation"][3]["passed"] = false; }); },
       "did not pass"},
      {"blocking_supervisor",
       [](const std::string& t) {
         return edit_and_reseal(t, [](nlohmann::json& d) {
           for (auto& m : d["content"]["vehicles"][1]["formation"]["supervisor"]["marked"]) m = 0;
         });
       },
       "blocking"},
      {"supervisor_edge_out_of_range",
       [](const std::string& t) {
         return edit_and_reseal(t, [](nlohmann::json& d) { d["content"]["vehicles"][1]["formation"]["supervisor"]["edge_next"][5] = 99999; });
       },
       "edge_next/5: integer 99999 outside"},
      {"keep_crossing_outside_ring_1",
       [](const std::string& t) {
         return edit_and_reseal(t, [](nlohmann::json& d) {
           for (auto& e : d["content"]["vehicles"][1]["formation"]["supervisor"]["events"])
             if (e["kind"] == "detection" && e["from"] == -1) {
               e["to"] = 25;  // ring 2 of the 10 x 20 partition
               break;
             }
         });
       },
       "must enter a cell of ring 1"},
  };
}

// Sets the loader accepts (they agree with themselves) that the HeLion must
// not fly: each is refused when bound to the vehicle's airframe, naming the
// field. The first is the issue-13 defect: it was accepted and flown.
std::vector<Corruption> binding_corpus() {
  return {
      // Position hold added to a set exported without it: its loops were never certified.
      {"position_hold_without_its_check",
       [](const std::string& t) { return edit_and_reseal(t, [](nlohmann::json& d) { hold(d, "xyz", 1.0); }); },
       "/content/validation: the check \"coordination: position-hold loops Hurwitz (eigenvalues and Lyapunov agree)\" is missing"},
      {"position_hold_band_beyond_the_envelope",
       [](const std::string& t) {
         return edit_and_reseal(t, [](nlohmann::json& d) {
           hold(d, "z", 100.0);
           d["content"]["validation"].push_back({{"check", "coordination: position-hold loops Hurwitz (eigenvalues and Lyapunov agree)"},
                                                 {"figure", "claimed"}, {"passed", true}});
         });
       },
       "/content/vehicles/0/coordination/hold_band: 100 m of hold on "},
      {"emergency_hold_band_beyond_the_envelope",
       [](const std::string& t) {
         return edit_and_reseal(t, [](nlohmann::json& d) {
           hold(d, "z", 1.0);
           for (auto& v : d["content"]["vehicles"]) v["coordination"]["emergency_hold_band"] = {{"value", 7.0}, {"unit", "m"}};
           d["content"]["validation"].push_back({{"check", "coordination: position-hold loops Hurwitz (eigenvalues and Lyapunov agree)"},
                                                 {"figure", "claimed"}, {"passed", true}});
         });
       },
       "/content/vehicles/0/coordination/emergency_hold_band: 7 m of hold demands up to 3.5 m/s"},
      {"heading_hold_band_beyond_the_yaw_rate_envelope",
       [](const std::string& t) {
         return edit_and_reseal(t, [](nlohmann::json& d) {
           hold(d, "zh", 1.0);
           for (auto& v : d["content"]["vehicles"]) v["coordination"]["hold_heading_band"] = {{"value", 100.0}, {"unit", "rad"}};
           d["content"]["validation"].push_back({{"check", "coordination: position-hold loops Hurwitz (eigenvalues and Lyapunov agree)"},
                                                 {"figure", "claimed"}, {"passed", true}});
         });
       },
       "/content/vehicles/0/coordination/hold_heading_band: 100 rad of heading hold demands up to"},
      {"another_airframe_with_two_heave_yaw_states",
       [](const std::string& t) {
         return edit_and_reseal(t, [](nlohmann::json& d) {
           auto& s = subsystem(d, 0, 0);
           s["states"].erase(2);
           auto drop_col = [](nlohmann::json& m) { for (auto& row : m) row.erase(2); };
           s["A"]["value"].erase(2);
           drop_col(s["A"]["value"]);
           s["B"]["value"].erase(2);
           drop_col(s["C"]["value"]);
           drop_col(s["F"]["value"]);
         });
       },
       "/content/vehicles/0/subsystems/0/states: 2 states (V_zb [w], omega_zb [r]), the airframe has 3 (V_zb [w], omega_zb [r], w_zf)"},
      {"one_coupled_subsystem_for_a_two_subsystem_airframe",
       [](const std::string& t) { return edit_and_reseal(t, [](nlohmann::json& d) { d["content"]["vehicles"][0]["subsystems"].erase(1); }); },
       "/content/vehicles/0/subsystems: 1 subsystems, the airframe has 2"},
      {"renamed_state",
       [](const std::string& t) {
         return edit_and_reseal(t, [](nlohmann::json& d) { subsystem(d, 1, 1)["states"][6]["name"] = "flap_lateral"; });
       },
       "/content/vehicles/1/subsystems/1/states/6/name: \"flap_lateral\", the airframe has \"a_s\""},
      {"state_in_another_unit",  // w_zf has no role: only the airframe can tell
       [](const std::string& t) { return edit_and_reseal(t, [](nlohmann::json& d) { subsystem(d, 0, 0)["states"][2]["unit"] = "deg/s"; }); },
       "/content/vehicles/0/subsystems/0/states/2/unit: w_zf in \"deg/s\", the airframe has \"rad/s\""},
      {"state_in_another_role",
       [](const std::string& t) { return edit_and_reseal(t, [](nlohmann::json& d) { subsystem(d, 1, 1)["states"][0]["role"] = "v"; }); },
       "/content/vehicles/1/subsystems/1/states/0/role: V_xb as \"v\", the airframe has \"u\""},
      {"designed_on_another_model",
       [](const std::string& t) {
         return edit_and_reseal(t, [](nlohmann::json& d) { d["content"]["vehicles"][1]["airframe"]["model_digest"] = std::string(64, 'a'); });
       },
       "/content/vehicles/1/airframe/model_digest: the set was designed on model"},
      {"schema_1_without_model_digest",  // what earlier workbenches wrote: it verifies, but it is not flown
       [](const std::string& t) {
         return edit_and_reseal(t, [](nlohmann::json& d) {
           d["schema"] = "hfc.gain_set/1";
           for (auto& v : d["content"]["vehicles"]) {
             v.erase("airframe");
             if (v.contains("formation")) v["formation"].erase("detection_band"), v["formation"].erase("reference");
             for (auto& s : v["subsystems"]) {
               s.erase("k_p_nominal");
               for (const char* f : {"states", "inputs", "outputs"})
                 for (auto& x : s[f]) x.erase("role");
             }
           }
         });
       },
       "/schema: hfc.gain_set/1 carries no model digest"},
  };
}

const Airframe& helion() {
  static const Airframe a = [] {
    AirframeLoad l = load_airframe(testing::data_path("helion/model.json"));
    if (!l) throw std::runtime_error(l.error);
    return std::move(*l);
  }();
  return a;
}

TEST(GainSetBinding, TheExportedSetsBindToTheHelionAndItsStackCanFlyIt) {
  EXPECT_EQ(check_airframe_fits_stack(helion()), "");
  // Every set the design exports binds, its vertex tables judged cell by cell (the 3-D one too).
  for (const char* name : {"single_vehicle", "flight_test_2d", "formation_3d", "simulation_2d"}) {
    const GainSet& g = testing::loaded_gain_set(name);
    EXPECT_EQ(g.schema, kGainSetSchema) << name;
    EXPECT_EQ(bind_gain_set(g, helion()), "") << name;
    for (const auto& v : g.vehicles) EXPECT_EQ(v.model_digest, helion().model_digest) << name;
  }
}

TEST(GainSetBinding, EveryMismatchWithTheAirframeIsRefusedNamingTheFieldAndNothingIsFlown) {
  const GainSetLoad good = parse_gain_set(flight_test_gain_set_text(), "good.json");
  ASSERT_TRUE(good) << good.error;
  ActiveGainSet vehicle(helion(), kDevelopment);
  ASSERT_EQ(vehicle.offer(good, VehicleActivity::ArmedIdle).outcome, ActiveGainSet::Outcome::Applied);
  Scenario line = testing::scenario("section54_line");
  line.duration_s = 1;
  for (const Corruption& c : binding_corpus()) {
    SCOPED_TRACE(c.name);
    const GainSetLoad load = parse_gain_set(c.make(flight_test_gain_set_text()), c.name + ".json");
    ASSERT_TRUE(load) << load.error;  // the file agrees with itself
    EXPECT_NE(bind_gain_set(*load, helion()).find(c.expected), std::string::npos) << bind_gain_set(*load, helion());
    const auto offer = vehicle.offer(load, VehicleActivity::ArmedIdle);
    EXPECT_EQ(offer.outcome, ActiveGainSet::Outcome::Refused);
    EXPECT_NE(offer.message.find(c.expected), std::string::npos) << offer.message;
    EXPECT_EQ(vehicle.active()->digest, good->digest);
    // The SIL executive refuses to fly it and writes no log.
    const std::string dir = testing::run_dir("binding_" + c.name);
    EXPECT_THROW(run_scenario(line, *load, dir), std::invalid_argument);
    EXPECT_TRUE(std::filesystem::is_empty(dir));
  }
}

// Two shipped airframes: each one's set binds to its own model only.
TEST(GainSetBinding, EachShippedAirframeFliesOnlyItsOwnSets) {
  const AirframeLoad synthetic = load_airframe(testing::data_path("synthetic_coupled/model.json"));
  ASSERT_TRUE(synthetic) << synthetic.error;
  EXPECT_EQ(check_airframe_fits_stack(*synthetic), "");
  const GainSet& own = testing::loaded_gain_set("synthetic_coupled");
  EXPECT_EQ(bind_gain_set(own, *synthetic), "");
  EXPECT_NE(bind_gain_set(own, helion()).find("/content/vehicles/0/airframe/model_digest: the set was designed on model \"Synthetic"),
            std::string::npos);
  EXPECT_NE(bind_gain_set(testing::loaded_gain_set("single_vehicle"), *synthetic).find("designed on model \"NUS HeLion"),
            std::string::npos);
}

// The stack reads signals by role, not by position: any order, any split
// into subsystems within its capacity; what it cannot fly is named.
TEST(GainSetBinding, TheStackFliesAnyLayoutWithItsRolesAndNamesWhatIsMissing) {
  auto fits = [](const Airframe& a) { return check_airframe_fits_stack(a); };
  Airframe swapped = helion();  // V_xb and V_yb in the other order, the matrices permuted with them
  AirframeSubsystem& s = swapped.subsystems[1];
  std::swap(s.states[0], s.states[1]);
  s.A.row(0).swap(s.A.row(1));
  s.A.col(0).swap(s.A.col(1));
  s.B.row(0).swap(s.B.row(1));
  s.E.row(0).swap(s.E.row(1));
  s.C.col(0).swap(s.C.col(1));
  EXPECT_EQ(fits(swapped), "");
  // The names alone swapped, the matrices not: the output V_xb would then read V_yb, refused.
  Airframe relabelled = helion();
  std::swap(relabelled.subsystems[1].states[0], relabelled.subsystems[1].states[1]);
  EXPECT_NE(fits(relabelled).find("/C/0/0: output V_xb (role u) is read as the forward velocity in the heading frame"), std::string::npos)
      << fits(relabelled);
  Airframe heave_yaw_only = helion();
  heave_yaw_only.subsystems.pop_back();
  EXPECT_NE(fits(heave_yaw_only).find("no state has the role \"u\""), std::string::npos) << fits(heave_yaw_only);
  Airframe twice = helion();
  twice.subsystems[1].states[1].role = "u";
  EXPECT_NE(fits(twice).find("two states have the role \"u\""), std::string::npos) << fits(twice);
  Airframe rate_output = helion();
  rate_output.subsystems[0].outputs[1].role = "p";
  EXPECT_NE(fits(rate_output).find("output omega_zb has role \"p\""), std::string::npos) << fits(rate_output);
  Airframe no_yaw_output = helion();
  no_yaw_output.subsystems[0].outputs[1].role = "";
  EXPECT_NE(fits(no_yaw_output).find("output omega_zb has no role"), std::string::npos) << fits(no_yaw_output);
  Airframe many = helion();
  while (many.subsystems.size() <= static_cast<std::size_t>(kMaxSubsystems)) many.subsystems.push_back(helion().subsystems[0]);
  EXPECT_NE(fits(many).find("subsystems; this onboard stack flies 1 to"), std::string::npos) << fits(many);
}

TEST(GainSetBinding, TheModelDigestIgnoresDocumentationButNotNumbersOrRoles) {
  const std::string text = *read_file(testing::data_path("helion/model.json"));
  auto digest_of = [](const std::string& t) {
    const AirframeLoad l = parse_airframe(t, "edited.json");
    EXPECT_TRUE(l) << l.error;
    return l ? l->model_digest : std::string();
  };
  ASSERT_EQ(digest_of(text), helion().model_digest);
  auto edited = [&](const std::string& from, const std::string& to) {
    std::string t = text;
    const auto p = t.find(from);
    EXPECT_NE(p, std::string::npos) << from;
    return p == std::string::npos ? t : t.replace(p, from.size(), to);
  };
  EXPECT_EQ(digest_of(edited("\"title\": \"Subsystem 1", "\"title\": \"Heave: subsystem 1")), helion().model_digest);
  EXPECT_NE(digest_of(edited("-0.6821", "-0.6822")), helion().model_digest);
  EXPECT_NE(digest_of(edited("\"role\": \"w\"}", "\"role\": \"u\"}")), helion().model_digest);
  EXPECT_NE(digest_of(edited("\"servo_limit_rad\": 0.5", "\"servo_limit_rad\": 0.4")), helion().model_digest);
}

// A vehicle that holds its design station's public key takes a set only with a
// signature that key verifies; whatever it refuses, it keeps flying the set it had.
TEST(GainSetLoader, AVehicleWithAKeyTakesOnlySetsItsDesignStationSigned) {
  ASSERT_GE(sodium_init(), 0);
  auto sign = [](const std::string& text, const unsigned char* sk, const unsigned char* pk) {
    const GainSetLoad l = parse_gain_set(text, "to_sign.json");
    EXPECT_TRUE(l) << l.error;
    unsigned char sig[crypto_sign_BYTES];
    const std::string& m = l->document_digest;
    crypto_sign_detached(sig, nullptr, reinterpret_cast<const unsigned char*>(m.data()), m.size(), sk);
    char hex_pk[2 * crypto_sign_PUBLICKEYBYTES + 1], hex_sig[2 * crypto_sign_BYTES + 1];
    sodium_bin2hex(hex_pk, sizeof hex_pk, pk, crypto_sign_PUBLICKEYBYTES);
    sodium_bin2hex(hex_sig, sizeof hex_sig, sig, sizeof sig);
    nlohmann::json doc = nlohmann::json::parse(text);
    doc["signature"] = {{"algorithm", "ed25519"}, {"public_key", hex_pk}, {"value", hex_sig}};
    return doc.dump(1);
  };
  unsigned char pk[crypto_sign_PUBLICKEYBYTES], sk[crypto_sign_SECRETKEYBYTES], other_pk[crypto_sign_PUBLICKEYBYTES],
      other_sk[crypto_sign_SECRETKEYBYTES];
  crypto_sign_keypair(pk, sk);
  crypto_sign_keypair(other_pk, other_sk);
  GainSetTrust trust;
  trust.public_key.emplace();
  std::copy(pk, pk + sizeof pk, trust.public_key->begin());
  ActiveGainSet vehicle(helion(), trust);

  const GainSetLoad unsigned_set = parse_gain_set(flight_test_gain_set_text(), "unsigned.json");
  ASSERT_TRUE(unsigned_set) << unsigned_set.error;
  auto offer = vehicle.offer(unsigned_set, VehicleActivity::ArmedIdle);
  EXPECT_EQ(offer.outcome, ActiveGainSet::Outcome::Refused);
  EXPECT_NE(offer.message.find("not signed"), std::string::npos) << offer.message;
  EXPECT_EQ(vehicle.active(), nullptr);

  const GainSetLoad good = parse_gain_set(sign(flight_test_gain_set_text(), sk, pk), "signed.json");
  ASSERT_TRUE(good) << good.error;
  EXPECT_EQ(vehicle.offer(good, VehicleActivity::ArmedIdle).outcome, ActiveGainSet::Outcome::Applied);

  const std::string second = edit_and_reseal(flight_test_gain_set_text(), [](nlohmann::json& d) { d["created_utc"] = "2026-12-17T00:00:00Z"; });
  const GainSetLoad by_other = parse_gain_set(sign(second, other_sk, other_pk), "other.json");
  ASSERT_TRUE(by_other) << by_other.error;
  offer = vehicle.offer(by_other, VehicleActivity::ArmedIdle);
  EXPECT_EQ(offer.outcome, ActiveGainSet::Outcome::Refused);
  EXPECT_NE(offer.message.find("/signature/public_key"), std::string::npos) << offer.message;
  // Signed by the trusted key, then changed and resealed: the digests agree, the signature does not.
  const std::string tampered = edit_and_reseal(sign(flight_test_gain_set_text(), sk, pk), [](nlohmann::json& d) { d["created_utc"] = "2026-12-17T00:00:01Z"; });
  const GainSetLoad changed = parse_gain_set(tampered, "tampered.json");
  ASSERT_TRUE(changed) << changed.error;
  offer = vehicle.offer(changed, VehicleActivity::ArmedIdle);
  EXPECT_EQ(offer.outcome, ActiveGainSet::Outcome::Refused);
  EXPECT_NE(offer.message.find("does not verify"), std::string::npos) << offer.message;
  ASSERT_NE(vehicle.active(), nullptr);
  EXPECT_EQ(vehicle.active()->digest, good->digest);
}

TEST(GainSetLoader, AcceptsTheExportedSet) {
  const GainSetLoad good = parse_gain_set(flight_test_gain_set_text(), "good.json");
  ASSERT_TRUE(good) << good.error;
  EXPECT_EQ(good->vehicles.size(), 2u);
  EXPECT_EQ(good->schema, kGainSetSchema);
  EXPECT_GT(good->vehicle("follower")->formation->detection_band_m, 0);
}

TEST(GainSetLoader, ASchemaTwoSetLoadsWithTheThesissDetector) {
  // What the previous workbench wrote: no detection band. It is read with band 0; a /3 set must carry one.
  const std::string v2 = edit_and_reseal(flight_test_gain_set_text(), [](nlohmann::json& d) {
    d["schema"] = kGainSetSchemaV2;
    d["content"]["vehicles"][1]["formation"].erase("detection_band");
    d["content"]["vehicles"][1]["formation"].erase("reference");
  });
  const GainSetLoad old = parse_gain_set(v2, "v2.json");
  ASSERT_TRUE(old) << old.error;
  EXPECT_EQ(old->schema, kGainSetSchemaV2);
  EXPECT_EQ(old->vehicle("follower")->formation->detection_band_m, 0);
  const std::string v2_with_band = edit_and_reseal(flight_test_gain_set_text(), [](nlohmann::json& d) {
    d["schema"] = kGainSetSchemaV2;
    d["content"]["vehicles"][1]["formation"].erase("reference");
  });
  const GainSetLoad refused = parse_gain_set(v2_with_band, "v2_band.json");
  ASSERT_FALSE(refused);
  EXPECT_NE(refused.error.find("detection_band"), std::string::npos) << refused.error;
}

TEST(GainSetLoader, EveryCorruptionIsRefusedAndThePreviousSetStaysActive) {
  ActiveGainSet vehicle(helion(), kDevelopment);
  const GainSetLoad good = parse_gain_set(flight_test_gain_set_text(), "good.json");
  ASSERT_TRUE(good) << good.error;
  const std::string digest = good->digest;
  ASSERT_EQ(vehicle.offer(good, VehicleActivity::ArmedIdle).outcome, ActiveGainSet::Outcome::Applied);
  for (const Corruption& c : corpus()) {
    const std::string text = c.make(flight_test_gain_set_text());
    const GainSetLoad load = parse_gain_set(text, c.name + ".json");
    EXPECT_FALSE(load) << c.name;
    EXPECT_NE(load.error.find(c.expected), std::string::npos) << c.name << ": " << load.error;
    EXPECT_EQ(load.error.rfind(c.name + ".json: ", 0), 0u) << load.error;  // names the file
    const auto offer = vehicle.offer(load, VehicleActivity::ArmedIdle);
    EXPECT_EQ(offer.outcome, ActiveGainSet::Outcome::Refused) << c.name;
    ASSERT_NE(vehicle.active(), nullptr);
    EXPECT_EQ(vehicle.active()->digest, digest) << c.name;
    EXPECT_EQ(vehicle.last_refusal(), load.error);
  }
}

TEST(GainSetLoader, EveryFlippedByteThatChangesTheContentIsRefused) {
  // A flip is accepted only if the file still means exactly the same thing: the
  // same canonical content (e.g. the 17th digit of a double changed to another
  // decimal that rounds to the same double). Anything else must be refused.
  const std::string& good = flight_test_gain_set_text();
  const std::string meaning = json::canonical(*json::parse(good).value);
  int refused = 0, same_meaning = 0, tried = 0;
  for (std::size_t p = 0; p < good.size(); p += good.size() / 400 + 1, ++tried) {
    std::string t = good;
    t[p] = static_cast<char>(t[p] ^ 0x01);
    if (!parse_gain_set(t, "flip")) {
      ++refused;
      continue;
    }
    const auto parsed = json::parse(t);
    if (parsed.value && json::canonical(*parsed.value) == meaning) ++same_meaning;
    else ADD_FAILURE() << "accepted with byte " << p << " flipped: ..." << good.substr(p > 20 ? p - 20 : 0, 40) << "...";
  }
  EXPECT_EQ(refused + same_meaning, tried);
  EXPECT_GT(refused, 390);
  EXPECT_GE(tried, 400);
}

TEST(GainSetLoader, ASoundSetOfferedMidMissionWaitsUntilTheVehicleIsIdle) {
  const GainSetLoad first = parse_gain_set(flight_test_gain_set_text(), "first.json");
  ASSERT_TRUE(first);
  const std::string second_text = edit_and_reseal(flight_test_gain_set_text(), [](nlohmann::json& d) {
    auto& k = subsystem(d, 0, 0)["K_p"]["value"];
    k[0] = 0.6;  // still inside the box (the loader does not judge it; the design did)
  });
  const GainSetLoad second = parse_gain_set(second_text, "second.json");
  ASSERT_TRUE(second) << second.error;
  ASSERT_NE(first->digest, second->digest);

  ActiveGainSet vehicle(helion(), kDevelopment);
  EXPECT_EQ(vehicle.offer(first, VehicleActivity::Disarmed).outcome, ActiveGainSet::Outcome::Applied);
  const auto offer = vehicle.offer(second, VehicleActivity::FlyingMission);
  EXPECT_EQ(offer.outcome, ActiveGainSet::Outcome::Pending) << offer.message;
  EXPECT_EQ(vehicle.active()->digest, first->digest);  // not mid-manoeuvre
  EXPECT_FALSE(vehicle.apply_pending(VehicleActivity::FlyingMission));
  EXPECT_EQ(vehicle.active()->digest, first->digest);
  EXPECT_TRUE(vehicle.apply_pending(VehicleActivity::ArmedIdle));
  EXPECT_EQ(vehicle.active()->digest, second->digest);
  EXPECT_FALSE(vehicle.has_pending());
}

TEST(GainSetLoader, AMissingFileIsRefusedByName) {
  const GainSetLoad r = load_gain_set("/nonexistent/gains.json");
  EXPECT_FALSE(r);
  EXPECT_NE(r.error.find("/nonexistent/gains.json: cannot open"), std::string::npos) << r.error;
}


// Resealed sets that agree with themselves but must not fly on this vehicle:
// each is judged against the vehicle's own configuration (its airframe model,
// envelope, servo limit and onboard limits; judge_gain_set) and refused with
// the field named. The red-team pass found 28 of 44 such files accepted.
std::vector<Corruption> unsafe_corpus() {
  std::vector<Corruption> c;
  using J = nlohmann::json;
  auto scale_matrix = [](J& m, double k) {
    for (auto& row : m)
      for (auto& x : row) x = x.get<double>() * k;
  };
  for (int v = 0; v < 2; ++v)
    for (int k = 0; k < 2; ++k) {
      const std::string at = "/content/vehicles/" + std::to_string(v) + "/subsystems/" + std::to_string(k) + "/";
      const std::string tag = "v" + std::to_string(v) + "s" + std::to_string(k) + "_";
      auto edit = [=](std::function<void(J&)> e) {
        return [=](const std::string& t) { return edit_and_reseal(t, [&](J& d) { e(subsystem(d, v, k)); }); };
      };
      c.push_back({tag + "F_zero", edit([&](J& s) { scale_matrix(s["F"]["value"], 0); }), at});
      c.push_back({tag + "F_times_10", edit([&](J& s) { scale_matrix(s["F"]["value"], 10); }), at});
      c.push_back({tag + "F_negated", edit([&](J& s) { scale_matrix(s["F"]["value"], -1); }), at});
      c.push_back({tag + "G_times_1e6", edit([&](J& s) { scale_matrix(s["G"]["value"], 1e6); }), at + "G"});
      c.push_back({tag + "G_zero", edit([&](J& s) { scale_matrix(s["G"]["value"], 0); }), at + "G"});
      for (const double kp : {20.0, 1e6, 1e-9, -0.3, 0.0})
        c.push_back({tag + "K_p_" + std::to_string(kp), edit([=](J& s) { for (auto& x : s["K_p"]["value"]) x = kp; }), "K_p"});
      // Stable by eigenvalues, within the gain limit, but far outside the small-gain box of its stated centre.
      c.push_back({tag + "box_centre_0.01", edit([](J& s) { s["k_p_nominal"]["value"] = 0.01; }), at + "K_p: ||K_p - 0.01 I||"});
    }
  for (int v = 0; v < 2; ++v) {
    const std::string at = "/content/vehicles/" + std::to_string(v) + "/";
    const std::string tag = "v" + std::to_string(v) + "_";
    auto edit = [=](std::function<void(J&)> e) {
      return [=](const std::string& t) { return edit_and_reseal(t, [&](J& d) { e(d["content"]["vehicles"][v]); }); };
    };
    c.push_back({tag + "servo_limit_10_rad", edit([](J& x) { x["servo_limit"]["value"] = 10.0; }), at + "servo_limit"});
    c.push_back({tag + "envelope_velocity_1e308", edit([](J& x) { x["flight_envelope"]["velocity_max"]["value"] = 1e308; }), at + "flight_envelope/velocity_max"});
    c.push_back({tag + "envelope_yaw_rate_10", edit([](J& x) { x["flight_envelope"]["yaw_rate_max"]["value"] = 10.0; }), at + "flight_envelope/yaw_rate_max"});
    c.push_back({tag + "envelope_angle_3_rad", edit([](J& x) { x["flight_envelope"]["angle_max"]["value"] = 3.0; }), at + "flight_envelope/angle_max"});
    c.push_back({tag + "envelope_altitude_below_ground", edit([](J& x) { x["flight_envelope"]["altitude_min"]["value"] = -100.0; }), at + "flight_envelope/altitude_min"});
    for (const char* speed : {"circle_speed", "zigzag_speed", "ascend_rate", "descend_rate"})
      c.push_back({tag + speed + "_300", edit([=](J& x) { x["coordination"][speed]["value"] = 300.0; }), at + "coordination/" + speed});
    c.push_back({tag + "velocity_command_300", edit([](J& x) { x["coordination"]["velocity_command"]["value"][0] = 300.0; }), at + "coordination/velocity_command"});
    c.push_back({tag + "circle_radius_zero", edit([](J& x) { x["coordination"]["circle_radius"]["value"] = 0.0; }), at + "coordination/circle_radius"});
  }
  const std::string af = "/content/vehicles/1/formation/";
  auto formation = [](std::function<void(J&)> e) {
    return [=](const std::string& t) { return edit_and_reseal(t, [&](J& d) { e(d["content"]["vehicles"][1]["formation"]); }); };
  };
  c.push_back({"offset_zero", formation([](J& f) { f["desired_offset"]["value"] = {0.0, 0.0, 0.0}; }), af + "desired_offset"});
  c.push_back({"offset_1e6", formation([](J& f) { f["desired_offset"]["value"] = {1e6, 0.0, 0.0}; }), af + "desired_offset"});
  c.push_back({"tau_d_1e-12", formation([](J& f) { f["tau_d"]["value"] = 1e-12; }), af + "tau_d"});
  c.push_back({"tau_d_100", formation([](J& f) { f["tau_d"]["value"] = 100.0; }), af + "tau_d"});
  c.push_back({"detection_band_4m", formation([](J& f) { f["detection_band"]["value"] = 4.0; }), af + "detection_band"});  // under a ring, over the limit
  c.push_back({"smoothing_1e-12", formation([](J& f) { f["smoothing_time"]["value"] = 1e-12; }), af + "smoothing_time"});
  c.push_back({"velocity_bound_300", formation([](J& f) { f["velocity_bound"]["v_max"]["value"] = 300.0; }), af + "velocity_bound"});
  for (const double k : {10.0, 1e6})
    c.push_back({"vertex_values_times_" + std::to_string(k), formation([=](J& f) {
                   std::vector<double> x = *unpack_float64(f["vertex_table"]["values"]["data"].get<std::string>());
                   for (double& y : x) y *= k;
                   f["vertex_table"]["values"]["data"] = pack_float64(x);
                 }),
                 "vertex"});
  // Within the velocity bound, but not the cell conditions (Corollaries 2-3) the table claims.
  auto vertex_values = [&](std::function<void(std::vector<double>&)> e) {
    return formation([=](J& f) {
      std::vector<double> x = *unpack_float64(f["vertex_table"]["values"]["data"].get<std::string>());
      e(x);
      f["vertex_table"]["values"]["data"] = pack_float64(x);
    });
  };
  const std::string cells = af + "vertex_table: cell ";
  c.push_back({"vertex_values_zeroed", vertex_values([](std::vector<double>& x) { std::fill(x.begin(), x.end(), 0.0); }), cells});
  c.push_back({"vertex_values_negated", vertex_values([](std::vector<double>& x) { for (double& y : x) y = -y; }), cells});
  c.push_back({"vertex_values_halved_margin_kept", vertex_values([](std::vector<double>& x) { for (double& y : x) y *= 0.5; }), "states a margin"});
  c.push_back({"vertex_entries_reversed", vertex_values([](std::vector<double>& x) {
                 std::vector<double> r(x.size());
                 const std::size_t block = 4 * 2, n = x.size() / block;
                 for (std::size_t e = 0; e < n; ++e) std::copy_n(x.begin() + static_cast<long>((n - 1 - e) * block), block, r.begin() + static_cast<long>(e * block));
                 x = r;
               }),
               cells});
  c.push_back({"vertex_margins_inflated", formation([](J& f) {
                 std::vector<double> m = *unpack_float64(f["vertex_table"]["margin"]["data"].get<std::string>());
                 for (double& y : m) y *= 10;
                 f["vertex_table"]["margin"]["data"] = pack_float64(m);
               }),
               "states a margin"});
  c.push_back({"labels_r_plus_and_minus_swapped", formation([](J& f) {
                 for (auto& l : f["labels"]) l = l == "Cr+" ? "Cr-" : l == "Cr-" ? "Cr+" : l;
               }),
               cells});
  c.push_back({"validation_replaced_by_one_invented_check", [](const std::string& t) {
                 return edit_and_reseal(t, [](J& d) {
                   d["content"]["validation"] = J::array({{{"check", "everything: fine"}, {"figure", "trust me"}, {"passed", true}}});
                 });
               },
               "/content/validation: the check \"airframe: the onboard stack can fly this model (sizes and roles)\" is missing"});
  c.push_back({"validation_without_the_nonblocking_check", [](const std::string& t) {
                 return edit_and_reseal(t, [](J& d) {
                   auto& v = d["content"]["validation"];
                   for (std::size_t i = 0; i < v.size(); ++i)
                     if (v[i]["check"] == "supervisor: nonblocking") v.erase(i);
                 });
               },
               "\"supervisor: nonblocking\" is missing"});
  return c;
}

// The 3-D table (Theorems 6-7, exact facet margins) is judged the same way.
TEST(GainSetJudgement, AThreeDimensionalTableIsJudgedCellByCell) {
  const std::string text = *read_file(testing::exported_gain_set("formation_3d"));
  for (const double k : {0.0, -1.0}) {
    const std::string edited = edit_and_reseal(text, [&](nlohmann::json& d) {
      for (auto& v : d["content"]["vehicles"])
        if (v["role"] == "follower") {
          auto& data = v["formation"]["vertex_table"]["values"]["data"];
          std::vector<double> x = *unpack_float64(data.get<std::string>());
          for (double& y : x) y *= k;
          data = pack_float64(x);
        }
    });
    const GainSetLoad load = parse_gain_set(edited, "3d.json");
    ASSERT_TRUE(load) << load.error;
    const std::string why = bind_gain_set(*load, helion());
    EXPECT_NE(why.find("/formation/vertex_table: cell R"), std::string::npos) << k << ": " << why;
  }
}

// A chain: follower k deep commands its reference's velocity plus its field,
// up to the leader's fastest speed plus k x the bound. The shipped column
// (0.5 m/s, 1 m/s leader, four deep: 3 m/s) binds. Without its height hold (so
// that the hold's demand check does not refuse first), a 1.6 m/s circle would
// have the fourth follower command 3.6 m/s, beyond the envelope's 3.5 m/s, and
// lengthening the chain by one (f5 behind f4) 3.5 m/s, not below it: the
// vehicle refuses either naming the follower, though every vertex value is
// within the bound.
TEST(GainSetJudgement, AChainTooDeepForTheEnvelopeIsRefused) {
  const std::string text = *read_file(testing::exported_gain_set("column_4_chain"));
  const GainSetLoad good = parse_gain_set(text, "chain.json");
  ASSERT_TRUE(good) << good.error;
  EXPECT_EQ(bind_gain_set(*good, helion()), "");
  auto without_hold = [](nlohmann::json& d) {
    for (auto& v : d["content"]["vehicles"]) v["coordination"].erase("hold_axes"), v["coordination"].erase("hold_band");
  };
  const GainSetLoad faster = parse_gain_set(edit_and_reseal(text, [&](nlohmann::json& d) {
                                              without_hold(d);
                                              for (auto& v : d["content"]["vehicles"]) v["coordination"]["circle_speed"]["value"] = 1.6;
                                            }),
                                            "faster.json");
  ASSERT_TRUE(faster) << faster.error;
  EXPECT_NE(bind_gain_set(*faster, helion()).find("/content/vehicles/4/formation/velocity_bound: a follower 4 deep in its chain commands up to 3.6 m/s"),
            std::string::npos)
      << bind_gain_set(*faster, helion());
  const GainSetLoad longer = parse_gain_set(edit_and_reseal(text, [&](nlohmann::json& d) {
                                              without_hold(d);
                                              nlohmann::json f5 = d["content"]["vehicles"][4];
                                              f5["id"] = "f5";
                                              f5["formation"]["reference"] = "f4";
                                              d["content"]["vehicles"].push_back(f5);
                                            }),
                                            "longer.json");
  ASSERT_TRUE(longer) << longer.error;
  EXPECT_EQ(chain_depth(*longer, *longer->vehicle("f5")), 5);
  EXPECT_EQ(chain_depth(*longer, *longer->vehicle("leader")), 0);
  EXPECT_NE(bind_gain_set(*longer, helion()).find("/content/vehicles/5/formation/velocity_bound: a follower 5 deep in its chain commands up to 3.5 m/s"),
            std::string::npos)
      << bind_gain_set(*longer, helion());
}

TEST(GainSetJudgement, EveryResealedUnsafeSetIsRefusedAgainstTheVehiclesOwnConfiguration) {
  const auto corpus = unsafe_corpus();
  ASSERT_GE(corpus.size(), 50u);
  int loader = 0, judged = 0;
  for (const Corruption& c : corpus) {
    SCOPED_TRACE(c.name);
    const GainSetLoad load = parse_gain_set(c.make(flight_test_gain_set_text()), c.name + ".json");
    // Either the loader refuses it on its own checks, or the vehicle does on its configuration; never flown.
    const std::string why = load ? bind_gain_set(*load, helion()) : load.error;
    EXPECT_FALSE(why.empty()) << "accepted";
    EXPECT_NE(why.find(load ? c.expected : std::string()), std::string::npos) << why;
    ++(load ? judged : loader);
  }
  std::cout << corpus.size() << " unsafe sets: " << loader << " refused by the loader's own checks, " << judged
            << " by the vehicle's configuration\n";
  EXPECT_GE(judged, 40);  // most agree with themselves: only the vehicle's own numbers catch them
  EXPECT_EQ(bind_gain_set(*parse_gain_set(flight_test_gain_set_text(), "good.json"), helion()), "");  // the sound set binds
}

}  // namespace
}  // namespace hfc::flight
