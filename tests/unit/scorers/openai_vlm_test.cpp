// The openai_vlm scorer against a local stand-in server: a well-formed request with one image
// part per frame, robust parsing, errors for malformed answers, timeouts, retries, refusals.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>

#include "core/plugin_loader/plugin_registry.h"
#include "densereward/scorer.h"

namespace densereward {
namespace {

class FakeServer {
 public:
  FakeServer() {
    int pipe_fd[2];
    EXPECT_EQ(::pipe(pipe_fd), 0);
    pid_ = ::fork();
    if (pid_ == 0) {
      ::dup2(pipe_fd[1], STDOUT_FILENO);
      ::execl("/usr/bin/python3", "python3", (std::string(DR_SOURCE_DIR) + "/tests/fixtures/servers/fake_openai_server.py").c_str(),
              static_cast<char*>(nullptr));
      _exit(127);
    }
    ::close(pipe_fd[1]);
    FILE* f = ::fdopen(pipe_fd[0], "r");
    if (std::fscanf(f, "%d", &port_) != 1) port_ = -1;
    std::fclose(f);
  }
  ~FakeServer() {
    ::kill(pid_, SIGTERM);
    ::waitpid(pid_, nullptr, 0);
  }
  int port() const { return port_; }

 private:
  pid_t pid_ = -1;
  int port_ = -1;
};

PluginPtr<Scorer> make(PluginRegistry& reg, int port, double timeout = 1.0, int history = 2) {
  const FactoryInfo& f = reg.resolve("scorer", "openai_vlm");
  Params p;
  p.set("url", "http://127.0.0.1:" + std::to_string(port));
  p.set("model", std::string("test"));
  p.set("api_key_env", std::string("DENSEREWARD_TEST_KEY"));
  p.set("prompt_file", std::string("prompts/reward_prompt.txt"));
  p.set("history", std::int64_t{history});
  p.set("history_stride", 0.2);
  p.set("timeout", timeout);
  p.set("retries", std::int64_t{2});
  p.set("concurrency", std::int64_t{4});
  p.set("max_tokens", std::int64_t{8});
  p.base_dir = std::string(DR_SOURCE_DIR) + "/configs";
  return reg.create<Scorer>(f, p);
}

struct Frames {
  Image a, b, c;
  Frames() {
    for (Image* im : {&a, &b, &c}) {
      im->width = im->height = 16;
      im->pixels.assign(16 * 16 * 3, 100);
    }
  }
  ScoreInput input(const std::string& task) const {
    ScoreInput in;
    in.instruction = task;
    in.history = {a.view(), b.view()};
    in.current = c.view();
    return in;
  }
};

TEST(OpenAiVlmScorer, ParsesAnswersAndReportsBadOnes) {
  FakeServer server;
  ASSERT_GT(server.port(), 0);
  PluginRegistry reg({DR_PLUGIN_DIR});
  auto s = make(reg, server.port());
  EXPECT_EQ(s->history_length(), 2);
  Frames f;
  auto ok = s->score(f.input("put the lemon in the bowl (ok)"));
  ASSERT_TRUE(ok.is_ok()) << ok.message();
  EXPECT_DOUBLE_EQ(*ok, 0.374);
  EXPECT_DOUBLE_EQ(*s->score(f.input("spaces")), 0.5);
  EXPECT_DOUBLE_EQ(*s->score(f.input("count images")), 0.3);  // two history frames + the current one
  auto garbage = s->score(f.input("garbage"));
  ASSERT_FALSE(garbage.is_ok());
  EXPECT_NE(garbage.message().find("answer 'yes' is not a number"), std::string::npos) << garbage.message();
  auto flaky = s->score(f.input("flaky"));  // HTTP 500 first, then an answer
  ASSERT_TRUE(flaky.is_ok()) << flaky.message();
  EXPECT_DOUBLE_EQ(*flaky, 0.25);
  auto forbidden = s->score(f.input("forbidden"));
  ASSERT_FALSE(forbidden.is_ok());
  EXPECT_NE(forbidden.message().find("HTTP 403"), std::string::npos);
}

TEST(OpenAiVlmScorer, SlowAnswersTimeOutAndBatchesKeepOrder) {
  FakeServer server;
  ASSERT_GT(server.port(), 0);
  PluginRegistry reg({DR_PLUGIN_DIR});
  auto s = make(reg, server.port(), 0.5);
  Frames f;
  std::vector<ScoreInput> batch{f.input("ok"), f.input("slow"), f.input("spaces"), f.input("garbage")};
  auto out = s->score_batch(batch);
  ASSERT_EQ(out.size(), 4u);
  EXPECT_DOUBLE_EQ(*out[0], 0.374);
  ASSERT_FALSE(out[1].is_ok());
  EXPECT_NE(out[1].message().find("no answer"), std::string::npos) << out[1].message();
  EXPECT_DOUBLE_EQ(*out[2], 0.5);
  EXPECT_FALSE(out[3].is_ok());
}

TEST(OpenAiVlmScorer, NoServerIsAnErrorNotACrash) {
  PluginRegistry reg({DR_PLUGIN_DIR});
  auto s = make(reg, 9, 0.3);  // nothing listens on port 9
  Frames f;
  auto r = s->score(f.input("ok"));
  ASSERT_FALSE(r.is_ok());
  EXPECT_NE(r.message().find("after 3 attempts"), std::string::npos) << r.message();
}

}  // namespace
}  // namespace densereward
