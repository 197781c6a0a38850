// digfleet: the DiG-Fleet command line. See DESIGN.md for the subcommand contract.

#include <CLI/CLI.hpp>
#include <iostream>
#include <map>

#include "commands.hpp"

int main(int argc, char** argv) {
  CLI::App app{"DiG-Fleet: hyper-range gesture-commanded multi-robot system"};
  app.set_version_flag("--version", std::string("digfleet ") + DIGFLEET_VERSION);
  app.require_subcommand(1);
  std::map<const CLI::App*, digfleet::app::Action> actions;
  const auto add = [&](const char* name, digfleet::app::Action action) {
    actions[app.get_subcommand(name)] = action;
  };
  add("synth", digfleet::app::add_synth_command(app));
  add("interpret", digfleet::app::add_interpret_command(app));
  add("grammar", digfleet::app::add_grammar_command(app));
  add("detect-eval", digfleet::app::add_detect_eval_command(app));
  add("preprocess", digfleet::app::add_preprocess_command(app));
  add("train-detector", digfleet::app::add_train_detector_command(app));
  add("train", digfleet::app::add_train_command(app));
  add("eval", digfleet::app::add_eval_command(app));
  add("compare", digfleet::app::add_compare_command(app));
  add("finetune", digfleet::app::add_finetune_command(app));
  add("experiments", digfleet::app::add_experiments_command(app));
  add("recognize", digfleet::app::add_recognize_command(app));
#ifdef DIGFLEET_HAVE_FLEET
  add("coordinator", digfleet::app::add_coordinator_command(app));
  add("robot", digfleet::app::add_robot_command(app));
#endif
#ifdef DIGFLEET_HAVE_SCENARIOS
  add("run", digfleet::app::add_run_command(app));
  add("evaluate", digfleet::app::add_evaluate_command(app));
  add("eval-stream", digfleet::app::add_eval_stream_command(app));
#endif
  // Name an unknown subcommand rather than only saying one is required.
  if (argc > 1 && argv[1][0] != '-') {
    bool known = false;
    for (const auto& [command, action] : actions) known = known || command->get_name() == argv[1];
    if (!known) {
      std::cerr << "digfleet: unknown subcommand '" << argv[1] << "' (see digfleet --help)\n";
      return 2;
    }
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  for (const auto& [command, action] : actions) {
    if (command->parsed()) return action();
  }
  std::cerr << "digfleet: no subcommand given (see --help)\n";
  return 2;
}
