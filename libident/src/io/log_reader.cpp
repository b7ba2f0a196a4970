#include "ident/io/log_reader.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <memory>
#include <stdexcept>
#include <string_view>
#include <unordered_map>
#include <utility>

#include "ident/core/error.hpp"
#include "ident/core/memory.hpp"
#include "ident/core/parallel.hpp"
#include "ident/io/column_names.hpp"

// Design. The file is mapped whole (read() into one buffer for pipes and the like). Its data rows
// are cut into chunks at line ends; each chunk is copied with pread() into a buffer of the thread
// that reads it, its '\n's counted, and copied and parsed again (see FileView::copy for why not
// through the mapping). A data row is split on ',' in place; only the cells mapped to one of our
// columns are parsed (std::from_chars behind an exact fast path), scaled, checked and stored
// straight into the Log's final buffers, which are allocated once from an upper bound of the row
// count (the number of '\n' left) and shrunk in place at the end. Files the parallel pass does not
// take (comments, dropped rows, errors, one thread) are walked line by line through the mapping.
// Nothing is allocated per row or cell; messages are built on the error path only. Currents are
// multiplied by the drive gain as they are stored; dq is differentiated and the time steps
// summarised after the pass. Any error throws before the Log is returned, so nothing half-read
// escapes. (A file truncated by another process while it is mapped would raise SIGBUS; logs are
// not written while they are analysed.)

namespace ident {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
// drop_invalid_rows with known velocity limits: |dq| <= 2 v_max, |q(b) - q(a)| <= 2 v_max |t(b) -
// t(a)| + 0.05 rad (quantization and time-stamp jitter).
constexpr double kJumpSpeedFactor = 2.0;
constexpr double kJumpSlack = 0.05;
constexpr std::size_t kKinds = 10;

std::size_t kind_index(ColumnKind k) { return static_cast<std::size_t>(k); }

// ---------------------------------------------------------------------------------------------
// File and lines

/// A thread's buffer for the chunks it reads (FileView::copy): grown, never shrunk, not zeroed.
class ChunkBuffer {
 public:
  char* reserve(std::size_t n) {
    if (n > capacity_) {
      data_.reset(new char[n]);
      capacity_ = n;
    }
    return data_.get();
  }

 private:
  std::unique_ptr<char[]> data_;
  std::size_t capacity_ = 0;
};

// The whole file in memory: mapped (regular files), or read (pipes and the like).
class FileView {
 public:
  /// Files of `stream_from` bytes and more are streamed (see streamed()).
  FileView(const std::string& path, std::size_t stream_from) : path_(path) {
    const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) throw_input_error(path, 0, 0, std::string("cannot open: ") + std::strerror(errno));
    struct stat st {};
    if (::fstat(fd, &st) != 0 || S_ISDIR(st.st_mode)) {
      const int err = S_ISDIR(st.st_mode) ? EISDIR : errno;
      ::close(fd);
      throw_input_error(path, 0, 0, std::string("cannot read: ") + std::strerror(err));
    }
    if (S_ISREG(st.st_mode)) {
      size_ = static_cast<std::size_t>(st.st_size);
      if (size_ == 0) {
        ::close(fd);
        return;
      }
      streamed_ = size_ >= stream_from;
      piece_ = std::clamp(stream_from / 8, kMinPieceBytes, kMaxPieceBytes);
      // Pre-faulted when the line-by-line pass will read it (one thread, one chunk: split_rows);
      // the parallel pass copies its chunks instead (copy()).
      populated_ = !streamed_ && thread_count() < 2;
      const bool populate = populated_;
      void* m =
          ::mmap(nullptr, size_, PROT_READ, MAP_PRIVATE | (populate ? MAP_POPULATE : 0), fd, 0);
      if (m != MAP_FAILED) {
        fd_ = fd;  // kept for copy()
        map_ = m;
        data_ = static_cast<const char*>(m);
        return;
      }
      streamed_ = false;
    }
    read_all(path, fd, S_ISREG(st.st_mode) ? size_ : 0);
    ::close(fd);
  }
  ~FileView() {
    if (map_ != nullptr) ::munmap(map_, size_);
    if (fd_ >= 0) ::close(fd_);
  }
  FileView(const FileView&) = delete;
  FileView& operator=(const FileView&) = delete;

  [[nodiscard]] const char* data() const { return data_; }
  [[nodiscard]] std::size_t size() const { return size_; }

  /// A big mapped file is walked piece by piece: a serial walk drops the pages it has read behind
  /// it (LineCursor::drop_behind), so that the process holds a piece, not the whole file (a
  /// 10M-row log is 1.9 GB). Dropped pages come back from the page cache if a later walk reads
  /// them again (the same bytes unless the file is rewritten meanwhile: parse_rows' max_samples).
  [[nodiscard]] bool streamed() const { return streamed_; }
  /// The largest chunk the parallel pass cuts a file into (split_rows), and the granularity of a
  /// serial walk's drops: an eighth of `stream_from`, within 4-32 MB.
  [[nodiscard]] std::size_t piece_bytes() const { return piece_; }
  void drop(const char* b, const char* e) const { advise(b, e, MADV_DONTNEED); }

  /// The bytes [b, e) of the view, copied into `buf` with pread() when the file is mapped and not
  /// pre-faulted (else `b`: a read() buffer is already private, a pre-faulted mapping is read in
  /// place). The parallel passes read their chunks this way, not
  /// through the mapping: the mapping's pages are then never brought in, so they neither count in
  /// the RSS nor need dropping, and dropping pages of a process whose other threads run costs a
  /// TLB shootdown on every core (a 10M-row `ident friction` on this 2-core VM: 5.4-6.3 s of
  /// system time with the pages brought in and dropped, 2.0-2.5 s with copies). Reading a private
  /// buffer is also faster than reading page-cache pages through a mapping (docs/performance.md).
  /// @throws InputError when the file is shorter than it was when opened, or cannot be read.
  const char* copy(const char* b, const char* e, ChunkBuffer& buf) const {
    if (fd_ < 0 || populated_) return b;
    const auto n = static_cast<std::size_t>(e - b);
    char* out = buf.reserve(n);
    const auto at = static_cast<off_t>(b - data_);
    std::size_t got = 0;
    while (got < n) {
      const ssize_t r = ::pread(fd_, out + got, n - got, at + static_cast<off_t>(got));
      if (r < 0 && errno == EINTR) continue;
      if (r <= 0) {
        throw_input_error(path_, 0, 0,
                          r == 0 ? std::string("the file changed while it was read")
                                 : std::string("cannot read: ") + std::strerror(errno));
      }
      got += static_cast<std::size_t>(r);
    }
    return out;
  }

 private:
  void read_all(const std::string& path, int fd, std::size_t hint) {
    std::size_t capacity = hint > 0 ? hint : 65536;
    buf_.reset(new char[capacity]);
    size_ = 0;
    for (;;) {
      if (size_ == capacity) {  // a pipe, or the file grew: grow the buffer
        std::unique_ptr<char[]> bigger(new char[2 * capacity]);
        std::memcpy(bigger.get(), buf_.get(), size_);
        buf_ = std::move(bigger);
        capacity *= 2;
      }
      const ssize_t got = ::read(fd, buf_.get() + size_, capacity - size_);
      if (got < 0) {
        if (errno == EINTR) continue;
        const int err = errno;
        ::close(fd);
        throw_input_error(path, 0, 0, std::string("cannot read: ") + std::strerror(err));
      }
      if (got == 0) break;
      size_ += static_cast<std::size_t>(got);
    }
    data_ = buf_.get();
  }

  // Whole pages touching [b, e): a page shared with a neighbouring piece may be dropped while
  // that piece is read; it then faults back in with the same bytes.
  void advise(const char* b, const char* e, int advice) const {
    if (!streamed_ || e <= b) return;
    const auto page = static_cast<std::uintptr_t>(::sysconf(_SC_PAGESIZE));
    const auto lo = reinterpret_cast<std::uintptr_t>(b) & ~(page - 1);
    const auto hi = (reinterpret_cast<std::uintptr_t>(e) + page - 1) & ~(page - 1);
    // NOLINTNEXTLINE(performance-no-int-to-ptr): the mapping's own addresses
    (void)::madvise(reinterpret_cast<void*>(lo), hi - lo, advice);
  }

  static constexpr std::size_t kMinPieceBytes = std::size_t{4} << 20;
  static constexpr std::size_t kMaxPieceBytes = std::size_t{32} << 20;

  std::string path_;
  bool streamed_ = false;
  bool populated_ = false;  // mapped with MAP_POPULATE
  std::size_t piece_ = kMaxPieceBytes;
  int fd_ = -1;
  void* map_ = nullptr;
  std::unique_ptr<char[]> buf_;
  const char* data_ = nullptr;
  std::size_t size_ = 0;
};

struct Line {
  const char* b = nullptr;  // first character
  const char* e = nullptr;  // one past the last character, without '\n' and a trailing '\r'
  std::size_t no = 0;       // 1-based physical line number
};

class LineCursor {
 public:
  /// `lines_before`: the physical lines before `begin` (the first line read is lines_before + 1).
  LineCursor(const char* begin, const char* end, std::size_t lines_before = 0)
      : p_(begin), end_(end), no_(lines_before) {}
  bool next(Line& line) {
    if (p_ >= end_) return false;
    const void* nl = std::memchr(p_, '\n', static_cast<std::size_t>(end_ - p_));
    line.b = p_;
    line.e = nl != nullptr ? static_cast<const char*>(nl) : end_;
    p_ = nl != nullptr ? line.e + 1 : end_;
    if (line.e > line.b && line.e[-1] == '\r') --line.e;
    line.no = ++no_;
    if (file_ != nullptr && static_cast<std::size_t>(line.b - kept_) >= file_->piece_bytes()) {
      file_->drop(kept_, line.b);
      kept_ = line.b;
    }
    return true;
  }
  /// A walk over a streamed file (FileView::streamed) drops what it has read behind it, piece by
  /// piece, so that it does not bring the whole file back into memory.
  void drop_behind(const FileView& file) {
    if (!file.streamed()) return;
    file_ = &file;
    kept_ = p_;
  }
  [[nodiscard]] std::size_t lines_seen() const { return no_; }
  void set_end(const char* end) { end_ = end; }  // end >= the current position
  [[nodiscard]] std::size_t bytes_left() const { return static_cast<std::size_t>(end_ - p_); }
  [[nodiscard]] const char* end() const { return end_; }

 private:
  const char* p_;
  const char* end_;
  std::size_t no_;
  const FileView* file_ = nullptr;  // drop_behind
  const char* kept_ = nullptr;      // the first byte not dropped yet
};

inline bool is_blank(char c) { return c == ' ' || c == '\t'; }

const char* skip_blanks(const char* p, const char* e) {
  while (p < e && is_blank(*p)) ++p;
  return p;
}

const char* trim_end(const char* b, const char* e) {
  while (e > b && is_blank(e[-1])) --e;
  return e;
}

// Number parsing. Exact fast path (Clinger 1990): a decimal "[-]digits[.digits][(e|E)[+-]digits]"
// with at most 19 digits whose integer significand w <= 2^53 and whose decimal exponent |p| <= 22
// is w * 10^p or w / 10^-p: both operands are exact doubles, so the one IEEE operation rounds the
// exact decimal value correctly, i.e. gives the very double std::from_chars gives. Everything else
// (more digits, larger exponents, nan, inf, malformed text) goes to std::from_chars.
// tests/io/test_log_reader.cpp checks the two agree bit for bit on random numbers.
constexpr std::array<double, 23> kPow10{1e0,  1e1,  1e2,  1e3,  1e4,  1e5,  1e6,  1e7,
                                        1e8,  1e9,  1e10, 1e11, 1e12, 1e13, 1e14, 1e15,
                                        1e16, 1e17, 1e18, 1e19, 1e20, 1e21, 1e22};

inline bool is_digit(char c) { return static_cast<unsigned char>(c - '0') < 10; }

// Always inlined: the main pass's speed depends on it (a second call site would otherwise stop
// GCC from inlining it there).
__attribute__((always_inline)) inline std::from_chars_result parse_double(const char* b,
                                                                          const char* e,
                                                                          double& out) {
  const char* p = b;
  const bool negative = p < e && *p == '-';
  if (negative) ++p;
  std::uint64_t w = 0;
  int digits = 0;
  int exp10 = 0;
  while (p < e && is_digit(*p)) {
    w = w * 10 + static_cast<std::uint64_t>(*p - '0');
    ++digits;
    ++p;
  }
  if (p < e && *p == '.') {
    ++p;
    while (p < e && is_digit(*p)) {
      w = w * 10 + static_cast<std::uint64_t>(*p - '0');
      ++digits;
      --exp10;
      ++p;
    }
  }
  if (digits == 0 || digits > 19) return std::from_chars(b, e, out);
  if (p < e && (*p == 'e' || *p == 'E')) {
    const char* q = p + 1;
    const bool exp_negative = q < e && *q == '-';
    if (q < e && (*q == '-' || *q == '+')) ++q;
    int x = 0;
    int x_digits = 0;
    while (q < e && is_digit(*q) && x_digits < 5) {
      x = x * 10 + (*q - '0');
      ++x_digits;
      ++q;
    }
    if (x_digits == 0 || (q < e && is_digit(*q))) return std::from_chars(b, e, out);
    exp10 += exp_negative ? -x : x;
    p = q;
  }
  if (w > (std::uint64_t{1} << 53) || exp10 < -22 || exp10 > 22) return std::from_chars(b, e, out);
  double v = static_cast<double>(w);
  v = exp10 < 0 ? v / kPow10[static_cast<std::size_t>(-exp10)]
                : v * kPow10[static_cast<std::size_t>(exp10)];
  out = negative ? -v : v;
  return {p, std::errc{}};
}

enum class LineKind { kBlank, kComment, kData };

// Blank: only spaces/tabs; comment: first non-blank character '#'.
inline LineKind classify(const Line& line) {
  const char* p = line.b;
  while (p < line.e && is_blank(*p)) ++p;
  if (p == line.e) return LineKind::kBlank;
  return *p == '#' ? LineKind::kComment : LineKind::kData;
}

// 1-based character (not byte) column of `p` in `line`: UTF-8 continuation bytes do not count.
std::size_t char_column(const Line& line, const char* p) {
  std::size_t col = 1;
  for (const char* c = line.b; c < p; ++c) {
    if ((static_cast<unsigned char>(*c) & 0xC0U) != 0x80U) ++col;
  }
  return col;
}

// Start of 0-based field `field` in `line` (line.e when the row is shorter).
const char* field_begin(const Line& line, std::size_t field) {
  const char* p = line.b;
  for (std::size_t f = 0; f < field; ++f) {
    const void* comma = std::memchr(p, ',', static_cast<std::size_t>(line.e - p));
    if (comma == nullptr) return line.e;
    p = static_cast<const char*>(comma) + 1;
  }
  return skip_blanks(p, line.e);
}

std::size_t count_fields(const Line& line) {
  return 1 + static_cast<std::size_t>(std::count(line.b, line.e, ','));
}

// The text of the cell that starts at `p` (trimmed, at most 40 characters), for messages.
std::string cell_text(const char* p, const char* e) {
  p = skip_blanks(p, e);
  const void* comma = std::memchr(p, ',', static_cast<std::size_t>(e - p));
  const char* end = trim_end(p, comma != nullptr ? static_cast<const char*>(comma) : e);
  std::string s(p, end);
  if (s.size() > 40) s = s.substr(0, 37) + "...";
  return s;
}

// ---------------------------------------------------------------------------------------------
// Header and columns

// An absurdly wide header (or first row, without a header) fails before anything is built for
// its fields.
void check_width(const std::string& path, const Line& line, bool header_mode) {
  const std::size_t fields = count_fields(line);
  if (fields <= kMaxLogFields) return;
  throw_input_error(path, line.no, 1,
                    fmt::format("the {} has {} fields, more than the {} a log may have (a binary "
                                "file, or a transposed export?)",
                                header_mode ? "header" : "first data row", fields, kMaxLogFields));
}

struct HeaderField {
  std::string name;
  std::size_t column = 0;  // character column in the header line
};

// Character columns are counted on from the previous field's start, so the split is linear in
// the line's length (counting each from the line's start was quadratic in the header's width).
std::vector<HeaderField> split_header(const Line& line) {
  std::vector<HeaderField> fields;
  const char* p = line.b;
  const char* counted = line.b;  // characters before `counted` are in `col`
  std::size_t col = 1;
  for (;;) {
    const void* comma = std::memchr(p, ',', static_cast<std::size_t>(line.e - p));
    const char* fe = comma != nullptr ? static_cast<const char*>(comma) : line.e;
    const char* b = skip_blanks(p, fe);
    const char* e = trim_end(b, fe);
    if (e - b >= 2 && *b == '"' && e[-1] == '"') {
      ++b;
      --e;
    }
    for (; counted < b; ++counted) {
      if ((static_cast<unsigned char>(*counted) & 0xC0U) != 0x80U) ++col;
    }
    fields.push_back(HeaderField{std::string(b, e), col});
    if (comma == nullptr) break;
    p = fe + 1;
  }
  return fields;
}

// A header line whose every field is a number is data: the log has no header.
bool looks_like_data(const std::vector<HeaderField>& header) {
  for (const auto& f : header) {
    double v = 0.0;
    const char* b = f.name.data();
    const char* e = b + f.name.size();
    const auto res = std::from_chars(b, e, v);
    if (res.ec != std::errc{} || res.ptr != e) return false;
  }
  return true;
}

struct Slot {
  ColumnKind kind = ColumnKind::kTime;
  int joint = 0;          // 1-based; 0 for t and contact
  std::size_t field = 0;  // 0-based field index in a row
  double scale = 1.0;
  double limit = kInf;  // |value| above this is junk
  std::string their;    // their header name (empty without header)
};

std::string describe(const Slot& s) {
  const std::string ours = column_name(s.kind, s.joint);
  if (s.their.empty() || s.their == ours) return fmt::format("{} (field {})", ours, s.field + 1);
  return fmt::format("{} (field {} '{}')", ours, s.field + 1, s.their);
}

double limit_for(ColumnKind kind, const PlausibilityLimits& lim) {
  switch (kind) {
    case ColumnKind::kQ:
    case ColumnKind::kQDes:
      return lim.q;
    case ColumnKind::kDq:
    case ColumnKind::kDqDes:
      return lim.dq;
    case ColumnKind::kTau:
    case ColumnKind::kTauJ:
      return lim.tau;
    case ColumnKind::kCurrent:
      return lim.current;
    case ColumnKind::kTemp:
      return lim.temperature;
    case ColumnKind::kTime:
    case ColumnKind::kContact:
      return kInf;
  }
  return kInf;
}

std::string_view unit_of(ColumnKind kind) {
  switch (kind) {
    case ColumnKind::kQ:
    case ColumnKind::kQDes:
      return "rad";
    case ColumnKind::kDq:
    case ColumnKind::kDqDes:
      return "rad/s";
    case ColumnKind::kTau:
    case ColumnKind::kTauJ:
      return "N·m";
    case ColumnKind::kCurrent:
      return "A";
    case ColumnKind::kTemp:
      return "°C";
    case ColumnKind::kTime:
      return "s";
    case ColumnKind::kContact:
      return "";
  }
  return "";
}

// Everything needed to resolve our columns to fields of the rows.
struct Layout {
  const std::string& path;
  const LogOptions& opts;
  bool header_mode;
  const std::vector<HeaderField>& header;
  std::size_t header_line;
  const Line& first_row;  // first data row (valid until the main pass moves on)
  std::size_t width;      // fields per row
};

// "path:line:col:" of a missing-column problem: the map's `columns:` key when a map is used,
// else the start of the header line.
[[noreturn]] void fail_missing(const Layout& L, const std::string& message) {
  const ColumnMap* map = L.opts.columns;
  if (map != nullptr)
    throw_input_error(map->path, map->line, map->column, "key 'columns': " + message);
  if (L.header_mode) throw_input_error(L.path, L.header_line, 1, message);
  throw_input_error(L.path, L.first_row.no, 1, message);
}

// Per (kind, joint): index into the slots, or -1.
class SlotTable {
 public:
  explicit SlotTable(int n) : n_(n), at_(kKinds * static_cast<std::size_t>(n + 1), -1) {}
  long& operator()(ColumnKind k, int joint) {
    return at_[kind_index(k) * static_cast<std::size_t>(n_ + 1) + static_cast<std::size_t>(joint)];
  }
  int count(ColumnKind k) {
    int c = 0;
    for (int j = 1; j <= n_; ++j) c += (*this)(k, j) >= 0 ? 1 : 0;
    return c;
  }
  std::string missing(ColumnKind k) {
    std::string s;
    for (int j = 1; j <= n_; ++j) {
      if ((*this)(k, j) < 0) s += (s.empty() ? "" : ", ") + column_name(k, j);
    }
    return s;
  }

 private:
  int n_;
  std::vector<long> at_;
};

// Header name -> (its first field, its second field or 0), so that a column map's names are
// found in time linear in the header's width plus the map's size.
using HeaderIndex = std::unordered_map<std::string_view, std::pair<std::size_t, std::size_t>>;

HeaderIndex index_header(const std::vector<HeaderField>& header) {
  HeaderIndex index;
  index.reserve(header.size());
  for (std::size_t k = 0; k < header.size(); ++k) {
    const auto [it, inserted] = index.try_emplace(header[k].name, k, 0);
    if (!inserted && it->second.second == 0) it->second.second = k;
  }
  return index;
}

// Completeness: t, every q<j>, every tau<j> or every i<j>; optional families all or none; a
// drive gain for every joint when the drive columns are currents.
void check_complete(const Layout& L, SlotTable& table, const std::vector<Slot>& slots) {
  const int n = L.opts.n_joints;
  const ColumnMap* map = L.opts.columns;
  if (table(ColumnKind::kTime, 0) < 0) {
    std::string hint;
    if (map == nullptr && looks_like_data(L.header)) {
      hint = fmt::format(
          "; line {} looks like data: a log without a header needs a column map "
          "with 'header: false'",
          L.header_line);
    }
    fail_missing(L, "missing required column 't'" + hint);
  }
  if (table.count(ColumnKind::kQ) < n) {
    fail_missing(L, fmt::format("missing required column(s) {} (the robot has {} joints)",
                                table.missing(ColumnKind::kQ), n));
  }
  const int n_tau = table.count(ColumnKind::kTau);
  const int n_cur = table.count(ColumnKind::kCurrent);
  if (n_tau > 0 && n_cur > 0) {
    fail_missing(L,
                 "both drive torques tau<j> and motor currents i<j> are present: give one of the "
                 "two (a column map chooses)");
  }
  if (n_tau == 0 && n_cur == 0) {
    fail_missing(L, fmt::format("missing required columns tau1..tau{0} (drive torque, N·m) or "
                                "i1..i{0} (motor current, A)",
                                n));
  }
  const ColumnKind drive = n_tau > 0 ? ColumnKind::kTau : ColumnKind::kCurrent;
  if (table.count(drive) < n) {
    fail_missing(L, fmt::format("missing required column(s) {} (the robot has {} joints)",
                                table.missing(drive), n));
  }
  for (ColumnKind k : {ColumnKind::kDq, ColumnKind::kDqDes, ColumnKind::kQDes, ColumnKind::kTauJ,
                       ColumnKind::kTemp}) {
    const int c = table.count(k);
    if (c > 0 && c < n) {
      fail_missing(L, fmt::format("{}<j> columns are given for some joints only: missing {} (give "
                                  "all {} or none)",
                                  column_prefix(k), table.missing(k), n));
    }
  }

  // Currents need a drive gain for every joint.
  if (drive == ColumnKind::kCurrent) {
    const Eigen::VectorXd& gain = L.opts.current_gain;
    for (int j = 1; j <= n; ++j) {
      const double g = gain.size() == 0 ? std::numeric_limits<double>::quiet_NaN() : gain(j - 1);
      if (std::isfinite(g)) continue;
      const Slot& s = slots[static_cast<std::size_t>(table(ColumnKind::kCurrent, j))];
      const std::size_t line_no = L.header_mode ? L.header_line : L.first_row.no;
      const std::size_t col = L.header_mode
                                  ? L.header[s.field].column
                                  : char_column(L.first_row, field_begin(L.first_row, s.field));
      throw_input_error(L.path, line_no, col,
                        fmt::format("{} is a motor current, but the drive gain of joint {} "
                                    "(gear_ratio * torque_constant, N·m/A) is not known",
                                    describe(s), j));
    }
  }
}

std::vector<Slot> resolve_columns(const Layout& L, SlotTable& table) {
  const int n = L.opts.n_joints;
  const ColumnMap* map = L.opts.columns;
  std::vector<Slot> slots;
  auto add = [&](ColumnName cn, std::size_t field, double scale, std::string their) {
    table(cn.kind, cn.joint) = static_cast<long>(slots.size());
    double limit = limit_for(cn.kind, L.opts.limits);
    if (cn.kind == ColumnKind::kDq && L.opts.drop_invalid_rows &&
        L.opts.velocity_limit.size() == n) {
      const double v = L.opts.velocity_limit(cn.joint - 1);  // |dq| <= 2 v_max (log_reader.hpp)
      if (v > 0.0 && std::isfinite(v)) limit = std::min(limit, kJumpSpeedFactor * v);
    }
    slots.push_back(Slot{cn.kind, cn.joint, field, scale, limit, std::move(their)});
  };

  if (map == nullptr) {
    for (std::size_t k = 0; k < L.header.size(); ++k) {
      const HeaderField& h = L.header[k];
      const auto cn = parse_column_name(h.name);
      if (!cn) continue;
      if (is_per_joint(cn->kind) && cn->joint > n) {
        throw_input_error(
            L.path, L.header_line, h.column,
            fmt::format("column '{}' (field {}) is for joint {}, but the robot has {} "
                        "joints",
                        h.name, k + 1, cn->joint, n));
      }
      const long prev = table(cn->kind, cn->joint);
      if (prev >= 0) {
        throw_input_error(
            L.path, L.header_line, h.column,
            fmt::format("column '{}' appears twice in the header (fields {} and {})", h.name,
                        slots[static_cast<std::size_t>(prev)].field + 1, k + 1));
      }
      add(*cn, k, 1.0, h.name);
    }
  } else {
    HeaderIndex by_name;  // built on the first name the map looks up
    for (const auto& [ours, src] : map->columns) {
      const auto cn = parse_column_name(ours);
      if (!cn) {
        throw_input_error(map->path, src.line, src.column,
                          "key 'columns." + ours + "': unknown column name");
      }
      if (is_per_joint(cn->kind) && cn->joint > n) {
        throw_input_error(map->path, src.line, src.column,
                          fmt::format("key 'columns.{}': joint {}, but the robot has {} joints",
                                      ours, cn->joint, n));
      }
      const std::string where = fmt::format("{}:{}:{}", map->path, src.line, src.column);
      std::size_t field = 0;
      std::string their;
      if (src.index > 0) {
        field = static_cast<std::size_t>(src.index) - 1;
        if (field >= L.width) {
          const std::size_t line_no = L.header_mode ? L.header_line : L.first_row.no;
          const std::size_t col = L.header_mode ? 1 : char_column(L.first_row, L.first_row.e);
          throw_input_error(
              L.path, line_no, col,
              fmt::format("the column map ({}) reads {} from field {}, but the {} has "
                          "only {} fields",
                          where, ours, src.index, L.header_mode ? "header" : "row", L.width));
        }
        if (L.header_mode) their = L.header[field].name;
      } else {
        if (!L.header_mode) {  // parse_column_map refuses this; a hand-built map may not
          throw_input_error(map->path, src.line, src.column,
                            "key 'columns." + ours + "': 'header: false' needs a column index");
        }
        if (by_name.empty()) by_name = index_header(L.header);
        const auto it = by_name.find(src.name);
        const long found = it == by_name.end() ? -1 : static_cast<long>(it->second.first);
        if (found >= 0 && it->second.second != 0) {
          const std::size_t k = it->second.second;
          throw_input_error(L.path, L.header_line, L.header[k].column,
                            fmt::format("column '{}' (read as {} by the column map {}) appears "
                                        "twice in the header (fields {} and {})",
                                        src.name, ours, where, found + 1, k + 1));
        }
        if (found < 0) {
          throw_input_error(L.path, L.header_line, 1,
                            fmt::format("no column '{}' in the header (the column map {} reads {} "
                                        "from it)",
                                        src.name, where, ours));
        }
        field = static_cast<std::size_t>(found);
        their = src.name;
      }
      add(*cn, field, src.scale, std::move(their));
    }
  }

  check_complete(L, table, slots);
  return slots;
}

// ---------------------------------------------------------------------------------------------
// Error path of the main pass (kept out of line so the loop stays small)

[[noreturn]] __attribute__((noinline, cold)) void fail_cell(const std::string& path,
                                                            const Line& line, const char* cell,
                                                            const Slot& s, std::errc ec) {
  const char* b = skip_blanks(cell, line.e);
  const std::string text = cell_text(b, line.e);
  std::string what;
  if (text.empty()) {
    what = "empty cell";
  } else if (ec == std::errc::result_out_of_range) {
    what = fmt::format("'{}' is out of the range of a double", text);
  } else {
    what = fmt::format("cannot parse '{}' as a number", text);
  }
  throw_input_error(path, line.no, char_column(line, b), describe(s) + ": " + what);
}

[[noreturn]] __attribute__((noinline, cold)) void fail_value(const std::string& path,
                                                             const Line& line, const char* cell,
                                                             const Slot& s, double x) {
  const char* b = skip_blanks(cell, line.e);
  if (!std::isfinite(x)) {
    throw_input_error(path, line.no, char_column(line, b),
                      fmt::format("{} is '{}' (not a finite number); allow_nan (--allow-nan) drops "
                                  "such rows",
                                  describe(s), cell_text(b, line.e)));
  }
  throw_input_error(path, line.no, char_column(line, b),
                    fmt::format("{} = {} is not plausible (|{}| > {} {}): the row looks like junk; "
                                "drop_invalid_rows (--drop-invalid-rows) drops such rows",
                                describe(s), x, column_prefix(s.kind), s.limit, unit_of(s.kind)));
}

[[noreturn]] __attribute__((noinline, cold)) void fail_ragged(const Layout& L, const Line& line,
                                                              std::size_t fields) {
  const std::size_t col =
      fields < L.width ? char_column(line, line.e) : char_column(line, field_begin(line, L.width));
  const std::string ref = L.header_mode
                              ? fmt::format("as the header at line {}", L.header_line)
                              : fmt::format("as the first data row at line {}", L.first_row.no);
  throw_input_error(L.path, line.no, col,
                    fmt::format("ragged row: {} fields, expected {} ({})", fields, L.width, ref));
}

[[noreturn]] __attribute__((noinline, cold)) void fail_time(const std::string& path,
                                                            const Line& line, const Slot& s,
                                                            double t, double prev_t,
                                                            std::size_t prev_line) {
  const std::size_t col = char_column(line, field_begin(line, s.field));
  if (t == prev_t) {
    throw_input_error(path, line.no, col,
                      fmt::format("duplicate timestamp: {} = {} here and at line {}; "
                                  "drop_invalid_rows (--drop-invalid-rows) drops such rows",
                                  describe(s), t, prev_line));
  }
  throw_input_error(path, line.no, col,
                    fmt::format("time not strictly increasing: {} = {} here, after t = {} at line "
                                "{}; drop_invalid_rows (--drop-invalid-rows) drops such rows",
                                describe(s), t, prev_t, prev_line));
}

[[noreturn]] __attribute__((noinline, cold)) void fail_time_run(const std::string& path,
                                                                const DroppedRow& first,
                                                                double kept_t,
                                                                std::size_t kept_line) {
  throw_input_error(
      path, first.line, 1,
      fmt::format("time not strictly increasing: t = {} here, after t = {} at line "
                  "{}, and still not past it {} rows later: the clock was reset, or "
                  "line {} is junk (drop_invalid_rows drops only up to {} such rows "
                  "in a row)",
                  first.value, kept_t, kept_line, kMaxTimeOrderRun, kept_line, kMaxTimeOrderRun));
}

// A finite value beyond its limit, or a non-finite one without allow_nan: returns (the row is
// dropped) only for a finite value with drop_invalid_rows, else throws.
__attribute__((noinline, cold)) void reject_value(const std::string& path, const Line& line,
                                                  const char* cell, const Slot& s, double x,
                                                  bool drop_invalid) {
  if (!(drop_invalid && std::isfinite(x))) fail_value(path, line, cell, s, x);
}

// Rows dropped for their time since sample k was kept; the run's first is log.dropped_rows[first].
// (No per-row bookkeeping: k moves only when a row is kept.)
struct TimeRun {
  std::size_t k = std::numeric_limits<std::size_t>::max();
  std::size_t rows = 0;
  std::size_t first = 0;
};

// Drops a row whose time t is not after the last kept row's (t_prev, at line prev_line), sample
// k; more than kMaxTimeOrderRun in a row are an error.
__attribute__((noinline, cold)) void drop_time_row(const std::string& path, const Line& line,
                                                   std::size_t k, double t, double t_prev,
                                                   std::size_t prev_line, TimeRun& run, Log& log) {
  if (run.k != k) {  // a row was kept since the last drop for time: a new run
    run.k = k;
    run.rows = 0;
    run.first = log.dropped_rows.size();
  }
  ++run.rows;
  log.dropped_rows.push_back(DroppedRow{line.no, "t", DropReason::kTimeOrder, t});
  if (run.rows > kMaxTimeOrderRun) {
    fail_time_run(path, log.dropped_rows[run.first], t_prev, prev_line);
  }
}

// A temperature sensor that drops out leaves NaN or an empty cell: a value (NaN), not a reason to
// drop the row (read_log). `missing`: the cell is NaN, or empty. Off the main pass.
__attribute__((noinline, cold)) bool missing_temperature(const Slot& s, bool missing) {
  return missing && s.kind == ColumnKind::kTemp;
}

// A row of the main pass that no cell drops (else: the index of the slot of the first that does).
constexpr long kRowOk = -1;

// Adds the row to log.dropped_rows for the cell of slot `s` (parsed again here, off the main
// pass: beyond a double's range, non-finite, or implausible).
__attribute__((noinline, cold)) void note_dropped(Log& log, const Line& line, const Slot& slot) {
  const Slot* s = &slot;
  const char* b = field_begin(line, s->field);
  if (b < line.e && *b == '+') ++b;
  double v = 0.0;
  const auto res = std::from_chars(b, line.e, v);
  double x = v * s->scale;
  if (res.ec == std::errc::result_out_of_range) x = *b == '-' ? -kInf : kInf;
  const bool implausible = std::isfinite(x) || res.ec == std::errc::result_out_of_range;
  log.dropped_rows.push_back(
      DroppedRow{line.no, column_name(s->kind, s->joint),
                 implausible ? DropReason::kImplausible : DropReason::kNonFinite, x});
}

// Whether `line`, the file's last line and without a line end, was cut short: fewer fields than
// `width`, or a cell that is read does not parse (a number cut mid-way: "-", "1.5e", "").
bool is_cut(const Line& line, std::size_t width, const std::vector<Slot>& slots) {
  if (count_fields(line) < width) return true;
  for (const Slot& s : slots) {
    const char* b = field_begin(line, s.field);  // b <= line.e
    if (b < line.e && *b == '+') ++b;
    const std::size_t left = b < line.e ? static_cast<std::size_t>(line.e - b) : 0;
    const void* comma = left > 0 ? std::memchr(b, ',', left) : nullptr;
    const char* e = trim_end(b, comma != nullptr ? static_cast<const char*>(comma) : line.e);
    if (s.kind == ColumnKind::kTemp && b == e) continue;  // an empty temperature cell is NaN
    double v = 0.0;
    const auto res = parse_double(b, e, v);
    if ((res.ec != std::errc{} && res.ec != std::errc::result_out_of_range) || res.ptr != e) {
      return true;
    }
  }
  return false;
}

void keep_comment(const char* b, const char* e, Log& log) {
  b = skip_blanks(b + 1, e);  // past '#'
  e = trim_end(b, e);
  const std::string& text = log.comments.emplace_back(b, e);
  std::string key;
  std::string value;
  if (parse_metadata_comment(text, key, value)) log.metadata[key] = std::move(value);
}

// ---------------------------------------------------------------------------------------------
// Position jumps (drop_invalid_rows; after the pass, on the N samples kept so far)

// Drops the samples whose q cannot follow from their neighbours' (log_reader.hpp, "Dropped
// rows", 3): the longest run of consecutive consistent samples is trusted, then each sample
// outwards from it is kept when consistent with the last one kept. Compacts the first N columns
// of every buffer of `log` and `line_of`, adds the dropped rows to log.dropped_rows (sorted by
// line) and returns the number of samples left.
std::size_t drop_position_jumps(const LogOptions& opts, std::size_t N, LineCursor cursor, Line line,
                                Log& log) {
  const int n = opts.n_joints;
  Eigen::VectorXd speed(n);  // allowed |dq|, rad/s
  for (int j = 0; j < n; ++j) {
    const double v = opts.velocity_limit.size() == n ? opts.velocity_limit(j) : 0.0;
    speed(j) = kJumpSpeedFactor * (v > 0.0 && std::isfinite(v) ? v : opts.limits.dq);
  }
  const double* t = log.t.data();
  const double* q = log.q.data();
  const auto nn = static_cast<std::size_t>(n);
  // The joint that jumps most beyond its allowance from sample a to b, or -1 when none does.
  auto jump = [&](std::size_t a, std::size_t b) -> int {
    const double dt = std::fabs(t[b] - t[a]);
    int worst = -1;
    double worst_excess = 0.0;
    for (std::size_t j = 0; j < nn; ++j) {
      const double excess = std::fabs(q[b * nn + j] - q[a * nn + j]) -
                            (speed(static_cast<Eigen::Index>(j)) * dt + kJumpSlack);
      if (excess > worst_excess) {
        worst_excess = excess;
        worst = static_cast<int>(j);
      }
    }
    return worst;
  };

  std::size_t best_begin = 0;
  std::size_t best_len = 1;
  for (std::size_t b = 0, k = 1; k <= N; ++k) {
    if (k == N || jump(k - 1, k) >= 0) {
      if (k - b > best_len) {
        best_begin = b;
        best_len = k - b;
      }
      b = k;
    }
  }
  if (best_len == N) return N;

  // The line of each sample: a walk over the data rows from the first, past the dropped ones
  // (cheaper than a line number per sample in the main pass, which usually drops nothing).
  std::vector<std::size_t> line_of(N);
  {
    std::size_t sample = 0;
    auto d = log.dropped_rows.cbegin();
    for (bool more = true; more && sample < N; more = cursor.next(line)) {
      if (classify(line) != LineKind::kData) continue;
      if (d != log.dropped_rows.cend() && d->line == line.no) {
        ++d;
        continue;
      }
      line_of[sample++] = line.no;
    }
  }

  std::vector<char> keep(N, 0);
  std::vector<DroppedRow> dropped;
  auto drop = [&](std::size_t k, int j) {
    const double qj = q[k * nn + static_cast<std::size_t>(j)];
    dropped.push_back(
        DroppedRow{line_of[k], column_name(ColumnKind::kQ, j + 1), DropReason::kPositionJump, qj});
  };
  const std::size_t best_end = best_begin + best_len;
  for (std::size_t k = best_begin; k < best_end; ++k) keep[k] = 1;
  for (std::size_t anchor = best_end - 1, k = best_end; k < N; ++k) {
    const int j = jump(anchor, k);
    if (j < 0) {
      keep[k] = 1;
      anchor = k;
    } else {
      drop(k, j);
    }
  }
  for (std::size_t anchor = best_begin, k = best_begin; k-- > 0;) {
    const int j = jump(k, anchor);
    if (j < 0) {
      keep[k] = 1;
      anchor = k;
    } else {
      drop(k, j);
    }
  }

  // Compact in place (column k of every n-row matrix, element k of the vectors).
  std::size_t kept = 0;
  for (std::size_t k = 0; k < N; ++k) {
    if (!keep[k]) continue;
    if (kept != k) {
      const auto to = static_cast<Eigen::Index>(kept);
      const auto from = static_cast<Eigen::Index>(k);
      for (Eigen::MatrixXd* m :
           {&log.q, &log.dq, &log.tau, &log.dq_des, &log.q_des, &log.tau_j, &log.temperature}) {
        if (m->size() > 0) m->col(to) = m->col(from);
      }
      log.t[kept] = log.t[k];
      if (!log.contact.empty()) log.contact[kept] = log.contact[k];
    }
    ++kept;
  }
  log.dropped_rows.insert(log.dropped_rows.end(), dropped.begin(), dropped.end());
  std::sort(log.dropped_rows.begin(), log.dropped_rows.end(),
            [](const DroppedRow& a, const DroppedRow& b) { return a.line < b.line; });
  return kept;
}

// ---------------------------------------------------------------------------------------------
// The steps of read_log

void check_options(const LogOptions& opts) {
  const int n = opts.n_joints;
  if (n < 1)
    throw std::invalid_argument("read_log: n_joints must be >= 1, got " + std::to_string(n));
  if (opts.current_gain.size() != 0 && opts.current_gain.size() != n) {
    throw_size_mismatch("read_log: current_gain (one per joint)", static_cast<std::size_t>(n),
                        static_cast<std::size_t>(opts.current_gain.size()));
  }
  if (opts.velocity_limit.size() != 0 && opts.velocity_limit.size() != n) {
    throw_size_mismatch("read_log: velocity_limit (one per joint)", static_cast<std::size_t>(n),
                        static_cast<std::size_t>(opts.velocity_limit.size()));
  }
}

// Next line that is neither blank nor a comment; comments are kept on the way.
inline bool next_content(LineCursor& cursor, Line& line, Log& log) {
  while (cursor.next(line)) {
    const LineKind kind = classify(line);
    if (kind == LineKind::kData) return true;
    if (kind == LineKind::kComment) keep_comment(skip_blanks(line.b, line.e), line.e, log);
  }
  return false;
}

// The header (in header mode) and the first data row after skip_rows.
struct Start {
  std::vector<HeaderField> header;
  std::size_t header_line = 0;
  Line first_row;
  LineCursor after_first;  // the cursor just past first_row
};

Start read_start(const std::string& path, const LogOptions& opts, bool header_mode,
                 LineCursor cursor, Log& log) {
  Line line;
  std::vector<HeaderField> header;
  std::size_t header_line = 0;
  if (header_mode) {
    if (!next_content(cursor, line, log)) {
      throw_input_error(path, std::max<std::size_t>(cursor.lines_seen(), 1), 1,
                        log.comments.empty() ? "empty file (no header, no data rows)"
                                             : "no header line (only comments)");
    }
    check_width(path, line, true);
    header = split_header(line);
    header_line = line.no;
  }
  bool have_row = false;
  while (next_content(cursor, line, log)) {
    if (log.skipped_rows < opts.skip_rows) {
      ++log.skipped_rows;
      continue;
    }
    have_row = true;
    break;
  }
  if (!have_row) {
    const std::string skipped =
        log.skipped_rows > 0 ? fmt::format(" (all {} were skipped by skip_rows)", log.skipped_rows)
                             : "";
    if (header_mode) throw_input_error(path, header_line, 1, "header only, no data rows" + skipped);
    throw_input_error(path, std::max<std::size_t>(cursor.lines_seen(), 1), 1,
                      (log.comments.empty() && log.skipped_rows == 0 ? "empty file (no data rows)"
                                                                     : "no data rows") +
                          skipped);
  }
  if (!header_mode) check_width(path, line, false);
  return Start{std::move(header), header_line, line, cursor};
}

// An incomplete last line (a recorder killed mid-write) is dropped before the pass, which then
// ends where that line begins (the cursor's end is moved): the pass itself never meets it.
// Returns whether it was.
bool cut_incomplete_last_line(const Layout& L, const std::vector<Slot>& slots, const char* begin,
                              const char* end, LineCursor& cursor) {
  if (end[-1] == '\n') return false;
  const void* nl = memrchr(begin, '\n', static_cast<std::size_t>(end - begin));
  Line last{nl != nullptr ? static_cast<const char*>(nl) + 1 : begin, end, 0};
  if (last.e > last.b && last.e[-1] == '\r') --last.e;
  if (classify(last) != LineKind::kData || !is_cut(last, L.width, slots)) return false;
  if (last.b == L.first_row.b) {
    throw_input_error(L.path, L.first_row.no, 1,
                      "no data rows left: all 1 rows were dropped (this one: incomplete last "
                      "line)");
  }
  cursor.set_end(last.b);
  return true;
}

// Every output buffer, allocated once for `capacity` samples (an upper bound) and shrunk in place
// at the end; sets the has_* flags. Returns whether the log has dq columns.
bool allocate_buffers(SlotTable& table, int n, std::size_t capacity, Log& log) {
  const Eigen::Index cap = static_cast<Eigen::Index>(capacity);
  const bool have_dq = table.count(ColumnKind::kDq) == n;
  log.has_dq_des = table.count(ColumnKind::kDqDes) == n;
  log.has_q_des = table.count(ColumnKind::kQDes) == n;
  log.has_tau_j = table.count(ColumnKind::kTauJ) == n;
  log.has_temperature = table.count(ColumnKind::kTemp) == n;
  log.tau_from_current = table.count(ColumnKind::kCurrent) == n;
  const bool have_contact = table(ColumnKind::kContact, 0) >= 0;
  auto allocate = [&](Eigen::MatrixXd& m) {
    m.resize(n, cap);
    advise_huge_pages(m.data(), static_cast<std::size_t>(m.size()) * sizeof(double));
  };
  auto allocate_vector = [&](std::vector<double>& v) {
    v.reserve(capacity);
    advise_huge_pages(v.data(), capacity * sizeof(double));
    v.resize(capacity);
  };
  allocate_vector(log.t);
  allocate(log.q);
  allocate(log.tau);
  if (have_dq) allocate(log.dq);
  if (log.has_dq_des) allocate(log.dq_des);
  if (log.has_q_des) allocate(log.q_des);
  if (log.has_tau_j) allocate(log.tau_j);
  if (log.has_temperature) allocate(log.temperature);
  if (have_contact) allocate_vector(log.contact);
  return have_dq;
}

// Hot-loop view of the slots, in field order: field, scale, limit, destination (base pointer
// and stride per sample: Eigen is column-major, m(j, k) is at m.data()[j + k * n]) and factor
// (the drive gain for currents, else 1).
struct RowPlan {
  std::vector<std::size_t> order;  // slot of each entry
  std::vector<std::size_t> field_of;
  std::vector<double> scale_of;
  std::vector<double> limit_of;
  std::vector<double> factor_of;
  std::vector<double*> dst_of;
  std::vector<std::size_t> stride_of;
};

RowPlan plan_rows(const std::vector<Slot>& slots, const LogOptions& opts, Log& log) {
  std::array<Eigen::MatrixXd*, kKinds> matrix{};
  matrix[kind_index(ColumnKind::kQ)] = &log.q;
  matrix[kind_index(ColumnKind::kDq)] = &log.dq;
  matrix[kind_index(ColumnKind::kTau)] = &log.tau;
  matrix[kind_index(ColumnKind::kCurrent)] = &log.tau;
  matrix[kind_index(ColumnKind::kDqDes)] = &log.dq_des;
  matrix[kind_index(ColumnKind::kQDes)] = &log.q_des;
  matrix[kind_index(ColumnKind::kTauJ)] = &log.tau_j;
  matrix[kind_index(ColumnKind::kTemp)] = &log.temperature;
  const std::size_t ns = slots.size();
  RowPlan plan;
  plan.order.resize(ns);
  for (std::size_t i = 0; i < ns; ++i) plan.order[i] = i;
  std::stable_sort(plan.order.begin(), plan.order.end(),
                   [&](std::size_t a, std::size_t b) { return slots[a].field < slots[b].field; });
  plan.field_of.resize(ns);
  plan.scale_of.resize(ns);
  plan.limit_of.resize(ns);
  plan.factor_of.assign(ns, 1.0);
  plan.dst_of.resize(ns);
  plan.stride_of.assign(ns, 1);
  for (std::size_t i = 0; i < ns; ++i) {
    const Slot& s = slots[plan.order[i]];
    plan.field_of[i] = s.field;
    plan.scale_of[i] = s.scale;
    plan.limit_of[i] = s.limit;
    if (s.kind == ColumnKind::kTime) {
      plan.dst_of[i] = log.t.data();
    } else if (s.kind == ColumnKind::kContact) {
      plan.dst_of[i] = log.contact.data();
    } else {
      plan.dst_of[i] = matrix[kind_index(s.kind)]->data() + (s.joint - 1);
      plan.stride_of[i] = static_cast<std::size_t>(opts.n_joints);
      if (s.kind == ColumnKind::kCurrent) plan.factor_of[i] = opts.current_gain(s.joint - 1);
    }
  }
  return plan;
}

struct PassResult {
  std::size_t samples = 0;    // kept
  std::size_t last_line = 0;  // line of the last kept row
};

// The pass over the data rows from `line` (the first) on. A row to drop is parsed to its end,
// then overwritten by the next row (its sample index k is not advanced); the checks that may
// drop a row sit in the cold branches. `max_samples`: the room left in the buffers.
PassResult parse_rows(const Layout& L, const std::vector<Slot>& slots, const RowPlan& plan,
                      std::size_t t_slot, LineCursor& cursor, Line line, Log& log,
                      double* const t_out, std::size_t max_samples) {
  const std::string& path = L.path;
  const std::size_t width = L.width;
  const std::size_t ns = slots.size();
  const std::size_t* const field_of = plan.field_of.data();
  const double* const scale_of = plan.scale_of.data();
  const double* const limit_of = plan.limit_of.data();
  const double* const factor_of = plan.factor_of.data();
  double* const* const dst_of = plan.dst_of.data();
  const std::size_t* const stride_of = plan.stride_of.data();
  const std::size_t* const order = plan.order.data();
  std::size_t k = 0;  // samples kept so far
  std::size_t prev_line = 0;
  const bool allow_nan = L.opts.allow_nan;
  const bool drop_invalid = L.opts.drop_invalid_rows;
  TimeRun run;
  do {
    // More rows than the '\n's counted before: only a file rewritten while it is read.
    if (k == max_samples) throw_input_error(path, line.no, 1, "the file changed while it was read");
    const char* c = line.b;
    const char* const e = line.e;
    std::size_t field = 0;
    std::size_t oi = 0;
    long bad = kRowOk;  // slot of the first cell that drops the row
    for (;;) {
      if (oi < ns && field_of[oi] == field) {
        const char* s = c;
        while (s < e && is_blank(*s)) ++s;
        const char* num = s;
        if (num < e && *num == '+') ++num;
        double v = 0.0;
        const auto res = parse_double(num, e, v);
        const char* p = res.ptr;
        while (p < e && is_blank(*p)) ++p;
        if (res.ec != std::errc{} || (p < e && *p != ',') || (num != s && *num == '-')) {
          if (missing_temperature(slots[order[oi]],
                                  num == s && res.ptr == num && (p == e || *p == ','))) {
            v = std::numeric_limits<double>::quiet_NaN();
          } else {
            if (!(drop_invalid && res.ec == std::errc::result_out_of_range && num == s &&
                  (p == e || *p == ','))) {
              fail_cell(path, line, c, slots[order[oi]], res.ec);
            }
            // Beyond a double's range: implausible, whatever the column.
            if (bad == kRowOk) bad = static_cast<long>(order[oi]);
          }
        }
        do {
          const double x = v * scale_of[oi];
          if (!(std::fabs(x) <= limit_of[oi]) &&
              !missing_temperature(slots[order[oi]], std::isnan(x))) {
            if (!allow_nan || std::isfinite(x)) {
              reject_value(path, line, c, slots[order[oi]], x, drop_invalid);
            }
            if (bad == kRowOk) bad = static_cast<long>(order[oi]);
          }
          dst_of[oi][k * stride_of[oi]] = factor_of[oi] * x;
          ++oi;
        } while (oi < ns && field_of[oi] == field);
        ++field;
        if (p == e) break;
        c = p + 1;
        continue;
      }
      if (oi == ns) {  // nothing more to parse: just count the remaining fields
        field += 1 + static_cast<std::size_t>(std::count(c, e, ','));
        break;
      }
      const void* comma = std::memchr(c, ',', static_cast<std::size_t>(e - c));
      ++field;
      if (comma == nullptr) break;
      c = static_cast<const char*>(comma) + 1;
    }
    if (field != width) fail_ragged(L, line, field);
    if (bad != kRowOk) {
      note_dropped(log, line, slots[static_cast<std::size_t>(bad)]);
      continue;
    }
    if (k > 0 && !(t_out[k] > t_out[k - 1])) {
      if (!drop_invalid) fail_time(path, line, slots[t_slot], t_out[k], t_out[k - 1], prev_line);
      drop_time_row(path, line, k, t_out[k], t_out[k - 1], prev_line, run, log);
      continue;
    }
    prev_line = line.no;
    ++k;
  } while (next_content(cursor, line, log));
  return PassResult{k, prev_line};
}

// The data rows [begin, end) cut into chunks at line ends for the parallel pass: a few per thread
// (parallel_for hands them out as threads come free), each of at least 4 MB (one chunk for a
// small file or one thread: the line-by-line pass reads it, from the pre-faulted mapping, which
// is faster on one thread than copying). A streamed file (FileView::streamed) is cut into chunks
// of at most FileView::piece_bytes whatever the threads, so that the buffers the chunks are copied
// into (FileView::copy) stay small; a chunk's cut is one line past its share, so the shares leave
// 64 KiB for it. The lines per chunk (a last line without '\n' counts) and the
// '\n's in all, counted in parallel: they also bound the number of rows.
struct RowChunks {
  std::vector<const char*> cut;    // chunk c is [cut[c], cut[c + 1]), each cut just past a '\n'
  std::vector<std::size_t> lines;  // lines of chunk c
  std::size_t newlines = 0;        // '\n' in [begin, end)
};

RowChunks split_rows(const FileView& file, const char* begin, const char* end) {
  constexpr std::size_t kMinChunkBytes = std::size_t{4} << 20;
  const std::size_t bytes = static_cast<std::size_t>(end - begin);
  const int threads = thread_count();
  const std::size_t for_threads = threads < 2 ? 1 : 4 * static_cast<std::size_t>(threads);
  const std::size_t share = file.piece_bytes() - (std::size_t{64} << 10);
  const std::size_t for_memory = file.streamed() ? (bytes + share - 1) / share : 1;
  const std::size_t chunks =
      std::max(std::clamp<std::size_t>(bytes / kMinChunkBytes, 1, for_threads), for_memory);
  RowChunks rc;
  rc.cut.assign(chunks + 1, end);
  rc.cut[0] = begin;
  for (std::size_t c = 1; c < chunks; ++c) {
    const char* at = std::max(begin + c * (bytes / chunks), rc.cut[c - 1]);
    const void* nl = std::memchr(at, '\n', static_cast<std::size_t>(end - at));
    rc.cut[c] = nl != nullptr ? static_cast<const char*>(nl) + 1 : end;
  }
  std::vector<std::size_t> newlines(chunks, 0);
  rc.lines.assign(chunks, 0);
  parallel_for(static_cast<std::ptrdiff_t>(chunks), [&](std::ptrdiff_t b, std::ptrdiff_t e) {
    ChunkBuffer buf;
    for (std::ptrdiff_t c = b; c < e; ++c) {
      const auto cs = static_cast<std::size_t>(c);
      const auto len = rc.cut[cs + 1] - rc.cut[cs];
      const char* cb = file.copy(rc.cut[cs], rc.cut[cs + 1], buf);
      const char* ce = cb + len;
      newlines[cs] = static_cast<std::size_t>(std::count(cb, ce, '\n'));  // vectorised
      rc.lines[cs] = newlines[cs] + (ce > cb && ce[-1] != '\n' ? 1 : 0);
    }
  });
  for (std::size_t n : newlines) rc.newlines += n;
  return rc;
}

// The pass over the data rows in parallel (ident/core/parallel.hpp), for the common case only: a
// file big enough to split (split_rows) whose rows from `first_row` to the cursor's end are all
// data rows that parse and are kept. Chunk c, whose first line has the number first_row.no +
// (the lines before it), writes its rows from sample (the lines before it) on, as the serial pass
// would. Anything else in a chunk (a comment, a blank line, a dropped row, an error) or a time
// step not forward across two chunks returns false without a note: the serial pass then reads
// the file again from the first row and reports, drops or notes exactly what it always did.
// Writes only the sample buffers.
bool parse_rows_parallel(const FileView& file, const Layout& L, const std::vector<Slot>& slots,
                         const RowPlan& plan, std::size_t t_slot, const RowChunks& rc,
                         const Line& first_row, Log& log, PassResult& pass) {
  const std::size_t chunks = rc.lines.size();
  if (chunks < 2) return false;
  const std::vector<const char*>& cut = rc.cut;
  const std::vector<std::size_t>& lines = rc.lines;
  std::vector<std::size_t> before(chunks, 0);  // lines (= samples) before chunk c
  for (std::size_t c = 1; c < chunks; ++c) before[c] = before[c - 1] + lines[c - 1];
  std::vector<char> ok(chunks, 0);
  parallel_for(static_cast<std::ptrdiff_t>(chunks), [&](std::ptrdiff_t b, std::ptrdiff_t e) {
    ChunkBuffer buf;
    for (std::ptrdiff_t c = b; c < e; ++c) {
      const auto cs = static_cast<std::size_t>(c);
      if (lines[cs] == 0) continue;
      // A file that lost bytes since it was opened throws here (the serial pass would read the
      // mapping past the file's end).
      const char* cb = file.copy(cut[cs], cut[cs + 1], buf);
      try {
        RowPlan shifted = plan;
        for (std::size_t i = 0; i < shifted.dst_of.size(); ++i)
          shifted.dst_of[i] += before[cs] * shifted.stride_of[i];
        LineCursor cur(cb, cb + (cut[cs + 1] - cut[cs]), first_row.no - 1 + before[cs]);
        Line line;
        if (!cur.next(line) || classify(line) != LineKind::kData) continue;
        Log notes;  // comments and dropped rows: any of them sends the file to the serial pass
        const PassResult part = parse_rows(L, slots, shifted, t_slot, cur, line, notes,
                                           log.t.data() + before[cs], log.t.size() - before[cs]);
        ok[cs] = part.samples == lines[cs] &&
                 cur.lines_seen() == first_row.no - 1 + before[cs] + lines[cs] &&
                 notes.comments.empty() && notes.dropped_rows.empty();
      } catch (const std::exception&) {
        ok[cs] = 0;  // the serial pass throws it again, with every earlier row's checks
      }
    }
  });
  for (std::size_t c = 0; c < chunks; ++c) {
    if (ok[c] == 0) return false;
    if (c > 0 && !(log.t[before[c]] > log.t[before[c] - 1])) return false;
  }
  const std::size_t N = before[chunks - 1] + lines[chunks - 1];
  pass = PassResult{N, first_row.no + N - 1};
  return true;
}

// Shrinks every buffer to N samples. For column-major matrices conservativeResize of the column
// count keeps the leading columns where they are (a realloc, in place for big blocks).
void shrink_to(std::size_t N, int n, Log& log) {
  const Eigen::Index NN = static_cast<Eigen::Index>(N);
  log.t.resize(N);
  for (Eigen::MatrixXd* m :
       {&log.q, &log.dq, &log.tau, &log.dq_des, &log.q_des, &log.tau_j, &log.temperature}) {
    if (m->size() > 0) m->conservativeResize(n, NN);
  }
  if (!log.contact.empty()) log.contact.resize(N);
}

// Line numbers of the gaps: a second walk over the rows (gaps are few; a line number per
// sample would cost more than this).
void locate_gaps(LineCursor c, Line l, Log& log) {
  if (log.gaps.empty()) return;
  std::size_t sample = 0;
  auto gap = log.gaps.begin();
  auto dropped = log.dropped_rows.cbegin();
  do {
    if (classify(l) != LineKind::kData) continue;
    if (dropped != log.dropped_rows.cend() && dropped->line == l.no) {
      ++dropped;
      continue;
    }
    if (sample == gap->index) {
      gap->line = l.no;
      if (++gap == log.gaps.end()) break;
    }
    ++sample;
  } while (c.next(l));
}

}  // namespace

// ---------------------------------------------------------------------------------------------

Log read_log(const std::string& path, const LogOptions& opts) {
  check_options(opts);
  const int n = opts.n_joints;
  const bool header_mode = opts.columns != nullptr ? opts.columns->header : true;

  const FileView file(path, opts.stream_from_bytes);
  const char* begin = file.data();
  const char* end = begin + file.size();
  if (file.size() >= 3 && std::memcmp(begin, "\xEF\xBB\xBF", 3) == 0) begin += 3;
  if (begin == end) throw_input_error(path, 1, 1, "empty file");

  Log log;
  log.path = path;
  log.n_joints = n;
  const Start start = read_start(path, opts, header_mode, LineCursor(begin, end), log);
  const Line& first_row = start.first_row;
  const std::size_t width = header_mode ? start.header.size() : count_fields(first_row);
  const Layout layout{path, opts, header_mode, start.header, start.header_line, first_row, width};
  SlotTable table(n);
  const std::vector<Slot> slots = resolve_columns(layout, table);

  LineCursor cursor = start.after_first;
  const bool cut_last = cut_incomplete_last_line(layout, slots, begin, end, cursor);
  // Upper bound of the number of data rows: the lines from the first row on.
  const RowChunks chunks = split_rows(file, first_row.b, cursor.end());
  const std::size_t capacity = 2 + chunks.newlines;
  const bool have_dq = allocate_buffers(table, n, capacity, log);
  const RowPlan plan = plan_rows(slots, opts, log);
  const auto t_slot = static_cast<std::size_t>(table(ColumnKind::kTime, 0));
  PassResult pass;
  // The parallel pass reads only data rows: the last line it saw is the last row.
  std::size_t lines_seen = 0;
  if (parse_rows_parallel(file, layout, slots, plan, t_slot, chunks, first_row, log, pass)) {
    lines_seen = pass.last_line;
  } else {
    cursor.drop_behind(file);
    pass =
        parse_rows(layout, slots, plan, t_slot, cursor, first_row, log, log.t.data(), log.t.size());
    lines_seen = cursor.lines_seen();
  }

  if (cut_last) {
    log.dropped_rows.push_back(DroppedRow{lines_seen + 1, "", DropReason::kIncomplete, 0.0});
  }
  std::size_t N = pass.samples;
  if (opts.drop_invalid_rows && N > 1) {
    LineCursor walk = start.after_first;
    walk.drop_behind(file);
    N = drop_position_jumps(opts, N, walk, first_row, log);
  }
  if (N == 0) {
    const DroppedRow& first = log.dropped_rows.front();
    throw_input_error(path, first.line, 1,
                      fmt::format("no data rows left: all {} rows were dropped (this one: {})",
                                  log.dropped_rows.size(), to_string(first.reason)));
  }
  if (!have_dq && N < 2) {
    throw_input_error(
        path, pass.last_line, 1,
        "dq must be differentiated from q (the log has no dq columns), which needs at "
        "least 2 samples; the log has 1");
  }
  shrink_to(N, n, log);
  if (!have_dq) {
    log.dq = differentiate(log.t, log.q);
    log.dq_differentiated = true;
  }
  update_time_steps(log);
  LineCursor walk = start.after_first;
  walk.drop_behind(file);
  locate_gaps(walk, first_row, log);
  return log;
}

}  // namespace ident
