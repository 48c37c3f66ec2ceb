#pragma once
// MATLAB/Octave export (`hfc-design mat`, docs/plots.md "MATLAB and Octave"):
// telemetry logs, gain sets and JSON documents (the margin report, a campaign
// summary) as variables of one MAT-file, version 5 (compressed), through
// libmatio. Control engineers live in MATLAB; the thesis's own design was
// done there.
//
// What becomes what:
//  - a telemetry log: a struct named after its file (leader.log -> leader)
//    holding every column as a double column vector under its name, `units`
//    (a struct of unit strings) and `codes` (per enumerated column, a cell
//    array: code i is element i + 1);
//  - a gain set (verified by the flight loader first): `gain_set`, with
//    digest, schema, created_utc and `vehicles.<id>`: role, airframe,
//    servo_limit_rad, envelope and `subsystems.<key>`: A, B, C, F, G, K_p,
//    gamma, gamma_star, k_p_nominal and the state, input and output names and
//    units (cell arrays);
//  - any other JSON document: a struct named after its file, objects as
//    structs, numbers as doubles, arrays of numbers as row vectors, arrays of
//    equal-length number arrays as matrices (row i = element i), other arrays
//    as cell arrays, strings as char, booleans as logical, null as [].
// Names that are not MATLAB identifiers are made so (other characters become
// '_', a leading non-letter gets an 'x', at most 63 characters, a clash gets
// a numeric suffix).
#include <string>
#include <vector>

namespace hfc::mat {

/// Writes `inputs` (logs, gain sets, JSON files; told apart by content) to
/// `out` atomically (a temporary file renamed). Throws DesignError naming the
/// input that cannot be read or the file that cannot be written; nothing is
/// written then. Returns one line per variable written ("leader: telemetry, 6001 samples x 57 columns").
std::vector<std::string> write_mat(const std::vector<std::string>& inputs, const std::string& out);

/// `name` as a MATLAB identifier (see above; not deduplicated).
std::string matlab_identifier(const std::string& name);

}  // namespace hfc::mat
