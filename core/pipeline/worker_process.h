// Worker processes: `generate --isolation process` runs each worker's plugins in a child process
// (`densereward worker CONFIG`, started by the supervisor), so a plugin that segfaults, aborts,
// hangs or eats memory takes down only the attempt it was running.
//
// The supervisor side is WorkerProcess: it starts the child with two pipes (commands on the
// child's fd 3, answers on its fd 4; the child's stdout goes to stderr so plugin output cannot
// corrupt the protocol), and reads answers with a deadline and a resident-memory limit. On a
// fault it asks the child where it is (SIGUSR1 to its main thread), kills it, reaps it and says
// what happened: the signal, or "timeout"/"memory", and the plugin on the child's stack.
//
// The child side is install_fault_reporter(): handlers for the fatal signals and SIGUSR1 that
// write "fault\t<what>\t<plugin kind>\t<plugin name>\t<library>\n" to the answer pipe before the
// process dies. The plugin is the first frame of the stack that lies in a loaded plugin library.
#pragma once

#include <sys/types.h>

#include <optional>
#include <string>
#include <vector>

namespace densereward {

struct WorkerLimits {
  double attempt_timeout_s = 600;  // one attempt (or the start-up) longer than this is killed
  double memory_mb = 4096;         // resident memory of one worker process
};

// Why a worker process stopped answering.
struct WorkerFault {
  std::string what;  // "SIGSEGV", "SIGABRT", ..., "timeout", "memory", "exit 3"
  std::string plugin_kind, plugin, library;  // the plugin on the stack; empty when unknown
  double seconds = 0;  // how long the attempt had run
  // "worker crashed (SIGSEGV) in plugin 'x' (failure_mode)", "worker timed out after 600 s in ...".
  [[nodiscard]] std::string text(const WorkerLimits& limits) const;
};

class WorkerProcess {
 public:
  // Starts argv[0] with argv; throws RunError when it cannot be started.
  WorkerProcess(const std::vector<std::string>& argv, WorkerLimits limits);
  ~WorkerProcess();  // kills and reaps the child if it still runs
  WorkerProcess(const WorkerProcess&) = delete;
  WorkerProcess& operator=(const WorkerProcess&) = delete;

  // False when the child is gone (its pipe closed).
  bool send(const std::string& line);
  // The next line from the child (without its newline). nullopt when the child died, ran past
  // the attempt timeout or over the memory limit; `fault` says which, and the child is reaped.
  std::optional<std::string> receive(WorkerFault& fault);
  [[nodiscard]] pid_t pid() const { return pid_; }

 private:
  void finish(WorkerFault& fault, const std::string& why);  // interrupt, kill, reap, read the report
  bool read_line(std::string& line);  // from what is buffered
  pid_t pid_ = -1;
  int to_child_ = -1, from_child_ = -1;
  std::string buffer_;
  WorkerLimits limits_;
};

// One plugin library loaded by the worker, for naming the plugin a fault happened in.
struct PluginLibrary {
  std::string path, kind, name;
};

// Child side: reports fatal signals and the supervisor's SIGUSR1 on `fd` (see above). Call once,
// after the plugins are loaded.
void install_fault_reporter(int fd, const std::vector<PluginLibrary>& libraries);
// Writes a report line now (e.g. "memory" when an attempt ran out of memory), naming the plugin on
// the current stack if any.
void report_fault(const char* what);

}  // namespace densereward
