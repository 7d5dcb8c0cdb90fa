// Test shim, loaded with LD_PRELOAD into edwardsd: SIGKILLs the process inside its N-th
// fsync/fdatasync of a file whose path ends in "-wal" (N from EDWARDS_CRASH_AT_SYNC), that is
// inside an SQLite commit, after the transaction's WAL frames are written and before the
// commit returns. Every other call goes to the C library.
#include <dlfcn.h>
#include <fcntl.h>
#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <cstring>

namespace {

std::atomic<long> syncs{0};

bool is_wal(int fd) {
  char link[64];
  char path[4096];
  std::snprintf(link, sizeof(link), "/proc/self/fd/%d", fd);
  const ssize_t n = readlink(link, path, sizeof(path) - 1);
  if (n < 4) return false;
  path[n] = '\0';
  return std::strcmp(path + n - 4, "-wal") == 0;
}

void maybe_crash(int fd, const char* call) {
  const char* at = std::getenv("EDWARDS_CRASH_AT_SYNC");
  if (at == nullptr || !is_wal(fd)) return;
  const long n = ++syncs;
  if (n != std::atol(at)) return;
  char line[128];
  const int len =
      std::snprintf(line, sizeof(line), "crash_in_fsync: SIGKILL in %s #%ld of the WAL\n", call, n);
  if (len > 0) (void)!write(STDERR_FILENO, line, static_cast<std::size_t>(len));
  kill(getpid(), SIGKILL);
}

template <typename F>
F real(const char* name) {
  return reinterpret_cast<F>(dlsym(RTLD_NEXT, name));
}

}  // namespace

extern "C" int fsync(int fd) {
  maybe_crash(fd, "fsync");
  static const auto next = real<int (*)(int)>("fsync");
  return next(fd);
}

extern "C" int fdatasync(int fd) {
  maybe_crash(fd, "fdatasync");
  static const auto next = real<int (*)(int)>("fdatasync");
  return next(fd);
}
