// The openai_vlm scorer against a local stand-in server: a well-formed request with one image
// part per frame, robust parsing, errors for malformed answers, timeouts, retries, refusals; the
// documented base-URL forms, https with a certificate it must verify, and the reward-model
// contract governing what it sends.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "core/plugin_loader/plugin_registry.h"
#include "densereward/scorer.h"
#include "densereward/vlm_contract.h"

namespace densereward {
namespace {

class FakeServer {
 public:
  explicit FakeServer(std::vector<std::string> args = {}) {
    int pipe_fd[2];
    EXPECT_EQ(::pipe(pipe_fd), 0);
    args.insert(args.begin(), {"python3", std::string(DR_SOURCE_DIR) + "/tests/fixtures/servers/fake_openai_server.py"});
    std::vector<char*> argv;
    for (std::string& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    pid_ = ::fork();
    if (pid_ == 0) {
      ::dup2(pipe_fd[1], STDOUT_FILENO);
      ::execv("/usr/bin/python3", argv.data());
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

Params params(const std::string& url, double timeout = 1.0, int history = 2) {
  Params p;
  p.set("url", url);
  p.set("model", std::string("test"));
  p.set("api_key_env", std::string("DENSEREWARD_TEST_KEY"));
  p.set("prompt_file", std::string("prompts/reward_prompt.txt"));
  p.set("history", std::int64_t{history});
  p.set("history_stride", 0.2);
  p.set("timeout", timeout);
  p.set("retries", std::int64_t{2});
  p.set("concurrency", std::int64_t{4});
  p.set("max_tokens", std::int64_t{8});
  p.set("contract", std::string());
  p.set("image_encoding", std::string("jpeg"));
  p.set("ca_file", std::string());
  p.set("verify_tls", true);
  p.base_dir = std::string(DR_SOURCE_DIR) + "/configs";
  return p;
}

PluginPtr<Scorer> make(PluginRegistry& reg, const Params& p) { return reg.create<Scorer>(reg.resolve("scorer", "openai_vlm"), p); }

PluginPtr<Scorer> make(PluginRegistry& reg, int port, double timeout = 1.0, int history = 2) {
  return make(reg, params("http://127.0.0.1:" + std::to_string(port), timeout, history));
}

std::vector<nlohmann::json> requests(const std::string& log) {
  std::vector<nlohmann::json> out;
  std::ifstream in(log);
  for (std::string line; std::getline(in, line);) out.push_back(nlohmann::json::parse(line));
  return out;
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

TEST(OpenAiVlmScorer, TakesTheBaseUrlFormsServersAndSdksDocument) {
  const std::string log = ::testing::TempDir() + "openai_url_forms.jsonl";
  std::filesystem::remove(log);
  FakeServer server({"--log", log});
  ASSERT_GT(server.port(), 0);
  PluginRegistry reg({DR_PLUGIN_DIR});
  const std::string origin = "http://127.0.0.1:" + std::to_string(server.port());
  Frames f;
  for (const std::string& url : {origin, origin + "/", origin + "/v1", origin + "/v1/", origin + "/v1/chat/completions"}) {
    auto s = make(reg, params(url));
    auto r = s->score(f.input("ok"));
    ASSERT_TRUE(r.is_ok()) << url << ": " << r.message();
    EXPECT_DOUBLE_EQ(*r, 0.374) << url;
  }
  const auto sent = requests(log);
  ASSERT_EQ(sent.size(), 5u);
  for (const auto& r : sent) EXPECT_EQ(r.at("path"), "/v1/chat/completions");
  // A prefix before /v1 (a proxy) is kept; a URL that is not http(s) is refused when made.
  FakeServer proxied({"--path", "/openai/v1/chat/completions"});
  auto s = make(reg, params("http://127.0.0.1:" + std::to_string(proxied.port()) + "/openai/v1"));
  EXPECT_TRUE(s->score(f.input("ok")).is_ok());
  for (const char* bad : {"ftp://127.0.0.1:21", "127.0.0.1:8000", "http://"}) {
    try {
      make(reg, params(bad));
      ADD_FAILURE() << bad << " was accepted";
    } catch (const std::exception& e) {
      EXPECT_NE(std::string(e.what()).find("is not http://host[:port][/path]"), std::string::npos) << e.what();
    }
  }
}

TEST(OpenAiVlmScorer, HttpsVerifiesTheServersCertificate) {
  const std::string dir = ::testing::TempDir() + "openai_tls";
  std::filesystem::create_directories(dir);
  const std::string cert = dir + "/cert.pem", key = dir + "/key.pem";
  const std::string cmd = "openssl req -x509 -newkey rsa:2048 -nodes -days 2 -subj /CN=127.0.0.1 "
                          "-addext subjectAltName=IP:127.0.0.1 -keyout " + key + " -out " + cert + " > /dev/null 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  FakeServer server({"--tls", cert, key});
  ASSERT_GT(server.port(), 0);
  PluginRegistry reg({DR_PLUGIN_DIR});
  const std::string url = "https://127.0.0.1:" + std::to_string(server.port()) + "/v1";
  Frames f;
  Params trusted = params(url);
  trusted.set("ca_file", cert);
  auto ok = make(reg, trusted)->score(f.input("ok"));
  ASSERT_TRUE(ok.is_ok()) << ok.message();
  EXPECT_DOUBLE_EQ(*ok, 0.374);
  // A certificate no trusted authority signed is an error for the frame, not an answer.
  Params untrusted = params(url, 1.0);
  untrusted.set("retries", std::int64_t{0});
  auto refused = make(reg, untrusted)->score(f.input("ok"));
  ASSERT_FALSE(refused.is_ok());
  EXPECT_NE(refused.message().find("no answer from https://127.0.0.1"), std::string::npos) << refused.message();
  untrusted.set("verify_tls", false);
  EXPECT_TRUE(make(reg, untrusted)->score(f.input("ok")).is_ok());
}

TEST(OpenAiVlmScorer, TheContractGovernsWhatIsSentAndContradictionsAreRefused) {
  const std::string log = ::testing::TempDir() + "openai_contract.jsonl";
  std::filesystem::remove(log);
  FakeServer server({"--log", log});
  ASSERT_GT(server.port(), 0);
  PluginRegistry reg({DR_PLUGIN_DIR});
  VlmContract c;
  c.system_prompt = "You are a robot manipulation evaluator. Answer with the reward.";
  c.history = 1;
  c.history_stride = 0.4;
  c.camera = "wrist";
  c.image_width = c.image_height = 8;
  const std::string path = ::testing::TempDir() + "model.contract.json";
  std::ofstream(path) << c.to_json().dump(2);
  Params p = params("http://127.0.0.1:" + std::to_string(server.port()));
  p.set("contract", path);
  auto s = make(reg, p);
  EXPECT_EQ(s->history_length(), 1);
  EXPECT_DOUBLE_EQ(s->history_stride(), 0.4);
  EXPECT_EQ(s->cameras(), std::vector<std::string>{"wrist"});
  EXPECT_EQ(s->preferred_image_size(), 8);
  Frames f;
  ScoreInput in = f.input("put the can in the box.");
  in.history.resize(1);
  ASSERT_TRUE(s->score(in).is_ok());
  const auto sent = requests(log);
  ASSERT_EQ(sent.size(), 1u);
  const auto& messages = sent[0].at("body").at("messages");
  EXPECT_EQ(messages[0].at("content"), c.system_prompt);
  const auto& parts = messages[1].at("content");
  ASSERT_EQ(parts.size(), 3u);  // one history image, the current one, the text
  EXPECT_EQ(parts[2].at("text"), "Task: put the can in the box. Output the reward of the last frame.");
  EXPECT_EQ(parts[0].at("image_url").at("url").get<std::string>().rfind("data:image/jpeg;base64,", 0), 0u);
  // Settings changed from their defaults that contradict the contract: refused, naming each.
  p.set("history", std::int64_t{3});
  p.set("image_encoding", std::string("png"));
  try {
    make(reg, p);
    ADD_FAILURE() << "a contradicting history was accepted";
  } catch (const std::exception& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("contradict the model's contract '" + path + "'"), std::string::npos) << m;
    EXPECT_NE(m.find("history 3 (contract: 1)"), std::string::npos) << m;
    EXPECT_NE(m.find("image encoding png (contract: jpeg)"), std::string::npos) << m;
  }
  // A file that is not a contract is named.
  std::ofstream(path) << "{\"format\": \"something else\"}";
  p.set("history", std::int64_t{2});
  p.set("image_encoding", std::string("jpeg"));
  try {
    make(reg, p);
    ADD_FAILURE() << "a file that is no contract was accepted";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find(path + ": format 'something else' is not densereward.vlm_reward_contract/1"),
              std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace densereward
