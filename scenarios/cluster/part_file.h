#pragma once

#include <string>

namespace cosearch::scenarios::cluster {

/// A temporary SQLite file for one cell's results as they travel between ranks: created
/// empty (a worker writes its part database there) or from bytes received (rank 0 merges
/// it), in $TMPDIR (else /tmp), and deleted with its -wal, -shm and -journal files when the
/// object goes. Throws std::runtime_error when the file cannot be made.
class PartFile {
 public:
  explicit PartFile(const std::string& tag);
  PartFile(const std::string& tag, const std::string& bytes);
  PartFile(const PartFile&) = delete;
  PartFile& operator=(const PartFile&) = delete;
  ~PartFile();

  const std::string& path() const { return path_; }
  /// The file's whole contents.
  std::string read() const;

 private:
  std::string path_;
};

}  // namespace cosearch::scenarios::cluster
