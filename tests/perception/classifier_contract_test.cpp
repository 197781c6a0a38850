// The contract every classifier network passes, DiG-Net and each baseline alike: the shapes of
// its outputs, a training step that lowers the loss on the batch it saw, gradients reaching every
// parameter, deterministic inference, and a model file that reproduces its outputs exactly.

#include <gtest/gtest.h>

#include <algorithm>
#include <map>

#include "digfleet/perception/gesture_model.hpp"
#include "model/baselines.hpp"
#include "model/model_impl.hpp"
#include "model/pose_head.hpp"
#include "model/rstdal.hpp"
#include "random_clip.hpp"
#include "test_support.hpp"
#include "tiny_model.hpp"

namespace digfleet::perception {
namespace {

using testing_support::random_clip;
using testing_support::TempDir;

// An architecture name, "dignet-deep" / "dignet-strided": DiG-Net with that stem, motion RGB
// and a flow gain, or "dignet-pose-stream": DiG-Net with its pose stream.
ModelConfig tiny_config(const std::string& variant) {
  if (variant == "dignet-pose-stream") {
    ModelConfig c = testing_support::tiny_model_config("dignet");
    c.pose_stream = true;
    return c;
  }
  if (variant != "dignet-deep" && variant != "dignet-strided")
    return testing_support::tiny_model_config(variant);
  ModelConfig c = testing_support::tiny_model_config("dignet");
  c.stem = variant.substr(std::string("dignet-").size());
  c.motion_rgb = true;
  c.flow_gain = 4.0;
  return c;
}

std::vector<const char*> variants() {
  std::vector<const char*> names(kArchitectures.begin(), kArchitectures.end());
  names.push_back("dignet-deep");
  names.push_back("dignet-strided");
  names.push_back("dignet-pose-stream");
  return names;
}

class ClassifierContract : public ::testing::TestWithParam<const char*> {
 protected:
  ModelConfig config() const { return tiny_config(GetParam()); }
};

TEST_P(ClassifierContract, OutputsUnitEmbeddingsAndOneCosinePerClass) {
  auto model = GestureModel::create(config(), 3);
  ASSERT_TRUE(model.ok()) << model.error().message;
  torch::manual_seed(3);
  const auto out = model->impl().net->forward(torch::randn({3, 4, 6, 32, 32}));
  ASSERT_EQ(out.cosine.sizes(), (std::vector<int64_t>{3, kClassCount}));
  ASSERT_EQ(out.embedding.sizes(), (std::vector<int64_t>{3, 16}));
  EXPECT_NEAR(out.embedding.norm(2, 1).min().item<double>(), 1.0, 1e-5);
  EXPECT_NEAR(out.embedding.norm(2, 1).max().item<double>(), 1.0, 1e-5);
  EXPECT_LE(out.cosine.abs().max().item<double>(), 1.0 + 1e-5);
}

TEST_P(ClassifierContract, ATrainingStepReachesEveryParameterAndLowersTheLoss) {
  auto model = GestureModel::create(config(), 4);
  ASSERT_TRUE(model.ok()) << model.error().message;
  auto& net = model->impl().net;
  net->train();
  torch::manual_seed(4);
  const auto clips = torch::randn({4, 4, 6, 32, 32});
  const auto labels = torch::tensor({0, 3, 7, 12}, torch::kLong);
  const auto distance = torch::tensor({5.0F, 12.0F, 20.0F, 28.0F});
  const auto flow = torch::tensor({1.0F, 0.5F, 0.3F, 0.2F});
  model::RstdalLoss loss_fn(MarginParameters{}, 16.0, false);
  torch::optim::AdamW optimizer(net->parameters(),
                                torch::optim::AdamWOptions(3e-3).weight_decay(0.0));
  std::map<std::string, torch::Tensor> initial;
  for (const auto& p : net->named_parameters()) initial[p.key()] = p.value().detach().clone();
  std::vector<double> losses;
  for (int step = 0; step < 5; ++step) {
    optimizer.zero_grad();
    const auto out = net->forward(clips);
    auto loss = loss_fn->forward(out.cosine, labels, distance, flow);
    // A pose stream's head learns from pose supervision (the stream's gradient stops at it).
    if (out.keypoints.defined())
      loss = loss + model::pose_loss(out.keypoints, torch::full_like(out.keypoints, 0.5));
    loss.backward();
    if (step == 0) {
      for (const auto& p : net->named_parameters()) {
        ASSERT_TRUE(p.value().grad().defined()) << GetParam() << ": " << p.key();
      }
    }
    optimizer.step();
    losses.push_back(loss.item<double>());
  }
  EXPECT_LT(losses.back(), losses.front()) << GetParam();
  // Every parameter moved (a zero-initialized layer passes no gradient to the one before it on
  // the first step, but does after it has moved).
  for (const auto& p : net->named_parameters()) {
    EXPECT_FALSE(torch::equal(p.value(), initial[p.key()])) << GetParam() << ": " << p.key();
  }
}

TEST_P(ClassifierContract, InferenceIsDeterministicAndSeeded) {
  auto a = GestureModel::create(config(), 11);
  auto b = GestureModel::create(config(), 11);
  ASSERT_TRUE(a.ok() && b.ok());
  const ClipTensor clip = random_clip(config(), 12);
  const auto first = a->predict(clip);
  const auto again = a->predict(clip);
  const auto twin = b->predict(clip);
  ASSERT_TRUE(first.ok() && again.ok() && twin.ok());
  for (int c = 0; c < kClassCount; ++c) {
    EXPECT_EQ(again->probabilities[c], first->probabilities[c]);
    EXPECT_EQ(twin->probabilities[c], first->probabilities[c]);
  }
}

TEST_P(ClassifierContract, SaveAndLoadReproducesOutputsExactly) {
  TempDir dir;
  auto model = GestureModel::create(config(), 9);
  ASSERT_TRUE(model.ok());
  const ClipTensor clip = random_clip(config(), 9);
  const auto before = model->predict(clip);
  ASSERT_TRUE(before.ok());
  ASSERT_TRUE(model->save(dir.path() / "m.pt").ok());
  auto loaded = GestureModel::load(dir.path() / "m.pt");
  ASSERT_TRUE(loaded.ok()) << loaded.error().message;
  EXPECT_EQ(loaded->config().architecture, config().architecture);
  EXPECT_EQ(loaded->config().stem, config().stem);
  EXPECT_EQ(loaded->config().motion_rgb, config().motion_rgb);
  EXPECT_EQ(loaded->config().flow_gain, config().flow_gain);
  const auto after = loaded->predict(clip);
  ASSERT_TRUE(after.ok());
  for (int c = 0; c < kClassCount; ++c)
    EXPECT_EQ(after->probabilities[c], before->probabilities[c]);
  EXPECT_EQ(loaded->parameter_count(), model->parameter_count());
}

TEST_P(ClassifierContract, WithoutFlowTheFlowChannelsDoNotMatter) {
  ModelConfig c = config();
  c.use_flow = false;
  auto model = GestureModel::create(c, 6);
  ASSERT_TRUE(model.ok()) << model.error().message;
  torch::NoGradGuard no_grad;
  auto& net = model->impl().net;
  torch::manual_seed(6);
  const auto clips = torch::randn({2, 4, 6, 32, 32});
  auto other_flow = clips.clone();
  other_flow.narrow(2, 3, 2).normal_();
  EXPECT_TRUE(torch::equal(net->forward(other_flow).cosine, net->forward(clips).cosine));
  auto other_rgb = clips.clone();
  other_rgb.narrow(2, 0, 1).normal_();
  EXPECT_FALSE(torch::equal(net->forward(other_rgb).cosine, net->forward(clips).cosine));
}

TEST_P(ClassifierContract, WithMotionRgbWhatStaysStillDoesNotMatter) {
  ModelConfig c = config();
  c.motion_rgb = true;
  auto model = GestureModel::create(c, 8);
  ASSERT_TRUE(model.ok()) << model.error().message;
  torch::NoGradGuard no_grad;
  auto& net = model->impl().net;
  torch::manual_seed(8);
  const auto clips = torch::randn({2, 4, 6, 32, 32});
  // The same still image added to every frame: a different background or clothing.
  auto repainted = clips.clone();
  repainted.narrow(2, 0, 3).add_(torch::randn({2, 1, 3, 32, 32}));
  EXPECT_TRUE(
      torch::allclose(net->forward(repainted).cosine, net->forward(clips).cosine, 1e-5, 1e-5));
  auto moved = clips.clone();
  moved.select(1, 0).narrow(1, 0, 3).add_(1.0F);  // one frame changes
  EXPECT_FALSE(torch::allclose(net->forward(moved).cosine, net->forward(clips).cosine, 1e-5, 1e-5));
}

TEST_P(ClassifierContract, TakesASingleFrameWindow) {
  ModelConfig c = config();
  c.frames = 1;
  auto model = GestureModel::create(c, 7);
  ASSERT_TRUE(model.ok()) << model.error().message;
  const auto prediction = model->predict(random_clip(c, 7));
  ASSERT_TRUE(prediction.ok()) << prediction.error().message;
  double total = 0;
  for (const double p : prediction->probabilities) total += p;
  EXPECT_NEAR(total, 1.0, 1e-5);
}

INSTANTIATE_TEST_SUITE_P(Architectures, ClassifierContract, ::testing::ValuesIn(variants()),
                         [](const auto& info) {
                           std::string name = info.param;
                           std::replace(name.begin(), name.end(), '-', '_');
                           return name;
                         });

TEST(Architecture, AnUnknownNameIsRejectedWithTheList) {
  ModelConfig c = tiny_config("c3d");
  const auto model = GestureModel::create(c, 1);
  ASSERT_FALSE(model.ok());
  EXPECT_EQ(model.error().message,
            "model configuration: model.architecture 'c3d' is not one of dignet, i3d, x3d, "
            "timesformer, frame-cnn, pose-route");
}

TEST(Architecture, FilesWithoutTheKeyAreDigNet) {
  const auto c = model_config_from_json(R"({"frames": 4, "size": 32, "laplacian_dims": 4})", "old");
  ASSERT_TRUE(c.ok()) << c.error().message;
  EXPECT_EQ(c->architecture, "dignet");
}

TEST(FrameCnn, SeesOnlyTheMiddleFrame) {
  auto model = GestureModel::create(tiny_config("frame-cnn"), 2);
  ASSERT_TRUE(model.ok());
  torch::NoGradGuard no_grad;
  auto& net = model->impl().net;
  torch::manual_seed(2);
  auto clips = torch::randn({1, 4, 6, 32, 32});
  const auto base = net->forward(clips).cosine;
  auto changed = clips.clone();
  changed.select(1, 0).fill_(5.0F);
  changed.select(1, 3).fill_(-5.0F);
  EXPECT_TRUE(torch::equal(net->forward(changed).cosine, base));
  changed.select(1, 2).fill_(1.0F);
  EXPECT_FALSE(torch::equal(net->forward(changed).cosine, base));
}

TEST(ChannelsFirstPooled, AveragesPixelsAndScalesFlowWithThem) {
  auto clip = torch::zeros({1, 1, 6, 4, 4});
  clip.narrow(2, 0, 1).fill_(2.0F);  // R
  clip.narrow(2, 3, 1).fill_(1.0F);  // u = 1 crop pixel per frame
  clip.narrow(2, 5, 1).fill_(0.5F);  // depth
  const auto x = model::channels_first_pooled(clip, 2);
  ASSERT_EQ(x.sizes(), (std::vector<int64_t>{1, 6, 1, 2, 2}));
  EXPECT_EQ(x[0][0][0][1][1].item<float>(), 2.0F);
  EXPECT_EQ(x[0][3][0][1][1].item<float>(), 0.5F);
  EXPECT_EQ(x[0][5][0][1][1].item<float>(), 0.5F);
}

TEST(WithMotionRgb, SubtractsEachPixelsMeanOverTheFramesFromRgbOnly) {
  auto x = torch::zeros({1, 6, 2, 1, 1});  // channels first: (B, 6, T, H, W)
  x[0][0][0][0][0] = 1.0F;                 // R: 1 then 3
  x[0][0][1][0][0] = 3.0F;
  x[0][2][0][0][0] = 5.0F;  // B: 5 in both frames
  x[0][2][1][0][0] = 5.0F;
  x.narrow(1, 3, 3).fill_(0.25F);  // flow u, v and depth
  const auto y = model::with_motion_rgb(x);
  EXPECT_EQ(y[0][0][0][0][0].item<float>(), -1.0F);
  EXPECT_EQ(y[0][0][1][0][0].item<float>(), 1.0F);
  EXPECT_EQ(y[0][2][0][0][0].item<float>(), 0.0F);
  EXPECT_TRUE(torch::equal(y.narrow(1, 3, 3), x.narrow(1, 3, 3)));
}

TEST(WithFlowGain, MultipliesTheFlowChannelsOnly) {
  auto x = torch::ones({1, 6, 1, 2, 2});
  const auto y = model::with_flow_gain(x, 4.0);
  EXPECT_TRUE(torch::equal(y.narrow(1, 3, 2), torch::full({1, 2, 1, 2, 2}, 4.0F)));
  EXPECT_TRUE(torch::equal(y.narrow(1, 0, 3), x.narrow(1, 0, 3)));
  EXPECT_TRUE(torch::equal(y.narrow(1, 5, 1), x.narrow(1, 5, 1)));
}

TEST(CosineOutput, ScalesBothToUnitRowsAndGivesTheirCosines) {
  const auto embedding = torch::tensor({{3.0F, 4.0F}, {0.0F, 0.0F}});
  const auto prototypes = torch::tensor({{2.0F, 0.0F}, {0.0F, -5.0F}});
  const auto out = model::cosine_output(embedding, prototypes);
  EXPECT_TRUE(torch::equal(out.embedding, torch::tensor({{0.6F, 0.8F}, {0.0F, 0.0F}})));
  EXPECT_TRUE(torch::equal(out.cosine, torch::tensor({{0.6F, -0.8F}, {0.0F, 0.0F}})));
}

TEST(ModelConfigStem, AnUnknownStemIsRejected) {
  const auto c = model_config_from_json(R"({"stem": "resnet"})", "m.json");
  ASSERT_FALSE(c.ok());
  EXPECT_EQ(c.error().message, "m.json: model.stem 'resnet' is not one of basic, deep, strided");
}

TEST(ModelConfigStem, FilesWithoutTheNewKeysKeepTheFirstModelsInput) {
  const auto c = model_config_from_json(R"({"frames": 4, "size": 32, "laplacian_dims": 4})", "old");
  ASSERT_TRUE(c.ok()) << c.error().message;
  EXPECT_EQ(c->stem, "basic");
  EXPECT_FALSE(c->motion_rgb);
  EXPECT_EQ(c->flow_gain, 1.0);
}

TEST(ModelConfigSelectionTimeWeight, IsWrittenOnlyWhenNotTheDefaultAndReadBack) {
  ModelConfig c;
  EXPECT_EQ(model_config_to_json(c).find("selection_time_weight"), std::string::npos);
  c.selection_time_weight = 16.0;
  const std::string text = model_config_to_json(c);
  EXPECT_NE(text.find("\"selection_time_weight\":16.0"), std::string::npos) << text;
  const auto back = model_config_from_json(text, "m.json");
  ASSERT_TRUE(back.ok()) << back.error().message;
  EXPECT_EQ(back->selection_time_weight, 16.0);
  const auto old =
      model_config_from_json(R"({"frames": 4, "size": 32, "laplacian_dims": 4})", "old");
  ASSERT_TRUE(old.ok()) << old.error().message;
  EXPECT_EQ(old->selection_time_weight, 1.0);
  const auto bad = model_config_from_json(R"({"selection_time_weight": -1})", "m.json");
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.error().message, "m.json: model.selection_time_weight must be in [0, 100]");
}

TEST(ModelConfigFlowPreset, IsWrittenOnlyWhenNotMediumAndReadBack) {
  ModelConfig c;
  EXPECT_EQ(model_config_to_json(c).find("flow_preset"), std::string::npos);
  c.flow_preset = FlowPreset::kUltrafast;
  const std::string text = model_config_to_json(c);
  EXPECT_NE(text.find(R"("flow_preset":"ultrafast")"), std::string::npos) << text;
  const auto back = model_config_from_json(text, "m.json");
  ASSERT_TRUE(back.ok()) << back.error().message;
  EXPECT_EQ(back->flow_preset, FlowPreset::kUltrafast);
  const auto bad = model_config_from_json(R"({"flow_preset": "slow"})", "m.json");
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.error().message,
            "m.json: model.flow_preset 'slow' is not one of ultrafast, fast, medium");
}

TEST(ModelConfigDadaRayStep, IsWrittenOnlyWhenNotTheDefaultReadBackAndBounded) {
  ModelConfig c;
  EXPECT_EQ(model_config_to_json(c).find("dada_ray_step"), std::string::npos);
  c.dada_ray_step = 0.125;
  const std::string text = model_config_to_json(c);
  EXPECT_NE(text.find("\"dada_ray_step\":0.125"), std::string::npos) << text;
  const auto back = model_config_from_json(text, "m.json");
  ASSERT_TRUE(back.ok()) << back.error().message;
  EXPECT_EQ(back->dada_ray_step, 0.125);
  const auto bad = model_config_from_json(R"({"dada_ray_step": 0})", "m.json");
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.error().message, "m.json: model.dada_ray_step must be in (0, 10]");
}

TEST(ModelConfigFlowGain, MustBePositive) {
  const auto c = model_config_from_json(R"({"flow_gain": 0})", "m.json");
  ASSERT_FALSE(c.ok());
  EXPECT_EQ(c.error().message, "m.json: model.flow_gain must be in (0, 100]");
}

}  // namespace
}  // namespace digfleet::perception
