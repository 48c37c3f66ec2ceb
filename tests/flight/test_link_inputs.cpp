// Link inputs the follower must not fly on (issue 14, first items): a datagram
// with a NaN or an infinity is refused by the link and counted; a leader state
// that is non-finite or stamped in the future counts as a lost link in the
// formation interface, whatever path it arrived by; the process takes only
// newer states into its link.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <limits>

#include "flight/formation_interface.hpp"
#include "flight/udp_link.hpp"
#include "flight_fixture.hpp"

namespace hfc::flight {
namespace {

TEST(UdpLink, ADatagramWithANonFiniteNumberIsRefusedAndCounted) {
  const int port = 61000 + static_cast<int>(::getpid() % 2000) * 2;  // above the ephemeral range, apart from the process test's ports
  std::string error;
  auto rx = UdpLink::open(port, error);
  ASSERT_TRUE(rx) << error;
  auto tx = UdpLink::open(port + 1, error);
  ASSERT_TRUE(tx) << error;
  const double nan = std::nan(""), inf = std::numeric_limits<double>::infinity();
  int sent_bad = 0;
  for (int field = 0; field < 7; ++field)
    for (double bad : {nan, inf, -inf}) {
      LinkMessage m;
      m.kind = LinkMessage::Kind::LeaderState;
      m.time_s = 1;
      if (field == 0) m.time_s = bad;
      else if (field <= 3) m.position[field - 1] = bad;
      else m.velocity[field - 4] = bad;
      ASSERT_TRUE(tx->send(port, m));
      ++sent_bad;
    }
  LinkMessage good;
  good.kind = LinkMessage::Kind::LeaderState;
  good.time_s = 2;
  good.position[0] = 3;
  ASSERT_TRUE(tx->send(port, good));
  std::optional<LinkMessage> got;
  for (int i = 0; i < 200 && !got; ++i) {  // loopback delivers within microseconds; bounded wait
    got = rx->receive();
    if (!got) ::usleep(1000);
  }
  ASSERT_TRUE(got) << "the good datagram never arrived";
  EXPECT_EQ(got->time_s, 2);
  EXPECT_EQ(got->position[0], 3);
  EXPECT_EQ(rx->rejected(), static_cast<std::uint64_t>(sent_bad));
  EXPECT_FALSE(rx->receive());
}

TEST(FormationInterface, ALeaderStateThatCannotBeFlownIsALostLink) {
  const FormationGains& f = *testing::loaded_gain_set("flight_test_2d").vehicle("follower")->formation;
  StateEstimate own;
  own.position << -20, 0, 10;
  auto link_after = [&](const LeaderLink& l) {
    FormationInterface fi(f, FormationOptions{});
    fi.set_offset(f.desired_offset_m);
    return fi.step(10.0, own, l);
  };
  LeaderLink ok;
  ok.received = true;
  ok.time_s = 9.98;
  ok.position << 0, 0, 10;
  const FormationInterface::Output fresh = link_after(ok);
  EXPECT_EQ(fresh.link, LinkState::Fresh);
  EXPECT_TRUE(fresh.velocity.allFinite());
  const double nan = std::nan(""), inf = std::numeric_limits<double>::infinity();
  for (double bad : {nan, inf, -inf}) {
    for (int i = 0; i < 3; ++i) {
      LeaderLink l = ok;
      l.position(i) = bad;
      const FormationInterface::Output o = link_after(l);
      EXPECT_EQ(o.link, LinkState::Lost) << "position " << i << " = " << bad;
      EXPECT_TRUE(o.velocity.allFinite());
      l = ok;
      l.velocity(i) = bad;
      EXPECT_EQ(link_after(l).link, LinkState::Lost) << "velocity " << i << " = " << bad;
    }
    LeaderLink l = ok;
    l.time_s = bad;
    EXPECT_EQ(link_after(l).link, LinkState::Lost) << "time " << bad;
  }
  LeaderLink future = ok;
  future.time_s = 1e300;  // would keep the link "fresh" long after the leader died
  EXPECT_EQ(link_after(future).link, LinkState::Lost);
  future.time_s = 10.5;  // a little ahead (clocks, latency): still flown
  EXPECT_EQ(link_after(future).link, LinkState::Fresh);
}

// What the vehicle process takes into the leader link: only newer, finite
// states not stamped beyond now + the lead allowed; a replay of an older state
// (which forced "leader link lost" or moved the leader back) is dropped.
TEST(LeaderLink, OnlyANewerFiniteStateIsTaken) {
  LeaderLink l;
  const Eigen::Vector3d p(1, 2, 10), v(1, 0, 0);
  EXPECT_TRUE(take_leader_state(l, 5.0, p, v, 5.02, 1.0));
  EXPECT_TRUE(l.received);
  EXPECT_EQ(l.time_s, 5.0);
  EXPECT_TRUE(take_leader_state(l, 5.1, p + v * 0.1, v, 5.12, 1.0));
  const LeaderLink held = l;
  EXPECT_FALSE(take_leader_state(l, 4.0, Eigen::Vector3d(30, 0, 10), v, 5.14, 1.0));  // a replay of an old state
  EXPECT_FALSE(take_leader_state(l, 5.1, Eigen::Vector3d(30, 0, 10), v, 5.14, 1.0));  // the same time again
  EXPECT_FALSE(take_leader_state(l, 1e300, p, v, 5.14, 1.0));                         // from the future
  EXPECT_FALSE(take_leader_state(l, 5.2, Eigen::Vector3d(std::nan(""), 0, 0), v, 5.2, 1.0));
  EXPECT_FALSE(take_leader_state(l, 5.2, p, Eigen::Vector3d(0, std::numeric_limits<double>::infinity(), 0), 5.2, 1.0));
  EXPECT_EQ(l.time_s, held.time_s);
  EXPECT_EQ(l.position, held.position);
  EXPECT_TRUE(take_leader_state(l, 5.9, p, v, 5.2, 1.0));  // ahead by less than the lead allowed: taken
}

}  // namespace
}  // namespace hfc::flight
