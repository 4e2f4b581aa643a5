// The subcommands of `densereward`, each a function returning the process exit code: 0 success,
// 1 run-time failure, 2 usage or config error (main.cpp maps the workflows' ConfigError and
// RunError to 2 and 1). main.cpp parses the arguments (CLI11 stays in that one translation unit: it
// is slow to compile) and hands each command a Context; the commands call the workflows
// (core/workflows/) and print. A command file includes only what its commands use: the request
// and option types here are declared, not defined.
#pragma once

#include <atomic>
#include <cstdint>
#include <string>
#include <vector>

#include "core/workflows/context.h"

namespace densereward {
struct GenerateRequest;
struct TrainRequest;
struct EvaluateRequest;
struct SwiftOptions;
struct LerobotOptions;
struct ServiceOptions;
struct MpcRequest;
struct ExplainOptions;
struct BenchOptions;
struct ShapeOptions;
struct LabelRequest;
}  // namespace densereward

namespace densereward::cli {

// Ctrl-C while one lives: the first sets the flag (long workflows finish what is in flight and
// stop), a second one ends the process at once. The flag is the one every Context gets.
class InterruptScope {
 public:
  InterruptScope();
  ~InterruptScope();
  InterruptScope(const InterruptScope&) = delete;
  InterruptScope& operator=(const InterruptScope&) = delete;
  static const std::atomic<bool>* flag();

 private:
  void (*previous_)(int);
};

// plugins, config, scene (plugin_commands.cpp, config_commands.cpp, scene_commands.cpp)
int plugins_list(Context& ctx);
int plugins_describe(Context& ctx, const std::string& name);
int config_check(Context& ctx, const std::string& file);
int config_show(Context& ctx, const std::string& file);
int scene_render(Context& ctx, const std::string& file, std::uint64_t seed, const std::string& out_dir);

// generate, worker, merge, verify, compare, inspect (generate_commands.cpp)
int generate(Context& ctx, GenerateRequest& request);
int worker(Context& ctx, const std::string& file);
int merge(Context& ctx, const std::vector<std::string>& shards, const std::string& out, bool overwrite);
int verify(Context& ctx, const std::string& dir);
int compare(Context& ctx, const std::vector<std::string>& runs, const std::string& out);
int inspect(Context& ctx, const std::string& dir);
// label: demonstrations recorded by others in (generate_commands.cpp)
int label(Context& ctx, const LabelRequest& request);

// bench (bench_command.cpp)
int bench(Context& ctx, const std::string& file, const BenchOptions& o);

// eval, shape, export swift (eval_commands.cpp)
int eval(Context& ctx, const EvaluateRequest& request);
int shape(Context& ctx, const std::string& dataset, const std::string& scorer, const ShapeOptions& o);
int export_swift_command(Context& ctx, const std::string& dataset, const SwiftOptions& o, const std::string& out);
int export_lerobot_command(Context& ctx, const std::string& dataset, const LerobotOptions& o, const std::string& out);

// train, export onnx (train_commands.cpp); ablate (ablate_command.cpp)
int train(Context& ctx, const TrainRequest& request);
int export_model(Context& ctx, const std::string& model, const std::string& format, const std::string& trainer,
                 const std::string& out);
int ablate(Context& ctx, const std::string& file);

// serve (serve_command.cpp): the bearer token comes from `token_file` or
// $DENSEREWARD_SERVICE_TOKEN, never from an argument.
int serve(Context& ctx, const std::string& scorer, const ServiceOptions& options, const std::string& token_file,
          bool allow_unauthenticated);
// mpc (mpc_command.cpp)
int mpc(Context& ctx, const MpcRequest& request);
// explain (explain_command.cpp): a candidate-group recording's rank correlations, and for the
// groups asked for a scorer's scores and occlusion maps.
int explain(Context& ctx, const ExplainOptions& options);
// report (report_command.cpp)
int report(Context& ctx, const std::string& dataset, const std::vector<std::string>& eval_dirs, const std::string& out,
           int page_size,
           bool skip_damaged);

}  // namespace densereward::cli
