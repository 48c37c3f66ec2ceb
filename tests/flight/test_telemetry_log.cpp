// The telemetry log: what is written is read back bit for bit; after a
// truncation at any byte or a torn/corrupted record the reader recovers every
// complete record; a full ring is recorded as a dropout; CSV export.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <set>
#include <sstream>

#include "flight/signal_map.hpp"
#include "flight/telemetry_log.hpp"
#include "flight/vehicle_telemetry.hpp"
#include "flight_fixture.hpp"

namespace hfc::flight {
namespace {

std::vector<TelemetryField> fields() { return {{"t", "s"}, {"x", "m"}, {"mode", "enum"}}; }

std::string write_log(const std::string& name, int n, TelemetryOptions o = {}) {
  const std::string path = testing::run_dir("telemetry") + "/" + name;
  std::string error;
  auto w = TelemetryWriter::open(path, fields(), o, error);
  EXPECT_TRUE(w.has_value()) << error;
  for (int i = 0; i < n; ++i) {
    const double row[3] = {0.02 * i, std::sin(0.1 * i), static_cast<double>(i % 7)};
    w->record(row);
    if (i % 10 == 9) w->flush(0.02 * i);
  }
  return path;
}

std::string bytes_of(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}
void put(const std::string& path, const std::string& b) { std::ofstream(path, std::ios::binary | std::ios::trunc) << b; }

TEST(TelemetryLog, RoundTripsEveryRecordBitForBit) {
  const std::string path = write_log("round.log", 1000);
  const TelemetryRead r = read_telemetry(path);
  ASSERT_TRUE(r.error.empty()) << r.error;
  ASSERT_EQ(r.fields.size(), 3u);
  EXPECT_EQ(r.fields[1].name, "x");
  EXPECT_EQ(r.fields[1].unit, "m");
  ASSERT_EQ(r.samples.size(), 1000u);
  for (int i = 0; i < 1000; ++i) {
    EXPECT_EQ(r.samples[i][0], 0.02 * i);
    EXPECT_EQ(r.samples[i][1], std::sin(0.1 * i));
  }
  EXPECT_EQ(r.skipped_bytes, 0u);
  EXPECT_EQ(r.dropped_samples, 0u);
}

// Labels for people travel in the header; names with JSON's special
// characters stay one string; the stack's fields label each model state by
// its role ("lateral body velocity ...") and fall back to the name.
TEST(TelemetryLog, LabelsAndAwkwardNamesRoundTrip) {
  const std::string path = testing::run_dir("telemetry") + "/labels.log";
  const std::vector<TelemetryField> f = {{"t", "s", ""}, {"est_\"q\\uote", "m/s", "lateral body velocity \"q\\uote"}};
  std::string error;
  {
    auto w = TelemetryWriter::open(path, f, {}, error);
    ASSERT_TRUE(w.has_value()) << error;
    const double row[2] = {0, 1};
    w->record(row);
    w->flush(0);
  }
  const TelemetryRead r = read_telemetry(path);
  ASSERT_TRUE(r.error.empty()) << r.error;
  ASSERT_EQ(r.fields.size(), 2u);
  EXPECT_EQ(r.fields[0].label, "");
  EXPECT_EQ(r.fields[1].name, f[1].name);
  EXPECT_EQ(r.fields[1].label, f[1].label);
  // In CSV the awkward name is one quoted cell (RFC 4180), not a broken header.
  const std::string csv = telemetry_csv(r);
  EXPECT_EQ(csv.substr(0, csv.find('\n')), "t [s],\"est_\"\"q\\uote [m/s]\"");
  const TelemetryRead comma = [&] {
    const std::string p2 = testing::run_dir("telemetry") + "/comma.log";
    auto w = TelemetryWriter::open(p2, {{"a,b", "m"}}, {}, error);
    if (!w) return TelemetryRead{};  // the EXPECT below then fails, naming nothing worse
    const double row[1] = {1};
    w->record(row);
    w->flush(0);
    return read_telemetry(p2);
  }();
  EXPECT_EQ(telemetry_csv(comma).substr(0, telemetry_csv(comma).find('\n')), "\"a,b [m]\"");

  const VehicleGains& g = *testing::loaded_gain_set("single_vehicle").vehicle("helion");
  const std::vector<TelemetryField> stack = telemetry_fields(g);
  int labelled = 0;
  for (const SubsystemGains& s : g.subsystems)
    for (const NamedUnit& x : s.states) {
      const auto it = std::find_if(stack.begin(), stack.end(), [&](const TelemetryField& t) { return t.name == "est_" + x.name; });
      ASSERT_NE(it, stack.end()) << x.name;
      if (const auto role = role_of(x.role)) {
        EXPECT_EQ(it->label, std::string(role_description(*role)) + " " + x.name);
        ++labelled;
      } else {
        EXPECT_EQ(it->label, x.name);
      }
    }
  EXPECT_GE(labelled, 8);  // u v w p q r phi theta at least
  const auto v = std::find_if(stack.begin(), stack.end(), [](const TelemetryField& t) { return t.label.rfind("lateral body velocity", 0) == 0; });
  EXPECT_NE(v, stack.end());
}

TEST(TelemetryLog, RecoversEveryCompleteRecordAfterTruncationAtAnyByte) {
  const std::string path = write_log("trunc.log", 300);
  const std::string full = bytes_of(path);
  const std::size_t record = 12 + 3 * 8 + 4;
  const std::size_t header_end = full.size() - 300 * record - (300 / 50) * (12 + 16 + 4);
  for (std::size_t cut = header_end; cut <= full.size(); cut += 7) {
    put(path, full.substr(0, cut));
    const TelemetryRead r = read_telemetry(path);
    ASSERT_TRUE(r.error.empty()) << cut;
    // Every record that lies wholly before the cut survives, in order.
    for (std::size_t i = 0; i < r.samples.size(); ++i) ASSERT_EQ(r.samples[i][0], 0.02 * static_cast<double>(i)) << cut;
    std::size_t complete = 0, p = header_end;
    for (std::size_t i = 0, since_sync = 0; i < 300; ++i) {
      if (++since_sync >= 50) since_sync = 0, p += 12 + 16 + 4;
      p += record;
      if (p <= cut) complete = i + 1;
    }
    EXPECT_EQ(r.samples.size(), complete) << "cut at " << cut;
  }
}

TEST(TelemetryLog, ACorruptedStretchCostsOnlyTheRecordsItTouches) {
  const std::string path = write_log("torn.log", 400);
  std::string b = bytes_of(path);
  std::mt19937 rng(3);
  for (int k = 0; k < 5; ++k) b[b.size() / 2 + rng() % 1000] ^= 0x5A;  // a torn / corrupted stretch mid-file
  put(path, b);
  const TelemetryRead r = read_telemetry(path);
  ASSERT_TRUE(r.error.empty());
  EXPECT_GT(r.skipped_bytes, 0u);
  EXPECT_LT(r.samples.size(), 400u);
  EXPECT_GE(r.samples.size(), 400u - 5);  // each damaged byte costs at most the one record it lies in
  for (std::size_t i = 0; i < r.samples.size(); ++i) {
    const std::uint64_t seq_i = static_cast<std::uint64_t>(std::llround(r.samples[i][0] / 0.02));
    EXPECT_EQ(r.samples[i][1], std::sin(0.1 * static_cast<double>(seq_i)));  // what survives is intact
  }
}

// A flipped bit anywhere in the primary header (magic, length, JSON, CRC) costs
// no sample: the layout comes from the copy that follows it.
TEST(TelemetryLog, AnyFlippedBitInThePrimaryHeaderLosesNoRecord) {
  const std::string path = write_log("header.log", 200);
  const std::string full = bytes_of(path);
  std::uint32_t hl = 0;
  std::memcpy(&hl, full.data() + 8, 4);
  const std::size_t primary = 12 + hl + 4;
  std::mt19937 rng(11);
  for (std::size_t byte = 0; byte < primary; ++byte) {
    std::string b = full;
    b[byte] = static_cast<char>(b[byte] ^ (1u << (rng() % 8)));
    put(path, b);
    const TelemetryRead r = read_telemetry(path);
    ASSERT_TRUE(r.error.empty()) << "byte " << byte << ": " << r.error;
    ASSERT_EQ(r.fields.size(), 3u) << byte;
    EXPECT_EQ(r.fields[2].name, "mode");
    ASSERT_EQ(r.samples.size(), 200u) << "byte " << byte;
    EXPECT_EQ(r.samples[199][1], std::sin(0.1 * 199));
    // A flip in the JSON text may leave it parseable but different; the CRC still marks it damaged.
    EXPECT_TRUE(r.header_from_copy) << byte;
  }
  // Both the primary and its first copy gone: a later copy (every 2 syncs here) still gives the layout,
  // and the records before it are read too.
  TelemetryOptions o;
  o.sync_every = 10;
  o.header_copy_every_syncs = 2;
  const std::string many = bytes_of(write_log("copies.log", 200, o));
  std::string b = many;
  for (std::size_t i = 12; i < primary + 12 + hl + 4; ++i) b[i] = 0;
  put(path, b);
  const TelemetryRead r = read_telemetry(path);
  ASSERT_TRUE(r.error.empty()) << r.error;
  EXPECT_TRUE(r.header_from_copy);
  EXPECT_EQ(r.samples.size(), 200u);
  // No intact copy at all: refused, saying why.
  b = full;
  for (std::size_t i = 12; i < primary + 12 + hl + 4; ++i) b[i] = 0;
  put(path, b);
  EXPECT_NE(read_telemetry(path).error.find("no intact header copy"), std::string::npos);
}

// Damage in every record and no sync marker to jump to: each intact record is
// still found (the search for the next marker is remembered, not repeated).
TEST(TelemetryLog, DamageInEveryRecordWithoutMarkersKeepsTheIntactOnes) {
  TelemetryOptions o;
  o.sync_every = 1 << 30;
  const std::string path = write_log("nomarkers.log", 2000, o);
  std::string b = bytes_of(path);
  const std::size_t record = 12 + 3 * 8 + 4;
  const std::size_t first = b.size() - 2000 * record;
  for (std::size_t i = 0; i < 2000; i += 2) b[first + i * record + 20] ^= 0x01;  // every other record's payload
  put(path, b);
  const TelemetryRead r = read_telemetry(path);
  ASSERT_TRUE(r.error.empty());
  ASSERT_EQ(r.samples.size(), 1000u);
  for (std::size_t k = 0; k < r.samples.size(); ++k) EXPECT_EQ(r.samples[k][0], 0.02 * static_cast<double>(2 * k + 1));
  EXPECT_EQ(r.skipped_bytes, 1000 * record);
}

// Dropout counts add without wrapping: 2^64 - 1 plus more stays 2^64 - 1.
TEST(TelemetryLog, DropoutCountsSaturateInsteadOfWrapping) {
  const std::string path = write_log("dropcount.log", 5);
  std::string b = bytes_of(path);
  auto dropout = [](std::uint64_t lost, std::uint64_t seq) {
    std::string rec(12 + 8 + 4, '\0');
    rec[0] = 2;
    const std::uint16_t bytes = 8;
    std::memcpy(rec.data() + 2, &bytes, 2);
    std::memcpy(rec.data() + 4, &seq, 8);
    std::memcpy(rec.data() + 12, &lost, 8);
    const std::uint32_t crc = crc32(rec.data(), 20);
    std::memcpy(rec.data() + 20, &crc, 4);
    return rec;
  };
  b += dropout(UINT64_MAX, 100) + dropout(5, 101);
  put(path, b);
  const TelemetryRead r = read_telemetry(path);
  ASSERT_TRUE(r.error.empty());
  EXPECT_EQ(r.dropped_samples, UINT64_MAX);
  EXPECT_EQ(r.samples.size(), 5u);
}

TEST(TelemetryLog, RefusesAHeaderTooLargeForItsCopies) {
  std::vector<TelemetryField> f;
  for (int i = 0; i < 2000; ++i) f.push_back({"field_with_a_long_name_" + std::to_string(i), "m/s"});
  std::string error;
  EXPECT_FALSE(TelemetryWriter::open(testing::run_dir("telemetry") + "/big.log", f, {}, error));
  EXPECT_NE(error.find("exceeds the 65535 a header copy holds"), std::string::npos) << error;
}

TEST(TelemetryLog, AFullRingBecomesADropoutRecordAndRecordingGoesOn) {
  TelemetryOptions o;
  o.ring_samples = 8;
  const std::string path = testing::run_dir("telemetry") + "/drop.log";
  std::string error;
  auto w = TelemetryWriter::open(path, fields(), o, error);
  ASSERT_TRUE(w);
  for (int i = 0; i < 20; ++i) {  // logging falls behind: no flush for 20 samples
    const double row[3] = {double(i), 0, 0};
    w->record(row);
  }
  w->flush(0);
  const double row[3] = {99, 0, 0};
  w->record(row);
  w.reset();
  const TelemetryRead r = read_telemetry(path);
  EXPECT_EQ(r.dropped_samples, 12u);
  ASSERT_EQ(r.samples.size(), 9u);
  EXPECT_EQ(r.samples.back()[0], 99);
}

TEST(TelemetryLog, ExportsCsvWithNamedColumnsAndUnits) {
  const TelemetryRead r = read_telemetry(write_log("csv.log", 3));
  const std::string csv = telemetry_csv(r);
  EXPECT_EQ(csv.substr(0, csv.find('\n')), "t [s],x [m],mode [enum]");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 4);
  // Identifiers alone (the units go to the legend); the same rows.
  const std::string names = telemetry_csv(r, false);
  EXPECT_EQ(names.substr(0, names.find('\n')), "t,x,mode");
  EXPECT_EQ(names.substr(names.find('\n')), csv.substr(csv.find('\n')));
  EXPECT_EQ(telemetry_csv(std::vector<const TelemetryRead*>{&r, &r}, false).substr(0, 16), "vehicle,t,x,mode");
}

TEST(TelemetryLog, MergesLogsOfOneLayoutWithAVehicleColumnAndRefusesAnotherLayout) {
  const TelemetryRead a = read_telemetry(write_log("merge_a.log", 3)), b = read_telemetry(write_log("merge_b.log", 5));
  const std::string csv = telemetry_csv(std::vector<const TelemetryRead*>{&a, &b});
  std::istringstream in(csv);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "vehicle [enum],t [s],x [m],mode [enum]");
  std::vector<std::string> rows;
  while (std::getline(in, line)) rows.push_back(line);
  ASSERT_EQ(rows.size(), 8u);
  EXPECT_EQ(rows[0].substr(0, 4), "0,0,");
  EXPECT_EQ(rows[2].substr(0, 2), "0,");
  EXPECT_EQ(rows[3].substr(0, 4), "1,0,");  // the second log from its first record
  EXPECT_EQ(rows[7].substr(0, 2), "1,");
  // The rest of each row is the single-log CSV's row.
  const std::string single = telemetry_csv(b);
  EXPECT_NE(single.find(rows[7].substr(2) + "\n"), std::string::npos);

  const std::string other = testing::run_dir("telemetry") + "/merge_other.log";
  std::string error;
  auto w = TelemetryWriter::open(other, {{"t", "s"}, {"x", "ft"}, {"mode", "enum"}}, {}, error);
  ASSERT_TRUE(w) << error;
  const double row[3] = {0, 1, 2};
  w->record(row);
  w->flush(0);
  const TelemetryRead c = read_telemetry(other);
  try {
    telemetry_csv(std::vector<const TelemetryRead*>{&a, &b, &c});
    ADD_FAILURE() << "a log with another unit in a column was merged";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("log 3 has other columns than log 1"), std::string::npos) << e.what();
  }
}

TEST(TelemetryLegend, NamesEveryCodeOfEveryEnumeratedColumnAsTheFlightTypesDo) {
  const std::vector<std::string> phase = telemetry_codes("phase"), coordination = telemetry_codes("coordination_mode"),
                                 regulation = telemetry_codes("regulation_mode"), fault = telemetry_codes("fault"), link = telemetry_codes("link");
  ASSERT_EQ(phase.size(), 4u);
  for (std::size_t i = 0; i < phase.size(); ++i) EXPECT_EQ(phase[i], SupervisionLayer::to_string(static_cast<SupervisionLayer::Phase>(i)));
  for (std::size_t i = 0; i < coordination.size(); ++i) EXPECT_EQ(coordination[i], to_string(static_cast<CoordinationMode>(i)));
  for (std::size_t i = 0; i < fault.size(); ++i) EXPECT_EQ(fault[i], to_string(static_cast<FaultCause>(i)));
  // No enumerator past the legend's last: the types' names stop there (a new
  // enumerator with a name fails here until the legend names it).
  EXPECT_STREQ(SupervisionLayer::to_string(static_cast<SupervisionLayer::Phase>(phase.size())), "?");
  EXPECT_STREQ(to_string(static_cast<CoordinationMode>(coordination.size())), "?");
  EXPECT_STREQ(to_string(static_cast<FaultCause>(fault.size())), "?");
  EXPECT_EQ(regulation, (std::vector<std::string>{"start", "velocity control", "position control"}));
  EXPECT_EQ(link, (std::vector<std::string>{"fresh", "holding", "lost", "never heard"}));
  for (const auto* codes : {&phase, &coordination, &regulation, &fault, &link}) {
    for (const std::string& n : *codes) EXPECT_TRUE(!n.empty() && n != "?");
    EXPECT_EQ(std::set<std::string>(codes->begin(), codes->end()).size(), codes->size()) << "two codes share a name";
  }
  EXPECT_TRUE(telemetry_codes("est_x").empty());
}

TEST(TelemetryLegend, DescribesEveryColumnOfAFlownLogAndEveryCodeItHolds) {
  Scenario s = testing::scenario("section54_line");
  s.duration_s = 30;
  const std::string dir = testing::run_dir("legend");
  run_scenario(s, testing::loaded_gain_set("flight_test_2d"), dir);
  const TelemetryRead r = read_telemetry(dir + "/follower.log");
  ASSERT_TRUE(r.error.empty()) << r.error;
  const nlohmann::json legend = nlohmann::json::parse(telemetry_legend_json(r.fields, {"follower"}));
  EXPECT_EQ(legend["schema"], "hfc.telemetry_csv/1");
  const auto& cols = legend["columns"];
  ASSERT_EQ(cols.size(), r.fields.size() + 1);
  EXPECT_EQ(cols[0]["name"], "vehicle");
  EXPECT_EQ(cols[0]["codes"], nlohmann::json::array({"follower"}));
  std::set<std::string> enumerated;
  for (std::size_t i = 0; i < r.fields.size(); ++i) {
    const auto& c = cols[i + 1];
    EXPECT_EQ(c["name"], r.fields[i].name);
    EXPECT_EQ(c["unit"], r.fields[i].unit);
    if (r.fields[i].unit == "enum") {
      ASSERT_TRUE(c.contains("codes")) << r.fields[i].name << " is enumerated but has no codes";
      enumerated.insert(r.fields[i].name);
      for (const auto& row : r.samples) {
        const double v = row[i];
        ASSERT_TRUE(v >= 0 && v < static_cast<double>(c["codes"].size()) && v == std::floor(v)) << r.fields[i].name << " = " << v;
      }
    }
  }
  EXPECT_EQ(enumerated, (std::set<std::string>{"phase", "coordination_mode", "regulation_mode", "fault", "link"}));
  // ref_i's unit follows regulation_mode: velocity control m/s (rad/s for the yaw rate), position control m (rad for psi).
  for (const auto& c : cols) {
    if (c["name"] == "ref_1") {
      EXPECT_EQ(c["unit_by_regulation_mode"], nlohmann::json::array({"", "m/s", "m"}));
    } else if (c["name"] == "ref_3") {
      EXPECT_EQ(c["unit_by_regulation_mode"], nlohmann::json::array({"", "rad/s", "rad"}));
    }
  }

}


// For other tools, each ref_i split into two columns of one unit each, its value
// where its mode says: on the Chapter 3 mission's first 100 s (position control
// from 2 s, velocity control from 93 s).
TEST(TelemetryLegend, SplitsEachReferenceColumnIntoOneUnitEach) {
  Scenario s = testing::scenario("chapter3_mission");
  s.duration_s = 100;
  const std::string dir = testing::run_dir("split_references");
  run_scenario(s, testing::loaded_gain_set("single_vehicle"), dir);
  const TelemetryRead r = read_telemetry(dir + "/" + s.vehicles.at(0).id + ".log");
  ASSERT_TRUE(r.error.empty()) << r.error;
  const TelemetryRead split = split_reference_columns(r);
  ASSERT_EQ(split.fields.size(), r.fields.size() + 4);
  ASSERT_EQ(split.samples.size(), r.samples.size());
  auto index = [](const TelemetryRead& t, const std::string& name) {
    for (std::size_t i = 0; i < t.fields.size(); ++i)
      if (t.fields[i].name == name) return static_cast<std::ptrdiff_t>(i);
    return std::ptrdiff_t{-1};
  };
  for (const TelemetryField& f : split.fields) EXPECT_EQ(f.unit.find('|'), std::string::npos) << f.name << " [" << f.unit << "]";
  const std::ptrdiff_t mode = index(r, "regulation_mode");
  std::set<double> modes_seen;
  for (int i = 0; i < 4; ++i) {
    const std::string ref = "ref_" + std::to_string(i);
    const std::ptrdiff_t at = index(r, ref), v = index(split, ref + "_velocity"), p = index(split, ref + "_position");
    ASSERT_TRUE(at >= 0 && v >= 0 && p >= 0 && index(split, ref) < 0) << ref;
    EXPECT_EQ(split.fields[static_cast<std::size_t>(v)].unit, i == 3 ? "rad/s" : "m/s");
    EXPECT_EQ(split.fields[static_cast<std::size_t>(p)].unit, i == 3 ? "rad" : "m");
    for (std::size_t k = 0; k < r.samples.size(); ++k) {
      const double m = r.samples[k][static_cast<std::size_t>(mode)], x = r.samples[k][static_cast<std::size_t>(at)];
      const double sv = split.samples[k][static_cast<std::size_t>(v)], sp = split.samples[k][static_cast<std::size_t>(p)];
      modes_seen.insert(m);
      if (m == 1) EXPECT_TRUE(sv == x && std::isnan(sp)) << ref << " row " << k;
      else if (m == 2) EXPECT_TRUE(std::isnan(sv) && sp == x) << ref << " row " << k;
      else EXPECT_TRUE(std::isnan(sv) && std::isnan(sp)) << ref << " row " << k;
    }
  }
  EXPECT_EQ(modes_seen, (std::set<double>{0, 1, 2}));
  // Every other column as it was.
  for (const char* name : {"t", "regulation_mode", "est_x"})
    EXPECT_EQ(split.samples.back()[static_cast<std::size_t>(index(split, name))], r.samples.back()[static_cast<std::size_t>(index(r, name))]);
}

TEST(TelemetryLog, RefusesWhatIsNotALog) {
  const std::string path = testing::run_dir("telemetry") + "/bad.log";
  put(path, "not a log at all");
  EXPECT_NE(read_telemetry(path).error.find("not an hfc telemetry log"), std::string::npos);
  EXPECT_NE(read_telemetry("/nonexistent.log").error.find("cannot open"), std::string::npos);
}

}  // namespace
}  // namespace hfc::flight
