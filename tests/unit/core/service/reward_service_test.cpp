// The reward service (core/service/reward_service.h): its request parser and the HTTP server in
// this process, with a shipped scorer, answering a real client on loopback.
#include "core/service/reward_service.h"

#include <gtest/gtest.h>
#include <httplib.h>

#include <thread>

#include "unit/support/plugin_test_util.h"

namespace densereward {
namespace {

// The service picks by the request's times the same way (and without times takes the frames sent).
TEST(HistoryByTime, TheServiceUsesTheRequestTimes) {
  // Five 1x1 PNGs of different grey levels, so the picked frames can be told apart.
  const std::vector<std::string> png = {
      "iVBORw0KGgoAAAANSUhEUgAAAAEAAAABCAAAAAA6fptVAAAACklEQVR4nGNgAAAAAgABSK+kcQAAAABJRU5ErkJggg==",
      "iVBORw0KGgoAAAANSUhEUgAAAAEAAAABCAAAAAA6fptVAAAACklEQVR4nGMwAgAANAAzzoMkbwAAAABJRU5ErkJggg==",
      "iVBORw0KGgoAAAANSUhEUgAAAAEAAAABCAAAAAA6fptVAAAACklEQVR4nGNIAQAAZgBleqDGkgAAAABJRU5ErkJggg==",
      "iVBORw0KGgoAAAANSUhEUgAAAAEAAAABCAAAAAA6fptVAAAACklEQVR4nGOYBgAAmACXII84hQAAAABJRU5ErkJggg==",
      "iVBORw0KGgoAAAANSUhEUgAAAAEAAAABCAAAAAA6fptVAAAACklEQVR4nGM4AQAAygDJmcpdfgAAAABJRU5ErkJggg=="};
  std::string frames;
  for (const std::string& p : png) frames += (frames.empty() ? "\"" : ",\"") + p + "\"";
  const std::string body = R"({"instruction": "x", "frames": [)" + frames + R"(], "times": [0, 0.1, 0.15, 0.31, 0.4]})";
  const auto items = parse_score_request(body, false, RequestShape{2, 0.2, {}}, ServiceOptions{});
  ASSERT_EQ(items.size(), 1u);
  const ScoreInput& in = items[0].input;
  ASSERT_EQ(in.history.size(), 2u);
  // t = 0.4: 0.0 is frame 0; 0.2 is closest to 0.15 (frame 2).
  EXPECT_EQ(in.history[0].data, items[0].frames[0].pixels.data());
  EXPECT_EQ(in.history[1].data, items[0].frames[2].pixels.data());
  EXPECT_EQ(in.current.data, items[0].frames[4].pixels.data());
  const auto plain = parse_score_request(R"({"instruction": "x", "frames": [)" + frames + "]}", false,
                                         RequestShape{2, 0.2, {}}, ServiceOptions{});
  EXPECT_EQ(plain[0].input.history[0].data, plain[0].frames[2].pixels.data()) << "without times: the frames sent";
  EXPECT_THROW(parse_score_request(R"({"instruction": "x", "frames": [)" + frames + R"(], "times": [0, 1]})", false,
                                   RequestShape{2, 0.2, {}}, ServiceOptions{}),
               BadScoreRequest);
}

// The server: health and describe; a score in [0, 1]; a bad body is a 400 with its reason and the
// server goes on; a token is required once set; a body over the limit is a 413.
TEST(RewardService, AnswersScoresRefusesBadRequestsAndKeepsServing) {
  auto scorer = testing::make_plugin<Scorer>("time_linear");
  ServiceOptions o;
  o.port = 0;
  o.token = "secret";
  o.max_body_bytes = 4096;
  RewardService service(*scorer, "time_linear", o);
  const int port = service.bind();
  std::thread serving([&] { service.listen(); });
  httplib::Client client("127.0.0.1", port);
  const httplib::Headers auth{{"Authorization", "Bearer secret"}};
  const auto unauthorised = client.Get("/health");
  ASSERT_TRUE(unauthorised);
  EXPECT_EQ(unauthorised->status, 401);
  const auto health = client.Get("/health", auth);
  ASSERT_TRUE(health);
  EXPECT_EQ(health->status, 200);
  EXPECT_NE(health->body.find("time_linear"), std::string::npos) << health->body;
  // A 1x1 grey PNG: time_linear reads none of it, and the service still checks it.
  const std::string png = "iVBORw0KGgoAAAANSUhEUgAAAAEAAAABCAAAAAA6fptVAAAACklEQVR4nGNgAAAAAgABSK+kcQAAAABJRU5ErkJggg==";
  const auto score = client.Post(
      "/score", auth, R"({"instruction": "x", "frames": [")" + png + R"("], "frame_index": 1, "episode_length": 5})",
      "application/json");
  ASSERT_TRUE(score);
  EXPECT_EQ(score->status, 200) << score->body;
  EXPECT_NE(score->body.find("0.25"), std::string::npos) << score->body;
  const auto bad = client.Post("/score", auth, "{not json", "application/json");
  ASSERT_TRUE(bad);
  EXPECT_EQ(bad->status, 400);
  EXPECT_NE(bad->body.find("\"error\""), std::string::npos) << bad->body;
  const auto big = client.Post("/score", auth, std::string(8192, ' '), "application/json");
  ASSERT_TRUE(big);
  EXPECT_EQ(big->status, 413);
  const auto again = client.Get("/health", auth);
  ASSERT_TRUE(again);
  EXPECT_EQ(again->status, 200) << "the server keeps serving after bad requests";
  service.stop();
  serving.join();
}

}  // namespace
}  // namespace densereward
