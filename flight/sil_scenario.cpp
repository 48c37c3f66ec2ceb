#include "flight/sil_scenario.hpp"

#include <algorithm>
#include <cstdio>
#include <charconv>
#include <chrono>
#include <filesystem>
#include <cmath>
#include <fstream>
#include <map>
#include <sstream>
#include <tuple>

#include "common/json.hpp"
#include "common/read_file.hpp"
#include "flight/airframe.hpp"
#include "flight/sil_hardware.hpp"
#include "flight/telemetry_log.hpp"
#include "flight/vehicle_telemetry.hpp"

namespace hfc::flight {

namespace json = common::json;
using common::read_file;

namespace {

struct Reader {
  std::string source, error;
  bool fail(const std::string& at, const std::string& what) {
    if (error.empty()) error = source + ": " + at + ": " + what;
    return false;
  }
  bool number(const json::Value& o, const char* key, const std::string& at, double& out, bool required = true) {
    const json::Value* v = o.find(key);
    if (!v) return required ? fail(at + "/" + key, "missing") : true;
    if (!v->is_number()) return fail(at + "/" + key, "expected a number");
    out = v->as_double();
    return true;
  }
  bool vec3(const json::Value& o, const char* key, const std::string& at, Eigen::Vector3d& out, bool required = true) {
    const json::Value* v = o.find(key);
    if (!v) return required ? fail(at + "/" + key, "missing") : true;
    if (!v->is_array() || v->as_array().size() != 3) return fail(at + "/" + key, "expected [x, y, z]");
    for (int i = 0; i < 3; ++i) {
      if (!v->as_array()[static_cast<std::size_t>(i)].is_number()) return fail(at + "/" + key, "expected numbers");
      out(i) = v->as_array()[static_cast<std::size_t>(i)].as_double();
    }
    return true;
  }
  bool keys(const json::Value& o, const std::string& at, std::initializer_list<const char*> allowed) {
    if (!o.is_object()) return fail(at, "expected an object");
    for (const auto& m : o.as_object()) {
      bool ok = false;
      for (const char* a : allowed) ok = ok || m.key == a;
      if (!ok) return fail(at + "/" + m.key, "unknown field");
    }
    return true;
  }
};

std::string dir_of(const std::string& f) { return f.find('/') == std::string::npos ? "." : f.substr(0, f.rfind('/')); }
// A file named in a scenario: absolute as it is, relative to the scenario's folder otherwise.
std::string resolve(const std::string& scenario, const std::string& name) {
  return !name.empty() && name[0] == '/' ? name : dir_of(scenario) + "/" + name;
}

}  // namespace

SilOptions vehicle_sil_options(const Scenario& s, int index) {
  const ScenarioVehicle& v = s.vehicles[static_cast<std::size_t>(index)];
  SilOptions o = s.sil;
  o.initial_position = v.initial_position;
  o.initial_psi = v.initial_psi;
  o.seed = s.sil.seed * 1000003u + static_cast<unsigned>(index);
  return o;
}

CommonGpsError::CommonGpsError(const Scenario& s) : rng_(s.sil.seed ^ 0x9E3779B97F4A7C15ull) {
  e_ = s.gps_common_sigma_m * normal_vector(normal_, rng_);
  a_ = std::exp(-(1 / s.control_rate_hz) / s.sil.gps_correlation_s);
  b_ = s.gps_common_sigma_m * std::sqrt(1 - a_ * a_);
}

const Eigen::Vector3d& CommonGpsError::step() noexcept {
  for (int i = 0; i < 3; ++i) e_(i) = a_ * e_(i) + b_ * normal_(rng_);
  return e_;
}

std::string check_mission_offsets(const Scenario& s) {
  const AirframeLoad a = load_airframe(s.model_file);
  if (!a) return a.error;
  const OnboardLimits& l = a->limits;
  for (const ScenarioVehicle& v : s.vehicles)
    for (std::size_t i = 0; i < v.mission.tasks.size(); ++i) {
      const MissionTask& t = v.mission.tasks[i];
      if (!t.has_offset) continue;
      const double d = t.offset_m.norm();
      if (!(d >= l.formation_offset_min_m) || d > l.formation_offset_max_m) {
        char buf[160];
        std::snprintf(buf, sizeof buf, "%g m from the leader, this vehicle allows %g to %g m", d, l.formation_offset_min_m, l.formation_offset_max_m);
        return "vehicle \"" + v.id + "\": " + v.mission_file + ": /tasks/" + std::to_string(i) + "/offset_m: " + buf +
               " (" + a->model_file + ", onboard_limits)";
      }
    }
  return "";
}

ScenarioLoad load_scenario(const std::string& path) {
  const auto bytes = read_file(path);
  if (!bytes) return {{}, common::cannot_read(path)};
  return parse_scenario(*bytes, path);
}

ScenarioLoad parse_scenario(std::string_view text, const std::string& path) {
  Reader rd{path, ""};
  const json::ParseResult p = json::parse(text);
  if (!p.value) return {{}, path + ": not valid JSON: " + p.error};
  const json::Value& d = *p.value;
  Scenario s;
  s.file = path;
  if (!rd.keys(d, "", {"schema", "name", "description", "model", "duration_s", "control_rate_hz", "integration_step_s", "seed",
                       "gps", "ins", "wind", "vehicles", "events", "thesis", "layer_rates", "plant", "link", "separation_m", "obstacles"}))
    return {{}, rd.error};
  const json::Value* schema = d.find("schema");
  if (!schema || !schema->is_string() || schema->as_string() != "hfc.scenario/1") return {{}, path + ": /schema: expected \"hfc.scenario/1\""};
  if (const auto* n = d.find("name"); n && n->is_string()) s.name = n->as_string();
  if (const auto* n = d.find("description"); n && n->is_string()) s.description = n->as_string();
  const json::Value* model = d.find("model");
  if (!model || !model->is_string()) return {{}, path + ": /model: expected the SIL model file"};
  s.model_file = resolve(path, model->as_string());
  double seed = 1;
  if (!rd.number(d, "duration_s", "", s.duration_s) || !rd.number(d, "control_rate_hz", "", s.control_rate_hz, false) ||
      !rd.number(d, "integration_step_s", "", s.sil.integration_step_s, false) || !rd.number(d, "seed", "", seed, false))
    return {{}, rd.error};
  // Documented limits (docs/flight.md), checked before any work starts.
  if (!(s.duration_s > 0) || s.duration_s > kMaxScenarioDuration_s)
    return {{}, path + ": /duration_s: expected more than 0 and at most " + std::to_string(static_cast<int>(kMaxScenarioDuration_s)) + " s (24 h)"};
  if (!(s.control_rate_hz >= 1) || s.control_rate_hz > 1000) return {{}, path + ": /control_rate_hz: expected 1 to 1000 Hz"};
  if (!(s.sil.integration_step_s >= 1e-4) || s.sil.integration_step_s > 1 / s.control_rate_hz + 1e-12)
    return {{}, path + ": /integration_step_s: expected at least 0.0001 s and no longer than the control tick"};
  if (!(seed >= 0) || seed != std::floor(seed) || seed > 4294967295.0) return {{}, path + ": /seed: expected a whole number from 0 to 4294967295"};
  s.sil.seed = static_cast<unsigned>(seed);
  s.sil.sensor_period_s = 1 / s.control_rate_hz;
  std::string rigid_body_file = dir_of(s.model_file) + "/rigid_body.json";
  if (const json::Value* pl = d.find("plant")) {
    if (!rd.keys(*pl, "/plant", {"kind", "rigid_body", "command_delay_s", "sensor_delay_s", "cross_coupling", "model_perturbation", "airframe_scale"}))
      return {{}, rd.error};
    if (const json::Value* mp = pl->find("model_perturbation")) {
      double seed_mp = 1;
      ModelPerturbation& m = s.sil.model_perturbation;
      const json::Value* kind = mp->find("kind");
      if (!rd.keys(*mp, "/plant/model_perturbation", {"kind", "bound", "seed"}) ||
          !rd.number(*mp, "bound", "/plant/model_perturbation", m.bound) || !rd.number(*mp, "seed", "/plant/model_perturbation", seed_mp, false))
        return {{}, rd.error};
      if (!kind || !kind->is_string() || (kind->as_string() != "multiplicative" && kind->as_string() != "additive"))
        return {{}, path + ": /plant/model_perturbation/kind: expected \"multiplicative\" or \"additive\""};
      m.kind = kind->as_string() == "additive" ? ModelPerturbation::Kind::Additive : ModelPerturbation::Kind::Multiplicative;
      if (!(m.bound >= 0) || m.bound > 1) return {{}, path + ": /plant/model_perturbation/bound: expected 0 to 1 (a relative size)"};
      if (seed_mp < 0 || seed_mp != std::floor(seed_mp) || seed_mp > 4294967295.0)
        return {{}, path + ": /plant/model_perturbation/seed: expected a whole number from 0 to 4294967295"};
      m.seed = static_cast<unsigned>(seed_mp);
    }
    if (const json::Value* as = pl->find("airframe_scale")) {
      if (!rd.keys(*as, "/plant/airframe_scale", {"mass", "inertia"}) || !rd.number(*as, "mass", "/plant/airframe_scale", s.airframe_scale.mass, false) ||
          !rd.number(*as, "inertia", "/plant/airframe_scale", s.airframe_scale.inertia, false))
        return {{}, rd.error};
      for (const auto& [key, x] : {std::pair{"mass", s.airframe_scale.mass}, std::pair{"inertia", s.airframe_scale.inertia}})
        if (!(x >= 0.5) || x > 2) return {{}, path + ": /plant/airframe_scale/" + key + ": expected a factor from 0.5 to 2"};
    }
    if (const json::Value* cc = pl->find("cross_coupling")) {
      double seed_cc = 1;
      if (!rd.keys(*cc, "/plant/cross_coupling", {"bound", "seed"}) || !rd.number(*cc, "bound", "/plant/cross_coupling", s.sil.cross_coupling_bound) ||
          !rd.number(*cc, "seed", "/plant/cross_coupling", seed_cc, false))
        return {{}, rd.error};
      if (!(s.sil.cross_coupling_bound >= 0) || s.sil.cross_coupling_bound > 1)
        return {{}, path + ": /plant/cross_coupling/bound: expected 0 to 1 (a fraction of each row's largest entry)"};
      if (seed_cc < 0 || seed_cc != std::floor(seed_cc) || seed_cc > 4294967295.0)
        return {{}, path + ": /plant/cross_coupling/seed: expected a whole number from 0 to 4294967295"};
      s.sil.cross_coupling_seed = static_cast<unsigned>(seed_cc);
    }
    if (const json::Value* k = pl->find("kind")) {
      if (!k->is_string() || (k->as_string() != "linear" && k->as_string() != "nonlinear"))
        return {{}, path + ": /plant/kind: expected \"linear\" or \"nonlinear\""};
      s.plant = k->as_string() == "linear" ? PlantKind::Linear : PlantKind::Nonlinear;
    }
    if (const json::Value* r = pl->find("rigid_body")) {
      if (!r->is_string()) return {{}, path + ": /plant/rigid_body: expected a file name"};
      rigid_body_file = resolve(path, r->as_string());
    }
    for (const auto& [key, out] : {std::pair{"command_delay_s", &s.sil.command_delay_s}, std::pair{"sensor_delay_s", &s.sil.sensor_delay_s}}) {
      if (!rd.number(*pl, key, "/plant", *out, false)) return {{}, rd.error};
      const double steps = *out / s.sil.integration_step_s;
      if (!(*out >= 0) || *out > kMaxTransportDelay_s || std::abs(steps - std::round(steps)) > 1e-6)
        return {{}, path + ": /plant/" + key + ": expected whole integration steps (" + std::to_string(s.sil.integration_step_s) +
                        " s) from 0 to " + std::to_string(kMaxTransportDelay_s) + " s"};
    }
  }
  // The rigid body is loaded whatever the plant, so that a scenario can be flown on either.
  if (RigidBodyLoad rb = load_rigid_body(rigid_body_file); rb) {
    s.rigid_body = std::move(*rb);
    s.rigid_body->mass_kg *= s.airframe_scale.mass;
    s.rigid_body->inertia_kg_m2 *= s.airframe_scale.inertia;
    if (const std::string e = check_rigid_body(*s.rigid_body); !e.empty())
      return {{}, path + ": /plant/airframe_scale: the scaled airframe is not possible: " + e};
  } else if (s.plant == PlantKind::Nonlinear) {
    return {{}, path + ": /plant: the nonlinear plant needs the airframe's rigid body: " + rb.error};
  }
  if (const json::Value* l = d.find("link")) {
    if (!rd.keys(*l, "/link", {"loss_probability", "latency_s"}) || !rd.number(*l, "loss_probability", "/link", s.link.loss_probability, false) ||
        !rd.number(*l, "latency_s", "/link", s.link.latency_s, false))
      return {{}, rd.error};
    if (!(s.link.loss_probability >= 0) || s.link.loss_probability >= 1) return {{}, path + ": /link/loss_probability: expected 0 to less than 1"};
    const double ticks = s.link.latency_s * s.control_rate_hz;
    if (!(s.link.latency_s >= 0) || s.link.latency_s > kMaxTransportDelay_s || std::abs(ticks - std::round(ticks)) > 1e-6)
      return {{}, path + ": /link/latency_s: expected whole control ticks from 0 to " + std::to_string(kMaxTransportDelay_s) + " s"};
  }
  if (const json::Value* g = d.find("gps")) {
    if (!rd.keys(*g, "/gps", {"own_sigma_m", "common_sigma_m", "correlation_s"}) || !rd.number(*g, "own_sigma_m", "/gps", s.sil.gps_sigma_m) ||
        !rd.number(*g, "common_sigma_m", "/gps", s.gps_common_sigma_m) || !rd.number(*g, "correlation_s", "/gps", s.sil.gps_correlation_s))
      return {{}, rd.error};
  }
  if (const json::Value* n = d.find("ins")) {
    // White noise of the INS per measured quantity (1 sigma); the limits keep a typo from flying a blind vehicle.
    for (const auto& [key, out, max] : {std::tuple{"velocity_noise_m_s", &s.sil.velocity_noise_m_s, 5.0},
                                        std::tuple{"rate_noise_rad_s", &s.sil.rate_noise_rad_s, 1.0},
                                        std::tuple{"angle_noise_rad", &s.sil.angle_noise_rad, 0.5}}) {
      if (!rd.keys(*n, "/ins", {"velocity_noise_m_s", "rate_noise_rad_s", "angle_noise_rad"}) || !rd.number(*n, key, "/ins", *out, false))
        return {{}, rd.error};
      if (!(*out >= 0) || *out > max) return {{}, path + ": /ins/" + key + ": expected 0 to " + common::json::canonical(common::json::Value(max))};
    }
  }
  if (const json::Value* w = d.find("wind")) {
    if (!rd.keys(*w, "/wind", {"steps", "turbulence_sigma_m_s", "turbulence_time_constant_s"}) ||
        !rd.number(*w, "turbulence_sigma_m_s", "/wind", s.sil.turbulence_sigma_m_s, false) ||
        !rd.number(*w, "turbulence_time_constant_s", "/wind", s.sil.turbulence_time_constant_s, false))
      return {{}, rd.error};
    if (const json::Value* st = w->find("steps")) {
      if (!st->is_array()) return {{}, path + ": /wind/steps: expected an array"};
      for (std::size_t i = 0; i < st->as_array().size(); ++i) {
        WindStep ws;
        const std::string at = "/wind/steps/" + std::to_string(i);
        if (!rd.number(st->as_array()[i], "time_s", at, ws.time_s) || !rd.vec3(st->as_array()[i], "wind_m_s", at, ws.wind_m_s)) return {{}, rd.error};
        s.sil.wind_steps.push_back(ws);
      }
    }
  }
  const json::Value* vs = d.find("vehicles");
  if (!vs || !vs->is_array() || vs->as_array().empty()) return {{}, path + ": /vehicles: expected a non-empty array"};
  for (std::size_t i = 0; i < vs->as_array().size(); ++i) {
    const json::Value& v = vs->as_array()[i];
    const std::string at = "/vehicles/" + std::to_string(i);
    ScenarioVehicle sv;
    if (!rd.keys(v, at, {"id", "mission", "virtual_fixed", "initial_position_m", "initial_psi_rad", "start_mission_s"})) return {{}, rd.error};
    const json::Value* id = v.find("id");
    if (!id || !id->is_string()) return {{}, path + ": " + at + "/id: missing"};
    sv.id = id->as_string();
    for (const ScenarioVehicle& o : s.vehicles)
      if (o.id == sv.id) return {{}, path + ": " + at + "/id: \"" + sv.id + "\" is already a vehicle of the scenario (one log and one link per id)"};
    if (s.vehicles.size() >= kMaxScenarioVehicles)
      return {{}, path + ": /vehicles: more than " + std::to_string(kMaxScenarioVehicles) + " vehicles"};
    if (const json::Value* vf = v.find("virtual_fixed"); vf && vf->is_bool()) sv.virtual_fixed = vf->as_bool();
    if (!rd.vec3(v, "initial_position_m", at, sv.initial_position) || !rd.number(v, "initial_psi_rad", at, sv.initial_psi, false) ||
        !rd.number(v, "start_mission_s", at, sv.start_mission_s, false))
      return {{}, rd.error};
    if (!sv.virtual_fixed) {
      const json::Value* m = v.find("mission");
      if (!m || !m->is_string()) return {{}, path + ": " + at + "/mission: missing"};
      sv.mission_file = resolve(path, m->as_string());
      MissionLoad ml = load_mission(sv.mission_file);
      if (!ml.error.empty()) return {{}, ml.error};
      sv.mission = std::move(*ml);
    }
    s.vehicles.push_back(std::move(sv));
  }
  if (const json::Value* es = d.find("events")) {
    if (!es->is_array()) return {{}, path + ": /events: expected an array"};
    for (std::size_t i = 0; i < es->as_array().size(); ++i) {
      const json::Value& e = es->as_array()[i];
      const std::string at = "/events/" + std::to_string(i);
      ScenarioEvent ev;
      const json::Value *kind = e.find("event"), *veh = e.find("vehicle");
      if (!rd.keys(e, at, {"time_s", "event", "vehicle"}) || !rd.number(e, "time_s", at, ev.time_s)) return {{}, rd.error};
      if (!kind || !kind->is_string() || (kind->as_string() != "Fault" && kind->as_string() != "KillLink"))
        return {{}, path + ": " + at + "/event: expected \"Fault\" or \"KillLink\""};
      if (!veh || !veh->is_string()) return {{}, path + ": " + at + "/vehicle: missing"};
      ev.kind = kind->as_string() == "Fault" ? ScenarioEvent::Kind::Fault : ScenarioEvent::Kind::KillLink;
      ev.vehicle = veh->as_string();
      s.events.push_back(ev);
    }
  }
  if (const json::Value* lr = d.find("layer_rates")) {
    double sup = 1, coord = 1;
    if (!rd.keys(*lr, "/layer_rates", {"supervision_every_ticks", "coordination_every_ticks"}) ||
        !rd.number(*lr, "supervision_every_ticks", "/layer_rates", sup, false) ||
        !rd.number(*lr, "coordination_every_ticks", "/layer_rates", coord, false))
      return {{}, rd.error};
    if (sup < 1 || coord < 1 || sup != std::floor(sup) || coord != std::floor(coord))
      return {{}, path + ": /layer_rates: whole numbers of control ticks, at least 1"};
    s.stack.supervision_every = static_cast<int>(sup);
    s.stack.coordination_every = static_cast<int>(coord);
  }
  if (d.find("separation_m")) {
    if (!rd.number(d, "separation_m", "", s.separation_m)) return {{}, rd.error};
    if (!(s.separation_m > 0) || s.separation_m > 1000) return {{}, path + ": /separation_m: expected more than 0 and at most 1000 m"};
  }
  if (const json::Value* os = d.find("obstacles")) {
    if (!os->is_array()) return {{}, path + ": /obstacles: expected an array"};
    if (os->as_array().size() > kMaxScenarioObstacles)
      return {{}, path + ": /obstacles: more than " + std::to_string(kMaxScenarioObstacles) + " obstacles"};
    for (std::size_t i = 0; i < os->as_array().size(); ++i) {
      const json::Value& o = os->as_array()[i];
      const std::string at = "/obstacles/" + std::to_string(i);
      Obstacle ob;
      if (!rd.keys(o, at, {"id", "center_m", "radius_m"}) || !rd.number(o, "radius_m", at, ob.radius_m)) return {{}, rd.error};
      const json::Value* id = o.find("id");
      if (!id || !id->is_string() || id->as_string().empty()) return {{}, path + ": " + at + "/id: expected a name"};
      ob.id = id->as_string();
      for (const Obstacle& other : s.obstacles)
        if (other.id == ob.id) return {{}, path + ": " + at + "/id: \"" + ob.id + "\" names another obstacle too"};
      const json::Value* c = o.find("center_m");
      if (!c || !c->is_array() || c->as_array().size() != 2 || !c->as_array()[0].is_number() || !c->as_array()[1].is_number())
        return {{}, path + ": " + at + "/center_m: expected [north, east] in m"};
      ob.center_m = {c->as_array()[0].as_double(), c->as_array()[1].as_double()};
      if (!ob.center_m.allFinite() || ob.center_m.cwiseAbs().maxCoeff() > 1e6)
        return {{}, path + ": " + at + "/center_m: expected finite coordinates within 1e6 m"};
      if (!(ob.radius_m > 0) || ob.radius_m > 1000) return {{}, path + ": " + at + "/radius_m: expected more than 0 and at most 1000 m"};
      for (const ScenarioVehicle& v : s.vehicles)
        if ((v.initial_position.head<2>() - ob.center_m).norm() <= ob.radius_m + s.separation_m)
          return {{}, path + ": " + at + ": vehicle \"" + v.id + "\" starts within the obstacle" +
                          (s.separation_m > 0 ? " or nearer than the separation" : std::string())};
      s.obstacles.push_back(std::move(ob));
    }
  }
  if (const json::Value* t = d.find("thesis")) {
    if (!rd.keys(*t, "/thesis", {"time_to_ring1_s", "source"}) || !rd.number(*t, "time_to_ring1_s", "/thesis", s.thesis_time_to_ring1_s, false))
      return {{}, rd.error};
  }
  return {std::move(s), ""};
}

namespace {

struct Vehicle {
  const ScenarioVehicle* spec;
  std::unique_ptr<SilHardware> heli;
  std::optional<VehicleStack> stack;
  std::optional<TelemetryWriter> log;
  std::vector<double> row;  // one telemetry record, sized for this vehicle's signals
  VehicleRunSummary sum;
  bool transmitting = true;
  LeaderLink last_sent;
  std::vector<double> tick_us;
  CoordinationMode last_mode = CoordinationMode::Start;
  bool reached = false;
  double last_detection = -1;
  Eigen::Vector3d offset = Eigen::Vector3d::Zero(), default_offset = Eigen::Vector3d::Zero();  // the running task's, the gain set's
  int last_task = -1;
  bool in_formation_task = false;  // a Formation task has run: a later one with another offset reconfigures
  bool spherical = false;
  long after_ticks = 0, in_ring1_ticks = 0;
  // A follower's reference: the leader, or the follower its gain set names (a chain). Its channel is the
  // reference's broadcast (index into the run's channels).
  const Vehicle* reference = nullptr;
  std::size_t channel = 0;
};

// The leader's broadcast through LinkOptions: a message sent at tick k arrives
// at tick k + latency unless lost; the followers hold the newest arrival.
class LeaderChannel {
 public:
  /// `stream` 0 is the leader's (its draws as before chains existed); a chain's follower k sends on stream k.
  LeaderChannel(const Scenario& s, std::uint64_t stream)
      : latency_(static_cast<std::size_t>(std::lround(s.link.latency_s * s.control_rate_hz))),
        loss_(s.link.loss_probability),
        rng_(static_cast<std::uint64_t>(s.sil.seed) ^ 0xA0761D6478BD642Full ^ (stream * 0x9E3779B97F4A7C15ull)),
        slots_(latency_ + 1) {}
  /// The message a follower holds at tick k; `sent` is what the leader sends at k (the first call at each tick takes it).
  const LeaderLink& at(long k, const LeaderLink& sent) {
    if (k != tick_) {
      tick_ = k;
      const std::size_t n = slots_.size();
      slots_[static_cast<std::size_t>(k) % n] = {sent, unit_(rng_) < loss_};
      if (static_cast<std::size_t>(k) >= latency_) {
        const Slot& out = slots_[(static_cast<std::size_t>(k) - latency_) % n];
        if (!out.lost) held_ = out.message;
      }
    }
    return held_;
  }

 private:
  struct Slot {
    LeaderLink message;
    bool lost = true;
  };
  std::size_t latency_;
  double loss_;
  std::mt19937_64 rng_;
  std::uniform_real_distribution<double> unit_{0.0, 1.0};
  std::vector<Slot> slots_;
  LeaderLink held_;
  long tick_ = -1;
};

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(std::min<double>(v.size() - 1, std::floor(q * (v.size() - 1) + 0.5)))];
}

}  // namespace

RunSummary run_scenario(const Scenario& s, const GainSet& g, const std::string& out_dir,
                        const std::function<void(const std::string&)>& progress, const RunOptions& options) {
  const auto wall0 = std::chrono::steady_clock::now();
  const SilModelLoad model = load_sil_model(s.model_file);
  if (!model.error.empty()) throw std::invalid_argument(model.error);
  if (const std::string e = check_flight_binding(g, s.model_file); !e.empty()) throw std::invalid_argument(e);
  if (const std::string e = check_mission_offsets(s); !e.empty()) throw std::invalid_argument(e);
  std::error_code ec;
  if (options.write_logs) std::filesystem::create_directories(out_dir, ec);
  RunSummary out;
  out.scenario = s.name;
  out.plant = s.plant;
  out.gain_set_digest = g.digest;
  out.duration_s = s.duration_s;
  out.thesis_time_to_ring1_s = s.thesis_time_to_ring1_s;
  out.separation_m = s.separation_m;
  const double dt = 1 / s.control_rate_hz;
  std::vector<Vehicle> vs(s.vehicles.size());
  const Vehicle* leader = nullptr;
  for (std::size_t i = 0; i < vs.size(); ++i) {
    Vehicle& v = vs[i];
    v.spec = &s.vehicles[i];
    v.sum.id = v.spec->id;
    if (v.spec->virtual_fixed) {
      v.last_sent = {true, 0, v.spec->initial_position, Eigen::Vector3d::Zero()};
    } else {
      v.heli = std::make_unique<SilHardware>(s, static_cast<int>(i), *model);
      v.stack.emplace(g, v.spec->id, v.spec->mission, s.stack);
      const VehicleGains& vg = v.stack->gains();
      if (vg.formation) v.offset = v.default_offset = vg.formation->desired_offset_m, v.spherical = vg.formation->spherical;
      if (options.write_logs) {
        v.sum.log_file = out_dir + "/" + v.spec->id + ".log";
        std::string error;
        const auto fields = telemetry_fields(vg);
        v.row.resize(fields.size());
        auto log = TelemetryWriter::open(v.sum.log_file, fields, {}, error);
        if (!log) throw std::invalid_argument(error);
        v.log.emplace(std::move(*log));
      }
      v.tick_us.reserve(static_cast<std::size_t>(s.duration_s * s.control_rate_hz) + 2);
    }
    if (!leader && (v.spec->virtual_fixed || g.vehicle(v.spec->id)->role == "leader")) leader = &v;
  }
  // Every follower's reference, and one broadcast channel per vehicle that is a reference (the leader's first).
  std::vector<LeaderChannel> channels;
  channels.emplace_back(s, 0);
  for (std::size_t i = 0; i < vs.size(); ++i) {
    Vehicle& v = vs[i];
    if (!v.stack || !v.stack->gains().formation) continue;
    const std::string& r = v.stack->gains().formation->reference;
    if (r == kLeaderReference) {
      v.reference = leader;
      continue;
    }
    for (std::size_t j = 0; j < vs.size(); ++j)
      if (vs[j].spec->id == r) v.reference = &vs[j], v.channel = j + 1;
    if (!v.reference || !v.reference->heli)
      throw std::invalid_argument("vehicle \"" + v.spec->id + "\": its reference \"" + r + "\" (the gain set's formation.reference) does not fly in " + s.file);
  }
  for (std::size_t i = 0; i < vs.size(); ++i) channels.emplace_back(s, i + 1);
  std::vector<std::pair<const Vehicle*, const Vehicle*>> pair_of;  // out.pairs[i] is pair_of[i]
  for (std::size_t i = 0; i < vs.size(); ++i)
    for (std::size_t j = i + 1; j < vs.size(); ++j)
      if (vs[i].heli && vs[j].heli) {
        out.pairs.push_back({vs[i].spec->id, vs[j].spec->id});
        pair_of.emplace_back(&vs[i], &vs[j]);
      }

  std::vector<std::pair<const Vehicle*, const Obstacle*>> clearance_of;  // out.clearances[i] is clearance_of[i]
  for (const Vehicle& v : vs)
    if (v.heli)
      for (const Obstacle& ob : s.obstacles) {
        out.clearances.push_back({v.spec->id, ob.id});
        clearance_of.emplace_back(&v, &ob);
      }
  const long ticks = static_cast<long>(std::floor(s.duration_s * s.control_rate_hz + 1e-9));
  int next_progress = 1;
  for (long k = 0; k <= ticks; ++k) {
    const double t = static_cast<double>(k) * dt;
    for (const ScenarioEvent& e : s.events)
      if (e.kind == ScenarioEvent::Kind::KillLink && t >= e.time_s)
        for (auto& v : vs)
          if (v.spec->id == e.vehicle) v.transmitting = false;
    for (auto& v : vs) {
      if (v.spec->virtual_fixed && v.transmitting) v.last_sent.time_s = t;  // a virtual leader always answers
      if (!v.heli) continue;
      v.heli->sample(t);
      const StateEstimate& est = v.heli->estimate();
      TickInput in;
      in.t = t;
      in.estimate = est;
      in.start_mission = std::abs(t - v.spec->start_mission_s) < 0.5 * dt;
      in.last_ground_message_s = t;
      for (const ScenarioEvent& e : s.events)
        if (e.kind == ScenarioEvent::Kind::Fault && e.vehicle == v.spec->id && std::abs(t - e.time_s) < 0.5 * dt) in.fault = true;
      if (const Vehicle* ref = v.reference ? v.reference : leader; ref && ref != &v)
        in.leader = s.link.active() ? channels[v.reference ? v.channel : 0].at(k, ref->last_sent) : ref->last_sent;
      const auto c0 = std::chrono::steady_clock::now();
      const TickOutput o = v.stack->tick(in);
      const auto c1 = std::chrono::steady_clock::now();
      v.heli->command(o.servo);
      const double us = std::chrono::duration<double, std::micro>(c1 - c0).count();
      v.tick_us.push_back(us);
      if (us > dt * 1e6) ++v.sum.overruns;
      if (v.transmitting) v.last_sent = {true, est.time_s, est.position, o.broadcast_velocity};
      // Judge the run (outside the tick).
      const StateEstimate& tr = v.heli->plant().truth();
      const FlightEnvelope& env = v.stack->gains().envelope;
      const bool violated = envelope_violation(tr, env, v.stack->signals()) != FaultCause::None;
      v.sum.invariant_violation_ticks += violated;
      v.sum.peak_servo_rad = std::max(v.sum.peak_servo_rad, o.servo.peak());
      v.sum.saturated_ticks += o.servo.saturated;
      v.sum.hold_reference_drag_m = o.hold_drag_m;
      if (k == 0 || o.coordination != v.last_mode) v.sum.mode_timeline.emplace_back(t, o.coordination), v.last_mode = o.coordination;
      // A new Formation task's slot takes effect after this tick: its formation output still flew the old
      // slot (the stack's set_offset comes after the interface's step), so it is judged against that one;
      // a task that ends on ring 1 ends in the very tick that keeps it.
      bool new_slot = false;
      Eigen::Vector3d next_offset = v.offset;
      if (o.task != v.last_task && o.task >= 0 && static_cast<std::size_t>(o.task) < v.spec->mission.tasks.size()) {
        const MissionTask& task = v.spec->mission.tasks[static_cast<std::size_t>(o.task)];
        if (task.mode == CoordinationMode::FormationVel) {
          next_offset = task.has_offset ? task.offset_m : v.default_offset;
          new_slot = true;
        }
      }
      v.last_task = o.task;
      if (o.fault != FaultCause::None && v.sum.fault_time_s < 0) v.sum.fault_time_s = t, v.sum.fault = o.fault;
      if (o.coordination == CoordinationMode::Emergency && v.sum.emergency_time_s < 0) v.sum.emergency_time_s = t;
      if (o.regulation.mode == RegulationMode::PositionControl && !v.sum.mode_timeline.empty() && t - v.sum.mode_timeline.back().first >= 5)
      {
        const double e = (o.regulation.reference.head<2>() - est.position.head<2>()).norm();
        const std::string mode = to_string(o.coordination);
        auto it = std::find_if(v.sum.worst_tracking_error_m.begin(), v.sum.worst_tracking_error_m.end(), [&](const auto& p) { return p.first == mode; });
        if (it == v.sum.worst_tracking_error_m.end()) v.sum.worst_tracking_error_m.emplace_back(mode, e);
        else it->second = std::max(it->second, e);
      }
      double true_distance = -1;
      if (leader && leader != &v) {
        const Eigen::Vector3d leader_true = leader->heli ? leader->heli->plant().truth().position : leader->spec->initial_position;
        const double sep = (tr.position - leader_true).norm();
        // NaN is sticky here too (std::min would keep the last finite value).
        if (!std::isnan(v.sum.min_true_separation_m) && (v.sum.min_true_separation_m < 0 || !(sep >= v.sum.min_true_separation_m)))
          v.sum.min_true_separation_m = sep;
      }
      if (o.formation_active && v.stack->gains().formation) {
        const FormationGains& fg = *v.stack->gains().formation;
        const Eigen::Vector3d u = o.formation.velocity - in.leader.velocity;
        const double size = fg.bound_kind == "box" ? (fg.spherical ? u.cwiseAbs().maxCoeff() : u.head<2>().cwiseAbs().maxCoeff())
                                                   : (fg.spherical ? u.norm() : u.head<2>().norm());
        const double margin = fg.v_max_m_s - size;
        if (!(margin >= v.sum.velocity_bound_margin_m_s)) v.sum.velocity_bound_margin_m_s = margin;  // NaN (none yet) is replaced
      }
      if (const Vehicle* ref = v.reference ? v.reference : leader; o.formation_active && ref) {
        const LeaderLink& l = ref->last_sent;
        const Eigen::Vector3d reference_true = ref->heli ? ref->heli->plant().truth().position : l.position;
        Eigen::Vector3d rel = tr.position - (reference_true + v.offset);
        if (!v.spherical) rel.z() = 0;
        true_distance = rel.norm();
        const auto& f = o.formation;
        // Not on a tick that changes the slot: the interface restarts in the new slot's frame at the next step.
        if (v.sum.formation_start_cell < 0 && f.cell >= 0 && !new_slot) v.sum.formation_start_cell = f.cell, v.sum.formation_start_s = t, v.sum.formation_start_offset_m = v.offset;
        if (f.detection) {
          ++v.sum.detections;
          if (v.last_detection >= 0) {
            const double gap = t - v.last_detection;
            v.sum.min_detection_spacing_s = v.sum.min_detection_spacing_s < 0 ? gap : std::min(v.sum.min_detection_spacing_s, gap);
          }
          v.last_detection = t;
          const double delay = f.last_command_s - f.last_crossing_s;
          if (f.last_command_s >= f.last_crossing_s)
            v.sum.min_command_delay_after_crossing_s =
                v.sum.min_command_delay_after_crossing_s < 0 ? delay : std::min(v.sum.min_command_delay_after_crossing_s, delay);
          v.sum.region_timeline.emplace_back(t, "cell " + std::to_string(f.cell) + " ring " + std::to_string(f.ring));
        }
        v.sum.alarms += f.alarm;
        v.sum.resynchronisations = f.resynchronisations;
        v.sum.blend_cuts = f.blend_cuts;
        if (f.ring == 1 && f.cell >= 0 && !v.reached) {
          v.reached = true;
          if (v.sum.reconfigurations.empty()) v.sum.time_to_ring1_s = t - v.sum.mode_timeline.back().first;
          else v.sum.reconfigurations.back().time_to_ring1_s = t - v.sum.reconfigurations.back().t_s;
        }
        if (v.reached) {
          v.sum.worst_distance_after_ring1_m = std::max(v.sum.worst_distance_after_ring1_m, f.distance);
          v.sum.worst_true_distance_after_ring1_m = std::max(v.sum.worst_true_distance_after_ring1_m, true_distance);
          v.sum.left_ring1_after_reaching = v.sum.left_ring1_after_reaching || f.ring != 1;
          v.sum.max_ring_after_ring1 = std::max(v.sum.max_ring_after_ring1, f.ring);
          ++v.after_ticks;
          v.in_ring1_ticks += f.ring == 1;
        }
        v.sum.final_distance_m = f.distance;
        v.sum.final_true_distance_m = true_distance;
      }
      if (new_slot) {  // the truth is judged against the running task's slot from the next tick on
        if (v.in_formation_task && next_offset != v.offset) v.sum.reconfigurations.push_back({t, next_offset, -1}), v.reached = false;
        v.offset = next_offset;
        v.in_formation_task = true;
      }
      const Eigen::Vector3d lp = leader && leader != &v ? in.leader.position : Eigen::Vector3d::Zero();  // its reference's, as this vehicle received it
      if (v.log) {
        telemetry_row(in, o, tr, true_distance, lp, v.stack->signals(), v.row);
        v.log->record(v.row);
        if (k % 25 == 0) v.log->flush(t);
      }
      v.sum.final_phase = o.phase;
    }
    for (std::size_t i = 0; i < out.pairs.size(); ++i) {  // after every vehicle's tick: all truths at t
      out.pairs[i].record((pair_of[i].first->heli->plant().truth().position - pair_of[i].second->heli->plant().truth().position).norm(), t);
    }
    for (std::size_t i = 0; i < out.clearances.size(); ++i) {
      const Obstacle& ob = *clearance_of[i].second;
      out.clearances[i].record((clearance_of[i].first->heli->plant().truth().position.head<2>() - ob.center_m).norm() - ob.radius_m, t);
    }
    if (progress && k * 10 >= next_progress * ticks) {
      progress(s.name + ": " + std::to_string(next_progress * 10) + " % (" + std::to_string(static_cast<int>(t)) + " s simulated)");
      ++next_progress;
    }
  }
  for (auto& v : vs) {
    if (!v.heli) continue;
    if (v.log) v.log->flush(1e300);
    if (v.after_ticks > 0) v.sum.ring1_time_fraction = static_cast<double>(v.in_ring1_ticks) / static_cast<double>(v.after_ticks);
    v.sum.ticks = static_cast<long>(v.tick_us.size());
    if (v.log) {  // per-tick compute time beside the log (wall clock: not in the log, which stays bit-identical)
      std::ofstream ticks(v.sum.log_file + ".ticks");
      for (double us : v.tick_us) ticks << us << "\n";
    }
    v.sum.tick_p50_us = percentile(v.tick_us, 0.5);
    v.sum.tick_p99_us = percentile(v.tick_us, 0.99);
    v.sum.tick_max_us = v.tick_us.empty() ? 0 : *std::max_element(v.tick_us.begin(), v.tick_us.end());
    v.sum.excursions = v.heli->plant().excursions();
    out.vehicles.push_back(v.sum);
  }
  out.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  return out;
}

namespace {

std::string num(double x) {
  if (!std::isfinite(x)) return "null";
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, x);
  return std::string(buf, r.ptr);
}
std::string str(const std::string& s) {
  json::Value v(s);
  return json::canonical(v);
}

std::string reconfigurations_json(const VehicleRunSummary& v) {
  std::string o = "[";
  for (std::size_t i = 0; i < v.reconfigurations.size(); ++i) {
    const auto& r = v.reconfigurations[i];
    o += std::string(i ? ", " : "") + "{\"t_s\": " + num(r.t_s) + ", \"offset_m\": [" + num(r.offset_m.x()) + ", " + num(r.offset_m.y()) + ", " +
         num(r.offset_m.z()) + "], \"time_to_ring1_s\": " + (r.time_to_ring1_s < 0 ? std::string("null") : num(r.time_to_ring1_s)) + "}";
  }
  return o + "]";
}

}  // namespace

namespace {
// The least of a series of distances, NaN sticky: a finite distance after a NaN
// says nothing about the ticks between.
void keep_least(double& least, double& at, double d, double t) {
  if (std::isnan(least)) return;
  if (!(d >= least)) least = d, at = t;  // "not at least": a NaN d is taken too
}
}  // namespace

void PairSeparation::record(double d, double t) { keep_least(min_true_separation_m, t_s, d, t); }
void ObstacleClearance::record(double d, double t) { keep_least(min_clearance_m, t_s, d, t); }

int RunSummary::obstacle_violations() const {
  // "not at least the limit": a lost (NaN) clearance counts.
  return static_cast<int>(std::count_if(clearances.begin(), clearances.end(), [&](const ObstacleClearance& c) { return !(c.min_clearance_m >= separation_m); }));
}

int RunSummary::separation_violations() const {
  if (separation_m <= 0) return 0;
  // Written as "not at least the limit" so that a lost (NaN) distance counts.
  return static_cast<int>(std::count_if(pairs.begin(), pairs.end(), [&](const PairSeparation& p) { return !(p.min_true_separation_m >= separation_m); }));
}

std::string RunSummary::json() const {
  std::string o = "{\n  \"schema\": \"hfc.run_summary/1\",\n  \"scenario\": " + str(scenario) + ",\n  \"plant\": " + str(to_string(plant)) +
                  ",\n  \"gain_set_digest\": " + str(gain_set_digest) +
                  ",\n  \"duration_s\": " + num(duration_s) + ",\n  \"wall_s\": " + num(wall_s) + ",\n  \"vehicles\": [";
  for (std::size_t i = 0; i < vehicles.size(); ++i) {
    const VehicleRunSummary& v = vehicles[i];
    o += std::string(i ? "," : "") + "\n    {\n      \"id\": " + str(v.id) + ",\n      \"log\": " + str(v.log_file) + ",\n      \"mode_timeline\": [";
    for (std::size_t k = 0; k < v.mode_timeline.size(); ++k)
      o += std::string(k ? ", " : "") + "{\"t_s\": " + num(v.mode_timeline[k].first) + ", \"mode\": " + str(to_string(v.mode_timeline[k].second)) + "}";
    o += "],\n      \"final_phase\": " + str(SupervisionLayer::to_string(v.final_phase)) + ",\n      \"fault\": " +
         (v.fault_time_s < 0 ? std::string("null") : "{\"t_s\": " + num(v.fault_time_s) + ", \"cause\": " + str(to_string(v.fault)) + "}") +
         ",\n      \"emergency_t_s\": " + (v.emergency_time_s < 0 ? std::string("null") : num(v.emergency_time_s)) +
         ",\n      \"peak_servo_rad\": " + num(v.peak_servo_rad) + ",\n      \"saturated_ticks\": " + std::to_string(v.saturated_ticks) +
         ",\n      \"invariant_violation_ticks\": " + std::to_string(v.invariant_violation_ticks) +
         ",\n      \"hold_reference_drag_m\": " + num(v.hold_reference_drag_m) +
         ",\n      \"min_true_separation_m\": " + (v.min_true_separation_m < 0 ? std::string("null") : num(v.min_true_separation_m)) +
         ",\n      \"velocity_bound_margin_m_s\": " + num(v.velocity_bound_margin_m_s) +
         ",\n      \"worst_tracking_error_m\": {";
    for (std::size_t k = 0; k < v.worst_tracking_error_m.size(); ++k)
      o += std::string(k ? ", " : "") + str(v.worst_tracking_error_m[k].first) + ": " + num(v.worst_tracking_error_m[k].second);
    o += "}";
    if (v.detections > 0 || v.time_to_ring1_s >= 0 || v.final_distance_m >= 0) {
      o += ",\n      \"formation\": {\"time_to_ring1_s\": " + (v.time_to_ring1_s < 0 ? std::string("null") : num(v.time_to_ring1_s)) +
           ", \"start_cell\": " + (v.formation_start_cell < 0 ? std::string("null") : std::to_string(v.formation_start_cell)) +
           ", \"final_distance_m\": " + num(v.final_distance_m) + ", \"final_true_distance_m\": " + num(v.final_true_distance_m) +
           ", \"worst_distance_after_ring1_m\": " + num(v.worst_distance_after_ring1_m) +
           ", \"worst_true_distance_after_ring1_m\": " + num(v.worst_true_distance_after_ring1_m) +
           ", \"left_ring1_after_reaching\": " + (v.left_ring1_after_reaching ? "true" : "false") +
           ", \"max_ring_after_ring1\": " + std::to_string(v.max_ring_after_ring1) + ", \"ring1_time_fraction\": " + num(v.ring1_time_fraction) +
           ", \"thesis_time_to_ring1_s\": " + (thesis_time_to_ring1_s < 0 ? std::string("null") : num(thesis_time_to_ring1_s)) +
           ", \"reconfigurations\": " + reconfigurations_json(v) + ", \"resynchronisations\": " + std::to_string(v.resynchronisations) +
           ", \"detections\": " + std::to_string(v.detections) + ", \"alarms\": " + std::to_string(v.alarms) +
           ", \"blend_cuts\": " + std::to_string(v.blend_cuts) +
           ", \"off_model_detection_share\": " + (v.detections > 0 ? num(v.off_model_detection_share()) : std::string("null")) +
           ", \"min_command_delay_after_crossing_s\": " + num(v.min_command_delay_after_crossing_s) +
           ", \"min_detection_spacing_s\": " + num(v.min_detection_spacing_s) + "}";
    }
    o += ",\n      \"ticks\": {\"count\": " + std::to_string(v.ticks) + ", \"p50_us\": " + num(v.tick_p50_us) + ", \"p99_us\": " +
         num(v.tick_p99_us) + ", \"max_us\": " + num(v.tick_max_us) + ", \"overruns\": " + std::to_string(v.overruns) + "}";
    const PlantExcursions& x = v.excursions;
    o += ",\n      \"excursions\": {\"max_tilt_rad\": " + num(x.max_tilt_rad) + ", \"max_body_speed_m_s\": " + num(x.max_body_speed_m_s) +
         ", \"max_rate_rad_s\": " + num(x.max_rate_rad_s) + ", \"max_linearisation_error\": " + num(x.max_linearisation_error) +
         ", \"first_linearisation_error_above_10pct_s\": " +
         (x.first_linearisation_error_above_10pct_s < 0 ? std::string("null") : num(x.first_linearisation_error_above_10pct_s)) +
         ", \"time_linearisation_error_above_10pct_s\": " + num(x.time_linearisation_error_above_10pct_s) +
         ", \"thrust_limited_samples\": " + std::to_string(x.thrust_limited_samples) + "}\n    }";
  }
  o += "\n  ],\n  \"separation\": {\"limit_m\": " + (separation_m > 0 ? num(separation_m) : std::string("null")) +
       ", \"violations\": " + std::to_string(separation_violations()) + ", \"pairs\": [";
  for (std::size_t i = 0; i < pairs.size(); ++i)
    o += std::string(i ? "," : "") + "\n    {\"a\": " + str(pairs[i].a) + ", \"b\": " + str(pairs[i].b) +
         ", \"min_true_separation_m\": " + num(pairs[i].min_true_separation_m) + ", \"t_s\": " + num(pairs[i].t_s) + "}";
  o += std::string(pairs.empty() ? "]" : "\n  ]") + "},\n  \"obstacles\": {\"limit_m\": " + num(separation_m) +
       ", \"violations\": " + std::to_string(obstacle_violations()) + ", \"clearances\": [";
  for (std::size_t i = 0; i < clearances.size(); ++i)
    o += std::string(i ? "," : "") + "\n    {\"vehicle\": " + str(clearances[i].vehicle) + ", \"obstacle\": " + str(clearances[i].obstacle) +
         ", \"min_clearance_m\": " + num(clearances[i].min_clearance_m) + ", \"t_s\": " + num(clearances[i].t_s) + "}";
  return o + (clearances.empty() ? "]" : "\n  ]") + "}\n}\n";
}

}  // namespace hfc::flight
