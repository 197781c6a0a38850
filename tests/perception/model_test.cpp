// DiG-Net, RSTDAL, Lion, augmentation and training (internals reached through the private
// headers of digfleet_perception).

#include <gtest/gtest.h>

#include <fstream>
#include <iterator>
#include <limits>
#include <set>
#include <string>

#include "digfleet/core/pose_tracks.hpp"
#include "digfleet/perception/dataset_cache.hpp"
#include "digfleet/perception/gesture_model.hpp"
#include "digfleet/perception/training.hpp"
#include "model/augment.hpp"
#include "model/dignet.hpp"
#include "model/inference_conv.hpp"
#include "model/lion.hpp"
#include "model/model_impl.hpp"
#include "model/pose_head.hpp"
#include "model/rstdal.hpp"
#include "model/weight_average.hpp"
#include "random_clip.hpp"
#include "test_support.hpp"
#include "tiny_cached_dataset.hpp"
#include "tiny_model.hpp"

namespace digfleet::perception {
namespace {

using testing_support::random_clip;
using testing_support::random_clips;
using testing_support::TempDir;
using testing_support::write_tiny_cached_dataset;

ModelConfig tiny_config() {
  return testing_support::tiny_model_config();
}

TEST(RstdalMargin, MatchesEquationFiveOnHandComputedValues) {
  const MarginParameters p;  // the paper's mu 0.1, rho0 16, lambda 0.2, gammas 0.4, 0.5, 0.2
  EXPECT_NEAR(model::rstdal_margin(30.0, 2.0, p), 0.835294519847, 1e-10);
  EXPECT_NEAR(model::rstdal_margin(2.0, 0.0, p), 0.080200006461, 1e-10);
  EXPECT_NEAR(model::rstdal_margin(16.0, 1.0, p), 0.605495242187, 1e-10);
}

TEST(RstdalLoss, TensorMarginEqualsThePureFunction) {
  model::RstdalLoss loss(MarginParameters{}, 16.0, true);
  const auto m = loss->margin(torch::tensor({30.0F, 2.0F}), torch::tensor({2.0F, 0.0F}));
  EXPECT_NEAR(m[0].item<double>(), 0.835294519847, 1e-6);
  EXPECT_NEAR(m[1].item<double>(), 0.080200006461, 1e-6);
}

TEST(RstdalLoss, WithZeroMarginEqualsCosineSoftmaxCrossEntropy) {
  torch::manual_seed(3);
  const auto cosine = torch::rand({5, 13}) * 2 - 1;
  const auto labels = torch::tensor({0, 3, 4, 12, 7}, torch::kLong);
  model::RstdalLoss loss(MarginParameters{}, 16.0, false);
  const auto with_zero =
      loss->forward(cosine, labels, torch::full({5}, 20.0F), torch::ones({5}), 0.0);
  EXPECT_NEAR(with_zero.item<double>(),
              model::cosine_cross_entropy(cosine, labels, 16.0).item<double>(), 1e-6);
}

TEST(RstdalLoss, MatchesEquationSixComputedByHand) {
  const auto cosine = torch::tensor({{0.5F, 0.1F, -0.2F}});
  const auto labels = torch::tensor({0}, torch::kLong);
  model::RstdalLoss loss(MarginParameters{}, 10.0, false);
  const double m = model::rstdal_margin(30.0, 2.0, MarginParameters{});
  const double g = std::exp(10.0 * (0.5 - m));
  const double expected = -std::log(g / (g + std::exp(10.0 * 0.1) + std::exp(10.0 * -0.2)));
  const auto value = loss->forward(cosine, labels, torch::tensor({30.0F}), torch::tensor({2.0F}));
  EXPECT_NEAR(value.item<double>(), expected, 1e-5);
}

TEST(Lion, StepsBySignOfTheInterpolatedMomentum) {
  auto p = torch::tensor({1.0F, -2.0F}).set_requires_grad(true);
  model::Lion lion(std::vector<torch::Tensor>{p}, model::LionOptions(0.1).weight_decay(0.5));
  p.mutable_grad() = torch::tensor({0.5F, -0.25F});
  lion.step();
  // Weight decay first: p * (1 - 0.1 * 0.5); then p -= 0.1 sign(0.1 * g) (momentum starts at 0).
  EXPECT_NEAR(p[0].item<double>(), 1.0 * 0.95 - 0.1, 1e-6);
  EXPECT_NEAR(p[1].item<double>(), -2.0 * 0.95 + 0.1, 1e-6);
  // Second step with the gradient reversed: c = 0.9 m + 0.1 g, m = 0.01 * (0.5, -0.25).
  p.mutable_grad() = torch::tensor({-0.01F, 0.001F});
  lion.step();
  // c0 = 0.9 * 0.005 + 0.1 * -0.01 = 0.0035 > 0: still steps down.
  EXPECT_NEAR(p[0].item<double>(), (0.95 - 0.1) * 0.95 - 0.1, 1e-6);
}

TEST(DadaBlock, RaySamplingFollowsTheFlowScaledByInverseDepth) {
  model::DadaBlock block(4, 2);
  const auto features = torch::randn({1, 4, 2, 6, 6});
  const auto depth = torch::full({1, 1, 2, 6, 6}, 0.5F);  // z = 0.5: step 1 / 0.5 = 2 px per k
  auto flow = torch::zeros({1, 2, 2, 6, 6});
  flow.select(1, 1).fill_(3.0F);  // straight down
  const auto offsets = block->tap_offsets(features, depth, flow);
  ASSERT_EQ(offsets.sizes(), (std::vector<int64_t>{2, 5, 6, 6, 2}));
  for (int k = -2; k <= 2; ++k) {
    // The residual offset net starts at zero, so S_k = p + (k / z) f_hat exactly (eq. 1).
    EXPECT_NEAR(offsets[0][k + 2][3][3][0].item<double>(), 0.0, 1e-6);
    EXPECT_NEAR(offsets[0][k + 2][3][3][1].item<double>(), 2.0 * k * 3.0 / (3.0 + 1e-3), 1e-5);
  }
}

TEST(DadaBlock, TheInitialRayStepScalesEveryTap) {
  model::DadaBlock block(4, 2, 0.125);
  const auto features = torch::randn({1, 4, 1, 6, 6});
  const auto depth = torch::full({1, 1, 1, 6, 6}, 0.1F);  // nearer than the clamp at 0.25
  auto flow = torch::zeros({1, 2, 1, 6, 6});
  flow.select(1, 0).fill_(-2.0F);  // to the left
  const auto offsets = block->tap_offsets(features, depth, flow);
  for (int k = -2; k <= 2; ++k) {
    // 0.125 / 0.25 = half a feature pixel per tap.
    EXPECT_NEAR(offsets[0][k + 2][2][4][0].item<double>(), -0.5 * k * 2.0 / (2.0 + 1e-3), 1e-5);
    EXPECT_NEAR(offsets[0][k + 2][2][4][1].item<double>(), 0.0, 1e-6);
  }
}

TEST(DigNet, OutputsUnitEmbeddingsAndCosinesForEveryClip) {
  torch::manual_seed(1);
  const ModelConfig c = tiny_config();
  model::DigNet net(model::to_options(c));
  const auto out = net->forward(random_clips(3, c));
  ASSERT_EQ(out.cosine.sizes(), (std::vector<int64_t>{3, 13}));
  ASSERT_EQ(out.embedding.sizes(), (std::vector<int64_t>{3, 16}));
  EXPECT_NEAR(out.embedding.norm(2, 1).min().item<double>(), 1.0, 1e-5);
  EXPECT_LE(out.cosine.abs().max().item<double>(), 1.0 + 1e-5);
}

TEST(DigNet, PooledInputKeepsTheClipTensorFormat) {
  torch::manual_seed(4);
  ModelConfig c = tiny_config();
  c.input_pool = 2;  // the 32 px crops are pooled to 16 px: a 2 x 2 x 2 node graph
  model::DigNet net(model::to_options(c));
  const auto out = net->forward(random_clips(2, c));
  EXPECT_EQ(out.cosine.sizes(), (std::vector<int64_t>{2, 13}));
  c.input_pool = 3;
  auto rejected = GestureModel::create(c, 1);
  ASSERT_FALSE(rejected.ok());
  EXPECT_EQ(rejected.error().message, "model configuration: model.input_pool must be 1 or 2");
}

TEST(DigNet, EightfoldStemReachesTheSameGraphFromTheFullResolutionCrop) {
  torch::manual_seed(4);
  ModelConfig c = tiny_config();
  c.stem_downsample = 8;  // 32 px crops, three strided convolutions: DADA at 4 px, 2 x 2 nodes
  auto created = GestureModel::create(c, 1);
  ASSERT_TRUE(created.ok()) << created.error().message;
  auto& net = created->impl().net;
  const auto out = net->forward(random_clips(2, c));
  EXPECT_EQ(out.cosine.sizes(), (std::vector<int64_t>{2, 13}));
  out.cosine.sum().backward();
  for (const auto& p : net->named_parameters()) {
    if (p.key().rfind("stem", 0) == 0) {
      ASSERT_TRUE(p.value().grad().defined()) << p.key();
    }
  }
  c.stem_downsample = 2;
  auto rejected = GestureModel::create(c, 1);
  ASSERT_FALSE(rejected.ok());
  EXPECT_EQ(rejected.error().message, "model configuration: model.stem_downsample must be 4 or 8");
}

// The stem's features at half the pooled crop's side, where a finer pose head reads, for each
// stem: as many channels as stem_fine_channels() says, every frame kept.
TEST(DigNet, GivesTheStemsFeaturesAtHalfThePooledCropsSide) {
  torch::manual_seed(5);
  for (const char* stem : {"basic", "deep", "strided"}) {
    ModelConfig c = tiny_config();
    c.stem = stem;
    const auto options = model::to_options(c);
    model::DigNet net(options);
    const auto out = net->forward(random_clips(2, c));
    const int64_t side = c.size / c.input_pool / 2;
    EXPECT_EQ(out.fine_features.sizes(),
              (std::vector<int64_t>{2, model::stem_fine_channels(options), c.frames, side, side}))
        << stem;
    EXPECT_EQ(out.features.size(3), side / 2) << stem;
  }
}

// The stem's list of convolutions chains from the clip's channels to the stem's, and its strides
// take the crop down by the stem's downsampling, for every stem and both downsamplings.
TEST(DigNet, TheStemsConvolutionsChainAndDownsampleAsConfigured) {
  for (const char* stem : {"basic", "deep", "strided"}) {
    for (const int downsample : {4, 8}) {
      ModelConfig c = tiny_config();
      c.stem = stem;
      c.stem_downsample = downsample;
      const auto options = model::to_options(c);
      const auto convolutions = model::stem_convolutions(options);
      ASSERT_FALSE(convolutions.empty());
      int channels = options.in_channels;
      int64_t reach = 1;
      for (const auto& conv : convolutions) {
        EXPECT_EQ(conv.in, channels) << stem << " " << downsample;
        channels = conv.out;
        EXPECT_EQ(conv.stride[0], 1) << stem;
        reach *= conv.stride[1];
      }
      EXPECT_EQ(channels, options.stem_channels) << stem << " " << downsample;
      EXPECT_EQ(reach, downsample) << stem;
    }
  }
}

TEST(DigNet, GradientsReachEveryBlock) {
  torch::manual_seed(2);
  const ModelConfig c = tiny_config();
  model::DigNet net(model::to_options(c));
  const auto loss = net->forward(random_clips(2, c)).cosine.select(1, 0).sum();
  loss.backward();
  std::map<std::string, double> by_block;
  for (const auto& item : net->named_parameters()) {
    const std::string block = item.key().substr(0, item.key().find('.'));
    const auto& grad = item.value().grad();
    by_block[block] += grad.defined() ? grad.abs().sum().item<double>() : 0.0;
  }
  for (const char* block :
       {"stem", "dada", "down", "stg", "transformer", "positional", "embed", "prototypes"}) {
    ASSERT_TRUE(by_block.count(block)) << block;
    EXPECT_GT(by_block[block], 0.0) << block;
  }
}

TEST(DigNet, LaplacianEncodingIsOrthonormalAndSignFixed) {
  const auto adjacency = model::spatio_temporal_adjacency(2, 3, 3);
  EXPECT_TRUE(torch::equal(adjacency, adjacency.t()));
  EXPECT_EQ(adjacency.sum().item<float>(), 2 * 40 + 2 * 9);  // 20 grid edges per frame, 9 in time
  const auto pe = model::laplacian_positional_encoding(adjacency, 4);
  EXPECT_TRUE(torch::allclose(torch::matmul(pe.t(), pe), torch::eye(4), 1e-4, 1e-4));
  EXPECT_GT(pe.abs().argmax(0).numel(), 0);
}

struct AblationCase {
  const char* name;
  bool dada, stg, transformer;
};

class AblationSwitch : public ::testing::TestWithParam<AblationCase> {};

TEST_P(AblationSwitch, BuildsAndTrainsOneStep) {
  torch::manual_seed(5);
  ModelConfig c = tiny_config();
  c.use_dada = GetParam().dada;
  c.use_stg = GetParam().stg;
  c.use_transformer = GetParam().transformer;
  auto created = GestureModel::create(c, 5);
  ASSERT_TRUE(created.ok()) << created.error().message;
  auto& net = created->impl().net;
  net->train();
  model::Lion lion(net->parameters(), model::LionOptions(1e-3));
  model::RstdalLoss loss_fn(MarginParameters{}, 16.0, true);
  const auto labels = torch::tensor({1, 4}, torch::kLong);
  const auto loss = loss_fn->forward(net->forward(random_clips(2, c)).cosine, labels,
                                     torch::tensor({5.0F, 25.0F}), torch::tensor({1.0F, 0.5F}));
  lion.zero_grad();
  loss.backward();
  lion.step();
  EXPECT_TRUE(std::isfinite(loss.item<double>()));
}

INSTANTIATE_TEST_SUITE_P(Variants, AblationSwitch,
                         ::testing::Values(AblationCase{"full", true, true, true},
                                           AblationCase{"without_dada", false, true, true},
                                           AblationCase{"without_stg", true, false, true},
                                           AblationCase{"without_transformer", true, true, false},
                                           AblationCase{"backbone_only", false, false, false}),
                         [](const auto& info) { return std::string(info.param.name); });

TEST(InferenceConvolution, WithoutGradientsMatchesTheModulesOwnConvolution) {
  torch::manual_seed(3);
  model::InferenceConv3d conv3(
      torch::nn::Conv3dOptions(6, 8, {3, 3, 3}).stride({1, 2, 2}).padding({1, 1, 1}));
  model::InferenceConv2d conv2(torch::nn::Conv2dOptions(4, 5, {3, 1}).padding({1, 0}).bias(false));
  const auto x3 = torch::randn({1, 6, 4, 10, 10});
  const auto x2 = torch::randn({1, 4, 6, 7});
  const auto reference3 = static_cast<torch::nn::Conv3dImpl&>(*conv3).forward(x3);
  const auto reference2 = static_cast<torch::nn::Conv2dImpl&>(*conv2).forward(x2);
  torch::NoGradGuard no_grad;
  const auto fast3 = conv3(x3);
  const auto fast2 = conv2(x2);
  ASSERT_EQ(fast3.sizes(), reference3.sizes());
  ASSERT_EQ(fast2.sizes(), reference2.sizes());
  EXPECT_TRUE(torch::allclose(fast3, reference3.detach(), 1e-5, 1e-5));
  EXPECT_TRUE(torch::allclose(fast2, reference2.detach(), 1e-5, 1e-5));
}

TEST(InferenceConvolution, WithGradientsIsTheModulesOwnAndGradientsFlow) {
  model::InferenceConv3d conv(torch::nn::Conv3dOptions(2, 3, 3).padding(1));
  const auto y = conv(torch::randn({2, 2, 3, 5, 5}));
  EXPECT_TRUE(y.requires_grad());
  y.sum().backward();
  ASSERT_TRUE(conv->weight.grad().defined());
  EXPECT_GT(conv->weight.grad().abs().sum().item<double>(), 0.0);
}

TEST(Augment, FlipMirrorsTheClipNegatesFlowUAndSwapsLeftAndRight) {
  torch::manual_seed(7);
  const auto clips = torch::randn({4, 2, 6, 8, 8});
  auto labels = torch::tensor({3, 4, 0, 3}, torch::kLong);
  AugmentConfig a;
  a.flip_probability = 1.0;
  a.max_rotation_deg = 0;
  a.min_scale = a.max_scale = 1.0;
  a.max_shift = 0;
  a.brightness = a.contrast = a.noise_sigma = 0;
  const auto out = model::augment_batch(clips, labels, a);
  EXPECT_TRUE(torch::equal(labels, torch::tensor({4, 3, 0, 4}, torch::kLong)));
  EXPECT_TRUE(torch::allclose(out.narrow(2, 0, 3), clips.narrow(2, 0, 3).flip({-1}), 1e-5, 1e-5));
  EXPECT_TRUE(torch::allclose(out.narrow(2, 3, 1), -clips.narrow(2, 3, 1).flip({-1}), 1e-5, 1e-5));
  EXPECT_TRUE(torch::allclose(out.narrow(2, 4, 2), clips.narrow(2, 4, 2).flip({-1}), 1e-5, 1e-5));
}

TEST(Augment, MirroringTwiceRestoresTheClipAndScoresSwapOnlyLeftAndRight) {
  torch::manual_seed(8);
  const auto clips = torch::randn({2, 3, 6, 8, 8});
  EXPECT_TRUE(torch::equal(model::mirrored_clips(model::mirrored_clips(clips)), clips));
  const auto scores = torch::arange(2 * kClassCount, torch::kFloat).view({2, kClassCount});
  const auto swapped = model::mirrored_scores(scores);
  for (int c = 0; c < kClassCount; ++c) {
    const int from = c == model::kMoveRight  ? model::kMoveLeft
                     : c == model::kMoveLeft ? model::kMoveRight
                                             : c;
    EXPECT_EQ(swapped[1][c].item<float>(), scores[1][from].item<float>()) << c;
  }
}

TEST(Augment, ScaleShrinksDepthAndGrowsFlow) {
  auto clips = torch::zeros({1, 1, 6, 8, 8});
  clips.narrow(2, 3, 1).fill_(1.0F);  // u = 1
  clips.narrow(2, 5, 1).fill_(0.6F);  // z = 0.6
  auto labels = torch::tensor({0}, torch::kLong);
  AugmentConfig a;
  a.flip_probability = 0;
  a.max_rotation_deg = 0;
  a.min_scale = a.max_scale = 1.2;
  a.max_shift = 0;
  a.brightness = a.contrast = a.noise_sigma = 0;
  const auto out = model::augment_batch(clips, labels, a);
  EXPECT_NEAR(out[0][0][3][4][4].item<double>(), 1.2, 1e-5);
  EXPECT_NEAR(out[0][0][5][4][4].item<double>(), 0.5, 1e-5);
}

TEST(PoseHead, SoftArgmaxIsTheCentreOfAPeakedHeatmapsCell) {
  auto heatmaps = torch::zeros({1, 2, 3, 8, 8});
  heatmaps[0][0][1][2][5] = 100.0F;  // keypoint 0, frame 1: row 2, column 5
  heatmaps[0][1][2][7][0] = 100.0F;  // keypoint 1, frame 2: row 7, column 0
  const auto xy = model::soft_argmax(heatmaps);
  ASSERT_EQ(xy.sizes(), (std::vector<int64_t>{1, 3, 2, 2}));
  EXPECT_NEAR(xy[0][1][0][0].item<double>(), 11.0 / 8 - 1, 1e-6);
  EXPECT_NEAR(xy[0][1][0][1].item<double>(), 5.0 / 8 - 1, 1e-6);
  EXPECT_NEAR(xy[0][2][1][0].item<double>(), 1.0 / 8 - 1, 1e-6);
  EXPECT_NEAR(xy[0][2][1][1].item<double>(), 15.0 / 8 - 1, 1e-6);
  EXPECT_NEAR(xy[0][0][0][0].item<double>(), 0.0, 1e-6);  // a flat heatmap: the middle
}

TEST(PoseHead, LossIsTheMeanErrorOverTheKnownKeypointsInsideTheCrop) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const auto truth =
      torch::tensor({0.5F, 0.5F, nan, nan, 1.5F, 0.0F, -1.0F, 1.0F}).view({1, 1, 4, 2});
  const auto predicted =
      torch::tensor({0.3F, 0.6F, 0.0F, 0.0F, 0.0F, 0.0F, -0.5F, 1.0F}).view({1, 1, 4, 2});
  // Keypoints 0 and 3 count: (0.2 + 0.1 + 0.5 + 0) / 4 coordinates.
  EXPECT_NEAR(model::pose_loss(predicted, truth).item<double>(), 0.2, 1e-6);
  EXPECT_EQ(model::pose_loss(predicted, torch::full_like(truth, nan)).item<double>(), 0.0);
}

TEST(PoseHead, ErrorSumsSplitTheErrorByKeypointAndMeasureTheMotionFollowed) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  // Two frames, two keypoints: keypoint 0 moves by 0.5 in x and the head stays put; keypoint 1
  // is unknown in frame 0 and off by 0.2 in y in frame 1; keypoint 2 lies outside the crop.
  const auto truth = torch::tensor({0.0F, 0.0F, nan, nan, 1.5F, 0.0F,  //
                                    0.5F, 0.0F, 0.2F, 0.2F, 1.5F, 0.0F})
                         .view({1, 2, 3, 2});
  const auto predicted = torch::tensor({0.1F, 0.0F, 0.0F, 0.0F, 0.0F, 0.0F,  //
                                        0.1F, 0.0F, 0.2F, 0.4F, 0.0F, 0.0F})
                             .view({1, 2, 3, 2});
  const auto sums = model::keypoint_error_sums(predicted, truth);
  EXPECT_NEAR(sums.error[0].item<double>(), 0.5, 1e-6);  // 0.1 + 0.4
  EXPECT_EQ(sums.coordinates[0].item<double>(), 4.0);
  EXPECT_NEAR(sums.error[1].item<double>(), 0.2, 1e-6);
  EXPECT_EQ(sums.coordinates[1].item<double>(), 2.0);
  EXPECT_EQ(sums.coordinates[2].item<double>(), 0.0);
  EXPECT_NEAR(sums.motion[0].item<double>(), 0.5, 1e-6);
  EXPECT_NEAR(sums.motion_error[0].item<double>(), 0.5, 1e-6);  // it followed none of it
  EXPECT_EQ(sums.motion_coordinates[0].item<double>(), 2.0);
  EXPECT_EQ(sums.motion_coordinates[1].item<double>(), 0.0);  // unknown in one of the frames
  // The error sums agree with the loss: (0.5 + 0.2) over 6 coordinates.
  EXPECT_NEAR(model::pose_loss(predicted, truth).item<double>(), 0.7 / 6, 1e-6);
}

// A deeper head holds its dilated layers (the first layer's names unchanged, so checkpoints of a
// one-layer head still load), gives every frame's keypoints, and its gradient reaches them all.
TEST(PoseHead, ADeeperHeadHoldsItsDilatedLayersAndLearnsThroughThem) {
  torch::manual_seed(6);
  model::PoseHead deep(8, kPoseKeypointCount, 3);
  const auto names = deep->named_parameters();
  for (const char* name : {"hidden.weight", "norm.weight", "hidden_1.weight", "norm_1.weight",
                           "hidden_2.weight", "norm_2.weight", "heatmaps.weight"}) {
    EXPECT_TRUE(names.contains(name)) << name;
  }
  EXPECT_FALSE(names.contains("hidden_3.weight"));
  EXPECT_EQ(deep->named_parameters().size(),
            model::PoseHead(8, kPoseKeypointCount)->named_parameters().size() + 6);
  const auto features = torch::randn({2, 8, 4, 8, 8});
  const auto keypoints = deep->forward(features);
  ASSERT_EQ(keypoints.sizes(), (std::vector<int64_t>{2, 4, kPoseKeypointCount, 2}));
  model::pose_loss(keypoints, torch::zeros_like(keypoints)).backward();
  for (const auto& p : deep->named_parameters()) {
    ASSERT_TRUE(p.value().grad().defined()) << p.key();
    EXPECT_GT(p.value().grad().abs().sum().item<double>(), 0.0) << p.key();
  }
}

// Each input a training's pose head may read: the tensor it reads from a forward pass, and a
// head of the channels that tensor has.
TEST(PoseHead, EachInputGivesAHeadForTheTensorItReads) {
  torch::manual_seed(7);
  const ModelConfig c = tiny_config();
  const auto options = model::to_options(c);
  model::DigNet net(options);
  const auto clips = random_clips(2, c);
  const auto out = net->forward(clips);
  for (const char* name : {"dada", "stem", "pixels"}) {
    const auto input = model::pose_head_input(name);
    ASSERT_TRUE(input.has_value()) << name;
    auto head = model::make_pose_head(*input, options, kPoseKeypointCount, 2);
    const auto source = model::pose_head_source(*input, out, clips);
    EXPECT_EQ(source.size(2), c.frames) << name;  // (B, C, T, h, w)
    const auto keypoints = head->forward(source);
    EXPECT_EQ(keypoints.sizes(), (std::vector<int64_t>{2, c.frames, kPoseKeypointCount, 2}))
        << name;
  }
  EXPECT_EQ(model::pose_head_source(model::PoseHeadInput::kPixels, out, clips).size(3), c.size);
  const auto pixels = model::make_pose_head(model::PoseHeadInput::kPixels, options, 20, 1);
  EXPECT_EQ(pixels->named_parameters()["input.weight"].sizes(),
            (std::vector<int64_t>{model::kPixelPoseChannels, 6, 1, 3, 3}));
  EXPECT_FALSE(model::pose_head_input("graph").has_value());
}

TEST(PoseHead, GivesEachFramesKeypointsAndItsGradientReachesTheFeatures) {
  torch::manual_seed(4);
  model::PoseHead head(8, kPoseKeypointCount);
  const auto features = torch::randn({2, 8, 4, 6, 6}, torch::requires_grad());
  const auto keypoints = head->forward(features);
  ASSERT_EQ(keypoints.sizes(), (std::vector<int64_t>{2, 4, kPoseKeypointCount, 2}));
  EXPECT_LE(keypoints.abs().max().item<double>(), 1.0);
  model::pose_loss(keypoints, torch::zeros_like(keypoints)).backward();
  ASSERT_TRUE(features.grad().defined());
  EXPECT_GT(features.grad().abs().sum().item<double>(), 0.0);
}

// A bright spot drawn at a keypoint is found, after the warp, where the warped keypoint says; a
// flipped clip's left wrist is found where its right one is said to be.
TEST(Augment, KeypointsMoveWithThePixelsAndSwapSidesWhenFlipped) {
  const int size = 64;
  AugmentConfig a;
  a.max_rotation_deg = 15;
  a.min_scale = 0.8;
  a.max_scale = 1.2;
  a.max_shift = 0.15;
  a.brightness = a.contrast = a.noise_sigma = 0;
  int flipped = 0;
  for (int seed = 0; seed < 8; ++seed) {
    auto keypoints = torch::zeros({1, 1, kPoseKeypointCount, 2});
    keypoints[0][0][kPoseWristL][0] = 0.3F;
    keypoints[0][0][kPoseWristL][1] = -0.2F;
    keypoints[0][0][kPoseWristR][0] = -0.5F;
    const auto grid = (torch::arange(size, torch::kFloat) * 2 + 1) / size - 1;
    const auto gy = grid.view({size, 1}), gx = grid.view({1, size});
    auto clips = torch::zeros({1, 1, 6, size, size});
    clips[0][0][0] = torch::exp(-((gx - 0.3).square() + (gy + 0.2).square()) / (2 * 0.03 * 0.03));
    auto labels = torch::tensor({model::kMoveRight}, torch::kLong);
    torch::manual_seed(seed);
    const auto out = model::augment_batch(clips, labels, a, &keypoints);
    const bool flip = labels[0].item<int64_t>() == model::kMoveLeft;
    flipped += flip ? 1 : 0;
    const auto spot = out[0][0][0];
    const double mass = spot.sum().item<double>();
    const double x = (spot * gx).sum().item<double>() / mass;
    const double y = (spot * gy).sum().item<double>() / mass;
    const auto said = keypoints[0][0][flip ? kPoseWristR : kPoseWristL];
    EXPECT_NEAR(said[0].item<double>(), x, 0.01) << "seed " << seed;
    EXPECT_NEAR(said[1].item<double>(), y, 0.01) << "seed " << seed;
  }
  EXPECT_GT(flipped, 0);
  EXPECT_LT(flipped, 8);
}

TEST(Augment, KeypointsLeaveTheClipsAndLabelsAsTheyAreWithout) {
  torch::manual_seed(9);
  const auto clips = torch::randn({3, 2, 6, 16, 16});
  AugmentConfig a;
  auto labels = torch::tensor({3, 4, 5}, torch::kLong);
  auto labels_too = labels.clone();
  auto keypoints = torch::rand({3, 2, kPoseKeypointCount, 2});
  torch::manual_seed(10);
  const auto with = model::augment_batch(clips, labels, a, &keypoints);
  torch::manual_seed(10);
  const auto without = model::augment_batch(clips, labels_too, a);
  EXPECT_TRUE(torch::equal(with, without));
  EXPECT_TRUE(torch::equal(labels, labels_too));
}

std::vector<int64_t> as_vector(const torch::Tensor& t) {
  return {t.data_ptr<int64_t>(), t.data_ptr<int64_t>() + t.numel()};
}

TEST(Augment, SegmentFramesTakesEachSegmentsMiddleOrOneDrawnWithinIt) {
  EXPECT_EQ(as_vector(model::segment_frames(24, 8, false)),
            (std::vector<int64_t>{1, 4, 7, 10, 13, 16, 19, 22}));
  // Segments of 10 frames in 4: [0, 2), [2, 5), [5, 7), [7, 10).
  EXPECT_EQ(as_vector(model::segment_frames(10, 4, false)), (std::vector<int64_t>{0, 3, 5, 8}));
  EXPECT_EQ(as_vector(model::segment_frames(8, 8, false)), as_vector(torch::arange(8)));
  EXPECT_EQ(as_vector(model::segment_frames(8, 8, true)), as_vector(torch::arange(8)));
  torch::manual_seed(3);
  const std::vector<std::pair<int64_t, int64_t>> segments = {{0, 2}, {2, 5}, {5, 7}, {7, 10}};
  std::set<int64_t> drawn;
  for (int draw = 0; draw < 200; ++draw) {
    const auto frames = as_vector(model::segment_frames(10, 4, true));
    for (std::size_t k = 0; k < segments.size(); ++k) {
      ASSERT_GE(frames[k], segments[k].first) << k;
      ASSERT_LT(frames[k], segments[k].second) << k;
    }
    drawn.insert(frames.begin(), frames.end());
  }
  EXPECT_EQ(drawn.size(), 10U);  // every frame of every segment comes up
}

TEST(Augment, SampledFramesCutsEachClipOnItsOwn) {
  // Two clips of 6 frames whose every value is the frame's number (clip 1's plus 100).
  const auto numbers = torch::arange(6, torch::kFloat).view({1, 6, 1, 1, 1});
  const auto clips = torch::cat({numbers, numbers + 100}).expand({2, 6, 6, 2, 2}).contiguous();
  const auto middles = model::sampled_frames(clips, 3, false);
  ASSERT_EQ(middles.sizes(), (torch::IntArrayRef{2, 3, 6, 2, 2}));
  for (int k = 0; k < 3; ++k) {
    EXPECT_EQ(middles[0][k].min().item<float>(), 2.0F * k);
    EXPECT_EQ(middles[1][k].max().item<float>(), 100.0F + 2.0F * k);
  }
  EXPECT_TRUE(torch::equal(model::sampled_frames(clips, 6, true), clips));
  torch::manual_seed(4);
  bool clips_differ = false;
  for (int draw = 0; draw < 20; ++draw) {
    const auto drawn = model::sampled_frames(clips, 3, true);
    for (int k = 0; k < 3; ++k) {
      const float first = drawn[0][k][0][0][0].item<float>();
      const float second = drawn[1][k][0][0][0].item<float>() - 100.0F;
      EXPECT_TRUE(first == 2.0F * k || first == 2.0F * k + 1) << first;
      EXPECT_TRUE(second == 2.0F * k || second == 2.0F * k + 1) << second;
      EXPECT_TRUE(torch::equal(drawn[0][k], drawn[0][k][0][0][0].expand({6, 2, 2})));
      clips_differ = clips_differ || first != second;
    }
  }
  EXPECT_TRUE(clips_differ);  // each clip draws its own frames
}

TEST(WeightAverage, DecayWarmsUpFromOneTenthToTheConfiguredValue) {
  EXPECT_DOUBLE_EQ(model::average_decay_at(0.999, 0), 0.1);
  EXPECT_DOUBLE_EQ(model::average_decay_at(0.999, 8), 0.5);
  EXPECT_DOUBLE_EQ(model::average_decay_at(0.999, 90), 0.91);
  EXPECT_DOUBLE_EQ(model::average_decay_at(0.999, 100000), 0.999);
  EXPECT_DOUBLE_EQ(model::average_decay_at(0.5, 100), 0.5);
}

TEST(WeightAverage, UpdateMovesFloatingTensorsByOneMinusDecayAndCopiesIntegerOnes) {
  std::vector<torch::Tensor> average = {torch::tensor({1.0F, 2.0F}),
                                        torch::tensor({5}, torch::kLong)};
  const std::vector<torch::Tensor> current = {torch::tensor({3.0F, 6.0F}),
                                              torch::tensor({7}, torch::kLong)};
  model::update_average(average, current, 0.75);
  EXPECT_TRUE(torch::equal(average[0], torch::tensor({1.5F, 3.0F}))) << average[0];
  EXPECT_TRUE(torch::equal(average[1], torch::tensor({7}, torch::kLong)));
  EXPECT_TRUE(torch::equal(current[0], torch::tensor({3.0F, 6.0F})));  // left as it was
}

TEST(WeightAverage, TensorsAreTheModulesParametersThenBuffersSharingItsStorage) {
  torch::nn::BatchNorm1d norm(3);
  auto tensors = model::averaged_tensors(*norm);
  ASSERT_EQ(tensors.size(), 5U);  // weight, bias; running mean, running var, batches tracked
  auto copies = model::cloned(tensors);
  copies[0].fill_(4.0F);
  EXPECT_TRUE(torch::equal(norm->weight, torch::ones({3})));  // a clone is its own storage
  model::copy_into(tensors, copies);
  EXPECT_TRUE(torch::equal(norm->weight, torch::full({3}, 4.0F)));
}

TEST(GestureModel, SaveAndLoadReproducesOutputsExactly) {
  TempDir dir;
  auto model = GestureModel::create(tiny_config(), 9);
  ASSERT_TRUE(model.ok());
  const ClipTensor clip = random_clip(tiny_config(), 9);
  const auto before = model->predict(clip);
  ASSERT_TRUE(before.ok());
  ASSERT_TRUE(model->save(dir.path() / "m.pt").ok());
  auto loaded = GestureModel::load(dir.path() / "m.pt");
  ASSERT_TRUE(loaded.ok()) << loaded.error().message;
  const auto after = loaded->predict(clip);
  ASSERT_TRUE(after.ok());
  EXPECT_EQ(after->label, before->label);
  for (int c = 0; c < kClassCount; ++c)
    EXPECT_EQ(after->probabilities[c], before->probabilities[c]);
  EXPECT_EQ(loaded->parameter_count(), model->parameter_count());
}

// The clip flipped left to right with flow u negated, written out element by element.
ClipTensor mirror_of(const ClipTensor& clip) {
  ClipTensor out = clip;
  for (int t = 0; t < clip.frames; ++t)
    for (int c = 0; c < ClipTensor::kChannels; ++c)
      for (int y = 0; y < clip.size; ++y)
        for (int x = 0; x < clip.size; ++x)
          out.at(t, c, y, clip.size - 1 - x) = c == 3 ? -clip.at(t, c, y, x) : clip.at(t, c, y, x);
  return out;
}

TEST(GestureModel, MirrorInferenceAveragesTheClipAndItsMirrorWithLeftAndRightSwapped) {
  auto model = GestureModel::create(tiny_config(), 5);
  ASSERT_TRUE(model.ok());
  const ClipTensor clip = random_clip(tiny_config(), 5);
  const auto plain = model->predict(clip);
  const auto of_mirror = model->predict(mirror_of(clip));
  const auto both = model->predict(clip, {.mirror = true});
  const auto both_of_mirror = model->predict(mirror_of(clip), {.mirror = true});
  ASSERT_TRUE(plain.ok() && of_mirror.ok() && both.ok() && both_of_mirror.ok());
  const auto swapped = [](int c) {
    return c == 3 ? 4 : c == 4 ? 3 : c;  // move-right (3) and move-left (4)
  };
  double total = 0;
  for (int c = 0; c < kClassCount; ++c) {
    EXPECT_NEAR(both->probabilities[c],
                (plain->probabilities[c] + of_mirror->probabilities[swapped(c)]) / 2, 1e-6)
        << c;
    // The mean is the same seen from either side.
    EXPECT_NEAR(both_of_mirror->probabilities[swapped(c)], both->probabilities[c], 1e-6) << c;
    total += both->probabilities[c];
  }
  EXPECT_NEAR(total, 1.0, 1e-6);
}

TEST(GestureModel, WrongTruncatedOrMissingFilesAreErrorsNamingTheFile) {
  TempDir dir;
  auto model = GestureModel::create(tiny_config(), 1);
  ASSERT_TRUE(model.ok());
  ASSERT_TRUE(model->save(dir.path() / "m.pt").ok());
  const auto size = std::filesystem::file_size(dir.path() / "m.pt");
  std::filesystem::copy_file(dir.path() / "m.pt", dir.path() / "cut.pt");
  std::filesystem::resize_file(dir.path() / "cut.pt", size / 2);
  std::ofstream(dir.path() / "text.pt") << "not a model";
  for (const char* name : {"cut.pt", "text.pt", "absent.pt"}) {
    const auto loaded = GestureModel::load(dir.path() / name);
    ASSERT_FALSE(loaded.ok()) << name;
    EXPECT_NE(loaded.error().message.find((dir.path() / name).string()), std::string::npos)
        << loaded.error().message;
  }
}

TEST(GestureModel, RejectsClipsOfTheWrongShape) {
  auto model = GestureModel::create(tiny_config(), 1);
  ASSERT_TRUE(model.ok());
  ClipTensor clip;
  clip.frames = 8;
  clip.size = 32;
  clip.data.assign(8 * 6 * 32 * 32, 0.0F);
  const auto result = model->predict(clip);
  ASSERT_FALSE(result.ok());
  EXPECT_EQ(result.error().message,
            "clip 0 is 8 frames of 32 px; the model takes 4 frames of 32 px");
}

// The tiny model trained in one batch of the 13 clips, without augmentation or early stopping.
TrainConfig tiny_train_config(int epochs) {
  TrainConfig config;
  config.model = tiny_config();
  config.epochs = epochs;
  config.batch_size = 13;
  config.learning_rate = 3e-3;
  config.warmup_steps = 5;
  config.patience = 1000;
  config.augment.enabled = false;
  return config;
}

// Trains and validates on the same tiny cache, writing DIR/tiny.pt.
TrainRun tiny_train_run(const TempDir& dir, const std::filesystem::path& data) {
  TrainRun run;
  run.train_caches = {data / "cache"};
  run.val_caches = {data / "cache"};
  run.out = dir.path() / "tiny.pt";
  return run;
}

// A tiny model learns 13 generated clips (one per class) by heart: loss falls, accuracy 100 %.
TEST(Training, TinyModelOverfitsATinyGeneratedDataset) {
  TempDir dir;
  const auto data = write_tiny_cached_dataset(dir, 11);
  ASSERT_FALSE(data.empty());

  TrainConfig config = tiny_train_config(60);
  config.margin_warmup_epochs = 10;
  TrainRun run = tiny_train_run(dir, data);
  const auto report = train_model(config, run);
  ASSERT_TRUE(report.ok()) << report.error().message;
  ASSERT_EQ(report->epochs.size(), 60U);
  EXPECT_LT(report->epochs.back().val_loss, report->epochs.front().val_loss);
  EXPECT_DOUBLE_EQ(report->best_val_accuracy, 1.0);
  EXPECT_TRUE(std::filesystem::exists(run.out));

  // Resume: a longer run picks up from the checkpoint instead of starting again; a run with
  // another configuration (here the learning rate) is refused.
  config.epochs = 62;
  run.resume = true;
  const auto resumed = train_model(config, run);
  ASSERT_TRUE(resumed.ok()) << resumed.error().message;
  EXPECT_EQ(resumed->epochs.size(), 62U);
  EXPECT_EQ(resumed->epochs[60].epoch, 61);
  config.learning_rate = 1e-3;
  const auto refused = train_model(config, run);
  ASSERT_FALSE(refused.ok());
  EXPECT_NE(refused.error().message.find("another configuration"), std::string::npos);
}

// The AdamW control trains the same model through the same loop (its state checkpointed too):
// the training loss halves within 12 steps (validation lags: BatchNorm's running statistics
// have seen 12 batches).
TEST(Training, AdamWControlFitsTheTinyDatasetAndResumes) {
  TempDir dir;
  const auto data = write_tiny_cached_dataset(dir, 12);
  ASSERT_FALSE(data.empty());

  TrainConfig config = tiny_train_config(12);
  config.optimizer = "adamw";
  config.loss = "cross-entropy";
  TrainRun run = tiny_train_run(dir, data);
  const auto report = train_model(config, run);
  ASSERT_TRUE(report.ok()) << report.error().message;
  ASSERT_EQ(report->epochs.size(), 12U);
  EXPECT_LT(report->epochs.back().train_loss, 0.5 * report->epochs.front().train_loss);
  config.epochs = 13;
  run.resume = true;
  const auto resumed = train_model(config, run);
  ASSERT_TRUE(resumed.ok()) << resumed.error().message;
  ASSERT_EQ(resumed->epochs.size(), 13U);
  EXPECT_EQ(resumed->epochs[12].epoch, 13);

  // Fine-tuning starts from the trained weights: its first epoch is already far below the
  // fresh run's first. A model of another architecture is refused.
  TrainRun tune = run;
  tune.resume = false;
  tune.init = run.out;
  tune.out = dir.path() / "tuned.pt";
  config.epochs = 1;
  const auto tuned = train_model(config, tune);
  ASSERT_TRUE(tuned.ok()) << tuned.error().message;
  EXPECT_LT(tuned->epochs.front().train_loss, 0.5 * report->epochs.front().train_loss);
  config.model.embedding = 8;
  const auto mismatch = train_model(config, tune);
  ASSERT_FALSE(mismatch.ok());
  EXPECT_EQ(
      mismatch.error().message,
      "--init " + run.out.string() + ": its architecture differs from the configuration's model");
}

// Trains `config` on the tiny cache twice: once through, copying the checkpoint of epoch 2 aside,
// and once resumed from that copy; returns the two reports.
struct ResumedRuns {
  Result<TrainReport> uninterrupted;
  Result<TrainReport> resumed;
};
ResumedRuns train_and_resume_after_epoch_two(const TrainConfig& config, const TempDir& dir,
                                             const std::filesystem::path& data) {
  TrainRun whole = tiny_train_run(dir, data);
  const std::filesystem::path checkpoint = whole.out.string() + ".ckpt";
  const std::filesystem::path after_two = dir.path() / "after-two.ckpt";
  whole.progress = [&](const TrainProgress& p) {
    // At epoch 3's first batch the checkpoint on disk is still epoch 2's.
    if (p.epoch == 3 && p.batch == 1) std::filesystem::copy_file(checkpoint, after_two);
  };
  auto uninterrupted = train_model(config, whole);
  if (!uninterrupted.ok()) return {uninterrupted, uninterrupted};
  TrainRun resumed = tiny_train_run(dir, data);
  resumed.out = dir.path() / "resumed.pt";
  resumed.resume = true;
  std::filesystem::copy_file(after_two, resumed.out.string() + ".ckpt");
  return {uninterrupted, train_model(config, resumed)};
}

// A run interrupted after an epoch and resumed from that epoch's checkpoint is the run that was
// not interrupted: each later epoch's losses and accuracies are the same to the last bit (the
// checkpoint holds the optimizer's and the margin's state, and every epoch is seeded by its
// number: its order, augmentation and dropout).
TEST(Training, AResumedRunRepeatsTheUninterruptedRunExactly) {
  TempDir dir;
  const auto data = write_tiny_cached_dataset(dir, 14);
  ASSERT_FALSE(data.empty());
  TrainConfig config = tiny_train_config(4);
  config.augment.enabled = true;  // its random draws must resume too

  const auto [uninterrupted, again] = train_and_resume_after_epoch_two(config, dir, data);
  ASSERT_TRUE(uninterrupted.ok()) << uninterrupted.error().message;
  ASSERT_TRUE(std::filesystem::exists(dir.path() / "after-two.ckpt"));
  ASSERT_TRUE(again.ok()) << again.error().message;
  ASSERT_EQ(again->epochs.size(), 4U);
  for (std::size_t e = 2; e < 4; ++e) {
    EXPECT_EQ(again->epochs[e].train_loss, uninterrupted->epochs[e].train_loss)
        << "epoch " << e + 1;
    EXPECT_EQ(again->epochs[e].train_accuracy, uninterrupted->epochs[e].train_accuracy);
    EXPECT_EQ(again->epochs[e].val_loss, uninterrupted->epochs[e].val_loss) << "epoch " << e + 1;
    EXPECT_EQ(again->epochs[e].val_accuracy, uninterrupted->epochs[e].val_accuracy);
  }
  EXPECT_EQ(again->best_epoch, uninterrupted->best_epoch);
  EXPECT_EQ(again->best_val_loss, uninterrupted->best_val_loss);
}

// Averaged weights: a checkpoint carries the average, so a resumed run repeats the uninterrupted
// one; the network trains on its own weights, so a vanishing decay changes no training loss and
// validates (nearly) the network itself, while a real one validates something else.
TEST(Training, WeightAveragingResumesExactlyAndLeavesTheTrainingItselfAlone) {
  TempDir dir;
  const auto data = write_tiny_cached_dataset(dir, 15);
  ASSERT_FALSE(data.empty());
  TrainConfig plain = tiny_train_config(4);
  plain.augment.enabled = true;
  TrainConfig averaged = plain;
  averaged.weight_average_decay = 0.9;

  const auto [uninterrupted, again] = train_and_resume_after_epoch_two(averaged, dir, data);
  ASSERT_TRUE(uninterrupted.ok()) << uninterrupted.error().message;
  ASSERT_TRUE(again.ok()) << again.error().message;
  ASSERT_EQ(again->epochs.size(), 4U);
  for (std::size_t e = 2; e < 4; ++e) {
    EXPECT_EQ(again->epochs[e].train_loss, uninterrupted->epochs[e].train_loss);
    EXPECT_EQ(again->epochs[e].val_loss, uninterrupted->epochs[e].val_loss) << "epoch " << e + 1;
  }

  TrainRun plain_run = tiny_train_run(dir, data);
  plain_run.out = dir.path() / "plain.pt";
  const auto own = train_model(plain, plain_run);
  ASSERT_TRUE(own.ok()) << own.error().message;
  TrainConfig vanishing = plain;
  vanishing.weight_average_decay = 1e-12;
  TrainRun vanishing_run = tiny_train_run(dir, data);
  vanishing_run.out = dir.path() / "vanishing.pt";
  const auto near_own = train_model(vanishing, vanishing_run);
  ASSERT_TRUE(near_own.ok()) << near_own.error().message;
  for (std::size_t e = 0; e < 4; ++e) {
    EXPECT_EQ(near_own->epochs[e].train_loss, own->epochs[e].train_loss) << "epoch " << e + 1;
    EXPECT_EQ(uninterrupted->epochs[e].train_loss, own->epochs[e].train_loss);
    EXPECT_NEAR(near_own->epochs[e].val_loss, own->epochs[e].val_loss, 1e-4);
    EXPECT_NE(uninterrupted->epochs[e].val_loss, own->epochs[e].val_loss) << "epoch " << e + 1;
  }
}

// Pose supervision: the pose head's error falls as it trains, a resumed run repeats the
// uninterrupted one (the checkpoint holds the head), and the model file is the plain model's
// architecture (the head is not in it).
TEST(Training, PoseSupervisionLearnsTheKeypointsResumesExactlyAndKeepsTheHeadOutOfTheModel) {
  TempDir dir;
  const auto data = write_tiny_cached_dataset(dir, 16, /*poses=*/true);
  ASSERT_FALSE(data.empty());
  TrainConfig config = tiny_train_config(4);
  config.augment.enabled = true;
  config.pose_loss_weight = 1.0;
  const auto [uninterrupted, again] = train_and_resume_after_epoch_two(config, dir, data);
  ASSERT_TRUE(uninterrupted.ok()) << uninterrupted.error().message;
  ASSERT_TRUE(again.ok()) << again.error().message;
  ASSERT_EQ(again->epochs.size(), 4U);
  EXPECT_GT(uninterrupted->epochs.front().train_pose_error, 0.0);
  EXPECT_LT(uninterrupted->epochs.back().train_pose_error,
            uninterrupted->epochs.front().train_pose_error);
  for (std::size_t e = 2; e < 4; ++e) {
    EXPECT_EQ(again->epochs[e].train_loss, uninterrupted->epochs[e].train_loss);
    EXPECT_EQ(again->epochs[e].train_pose_error, uninterrupted->epochs[e].train_pose_error);
    EXPECT_EQ(again->epochs[e].val_loss, uninterrupted->epochs[e].val_loss) << "epoch " << e + 1;
  }
  const auto model = GestureModel::load(dir.path() / "tiny.pt");
  ASSERT_TRUE(model.ok()) << model.error().message;
  EXPECT_EQ(model_config_to_json(model->config()), model_config_to_json(config.model));
}

// A deeper pose head at the stem's finer features, or on the clip's own pixels, learns its
// keypoints too, and both choices are part of the configuration a resumed run must match.
TEST(Training, PoseSupervisionAtTheStemOrThePixelsWithADeeperHeadLearnsTheKeypoints) {
  for (const char* features : {"stem", "pixels"}) {
    TempDir dir;
    const auto data = write_tiny_cached_dataset(dir, 19, /*poses=*/true);
    ASSERT_FALSE(data.empty());
    TrainConfig config = tiny_train_config(4);
    config.pose_loss_weight = 1.0;
    config.pose_head_features = features;
    config.pose_head_layers = 3;
    const auto report = train_model(config, tiny_train_run(dir, data));
    ASSERT_TRUE(report.ok()) << report.error().message;
    EXPECT_LT(report->epochs.back().train_pose_error, report->epochs.front().train_pose_error)
        << features;
    const auto read = parse_train_config(train_config_to_json(config), "head.json");
    ASSERT_TRUE(read.ok()) << read.error().message;
    EXPECT_EQ(read->pose_head_features, features);
    EXPECT_EQ(read->pose_head_layers, 3);
  }
  EXPECT_EQ(train_config_to_json(TrainConfig{}).find("pose_head_features"), std::string::npos);
  TrainConfig unknown = tiny_train_config(1);
  unknown.pose_head_features = "graph";
  unknown.pose_loss_weight = 1.0;
  TempDir dir;
  const auto data = write_tiny_cached_dataset(dir, 20, /*poses=*/true);
  const auto refused = train_model(unknown, tiny_train_run(dir, data));
  ASSERT_FALSE(refused.ok());
  EXPECT_EQ(refused.error().message, "pose_head_features: unknown value \"graph\"");
}

TEST(Training, PoseSupervisionRefusesCachesWithoutPoses) {
  TempDir dir;
  const auto data = write_tiny_cached_dataset(dir, 17);
  ASSERT_FALSE(data.empty());
  TrainConfig config = tiny_train_config(1);
  config.pose_loss_weight = 1.0;
  const auto refused = train_model(config, tiny_train_run(dir, data));
  ASSERT_FALSE(refused.ok());
  EXPECT_EQ(refused.error().message,
            "--data: " + (data / "cache" / "000000.dgc").string() +
                ": no keypoints in the cached clip (pose_loss_weight and the pose route need "
                "caches made with digfleet preprocess --poses)");
}

// The pose stream: a model with it starts from a model without one (every shared tensor taken,
// the stream fresh), learns its keypoints through the model's own head, and is written with it.
TEST(Training, APoseStreamJoinsAModelWithoutOneAndLearnsItsKeypoints) {
  TempDir dir;
  const auto data = write_tiny_cached_dataset(dir, 18, /*poses=*/true);
  ASSERT_FALSE(data.empty());
  TrainConfig plain = tiny_train_config(1);
  TrainRun first = tiny_train_run(dir, data);
  first.out = dir.path() / "plain.pt";
  ASSERT_TRUE(train_model(plain, first).ok());

  TrainConfig config = tiny_train_config(24);
  config.model.pose_stream = true;
  config.pose_loss_weight = 10.0;
  TrainRun run = tiny_train_run(dir, data);
  run.init = first.out;
  run.out = dir.path() / "stream.pt";
  const auto report = train_model(config, run);
  ASSERT_TRUE(report.ok()) << report.error().message;
  // The soft arg-max starts at the crop's middle and moves off it slowly: 24 steps take 2 % off.
  EXPECT_LT(report->epochs.back().train_pose_error, 0.98 * report->epochs.front().train_pose_error);
  const auto model = GestureModel::load(run.out);
  ASSERT_TRUE(model.ok()) << model.error().message;
  EXPECT_TRUE(model->config().pose_stream);
  const auto out = model->impl().net->forward(torch::zeros({2, 4, 6, 32, 32}));
  ASSERT_EQ(out.keypoints.sizes(), (std::vector<int64_t>{2, 4, kPoseKeypointCount, 2}));

  // A model without the stream cannot start from one with it.
  TrainRun back = tiny_train_run(dir, data);
  back.init = run.out;
  back.out = dir.path() / "back.pt";
  const auto refused = train_model(plain, back);
  ASSERT_FALSE(refused.ok());
  EXPECT_EQ(refused.error().message, "--init " + run.out.string() +
                                         ": its architecture differs from the configuration's "
                                         "model");
}

TEST(GestureModel, ThePoseStreamIsWrittenOnlyWhenOnAndNeedsDigNet) {
  ModelConfig c = tiny_config();
  EXPECT_EQ(model_config_to_json(c).find("pose_stream"), std::string::npos);
  c.pose_stream = true;
  const auto read = model_config_from_json(model_config_to_json(c), "m.json");
  ASSERT_TRUE(read.ok()) << read.error().message;
  EXPECT_TRUE(read->pose_stream);
  c.architecture = "x3d";
  const auto refused = model_config_from_json(model_config_to_json(c), "m.json");
  ASSERT_FALSE(refused.ok());
  EXPECT_EQ(refused.error().message,
            "m.json: model.pose_stream needs model.architecture \"dignet\", is \"x3d\"");
}

// keep = "val-accuracy": the kept model is the epoch of the highest validation accuracy (ties
// to the lower loss), whatever the loss did.
TEST(Training, KeepingByValidationAccuracyKeepsTheMostAccurateEpoch) {
  TempDir dir;
  const auto data = write_tiny_cached_dataset(dir, 13);
  ASSERT_FALSE(data.empty());

  TrainConfig config = tiny_train_config(12);
  config.optimizer = "adamw";
  config.keep = "val-accuracy";
  const auto report = train_model(config, tiny_train_run(dir, data));
  ASSERT_TRUE(report.ok()) << report.error().message;
  ASSERT_EQ(report->epochs.size(), 12U);
  const auto most_accurate = std::min_element(report->epochs.begin(), report->epochs.end(),
                                              [](const EpochReport& a, const EpochReport& b) {
                                                if (a.val_accuracy != b.val_accuracy)
                                                  return a.val_accuracy > b.val_accuracy;
                                                return a.val_loss < b.val_loss;
                                              });
  EXPECT_EQ(report->best_epoch, most_accurate->epoch);
  EXPECT_EQ(report->best_val_accuracy, most_accurate->val_accuracy);
  EXPECT_EQ(report->best_val_loss, most_accurate->val_loss);
}

// Frames selected one way and a model told another: the trainer refuses, naming both.
TEST(Training, RefusesCachesSelectedWithAnotherTimeWeightThanTheModels) {
  TempDir dir;
  const auto data = write_tiny_cached_dataset(dir, 14);
  ASSERT_FALSE(data.empty());

  TrainConfig config = tiny_train_config(1);
  config.model.selection_time_weight = 4.0;
  const auto refused = train_model(config, tiny_train_run(dir, data));
  ASSERT_FALSE(refused.ok());
  EXPECT_EQ(refused.error().message,
            "--data: " + (data / "cache" / "cache.json").string() +
                ": the cache's frames were selected with time weight 1, the model's configuration "
                "says 4 (model.selection_time_weight)");
}

// Flow computed with one preset and a model told another: the trainer refuses, naming both; told
// the cache's preset, it trains and the model written records it.
TEST(Training, RefusesCachesWhoseFlowPresetIsNotTheModelsAndRecordsTheOneItLearnt) {
  TempDir dir;
  const auto data = write_tiny_cached_dataset(dir, 14);
  ASSERT_FALSE(data.empty());
  const auto record = data / "cache" / "cache.json";
  std::string text;
  {
    std::ifstream in(record);
    text.assign(std::istreambuf_iterator<char>(in), {});
  }
  ASSERT_EQ(text.find("flow_preset"), std::string::npos) << text;
  ASSERT_EQ(text.back(), '}');
  text.insert(text.size() - 1, R"(,"flow_preset":"fast")");
  std::ofstream(record) << text;

  TrainConfig config = tiny_train_config(1);
  const auto refused = train_model(config, tiny_train_run(dir, data));
  ASSERT_FALSE(refused.ok());
  EXPECT_EQ(refused.error().message,
            "--data: " + record.string() +
                ": the cache's flow was computed with DIS's fast preset, the model's "
                "configuration says medium (model.flow_preset)");
  config.model.flow_preset = FlowPreset::kFast;
  const TrainRun run = tiny_train_run(dir, data);
  ASSERT_TRUE(train_model(config, run).ok());
  const auto written = GestureModel::load(run.out);
  ASSERT_TRUE(written.ok()) << written.error().message;
  EXPECT_EQ(written->config().flow_preset, FlowPreset::kFast);
}

// Crops with the camera's motion taken out and a model told otherwise: the trainer refuses,
// naming both; told, it trains, and the model written records it, and an --init model without
// the record fine-tunes to it (the crops change, not the network).
TEST(Training, RefusesCachesCompensatedOtherwiseThanTheModelAndRecordsWhatItLearnt) {
  TempDir dir;
  const auto data = write_tiny_cached_dataset(dir, 14);
  ASSERT_FALSE(data.empty());
  TrainConfig config = tiny_train_config(1);
  const TrainRun plain = tiny_train_run(dir, data);
  ASSERT_TRUE(train_model(config, plain).ok());

  const auto record = data / "cache" / "cache.json";
  std::string text;
  {
    std::ifstream in(record);
    text.assign(std::istreambuf_iterator<char>(in), {});
  }
  ASSERT_EQ(text.find("compensate_camera_motion"), std::string::npos) << text;
  text.insert(text.size() - 1, R"(,"compensate_camera_motion":true)");
  std::ofstream(record) << text;

  TrainRun tune = plain;
  tune.init = plain.out;
  tune.out = dir.path() / "compensated.pt";
  const auto refused = train_model(config, tune);
  ASSERT_FALSE(refused.ok());
  EXPECT_EQ(refused.error().message,
            "--data: " + record.string() +
                ": the cache's crops were made with the camera's motion taken out, the model's "
                "configuration says false (model.compensate_camera_motion)");
  config.model.compensate_camera_motion = true;
  ASSERT_TRUE(train_model(config, tune).ok());
  const auto written = GestureModel::load(tune.out);
  ASSERT_TRUE(written.ok()) << written.error().message;
  EXPECT_TRUE(written->config().compensate_camera_motion);
  EXPECT_FALSE(GestureModel::load(plain.out)->config().compensate_camera_motion);
}

// Caches of more frames than the model takes (here 8 for a 4-frame model): training draws 4 of
// them, one from each pair, and validation takes each pair's first; fewer frames than the model
// takes, or a set of caches with different numbers, is refused, naming the clip.
TEST(Training, DrawsTheModelsFramesFromCachesThatHoldMore) {
  TempDir dir;
  const auto data = write_tiny_cached_dataset(dir, 15);
  ASSERT_FALSE(data.empty());
  CacheOptions cache;
  cache.data = data;
  cache.out = data / "cache-8";
  cache.front_end.selection.frames = 8;
  cache.front_end.tensor.crop.size_px = 32;
  cache.threads = 2;
  ASSERT_TRUE(build_cache(cache).ok());

  TrainConfig config = tiny_train_config(2);
  config.augment.enabled = true;
  TrainRun run = tiny_train_run(dir, data);
  run.train_caches = {data / "cache-8"};
  run.val_caches = {data / "cache-8"};
  const auto trained = train_model(config, run);
  ASSERT_TRUE(trained.ok()) << trained.error().message;
  EXPECT_EQ(trained->train_clips, 13);
  EXPECT_EQ(trained->epochs.size(), 2U);
  EXPECT_EQ(GestureModel::load(run.out)->config().frames, 4);

  config.model.frames = 10;
  const auto fewer = train_model(config, run);
  ASSERT_FALSE(fewer.ok());
  EXPECT_NE(fewer.error().message.find("8 frames of 32 px, the model takes 10 of 32 (or more "
                                       "frames, to draw from)"),
            std::string::npos)
      << fewer.error().message;

  config.model.frames = 4;
  run.train_caches = {data / "cache-8", data / "cache"};
  const auto mixed = train_model(config, run);
  ASSERT_FALSE(mixed.ok());
  EXPECT_NE(mixed.error().message.find("4 frames, the set's first clip 8: every clip must have "
                                       "as many"),
            std::string::npos)
      << mixed.error().message;
}

// Frame selection is not architecture: a model fine-tuned from --init on caches selected with
// another time weight learns those frames, and the model written says which weight it needs.
TEST(Training, FineTuningMovesAModelToTheConfigurationsSelectionTimeWeight) {
  TempDir dir;
  const auto data = write_tiny_cached_dataset(dir, 14);
  ASSERT_FALSE(data.empty());
  TrainConfig config = tiny_train_config(1);
  TrainRun run = tiny_train_run(dir, data);
  ASSERT_TRUE(train_model(config, run).ok());

  // The same tensors, recorded as selected with weight 4.
  const auto record = data / "cache" / "cache.json";
  std::string text;
  {
    std::ifstream in(record);
    text.assign(std::istreambuf_iterator<char>(in), {});
  }
  const std::string weight_one = "\"time_weight\":1.0";
  ASSERT_NE(text.find(weight_one), std::string::npos) << text;
  text.replace(text.find(weight_one), weight_one.size(), "\"time_weight\":4.0");
  std::ofstream(record) << text;

  config.model.selection_time_weight = 4.0;
  TrainRun tune = run;
  tune.init = run.out;
  tune.out = dir.path() / "tuned.pt";
  const auto tuned = train_model(config, tune);
  ASSERT_TRUE(tuned.ok()) << tuned.error().message;
  const auto written = GestureModel::load(tune.out);
  ASSERT_TRUE(written.ok()) << written.error().message;
  EXPECT_EQ(written->config().selection_time_weight, 4.0);
}

TEST(TrainConfig, UnknownKeysAndBadValuesAreNamed) {
  TempDir dir;
  std::ofstream(dir.path() / "a.json") << R"({"epochs": 3, "augment": {"flip": 1}})";
  auto a = load_train_config(dir.path() / "a.json");
  ASSERT_FALSE(a.ok());
  EXPECT_EQ(a.error().message, (dir.path() / "a.json").string() + ": augment: unknown key 'flip'");
  std::ofstream(dir.path() / "b.json") << R"({"loss": "hinge"})";
  auto b = load_train_config(dir.path() / "b.json");
  ASSERT_FALSE(b.ok());
  EXPECT_NE(b.error().message.find("loss must be"), std::string::npos);
  std::ofstream(dir.path() / "o.json") << R"({"optimizer": "sgd"})";
  auto sgd = load_train_config(dir.path() / "o.json");
  ASSERT_FALSE(sgd.ok());
  EXPECT_EQ(sgd.error().message, (dir.path() / "o.json").string() +
                                     ": optimizer must be \"lion\" or \"adamw\", is \"sgd\"");
  std::ofstream(dir.path() / "k.json") << R"({"keep": "best"})";
  auto keep = load_train_config(dir.path() / "k.json");
  ASSERT_FALSE(keep.ok());
  EXPECT_EQ(keep.error().message,
            (dir.path() / "k.json").string() +
                ": keep must be \"val-loss\" or \"val-accuracy\", is \"best\"");
  std::ofstream(dir.path() / "c.json") << R"({"epochs": 3, "model": {"use_stg": false}})";
  auto c = load_train_config(dir.path() / "c.json");
  ASSERT_TRUE(c.ok()) << c.error().message;
  EXPECT_EQ(c->epochs, 3);
  EXPECT_FALSE(c->model.use_stg);
}

// Drawing frames from longer caches is on unless a configuration turns it off; only the off
// is written, so that the configurations from before it read the same.
TEST(TrainConfig, JitterFramesIsOnByDefaultAndWrittenOnlyWhenOff) {
  TrainConfig config;
  EXPECT_TRUE(config.augment.jitter_frames);
  EXPECT_EQ(train_config_to_json(config).find("jitter_frames"), std::string::npos);
  config.augment.jitter_frames = false;
  const std::string off = train_config_to_json(config);
  EXPECT_NE(off.find("\"jitter_frames\": false"), std::string::npos) << off;
  const auto read = parse_train_config(off, "off.json");
  ASSERT_TRUE(read.ok()) << read.error().message;
  EXPECT_FALSE(read->augment.jitter_frames);
}

// Weight averaging is off by default and written only when on; a decay of 1 or more is refused.
TEST(TrainConfig, WeightAverageIsOffByDefaultWrittenOnlyWhenOnAndBelowOne) {
  TrainConfig config;
  EXPECT_EQ(config.weight_average_decay, 0.0);
  EXPECT_EQ(train_config_to_json(config).find("weight_average_decay"), std::string::npos);
  config.weight_average_decay = 0.999;
  const auto read = parse_train_config(train_config_to_json(config), "on.json");
  ASSERT_TRUE(read.ok()) << read.error().message;
  EXPECT_EQ(read->weight_average_decay, 0.999);
  const auto refused = parse_train_config(R"({"weight_average_decay": 1})", "one.json");
  ASSERT_FALSE(refused.ok());
  EXPECT_EQ(refused.error().message,
            "one.json: weight_average_decay must be at least 0 (off) and below 1, is 1.000000");
}

// Pose supervision is off by default and written only when on; it needs DiG-Net's features.
TEST(TrainConfig, PoseLossIsOffByDefaultWrittenOnlyWhenOnAndNeedsDigNet) {
  TrainConfig config;
  EXPECT_EQ(config.pose_loss_weight, 0.0);
  EXPECT_EQ(train_config_to_json(config).find("pose_loss_weight"), std::string::npos);
  config.pose_loss_weight = 0.5;
  const auto read = parse_train_config(train_config_to_json(config), "on.json");
  ASSERT_TRUE(read.ok()) << read.error().message;
  EXPECT_EQ(read->pose_loss_weight, 0.5);
  const auto negative = parse_train_config(R"({"pose_loss_weight": -1})", "neg.json");
  ASSERT_FALSE(negative.ok());
  EXPECT_EQ(negative.error().message,
            "neg.json: pose_loss_weight must be in [0, 100] (0: off), is -1.000000");
  const auto elsewhere = parse_train_config(R"({"pose_head_features": "graph"})", "w.json");
  ASSERT_FALSE(elsewhere.ok());
  EXPECT_EQ(elsewhere.error().message,
            "w.json: pose_head_features must be \"dada\", \"stem\" or \"pixels\", is \"graph\"");
  const auto streamed = parse_train_config(
      R"({"pose_head_features": "stem", "model": {"pose_stream": true}})", "s.json");
  ASSERT_FALSE(streamed.ok());
  EXPECT_EQ(streamed.error().message,
            "s.json: pose_head_features and pose_head_layers need model.pose_stream off (the "
            "stream's head is the model's own)");
  const auto deep = parse_train_config(R"({"pose_head_layers": 5})", "d.json");
  ASSERT_FALSE(deep.ok());
  EXPECT_EQ(deep.error().message, "d.json: pose_head_layers must be 1 to 4, is 5");
  const auto baseline =
      parse_train_config(R"({"pose_loss_weight": 1, "model": {"architecture": "i3d"}})", "b.json");
  ASSERT_FALSE(baseline.ok());
  EXPECT_EQ(baseline.error().message,
            "b.json: pose_loss_weight needs model.architecture \"dignet\" (the pose head reads "
            "DiG-Net's features), is \"i3d\"");
}

// A configuration that names a base is that base with its own keys merged over it: nested
// objects key by key, a base of a base in turn, the path relative to the naming file.
TEST(TrainConfig, ABaseIsMergedUnderTheFilesOwnKeys) {
  TempDir dir;
  std::filesystem::create_directories(dir.path() / "runs");
  std::ofstream(dir.path() / "base.json")
      << R"({"epochs": 5, "batch_size": 8, "model": {"stem_channels": 40, "frames": 12}})";
  std::ofstream(dir.path() / "runs" / "wide.json")
      << R"({"base": "../base.json", "epochs": 7, "model": {"stem_channels": 48}})";
  std::ofstream(dir.path() / "runs" / "wider.json")
      << R"({"base": "wide.json", "model": {"graph_channels": 96}})";
  const auto wider = load_train_config(dir.path() / "runs" / "wider.json");
  ASSERT_TRUE(wider.ok()) << wider.error().message;
  EXPECT_EQ(wider->epochs, 7);
  EXPECT_EQ(wider->batch_size, 8);
  EXPECT_EQ(wider->model.stem_channels, 48);
  EXPECT_EQ(wider->model.frames, 12);
  EXPECT_EQ(wider->model.graph_channels, 96);
  const auto base = load_train_config(dir.path() / "base.json");
  ASSERT_TRUE(base.ok()) << base.error().message;
  EXPECT_EQ(base->model.stem_channels, 40);
}

TEST(TrainConfig, AMissingCyclicOrBadBaseIsNamed) {
  TempDir dir;
  const std::filesystem::path missing = dir.path() / "m.json";
  std::ofstream(missing) << R"({"base": "none.json"})";
  auto m = load_train_config(missing);
  ASSERT_FALSE(m.ok());
  EXPECT_EQ(m.error().message, missing.string() + ": base: " + (dir.path() / "none.json").string() +
                                   ": cannot open the training configuration");
  std::ofstream(dir.path() / "x.json") << R"({"base": "y.json"})";
  std::ofstream(dir.path() / "y.json") << R"({"base": "x.json"})";
  auto cycle = load_train_config(dir.path() / "x.json");
  ASSERT_FALSE(cycle.ok());
  EXPECT_NE(cycle.error().message.find("configurations deep (a cycle?)"), std::string::npos)
      << cycle.error().message;
  std::ofstream(dir.path() / "n.json") << R"({"base": 3})";
  auto number = load_train_config(dir.path() / "n.json");
  ASSERT_FALSE(number.ok());
  EXPECT_EQ(number.error().message,
            (dir.path() / "n.json").string() + ": base: must be a file name");
  std::ofstream(dir.path() / "u.json") << R"({"base": "m2.json", "epochz": 1})";
  std::ofstream(dir.path() / "m2.json") << R"({"epochs": 2})";
  auto unknown = load_train_config(dir.path() / "u.json");
  ASSERT_FALSE(unknown.ok());
  EXPECT_NE(unknown.error().message.find("unknown key 'epochz'"), std::string::npos)
      << unknown.error().message;
}

}  // namespace
}  // namespace digfleet::perception

namespace digfleet::perception {
namespace {

TEST(SelectClips, KeepsEverythingByDefaultInCacheOrder) {
  const std::vector<int> labels = {3, 1, 4, 1, 5};
  EXPECT_EQ(select_clips(labels, {}), (std::vector<int>{0, 1, 2, 3, 4}));
}

TEST(SelectClips, FiltersLabelsAndCapsEachLabelAndTheTotal) {
  std::vector<int> labels;
  for (int i = 0; i < 60; ++i) labels.push_back(i % 6);  // ten clips of each of labels 0..5
  ClipSelection only;
  only.labels = {0, 2};
  const auto kept = select_clips(labels, only);
  ASSERT_EQ(kept.size(), 20U);
  for (const int i : kept) EXPECT_TRUE(labels[i] == 0 || labels[i] == 2);

  ClipSelection few_shot;
  few_shot.per_label_limit = {{4, 1}, {5, 3}};
  std::map<int, int> count;
  for (const int i : select_clips(labels, few_shot)) ++count[labels[i]];
  EXPECT_EQ(count, (std::map<int, int>{{0, 10}, {1, 10}, {2, 10}, {3, 10}, {4, 1}, {5, 3}}));

  ClipSelection subset;
  subset.max_clips = 7;
  const auto seven = select_clips(labels, subset);
  EXPECT_EQ(seven.size(), 7U);
  EXPECT_TRUE(std::is_sorted(seven.begin(), seven.end()));
}

TEST(SelectClips, TheDrawIsFixedBySeedAndDiffersAcrossSeeds) {
  std::vector<int> labels(100, 0);
  ClipSelection a;
  a.max_clips = 10;
  a.seed = 7;
  ClipSelection b = a;
  b.seed = 8;
  EXPECT_EQ(select_clips(labels, a), select_clips(labels, a));
  EXPECT_NE(select_clips(labels, a), select_clips(labels, b));
}

}  // namespace
}  // namespace digfleet::perception
