// skinaid experiment: the paper's tele-assistance experiments with simulated operators.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>

#include "commands.hpp"
#include "skinaid/core/clock.hpp"
#include "skinaid/sim/experiment.hpp"
#include "skinaid/vision/experiment_assist.hpp"

namespace skinaid::tools {

namespace {

// trials.csv, summary.json, summary.md (printed), the logs' index and the plots of a result.
void write_outputs(const sim::ExperimentResult& r, const std::string& out,
                   const std::string& logs_dir, bool plots) {
  sim::write_trials_csv(r, out + "/trials.csv");
  sim::write_summary(r, out + "/summary.json", out + "/summary.md");
  if (!logs_dir.empty()) {
    std::ofstream idx(logs_dir + "/index.csv");
    idx << "file,operator,condition,phase,session,trial,task\n";
    for (const auto& t : r.trials) {
      if (t.log_file.empty()) continue;
      idx << t.log_file << ',' << t.operator_id << ',' << sim::to_string(t.condition) << ','
          << t.phase << ',' << t.session << ',' << t.trial << ',' << t.task << '\n';
    }
  }
  std::ifstream md(out + "/summary.md");
  std::cout << md.rdbuf();
  std::cout << "\nwrote " << out << "/trials.csv, summary.json, summary.md"
            << (logs_dir.empty() ? "" : ", logs/") << "\n";
  if (plots) {
    const std::string script = calib_dir() + "/../tools/plot_experiment.py";
    if (!std::filesystem::exists(script) || !std::filesystem::exists("/usr/bin/python3")) {
      std::cerr << "experiment: plots skipped (" << script << " or /usr/bin/python3 missing)\n";
    } else {
      const std::string command = "/usr/bin/python3 '" + script + "' '" + out + "'";
      if (std::system(command.c_str()) != 0)
        std::cerr << "experiment: plotting failed (see above); the data files are complete\n";
    }
  }
}

void add_merge_command(CLI::App& experiment) {
  struct Args {
    std::vector<std::string> dirs;
    std::string out;
    bool no_plots = false;
  };
  auto a = std::make_shared<Args>();
  CLI::App* cmd = experiment.add_subcommand(
      "merge", "merge the partial results of a sharded run (--shard K/N) into one result");
  cmd->add_option("dirs", a->dirs, "the shards' output directories (each with partial.json)")
      ->required()
      ->check(CLI::ExistingDirectory);
  cmd->add_option("--out", a->out, "output directory (default: build/experiment-<name>)");
  cmd->add_flag("--no-plots", a->no_plots, "do not call tools/plot_experiment.py");
  cmd->callback([a] {
    const sim::ExperimentResult r = sim::merge_partials(a->dirs);
    const std::string out =
        a->out.empty() ? calib_dir() + "/../build/experiment-" + r.config.name : a->out;
    make_directories(out);
    // The shards' run logs (one shard holds the logged operator) go to one logs/.
    std::string logs_dir;
    for (const std::string& d : a->dirs) {
      const std::filesystem::path logs = std::filesystem::path(d) / "logs";
      if (!std::filesystem::is_directory(logs)) continue;
      logs_dir = out + "/logs";
      make_directories(logs_dir);
      for (const auto& e : std::filesystem::directory_iterator(logs)) {
        if (e.path().filename() == "index.csv") continue;
        std::filesystem::copy_file(e.path(), std::filesystem::path(logs_dir) / e.path().filename(),
                                   std::filesystem::copy_options::overwrite_existing);
      }
    }
    std::fprintf(stderr, "experiment merge: %zu shards, %zu trials, %s\n", a->dirs.size(),
                 r.trials.size(), r.config.name.c_str());
    write_outputs(r, out, logs_dir, !a->no_plots);
  });
}

}  // namespace

void add_experiment_command(CLI::App& app) {
  struct Args {
    std::string config, out, shard;
    int jobs = 0, operators = 0;
    long seed = -1;
    bool quiet = false, no_plots = false, no_logs = false;
  };
  auto a = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand(
      "experiment", "run a tele-assistance experiment with simulated operators (paper sec. 4, 5)");
  a->config = calib_dir() + "/experiments/exp1.yaml";
  cmd->add_option("--config", a->config, "experiment configuration")
      ->check(CLI::ExistingFile)
      ->capture_default_str();
  cmd->add_option("--out", a->out, "output directory (default: build/experiment-<name>)");
  cmd->add_option("--jobs", a->jobs, "worker threads (default: all cores)");
  cmd->add_option("--operators", a->operators, "override the number of operators (quick runs)");
  cmd->add_option("--seed", a->seed, "override the configuration's seed");
  cmd->add_option("--shard", a->shard,
                  "K/N: run only operators i with i mod N = K-1 and write <out>/partial.json "
                  "(merge the N partials with `skinaid experiment merge`)");
  cmd->add_flag("--quiet", a->quiet, "no progress on stderr");
  cmd->add_flag("--no-plots", a->no_plots, "do not call tools/plot_experiment.py");
  cmd->add_flag("--no-logs", a->no_logs, "do not write run logs of selected trials");
  add_merge_command(*cmd);
  cmd->callback([a, cmd] {
    if (!cmd->get_subcommands().empty()) return;  // `experiment merge` ran
    sim::ExperimentConfig c = sim::load_experiment_config(a->config);
    if (a->operators > 0) {
      c.operators = a->operators;
      if (c.log_operator > c.operators) c.log_operator = 1;
    }
    if (a->seed >= 0) c.seed = static_cast<std::uint64_t>(a->seed);
    sim::RunOptions opt;
    if (!a->shard.empty() && !sim::parse_shard(a->shard, opt.shard))
      throw CLI::ValidationError("--shard",
                                 "expected K/N with 1 <= K <= N, got '" + a->shard + "'");
    const std::string out =
        a->out.empty() ? calib_dir() + "/../build/experiment-" + c.name : a->out;
    make_directories(out);
    opt.jobs = a->jobs;
    if (std::find(c.conditions.begin(), c.conditions.end(), sim::Condition::kServo) !=
        c.conditions.end()) {
      // The servo condition: the hand camera's AprilTag visual servo (section `servo`).
      vision::ExperimentAssistParams sp;
      sp.camera_file =
          c.servo.camera.empty() ? calib_dir() + "/cameras/hand-rgb.xml" : c.servo.camera;
      sp.camera_name = c.servo.camera_name;
      sp.rate = c.servo.rate;
      sp.decimate = c.servo.decimate;
      sp.tag_size = c.servo.tag_size;
      sp.lambda = c.servo.lambda;
      sp.max_v = c.servo.max_v;
      sp.max_w = c.servo.max_w;
      sp.authority_v = c.servo.authority_v;
      sp.authority_w = c.servo.authority_w;
      sp.engage = c.servo.engage;
      opt.assist = vision::servo_assist_factory(sp);
    }
    if (!a->no_logs && c.log_operator > 0) {
      opt.logs_dir = out + "/logs";
      make_directories(opt.logs_dir);
    }
    MonotonicClock clock;
    double last = -10.0;
    opt.progress = [&, a](std::size_t done, std::size_t total) {
      const double t = clock.now();
      if (a->quiet || (t - last < 5.0 && done != total)) return;
      last = t;
      const double fd = static_cast<double>(done), ft = static_cast<double>(total);
      const double eta = done > 0 ? t * (ft - fd) / fd : 0.0;
      if (fd < 0.02 * ft) {  // too early for an estimate of the time left
        std::fprintf(stderr, "experiment %s: %zu/%zu trials, %.0f s elapsed\n", c.name.c_str(),
                     done, total, t);
      } else {
        std::fprintf(stderr,
                     "experiment %s: %zu/%zu trials (%.0f %%), %.0f s elapsed, ~%.0f s left\n",
                     c.name.c_str(), done, total, 100.0 * fd / ft, t, eta);
      }
    };
    if (!a->quiet)
      std::fprintf(stderr, "experiment %s: %d operators, conditions", c.name.c_str(), c.operators);
    if (!a->quiet) {
      for (sim::Condition k : c.conditions) std::fprintf(stderr, " %s", sim::to_string(k));
      std::fprintf(stderr, ", output %s\n", out.c_str());
    }
    const sim::ExperimentResult r = sim::run_experiment(c, opt);
    if (!opt.shard.whole()) {
      sim::write_partial(r, opt.shard, out + "/partial.json");
      std::fprintf(stderr, "experiment %s: shard %d/%d, %zu trials in %.1f s; wrote %s\n",
                   c.name.c_str(), opt.shard.index, opt.shard.count, r.trials.size(), r.wall_s,
                   (out + "/partial.json").c_str());
      return;
    }
    write_outputs(r, out, opt.logs_dir, !a->no_plots);
  });
}

}  // namespace skinaid::tools
