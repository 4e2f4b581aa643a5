// `densereward serve`: a scorer behind the HTTP reward service until SIGINT or SIGTERM.
#include <cctype>
#include <csignal>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <thread>

#include "core/cli/commands.h"
#include "core/common/errors.h"
#include "core/plugin_loader/plugin_registry.h"
#include "core/service/reward_service.h"

namespace densereward::cli {

int serve(Context& ctx, const std::string& scorer_name, const ServiceOptions& given, const std::string& token_file,
          bool allow_unauthenticated) {
  ServiceOptions options = given;
  check_service_options(options);
  if (!token_file.empty()) {
    std::ifstream in(token_file);
    if (!in) throw ConfigError("--token-file '" + token_file + "' cannot be read");
    std::getline(in, options.token);
    while (!options.token.empty() && std::isspace(static_cast<unsigned char>(options.token.back()))) options.token.pop_back();
    if (options.token.empty()) throw ConfigError("--token-file '" + token_file + "' holds no token on its first line");
  } else if (const char* t = std::getenv("DENSEREWARD_SERVICE_TOKEN"); t && *t) {
    options.token = t;
  }
  // Beyond loopback anyone who reaches the port can use the scorer (and its CPU): a token, or a
  // flag that says so.
  if (!is_loopback_host(options.host)) {
    if (options.token.empty() && !allow_unauthenticated)
      throw ConfigError("--host " + options.host + " serves beyond this machine without a token: give --token-file "
                        "(or $DENSEREWARD_SERVICE_TOKEN), or --allow-unauthenticated to serve it open");
    if (options.token.empty())
      std::cerr << "warning: serving on " << options.host << " without a token (--allow-unauthenticated): anyone who "
                << "reaches this port can use the scorer\n";
  }
  auto scorer = ctx.make_scorer(scorer_name);
  // Signals are taken by one thread with sigwait, which then stops the server: nothing unsafe
  // runs inside a signal handler.
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGINT);
  sigaddset(&set, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &set, nullptr);
  RewardService service(*scorer, scorer_name, options);
  const int port = service.bind();
  std::cout << "serving " << scorer_name << " on http://" << options.host << ":" << port
            << (options.token.empty() ? "" : " (bearer token required)") << std::endl;
  std::thread waiter([&] {
    int sig = 0;
    sigwait(&set, &sig);
    service.stop();
  });
  service.listen();
  pthread_kill(waiter.native_handle(), SIGTERM);  // wake it if the server stopped by itself
  waiter.join();
  std::cout << "stopped" << std::endl;
  return 0;
}

}  // namespace densereward::cli
