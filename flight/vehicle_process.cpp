#include "flight/airframe.hpp"
#include "flight/vehicle_process.hpp"

#include <sys/resource.h>
#include <time.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <sstream>

#include "common/atomic_write.hpp"
#include "flight/leader_playout.hpp"
#include "flight/link_keys.hpp"
#include "flight/telemetry_log.hpp"
#include "flight/udp_link.hpp"
#include "flight/vehicle_telemetry.hpp"

namespace hfc::flight {

namespace {

std::int64_t now_ns() {
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1000000000 + ts.tv_nsec;
}

void sleep_until(std::int64_t ns) {
  timespec ts{static_cast<time_t>(ns / 1000000000), static_cast<long>(ns % 1000000000)};
  while (clock_nanosleep(CLOCK_REALTIME, TIMER_ABSTIME, &ts, nullptr) == EINTR) {}
}

// A sender's first counter: microseconds since the epoch, so that counters keep
// increasing across a restart of the process (the receivers refuse any counter
// they have seen or passed) as long as it sends under a million messages a second.
std::uint64_t first_counter() { return static_cast<std::uint64_t>(now_ns() / 1000); }

// The process's link on `port`, signing as `self` with the keys of o.keys_file.
std::optional<UdpLink> open_link(const ProcessOptions& o, int port, std::uint32_t self, std::string& error) {
  if (o.keys_file.empty()) return error = "no link keys (--keys FILE; provision them with `hfc-fly keys`)", std::nullopt;
  const LinkKeysLoad keys = load_link_keys(o.keys_file);
  if (!keys) return error = keys.error, std::nullopt;
  try {
    return UdpLink::open(port, LinkAuthenticator(*keys, self, o.link_policy), error);
  } catch (const std::invalid_argument& e) {
    return error = o.keys_file + ": " + e.what(), std::nullopt;
  }
}

// The process's minor page faults so far (pages mapped on first touch): the
// loop's count says whether its memory was pre-faulted.
long minor_page_faults() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_minflt;
}

int index_of(const Scenario& s, const std::string& id) {
  for (std::size_t i = 0; i < s.vehicles.size(); ++i)
    if (s.vehicles[i].id == id) return static_cast<int>(i);
  return -1;
}

}  // namespace

int run_vehicle_process(const Scenario& s, const GainSet& g, VehicleHardware& hw, const ProcessOptions& o, std::string& error) {
  const int me = index_of(s, o.vehicle_id);
  if (me < 0) return error = s.file + ": no vehicle \"" + o.vehicle_id + "\" in the scenario", 1;
  const ScenarioVehicle& sv = s.vehicles[static_cast<std::size_t>(me)];
  if (sv.virtual_fixed) return error = "vehicle \"" + sv.id + "\" is virtual: it has no process", 1;
  if (std::string e = check_flight_binding(g, s.model_file); !e.empty()) return error = std::move(e), 1;
  if (std::string e = check_mission_offsets(s); !e.empty()) return error = "refused the scenario: " + std::move(e), 1;
  const VehicleGains* vg = g.vehicle(sv.id);
  if (!vg) return error = "the gain set has no vehicle \"" + sv.id + "\"", 1;
  std::optional<VehicleStack> stack;
  try {
    stack.emplace(g, sv.id, sv.mission, s.stack);
  } catch (const std::invalid_argument& e) {
    return error = e.what(), 1;
  }
  // The hardware must deliver and take what the gain set was designed on.
  const HardwareShape shape = hw.shape();
  const SignalMap& signals = stack->signals();
  if (shape.states != signals.states || shape.inputs != signals.inputs)
    return error = std::string("hardware \"") + hw.name() + "\" delivers " + std::to_string(shape.states) + " states and takes " +
                   std::to_string(shape.inputs) + " inputs; vehicle \"" + sv.id + "\" of the gain set has " +
                   std::to_string(signals.states) + " states and " + std::to_string(signals.inputs) + " inputs (model " +
                   s.model_file + "): not flying",
           1;
  // The stack is built: now the real-time set-up, reported step by step (the
  // link, the log and the buffers that follow are locked too under
  // MCL_FUTURE); a required one that fails refuses before anything is written.
  const RealtimeReport rt = apply_realtime(o.realtime);
  if (!rt.steps.empty()) std::fprintf(stderr, "vehicle %s real-time set-up:\n%s", sv.id.c_str(), rt.text().c_str());
  if (rt.refused()) return error = "the required real-time set-up failed; not flying:\n" + rt.text(), 1;
  long rt_failed = 0;
  for (const RealtimeStep& st : rt.steps) rt_failed += !st.ok;
  // Without a known truth (a real vehicle) the log's true_* columns are NaN.
  StateEstimate unknown_truth;
  unknown_truth.x = StateVector::Constant(signals.states, std::numeric_limits<double>::quiet_NaN());
  unknown_truth.position.setConstant(std::numeric_limits<double>::quiet_NaN());
  unknown_truth.psi = unknown_truth.time_s = std::numeric_limits<double>::quiet_NaN();
  auto link = open_link(o, o.port_base + 1 + me, static_cast<std::uint32_t>(me + 1), error);
  if (!link) return 1;
  const std::string log_path = o.out_dir + "/" + sv.id + ".log";
  const auto fields = telemetry_fields(*vg);
  auto log = TelemetryWriter::open(log_path, fields, {}, error);
  if (!log) return 1;
  // Who flies relative to this vehicle (its state goes to them): the leader's followers, or the followers
  // whose chain reference it is. And whose state this follower flies: from a chain reference only its sender.
  std::vector<int> followers;
  std::uint32_t reference_sender = 0;  // 0: the leader's (any authenticated sender, as before chains)
  const std::string my_reference = vg->formation ? vg->formation->reference : std::string();
  for (std::size_t i = 0; i < s.vehicles.size(); ++i) {
    const VehicleGains* other = s.vehicles[i].virtual_fixed ? nullptr : g.vehicle(s.vehicles[i].id);
    if (static_cast<int>(i) != me && other && other->formation &&
        (other->formation->reference == kLeaderReference ? vg->role == "leader" : other->formation->reference == sv.id))
      followers.push_back(o.port_base + 1 + static_cast<int>(i));
    if (!my_reference.empty() && my_reference != kLeaderReference && s.vehicles[i].id == my_reference)
      reference_sender = static_cast<std::uint32_t>(i + 1);
  }
  if (!my_reference.empty() && my_reference != kLeaderReference && reference_sender == 0)
    return error = "vehicle \"" + sv.id + "\": its reference \"" + my_reference + "\" (the gain set's formation.reference) is not in " + s.file, 1;
  const double dt = 1 / s.control_rate_hz;

  const long ticks = static_cast<long>(std::floor(s.duration_s * s.control_rate_hz + 1e-9));
  // Sized and written once here (value-initialised), so that the loop's
  // buffers are pre-faulted whether or not memory is locked: no page fault
  // on their first touch inside a tick.
  std::vector<double> row(fields.size()), tick_us(static_cast<std::size_t>(ticks) + 1, 0.0);
  LeaderLink leader;  // the newest state taken (what take_leader_state judges the next against)
  // What the follower flies: the leader state stamped a playout delay back, the same for every follower (leader_playout.hpp).
  std::optional<LeaderPlayout> made;
  try {
    made.emplace(s.sil.sensor_delay_s, s.sil.sensor_period_s);
  } catch (const std::invalid_argument& e) {
    return error = s.file + ": " + e.what(), 1;
  }
  LeaderPlayout& playout = *made;
  std::array<long, kLeaderDropCount> leader_drops{};  // by LeaderDrop (index 0, None, unused)
  // The leader flies within the envelope: per axis |V_b| < velocity_max, so its
  // ground speed is below sqrt(3) velocity_max; 2 m covers the two estimates' errors between states.
  const double leader_speed_max = std::sqrt(3.0) * vg->envelope.velocity_max_m_s, jump_allowance_m = 2.0;
  double last_ground = 0;
  long overruns = 0;
  std::uint64_t seq = first_counter();
  TickOutput o_last;
  const std::int64_t start = o.start_at_ns > 0 ? o.start_at_ns : now_ns();
  const double period_ns = dt * 1e9 / o.time_scale;
  const long faults_before = minor_page_faults();
  for (long k = 0; k <= ticks; ++k) {
    const std::int64_t deadline = start + static_cast<std::int64_t>(std::llround(static_cast<double>(k) * period_ns));
    sleep_until(deadline);
    const auto c0 = std::chrono::steady_clock::now();
    const double t = static_cast<double>(k) * dt;
    hw.sample(t);
    TickInput in;
    in.t = t;
    in.estimate = hw.estimate();
    while (const auto m = link->receive(t)) {  // bounded by the socket buffer, non-blocking
      if (m->kind == LinkMessage::Kind::LeaderState) {
        if (reference_sender != 0 && m->sender != reference_sender) {
          ++leader_drops[static_cast<std::size_t>(LeaderDrop::NotReference)];
          continue;
        }
        const Eigen::Vector3d p(m->position[0], m->position[1], m->position[2]), v(m->velocity[0], m->velocity[1], m->velocity[2]);
        const LeaderDrop d = take_leader_state(leader, m->time_s, p, v, t, s.stack.formation.link_hold_s, leader_speed_max, jump_allowance_m);
        ++leader_drops[static_cast<std::size_t>(d)];
        if (d == LeaderDrop::None) playout.push(leader);
      } else if (m->kind == LinkMessage::Kind::GroundCommand) {
        last_ground = t;
        in.start_mission = in.start_mission || m->command == LinkMessage::Command::StartMission;
        in.fault = in.fault || m->command == LinkMessage::Command::Fault;
      }
    }
    in.last_ground_message_s = last_ground;
    in.leader = playout.at(t);
    const TickOutput out = stack->tick(in);
    hw.command(out.servo);
    LinkMessage state;
    state.kind = LinkMessage::Kind::LeaderState;
    state.sender = static_cast<std::uint32_t>(me + 1);
    state.sequence = seq++;
    state.time_s = in.estimate.time_s;
    const Eigen::Vector3d& v = out.broadcast_velocity;
    for (int i = 0; i < 3; ++i) state.position[i] = in.estimate.position(i), state.velocity[i] = v(i);
    for (int port : followers) link->send(port, state);
    if (k % 5 == 0) {
      LinkMessage tel = state;
      tel.kind = LinkMessage::Kind::Telemetry;
      tel.sequence = seq++;  // every message its own counter: the receiver refuses a repeated one
      const Eigen::Vector3d measured = ground_velocity(in.estimate, stack->signals());  // the ground station records what flew
      for (int i = 0; i < 3; ++i) tel.velocity[i] = measured(i);
      tel.mode = static_cast<std::uint8_t>(out.coordination);
      tel.phase = static_cast<std::uint8_t>(out.phase);
      tel.fault = static_cast<std::uint8_t>(out.fault);
      link->send(o.port_base, tel);
    }
    const auto c1 = std::chrono::steady_clock::now();
    const double us = std::chrono::duration<double, std::micro>(c1 - c0).count();
    tick_us[static_cast<std::size_t>(k)] = us;
    if (us * 1e3 > period_ns) ++overruns;
    telemetry_row(in, out, hw.truth() ? *hw.truth() : unknown_truth, -1, in.leader.position, stack->signals(), row);
    log->record(row);
    if (k % 25 == 0) log->flush(t);  // outside the measured tick: write(2) and, once a second, fdatasync
    o_last = out;
  }
  const long loop_faults = minor_page_faults() - faults_before;
  log->flush(1e300);
  {
    std::ofstream ticks(log_path + ".ticks");
    for (double us : tick_us) ticks << us << "\n";
  }
  std::sort(tick_us.begin(), tick_us.end());
  auto pct = [&](double q) { return tick_us.empty() ? 0.0 : tick_us[static_cast<std::size_t>(q * (tick_us.size() - 1))]; };
  long leader_dropped = 0;
  std::string drops = "{";
  for (int d = 1; d < kLeaderDropCount; ++d) {
    leader_dropped += leader_drops[static_cast<std::size_t>(d)];
    drops += std::string(d > 1 ? ", " : "") + "\"" + to_string(static_cast<LeaderDrop>(d)) + "\": " + std::to_string(leader_drops[static_cast<std::size_t>(d)]);
  }
  drops += "}";
  std::ostringstream sum;
  sum << "{\"schema\": \"hfc.process_summary/1\", \"vehicle\": \"" << sv.id << "\", \"ticks\": " << tick_us.size()
      << ", \"overruns\": " << overruns << ", \"tick_p50_us\": " << pct(0.5) << ", \"tick_p99_us\": " << pct(0.99)
      << ", \"final_mode\": \"" << to_string(o_last.coordination) << "\", \"fault\": \"" << to_string(o_last.fault)
      << "\", \"link_rejected\": " << link->rejected() << ", \"link_rejections\": " << link->rejections_json() << ", \"leader_dropped\": " << leader_dropped
      << ", \"leader_drops\": " << drops;
  if (vg->role == "follower")
    sum << ", \"leader_frame\": {\"playout_s\": " << playout.playout_s() << ", \"late_ticks\": " << playout.late_ticks()
        << ", \"first_late_s\": " << (playout.late_ticks() > 0 ? std::to_string(playout.first_late_s()) : std::string("null")) << "}";
  sum << ", \"realtime_steps\": " << rt.steps.size()
      << ", \"realtime_failed\": " << rt_failed << ", \"loop_page_faults\": " << loop_faults << ", \"hardware\": \"" << hw.name() << "\"";
  if (const std::string extra = hw.summary_members(); !extra.empty()) sum << ", " << extra;
  sum << "}\n";
  if (!common::write_file_atomically(o.out_dir + "/" + sv.id + ".summary.json", sum.str(), error)) return 1;
  return 0;
}

int run_ground_station(const Scenario& s, const ProcessOptions& o, std::string& error) {
  auto link = open_link(o, o.port_base, 0, error);
  if (!link) return 1;
  const double dt = 1 / s.control_rate_hz;
  const std::int64_t start = o.start_at_ns > 0 ? o.start_at_ns : now_ns();
  const double period_ns = dt * 1e9 / o.time_scale;
  const long ticks = static_cast<long>(std::floor(s.duration_s * s.control_rate_hz + 1e-9));
  const std::string csv_path = o.out_dir + "/ground.csv";
  std::ofstream csv(csv_path);
  csv << "t [s],sender,mode,phase,fault,x [m],y [m],z [m]\n";
  const long heartbeat_every = std::max(1L, std::lround(o.heartbeat_period_s / dt));
  std::uint64_t seq = first_counter();
  for (long k = 0; k <= ticks; ++k) {
    sleep_until(start + static_cast<std::int64_t>(std::llround(static_cast<double>(k) * period_ns)));
    const double t = static_cast<double>(k) * dt;
    for (std::size_t i = 0; i < s.vehicles.size(); ++i) {
      if (s.vehicles[i].virtual_fixed) continue;
      LinkMessage m;
      m.kind = LinkMessage::Kind::GroundCommand;
      m.sequence = seq++;
      m.time_s = t;
      // StartMission for one second from its time (UDP may drop a datagram; the vehicle acts once).
      if (t >= s.vehicles[i].start_mission_s && t < s.vehicles[i].start_mission_s + 1) m.command = LinkMessage::Command::StartMission;
      for (const ScenarioEvent& e : s.events)
        if (e.kind == ScenarioEvent::Kind::Fault && e.vehicle == s.vehicles[i].id && t >= e.time_s && t < e.time_s + 1)
          m.command = LinkMessage::Command::Fault;
      if (m.command != LinkMessage::Command::None || k % heartbeat_every == 0) link->send(o.port_base + 1 + static_cast<int>(i), m);
    }
    while (const auto m = link->receive(t))
      if (m->kind == LinkMessage::Kind::Telemetry)
        csv << m->time_s << "," << m->sender << "," << int(m->mode) << "," << int(m->phase) << "," << int(m->fault) << ","
            << m->position[0] << "," << m->position[1] << "," << m->position[2] << "\n";
    if (k % 50 == 0) csv.flush();
  }
  csv.flush();
  // Refused datagrams (spoofed or replayed telemetry among them) are counted, never written to ground.csv.
  const std::string summary = "{\"schema\": \"hfc.ground_summary/1\", \"link_rejected\": " + std::to_string(link->rejected()) +
                              ", \"link_rejections\": " + link->rejections_json() + "}\n";
  if (!common::write_file_atomically(o.out_dir + "/ground.summary.json", summary, error)) return 1;
  return 0;
}

}  // namespace hfc::flight
