// Ctrl-C for the long commands (generate, train, ablate): see InterruptScope in commands.h.
#include <csignal>

#include "core/cli/commands.h"

namespace densereward::cli {
namespace {

std::atomic<bool> g_stop{false};

void on_interrupt(int) {
  if (g_stop.exchange(true)) {
    std::signal(SIGINT, SIG_DFL);
    std::raise(SIGINT);
  }
}

}  // namespace

InterruptScope::InterruptScope() {
  g_stop = false;
  previous_ = std::signal(SIGINT, on_interrupt);
}

InterruptScope::~InterruptScope() { std::signal(SIGINT, previous_); }

const std::atomic<bool>* InterruptScope::flag() { return &g_stop; }

}  // namespace densereward::cli
