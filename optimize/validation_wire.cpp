#include "optimize/validation_wire.hpp"

#include <bit>
#include <cstring>
#include <stdexcept>

namespace quadtune {
namespace {

// Bumped whenever a field is added, removed or reordered: ranks of one job run one binary, but a
// mismatch must fail loudly rather than shift every field.
constexpr std::uint32_t kMagic = 0x51564331;  // "QVC1"
constexpr std::uint32_t kVersion = 2;  // 2: quantities as a list, the margins per case
constexpr std::uint32_t kShareMagic = 0x51455331;  // "QES1": an evaluation share, version 1

class Writer {
 public:
  void U64(std::uint64_t v) {
    for (int i = 0; i < 8; ++i) bytes_.push_back(static_cast<char>((v >> (8 * i)) & 0xffu));
  }
  void U32(std::uint32_t v) {
    for (int i = 0; i < 4; ++i) bytes_.push_back(static_cast<char>((v >> (8 * i)) & 0xffu));
  }
  void I32(int v) { U32(static_cast<std::uint32_t>(v)); }
  void Bool(bool v) { bytes_.push_back(v ? '\1' : '\0'); }
  void Double(double v) { U64(std::bit_cast<std::uint64_t>(v)); }
  void String(const std::string& s) {
    U64(s.size());
    bytes_.append(s);
  }
  [[nodiscard]] std::string Take() { return std::move(bytes_); }

 private:
  std::string bytes_;
};

class Reader {
 public:
  explicit Reader(std::string_view bytes) : bytes_(bytes) {}
  std::uint64_t U64() {
    const std::string_view b = Next(8);
    std::uint64_t v = 0;
    for (int i = 0; i < 8; ++i) v |= static_cast<std::uint64_t>(static_cast<unsigned char>(b[i])) << (8 * i);
    return v;
  }
  std::uint32_t U32() {
    const std::string_view b = Next(4);
    std::uint32_t v = 0;
    for (int i = 0; i < 4; ++i) v |= static_cast<std::uint32_t>(static_cast<unsigned char>(b[i])) << (8 * i);
    return v;
  }
  int I32() { return static_cast<int>(U32()); }
  bool Bool() {
    const char c = Next(1)[0];
    if (c != '\0' && c != '\1') throw std::runtime_error("wire message: a flag byte that is neither 0 nor 1");
    return c == '\1';
  }
  double Double() { return std::bit_cast<double>(U64()); }
  std::string String() {
    const std::uint64_t n = U64();
    if (n > bytes_.size() - at_) throw std::runtime_error("wire message: a text longer than the message");
    return std::string(Next(static_cast<std::size_t>(n)));
  }
  [[nodiscard]] std::size_t left() const { return bytes_.size() - at_; }

 private:
  std::string_view Next(std::size_t n) {
    if (n > bytes_.size() - at_) throw std::runtime_error("wire message: the message ends early");
    const std::string_view part = bytes_.substr(at_, n);
    at_ += n;
    return part;
  }
  std::string_view bytes_;
  std::size_t at_ = 0;
};

// One Put and one Get per struct, the fields in declaration order.
void Put(Writer& w, double v) { w.Double(v); }
void Get(Reader& r, double& v) { v = r.Double(); }

void Put(Writer& w, const CaseMargin& m) {
  w.I32(m.loop.kind == LoopId::Kind::kRate ? 0 : 1);
  w.I32(m.loop.axis);
  w.Bool(m.valid);
  w.Double(m.gain_margin_db);
  w.Double(m.phase_margin_deg);
  w.Double(m.peak_sensitivity_db);
}
void Get(Reader& r, CaseMargin& m) {
  const int kind = r.I32();
  if (kind != 0 && kind != 1) throw std::runtime_error("validation cases: a loop kind that is neither rate nor position");
  m.loop.kind = kind == 0 ? LoopId::Kind::kRate : LoopId::Kind::kPosition;
  m.loop.axis = r.I32();
  m.valid = r.Bool();
  m.gain_margin_db = r.Double();
  m.phase_margin_deg = r.Double();
  m.peak_sensitivity_db = r.Double();
}

void Put(Writer& w, const RunCost& c) {
  w.String(c.scenario);
  w.I32(c.spread_index);
  w.Double(c.cost);
  w.Double(c.overshoot_percent);
  w.Double(c.saturated_fraction);
  w.Bool(c.diverged);
}
void Get(Reader& r, RunCost& c) {
  c.scenario = r.String();
  c.spread_index = r.I32();
  c.cost = r.Double();
  c.overshoot_percent = r.Double();
  c.saturated_fraction = r.Double();
  c.diverged = r.Bool();
}

constexpr std::size_t kRunCostBytes = 8 + 4 + 3 * 8 + 1;  // the smallest: an empty scenario name

// A vector: its length, then each element.
template <class T>
void PutAll(Writer& w, const std::vector<T>& items) {
  w.U64(items.size());
  for (const T& item : items) Put(w, item);
}
template <class T>
void GetAll(Reader& r, std::vector<T>& items, std::size_t smallest_item_bytes) {
  const std::uint64_t n = r.U64();
  if (n > r.left() / smallest_item_bytes) throw std::runtime_error("wire message: more items than the message holds");
  items.resize(static_cast<std::size_t>(n));
  for (T& item : items) Get(r, item);
}

void Put(Writer& w, const ValidationCase& c) {
  w.I32(c.sample);
  PutAll(w, c.quantities);
  PutAll(w, c.runs);
  PutAll(w, c.margins);
  w.Double(c.cost);
  w.Bool(c.failed);
  w.String(c.why);
}
void Get(Reader& r, ValidationCase& c) {
  c.sample = r.I32();
  GetAll(r, c.quantities, 8);
  GetAll(r, c.runs, kRunCostBytes);
  GetAll(r, c.margins, 4 + 4 + 1 + 3 * 8);
  c.cost = r.Double();
  c.failed = r.Bool();
  c.why = r.String();
}

}  // namespace

std::string EncodeValidationCases(const std::vector<ValidationCase>& cases) {
  Writer w;
  w.U32(kMagic);
  w.U32(kVersion);
  PutAll(w, cases);
  return w.Take();
}

std::vector<ValidationCase> DecodeValidationCases(std::string_view bytes) {
  Reader r(bytes);
  if (r.U32() != kMagic || r.U32() != kVersion) {
    throw std::runtime_error("validation cases: not a message of this version of quadtune");
  }
  std::vector<ValidationCase> cases;
  GetAll(r, cases, 4 + 8 + 8 + 8 + 8 + 1 + 8);  // an empty case: sample, three lengths, cost, flag, why
  if (r.left() != 0) throw std::runtime_error("validation cases: bytes left after the last case");
  return cases;
}

std::string EncodeEvaluationShare(const EvaluationShare& share) {
  Writer w;
  w.U32(kShareMagic);
  PutAll(w, share.margin_violations);
  PutAll(w, share.runs);
  return w.Take();
}

EvaluationShare DecodeEvaluationShare(std::string_view bytes) {
  Reader r(bytes);
  if (r.U32() != kShareMagic) throw std::runtime_error("evaluation share: not a message of this version of quadtune");
  EvaluationShare share;
  GetAll(r, share.margin_violations, 8);
  GetAll(r, share.runs, kRunCostBytes);
  if (r.left() != 0) throw std::runtime_error("evaluation share: bytes left after the last run");
  return share;
}

}  // namespace quadtune
