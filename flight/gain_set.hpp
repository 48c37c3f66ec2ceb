#pragma once
// The gain set: the one file the design tools export and a vehicle loads
// (format: docs/gain-set.md). The loader trusts nothing it can verify: schema,
// required fields, dimensions, finite values, the SHA-256 digest, and cheap
// re-checks of its own (A + B F Hurwitz per subsystem, vertex values inside the
// velocity bound, the supervisor table well formed and nonblocking, every
// embedded validation check passed). Loading happens outside the control tick:
// it allocates and may take milliseconds; what the tick reads is plain data.
#include <cstdint>
#include <Eigen/Dense>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "common/load_result.hpp"
#include "common/json.hpp"

namespace hfc::flight {

/// The schema this workbench writes; the loader also reads /1 (no airframe
/// binding: such a set verifies but is not flown, airframe.hpp).
inline constexpr const char* kGainSetSchema = "hfc.gain_set/4";
/// Still read: /3 sets (every follower referenced to the formation's leader),
/// /2 sets (no detection band: the thesis's detector, band 0) and /1 sets (parsed, never bound to an airframe).
inline constexpr const char* kGainSetSchemaV3 = "hfc.gain_set/3";
inline constexpr const char* kGainSetSchemaV2 = "hfc.gain_set/2";
inline constexpr const char* kGainSetSchemaV1 = "hfc.gain_set/1";
/// The unit of K_p and of its box centre k_p_nominal in a gain-set file.
inline constexpr const char* kKpUnit = "1/s (output unit per position unit)";

struct NamedUnit {
  std::string name, unit;
  std::string role;  ///< airframe.hpp's vocabulary; "" if the stack needs none
};

/// One decoupled subsystem of the inner/outer loop (Sections 2.4, 3.2).
struct SubsystemGains {
  std::string key;
  std::vector<NamedUnit> states, inputs, outputs;
  Eigen::MatrixXd A, B, C;  ///< the model the gains were designed on (for the load-time re-check)
  Eigen::MatrixXd F;        ///< u = F x_in (+ ...), rad per state unit
  Eigen::MatrixXd G;        ///< feedforward, rad per output unit
  Eigen::VectorXd K_p;      ///< outer-loop P gains, (output unit/s) per m
  double k_p_nominal = 0;   ///< centre k_c of the ||G22|| box (eq. 2.23), the design spec's k_p; 0 in /1 sets
  double gamma = 0, gamma_star = 0;
  bool kp_override = false; ///< K_p outside the ||G22|| box, accepted on eigenvalues by an explicit override
};

struct FlightEnvelope {              // Inv_R of Section 3.2.3
  double altitude_min_m = 0;         ///< z > altitude_min
  double velocity_max_m_s = 0;       ///< |V_xb|, |V_yb|, |V_zb| <
  double yaw_rate_max_rad_s = 0;     ///< |omega_z| <
  double angle_max_rad = 0;          ///< |a|, |b|, |theta|, |phi| <
};

/// Reference-generator parameters of the coordination layer H_P1 (Section 3.3).
struct CoordinationParameters {
  double ascend_rate_m_s = 0, descend_rate_m_s = 0;
  double zigzag_speed_m_s = 0, zigzag_leg_m = 0, zigzag_width_m = 0;
  double circle_radius_m = 0, circle_speed_m_s = 0;
  Eigen::Vector3d velocity_command_m_s = Eigen::Vector3d::Zero();  ///< Vel mode, NED
  double position_capture_m = 0;  ///< distance at which Ascend/Descend count as done
  /// Position hold in the velocity modes (Vel, Formation): hold_axes 0 is off
  /// (the thesis's vc mode: velocity demands alone). Otherwise each held axis
  /// (kHoldX | kHoldY | kHoldZ, ground frame) also closes pc mode's position
  /// loop, with the gain of its output role (x: u, y: v, z: w), around the
  /// integral of the commanded velocity, so a P velocity loop's steady error
  /// (a wind, a trim the model lacks) does not accumulate as drift. The
  /// reference is kept within hold_band_m (m) of the vehicle (anti-windup).
  std::uint8_t hold_axes = 0;
  double hold_band_m = 0;
  /// The band in an Emergency that holds position (emergency_holds_position,
  /// coordination_layer.hpp): its command is zero, so the envelope leaves room
  /// for more hold than the velocity modes' band; 0: hold_band_m.
  double emergency_hold_band_m = 0;
  /// Heading hold (kHoldHeading, "h" in hold_axes): the yaw-rate demand also
  /// closes pc mode's heading loop (the gain of the output role r) around the
  /// integral of the commanded yaw rate, so a steady yaw moment (a crosswind
  /// on the tail) does not turn the vehicle round and round under the P
  /// yaw-rate loop. The reference is kept within hold_heading_band_rad of the
  /// heading (anti-windup; required with "h", in every velocity mode and in a
  /// holding Emergency alike).
  double hold_heading_band_rad = 0;
};
inline constexpr std::uint8_t kHoldX = 1, kHoldY = 2, kHoldZ = 4, kHoldHeading = 8;
inline constexpr std::uint8_t kHoldPosition = kHoldX | kHoldY | kHoldZ;
/// "z", "xy", "xyz", "xyzh", "h", ...: the held axes in order (x, y, z, then h
/// for the heading), each once; 0 for anything else.
std::uint8_t parse_hold_axes(std::string_view text) noexcept;
/// The inverse: "xyzh" for kHoldX | kHoldY | kHoldZ | kHoldHeading, "" for 0.
std::string hold_axes_text(std::uint8_t axes);

/// The discrete supervisor G||S_F||S_C in compressed-row form: state x's
/// transitions are edge_event/edge_next[offset[x] .. offset[x+1]), sorted by event.
struct SupervisorTable {
  enum class EventKind { Command, Alarm, Detection };
  std::vector<std::string> state_names, event_names;
  std::vector<EventKind> event_kind;
  std::vector<int> event_label;           ///< Command: index into FormationGains::labels, else -1
  /// Detection: cell indices (from = -1: d(*>to), into `to` from any other ring-1 cell while keeping), else -1
  std::vector<int> detection_from, detection_to;
  std::vector<int> offset, edge_event, edge_next;
  std::vector<int> command;               ///< per state: the enabled command event, -1 if none
  std::vector<int> region;                ///< per state: the cell of its plant region, -1 on a detection element
  std::vector<unsigned char> marked;
  std::vector<int> initial_by_cell;       ///< per cell: the initial state when the vehicle starts there
  int states() const { return static_cast<int>(state_names.size()); }
  int events() const { return static_cast<int>(event_names.size()); }
};

/// FormationGains::reference for the formation's leader.
inline constexpr const char* kLeaderReference = "leader";

/// The formation abstraction of Chapter 4 as the follower needs it onboard.
struct FormationGains {
  bool spherical = false;
  double R_m = 0;
  int n_r = 0, n_theta = 0, n_phi = 0;
  std::string convention;            ///< "cells" or "curves" (polar_partition.hpp)
  std::string bound_kind;            ///< "ball" or "box"
  double v_max_m_s = 0;
  double tau_d_s = 0;                ///< detection delay of Section 5.3.1
  /// Hysteresis of the detector: a crossing is confirmed only once the estimate
  /// is this far from the cell it left (schema /3; 0 in a /2 set), m.
  double detection_band_m = 0;
  double smoothing_s = 0;            ///< Delta t of Theorem 9
  Eigen::Vector3d desired_offset_m = Eigen::Vector3d::Zero();  ///< desired position relative to the reference (north, east, up)
  /// Whose position and velocity the partition is centred on (plus
  /// desired_offset_m): kLeaderReference, the formation's leader (the set's
  /// leader or a scenario's virtual one), or another follower's id in the set,
  /// a chain (schema /4; the leader in older sets). The loader refuses a
  /// reference to itself, to no follower of the set, or a cycle.
  std::string reference = kLeaderReference;
  std::vector<std::string> labels;   ///< "C0", "Cr+", ...
  int cells = 0, vertices = 0, dim = 0;  ///< vertices = 2^dim
  std::vector<int> entry_of;         ///< [cell * labels + label] -> entry, -1 if not feasible
  std::vector<double> values;        ///< [entry][vertex][dim], m/s
  std::vector<double> margin;        ///< per entry: the validated robustness margin (> 0)
  SupervisorTable supervisor;
};

struct VehicleGains {
  std::string id, role;  ///< role: "leader" or "follower"
  /// The airframe model the set was designed on (schema /2; empty in /1):
  /// its name and model digest (airframe.hpp), checked by bind_gain_set.
  std::string airframe, model_digest;
  double servo_limit_rad = 0;
  FlightEnvelope envelope;
  std::vector<SubsystemGains> subsystems;
  CoordinationParameters coordination;
  std::optional<FormationGains> formation;  ///< followers only
};

struct ValidationItem {
  std::string check, figure;
  bool passed = false;
};

struct GainSet {
  std::string schema;  ///< kGainSetSchema, kGainSetSchemaV3, kGainSetSchemaV2 or kGainSetSchemaV1
  std::string digest;  ///< hex SHA-256 of the canonical serialisation
  std::string document_digest;  ///< hex SHA-256 of content, created_utc and schema: what a signature signs
  std::string signature_public_key, signature;  ///< hex; empty when unsigned (gain_set_signature.hpp)
  std::string created_utc;
  std::string workbench_commit;
  std::string provenance;  ///< the provenance object, canonical JSON
  std::vector<VehicleGains> vehicles;
  std::vector<ValidationItem> validation;
  const VehicleGains* vehicle(std::string_view id) const;
};

/// How many followers deep `v` flies: 0 for a vehicle without a formation, 1
/// for a follower of the leader, k + 1 for one whose reference is k deep. Its
/// formation command is its reference's velocity plus its own field, so it
/// commands up to the leader's speed plus depth x its bound's largest speed.
/// Bounded by the set's size (a cycle, which the loader refuses, counts as that).
int chain_depth(const GainSet& g, const VehicleGains& v);

using GainSetLoad = common::LoadResult<GainSet>;

/// Parses and fully verifies a gain set held in memory; `source` names it in errors.
GainSetLoad parse_gain_set(std::string_view bytes, const std::string& source);
GainSetLoad load_gain_set(const std::string& path);

/// The digests of a parsed gain-set document (docs/gain-set.md), hex SHA-256
/// of the canonical serialisation (json.hpp) of an object made of some of its
/// members:
///  - gain_set_digest: {"content", "schema"}, the design's identity: the same
///    spec gives the same digest on every run (the creation time is outside);
///  - gain_set_document_digest: {"content", "created_utc", "schema"}, so that
///    no byte of the file's meaning can change unnoticed.
/// std::nullopt if `document` lacks one of content, created_utc, schema.
std::optional<std::string> gain_set_digest(const common::json::Value& document);
std::optional<std::string> gain_set_document_digest(const common::json::Value& document);

}  // namespace hfc::flight
