#include "plot/gnuplot.hpp"

#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cctype>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <memory>
#include <vector>

extern char** environ;

namespace tra::plot {
namespace {

// An unnamed temporary file (tmpfile(): already unlinked, so nothing is left
// behind whatever happens), closed by the destructor.
class TempFile {
 public:
  TempFile() : file_(std::tmpfile()) {
    if (!file_) throw GnuplotError(std::string("cannot create a temporary file: ") + std::strerror(errno));
  }
  ~TempFile() { std::fclose(file_); }
  TempFile(const TempFile&) = delete;
  TempFile& operator=(const TempFile&) = delete;

  int fd() const { return ::fileno(file_); }

  void WriteAndRewind(const std::string& text) {
    if (std::fwrite(text.data(), 1, text.size(), file_) != text.size() || std::fflush(file_) != 0)
      throw GnuplotError(std::string("cannot write the gnuplot script: ") + std::strerror(errno));
    std::rewind(file_);
  }

  std::string ReadAll() {
    std::rewind(file_);
    std::string text;
    char buf[4096];
    size_t n;
    while ((n = std::fread(buf, 1, sizeof buf, file_)) > 0) text.append(buf, n);
    return text;
  }

 private:
  std::FILE* file_;
};

// posix_spawn_file_actions_t, destroyed on every path.
class FileActions {
 public:
  FileActions() {
    if (const int rc = posix_spawn_file_actions_init(&actions_); rc != 0)
      throw GnuplotError(std::string("posix_spawn_file_actions_init: ") + std::strerror(rc));
  }
  ~FileActions() { posix_spawn_file_actions_destroy(&actions_); }
  FileActions(const FileActions&) = delete;
  FileActions& operator=(const FileActions&) = delete;

  void Dup2(int fd, int target) { Check(posix_spawn_file_actions_adddup2(&actions_, fd, target), "adddup2"); }
  void Close(int fd) { Check(posix_spawn_file_actions_addclose(&actions_, fd), "addclose"); }
  const posix_spawn_file_actions_t* get() const { return &actions_; }

 private:
  static void Check(int rc, const char* what) {
    if (rc != 0) throw GnuplotError(std::string("posix_spawn_file_actions_") + what + ": " + std::strerror(rc));
  }
  posix_spawn_file_actions_t actions_;
};

// The last `max_lines` non-empty lines of `text`, indented, for an error message.
std::string Tail(const std::string& text, int max_lines) {
  std::vector<std::string> lines;
  size_t start = 0;
  while (start < text.size()) {
    size_t end = text.find('\n', start);
    if (end == std::string::npos) end = text.size();
    std::string line = text.substr(start, end - start);
    if (line.find_first_not_of(" \t\r") != std::string::npos) lines.push_back(line);
    start = end + 1;
  }
  std::string out;
  const size_t first = lines.size() > static_cast<size_t>(max_lines) ? lines.size() - max_lines : 0;
  for (size_t i = first; i < lines.size(); ++i) out += "\n  " + lines[i];
  return out;
}

const char* kInstallHint =
    "the figures need gnuplot with the pngcairo and svg terminals (Debian: apt-get install gnuplot-nox)";

}  // namespace

void RunGnuplot(const std::string& script, const std::string& executable) {
  if (executable.empty()) throw GnuplotNotFound(std::string("no gnuplot program given; ") + kInstallHint);
  TempFile input;
  input.WriteAndRewind(script);
  TempFile log;

  FileActions actions;
  actions.Dup2(input.fd(), STDIN_FILENO);
  actions.Dup2(log.fd(), STDOUT_FILENO);
  actions.Dup2(log.fd(), STDERR_FILENO);
  actions.Close(input.fd());
  actions.Close(log.fd());

  std::string program = executable;
  std::string default_settings = "-d";
  char* argv[] = {program.data(), default_settings.data(), nullptr};
  pid_t pid = 0;
  const int rc = posix_spawnp(&pid, program.c_str(), actions.get(), nullptr, argv, environ);
  if (rc != 0) {
    const std::string message = "cannot run '" + executable + "': " + std::strerror(rc) + "; " + kInstallHint;
    if (rc == ENOENT || rc == EACCES || rc == ENOEXEC || rc == ENOTDIR) throw GnuplotNotFound(message);
    throw GnuplotError(message);
  }
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) throw GnuplotError(std::string("waitpid for gnuplot: ") + std::strerror(errno));
  }
  if (WIFEXITED(status) && WEXITSTATUS(status) == 0) return;
  const std::string output = Tail(log.ReadAll(), 8);
  if (WIFEXITED(status) && WEXITSTATUS(status) == 127)  // exec failed after the fork (non-glibc spawn)
    throw GnuplotNotFound("cannot run '" + executable + "' (exit status 127); " + kInstallHint + output);
  if (WIFSIGNALED(status))
    throw GnuplotError("'" + executable + "' was killed by signal " + std::to_string(WTERMSIG(status)) + output);
  throw GnuplotError("'" + executable + "' failed with exit status " + std::to_string(WEXITSTATUS(status)) +
                     ":" + output);
}

void CheckGnuplot(const std::string& executable) {
  try {
    RunGnuplot("set terminal pngcairo\nset terminal svg\n", executable);
  } catch (const GnuplotNotFound&) {
    throw;
  } catch (const GnuplotError& e) {
    throw GnuplotError(std::string(kInstallHint) + "; the check of '" + executable + "' failed: " + e.what());
  }
}

std::string GnuplotQuote(const std::string& text) {
  std::string out = "'";
  for (const char c : text) {
    if (c == '\n' || c == '\r' || c == '\0')
      throw std::invalid_argument("a gnuplot string cannot hold a line break or NUL: '" + text + "'");
    if (c == '\'') out += '\'';
    out += c;
  }
  return out + "'";
}

std::string DataBlock(const std::string& name, const std::vector<std::vector<std::string>>& rows) {
  bool identifier = !name.empty() && !std::isdigit(static_cast<unsigned char>(name[0]));
  for (const char c : name) identifier = identifier && (std::isalnum(static_cast<unsigned char>(c)) || c == '_');
  if (!identifier) throw std::invalid_argument("gnuplot data block name must be an identifier, is '" + name + "'");
  std::string out = "$" + name + " << EOD\n";
  for (const auto& row : rows) {
    if (row.empty()) throw std::invalid_argument("data block $" + name + ": a row has no fields");
    for (size_t i = 0; i < row.size(); ++i) {
      const std::string& field = row[i];
      if (field == "EOD" || field.find_first_of(",\"\n\r") != std::string::npos)
        throw std::invalid_argument("data block $" + name + ": field '" + field + "' is not allowed");
      if (i) out += ',';
      out += field;
    }
    out += '\n';
  }
  return out + "EOD\n";
}

}  // namespace tra::plot
