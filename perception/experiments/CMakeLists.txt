# digfleet_experiments: the paper's experiments on generated data (comparison with the baselines,
# ablations, accuracy against distance, training clips and window length, few-shot fine-tuning,
# robustness), behind one resumable runner. Torch-free: it trains and evaluates through
# digfleet_perception's public interface.
add_library(digfleet_experiments
  src/experiments_config.cpp
  src/run_plan.cpp
  src/cache_evaluation.cpp
  src/line_chart.cpp
  src/tables.cpp
  src/runner.cpp
)
target_include_directories(digfleet_experiments PUBLIC include PRIVATE src)
target_link_libraries(digfleet_experiments
  PUBLIC digfleet_perception
  PRIVATE opencv_imgproc opencv_imgcodecs nlohmann_json::nlohmann_json)
