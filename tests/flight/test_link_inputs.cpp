// Link inputs the follower must not fly on (issue 14): a datagram that is not
// authenticated with its sender's key, replayed, stamped out of time, flooding
// or with a NaN or an infinity is refused by the link and counted by cause; the
// key file is refused when exposed or malformed; a leader state
// that is non-finite or stamped in the future counts as a lost link in the
// formation interface, whatever path it arrived by; the process takes only
// newer states into its link, and flies the one its playout gives every
// follower alike.
#include <gtest/gtest.h>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cmath>
#include <limits>
#include <random>

#include "allocation_counter.hpp"
#include "flight/formation_interface.hpp"
#include "flight/leader_playout.hpp"
#include "flight/link_keys.hpp"
#include "flight/udp_link.hpp"
#include "flight_fixture.hpp"

namespace hfc::flight {
namespace {

int test_port() { return 61000 + static_cast<int>(::getpid() % 2000) * 2; }  // above the ephemeral range, apart from the process test's

// Waits (bounded) for the next accepted message.
std::optional<LinkMessage> next(UdpLink& rx, double now) {
  std::optional<LinkMessage> got;
  for (int i = 0; i < 200 && !got; ++i) {  // loopback delivers within microseconds
    got = rx.receive(now);
    if (!got) ::usleep(1000);
  }
  return got;
}

// Drains what is waiting (refusals are counted on the way).
void drain(UdpLink& rx, double now) {
  for (int i = 0; i < 20; ++i) {
    while (rx.receive(now)) {}
    ::usleep(1000);
  }
}

TEST(UdpLink, ADatagramWithANonFiniteNumberIsRefusedAndCounted) {
  const int port = test_port();
  const LinkKeys keys = generate_link_keys({0, 1});
  std::string error;
  auto rx = UdpLink::open(port, LinkAuthenticator(keys, 0), error);
  ASSERT_TRUE(rx) << error;
  auto tx = UdpLink::open(port + 1, LinkAuthenticator(keys, 1), error);
  ASSERT_TRUE(tx) << error;
  const double nan = std::nan(""), inf = std::numeric_limits<double>::infinity();
  int sent_bad = 0;
  std::uint64_t counter = 100;
  for (int field = 0; field < 7; ++field)
    for (double bad : {nan, inf, -inf}) {
      LinkMessage m;
      m.kind = LinkMessage::Kind::LeaderState;
      m.sequence = counter++;
      m.time_s = 1;
      if (field == 0) m.time_s = bad;
      else if (field <= 3) m.position[field - 1] = bad;
      else m.velocity[field - 4] = bad;
      ASSERT_TRUE(tx->send(port, m));
      ++sent_bad;
    }
  LinkMessage good;
  good.kind = LinkMessage::Kind::LeaderState;
  good.sequence = counter++;
  good.time_s = 1;
  good.position[0] = 3;
  ASSERT_TRUE(tx->send(port, good));
  const auto got = next(*rx, 1.0);
  ASSERT_TRUE(got) << "the good datagram never arrived";
  EXPECT_EQ(got->sender, 1u);
  EXPECT_EQ(got->position[0], 3);
  EXPECT_EQ(rx->rejected(LinkRejection::NonFinite), static_cast<std::uint64_t>(sent_bad));
  EXPECT_EQ(rx->rejected(), static_cast<std::uint64_t>(sent_bad));
  EXPECT_FALSE(rx->receive(1.0));
}

// The attacks of the red-team pass, on 127.0.0.1: a sender that is not in the
// key file, a sender id claimed with the wrong key (a spoofed ground Fault, a
// spoofed leader 30 m east), a replay of a genuine datagram, a time stamp of
// 1e300, a flood, a garbled datagram. Nothing unauthenticated is delivered,
// every refusal is counted by its cause, and the genuine traffic still is.
TEST(UdpLink, NothingUnauthenticatedOrReplayedIsDeliveredAndEveryRefusalIsCounted) {
  const int port = test_port();
  const LinkKeys keys = generate_link_keys({0, 1, 2}), attacker = generate_link_keys({0, 1, 12345});
  std::string error;
  auto rx = UdpLink::open(port, LinkAuthenticator(keys, 2), error);  // the follower
  ASSERT_TRUE(rx) << error;
  auto leader = UdpLink::open(port + 1, LinkAuthenticator(keys, 1), error);
  ASSERT_TRUE(leader) << error;
  const double now = 50;
  LinkMessage m;
  m.kind = LinkMessage::Kind::LeaderState;
  m.time_s = now;
  m.sequence = 1000;
  {  // unknown sender 12345; a Fault "from the ground" and a leader state "from the leader" with the attacker's keys
    auto stranger = UdpLink::open(port + 3, LinkAuthenticator(attacker, 12345), error);
    ASSERT_TRUE(stranger) << error;
    LinkMessage fault = m;
    fault.kind = LinkMessage::Kind::GroundCommand;
    fault.command = LinkMessage::Command::Fault;
    for (int i = 0; i < 5; ++i) ASSERT_TRUE(stranger->send(port, fault));
  }
  {
    auto spoof_ground = UdpLink::open(port + 3, LinkAuthenticator(attacker, 0), error);
    ASSERT_TRUE(spoof_ground) << error;
    LinkMessage fault = m;
    fault.kind = LinkMessage::Kind::GroundCommand;
    fault.command = LinkMessage::Command::Fault;
    for (int i = 0; i < 5; ++i) {
      fault.sequence = 5000 + static_cast<std::uint64_t>(i);
      ASSERT_TRUE(spoof_ground->send(port, fault));
    }
    auto spoof_leader = UdpLink::open(port + 5, LinkAuthenticator(attacker, 1), error);
    ASSERT_TRUE(spoof_leader) << error;
    LinkMessage east = m;
    east.position[1] = 30;
    east.sequence = 9000;
    ASSERT_TRUE(spoof_leader->send(port, east));
  }
  drain(*rx, now);
  EXPECT_EQ(rx->rejected(LinkRejection::UnknownSender), 5u);
  EXPECT_EQ(rx->rejected(LinkRejection::BadTag), 6u);

  // A genuine leader state, then its exact bytes again (a replay) through a plain socket.
  const int sniff_fd = ::socket(AF_INET, SOCK_DGRAM, 0);
  sockaddr_in sniff{};
  sniff.sin_family = AF_INET;
  sniff.sin_port = htons(static_cast<std::uint16_t>(port + 7));
  sniff.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ASSERT_EQ(::bind(sniff_fd, reinterpret_cast<sockaddr*>(&sniff), sizeof sniff), 0);
  ASSERT_TRUE(leader->send(port + 7, m));  // captured by the attacker
  unsigned char captured[UdpLink::kWireBytes + 8];
  ssize_t n = -1;
  for (int i = 0; i < 200 && n < 0; ++i) {
    n = ::recv(sniff_fd, captured, sizeof captured, MSG_DONTWAIT);
    if (n < 0) ::usleep(1000);
  }
  ASSERT_EQ(n, static_cast<ssize_t>(UdpLink::kWireBytes));
  sockaddr_in to = sniff;
  to.sin_port = htons(static_cast<std::uint16_t>(port));
  auto inject = [&](const unsigned char* bytes, std::size_t len) {
    ASSERT_EQ(::sendto(sniff_fd, bytes, len, 0, reinterpret_cast<sockaddr*>(&to), sizeof to), static_cast<ssize_t>(len));
  };
  inject(captured, static_cast<std::size_t>(n));  // first delivery: genuine, accepted
  const auto first = next(*rx, now);
  ASSERT_TRUE(first);
  EXPECT_EQ(first->sequence, 1000u);
  inject(captured, static_cast<std::size_t>(n));  // the replay
  captured[40] ^= 1;                              // a flipped bit: the CRC catches it
  inject(captured, static_cast<std::size_t>(n));
  inject(captured, 17);                           // a short datagram
  ::close(sniff_fd);
  drain(*rx, now);
  EXPECT_EQ(rx->rejected(LinkRejection::Replayed), 1u);
  EXPECT_EQ(rx->rejected(LinkRejection::Malformed), 2u);

  // Time stamps: 1e300 (it kept the link "fresh" for ever), and a stale one.
  LinkMessage future = m, stale = m;
  future.sequence = 1001, future.time_s = 1e300;
  stale.sequence = 1002, stale.time_s = now - 5;
  ASSERT_TRUE(leader->send(port, future));
  ASSERT_TRUE(leader->send(port, stale));
  drain(*rx, now);
  EXPECT_EQ(rx->rejected(LinkRejection::Future), 1u);
  EXPECT_EQ(rx->rejected(LinkRejection::Stale), 1u);

  // A flood from the genuine leader at one instant: the burst passes, the rest is refused.
  const LinkPolicy policy;
  for (int i = 0; i < 200; ++i) {
    LinkMessage f = m;
    f.sequence = 2000 + static_cast<std::uint64_t>(i);
    leader->send(port, f);
    if (i % 50 == 49) ::usleep(2000);  // let the socket buffer drain into the receiver
    while (rx->receive(now)) {}
  }
  drain(*rx, now);
  EXPECT_GE(rx->rejected(LinkRejection::RateLimited), 200u - static_cast<std::uint64_t>(policy.burst) - 5);
  // Later (receiver time), the leader is heard again.
  LinkMessage later = m;
  later.sequence = 3000, later.time_s = now + 1;
  ASSERT_TRUE(leader->send(port, later));
  const auto again = next(*rx, now + 1);
  ASSERT_TRUE(again);
  EXPECT_EQ(again->sequence, 3000u);
}

TEST(LinkAuthenticator, ReorderedWithinTheWindowIsTakenOnceAndOlderIsRefused) {
  const LinkKeys keys = generate_link_keys({0, 1});
  LinkAuthenticator tx(keys, 1), rx(keys, 0);
  unsigned char body[16] = {1, 2, 3}, tag[kLinkTagBytes];
  tx.tag(body, sizeof body, tag);
  auto judge = [&](std::uint64_t c, double t_msg = 10, double now = 10) { return rx.judge(body, sizeof body, tag, 1, c, t_msg, true, now); };
  EXPECT_EQ(judge(100), std::nullopt);
  EXPECT_EQ(judge(105), std::nullopt);
  EXPECT_EQ(judge(103), std::nullopt);                 // late but new: taken
  EXPECT_EQ(judge(103), LinkRejection::Replayed);      // once
  EXPECT_EQ(judge(105), LinkRejection::Replayed);
  EXPECT_EQ(judge(200), std::nullopt);
  EXPECT_EQ(judge(136), LinkRejection::Replayed);      // beyond the 64-message window
  EXPECT_EQ(judge(150), std::nullopt);                 // inside it, unseen
  unsigned char other[kLinkTagBytes];
  LinkAuthenticator(generate_link_keys({1}), 1).tag(body, sizeof body, other);
  EXPECT_EQ(rx.judge(body, sizeof body, other, 1, 300, 10, true, 10), LinkRejection::BadTag);
  EXPECT_EQ(rx.judge(body, sizeof body, tag, 7, 300, 10, true, 10), LinkRejection::UnknownSender);
  EXPECT_EQ(judge(301, 10.3, 10), LinkRejection::Future);  // 0.3 s ahead > 0.25 s
  EXPECT_EQ(judge(302, 8.9, 10), LinkRejection::Stale);    // 1.1 s old > 1 s
  EXPECT_THROW(LinkAuthenticator(keys, 9), std::invalid_argument);  // no key to sign with
}

TEST(LinkKeys, ProvisionedKeysRoundTripAndAnExposedOrMalformedFileIsRefused) {
  const std::string dir = testing::run_dir("link_keys");
  const LinkKeys k = generate_link_keys({0, 1, 2});
  std::string error;
  ASSERT_TRUE(write_link_keys(dir + "/keys.json", k, error)) << error;
  struct stat st {};
  ASSERT_EQ(::stat((dir + "/keys.json").c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0600u);
  const LinkKeysLoad back = load_link_keys(dir + "/keys.json");
  ASSERT_TRUE(back) << back.error;
  ASSERT_EQ(back->entries.size(), 3u);
  EXPECT_EQ(*back->key(2), *k.key(2));
  EXPECT_NE(*k.key(1), *k.key(2));
  ::chmod((dir + "/keys.json").c_str(), 0644);
  const LinkKeysLoad exposed = load_link_keys(dir + "/keys.json");
  EXPECT_FALSE(exposed);
  EXPECT_NE(exposed.error.find("readable or writable by group or others (mode 644)"), std::string::npos) << exposed.error;
  const std::string doc = link_keys_document(k);
  auto edited = [&](const std::string& from, const std::string& to) {
    std::string t = doc;
    t.replace(t.find(from), from.size(), to);
    return parse_link_keys(t, "keys.json");
  };
  EXPECT_NE(edited("\"sender\": 2", "\"sender\": 1").error.find("/keys/2/sender: sender 1 has two keys"), std::string::npos);
  const std::string hex = doc.substr(doc.find("\"key\": \"") + 8, 64);
  EXPECT_NE(edited(hex, hex.substr(0, 62)).error.find("/keys/0/key: expected 64 hex digits"), std::string::npos);
  EXPECT_NE(edited(hex, "zz" + hex.substr(2)).error.find("/keys/0/key"), std::string::npos);
  EXPECT_NE(edited("\"hfc.link_keys/1\"", "\"hfc.link_keys/2\"").error.find("/schema"), std::string::npos);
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
  EXPECT_EQ(take_leader_state(l, 5.0, p, v, 5.02, 1.0), LeaderDrop::None);
  EXPECT_TRUE(l.received);
  EXPECT_EQ(l.time_s, 5.0);
  EXPECT_EQ(take_leader_state(l, 5.1, p + v * 0.1, v, 5.12, 1.0), LeaderDrop::None);
  const LeaderLink held = l;
  EXPECT_EQ(take_leader_state(l, 4.0, Eigen::Vector3d(30, 0, 10), v, 5.14, 1.0), LeaderDrop::NotNewer);  // a replay of an old state
  EXPECT_EQ(take_leader_state(l, 5.1, Eigen::Vector3d(30, 0, 10), v, 5.14, 1.0), LeaderDrop::NotNewer);  // the same time again
  EXPECT_EQ(take_leader_state(l, 1e300, p, v, 5.14, 1.0), LeaderDrop::Future);                         // from the future
  EXPECT_EQ(take_leader_state(l, 5.2, Eigen::Vector3d(std::nan(""), 0, 0), v, 5.2, 1.0), LeaderDrop::NonFinite);
  EXPECT_EQ(take_leader_state(l, 5.2, p, Eigen::Vector3d(0, std::numeric_limits<double>::infinity(), 0), 5.2, 1.0), LeaderDrop::NonFinite);
  EXPECT_EQ(l.time_s, held.time_s);
  EXPECT_EQ(l.position, held.position);
  EXPECT_EQ(take_leader_state(l, 5.9, p, v, 5.2, 1.0), LeaderDrop::None);  // ahead by less than the lead allowed: taken
  // A jump farther than the leader can fly: at 3.5 m/s for 0.1 s plus 2 m of estimate error, 30 m east is refused.
  const Eigen::Vector3d at = l.position;
  EXPECT_EQ(take_leader_state(l, 6.0, at + Eigen::Vector3d(0, 30, 0), v, 6.0, 1.0, 3.5, 2.0), LeaderDrop::Implausible);
  EXPECT_EQ(l.position, at);
  EXPECT_EQ(take_leader_state(l, 6.0, at + Eigen::Vector3d(0, 2.3, 0), v, 6.0, 1.0, 3.5, 2.0), LeaderDrop::None);  // 2.3 < 0.35 + 2
}

// The leader's state sampled at k dt, delivered to its own tick d later (the stamp is the sample's time).
LeaderLink leader_sample(long k, double dt) {
  const double t = static_cast<double>(k) * dt;
  return {true, t, Eigen::Vector3d(t, 2 * t, 10), Eigen::Vector3d(1, 2, 0)};
}

// Over UDP each follower hears the leader's states at its own times. Property,
// 200 random streams: two followers whose datagrams arrive up to two periods
// late (the playout's allowance), in any interleaving with their ticks, fly the
// same state at every tick, never late, and it is the newest stamped at or
// before the cut; flying the newest arrival instead, they differ (the defect
// the playout removes), so the property is not vacuous.
TEST(LeaderPlayout, FollowersWhoseMessagesComeWithinTheAllowanceFlyOneState) {
  const double dt = 0.02, delay = 0.04;
  std::mt19937_64 rng(18);
  long newest_differ = 0, ticks = 0;
  for (int stream = 0; stream < 200; ++stream) {
    std::uniform_real_distribution<double> lateness(0.0, 2 * dt * (1 - 1e-6));
    LeaderPlayout a(delay, dt), b(delay, dt);
    EXPECT_DOUBLE_EQ(a.playout_s(), delay + 2.5 * dt);
    // Arrival time of sample k at each follower: sent at the leader's tick (k dt + delay), then late by up to 2 dt.
    std::vector<double> arrive_a(400), arrive_b(400);
    for (std::size_t k = 0; k < arrive_a.size(); ++k) {
      const double sent = static_cast<double>(k) * dt + delay;
      arrive_a[k] = sent + lateness(rng), arrive_b[k] = sent + lateness(rng);
    }
    std::size_t next_a = 0, next_b = 0;
    LeaderLink newest_a, newest_b;
    for (long tick = 0; tick < 380; ++tick) {
      const double t = static_cast<double>(tick) * dt;
      // Arrivals in order of sending (UDP on one host keeps one sender's order; take_leader_state refuses older ones).
      while (next_a < arrive_a.size() && arrive_a[next_a] <= t) a.push(newest_a = leader_sample(static_cast<long>(next_a++), dt));
      while (next_b < arrive_b.size() && arrive_b[next_b] <= t) b.push(newest_b = leader_sample(static_cast<long>(next_b++), dt));
      const LeaderLink &fa = a.at(t), &fb = b.at(t);
      ASSERT_EQ(fa.received, fb.received) << "stream " << stream << " tick " << tick;
      if (!fa.received) continue;
      ASSERT_EQ(fa.time_s, fb.time_s) << "stream " << stream << " tick " << tick;
      ASSERT_EQ(fa.position, fb.position);
      // The newest sample stamped at or before t - playout: sample floor((t - playout) / dt).
      const long wanted = static_cast<long>(std::floor((t - a.playout_s()) / dt + 1e-9));
      ASSERT_EQ(fa.time_s, static_cast<double>(wanted) * dt) << "tick " << tick;
      newest_differ += newest_a.time_s != newest_b.time_s;
      ++ticks;
    }
    ASSERT_EQ(a.late_ticks(), 0);
    ASSERT_EQ(b.late_ticks(), 0);
    ASSERT_EQ(a.first_late_s(), -1);
  }
  EXPECT_GT(ticks, 200 * 300);
  EXPECT_GT(newest_differ, ticks / 10);  // the newest arrivals differ in a good share of ticks
}

// A state that is lost (or later than the allowance) leaves the follower on an
// older one: those ticks are counted late, from the first, and the follower
// flies on with the state it has (never an empty link once one flew).
TEST(LeaderPlayout, AMissingStateIsCountedLateAndTheOlderOneFlies) {
  const double dt = 0.02;
  LeaderPlayout p(0.0, dt);
  for (long k = 0; k <= 10; ++k)
    if (k != 5) p.push(leader_sample(k, dt));  // sample 5 lost
  // Cut t - 0.05: sample 5 (0.10) is wanted from t = 0.15 until sample 6 is (t = 0.17).
  for (long tick = 0; tick < 10; ++tick) {
    const double t = static_cast<double>(tick) * dt;
    const LeaderLink& f = p.at(t);
    if (tick < 3) {
      EXPECT_FALSE(f.received) << tick;  // nothing stamped before the cut yet
    } else {
      EXPECT_TRUE(f.received) << tick;
    }
    if (tick == 8) {
      EXPECT_EQ(f.time_s, 4 * dt);  // t = 0.16: sample 4 flies in sample 5's place
    }
  }
  EXPECT_EQ(p.late_ticks(), 1);
  EXPECT_NEAR(p.first_late_s(), 8 * dt, 1e-12);
  // The leader falls silent: the last state keeps flying (the link then ages to Holding, then Lost), each tick late.
  for (long tick = 10; tick < 20; ++tick) {
    const double t = static_cast<double>(tick) * dt;
    EXPECT_EQ(p.at(t).time_s, std::min<long>(tick - 3, 10) * dt) << tick;  // sample 10 from t = 0.26 (cut 0.21) on
  }
  EXPECT_EQ(p.late_ticks(), 1 + 6);  // from t = 0.28 (cut 0.23) on, sample 10 is more than a period before the cut
}

// A flood of states newer than the cut cannot grow the playout or lose the
// state flying: the oldest unflown are dropped, and nothing allocates.
TEST(LeaderPlayout, AFloodIsBoundedAndAllocatesNothing) {
  const double dt = 0.02;
  LeaderPlayout p(0.0, dt);
  p.push(leader_sample(0, dt));
  ASSERT_EQ(p.at(1.0).time_s, 0.0);
  const long before = testing::allocations();
  for (long k = 1; k <= 1000; ++k) p.push({true, 1.0 + 1e-4 * static_cast<double>(k), Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()});
  EXPECT_EQ(p.at(1.0).time_s, 0.0);  // all newer than the cut 0.95: the flying state stays
  const LeaderLink& f = p.at(2.0);   // all before the cut now: the newest held flies
  EXPECT_EQ(testing::allocations(), before);
  EXPECT_DOUBLE_EQ(f.time_s, 1.1);
}

TEST(LeaderPlayout, ImpossibleTimingIsRefusedNamingTheValue) {
  auto refused = [](double delay, double period, const char* field) {
    try {
      LeaderPlayout p(delay, period);
      ADD_FAILURE() << "accepted " << delay << ", " << period;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
  };
  refused(-0.01, 0.02, "sensor_delay_s");
  refused(std::nan(""), 0.02, "sensor_delay_s");
  refused(0.0, 0.0, "sample_period_s");
  refused(0.0, std::numeric_limits<double>::infinity(), "sample_period_s");
  refused(1.2, 0.02, "sampling periods");  // 60 periods of delay: more than 64 states
  EXPECT_NO_THROW(LeaderPlayout(1.18, 0.02));
}

}  // namespace
}  // namespace hfc::flight
