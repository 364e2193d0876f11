#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "learning/nn/tensor.h"
#include "learning/rng.h"

namespace cosearch::learning {

/// The checkpoint format: little-endian binary, "CSLEARN\0" magic, a u32 format version,
/// then fields written and read in the same order by the algorithms (tagged sections and
/// shaped matrices). Every matrix carries its shape, checked on load.
inline constexpr std::uint32_t kCheckpointVersion = 1;

/// Builds a checkpoint in memory; save() writes it to a file (through a temporary file renamed
/// over it, so the file at `path` is always a whole checkpoint).
class CheckpointWriter {
 public:
  CheckpointWriter();
  void u32(std::uint32_t v) { raw(&v, sizeof v); }
  void i64(std::int64_t v) { raw(&v, sizeof v); }
  void f64(double v) { raw(&v, sizeof v); }
  void str(std::string_view s);
  /// A section tag: the reader checks that it finds the same tag at the same place.
  void tag(std::string_view name) { str(name); }
  void matrix(const MatrixF& m);
  /// The same with each value rounded to IEEE binary16 (half the bytes; policy files).
  void matrix_half(const MatrixF& m);
  void ints(const std::vector<int>& v);
  void rng(const Rng& r);
  const std::string& bytes() const { return buf_; }
  /// Writes the bytes to `path` (throws learning::Error when the file cannot be written).
  void save(const std::string& path) const;

 private:
  void raw(const void* p, std::size_t n) { buf_.append(static_cast<const char*>(p), n); }
  std::string buf_;
};

/// Reads a checkpoint; every mismatch (magic, version, tag, shape, truncation) throws
/// learning::Error naming the file, the field and what was expected.
class CheckpointReader {
 public:
  /// Reads the file at `path`.
  static CheckpointReader open(const std::string& path);
  /// Reads from bytes (`origin` names them in error messages).
  CheckpointReader(std::string bytes, std::string origin);

  std::uint32_t u32();
  std::int64_t i64();
  double f64();
  std::string str();
  /// Expects section tag `name`.
  void tag(std::string_view name);
  /// Reads a matrix into m, which must already have the stored shape (`what` names it in
  /// the error: "checkpoint f.ckpt: actor/0 parameter 2 has shape 64x16, expected 64x48").
  void matrix_into(MatrixF& m, const std::string& what);
  /// Reads a matrix_half() into m (shape checked as matrix_into).
  void matrix_half_into(MatrixF& m, const std::string& what);
  std::vector<int> ints();
  void rng(Rng& r);
  /// Expects an integer equal to `expected` ("what" names it in the error).
  void expect_i64(std::int64_t expected, const std::string& what);
  const std::string& origin() const { return origin_; }
  bool at_end() const { return pos_ == buf_.size(); }
  [[noreturn]] void fail(const std::string& what) const;

 private:
  void raw(void* p, std::size_t n);
  void expect_shape(const MatrixF& m, const std::string& what);  // the stored rows x cols
  std::string buf_;
  std::string origin_;
  std::size_t pos_ = 0;
};

}  // namespace cosearch::learning
