// The hardware boundary (flight/vehicle_hardware.hpp): the vehicle process
// flies whatever implements VehicleHardware. The SIL helicopter through it
// gives the in-process executive's flight sample for sample; a board without a
// truth (a stand-in for a real INS/servo board) is driven sample, then command,
// once per tick at the tick's time, and its log says the truth is unknown;
// hardware of another shape than the gain set's model is refused before
// anything is written.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "flight/link_keys.hpp"
#include "flight/sil_hardware.hpp"
#include "flight/telemetry_log.hpp"
#include "flight/vehicle_process.hpp"
#include "flight_fixture.hpp"

namespace hfc::flight {
namespace {

// A short flight of the line scenario's leader alone, no follower. Without a
// ground station the process receives nothing and its flight depends on
// nothing but the hardware (the mission never starts; 4 s is less than the 5 s
// without ground messages that faults).
struct ShortLeaderFlight {
  Scenario s = testing::scenario("section54_line");
  const GainSet& g = testing::loaded_gain_set("flight_test_2d");
  ProcessOptions o;
  SilModel model;

  explicit ShortLeaderFlight(const std::string& name) {
    s.duration_s = 4;
    for (ScenarioVehicle& v : s.vehicles) v.start_mission_s = 1e9;
    model = load_sil_model(s.model_file).get();
    o.vehicle_id = "leader";
    o.out_dir = testing::run_dir("hardware_" + name);
    o.time_scale = 400;  // pacing only: the flight's values do not depend on it
    o.port_base = 30000 + static_cast<int>(::getpid() % 15000) * 2;
    o.keys_file = o.out_dir + "/keys.json";
    std::string error;
    if (!write_link_keys(o.keys_file, generate_link_keys({0, 1, 2}), error)) ADD_FAILURE() << error;
  }
};

using testing::column;

nlohmann::json summary(const std::string& path) { return nlohmann::json::parse(std::ifstream(path)); }

// A board that knows no truth: the SIL helicopter behind it, seen only through
// sensors and servos, and every call recorded (fixed storage: it runs in the tick).
class RecordingBoard final : public VehicleHardware {
 public:
  RecordingBoard(const Scenario& s, const SilModel& m, HardwareShape declared_offset = {}) : sil_(s, 0, m), offset_(declared_offset) {}
  const char* name() const noexcept override { return "bench"; }
  HardwareShape shape() const noexcept override {
    return {sil_.shape().states + offset_.states, sil_.shape().inputs + offset_.inputs};
  }
  void sample(double t) noexcept override {
    if (calls_ < kCalls) kind_[calls_] = 'S', time_[calls_] = t, ++calls_;
    sil_.sample(t);
  }
  const StateEstimate& estimate() const noexcept override { return sil_.estimate(); }
  void command(const ServoCommand& u) noexcept override {
    if (calls_ < kCalls) kind_[calls_] = 'C', time_[calls_] = static_cast<double>(u.u.size()), ++calls_;
    sil_.command(u);
  }

  static constexpr std::size_t kCalls = 1000;
  std::array<char, kCalls> kind_{};
  std::array<double, kCalls> time_{};  // sample: t; command: the command's size
  std::size_t calls_ = 0;

 private:
  SilHardware sil_;
  HardwareShape offset_;
};

TEST(VehicleHardware, SilThroughTheBoundaryFliesAsTheInProcessExecutive) {
  // The leader's mission, started by a ground station (a child process) over the
  // authenticated link: the tick at which StartMission arrives depends on the
  // machine, so the in-process run is then started at that same tick.
  ShortLeaderFlight in_process("in_process"), process("process");
  process.s.duration_s = in_process.s.duration_s = 12;
  process.s.vehicles[0].start_mission_s = 1;
  process.o.time_scale = 5;  // 2.4 s: a loaded machine (sanitizers, qemu) keeps both clocks within the link's 0.25 s
  process.o.start_at_ns = std::chrono::duration_cast<std::chrono::nanoseconds>(
                              (std::chrono::system_clock::now() + std::chrono::milliseconds(200)).time_since_epoch())
                              .count();
  ProcessOptions ground = process.o;
  ground.vehicle_id.clear();
#ifdef HFC_EMULATED
  // Seen under qemu-user 7.2 (the aarch64 check): a forked child, or a new
  // thread, spins before its first system call, so the ground station never
  // runs. The boundary is the same code on both machines; the other tests here
  // and flight.bench_board run under the emulator.
  GTEST_SKIP() << "needs a second process or thread, which hangs under qemu-user";
#endif
  const pid_t station = ::fork();
  if (station == 0) {
    std::string ground_error;
    const int ground_rc = run_ground_station(process.s, ground, ground_error);
    if (ground_rc != 0) std::fprintf(stderr, "ground station: %s\n", ground_error.c_str());
    std::_Exit(ground_rc);
  }
  ASSERT_GT(station, 0);
  SilHardware heli(process.s, 0, process.model);
  std::string error;
  const int rc = run_vehicle_process(process.s, process.g, heli, process.o, error);
  int status = 0;
  ASSERT_EQ(::waitpid(station, &status, 0), station);
  ASSERT_EQ(rc, 0) << error;
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << "the ground station failed (its message is above)";

  const TelemetryRead b = read_telemetry(process.o.out_dir + "/leader.log");
  ASSERT_TRUE(b.error.empty()) << b.error;
  const std::size_t phase = column(b, "phase");
  std::size_t started = 0;
  while (started < b.samples.size() && b.samples[started][phase] == b.samples[0][phase]) ++started;
  ASSERT_LT(started, b.samples.size()) << "the mission never started: no StartMission came through the link";
  ASSERT_GE(started, 50u) << "started before the ground station sent StartMission at 1 s";
  in_process.s.vehicles[0].start_mission_s = static_cast<double>(started) / in_process.s.control_rate_hz;
  run_scenario(in_process.s, in_process.g, in_process.o.out_dir);

  const TelemetryRead a = read_telemetry(in_process.o.out_dir + "/leader.log");
  ASSERT_TRUE(a.error.empty()) << a.error;
  ASSERT_EQ(a.samples.size(), 601u);  // 12 s at 50 Hz, both ends
  ASSERT_EQ(b.samples.size(), a.samples.size());
  for (std::size_t k = 0; k < a.samples.size(); ++k)
    for (std::size_t c = 0; c < a.fields.size(); ++c)
      ASSERT_TRUE(a.samples[k][c] == b.samples[k][c] || (std::isnan(a.samples[k][c]) && std::isnan(b.samples[k][c])))
          << a.fields[c].name << " at sample " << k << ": " << a.samples[k][c] << " vs " << b.samples[k][c];
  // A flight, not a rest: the truth moves and the servos follow the loop.
  const std::size_t tz = column(a, "true_z"), col = column(a, "delta_col");
  EXPECT_NE(a.samples[started][tz], a.samples.back()[tz]);
  EXPECT_NE(a.samples[started][col], a.samples.back()[col]);

  const nlohmann::json sum = summary(process.o.out_dir + "/leader.summary.json");
  EXPECT_EQ(sum["hardware"], "sil");
  EXPECT_EQ(sum["plant"], to_string(process.s.plant));
  EXPECT_EQ(sum["ticks"], 601);
}

TEST(VehicleHardware, ABoardWithoutTruthIsSampledThenCommandedOncePerTickAndItsTruthLoggedUnknown) {
  ShortLeaderFlight with_sil("board_sil"), on_board("board");
  SilHardware heli(with_sil.s, 0, with_sil.model);
  RecordingBoard board(on_board.s, on_board.model);
  std::string error;
  ASSERT_EQ(run_vehicle_process(with_sil.s, with_sil.g, heli, with_sil.o, error), 0) << error;
  ASSERT_EQ(run_vehicle_process(on_board.s, on_board.g, board, on_board.o, error), 0) << error;

  const double dt = 1 / on_board.s.control_rate_hz;
  ASSERT_EQ(board.calls_, 2 * 201u);
  for (std::size_t k = 0; k < 201; ++k) {
    ASSERT_EQ(board.kind_[2 * k], 'S') << "call " << 2 * k;
    EXPECT_EQ(board.time_[2 * k], static_cast<double>(k) * dt);  // the tick's time, computed as the executive does
    ASSERT_EQ(board.kind_[2 * k + 1], 'C') << "call " << 2 * k + 1;
    EXPECT_EQ(board.time_[2 * k + 1], board.shape().inputs);   // every command the model's full input vector
  }

  const TelemetryRead sil = read_telemetry(with_sil.o.out_dir + "/leader.log"), b = read_telemetry(on_board.o.out_dir + "/leader.log");
  ASSERT_TRUE(sil.error.empty() && b.error.empty()) << sil.error << b.error;
  ASSERT_EQ(b.samples.size(), 201u);
  ASSERT_EQ(sil.samples.size(), b.samples.size());
  for (const char* name : {"true_x", "true_y", "true_z", "true_psi"}) {
    const std::size_t c = column(b, name);
    for (const auto& row : b.samples) ASSERT_TRUE(std::isnan(row[c])) << name << " is " << row[c] << ": the board knows no truth";
  }
  // What the board delivered is what was logged and flown: the same as the SIL seen with its truth.
  for (const char* name : {"est_x", "est_y", "est_z", "est_psi", "delta_col", "delta_roll"}) {
    const std::size_t c = column(b, name);
    for (std::size_t k = 0; k < b.samples.size(); ++k) ASSERT_EQ(b.samples[k][c], sil.samples[k][c]) << name << " at " << k;
  }
  const nlohmann::json sum = summary(on_board.o.out_dir + "/leader.summary.json");
  EXPECT_EQ(sum["hardware"], "bench");
  EXPECT_FALSE(sum.contains("plant"));
  EXPECT_FALSE(sum.contains("max_tilt_rad"));
#if !defined(__SANITIZE_ADDRESS__) && !defined(HFC_EMULATED)
  // Page faults inside the loop (docs/flight.md "Real-time set-up"): measured
  // 0 to 2 without memory locking (first execution of code pages), 0 with. A
  // bound on new memory mapped while flying, not a proof that every buffer is
  // pre-faulted: a 48 kB buffer first touched in the loop made no measurable
  // difference here (the allocator's pages were already mapped).
  // Sanitizer shadow memory and an emulator's translation cache fault on their own.
  EXPECT_LE(sum["loop_page_faults"].get<long>(), 4);
#endif
}

TEST(VehicleHardware, HardwareOfAnotherShapeThanTheGainSetsModelIsRefusedBeforeAnythingIsWritten) {
  for (const HardwareShape off : {HardwareShape{-1, 0}, HardwareShape{0, 1}}) {
    ShortLeaderFlight st("shape_" + std::to_string(off.states) + "_" + std::to_string(off.inputs));
    RecordingBoard board(st.s, st.model, off);
    std::string error;
    EXPECT_EQ(run_vehicle_process(st.s, st.g, board, st.o, error), 1);
    const HardwareShape declared = board.shape();
    EXPECT_NE(error.find("hardware \"bench\" delivers " + std::to_string(declared.states) + " states and takes " +
                         std::to_string(declared.inputs) + " inputs"),
              std::string::npos)
        << error;
    EXPECT_NE(error.find("vehicle \"leader\""), std::string::npos) << error;
    EXPECT_EQ(board.calls_, 0u) << "the hardware was driven before the refusal";
    EXPECT_FALSE(std::filesystem::exists(st.o.out_dir + "/leader.log"));
    EXPECT_FALSE(std::filesystem::exists(st.o.out_dir + "/leader.summary.json"));
  }
}

}  // namespace
}  // namespace hfc::flight
