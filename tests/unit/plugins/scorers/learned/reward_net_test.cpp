// The learned plugin's network and model files, linked directly: exact save/load, refusals of
// files whose parameters do not fit their metadata, and an ONNX export that passes ONNX's checker.
#include "reward_net.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <map>

namespace densereward::learned {
namespace {

namespace fs = std::filesystem;

std::string path(const std::string& name) { return ::testing::TempDir() + "reward_net_" + name; }

std::string load_error(const std::string& file) {
  try {
    load_model(file);
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

InputSpec small_spec(std::vector<std::string> cameras) {
  InputSpec spec;
  spec.history = 1;
  spec.stride = 0.35;
  spec.size = 32;
  spec.text_dim = 16;
  spec.cameras = std::move(cameras);
  return spec;
}

TEST(RewardNet, SaveLoadRoundTripIsExactForBothArchitectures) {
  for (const auto& [arch, cameras] : {std::pair<std::string, std::vector<std::string>>{"v1", {}},
                                      {"v2", {"exterior", "wrist"}}}) {
    torch::manual_seed(5);
    const InputSpec spec = small_spec(cameras);
    RewardNet net(spec, arch);
    net->eval();
    save_model(path(arch + ".pt"), net);
    RewardNet back = load_model(path(arch + ".pt"));
    EXPECT_EQ(back->arch, arch);
    EXPECT_EQ(back->spec.history, 1);
    EXPECT_EQ(back->spec.stride, 0.35);
    EXPECT_EQ(back->spec.size, 32);
    EXPECT_EQ(back->spec.text_dim, 16);
    EXPECT_EQ(back->spec.cameras, cameras);
    torch::NoGradGuard no_grad;
    const torch::Tensor frames = torch::rand({5, spec.channels(), 32, 32}) - 0.5;
    const torch::Tensor text = torch::rand({5, 16});
    const torch::Tensor a = net->forward(frames, text), b = back->forward(frames, text);
    EXPECT_TRUE(torch::equal(a, b)) << arch;
    EXPECT_GE(a.min().item<float>(), 0.0f);
    EXPECT_LE(a.max().item<float>(), 1.0f);
  }
}

// Files of the first release: format 1, no architecture entry, the stride in 20 Hz frames.
TEST(RewardNet, FirstReleaseFilesReadAsV1WithTheirStrideInSeconds) {
  RewardNet net(InputSpec{}, "v1");
  torch::serialize::OutputArchive archive;
  archive.write(kFormatKey, c10::IValue(std::string(kFormatV1)));
  for (const auto& [k, v] : std::map<std::string, std::string>{{"densereward.history", "2"}, {"densereward.stride", "4"},
                                                               {"densereward.size", "64"}, {"densereward.text_dim", "64"}})
    archive.write(k, c10::IValue(v));
  net->save(archive);
  archive.save_to(path("release1.pt"));
  RewardNet back = load_model(path("release1.pt"));
  EXPECT_EQ(back->arch, "v1");
  EXPECT_NEAR(back->spec.stride, 0.2, 1e-12);
  EXPECT_TRUE(back->spec.cameras.empty());
}

TEST(RewardNet, ParametersThatDoNotFitTheMetadataAreRefused) {
  InputSpec two;
  RewardNet net(two, "v1");
  // Metadata claiming three history frames over the parameters of a two-frame network.
  torch::serialize::OutputArchive archive;
  InputSpec three = two;
  three.history = 3;
  archive.write(kFormatKey, c10::IValue(std::string(kFormat)));
  archive.write(kArchKey, c10::IValue(std::string("v1")));
  for (const auto& [k, v] : reward_inputs::to_metadata(three)) archive.write(k, c10::IValue(v));
  net->save(archive);
  archive.save_to(path("mismatch.pt"));
  const std::string e = load_error(path("mismatch.pt"));
  EXPECT_NE(e.find("parameter 'c1.weight' has shape [16, 9, 5, 5]"), std::string::npos) << e;
  EXPECT_NE(e.find("needs [16, 12, 5, 5]"), std::string::npos) << e;
}

TEST(RewardNet, ArchivesOfOtherProgramsAreRefused) {
  torch::serialize::OutputArchive archive;
  archive.write("weight", torch::ones({3}));
  archive.save_to(path("foreign.pt"));
  std::string e = load_error(path("foreign.pt"));
  EXPECT_NE(e.find("not a DenseReward reward model"), std::string::npos) << e;
  // Metadata present but broken.
  torch::serialize::OutputArchive bad;
  bad.write(kFormatKey, c10::IValue(std::string(kFormat)));
  auto meta = reward_inputs::to_metadata(InputSpec{});
  meta["densereward.size"] = "sixty-four";
  for (const auto& [k, v] : meta) bad.write(k, c10::IValue(v));
  bad.save_to(path("badmeta.pt"));
  e = load_error(path("badmeta.pt"));
  EXPECT_NE(e.find("metadata 'densereward.size' is 'sixty-four'"), std::string::npos) << e;
}

TEST(RewardNet, InputSizeMustBeAMultipleOfSixteen) {
  InputSpec spec;
  spec.size = 40;
  EXPECT_THROW(RewardNet(spec, "v2"), std::runtime_error);
  EXPECT_THROW(RewardNet(InputSpec{}, "v3"), std::runtime_error);
}

TEST(RewardNet, OnnxExportPassesTheChecker) {
  RewardNet v1(InputSpec{}, "v1");
  EXPECT_NO_THROW(export_onnx(v1, path("net.onnx")));
  EXPECT_GT(fs::file_size(path("net.onnx")), 100000u);
  EXPECT_FALSE(fs::exists(path("net.onnx") + ".tmp"));
  InputSpec two = small_spec({"exterior", "wrist"});
  RewardNet v2(two, "v2");
  EXPECT_NO_THROW(export_onnx(v2, path("net_v2.onnx")));
}

}  // namespace
}  // namespace densereward::learned

namespace densereward::learned {
namespace {

// The ranking loss on a toy group: its value at the two extremes, which pairs count, and which way
// its gradient pushes.
TEST(RankLoss, PenalisesPairsOutOfTheirLabelsOrderAndIgnoresNearTies) {
  const torch::Tensor labels = torch::tensor({0.9f, 0.5f, 0.1f}).view({1, 3});
  const double tau = 0.01;
  // In order with margins of 40 temperatures: nearly nothing to learn.
  EXPECT_LT(pairwise_rank_loss(torch::tensor({0.9f, 0.5f, 0.1f}).view({1, 3}), labels, 0.002, tau).item<double>(), 1e-6);
  // Reversed: each pair costs about its score gap; weighted by the label gaps (0.4, 0.8, 0.4) that
  // is (0.4 * 0.4 + 0.8 * 0.8 + 0.4 * 0.4) / 1.6 = 0.6.
  EXPECT_NEAR(pairwise_rank_loss(torch::tensor({0.1f, 0.5f, 0.9f}).view({1, 3}), labels, 0.002, tau).item<double>(), 0.6,
              1e-4);
  // Labels closer than the gap give no pair: zero loss and zero gradient.
  torch::Tensor s = torch::tensor({0.2f, 0.8f}).view({1, 2}).requires_grad_(true);
  torch::Tensor loss = pairwise_rank_loss(s, torch::tensor({0.501f, 0.5f}).view({1, 2}), 0.002, tau);
  loss.backward();
  EXPECT_EQ(loss.item<double>(), 0.0);
  EXPECT_EQ(s.grad().abs().sum().item<double>(), 0.0);
  // Tied scores: the gradient raises the better candidate and lowers the worse one.
  torch::Tensor t = torch::tensor({0.5f, 0.5f}).view({1, 2}).requires_grad_(true);
  pairwise_rank_loss(t, torch::tensor({0.6f, 0.4f}).view({1, 2}), 0.002, tau).backward();
  EXPECT_LT(t.grad()[0][0].item<double>(), 0.0);
  EXPECT_GT(t.grad()[0][1].item<double>(), 0.0);
  // Groups are independent: a pair across two groups never counts.
  const torch::Tensor two = torch::tensor({0.9f, 0.1f, 0.9f, 0.1f}).view({2, 2});
  EXPECT_LT(pairwise_rank_loss(two, torch::tensor({0.9f, 0.1f, 0.9f, 0.1f}).view({2, 2}), 0.002, tau).item<double>(), 1e-6);
  const OrderAgreement a = order_agreement(torch::tensor({0.3f, 0.3f, 0.1f}).view({1, 3}), labels, 0.002);
  EXPECT_EQ(a.pairs, 3);
  EXPECT_DOUBLE_EQ(a.agree, 2.5);  // (0, 2) and (1, 2) in order, (0, 1) tied
}

// Candidates labelled 0 (beyond the reach's start distance) tie; with a slope the ranking loss
// orders them by their distance, and leaves every other label as it is.
TEST(RankLoss, CandidatesTiedAtZeroAreOrderedByTheirDistanceWhenAsked) {
  const std::vector<float> labels{0.05f, 0.0f, 0.0f, 0.0f}, distances{0.30f, 0.50f, 0.55f, 0.60f};
  EXPECT_EQ(rank_keys(labels, distances, 0.0), labels);
  EXPECT_EQ(rank_keys(labels, {}, 0.4), labels);
  const std::vector<float> keys = rank_keys(labels, distances, 0.4);
  ASSERT_EQ(keys.size(), 4u);
  EXPECT_EQ(keys[0], 0.05f);
  EXPECT_EQ(keys[1], 0.0f);  // the closest of the tied ones
  EXPECT_NEAR(keys[2], -0.02f, 1e-6);
  EXPECT_NEAR(keys[3], -0.04f, 1e-6);
  // Scores that order the best one first and the tied ones backwards: by their labels nothing is
  // wrong; by the keys the three tied ones are out of order.
  const torch::Tensor scores = torch::tensor({0.9f, 0.1f, 0.2f, 0.3f}).view({1, 4});
  const double tau = 0.01;
  EXPECT_LT(pairwise_rank_loss(scores, torch::tensor(labels).view({1, 4}), 0.002, tau).item<double>(), 1e-6);
  EXPECT_GT(pairwise_rank_loss(scores, torch::tensor(keys).view({1, 4}), 0.002, tau).item<double>(), 0.01);
}

// A toy group: frames with a bright square whose column sets the label (further right, higher).
// The network, trained with the ranking loss alone, learns to order a group it was trained on and
// one it never saw (the square in other rows, on another background).
torch::Tensor square_frames(const std::vector<int>& columns, int row, float background, int S) {
  torch::Tensor f = torch::full({static_cast<long>(columns.size()), 3, S, S}, background);
  for (size_t i = 0; i < columns.size(); ++i)
    f[static_cast<long>(i)].slice(1, row, row + 3).slice(2, columns[i], columns[i] + 3).fill_(0.45f);
  return f;
}

TEST(RankLoss, TeachesANetworkToOrderAToyGroup) {
  torch::manual_seed(3);
  InputSpec spec;
  spec.history = 0;
  spec.size = 16;
  spec.text_dim = 8;
  spec.cameras = {"exterior"};
  RewardNet net(spec, "v2");
  torch::optim::Adam opt(net->parameters(), torch::optim::AdamOptions(3e-3));
  const std::vector<int> columns{0, 2, 4, 6, 8, 10, 12};
  std::vector<float> label_values;
  for (int c : columns) label_values.push_back(static_cast<float>(c) / 16.0f);
  const long K = static_cast<long>(columns.size());
  const torch::Tensor labels = torch::tensor(label_values).view({1, K});
  const torch::Tensor text = torch::zeros({K, 8});
  // The columns in a shuffled order, so that the batch position says nothing.
  const std::vector<int> shuffled{8, 0, 12, 4, 10, 2, 6};
  std::vector<float> shuffled_labels;
  for (int c : shuffled) shuffled_labels.push_back(static_cast<float>(c) / 16.0f);
  const torch::Tensor train_labels = torch::tensor(shuffled_labels).view({1, K});
  net->train();
  for (int step = 0; step < 150; ++step) {
    const int row = 1 + step % 3 * 4;  // rows 1, 5, 9
    opt.zero_grad();
    const torch::Tensor scores = net->forward(square_frames(shuffled, row, -0.3f, 16), text).view({1, K});
    pairwise_rank_loss(scores, train_labels, 0.002, 0.01).backward();
    opt.step();
  }
  net->eval();
  torch::NoGradGuard no_grad;
  const OrderAgreement seen =
      order_agreement(net->forward(square_frames(columns, 5, -0.3f, 16), text).view({1, K}), labels, 0.002);
  const OrderAgreement unseen =
      order_agreement(net->forward(square_frames(columns, 12, -0.25f, 16), text).view({1, K}), labels, 0.002);
  EXPECT_EQ(seen.pairs, K * (K - 1) / 2);
  EXPECT_GE(seen.agree / static_cast<double>(seen.pairs), 0.95);
  EXPECT_GE(unseen.agree / static_cast<double>(unseen.pairs), 0.8);
}

}  // namespace
}  // namespace densereward::learned
