// Google Benchmark (gain-set issue): loading and fully verifying the 3-D
// formation gain set (n_r = 15, n_theta = 20, n_phi = 10; goal < 100 ms) and
// the 2-D flight-test set, side by side with a peer: nlohmann's parser on the
// same bytes (parse only, no verification: what the design side's reader would
// cost). Peak heap during a load is counted by replacing operator new. And
// gains verify's re-derivation of the time-to-ring-1 bound beside the load.
// Results: docs/benchmarks.md.
#include <benchmark/benchmark.h>

#include <atomic>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <new>
#include <nlohmann/json.hpp>
#include <sstream>

#include "common/sha256.hpp"
#include "common/read_file.hpp"
#include "design/gain_set_export.hpp"
#include "design/gain_set_reach_time.hpp"
#include "design/gain_set_signing.hpp"
#include "flight/airframe.hpp"
#include "flight/gain_set.hpp"
#include "flight/gain_set_signature.hpp"
#include "synthesis/formation/spherical_controllers.hpp"

namespace {
std::atomic<long long> g_live{0}, g_peak{0};
}
void* operator new(std::size_t n) {
  void* p = std::malloc(n + 16);
  if (!p) throw std::bad_alloc();
  *static_cast<std::size_t*>(p) = n;
  const long long live = g_live += static_cast<long long>(n);
  long long peak = g_peak.load();
  while (live > peak && !g_peak.compare_exchange_weak(peak, live)) {}
  return static_cast<char*>(p) + 16;
}
void operator delete(void* p) noexcept {
  if (!p) return;
  void* base = static_cast<char*>(p) - 16;
  g_live -= static_cast<long long>(*static_cast<std::size_t*>(base));
  std::free(base);
}
void operator delete(void* p, std::size_t) noexcept { operator delete(p); }

namespace hfc {
namespace {

const std::string& gain_set_text(const std::string& spec) {
  static std::map<std::string, std::string> cache;
  auto& t = cache[spec];
  if (t.empty()) {
    const GainSetSpec s = load_gain_set_spec(std::string(HFC_SOURCE_DIR) + "/data/gainsets/" + spec);
    const GainSetCandidate c = build_gain_set_candidate(s);
    ExportOptions o;
    o.created_utc = "2026-01-01T00:00:00Z";
    t = gain_set_document(s, c, check_gain_set_candidate(c, o), o);
  }
  return t;
}

// Runs `work` once per iteration and records its peak heap growth (the
// counting allocator above) in the peak_heap_MB counter.
template <class Work>
void with_peak_heap(benchmark::State& st, Work&& work) {
  long long peak = 0;
  for (auto _ : st) {
    const long long before = g_live.load();
    g_peak = before;
    work();
    peak = g_peak.load() - before;
  }
  st.counters["peak_heap_MB"] = static_cast<double>(peak) / 1e6;
}

void BM_LoadAndVerify(benchmark::State& st, const std::string& spec) {
  const std::string& text = gain_set_text(spec);
  with_peak_heap(st, [&] {
    const auto load = flight::parse_gain_set(text, spec);
    if (!load) st.SkipWithError(load.error.c_str());
    else benchmark::DoNotOptimize(load->digest.data());
  });
  st.counters["file_MB"] = static_cast<double>(text.size()) / 1e6;
}
BENCHMARK_CAPTURE(BM_LoadAndVerify, formation_3d, std::string("formation_3d.json"))->Unit(benchmark::kMillisecond);

// What a vehicle does before it flies a set (issue 14's budget: < 100 ms for
// the 3-D set): load and verify, check the Ed25519 signature, bind to the
// onboard airframe and judge the set against it (A + BF, G, the outer loop,
// every vertex value against its cell conditions).
void BM_LoadSignatureBindAndJudge(benchmark::State& st, const std::string& spec) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / "hfc_bench_gain_set";
  fs::remove_all(dir);  // the key pair is never overwritten in place
  fs::create_directories(dir);
  {
    std::ofstream(dir / "set.json") << gain_set_text(spec);
  }
  write_signing_key_pair((dir / "key").string());
  sign_gain_set((dir / "set.json").string(), (dir / "key.secret.json").string(), (dir / "signed.json").string());
  const std::string text = *common::read_file((dir / "signed.json").string());
  flight::GainSetTrust trust;
  trust.public_key = *flight::load_signing_public_key((dir / "key.public.json").string());
  const flight::AirframeLoad airframe = flight::load_airframe(std::string(HFC_SOURCE_DIR) + "/data/helion/model.json");
  if (!airframe) return st.SkipWithError(airframe.error.c_str());
  with_peak_heap(st, [&] {
    const auto load = flight::parse_gain_set(text, spec);
    if (!load) return st.SkipWithError(load.error.c_str());
    if (const std::string e = flight::check_gain_set_signature(*load, trust); !e.empty()) return st.SkipWithError(e.c_str());
    if (const std::string e = flight::bind_gain_set(*load, *airframe); !e.empty()) return st.SkipWithError(e.c_str());
    benchmark::DoNotOptimize(load->digest.data());
  });
  fs::remove_all(dir);
}
BENCHMARK_CAPTURE(BM_LoadSignatureBindAndJudge, formation_3d, std::string("formation_3d.json"))->Unit(benchmark::kMillisecond);

// The binding and judgement alone, on a set loaded once: what the onboard re-checks add to the load.
void BM_BindAndJudgeOnly(benchmark::State& st, const std::string& spec) {
  const auto load = flight::parse_gain_set(gain_set_text(spec), spec);
  const flight::AirframeLoad airframe = flight::load_airframe(std::string(HFC_SOURCE_DIR) + "/data/helion/model.json");
  if (!load || !airframe) return st.SkipWithError("the set or the airframe does not load");
  for (auto _ : st) {
    const std::string e = flight::bind_gain_set(*load, *airframe);
    if (!e.empty()) return st.SkipWithError(e.c_str());
  }
}
BENCHMARK_CAPTURE(BM_BindAndJudgeOnly, formation_3d, std::string("formation_3d.json"))->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_LoadAndVerify, flight_test_2d, std::string("flight_test_2d.json"))->Unit(benchmark::kMillisecond);

// The judgement's kernel, every vertex value of the 3-D table against its cell
// conditions, two ways side by side: range 0 builds the condition lists per cell
// and label (cell_constraints, as the judge did), range 1 takes the cell's
// facets once for all its labels (cell_facets, what the judge does now).
void BM_VertexTableMargins3D(benchmark::State& st) {
  using namespace formation;
  const auto load = flight::parse_gain_set(gain_set_text("formation_3d.json"), "formation_3d.json");
  if (!load) return st.SkipWithError(load.error.c_str());
  const flight::FormationGains* f = nullptr;
  for (const auto& v : load->vehicles)
    if (v.formation && v.formation->spherical) f = &*v.formation;
  if (!f) return st.SkipWithError("no 3-D follower");
  const SphericalPartition p(f->R_m, f->n_r, f->n_theta, f->n_phi, parse_count_convention(f->convention));
  const std::size_t L = f->labels.size();
  const int S = p.sectors(), K = p.cones();
  const bool per_cell = st.range(0) == 1;
  const VelocityBound::Kind kind = f->bound_kind == "box" ? VelocityBound::Kind::Box : VelocityBound::Kind::Ball;
  for (auto _ : st) {
    double least = std::numeric_limits<double>::infinity();
    int facets_of = -1;
    CellFacets3 facets;
    for (std::size_t slot = 0; slot < f->entry_of.size(); ++slot) {
      const int e = f->entry_of[slot];
      if (e < 0) continue;
      const int cell = static_cast<int>(slot / L);
      const SphericalCellIndex c{cell / (S * K) + 1, (cell / K) % S + 1, cell % K + 1};
      const auto l = *std::find_if(kAllLabels3.begin(), kAllLabels3.end(), [&](Label3 x) { return to_string(x) == f->labels[slot % L]; });
      std::optional<CellConstraints3> cs;
      if (per_cell && facets_of != cell) facets = cell_facets(p, c), facets_of = cell;
      if (!per_cell) cs = cell_constraints(p, c, l);
      for (int m = 0; m < 8; ++m) {
        const double* u = &f->values[(static_cast<std::size_t>(e) * 8 + static_cast<std::size_t>(m)) * 3];
        const Eigen::Vector3d v(u[0], u[1], u[2]);
        least = std::min(least, per_cell ? vertex_margin(facets, l, m, v, kind, f->v_max_m_s)
                                         : vertex_margin(cs->at[static_cast<std::size_t>(m)], v, kind, f->v_max_m_s));
      }
    }
    benchmark::DoNotOptimize(least);
  }
  st.SetLabel(per_cell ? "cell_facets once per cell" : "cell_constraints per cell and label");
}
BENCHMARK(BM_VertexTableMargins3D)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

// gains verify's second computation (design/gain_set_reach_time.hpp): the time-to-ring-1 bound re-derived
// from a loaded set (A over every commanded entry on the judged paths, B's integration), beside the load and
// verification above on the same file.
void BM_RederiveTimeToRingOne(benchmark::State& st, const std::string& spec) {
  const auto load = flight::parse_gain_set(gain_set_text(spec), spec);
  if (!load) {
    st.SkipWithError(load.error.c_str());
    return;
  }
  for (auto _ : st) {
    const ReachTimeRecheck r = recheck_reach_time(*load);
    if (!r.agrees) st.SkipWithError("the re-derived bound disagrees with the sealed figure");
    benchmark::DoNotOptimize(r.bound_s);
  }
}
BENCHMARK_CAPTURE(BM_RederiveTimeToRingOne, flight_test_2d, std::string("flight_test_2d.json"))->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_RederiveTimeToRingOne, formation_3d, std::string("formation_3d.json"))->Unit(benchmark::kMillisecond);

void BM_NlohmannParseOnly(benchmark::State& st, const std::string& spec) {
  const std::string& text = gain_set_text(spec);
  with_peak_heap(st, [&] { benchmark::DoNotOptimize(nlohmann::json::parse(text).size()); });
}
BENCHMARK_CAPTURE(BM_NlohmannParseOnly, formation_3d, std::string("formation_3d.json"))->Unit(benchmark::kMillisecond);

void BM_Sha256(benchmark::State& st) {
  const bool hardware = st.range(0) != 0;
  const std::string data(8 << 20, 'x');
  for (auto _ : st) {
    common::Sha256 h(hardware);
    h.update(data);
    benchmark::DoNotOptimize(h.digest());
  }
  st.SetBytesProcessed(static_cast<long long>(st.iterations()) * static_cast<long long>(data.size()));
  st.SetLabel(hardware && common::Sha256::hardware_accelerated() ? "SHA-NI" : "portable");
}
BENCHMARK(BM_Sha256)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace hfc

BENCHMARK_MAIN();
