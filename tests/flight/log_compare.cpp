// log_compare A.log B.log [TOLERANCE]: whether two telemetry logs of the same
// scenario and seed describe the same flight, for the cross-built check
// (scripts/aarch64-check.sh): the same fields and records; every discrete
// field (unit enum, index or bool: modes, cells, labels, detections, faults,
// link states) equal at every record; every other field within TOLERANCE
// (default 1e-6) times max(1, |value|). Prints what it found; exit 0 same
// flight, 1 different, 2 unreadable.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "flight/telemetry_log.hpp"

int main(int argc, char** argv) {
  if (argc < 3 || argc > 4) return std::fprintf(stderr, "usage: log_compare A.log B.log [TOLERANCE]\n"), 2;
  const double tol = argc == 4 ? std::strtod(argv[3], nullptr) : 1e-6;
  const hfc::flight::TelemetryRead a = hfc::flight::read_telemetry(argv[1]), b = hfc::flight::read_telemetry(argv[2]);
  if (!a.error.empty() || !b.error.empty()) return std::fprintf(stderr, "log_compare: %s%s\n", a.error.c_str(), b.error.c_str()), 2;
  if (a.fields.size() != b.fields.size() || a.samples.size() != b.samples.size())
    return std::printf("different: %zu fields x %zu records against %zu x %zu\n", a.fields.size(), a.samples.size(), b.fields.size(), b.samples.size()), 1;
  double worst = 0;
  std::size_t worst_field = 0, worst_record = 0, differing = 0;
  for (std::size_t f = 0; f < a.fields.size(); ++f) {
    if (a.fields[f].name != b.fields[f].name) return std::printf("different: field %zu is %s against %s\n", f, a.fields[f].name.c_str(), b.fields[f].name.c_str()), 1;
    const std::string& u = a.fields[f].unit;
    const bool discrete = u == "enum" || u == "index" || u == "bool";
    for (std::size_t k = 0; k < a.samples.size(); ++k) {
      const double x = a.samples[k][f], y = b.samples[k][f];
      if (x == y || (std::isnan(x) && std::isnan(y))) continue;
      ++differing;
      if (discrete) return std::printf("different: %s at record %zu: %.17g against %.17g\n", a.fields[f].name.c_str(), k, x, y), 1;
      const double rel = std::fabs(x - y) / std::fmax(1.0, std::fabs(y));
      if (!(rel <= worst)) worst = rel, worst_field = f, worst_record = k;
    }
  }
  std::printf("%zu records: discrete fields equal; %zu continuous values differ, the largest by %.3g (%s, record %zu); tolerance %.3g\n",
              a.samples.size(), differing, worst, differing ? a.fields[worst_field].name.c_str() : "-", worst_record, tol);
  return worst <= tol ? 0 : 1;
}
