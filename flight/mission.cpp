#include "flight/mission.hpp"

#include <algorithm>
#include <cmath>

#include "common/json.hpp"
#include "common/read_file.hpp"

namespace hfc::flight {

namespace json = common::json;
using common::read_file;

MissionLoad parse_mission(std::string_view text, const std::string& source) {
  Mission mission;
  auto fail = [&](const std::string& where, const std::string& what) { return MissionLoad::refused(source + ": " + where + ": " + what); };
  const json::ParseResult p = json::parse(text);
  if (!p.value) return fail("/", "not valid JSON: " + p.error);
  const json::Value& d = *p.value;
  const json::Value* schema = d.find("schema");
  if (!schema || !schema->is_string() || schema->as_string() != "hfc.mission/1") return fail("/schema", "expected \"hfc.mission/1\"");
  for (const auto& m : d.as_object())
    if (m.key != "schema" && m.key != "description" && m.key != "name" && m.key != "tasks" && m.key != "hold_drag_limit_m")
      return fail("/" + m.key, "unknown field");
  if (const json::Value* n = d.find("name"); n && n->is_string()) mission.name = n->as_string();
  if (const json::Value* l = d.find("hold_drag_limit_m")) {
    if (!l->is_number() || !(l->as_double() > 0) || !std::isfinite(l->as_double()))
      return fail("/hold_drag_limit_m", "must be a positive finite number (m)");
    mission.hold_drag_limit_m = l->as_double();
  }
  const json::Value* tasks = d.find("tasks");
  if (!tasks || !tasks->is_array() || tasks->as_array().empty()) return fail("/tasks", "expected a non-empty array");
  const auto& a = tasks->as_array();
  for (std::size_t i = 0; i < a.size(); ++i) {
    const std::string at = "/tasks/" + std::to_string(i);
    if (!a[i].is_object()) return fail(at, "expected an object");
    MissionTask t;
    const json::Value* mode = a[i].find("mode");
    if (!mode || !mode->is_string()) return fail(at + "/mode", "missing");
    const std::string& m = mode->as_string();
    bool known = false;
    for (auto c : {CoordinationMode::PathZ, CoordinationMode::PathC, CoordinationMode::Ascend, CoordinationMode::Hover,
                   CoordinationMode::Vel, CoordinationMode::Descend, CoordinationMode::FormationVel})
      if (m == to_string(c)) t.mode = c, known = true;
    if (!known) return fail(at + "/mode", "unknown task \"" + m + "\" (PathZ, PathC, Ascend, Hover, Vel, Descend, Formation)");
    for (const auto& f : a[i].as_object()) {
      if (f.key == "mode") continue;
      if (f.key == "offset_m") {
        const bool ok = f.value.is_array() && f.value.as_array().size() == 3 &&
                        std::all_of(f.value.as_array().begin(), f.value.as_array().end(), [](const json::Value& x) { return x.is_number(); });
        if (!ok) return fail(at + "/offset_m", "expected [north, east, up] in m");
        if (t.mode != CoordinationMode::FormationVel) return fail(at + "/offset_m", "only for Formation");
        for (int k = 0; k < 3; ++k) t.offset_m(k) = f.value.as_array()[static_cast<std::size_t>(k)].as_double();
        t.has_offset = true;
        continue;
      }
      if (f.key == "until") {
        if (!f.value.is_string() || f.value.as_string() != "ring_1") return fail(at + "/until", "expected \"ring_1\"");
        if (t.mode != CoordinationMode::FormationVel) return fail(at + "/until", "only for Formation");
        t.until_ring1 = true;
        continue;
      }
      const bool known_field = f.key == "duration_s" || f.key == "height_m" || f.key == "radius_m";
      if (!known_field || !f.value.is_number() || !(f.value.as_double() > 0))
        return fail(at + "/" + f.key, known_field ? "must be a positive number" : "unknown field");
      (f.key == "duration_s" ? t.duration_s : f.key == "height_m" ? t.height_m : t.radius_m) = f.value.as_double();
    }
    const bool vertical = t.mode == CoordinationMode::Ascend || t.mode == CoordinationMode::Descend;
    if (vertical != (t.height_m > 0)) return fail(at, vertical ? "Ascend/Descend need height_m" : "height_m only for Ascend/Descend");
    if (t.radius_m > 0 && t.mode != CoordinationMode::PathC) return fail(at + "/radius_m", "only for PathC");
    if (vertical && t.duration_s > 0) return fail(at + "/duration_s", "Ascend/Descend end when the height is reached");
    if (!vertical && !t.until_ring1 && t.duration_s == 0 && i + 1 != a.size())
      return fail(at + "/duration_s", "only the last task may run for ever");
    mission.tasks.push_back(t);
  }
  return {std::move(mission), ""};
}

MissionLoad load_mission(const std::string& path) {
  const auto bytes = read_file(path);
  if (!bytes) return {{}, common::cannot_read(path)};
  return parse_mission(*bytes, path);
}

bool SupervisionLayer::step(double t, bool coordination_done, bool in_ring1, MissionTask& next) noexcept {
  if (fault_ && phase_ != Phase::Emergency) {
    phase_ = Phase::Emergency;
    next = {CoordinationMode::Emergency, 0, 0};
    return true;
  }
  if (phase_ == Phase::Idle) {
    if (!start_requested_) return false;
    phase_ = Phase::Flying;
    task_ = 0;
    task_start_ = t;
    next = m_->tasks[0];
    return true;
  }
  if (phase_ != Phase::Flying) return false;
  const MissionTask& cur = m_->tasks[static_cast<std::size_t>(task_)];
  const bool last = static_cast<std::size_t>(task_) + 1 == m_->tasks.size();
  const bool timed_out = t - task_start_ >= cur.duration_s - 1e-9;
  const bool ended = cur.height_m > 0 ? coordination_done : cur.until_ring1 ? timed_out && in_ring1 : cur.duration_s > 0 && timed_out;
  if (!ended) return false;
  if (last) {
    phase_ = Phase::Finished;
    return false;
  }
  ++task_;
  task_start_ = t;
  next = m_->tasks[static_cast<std::size_t>(task_)];
  return true;
}

const char* SupervisionLayer::to_string(Phase p) noexcept {
  switch (p) {
    case Phase::Idle: return "Idle";
    case Phase::Flying: return "Flying";
    case Phase::Finished: return "Finished";
    case Phase::Emergency: return "Emergency";
  }
  return "?";
}

}  // namespace hfc::flight
