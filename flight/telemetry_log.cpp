#include "flight/telemetry_log.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <array>
#include <charconv>
#include <stdexcept>
#include <cstring>
#include <fstream>
#include <sstream>

#include "common/json.hpp"
#include "common/read_file.hpp"

namespace hfc::flight {

namespace json = common::json;
using common::read_file;
namespace {

constexpr char kMagic[8] = {'H', 'F', 'C', 'L', 'O', 'G', '1', '\n'};
constexpr unsigned char kSync[16] = {0xFF, 'H', 'F', 'C', '-', 'S', 'Y', 'N', 'C', '-', 'M', 'A', 'R', 'K', 0xFF, 0x00};
constexpr std::uint8_t kSample = 1, kDropout = 2, kSyncRecord = 3, kHeaderCopy = 4;
constexpr std::size_t kRecordHead = 12, kRecordTail = 4;

constexpr std::array<std::uint32_t, 256> crc_table() {
  std::array<std::uint32_t, 256> t{};
  for (std::uint32_t i = 0; i < 256; ++i) {
    std::uint32_t c = i;
    for (int k = 0; k < 8; ++k) c = (c & 1) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
    t[i] = c;
  }
  return t;
}
constexpr auto kCrc = crc_table();

bool write_all(int fd, const unsigned char* p, std::size_t n) {
  while (n > 0) {
    const ssize_t w = ::write(fd, p, n);
    if (w <= 0) return false;
    p += w;
    n -= static_cast<std::size_t>(w);
  }
  return true;
}

template <class T>
void put(std::vector<unsigned char>& out, T v) {
  unsigned char b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));
  out.insert(out.end(), b, b + sizeof(T));
}

}  // namespace

std::uint32_t crc32(const void* data, std::size_t n, std::uint32_t crc) noexcept {
  const auto* p = static_cast<const unsigned char*>(data);
  crc = ~crc;
  for (std::size_t i = 0; i < n; ++i) crc = kCrc[(crc ^ p[i]) & 0xFF] ^ (crc >> 8);
  return ~crc;
}

std::optional<TelemetryWriter> TelemetryWriter::open(const std::string& path, const std::vector<TelemetryField>& fields,
                                                     const TelemetryOptions& o, std::string& error) {
  if (fields.empty() || fields.size() * 8 > 65535) {
    error = path + ": a log needs 1 to 8191 fields";
    return std::nullopt;
  }
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_APPEND | O_CLOEXEC, 0644);
  if (fd < 0) {
    error = path + ": cannot create the log: " + std::strerror(errno);
    return std::nullopt;
  }
  std::string header = "{\"schema\":\"hfc.telemetry/2\",\"sync_every\":" + std::to_string(o.sync_every) + ",\"fields\":[";
  // Strings through the canonical writer: a model's name with a quote or a
  // backslash in it stays one JSON string.
  auto str = [](const std::string& x) { return json::canonical(json::Value(x)); };
  for (std::size_t i = 0; i < fields.size(); ++i) {
    header += std::string(i ? "," : "") + "{\"name\":" + str(fields[i].name) + ",\"type\":\"float64\",\"unit\":" + str(fields[i].unit);
    if (!fields[i].label.empty()) header += ",\"label\":" + str(fields[i].label);
    header += "}";
  }
  header += "]}";
  if (header.size() > 65535) {
    // The header's copies are records, whose payload length is a u16.
    error = path + ": the log header (" + std::to_string(header.size()) + " bytes) exceeds the 65535 a header copy holds: fewer fields or shorter names";
    return std::nullopt;
  }
  std::vector<unsigned char> h(kMagic, kMagic + 8);
  put(h, static_cast<std::uint32_t>(header.size()));
  h.insert(h.end(), header.begin(), header.end());
  put(h, crc32(header.data(), header.size()));
  TelemetryWriter w(fd, fields.size(), o, std::vector<unsigned char>(header.begin(), header.end()));
  // The first copy follows the primary at once: one flipped bit in the primary costs no record.
  w.append_header_copy();
  h.insert(h.end(), w.out_.begin(), w.out_.end());
  w.out_.clear();
  if (!write_all(fd, h.data(), h.size()) || ::fdatasync(fd) != 0) {
    error = path + ": cannot write the log header: " + std::strerror(errno);
    return std::nullopt;  // w closes fd
  }
  return w;
}

TelemetryWriter::TelemetryWriter(int fd, std::size_t fields, const TelemetryOptions& o, std::vector<unsigned char> header)
    : fd_(fd), fields_(fields), o_(o), ring_(o.ring_samples * fields), header_(std::move(header)) {
  // Written once (resize) and emptied: its pages are mapped before the first flush.
  out_.resize((kRecordHead + fields * 8 + kRecordTail) * 64 + kRecordHead + header_.size() + kRecordTail);
  out_.clear();
}

void TelemetryWriter::append_header_copy() {
  append_record(kHeaderCopy, header_.data(), static_cast<std::uint16_t>(header_.size()));
}

TelemetryWriter::TelemetryWriter(TelemetryWriter&& w) noexcept
    : fd_(w.fd_), fields_(w.fields_), o_(w.o_), ring_(std::move(w.ring_)), head_(w.head_), count_(w.count_), seq_(w.seq_),
      pending_drops_(w.pending_drops_), dropped_total_(w.dropped_total_), since_sync_(w.since_sync_),
      syncs_since_copy_(w.syncs_since_copy_), last_sync_(w.last_sync_), header_(std::move(w.header_)), out_(std::move(w.out_)) {
  w.fd_ = -1;
}

TelemetryWriter::~TelemetryWriter() {
  if (fd_ < 0) return;
  flush(1e300);
  ::close(fd_);
}

void TelemetryWriter::record(std::span<const double> v) noexcept {
  if (count_ == o_.ring_samples || v.size() != fields_) {
    ++pending_drops_;
    ++dropped_total_;
    return;
  }
  const std::size_t slot = (head_ + count_) % o_.ring_samples;
  std::memcpy(&ring_[slot * fields_], v.data(), fields_ * sizeof(double));
  ++count_;
}

void TelemetryWriter::append_record(std::uint8_t kind, const void* payload, std::uint16_t bytes) {
  if ((kind == kSample || kind == kDropout) && ++since_sync_ >= o_.sync_every) {
    since_sync_ = 0;
    append_record(kSyncRecord, kSync, sizeof kSync);
    if (o_.header_copy_every_syncs > 0 && ++syncs_since_copy_ >= o_.header_copy_every_syncs) {
      syncs_since_copy_ = 0;
      append_header_copy();
    }
  }
  const std::size_t start = out_.size();
  out_.push_back(kind);
  out_.push_back(0);
  put(out_, bytes);
  put(out_, seq_++);
  const auto* p = static_cast<const unsigned char*>(payload);
  out_.insert(out_.end(), p, p + bytes);
  put(out_, crc32(out_.data() + start, out_.size() - start));
}

bool TelemetryWriter::flush(double now) {
  out_.clear();
  if (pending_drops_ > 0) {
    append_record(kDropout, &pending_drops_, sizeof pending_drops_);
    pending_drops_ = 0;
  }
  for (; count_ > 0; --count_, head_ = (head_ + 1) % o_.ring_samples)
    append_record(kSample, &ring_[head_ * fields_], static_cast<std::uint16_t>(fields_ * sizeof(double)));
  bool ok = write_all(fd_, out_.data(), out_.size());
  if (now - last_sync_ >= o_.sync_period_s) {
    ok = ::fdatasync(fd_) == 0 && ok;
    last_sync_ = now;
  }
  return ok;
}

TelemetryRead read_telemetry(const std::string& path) {
  TelemetryRead r;
  const auto bytes = read_file(path);
  if (!bytes) return r.error = common::cannot_read(path), r;
  const std::string& d = *bytes;
  const auto* b = reinterpret_cast<const unsigned char*>(d.data());
  if (d.size() < 16) return r.error = path + ": not an hfc telemetry log", r;
  // One damaged byte in the magic is damage, not another format: the layout then has to come from a copy.
  int magic_diff = 0;
  for (int i = 0; i < 8; ++i) magic_diff += b[i] != static_cast<unsigned char>(kMagic[i]);
  if (magic_diff > 1) return r.error = path + ": not an hfc telemetry log", r;
  // A record at q that passes every check (kind, length, CRC) for a layout of n fields
  // (n = 0: the layout is not known yet, only header copies pass); its end, or 0.
  auto valid_at = [&](std::size_t q, std::size_t n) -> std::size_t {
    if (q + kRecordHead + kRecordTail > d.size()) return 0;
    const std::uint8_t kind = b[q];
    std::uint16_t bytes = 0;
    std::memcpy(&bytes, b + q + 2, 2);
    const std::size_t end = q + kRecordHead + bytes + kRecordTail;
    if (end > d.size() || b[q + 1] != 0) return 0;
    const bool fits = n == 0 ? kind == kHeaderCopy && bytes > 0
                             : (kind == kSample && bytes == n * 8) || (kind == kDropout && bytes == 8) ||
                                   (kind == kSyncRecord && bytes == sizeof kSync) || (kind == kHeaderCopy && bytes > 0);
    if (!fits) return 0;
    std::uint32_t crc = 0;
    std::memcpy(&crc, b + end - 4, 4);
    return crc32(b + q, end - 4 - q) == crc ? end : 0;
  };
  // The layout: fields, from the header's JSON; "" or what is wrong with it.
  auto parse_layout = [&](std::string_view text) -> std::string {
    const json::ParseResult h = json::parse(text);
    const json::Value* fields = h.value ? h.value->find("fields") : nullptr;
    if (!fields || !fields->is_array() || fields->as_array().empty()) return "malformed header";
    r.fields.clear();
    for (const auto& f : fields->as_array()) {
      const json::Value *n = f.find("name"), *u = f.find("unit"), *l = f.find("label");
      if (!n || !u || !n->is_string() || !u->is_string() || (l && !l->is_string())) return "malformed field in the header";
      r.fields.push_back({n->as_string(), u->as_string(), l ? l->as_string() : std::string()});
    }
    return "";
  };
  std::uint32_t hl = 0;
  std::memcpy(&hl, b + 8, 4);
  std::string primary_problem;
  std::size_t p = 12;
  if (magic_diff != 0) {
    primary_problem = "damaged magic";
  } else if (12 + static_cast<std::size_t>(hl) + 4 > d.size()) {
    primary_problem = "truncated header";
  } else {
    std::uint32_t hc = 0;
    std::memcpy(&hc, b + 12 + hl, 4);
    if (crc32(b + 12, hl) != hc) primary_problem = "header CRC mismatch";
    else primary_problem = parse_layout(std::string_view(d.data() + 12, hl));
    if (primary_problem.empty()) p = 12 + hl + 4;
  }
  if (!primary_problem.empty()) {
    // The primary is damaged: the first intact copy gives the layout, and the
    // records are read from just after the magic (the damaged primary is skipped as bytes).
    std::size_t q = 12, end = 0;
    for (; q + kRecordHead + kRecordTail <= d.size(); ++q)
      if ((end = valid_at(q, 0)) != 0) break;
    if (end == 0 || !parse_layout(std::string_view(d.data() + q + kRecordHead, end - q - kRecordHead - kRecordTail)).empty())
      return r.fields.clear(), r.error = path + ": " + primary_problem + " and no intact header copy", r;
    r.header_from_copy = true;
  }
  const std::size_t N = r.fields.size();
  // The start of the next sync record at or after `from`, or the end. p only moves forward, so
  // the answer is remembered: no stretch is searched twice (linear in the file's size however
  // many records are damaged).
  std::size_t searched_from = 0, marker = 0;
  auto next_marker = [&](std::size_t from) {
    if (from >= searched_from && from <= marker) return marker;
    std::size_t q = from + kRecordHead;
    while (q + sizeof kSync <= d.size() && std::memcmp(b + q, kSync, sizeof kSync) != 0) ++q;
    searched_from = from;
    marker = q + sizeof kSync <= d.size() ? q - kRecordHead : d.size();
    return marker;
  };
  while (p + kRecordHead + kRecordTail <= d.size()) {
    const std::size_t end = valid_at(p, N);
    if (end == 0) {
      // Damaged or torn: the next offset, up to the next sync marker, where an intact record starts
      // (a CRC-32 match by chance has odds of 2^-32 per offset).
      const std::size_t stop = next_marker(p + 1);
      std::size_t q = p + 1;
      while (q < stop && valid_at(q, N) == 0) ++q;
      r.skipped_bytes += q - p;
      p = q;
      continue;
    }
    const std::uint8_t kind = b[p];
    std::uint64_t seq = 0;
    std::memcpy(&seq, b + p + 4, 8);
    if (kind == kSample) {
      std::vector<double> row(N);
      std::memcpy(row.data(), b + p + kRecordHead, N * 8);
      r.samples.push_back(std::move(row));
      r.sample_sequence.push_back(seq);
    } else if (kind == kDropout) {
      std::uint64_t lost = 0;
      std::memcpy(&lost, b + p + kRecordHead, 8);
      // Saturating: a count that would wrap is reported as the most a u64 says, not as a few.
      r.dropped_samples = lost > UINT64_MAX - r.dropped_samples ? UINT64_MAX : r.dropped_samples + lost;
    }
    p = end;
  }
  r.skipped_bytes += d.size() - std::min(p, d.size());
  return r;
}

namespace {
// A CSV header cell as RFC 4180 quotes it: in double quotes, quotes doubled, where it holds a comma, quote or line break.
std::string csv_cell(const std::string& s) {
  if (s.find_first_of(",\"\r\n") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}
}  // namespace

namespace {
void csv_header(const std::vector<TelemetryField>& fields, bool vehicle_column, bool with_units, std::string& out) {
  if (vehicle_column) out += with_units ? "vehicle [enum]" : "vehicle";
  for (std::size_t i = 0; i < fields.size(); ++i)
    out += (i || vehicle_column ? "," : "") + csv_cell(with_units ? fields[i].name + " [" + fields[i].unit + "]" : fields[i].name);
  out += "\n";
}

void csv_rows(const TelemetryRead& r, int vehicle, std::string& out) {
  char buf[32];
  for (const auto& row : r.samples) {
    if (vehicle >= 0) out += std::to_string(vehicle) + (row.empty() ? "" : ",");
    for (std::size_t i = 0; i < row.size(); ++i) {
      if (i) out += ',';
      const auto res = std::to_chars(buf, buf + sizeof buf, row[i]);
      out.append(buf, res.ptr);
    }
    out += "\n";
  }
}
}  // namespace

std::string telemetry_csv(const TelemetryRead& r, bool with_units) {
  std::string out;
  csv_header(r.fields, false, with_units, out);
  csv_rows(r, -1, out);
  return out;
}

std::string telemetry_csv(const std::vector<const TelemetryRead*>& logs, bool with_units) {
  if (logs.empty()) throw std::invalid_argument("no logs to merge");
  for (std::size_t k = 1; k < logs.size(); ++k) {
    bool same = logs[k]->fields.size() == logs[0]->fields.size();
    for (std::size_t i = 0; same && i < logs[k]->fields.size(); ++i)
      same = logs[k]->fields[i].name == logs[0]->fields[i].name && logs[k]->fields[i].unit == logs[0]->fields[i].unit;
    if (!same) throw std::invalid_argument("log " + std::to_string(k + 1) + " has other columns than log 1 (another airframe model?): they cannot share one table");
  }
  std::string out;
  csv_header(logs[0]->fields, true, with_units, out);
  for (std::size_t k = 0; k < logs.size(); ++k) csv_rows(*logs[k], static_cast<int>(k), out);
  return out;
}

}  // namespace hfc::flight
