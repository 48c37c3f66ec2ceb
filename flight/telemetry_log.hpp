#pragma once
// The telemetry log: append-only binary, self-describing, recoverable.
//
//   "HFCLOG1\n" | u32 header length | header (JSON: fields with name, type,
//   unit; sync period) | u32 CRC-32 of the header | records...
//   record: u8 kind | u8 0 | u16 payload bytes | u64 sequence | payload | u32 CRC-32
//   kinds: 1 sample (one float64 per field), 2 dropout (u64: samples lost
//   when logging fell behind), 3 sync (payload: the 16-byte sync marker),
//   4 header copy (payload: the header's JSON, byte for byte).
//
// The header is written twice at the start (the primary, then a copy record)
// and copied again every `header_copy_every_syncs` sync records, so a flipped
// bit in the primary costs no data: the reader takes the layout from the first
// intact copy. (hfc.telemetry/1 logs, without copies, read as before.)
//
// A sync record is written every `sync_every` records, so a reader that meets
// a torn or corrupted record skips to the next marker and goes on: every
// complete record survives truncation, a torn write or a kill -9.
//
// Real-time use: record() copies one sample into a preallocated ring (no
// allocation, no I/O, no exceptions; a full ring counts a dropout); flush(),
// called outside the control tick, writes the ring with write(2) and
// fdatasync()s at its period.
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <utility>
#include <vector>

namespace hfc::flight {

struct TelemetryField {
  TelemetryField(std::string n, std::string u, std::string l = {}) : name(std::move(n)), unit(std::move(u)), label(std::move(l)) {}
  std::string name, unit;  ///< type: float64 for every field
  std::string label;       ///< for people (plots): "lateral body velocity V_yb"; "" = the name
};

struct TelemetryOptions {
  std::size_t ring_samples = 4096;
  int sync_every = 50;
  double sync_period_s = 1.0;  ///< fdatasync at most this often
  int header_copy_every_syncs = 100;  ///< a header copy after every this many sync records; 0 = only the one at the start
};

class TelemetryWriter {
 public:
  /// Creates (truncates) `path` and writes the header; std::nullopt with `error` set on failure.
  static std::optional<TelemetryWriter> open(const std::string& path, const std::vector<TelemetryField>& fields,
                                             const TelemetryOptions& o, std::string& error);
  TelemetryWriter(TelemetryWriter&&) noexcept;
  TelemetryWriter& operator=(TelemetryWriter&&) = delete;
  ~TelemetryWriter();

  /// Real-time: queues one sample (values.size() must equal the field count).
  void record(std::span<const double> values) noexcept;
  /// Writes what is queued; syncs to disk if `now_s` is a sync period past the last sync.
  bool flush(double now_s);
  std::size_t fields() const { return fields_; }
  std::uint64_t dropped() const { return dropped_total_; }

 private:
  TelemetryWriter(int fd, std::size_t fields, const TelemetryOptions& o, std::vector<unsigned char> header);
  void append_record(std::uint8_t kind, const void* payload, std::uint16_t bytes);
  void append_header_copy();
  int fd_;
  std::size_t fields_;
  TelemetryOptions o_;
  std::vector<double> ring_;
  std::size_t head_ = 0, count_ = 0;
  std::uint64_t seq_ = 0, pending_drops_ = 0, dropped_total_ = 0;
  int since_sync_ = 0, syncs_since_copy_ = 0;
  double last_sync_ = -1e300;
  std::vector<unsigned char> header_;  ///< the header JSON, for its copies
  std::vector<unsigned char> out_;
};

struct TelemetryRead {
  std::vector<TelemetryField> fields;
  std::vector<std::vector<double>> samples;
  std::vector<std::uint64_t> sample_sequence;
  std::uint64_t dropped_samples = 0;  ///< as the writer recorded in dropout records (saturates at 2^64 - 1)
  std::uint64_t skipped_bytes = 0;    ///< corrupted or torn data the reader stepped over
  bool header_from_copy = false;      ///< the primary header was damaged; the layout came from a copy record
  std::string error;                  ///< a header that cannot be read; samples are empty then
};

TelemetryRead read_telemetry(const std::string& path);
/// CSV: a header row "name [unit]" (with_units false: "name" alone, an
/// identifier for other tools; the units are then in the legend,
/// telemetry_legend_json), one row per sample, shortest round-trip numbers.
std::string telemetry_csv(const TelemetryRead& r, bool with_units = true);
/// Several logs of one layout in one table, a first column `vehicle` = the
/// log's index (0-based), the logs one after the other. Throws
/// std::invalid_argument naming the first log whose columns differ from the first's.
std::string telemetry_csv(const std::vector<const TelemetryRead*>& logs, bool with_units = true);

std::uint32_t crc32(const void* data, std::size_t bytes, std::uint32_t crc = 0) noexcept;

}  // namespace hfc::flight
