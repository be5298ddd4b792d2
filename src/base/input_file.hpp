// Reading what a user names as input (study, data, noise, checkpoint and result files): only regular
// files, opened without blocking (a FIFO or a device is refused at once, not waited on), and read
// within a size bound, so that /dev/zero or a runaway file cannot fill the memory.
#pragma once

#include <cstddef>
#include <cstdio>
#include <memory>
#include <string>

namespace tra {

/// The default bound of ReadInputFile: 256 MiB.
constexpr std::size_t kMaxInputBytes = std::size_t{256} << 20;
/// The longest line LineReader takes: 1 MiB.
constexpr std::size_t kMaxLineBytes = std::size_t{1} << 20;

/// A regular file opened for reading; the file is checked once it is open (fstat), so that it
/// cannot be swapped for a FIFO between the check and the read.
/// @throws UsageError "PATH: cannot be opened for reading (REASON)", "PATH: is a folder, not a WHAT"
///         (a FIFO, a device, a socket), or "PATH: is N bytes, larger than the M bytes a WHAT may have".
class InputFile {
 public:
  InputFile(const std::string& path, const std::string& what, std::size_t max_bytes = kMaxInputBytes);
  /// The whole file (at most the bound).
  /// @throws UsageError if it grew past the bound while read, std::runtime_error on a read error.
  std::string ReadAll();
  /// The next line without its end ("\n", "\r\n" or a lone "\r"); false at the end.
  /// @throws UsageError naming the file and line if a line is longer than kMaxLineBytes.
  bool ReadLine(std::string& line);
  /// The number of the line ReadLine returned last (1-based).
  long line_number() const { return line_; }
  const std::string& path() const { return path_; }

 private:
  std::string path_, what_;
  std::size_t max_bytes_ = 0, read_ = 0;
  long line_ = 0;
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> file_{nullptr, &std::fclose};
};

/// The whole of the regular file `path` (what: "study file", "fit data", ... for messages).
/// @throws UsageError as InputFile.
std::string ReadInputFile(const std::string& path, const std::string& what, std::size_t max_bytes = kMaxInputBytes);

}  // namespace tra
