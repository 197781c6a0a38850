#pragma once
// Subcommand registration: each subcommand lives in its own file and adds itself to the app.

#include <CLI/CLI.hpp>
#include <functional>

namespace digfleet::app {

// A registered subcommand's action; returns the process exit code.
using Action = std::function<int()>;

// Adds `synth` to the app; the returned action runs it once the command line is parsed.
Action add_synth_command(CLI::App& app);
Action add_interpret_command(CLI::App& app);
Action add_grammar_command(CLI::App& app);  // `grammar check FILE`
Action add_detect_eval_command(CLI::App& app);
Action add_preprocess_command(CLI::App& app);
Action add_train_detector_command(CLI::App& app);
Action add_train_command(CLI::App& app);
Action add_eval_command(CLI::App& app);
Action add_compare_command(CLI::App& app);  // `compare A B --data DIR`: paired predictions
Action add_finetune_command(CLI::App& app);
Action add_experiments_command(CLI::App& app);
Action add_recognize_command(CLI::App& app);
Action add_coordinator_command(CLI::App& app);  // `coordinator`: fleet coordinator over DDS
Action add_robot_command(CLI::App& app);        // `robot --id ID`: one robot agent over DDS
Action add_run_command(CLI::App& app);          // `run SCENARIO.yaml`: one end-to-end scenario
Action add_evaluate_command(CLI::App& app);     // `evaluate --scenarios ...`: a batch of them
Action add_eval_stream_command(CLI::App& app);  // `eval-stream`: tokens on generated sequences

}  // namespace digfleet::app
