#include "base/input_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "base/errors.hpp"

namespace tra {
namespace {

std::string KindOf(mode_t mode) {
  if (S_ISDIR(mode)) return "a folder";
  if (S_ISFIFO(mode)) return "a FIFO (a named pipe)";
  if (S_ISCHR(mode) || S_ISBLK(mode)) return "a device";
  if (S_ISSOCK(mode)) return "a socket";
  return "not a regular file";
}

}  // namespace

InputFile::InputFile(const std::string& path, const std::string& what, std::size_t max_bytes)
    : path_(path), what_(what), max_bytes_(max_bytes) {
  const std::string& name = path_;
  // O_NONBLOCK: opening a FIFO without a writer returns at once instead of waiting for one.
  const int fd = ::open(path_.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) throw UsageError(name + ": cannot be opened for reading (" + std::strerror(errno) + ")");
  struct stat st;
  if (::fstat(fd, &st) != 0) {
    const int error = errno;
    ::close(fd);
    throw UsageError(name + ": cannot be read: " + std::strerror(error));
  }
  if (!S_ISREG(st.st_mode)) {
    ::close(fd);
    throw UsageError(name + ": is " + KindOf(st.st_mode) + ", not a " + what_);
  }
  if (static_cast<unsigned long long>(st.st_size) > max_bytes_) {
    ::close(fd);
    throw UsageError(name + ": is " + std::to_string(st.st_size) + " bytes, larger than the " +
                     std::to_string(max_bytes_) + " bytes a " + what_ + " may have");
  }
  ::fcntl(fd, F_SETFL, ::fcntl(fd, F_GETFL) & ~O_NONBLOCK);
  file_.reset(::fdopen(fd, "rb"));
  if (!file_) {
    ::close(fd);
    throw std::runtime_error(name + ": cannot be read: " + std::strerror(errno));
  }
}

std::string InputFile::ReadAll() {
  std::string text;
  char block[1 << 16];
  for (std::size_t n; (n = std::fread(block, 1, sizeof block, file_.get())) > 0;) {
    read_ += n;
    if (read_ > max_bytes_)
      throw UsageError(path_ + ": grew past the " + std::to_string(max_bytes_) + " bytes a " + what_ +
                       " may have while it was read");
    text.append(block, n);
  }
  if (std::ferror(file_.get())) throw std::runtime_error(path_ + ": read error");
  return text;
}

bool InputFile::ReadLine(std::string& line) {
  line.clear();
  int c = getc_unlocked(file_.get());
  if (c == EOF) return false;
  ++line_;
  for (; c != EOF; c = getc_unlocked(file_.get())) {
    if (c == '\n') break;
    if (c == '\r') {
      const int next = getc_unlocked(file_.get());
      if (next != '\n' && next != EOF) std::ungetc(next, file_.get());
      break;
    }
    if (line.size() >= kMaxLineBytes)
      throw UsageError(path_ + ":" + std::to_string(line_) + ": line longer than " + std::to_string(kMaxLineBytes) +
                       " bytes (not a " + what_ + "?)");
    if (++read_ > max_bytes_)
      throw UsageError(path_ + ": grew past the " + std::to_string(max_bytes_) + " bytes a " + what_ +
                       " may have while it was read");
    line.push_back(static_cast<char>(c));
  }
  if (std::ferror(file_.get())) throw std::runtime_error(path_ + ": read error");
  return true;
}

std::string ReadInputFile(const std::string& path, const std::string& what, std::size_t max_bytes) {
  return InputFile(path, what, max_bytes).ReadAll();
}

}  // namespace tra
