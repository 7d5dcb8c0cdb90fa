#include "engine/experiment/checkpoint.h"

#include <cstring>
#include <stdexcept>

namespace edwards {

namespace {

// The last byte is the format version.
constexpr char kMagic[8] = {'E', 'D', 'W', 'C', 'K', 'P', 'T', '3'};
constexpr std::size_t kVersionByte = sizeof(kMagic) - 1;

// FNV-1a: enough to detect a torn or damaged blob.
std::uint64_t checksum(const char* data, std::size_t size) {
  std::uint64_t h = 1469598103934665603ULL;
  for (std::size_t k = 0; k < size; ++k) {
    h ^= static_cast<unsigned char>(data[k]);
    h *= 1099511628211ULL;
  }
  return h;
}

class Writer {
 public:
  template <typename T>
  void put(const T& value) {
    const auto* p = reinterpret_cast<const char*>(&value);
    out_.append(p, sizeof(T));
  }
  void put_string(const std::string& s) {
    put(static_cast<std::uint64_t>(s.size()));
    out_ += s;
  }
  std::string& str() { return out_; }

 private:
  std::string out_;
};

class Reader {
 public:
  Reader(const char* data, std::size_t size) : data_(data), size_(size) {}
  template <typename T>
  T get() {
    need(sizeof(T));
    T value;
    std::memcpy(&value, data_ + pos_, sizeof(T));
    pos_ += sizeof(T);
    return value;
  }
  std::string get_string() {
    const auto n = get<std::uint64_t>();
    need(n);
    std::string s(data_ + pos_, n);
    pos_ += n;
    return s;
  }
  bool done() const { return pos_ == size_; }

 private:
  void need(std::size_t n) const {
    if (n > size_ - pos_) throw std::invalid_argument("checkpoint is truncated");
  }
  const char* data_;
  std::size_t size_;
  std::size_t pos_ = 0;
};

}  // namespace

std::string encode_checkpoint(const Checkpoint& c) {
  Writer w;
  w.str().append(kMagic, sizeof(kMagic));
  const IntegratorState& s = c.world.state;
  w.put(static_cast<std::uint32_t>(s.kind));
  w.put(s.time_step);
  w.put(static_cast<std::uint64_t>(s.size()));
  for (const auto& rk : s.r) {
    for (double v : rk) w.put(v);
  }
  w.put(static_cast<std::uint64_t>(c.world.histories.size()));
  for (const auto& [pair, history] : c.world.histories) {
    w.put(pair.i);
    w.put(pair.j);
    w.put(history.spring);
    w.put(history.previous_tangential_speed);
  }
  w.put(c.world.time);
  w.put(c.world.steps);
  w.put(c.taps_done);
  w.put(static_cast<std::uint8_t>(c.prepared ? 1 : 0));
  w.put(c.phase_step);
  w.put(c.last_check_phi);
  // 0 not known or not prepared, 1 ended at rest, 2 hit the preparation time.
  std::uint8_t preparation = 0;
  if (c.prepared && c.prepared_at_rest) preparation = *c.prepared_at_rest ? 1 : 2;
  w.put(preparation);
  const std::uint64_t sum = checksum(w.str().data(), w.str().size());
  w.put(sum);
  return std::move(w.str());
}

Checkpoint decode_checkpoint(const std::string& blob) {
  if (blob.size() < sizeof(kMagic) + sizeof(std::uint64_t) ||
      std::memcmp(blob.data(), kMagic, kVersionByte) != 0) {
    throw std::invalid_argument("not an edwards checkpoint");
  }
  const char version = blob[kVersionByte];
  if (version != '2' && version != '3') {
    throw std::invalid_argument(std::string("checkpoint format ") + version +
                                " is not one this build reads (2, 3)");
  }
  const std::size_t body = blob.size() - sizeof(std::uint64_t);
  std::uint64_t stored;
  std::memcpy(&stored, blob.data() + body, sizeof(stored));
  if (stored != checksum(blob.data(), body)) {
    throw std::invalid_argument("checkpoint checksum mismatch (damaged)");
  }
  Reader r(blob.data() + sizeof(kMagic), body - sizeof(kMagic));
  Checkpoint c;
  IntegratorState& s = c.world.state;
  const auto kind = r.get<std::uint32_t>();
  if (kind > static_cast<std::uint32_t>(IntegratorKind::kVerlet)) {
    throw std::invalid_argument("checkpoint names an unknown integrator");
  }
  s.kind = static_cast<IntegratorKind>(kind);
  s.time_step = r.get<double>();
  const auto size = r.get<std::uint64_t>();
  if (size > (std::uint64_t{1} << 32)) throw std::invalid_argument("checkpoint is damaged");
  s.resize(size);
  for (auto& rk : s.r) {
    for (double& v : rk) v = r.get<double>();
  }
  const auto contacts = r.get<std::uint64_t>();
  if (contacts > (std::uint64_t{1} << 32)) throw std::invalid_argument("checkpoint is damaged");
  c.world.histories.resize(contacts);
  for (auto& [pair, history] : c.world.histories) {
    pair.i = r.get<std::uint32_t>();
    pair.j = r.get<std::uint32_t>();
    history.spring = r.get<double>();
    history.previous_tangential_speed = r.get<double>();
  }
  c.world.time = r.get<double>();
  c.world.steps = r.get<std::uint64_t>();
  c.taps_done = r.get<std::int32_t>();
  c.prepared = r.get<std::uint8_t>() != 0;
  c.phase_step = r.get<std::int64_t>();
  c.last_check_phi = r.get<double>();
  if (version == '2') {
    r.get_string();  // the unused generator's state
  } else {
    const auto preparation = r.get<std::uint8_t>();
    if (preparation > 2) throw std::invalid_argument("checkpoint is damaged");
    if (c.prepared && preparation != 0) c.prepared_at_rest = preparation == 1;
  }
  if (!r.done()) throw std::invalid_argument("checkpoint has trailing data");
  return c;
}

}  // namespace edwards
