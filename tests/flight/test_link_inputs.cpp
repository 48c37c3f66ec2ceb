// Link inputs the follower must not fly on (issue 14): a datagram that is not
// authenticated with its sender's key, replayed, stamped out of time, flooding
// or with a NaN or an infinity is refused by the link and counted by cause; the
// key file is refused when exposed or malformed; a leader state
// that is non-finite or stamped in the future counts as a lost link in the
// formation interface, whatever path it arrived by; the process takes only
// newer states into its link.
#include <gtest/gtest.h>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cmath>
#include <limits>

#include "flight/formation_interface.hpp"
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

}  // namespace
}  // namespace hfc::flight
