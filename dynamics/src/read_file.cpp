#include "tandem/dynamics/read_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <system_error>

#include "tandem/dynamics/error.hpp"

namespace tandem {
namespace {

const char* kind_of(mode_t mode) {
  if (S_ISDIR(mode)) return "a directory";
  if (S_ISFIFO(mode)) return "a FIFO";
  if (S_ISCHR(mode)) return "a character device";
  if (S_ISBLK(mode)) return "a block device";
  if (S_ISSOCK(mode)) return "a socket";
  return "not a regular file";
}

std::string limit(std::size_t bytes) {
  return bytes >= (1u << 20) && bytes % (1u << 20) == 0 ? std::to_string(bytes >> 20) + " MiB"
                                                        : std::to_string(bytes) + " bytes";
}

class Descriptor {
 public:
  explicit Descriptor(int fd) : fd_(fd) {}
  ~Descriptor() { ::close(fd_); }
  Descriptor(const Descriptor&) = delete;
  Descriptor& operator=(const Descriptor&) = delete;
  int get() const { return fd_; }

 private:
  int fd_;
};

}  // namespace

std::string read_regular_file(const std::string& path, std::size_t max_bytes,
                              const std::string& what) {
  const auto failed = [&](const std::string& doing) {
    return Error(path + ": cannot " + doing + " the " + what + ": " +
                 std::system_category().message(errno));
  };
  // O_NONBLOCK: a FIFO without a writer opens at once (and is then refused) instead of waiting.
  const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) throw failed("open");
  const Descriptor file(fd);
  struct stat st {};
  if (::fstat(file.get(), &st) != 0) throw failed("examine");
  if (!S_ISREG(st.st_mode))
    throw Error(path + ": the " + what + " is " + kind_of(st.st_mode) + ", not a regular file");
  if (static_cast<unsigned long long>(st.st_size) > max_bytes)
    throw Error(path + ": the " + what + " is " + std::to_string(st.st_size) +
                " bytes, more than the " + limit(max_bytes) + " allowed");
  std::string bytes(static_cast<std::size_t>(st.st_size), '\0');
  std::size_t size = 0;
  for (;;) {
    // One byte more than the limit shows a file that grew while it was read.
    if (size == bytes.size()) bytes.resize(std::min(max_bytes + 1, bytes.size() + 65536));
    const ssize_t n = ::read(file.get(), bytes.data() + size, bytes.size() - size);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) throw failed("read");
    if (n == 0) break;
    size += static_cast<std::size_t>(n);
    if (size > max_bytes)
      throw Error(path + ": the " + what + " grew beyond the " + limit(max_bytes) +
                  " allowed while it was read");
  }
  bytes.resize(size);
  return bytes;
}

}  // namespace tandem
