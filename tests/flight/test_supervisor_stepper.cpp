// The onboard supervisor stepper: follows the closed-loop supervisor, faults on
// an unexpected event without moving, and allocates nothing while stepping.
#include <gtest/gtest.h>

#include "allocation_counter.hpp"
#include "flight/supervisor_stepper.hpp"
#include "synthesis/des/decision_table.hpp"
#include "synthesis/des/formation_supervisors.hpp"

namespace hfc {
namespace {

TEST(SupervisorStepper, FollowsTheClosedLoopWithoutAllocating) {
  const formation::PolarPartition p(20, 5, 13, formation::CountConvention::Cells);
  const des::DecisionTable t = des::decision_table(des::formation_closed_loop(p));
  auto ev = [&](const std::string& n) {
    for (int e = 0; e < t.events; ++e)
      if (t.event_names[e] == n) return e;
    return -1;
  };
  int start = -1;
  for (int x : t.initial)
    if (t.state_names[x].rfind("R(4,1)|", 0) == 0) start = x;
  ASSERT_GE(start, 0);
  const int C = ev("C"), turn = ev("Ctheta+"), down = ev("Cr-"), d = ev("d(4,1>4,2)"), d2 = ev("d(4,2>3,2)");
  const long before = testing::allocations();
  flight::SupervisorStepper s(t.offset, t.edge_event, t.edge_next, t.command, t.events, start);
  const int first = s.command();
  const flight::StepResult alarm = s.step(C);
  const int after_alarm = s.command();
  const flight::StepResult cmd = s.step(after_alarm);
  const int before_wrong = s.state();
  const flight::StepResult wrong = s.step(d2);  // a detection that cannot happen here
  const int stuck = s.state();
  const flight::StepResult det = s.step(d);
  const int next_cmd = s.command();
  const flight::StepResult bad = s.step(-5);
  const long allocations = testing::allocations() - before;

  EXPECT_EQ(first, down);  // reach: C_r^-
  EXPECT_EQ(alarm, flight::StepResult::Ok);
  EXPECT_EQ(after_alarm, turn);  // the alarm is answered by the turn
  EXPECT_EQ(cmd, flight::StepResult::Ok);
  EXPECT_EQ(wrong, flight::StepResult::UnexpectedEvent);
  EXPECT_EQ(stuck, before_wrong);  // a fault does not move the supervisor
  EXPECT_EQ(det, flight::StepResult::Ok);
  EXPECT_NE(stuck, s.state());
  EXPECT_EQ(next_cmd, down);  // resumed in R(4,2)
  EXPECT_EQ(bad, flight::StepResult::BadEvent);
  EXPECT_EQ(allocations, 0);
}

TEST(DecisionTable, RejectsASupervisorWithTwoCommandsInAState) {
  const formation::PolarPartition p(20, 5, 13, formation::CountConvention::Cells);
  // S_F alone allows both C_r^- and the turn outside ring 1.
  EXPECT_THROW(des::decision_table(des::reach_keep_supervisor(p)), std::invalid_argument);
}

}  // namespace
}  // namespace hfc
