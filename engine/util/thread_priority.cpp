#include "engine/util/thread_priority.h"

#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <cerrno>

namespace mojo::engine {

bool lowerThreadPriority(int increment) {
  if (increment < 1 || increment > 19) return false;
#if defined(__linux__)
  const auto tid = static_cast<id_t>(syscall(SYS_gettid));
  errno = 0;
  const int now = getpriority(PRIO_PROCESS, tid);
  if (now == -1 && errno != 0) return false;
  return setpriority(PRIO_PROCESS, tid, now + increment < 19 ? now + increment : 19) == 0;
#else
  return false;
#endif
}

}  // namespace mojo::engine
