// Child processes for the tests that run programs (`tra` for signals and
// mpirun, the browser): spawning with extra environment entries, waiting
// with or without a time limit, and the
// environment Open MPI needs in a container.
#pragma once

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <string>
#include <thread>
#include <vector>

extern char** environ;

namespace tra::testing {

/// A child process (argv[0] looked up on PATH) with extra environment
/// entries, stdout and stderr to files; returns its pid. With `own_group` it
/// leads a process group of its own, which kill(-pid, ...) reaches with every
/// process it starts.
inline pid_t Spawn(const std::vector<std::string>& argv, const std::vector<std::string>& extra_env,
                   const std::string& out_file, const std::string& err_file, bool own_group = false) {
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, out_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_addopen(&actions, 2, err_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  std::vector<char*> args;
  for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  std::vector<std::string> env_storage;
  for (char** e = environ; *e; ++e) env_storage.emplace_back(*e);
  for (const auto& e : extra_env) env_storage.push_back(e);
  std::vector<char*> env;
  for (auto& e : env_storage) env.push_back(e.data());
  env.push_back(nullptr);
  posix_spawnattr_t attr;
  posix_spawnattr_init(&attr);
  if (own_group) {
    posix_spawnattr_setflags(&attr, POSIX_SPAWN_SETPGROUP);
    posix_spawnattr_setpgroup(&attr, 0);
  }
  pid_t pid = -1;
  const int rc = posix_spawnp(&pid, args[0], &actions, &attr, args.data(), env.data());
  posix_spawn_file_actions_destroy(&actions);
  posix_spawnattr_destroy(&attr);
  return rc == 0 ? pid : -1;
}

inline int ExitCode(int status) {
  if (WIFEXITED(status)) return WEXITSTATUS(status);
  if (WIFSIGNALED(status)) return 128 + WTERMSIG(status);
  return -1;
}

/// Waits for `pid`; the exit code, or 128 + signal if it was killed.
inline int Wait(pid_t pid) {
  int status = 0;
  if (waitpid(pid, &status, 0) != pid) return -1;
  return ExitCode(status);
}

/// The exit code of a WaitWithin whose child ran out of time.
inline constexpr int kTimedOut = -2;

/// Waits for `pid`, the leader of its own process group (Spawn with
/// own_group), at most `limit_s` seconds: past that the whole group is
/// killed and kTimedOut returned; else the exit code, as Wait's.
inline int WaitWithin(pid_t pid, double limit_s) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(limit_s);
  int status = 0;
  for (;;) {
    const pid_t r = waitpid(pid, &status, WNOHANG);
    if (r == pid) return ExitCode(status);
    if (r < 0) return -1;
    if (std::chrono::steady_clock::now() > deadline) {
      kill(-pid, SIGKILL);
      waitpid(pid, &status, 0);
      return kTimedOut;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
}

#if defined(__SANITIZE_ADDRESS__)
inline constexpr bool kAddressSanitizer = true;
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
inline constexpr bool kAddressSanitizer = true;
#else
inline constexpr bool kAddressSanitizer = false;
#endif
#else
inline constexpr bool kAddressSanitizer = false;
#endif

#ifdef TRA_HAVE_MPI
// Open MPI in a container: allow root, oversubscribe the cores, shared memory
// without the single-copy mechanism (ptrace/CMA is often forbidden), and
// TCP on loopback as the fallback transport.
inline std::vector<std::string> MpiEnvironment() {
  std::vector<std::string> env = {"OMPI_ALLOW_RUN_AS_ROOT=1", "OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1",
                                  "OMPI_MCA_rmaps_base_oversubscribe=1", "OMPI_MCA_btl_vader_single_copy_mechanism=none",
                                  "OMPI_MCA_btl=self,vader,tcp", "OMPI_MCA_btl_tcp_if_include=lo",
                                  "OMPI_MCA_oob_tcp_if_include=lo", "OMPI_MCA_plm_rsh_agent=false"};
  // Under AddressSanitizer the ranks' exit reports about 120 kB of leaks, all
  // allocated inside Open MPI (libopen-pal, libmpi and its plugins, which are
  // dlclose()d at MPI_Finalize, so their frames cannot be suppressed by
  // name): leak checking is off in the ranks only. This project's code is
  // leak-checked by the in-process tests, which never initialise MPI.
  if (kAddressSanitizer) env.push_back("ASAN_OPTIONS=detect_leaks=0");
  return env;
}
#endif

}  // namespace tra::testing
