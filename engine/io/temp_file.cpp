#include "engine/io/temp_file.h"

#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstring>
#include <ctime>
#include <filesystem>

namespace mojo::engine {
namespace {

namespace fs = std::filesystem;

// The signal handler's table: fixed storage (no allocation in the handler), a slot in use while
// its flag is set.
constexpr int kSlots = 64;
constexpr std::size_t kPathBytes = 4096;
char g_paths[kSlots][kPathBytes];
std::atomic<bool> g_used[kSlots];

int claimSlot(const std::string& path) {
  if (path.size() >= kPathBytes) return -1;
  for (int i = 0; i < kSlots; ++i) {
    bool expected = false;
    if (g_used[i].compare_exchange_strong(expected, true)) {
      std::memcpy(g_paths[i], path.c_str(), path.size() + 1);
      return i;
    }
  }
  return -1;  // more than 64 at once: still removed by the destructor, not by the handler
}

void releaseSlot(int slot) {
  if (slot >= 0) g_used[slot].store(false);
}

extern "C" void removeTempFilesAndDie(int sig) {
  for (int i = 0; i < kSlots; ++i)
    if (g_used[i].load()) ::unlink(g_paths[i]);  // async-signal-safe
  std::signal(sig, SIG_DFL);
  std::raise(sig);
}

// ".<name>.tmp-" and the extension of a destination: a temporary name is prefix + 6 + ext.
std::pair<std::string, std::string> tempNameParts(const fs::path& destination) {
  return {"." + destination.filename().string() + ".tmp-", destination.extension().string()};
}

}  // namespace

Expected<TempFile> TempFile::create(const std::string& destination) {
  const fs::path dest(destination);
  const fs::path folder = dest.has_parent_path() ? dest.parent_path() : fs::path(".");
  removeStaleTempFiles(destination);
  const auto [prefix, ext] = tempNameParts(dest);
  std::string name = (folder / (prefix + "XXXXXX" + ext)).string();
  const int fd = ::mkstemps(name.data(), static_cast<int>(ext.size()));
  if (fd < 0)
    return fileError(
        destination, 0,
        std::string("cannot create a temporary file beside it: ") + std::strerror(errno));
  TempFile t;
  t.path_ = name;
  t.destination_ = destination;
  t.fd_ = fd;
  t.slot_ = claimSlot(name);
  return t;
}

TempFile::TempFile(TempFile&& o) noexcept
    : path_(std::move(o.path_)),
      destination_(std::move(o.destination_)),
      fd_(o.fd_),
      slot_(o.slot_),
      committed_(o.committed_) {
  o.fd_ = -1, o.slot_ = -1, o.committed_ = true;  // the moved-from object owns nothing
}

TempFile::~TempFile() {
  if (fd_ >= 0) ::close(fd_);
  if (!committed_ && !path_.empty()) ::unlink(path_.c_str());
  releaseSlot(slot_);
}

Status TempFile::closeDescriptor() {
  if (fd_ < 0) return Status();
  const int rc = ::close(fd_);
  fd_ = -1;
  if (rc != 0) return fileError(path_, 0, std::string("write error: ") + std::strerror(errno));
  return Status();
}

Status TempFile::commit() {
  // Files are created 0600 by mkstemps; give them the usual permissions (0666 less the umask).
  const mode_t mask = ::umask(0);
  ::umask(mask);
  ::chmod(path_.c_str(), 0666 & ~mask);
  MOJO_RETURN_IF_ERROR(closeDescriptor());
  if (std::rename(path_.c_str(), destination_.c_str()) != 0)
    return fileError(
        destination_, 0,
        std::string("cannot rename the temporary file into place: ") + std::strerror(errno));
  committed_ = true;
  releaseSlot(slot_);
  slot_ = -1;
  return Status();
}

void installTempFileCleanup() {
  for (int sig : {SIGINT, SIGTERM, SIGHUP}) std::signal(sig, removeTempFilesAndDie);
}

int removeStaleTempFiles(const std::string& destination, double max_age_seconds) {
  const fs::path dest(destination);
  const fs::path folder = dest.has_parent_path() ? dest.parent_path() : fs::path(".");
  const auto [prefix, ext] = tempNameParts(dest);
  std::error_code ec;
  int removed = 0;
  const std::time_t now = std::time(nullptr);
  for (fs::directory_iterator it(folder, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (name.size() != prefix.size() + 6 + ext.size() || name.compare(0, prefix.size(), prefix) ||
        name.compare(name.size() - ext.size(), ext.size(), ext))
      continue;
    struct stat st {};
    // lstat: a symlink planted under such a name is removed as a link, never followed.
    if (::lstat(it->path().c_str(), &st) != 0) continue;
    if (std::difftime(now, st.st_mtime) < max_age_seconds) continue;  // a live writer's
    if (::unlink(it->path().c_str()) == 0) ++removed;
  }
  return removed;
}

}  // namespace mojo::engine
