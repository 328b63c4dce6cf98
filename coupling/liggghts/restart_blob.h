// drycoat: the global restart data of our LIGGGHTS fixes (Fix::write_restart / Fix::restart).
//
// LIGGGHTS writes, for each fix with restart_global, an int byte count and the bytes the fix
// gives, and hands the bytes back to Fix::restart(char *) of a fix defined later with the
// same ID and style (Modify::add_fix) -- without their length. So the blob says its own
// layout: a magic word naming the fix style and a format version, then a count and that
// many doubles, then a count and that many bytes of text. A blob of another style or
// version is refused with a message instead of being misread.
#pragma once
#include <liggghts/error.h>

#include <cstdint>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

namespace drycoat_restart {

class Writer {
 public:
  Writer(std::uint32_t magic, std::uint32_t version) {
    raw(&magic, sizeof magic);
    raw(&version, sizeof version);
  }
  void add(double v) { values_.push_back(v); }
  void text(const std::string &t) { text_ = t; }
  // on rank 0 only (the others call it too, and write nothing)
  void write(FILE *fp, bool me0) {
    if (!me0) return;
    const std::uint32_t nv = static_cast<std::uint32_t>(values_.size());
    raw(&nv, sizeof nv);
    raw(values_.data(), values_.size() * sizeof(double));
    const std::uint32_t nt = static_cast<std::uint32_t>(text_.size());
    raw(&nt, sizeof nt);
    raw(text_.data(), text_.size());
    const int size = static_cast<int>(bytes_.size());
    std::fwrite(&size, sizeof(int), 1, fp);
    std::fwrite(bytes_.data(), 1, bytes_.size(), fp);
  }

 private:
  std::string bytes_;
  std::vector<double> values_;
  std::string text_;
  void raw(const void *p, size_t n) { bytes_.append(static_cast<const char *>(p), n); }
};

// Reads what Writer wrote. ok() is false (and values()/text() empty) if the blob is not of
// this magic and version; error() then says what it found.
class Reader {
 public:
  Reader(const char *buf, std::uint32_t magic, std::uint32_t version) {
    std::uint32_t m = 0, v = 0, nv = 0, nt = 0;
    size_t at = 0;
    auto take = [&](void *dst, size_t n) {
      std::memcpy(dst, buf + at, n);
      at += n;
    };
    take(&m, sizeof m);
    if (m != magic) {
      error_ = "restart data of another kind (not written by this fix style)";
      return;
    }
    take(&v, sizeof v);
    if (v != version) {
      error_ = "restart data of format version " + std::to_string(v) + " (this build reads version " +
               std::to_string(version) + ")";
      return;
    }
    take(&nv, sizeof nv);
    values_.resize(nv);
    take(values_.data(), nv * sizeof(double));
    take(&nt, sizeof nt);
    text_.assign(buf + at, nt);
    ok_ = true;
  }
  bool ok() const { return ok_; }
  const std::string &error() const { return error_; }
  const std::vector<double> &values() const { return values_; }
  const std::string &text() const { return text_; }

 private:
  bool ok_ = false;
  std::string error_;
  std::vector<double> values_;
  std::string text_;
};

// Fix::restart's blob of fix `id` (style `style`), read: the run stops, naming the fix, unless
// it is of this magic and version and holds `count` values.
inline Reader read_fix_blob(LAMMPS_NS::Error *error, const char *buf, std::uint32_t magic, std::uint32_t version,
                            size_t count, const char *style, const char *id) {
  Reader r(buf, magic, version);
  if (!r.ok() || r.values().size() != count)
    error->all(FLERR, ("fix " + std::string(style) + ": cannot continue fix " + std::string(id) +
                       " from the restart file: " + (r.ok() ? std::string("unexpected size") : r.error()))
                          .c_str());
  return r;
}

// 4 characters as the magic word of a fix style's blob
constexpr std::uint32_t magic(const char (&s)[5]) {
  return static_cast<std::uint32_t>(static_cast<unsigned char>(s[0])) |
         static_cast<std::uint32_t>(static_cast<unsigned char>(s[1])) << 8 |
         static_cast<std::uint32_t>(static_cast<unsigned char>(s[2])) << 16 |
         static_cast<std::uint32_t>(static_cast<unsigned char>(s[3])) << 24;
}

}   // namespace drycoat_restart
