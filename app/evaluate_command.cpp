// digfleet evaluate: many scenarios x seeds, each `digfleet run` in its own process (in parallel),
// aggregated into sequence accuracy, token accuracy, command success, false commands, collisions.

#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>
#include <thread>

#include "commands.hpp"
#include "digfleet/scenarios/runner.hpp"

namespace digfleet::app {
namespace {

struct EvaluateArguments {
  std::vector<std::string> scenarios;
  int seeds = 1;
  std::string json_out;
  std::string report;
  std::string model;
  int jobs = 0;
};

struct Job {
  std::string scenario;
  int seed = 1;
  std::filesystem::path json;
};

std::vector<std::filesystem::path> expand(const std::vector<std::string>& paths) {
  std::vector<std::filesystem::path> out;
  for (const auto& p : paths) {
    if (std::filesystem::is_directory(p)) {
      std::vector<std::filesystem::path> files;
      for (const auto& e : std::filesystem::directory_iterator(p)) {
        if (e.path().extension() == ".yaml") files.push_back(e.path());
      }
      std::sort(files.begin(), files.end());
      out.insert(out.end(), files.begin(), files.end());
    } else {
      out.emplace_back(p);
    }
  }
  return out;
}

pid_t spawn(const Job& job, const std::string& model) {
  const pid_t pid = fork();
  if (pid != 0) return pid;
  std::vector<std::string> args = {
      "digfleet",        "run",    job.scenario, "--seed", std::to_string(job.seed), "--json",
      job.json.string(), "--quiet"};
  if (!model.empty()) {
    args.push_back("--model");
    args.push_back(model);
  }
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  execv("/proc/self/exe", argv.data());
  _exit(127);
}

void write_report(const std::filesystem::path& dir, const scenarios::Evaluation& e,
                  const std::vector<scenarios::RunSummary>& runs) {
  std::filesystem::create_directories(dir);
  std::ofstream md(dir / "report.md");
  md << "# DiG-Fleet evaluation\n\n"
     << "| metric | value |\n| --- | --- |\n"
     << "| runs | " << e.runs << " |\n| sequences | " << e.sequences << " |\n"
     << "| sequence accuracy | " << e.sequence_accuracy << " |\n"
     << "| token accuracy | " << e.token_accuracy << " |\n"
     << "| command success rate | " << e.command_success_rate << " |\n"
     << "| false commands | " << e.false_commands << " (" << e.false_commands_per_hour
     << " per hour of null time) |\n| collisions | " << e.collisions << " |\n"
     << "| wall time per simulated minute | " << e.wall_time_per_sim_minute_s << " s |\n\n"
     << "## By distance\n\n| band (m) | sequences | sequence accuracy | token accuracy |\n| --- | "
        "--- | --- | --- |\n";
  for (const auto& b : e.by_distance) {
    md << "| " << b.min_m << "-" << b.max_m << " | " << b.sequences << " | " << b.sequence_accuracy
       << " | " << b.token_accuracy << " |\n";
  }
  md << "\n## By condition\n\n| condition | sequences | sequence accuracy | token accuracy |\n| "
        "--- | --- | --- | --- |\n";
  for (const auto& c : e.by_condition) {
    md << "| " << c.condition << " | " << c.sequences << " | " << c.sequence_accuracy << " | "
       << c.token_accuracy << " |\n";
  }
  md << "\n## Failed runs\n\n";
  for (const auto& r : runs) {
    if (r.success) continue;
    md << "- " << r.scenario << " seed " << r.seed << " at " << r.distance_m << " m: expected "
       << r.expected_tokens.size() << " tokens, recognized " << r.recognized_tokens.size()
       << " (timeline in runs/" << r.scenario << "-" << r.seed << ".json)\n";
  }
}

int run_evaluate(const EvaluateArguments& a) {
  const auto files = expand(a.scenarios);
  if (files.empty()) {
    std::cerr << "digfleet evaluate: --scenarios: no scenario files\n";
    return 2;
  }
  // Check every scenario before anything runs.
  scenarios::LoadOptions load;
  if (!a.model.empty()) load.model = a.model;
  std::vector<Job> jobs;
  const std::filesystem::path out_dir = a.report.empty()
                                            ? std::filesystem::temp_directory_path() /
                                                  ("digfleet-evaluate-" + std::to_string(getpid()))
                                            : std::filesystem::path(a.report);
  std::filesystem::create_directories(out_dir / "runs");
  for (const auto& f : files) {
    Result<scenarios::Scenario> s = scenarios::load_scenario(f, load);
    if (!s) {
      std::cerr << "digfleet evaluate: " << s.error().message << '\n';
      return 1;
    }
    for (int seed = 1; seed <= a.seeds; ++seed) {
      jobs.push_back(
          {f.string(), seed, out_dir / "runs" / (s->name + "-" + std::to_string(seed) + ".json")});
    }
  }
  const int parallel = a.jobs > 0 ? a.jobs : std::max(1u, std::thread::hardware_concurrency());
  std::map<pid_t, std::size_t> running;
  std::size_t next = 0, done = 0;
  int failed_processes = 0;
  const bool terminal = isatty(fileno(stderr)) != 0;
  while (done < jobs.size()) {
    while (next < jobs.size() && static_cast<int>(running.size()) < parallel) {
      running[spawn(jobs[next], a.model)] = next;
      ++next;
    }
    int status = 0;
    const pid_t pid = wait(&status);
    if (pid < 0) break;
    running.erase(pid);
    ++done;
    if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) ++failed_processes;
    const int width = 30, filled = static_cast<int>(width * done / jobs.size());
    std::cerr << (terminal ? "\r" : "") << "digfleet evaluate: [" << std::string(filled, '#')
              << std::string(width - filled, '.') << "] " << done << "/" << jobs.size() << " runs"
              << (terminal ? "" : "\n") << std::flush;
  }
  if (terminal) std::cerr << '\n';
  std::vector<scenarios::RunSummary> runs;
  for (const Job& job : jobs) {
    std::ifstream in(job.json);
    if (!in) {
      std::cerr << "digfleet evaluate: " << job.scenario << " seed " << job.seed
                << ": the run failed (no result)\n";
      continue;
    }
    std::stringstream text;
    text << in.rdbuf();
    Result<scenarios::RunSummary> s = scenarios::summary_from_json(text.str(), job.json.string());
    if (!s) {
      std::cerr << "digfleet evaluate: " << s.error().message << '\n';
      continue;
    }
    runs.push_back(std::move(s.value()));
  }
  const scenarios::Evaluation e = scenarios::evaluate_runs(runs);
  std::ofstream out(a.json_out);
  if (!(out << scenarios::evaluation_to_json(e, runs) << '\n')) {
    std::cerr << "digfleet evaluate: --json: cannot write " << a.json_out << '\n';
    return 1;
  }
  if (!a.report.empty()) write_report(a.report, e, runs);
  std::cout << "sequences " << e.sequences << ", sequence accuracy " << e.sequence_accuracy
            << ", token accuracy " << e.token_accuracy << ", command success "
            << e.command_success_rate << ", false commands " << e.false_commands << ", collisions "
            << e.collisions << '\n';
  return failed_processes == 0 && static_cast<std::size_t>(runs.size()) == jobs.size() ? 0 : 1;
}

}  // namespace

Action add_evaluate_command(CLI::App& app) {
  auto args = std::make_shared<EvaluateArguments>();
  CLI::App* cmd = app.add_subcommand("evaluate", "Run many scenarios and seeds and aggregate");
  cmd->add_option("--scenarios", args->scenarios, "Scenario files or folders")->required();
  cmd->add_option("--seeds", args->seeds, "Seeds 1..N per scenario")->check(CLI::PositiveNumber);
  cmd->add_option("--json", args->json_out, "Write the aggregate JSON here")->required();
  cmd->add_option("--report", args->report,
                  "Write report.md and every run's JSON into this folder");
  cmd->add_option("--model", args->model, "Replace every scenario's model file");
  cmd->add_option("--jobs", args->jobs, "Parallel processes (default: the CPU count)");
  return [args] { return run_evaluate(*args); };
}

}  // namespace digfleet::app
