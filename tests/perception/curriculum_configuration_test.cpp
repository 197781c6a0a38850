// The curriculum's training configurations in models/ (make dignet) against the model they
// trained: each stage's network and frame selection is the shipped model's, so that every
// stage's --init fits and the front end selects frames as every stage's caches did.

#include <gtest/gtest.h>

#include <string>

#include "digfleet/perception/gesture_model.hpp"
#include "digfleet/perception/training.hpp"

namespace digfleet::perception {
namespace {

const std::string kModels = std::string(DIGFLEET_SOURCE_DIR) + "/models/";

TEST(CurriculumConfiguration, EveryStageDescribesTheShippedModel) {
  const auto shipped = GestureModel::load(kModels + "dignet.pt");
  ASSERT_TRUE(shipped.ok()) << shipped.error().message;
  for (const char* stage : {"dignet-near-train.json", "dignet-train.json",
                            "dignet-detector-train.json", "dignet-views-train.json"}) {
    const auto config = load_train_config(kModels + stage);
    ASSERT_TRUE(config.ok()) << config.error().message;
    EXPECT_EQ(model_config_to_json(config->model), model_config_to_json(shipped->config()))
        << stage;
    EXPECT_EQ(config->keep, "val-accuracy") << stage;
  }
}

}  // namespace
}  // namespace digfleet::perception
