#include <gtest/gtest.h>

#include "synthesis/des/export.hpp"
#include "analysis/des_verification.hpp"
#include "synthesis/des/formation_supervisors.hpp"

namespace hfc::des {
namespace {

TEST(Export, JsonRoundTripKeepsTheLanguage) {
  const formation::PolarPartition p(20, 5, 13, formation::CountConvention::Cells);
  const Automaton sc = collision_supervisor(p);
  const Automaton back = automaton_from_json(to_json(sc));
  EXPECT_EQ(back.states(), sc.states());
  EXPECT_EQ(back.transitions(), sc.transitions());
  EXPECT_TRUE(language_equal(back, sc, true));
}

TEST(Export, DotMarksInitialMarkedAndUncontrollable) {
  Automaton g;
  g.add_event("go", true);
  g.add_event("alarm", false);
  const int a = g.add_state("a", true, false), b = g.add_state("b", false, true);
  g.add_transition(a, 0, b);
  g.add_transition(b, 1, a);
  const std::string dot = to_dot(g);
  EXPECT_NE(dot.find("s1 [label=\"b\", peripheries=2]"), std::string::npos) << dot;
  EXPECT_NE(dot.find("i0 -> s0"), std::string::npos);
  EXPECT_NE(dot.find("label=\"alarm\", style=dashed"), std::string::npos);
}

TEST(Export, BadAutomatonFilesNameTheItem) {
  auto error = [](const char* text) {
    try {
      automaton_from_json(nlohmann::json::parse(text));
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  const char* events = R"("events": [{"name": "go", "controllable": true}])";
  EXPECT_NE(error((std::string("{") + events + R"(, "states": [{"name": "a"}], "transitions": []})").c_str())
                .find("initial set is empty"),
            std::string::npos);
  EXPECT_NE(error(R"({"events": [{"name": "go", "controllable": true}, {"name": "go", "controllable": false}],
                      "states": [{"name": "a", "initial": true}], "transitions": []})")
                .find("event \"go\" defined twice"),
            std::string::npos);
  EXPECT_NE(error((std::string("{") + events +
                   R"(, "states": [{"name": "a", "initial": true}, {"name": "a"}], "transitions": []})").c_str())
                .find("state \"a\" defined twice"),
            std::string::npos);
  EXPECT_NE(error((std::string("{") + events +
                   R"(, "states": [{"name": "a", "initial": true}], "transitions": [[0, 3, 0]]})").c_str())
                .find("unknown event"),
            std::string::npos);
  EXPECT_NE(error((std::string("{") + events +
                   R"(, "states": [{"name": "a", "initial": true}, {"name": "b"}], "transitions": [[0, 0, 0], [0, 0, 1]]})")
                      .c_str())
                .find("nondeterminism"),
            std::string::npos);
}

}  // namespace
}  // namespace hfc::des
