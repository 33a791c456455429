// A test-only LD_PRELOAD library that makes writes fail as a failing disk does: once more than
// $TEMPO_FAULT_AFTER bytes (default 0) have gone to files whose path contains $TEMPO_FAULT_PATH, every further
// write(), pwrite() and pwrite64() to such a file returns -1 with errno $TEMPO_FAULT_ERRNO (default EIO).
// Other files (stderr, the inputs) are untouched. Used by tests/tools/test_io_error.sh.
#define _GNU_SOURCE
#include <dlfcn.h>
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/types.h>
#include <unistd.h>

static long long written;

static int Faulty(int fd, size_t count) {
  const char* want = getenv("TEMPO_FAULT_PATH");
  if (want == NULL || *want == '\0') return 0;
  char link[64], path[4096];
  snprintf(link, sizeof link, "/proc/self/fd/%d", fd);
  const ssize_t n = readlink(link, path, sizeof path - 1);
  if (n < 0) return 0;
  path[n] = '\0';
  if (strstr(path, want) == NULL) return 0;
  const char* after = getenv("TEMPO_FAULT_AFTER");
  const long long limit = after ? atoll(after) : 0;
  if (__atomic_add_fetch(&written, (long long)count, __ATOMIC_SEQ_CST) <= limit) return 0;
  const char* code = getenv("TEMPO_FAULT_ERRNO");
  errno = code ? atoi(code) : EIO;
  return 1;
}

ssize_t write(int fd, const void* buf, size_t count) {
  static ssize_t (*real)(int, const void*, size_t);
  if (!real) real = (ssize_t(*)(int, const void*, size_t))dlsym(RTLD_NEXT, "write");
  if (Faulty(fd, count)) return -1;
  return real(fd, buf, count);
}

ssize_t pwrite(int fd, const void* buf, size_t count, off_t offset) {
  static ssize_t (*real)(int, const void*, size_t, off_t);
  if (!real) real = (ssize_t(*)(int, const void*, size_t, off_t))dlsym(RTLD_NEXT, "pwrite");
  if (Faulty(fd, count)) return -1;
  return real(fd, buf, count, offset);
}

ssize_t pwrite64(int fd, const void* buf, size_t count, off64_t offset) {
  static ssize_t (*real)(int, const void*, size_t, off64_t);
  if (!real) real = (ssize_t(*)(int, const void*, size_t, off64_t))dlsym(RTLD_NEXT, "pwrite64");
  if (Faulty(fd, count)) return -1;
  return real(fd, buf, count, offset);
}
