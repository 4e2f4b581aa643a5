#include "core/pipeline/worker_process.h"

#include <dlfcn.h>
#include <execinfo.h>
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/syscall.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstring>
#include <fstream>

#include "core/common/errors.h"
#include "core/common/files.h"
#include "core/common/tab_lines.h"

namespace densereward {
namespace {

using Clock = std::chrono::steady_clock;

// Moves `fd` to a number of at least 10 so that dup2() onto 3 and 4 cannot clobber it.
int high_fd(int fd) { return ::fcntl(fd, F_DUPFD_CLOEXEC, 10); }

}  // namespace

std::string WorkerFault::text(const WorkerLimits& limits) const {
  std::string t;
  if (what == "timeout")
    t = "worker timed out (attempt longer than " + std::to_string(static_cast<long>(std::lround(limits.attempt_timeout_s))) + " s)";
  else if (what == "memory")
    t = "worker over its memory limit (" + std::to_string(static_cast<long>(std::lround(limits.memory_mb))) + " MB)";
  else
    t = "worker crashed (" + what + ")";
  if (!plugin.empty()) t += " in plugin '" + plugin + "' (" + plugin_kind + ")";
  return t;
}

WorkerProcess::WorkerProcess(const std::vector<std::string>& argv, WorkerLimits limits) : limits_(limits) {
  if (argv.empty()) throw RunError("worker process: no command to start");
  int cmd[2], ans[2];
  if (::pipe2(cmd, O_CLOEXEC) != 0) throw RunError(std::string("worker process: pipe: ") + std::strerror(errno));
  if (::pipe2(ans, O_CLOEXEC) != 0) {
    ::close(cmd[0]);
    ::close(cmd[1]);
    throw RunError(std::string("worker process: pipe: ") + std::strerror(errno));
  }
  const int child_in = high_fd(cmd[0]), child_out = high_fd(ans[1]);
  ::close(cmd[0]);
  ::close(ans[1]);
  std::vector<char*> args;
  for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  const pid_t parent = ::getpid();
  pid_ = ::fork();
  if (pid_ < 0) {
    const int e = errno;
    ::close(child_in);
    ::close(child_out);
    ::close(cmd[1]);
    ::close(ans[0]);
    throw RunError(std::string("worker process: fork: ") + std::strerror(e));
  }
  if (pid_ == 0) {
    // The child, until exec: only async-signal-safe calls. It dies with the supervisor, ignores
    // Ctrl-C (the supervisor finishes the attempts in flight), talks on fds 3 and 4.
    ::prctl(PR_SET_PDEATHSIG, SIGKILL);
    if (::getppid() != parent) ::_exit(127);
    ::signal(SIGINT, SIG_IGN);
    ::dup2(child_in, 3);
    ::dup2(child_out, 4);
    const int null = ::open("/dev/null", O_RDONLY);
    if (null >= 0) ::dup2(null, 0);
    ::dup2(2, 1);
    ::execv(args[0], args.data());
    const char msg[] = "error\tcannot start the worker process\n";
    ssize_t ignored = ::write(4, msg, sizeof msg - 1);
    (void)ignored;
    ::_exit(127);
  }
  ::close(child_in);
  ::close(child_out);
  to_child_ = cmd[1];
  from_child_ = ans[0];
}

WorkerProcess::~WorkerProcess() {
  if (to_child_ >= 0) ::close(to_child_);  // the child reads EOF and exits
  if (pid_ > 0) {
    // Give it a moment to leave on its own (it may be finishing a write), then kill it.
    int status = 0;
    const auto until = Clock::now() + std::chrono::seconds(2);
    while (::waitpid(pid_, &status, WNOHANG) == 0) {
      if (Clock::now() > until) {
        ::kill(pid_, SIGKILL);
        ::waitpid(pid_, &status, 0);
        break;
      }
      ::usleep(10000);
    }
  }
  if (from_child_ >= 0) ::close(from_child_);
}

bool WorkerProcess::send(const std::string& line) {
  if (pid_ <= 0) return false;
  const std::string text = line + "\n";
  // A child that died makes write() raise SIGPIPE: blocked for this thread, and consumed.
  sigset_t block, old;
  sigemptyset(&block);
  sigaddset(&block, SIGPIPE);
  ::pthread_sigmask(SIG_BLOCK, &block, &old);
  size_t done = 0;
  bool ok = true;
  while (done < text.size()) {
    const ssize_t n = ::write(to_child_, text.data() + done, text.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      if (errno == EPIPE) {
        timespec zero{0, 0};
        ::sigtimedwait(&block, nullptr, &zero);
      }
      ok = false;
      break;
    }
    done += static_cast<size_t>(n);
  }
  ::pthread_sigmask(SIG_SETMASK, &old, nullptr);
  return ok;
}

bool WorkerProcess::read_line(std::string& line) {
  const size_t nl = buffer_.find('\n');
  if (nl == std::string::npos) return false;
  line = buffer_.substr(0, nl);
  buffer_.erase(0, nl + 1);
  return true;
}

std::optional<std::string> WorkerProcess::receive(WorkerFault& fault) {
  std::string line;
  const auto start = Clock::now();
  for (;;) {
    if (read_line(line)) {
      if (line.rfind("fault\t", 0) == 0) {
        // The child reports a fatal signal and is about to die; the pipe closes next.
        buffer_ = line + "\n" + buffer_;
        finish(fault, "");
        fault.seconds = std::chrono::duration<double>(Clock::now() - start).count();
        return std::nullopt;
      }
      return line;
    }
    if (pid_ <= 0) {
      fault.what = "not running";
      return std::nullopt;
    }
    pollfd p{from_child_, POLLIN, 0};
    const int r = ::poll(&p, 1, 50);
    if (r > 0) {
      char chunk[65536];
      const ssize_t n = ::read(from_child_, chunk, sizeof chunk);
      if (n > 0) {
        buffer_.append(chunk, static_cast<size_t>(n));
        continue;
      }
      if (n == 0 || (errno != EINTR && errno != EAGAIN)) {
        finish(fault, "");
        fault.seconds = std::chrono::duration<double>(Clock::now() - start).count();
        return std::nullopt;
      }
    }
    const double seconds = std::chrono::duration<double>(Clock::now() - start).count();
    std::string why;
    if (resident_mb(pid_) > limits_.memory_mb) why = "memory";
    else if (seconds > limits_.attempt_timeout_s) why = "timeout";
    if (!why.empty()) {
      finish(fault, why);
      fault.seconds = seconds;
      return std::nullopt;
    }
  }
}

void WorkerProcess::finish(WorkerFault& fault, const std::string& why) {
  if (!why.empty()) {
    // Ask the main thread where it is (its report names the plugin), then kill the process.
    ::syscall(SYS_tgkill, pid_, pid_, SIGUSR1);
    const auto until = Clock::now() + std::chrono::milliseconds(1000);
    while (buffer_.find("fault\t") == std::string::npos && Clock::now() < until) {
      pollfd p{from_child_, POLLIN, 0};
      if (::poll(&p, 1, 20) <= 0) continue;
      char chunk[4096];
      const ssize_t n = ::read(from_child_, chunk, sizeof chunk);
      if (n <= 0) break;
      buffer_.append(chunk, static_cast<size_t>(n));
    }
    ::kill(pid_, SIGKILL);
  } else {
    // Crashed: what it wrote before dying is still in the pipe.
    char chunk[4096];
    const int flags = ::fcntl(from_child_, F_GETFL);
    ::fcntl(from_child_, F_SETFL, flags | O_NONBLOCK);
    for (ssize_t n; (n = ::read(from_child_, chunk, sizeof chunk)) > 0;) buffer_.append(chunk, static_cast<size_t>(n));
  }
  int status = 0;
  while (::waitpid(pid_, &status, 0) < 0 && errno == EINTR) {
  }
  pid_ = -1;
  fault = WorkerFault{};
  if (!why.empty()) fault.what = why;
  else if (WIFSIGNALED(status)) fault.what = signal_name(WTERMSIG(status));
  else fault.what = "exit " + std::to_string(WEXITSTATUS(status));
  std::string line;
  while (read_line(line)) {
    if (line.rfind("fault\t", 0) != 0) continue;
    const std::vector<std::string> f = split_tabs(line);
    if (f.size() >= 5) {
      if (why.empty() && f[1] == "memory") fault.what = "memory";  // std::bad_alloc in the child
      fault.plugin_kind = f[2];
      fault.plugin = f[3];
      fault.library = f[4];
    }
  }
  buffer_.clear();
  ::close(to_child_);
  ::close(from_child_);
  to_child_ = from_child_ = -1;
}

// ---- child side ---------------------------------------------------------------------------

namespace {

// Written by the handler from fixed storage: nothing is allocated after a fault.
struct ReporterLibrary {
  char path[1024];
  char kind[32];
  char name[96];
};
constexpr int kMaxLibraries = 64;
ReporterLibrary g_libraries[kMaxLibraries];
int g_library_count = 0;
int g_report_fd = -1;
char g_alt_stack[1 << 16];

void append(char* buf, size_t& len, size_t cap, const char* s) {
  while (*s && len + 1 < cap) buf[len++] = *s++;
  buf[len] = 0;
}

const char* base_name(const char* p) {
  const char* slash = std::strrchr(p, '/');
  return slash ? slash + 1 : p;
}

// Writes the report line; `what` names the fault ("SIGSEGV", "where", "memory").
void report(const char* what) {
  void* frames[128];
  const int n = ::backtrace(frames, 128);
  const ReporterLibrary* found = nullptr;
  for (int i = 0; i < n && !found; ++i) {
    Dl_info info{};
    if (!::dladdr(frames[i], &info) || !info.dli_fname) continue;
    for (int k = 0; k < g_library_count && !found; ++k)
      if (std::strcmp(info.dli_fname, g_libraries[k].path) == 0 ||
          std::strcmp(base_name(info.dli_fname), base_name(g_libraries[k].path)) == 0)
        found = &g_libraries[k];
  }
  char line[1400];
  size_t len = 0;
  line[0] = 0;
  append(line, len, sizeof line, "fault\t");
  append(line, len, sizeof line, what);
  append(line, len, sizeof line, "\t");
  if (found) {
    append(line, len, sizeof line, found->kind);
    append(line, len, sizeof line, "\t");
    append(line, len, sizeof line, found->name);
    append(line, len, sizeof line, "\t");
    append(line, len, sizeof line, found->path);
  } else {
    append(line, len, sizeof line, "\t\t");
  }
  append(line, len, sizeof line, "\n");
  ssize_t ignored = ::write(g_report_fd, line, len);
  (void)ignored;
}

}  // namespace

void report_fault(const char* what) { report(what); }

namespace {

void on_fault(int sig, siginfo_t*, void*) {
  ::alarm(3);  // should the report itself hang (a lock held at the fault), end anyway
  if (sig == SIGUSR1) {
    report("where");
    ::_exit(120);
  }
  char what[40] = "SIG";
  size_t len = 3;
  const char* abbrev = ::sigabbrev_np(sig);
  append(what, len, sizeof what, abbrev ? abbrev : "?");
  report(what);
  ::signal(sig, SIG_DFL);
  ::raise(sig);
}

void copy(char* dst, size_t cap, const std::string& src) {
  const size_t n = std::min(cap - 1, src.size());
  std::memcpy(dst, src.data(), n);
  dst[n] = 0;
}

}  // namespace

void install_fault_reporter(int fd, const std::vector<PluginLibrary>& libraries) {
  g_report_fd = fd;
  g_library_count = 0;
  for (const PluginLibrary& l : libraries) {
    if (g_library_count == kMaxLibraries) break;
    ReporterLibrary& r = g_libraries[g_library_count++];
    copy(r.path, sizeof r.path, l.path);
    copy(r.kind, sizeof r.kind, l.kind);
    copy(r.name, sizeof r.name, l.name);
  }
  void* warm[4];
  ::backtrace(warm, 4);  // loads the unwinder now, not inside a handler
  stack_t ss{};
  ss.ss_sp = g_alt_stack;
  ss.ss_size = sizeof g_alt_stack;
  ::sigaltstack(&ss, nullptr);  // a stack overflow is reported too
  struct sigaction sa{};
  sa.sa_sigaction = on_fault;
  sa.sa_flags = SA_SIGINFO | SA_ONSTACK;
  sigemptyset(&sa.sa_mask);
  for (int sig : {SIGSEGV, SIGBUS, SIGFPE, SIGILL, SIGABRT, SIGUSR1}) ::sigaction(sig, &sa, nullptr);
}

}  // namespace densereward
