// Temporary files for atomic writes: created exclusively (mkstemps: O_CREAT | O_EXCL under an
// unpredictable name, so a planted file or symlink is never followed) beside the destination,
// removed by the destructor unless committed (renamed into place), and removed on SIGINT, SIGTERM
// and SIGHUP by the handler installTempFileCleanup() sets. Temporary files that a killed process
// (kill -9) left beside a destination more than an hour ago are removed when that destination
// is next written. Names: ".<name>.tmp-XXXXXX<ext>" (the extension kept for writers that pick the
// format by it, e.g. OpenImageIO).
#pragma once

#include <string>

#include "engine/io/error.h"

namespace mojo::engine {

class TempFile {
 public:
  // A fresh temporary file beside `destination` (its folder must exist), open for writing.
  static Expected<TempFile> create(const std::string& destination);
  TempFile(TempFile&& other) noexcept;
  TempFile& operator=(TempFile&&) = delete;
  TempFile(const TempFile&) = delete;
  ~TempFile();  // removes the file unless committed

  const std::string& path() const { return path_; }
  // The open descriptor (-1 after closeDescriptor(); writers that reopen by path close it first).
  int fd() const { return fd_; }
  Status closeDescriptor();
  // Gives the file the usual permissions (0666 less the umask) and renames it onto the destination.
  Status commit();

 private:
  TempFile() = default;
  std::string path_, destination_;
  int fd_ = -1;
  int slot_ = -1;  // in the signal handler's table
  bool committed_ = false;
};

// Installs the handler that removes every live temporary file on SIGINT, SIGTERM and SIGHUP and
// then ends the process by the same signal. Commands that catch SIGINT themselves (to stop
// gracefully) call it again when they are done.
void installTempFileCleanup();

// Temporary files of `destination` older than `max_age_seconds` (a killed writer's): removed;
// returns how many.
int removeStaleTempFiles(const std::string& destination, double max_age_seconds = 3600);

}  // namespace mojo::engine
