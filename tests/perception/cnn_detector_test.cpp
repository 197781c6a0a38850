// The CNN person detector's pieces: targets, decoding, loss, input, model files and training.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>

#include "detector/center_net.hpp"
#include "digfleet/perception/cnn_detector.hpp"
#include "digfleet/perception/gesture_model.hpp"
#include "test_support.hpp"

namespace digfleet::perception {
namespace {

using testing_support::TempDir;
using testing_support::write_clips;

TEST(CnnDetectorTargets, PeakAtTheCentreCellWithItsOffsetAndLogSize) {
  // Centre (48, 44) px: cell (12, 11) at stride 4, offset 0; 16 x 48 px is 4 x 12 cells.
  const auto t = detector::encode_targets({cv::Rect2d(40, 20, 16, 48)}, 32, 32);
  EXPECT_EQ(t.heat[0][11][12].item<float>(), 1.0f);
  EXPECT_EQ(t.mask.sum().item<float>(), 1.0f);
  EXPECT_EQ(t.mask[0][11][12].item<float>(), 1.0f);
  EXPECT_EQ(t.regression[0][11][12].item<float>(), 0.0f);
  EXPECT_EQ(t.regression[1][11][12].item<float>(), 0.0f);
  EXPECT_FLOAT_EQ(t.regression[2][11][12].item<float>(), std::log(4.0f));
  EXPECT_FLOAT_EQ(t.regression[3][11][12].item<float>(), std::log(12.0f));
  // Gaussian spread: sigma 0.667 cells across, 2 cells down.
  EXPECT_FLOAT_EQ(t.heat[0][11][13].item<float>(),
                  static_cast<float>(std::exp(-1.0 / (2 * (4.0 / 6) * (4.0 / 6)))));
  EXPECT_FLOAT_EQ(t.heat[0][13][12].item<float>(), static_cast<float>(std::exp(-4.0 / (2 * 4.0))));
  EXPECT_EQ(t.heat[0][0][0].item<float>(), 0.0f);
}

TEST(CnnDetectorTargets, RegressOnlyAtTheCentreCellsByDefault) {
  const auto t =
      detector::encode_targets({cv::Rect2d(40, 20, 16, 48), cv::Rect2d(4, 4, 8, 8)}, 32, 32);
  EXPECT_TRUE(torch::equal(t.regression_weight, t.mask));
}

TEST(CnnDetectorTargets, ACoreOfCellsLearnsTheBoxFromWhereEachCellIs) {
  // Centre cell (12, 11); sigma 0.667 cells across and 2 down, so at heat 0.5 the core is the
  // cells 1 and 2 rows above and below (heat 0.88 and 0.61) and none beside (heat 0.32).
  const auto t = detector::encode_targets({cv::Rect2d(40, 20, 16, 48)}, 32, 32, 0.5);
  EXPECT_EQ(t.mask.sum().item<float>(), 1.0f);
  EXPECT_EQ(t.regression_weight[0][11][12].item<float>(), 1.0f);
  EXPECT_EQ(t.regression_weight[0][11][13].item<float>(), 0.0f);
  EXPECT_FLOAT_EQ(t.regression_weight[0][13][12].item<float>(),
                  static_cast<float>(std::exp(-4.0 / (2 * 4.0))));
  EXPECT_EQ(t.regression_weight[0][14][12].item<float>(), 0.0f);  // heat 0.32
  EXPECT_EQ((t.regression_weight > 0).sum().item<int64_t>(), 5);
  EXPECT_FLOAT_EQ(t.regression[1][13][12].item<float>(), -2.0f);  // the centre is 2 cells up
  EXPECT_FLOAT_EQ(t.regression[1][9][12].item<float>(), 2.0f);
  EXPECT_EQ(t.regression[0][13][12].item<float>(), 0.0f);
  EXPECT_FLOAT_EQ(t.regression[2][13][12].item<float>(), std::log(4.0f));
  EXPECT_FLOAT_EQ(t.regression[3][13][12].item<float>(), std::log(12.0f));
}

TEST(CnnDetectorTargets, ACellTwoPeopleShareEquallyStaysWithTheFirstAndCentresStayTheirOwn) {
  // Two 8 x 8 px people (sigma 0.6 cells) with centre cells 2 apart: the cell between them has the
  // same heat for both, the first keeps it; a centre cell is never taken by the other person.
  const auto t =
      detector::encode_targets({cv::Rect2d(0, 0, 8, 8), cv::Rect2d(8, 0, 8, 8)}, 4, 6, 0.01);
  EXPECT_EQ(t.mask[0][1][1].item<float>(), 1.0f);
  EXPECT_EQ(t.mask[0][1][3].item<float>(), 1.0f);
  EXPECT_FLOAT_EQ(t.regression[0][1][2].item<float>(), -1.0f);  // the first person's centre
  EXPECT_FLOAT_EQ(t.regression[0][1][1].item<float>(), 0.0f);
  EXPECT_FLOAT_EQ(t.regression[0][1][3].item<float>(), 0.0f);
  EXPECT_FLOAT_EQ(t.regression[0][1][4].item<float>(), -1.0f);  // the second's, beyond it
}

TEST(CnnDetectorTargets, AFrameWithoutAPersonIsAllBackground) {
  const auto t = detector::encode_targets({}, 8, 10);
  EXPECT_EQ(t.heat.sum().item<float>(), 0.0f);
  EXPECT_EQ(t.mask.sum().item<float>(), 0.0f);
  EXPECT_EQ(t.heat.sizes(), (std::vector<int64_t>{1, 8, 10}));
}

// A network output that says exactly what the targets say.
torch::Tensor output_from_targets(const detector::Targets& t) {
  const auto heat = t.heat.clamp(1e-6, 1 - 1e-6);
  return torch::cat({torch::log(heat / (1 - heat)), t.regression}, 0);
}

TEST(CnnDetectorDecode, InvertsTheTargetsOfTwoPeople) {
  const cv::Rect2d near(21.5, 10.25, 30.5, 90.0), far(150.75, 60.5, 7.25, 19.5);
  const auto t = detector::encode_targets({near, far}, 40, 50);
  CnnDetectorOptions options;
  options.min_score = 0.5;
  const auto found = detector::decode(output_from_targets(t), 200, 160, options);
  ASSERT_EQ(found.size(), 2u);
  for (const auto& d : found) {
    const cv::Rect2d& truth = d.box.x < 100 ? near : far;
    EXPECT_NEAR(d.box.x, truth.x, 1e-3);
    EXPECT_NEAR(d.box.y, truth.y, 1e-3);
    EXPECT_NEAR(d.box.width, truth.width, 1e-3);
    EXPECT_NEAR(d.box.height, truth.height, 1e-3);
    EXPECT_NEAR(d.score, 1.0, 1e-5);
  }
}

// The targets of a mirrored frame (80 px across, 20 cells), mapped back, are the frame's own: the
// heat everywhere, the offsets and sizes at the person's centre cell.
TEST(CnnDetectorMirror, MapsTheMirroredFramesOutputBackOntoTheFramesCells) {
  const cv::Rect2d box(21.5, 10.25, 14.5, 30.0);  // centre x 28.75 px: cell 7, offset 0.1875
  const cv::Rect2d mirrored(80 - box.x - box.width, box.y, box.width, box.height);
  const auto t = detector::encode_targets({box}, 16, 20);
  const auto back =
      detector::unmirror_output(output_from_targets(detector::encode_targets({mirrored}, 16, 20)));
  const auto own = output_from_targets(t);
  ASSERT_EQ(back.sizes(), own.sizes());
  EXPECT_TRUE(torch::allclose(back[0], own[0], 0, 1e-5));
  for (int c = 1; c < 5; ++c) {
    EXPECT_NEAR(back[c][6][7].item<float>(), own[c][6][7].item<float>(), 1e-5) << c;
  }
  EXPECT_FLOAT_EQ(back[1][6][7].item<float>(), 0.1875f);
  // A batch maps each image alike.
  const auto batch = detector::unmirror_output(torch::stack({own, own}));
  EXPECT_TRUE(torch::equal(batch[1], detector::unmirror_output(own)));
}

TEST(CnnDetectorDecode, ClipsBoxesToTheImageAndKeepsTheBestOfMax) {
  const auto t = detector::encode_targets(
      {cv::Rect2d(-10, 0, 30, 40), cv::Rect2d(60, 0, 10, 30), cv::Rect2d(100, 0, 10, 30)}, 20, 40);
  CnnDetectorOptions options;
  options.min_score = 0.5;
  options.max_detections = 2;
  const auto found = detector::decode(output_from_targets(t), 160, 80, options);
  ASSERT_EQ(found.size(), 2u);
  for (const auto& d : found) EXPECT_GE(d.box.x, 0.0);
}

TEST(CnnDetectorLoss, IsNearZeroForAPerfectOutputAndAddsTheRegressionError) {
  auto t = detector::encode_targets({cv::Rect2d(40, 20, 16, 48)}, 32, 32);
  auto perfect = output_from_targets(t);
  // Background pushed to certainty; the centre is certain.
  perfect[0] = torch::where(t.mask[0] > 0, torch::full_like(perfect[0], 20.0),
                            torch::full_like(perfect[0], -20.0));
  const auto loss =
      detector::center_loss(perfect.unsqueeze(0), t.heat.unsqueeze(0), t.regression.unsqueeze(0),
                            t.mask.unsqueeze(0), t.regression_weight.unsqueeze(0));
  EXPECT_LT(loss.item<double>(), 1e-3);
  auto off = perfect.clone();
  off[3][11][12] += 0.5;  // log width off by 0.5
  const auto worse =
      detector::center_loss(off.unsqueeze(0), t.heat.unsqueeze(0), t.regression.unsqueeze(0),
                            t.mask.unsqueeze(0), t.regression_weight.unsqueeze(0));
  EXPECT_NEAR(worse.item<double>() - loss.item<double>(), 0.5, 1e-5);
}

TEST(CnnDetectorLoss, AveragesTheRegressionErrorOverTheCoreWithItsWeights) {
  auto t = detector::encode_targets({cv::Rect2d(40, 20, 16, 48)}, 32, 32, 0.5);
  auto perfect = output_from_targets(t);
  perfect[0] = torch::where(t.mask[0] > 0, torch::full_like(perfect[0], 20.0),
                            torch::full_like(perfect[0], -20.0));
  const auto loss_of = [&](const torch::Tensor& output) {
    return detector::center_loss(output.unsqueeze(0), t.heat.unsqueeze(0),
                                 t.regression.unsqueeze(0), t.mask.unsqueeze(0),
                                 t.regression_weight.unsqueeze(0))
        .item<double>();
  };
  auto off = perfect.clone();
  off[4][13][12] += 0.5;  // log height off by 0.5 two cells below the centre
  const double weight = std::exp(-4.0 / 8), core = 1 + 2 * std::exp(-1.0 / 8) + 2 * weight;
  EXPECT_NEAR(loss_of(off) - loss_of(perfect), 0.5 * weight / core, 1e-5);
}

TEST(CnnDetectorInput, PadsToMultiplesOf32AndCentresTheValues) {
  const cv::Mat white(40, 50, CV_8UC3, cv::Scalar(255, 255, 255));
  const auto input = detector::frame_to_input(white);
  EXPECT_EQ(input.sizes(), (std::vector<int64_t>{1, 3, 64, 64}));
  EXPECT_FLOAT_EQ(input.min().item<float>(), 0.5f);  // padding replicates the border
  const cv::Mat black(32, 32, CV_8UC3, cv::Scalar(0, 0, 0));
  EXPECT_FLOAT_EQ(detector::frame_to_input(black).max().item<float>(), -0.5f);
}

TEST(CnnDetectorNetwork, MapsAFrameToFiveChannelsAtAQuarterOfItsSize) {
  detector::CenterNet net(CnnDetectorConfig{});
  net->eval();
  const auto out = net->forward(torch::zeros({2, 3, 96, 128}));
  EXPECT_EQ(out.sizes(), (std::vector<int64_t>{2, 5, 24, 32}));
  // The heat map starts at the prior of 0.01.
  EXPECT_NEAR(torch::sigmoid(out[0][0]).mean().item<double>(), 0.01, 0.01);
}

TEST(CnnDetectorRegionScale, IsTheLargestScaleThatFitsTheRegionToTheTrainingCrop) {
  const std::vector<double> scales = {1.0, 0.5, 0.25};
  EXPECT_EQ(region_scale({96, 96}, scales), 1.0);              // a far person: full resolution
  EXPECT_EQ(region_scale({120, 256}, scales), 1.0);            // exactly the crop
  EXPECT_EQ(region_scale({300, 257}, scales), 0.5);            // the longer side decides
  EXPECT_EQ(region_scale({600, 480}, scales), 0.25);           // a near person
  EXPECT_EQ(region_scale({2000, 480}, scales), 0.25);          // nothing fits: the smallest
  EXPECT_EQ(region_scale({300, 100}, {0.25, 1.0, 0.5}), 0.5);  // in any order
}

TEST(CnnDetectorFile, MissingForeignAndTruncatedFilesGiveTheirOwnErrors) {
  TempDir dir;
  auto missing = make_cnn_detector(dir.path() / "none.pt");
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.error().message,
            (dir.path() / "none.pt").string() + ": detector model file not found");
  const auto dignet = dir.path() / "dignet.pt";
  ModelConfig config;
  config.frames = 4;
  config.size = 32;
  ASSERT_TRUE(GestureModel::create(config, 1)->save(dignet).ok());
  auto foreign = make_cnn_detector(dignet);
  ASSERT_FALSE(foreign.ok());
  EXPECT_EQ(foreign.error().message,
            dignet.string() + ": not a CNN detector model file (no digfleet-cnn-detector-1 tag)");
  const auto garbage = dir.path() / "garbage.pt";
  std::ofstream(garbage) << "not a torch archive";
  auto truncated = make_cnn_detector(garbage);
  ASSERT_FALSE(truncated.ok());
  EXPECT_NE(truncated.error().message.find(
                garbage.string() + ": cannot read the detector model (wrong or truncated file)"),
            std::string::npos);
}

// A few hundred steps on small generated clips: the loss falls, the model file it writes loads
// and answers deterministically, and a bad option is refused before any work.
TEST(CnnDetectorTraining, LossFallsAndTheWrittenModelLoads) {
  TempDir dir;
  const auto data = write_clips(dir.path(), 4, 12);
  CnnTrainingOptions o;
  o.datasets = {data};
  o.out = dir.path() / "cnn.pt";
  o.frames_per_clip = 3;
  o.steps = 120;
  o.batch_size = 4;
  o.crop_px = 64;
  o.warmup_steps = 10;
  o.threads = 2;
  std::vector<std::string> lines;
  auto report = train_cnn_detector(o, [&](const std::string& l) { lines.push_back(l); });
  ASSERT_TRUE(report.ok()) << report.error().message;
  EXPECT_EQ(report->frames, 12);
  EXPECT_LT(report->final_loss, 0.7 * report->first_loss);
  EXPECT_FALSE(lines.empty());
  auto detector = make_cnn_detector(o.out);
  ASSERT_TRUE(detector.ok()) << detector.error().message;
  const cv::Mat frame(120, 160, CV_8UC3, cv::Scalar(80, 120, 90));
  auto a = (*detector)->detect(frame);
  auto b = (*detector)->detect(frame);
  ASSERT_TRUE(a.ok());
  ASSERT_EQ(a->size(), b->size());
  for (std::size_t i = 0; i < a->size(); ++i) EXPECT_EQ((*a)[i].box, (*b)[i].box);

  // Fine-tuning from the written model starts where the first run ended, not from scratch.
  CnnTrainingOptions again = o;
  again.init = o.out;
  again.out = dir.path() / "cnn-2.pt";
  again.steps = 50;
  auto continued = train_cnn_detector(again);
  ASSERT_TRUE(continued.ok()) << continued.error().message;
  EXPECT_LT(continued->first_loss, 0.7 * report->first_loss);
  again.init = dir.path() / "none.pt";
  auto no_init = train_cnn_detector(again);
  ASSERT_FALSE(no_init.ok());
  EXPECT_EQ(no_init.error().message,
            "--init " + (dir.path() / "none.pt").string() + ": detector model file not found");

  // Fine-tuning with the box learnt over each peak's core and small people enlarged also trains
  // and writes a model that loads.
  again.init = o.out;
  again.out = dir.path() / "cnn-3.pt";
  again.regression_min_heat = 0.5;
  again.upscale_small = 0.5;
  auto core = train_cnn_detector(again);
  ASSERT_TRUE(core.ok()) << core.error().message;
  EXPECT_TRUE(std::isfinite(core->final_loss));
  EXPECT_TRUE(make_cnn_detector(again.out).ok());

  // Fine-tuning with a share of the crops on the model's own confusers trains too.
  again.regression_min_heat = 1;
  again.upscale_small = 0;
  again.out = dir.path() / "cnn-4.pt";
  again.hard_negative_rate = 0.5;
  again.hard_negative_min_score = 0.15;
  std::vector<std::string> mining_lines;
  auto hard = train_cnn_detector(again, [&](const std::string& l) { mining_lines.push_back(l); });
  ASSERT_TRUE(hard.ok()) << hard.error().message;
  EXPECT_TRUE(std::isfinite(hard->final_loss));
  EXPECT_TRUE(make_cnn_detector(again.out).ok());
  EXPECT_NE(std::find_if(mining_lines.begin(), mining_lines.end(),
                         [](const std::string& l) {
                           return l.starts_with("searched 12/12 frames for hard negatives: ");
                         }),
            mining_lines.end());

  o.hard_negative_rate = 0.5;
  auto no_miner = train_cnn_detector(o);
  ASSERT_FALSE(no_miner.ok());
  EXPECT_EQ(no_miner.error().message,
            "train-detector: hard negatives are mined with the --init model; give one");
  o.hard_negative_rate = 1.5;
  no_miner = train_cnn_detector(o);
  ASSERT_FALSE(no_miner.ok());
  EXPECT_EQ(no_miner.error().message,
            "train-detector: the share of crops on hard negatives must be in [0, 1]");
  o.hard_negative_rate = 0;

  o.crop_px = 100;
  auto bad = train_cnn_detector(o);
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.error().message, "train-detector: the crop must be a positive multiple of 32 px");
  o.crop_px = 64;
  o.upscale_small = 1.5;
  bad = train_cnn_detector(o);
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.error().message,
            "train-detector: the probability of enlarging a small person must be in [0, 1]");
  o.upscale_small = 0;
  o.regression_min_heat = 0;
  bad = train_cnn_detector(o);
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.error().message, "train-detector: the regression's minimum heat must be in (0, 1]");
  o.regression_min_heat = 1;
  o.datasets = {dir.path() / "nowhere"};
  bad = train_cnn_detector(o);
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.error().message,
            "--data " + (dir.path() / "nowhere").string() + ": no manifest.jsonl");
}

}  // namespace
}  // namespace digfleet::perception
