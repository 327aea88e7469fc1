// poltrack: run experiment configurations, list what can be configured, draw figures.
//
// The options that also exist in a configuration file (run's --trials and --seed,
// every flag of render) are generated from the schema that reads the file, so their
// names, ranges, defaults and messages cannot differ between the two.
#include <CLI/CLI.hpp>
#include <iostream>
#include <map>
#include <optional>

#include "app/commands.hpp"
#include "app/option_units.hpp"
#include "app/plugins.hpp"
#include "app/registrations.hpp"
#include "framework/config/config.hpp"
#include "framework/core/stop_signal.hpp"
#if POLTRACK_HAVE_MPI
#include "framework/engine/mpi/rank_zero.hpp"
#endif

namespace {

using poltrack::ParamInfo;
using poltrack::Tree;

std::string dashed(std::string s) {
  for (char& c : s)
    if (c == '_') c = '-';
  return s;
}

// The values given on the command line, by option name, for the schema to apply.
using Given = std::map<std::string, Tree>;

Tree as_mapping(const Given& given) {
  Tree t = Tree::mapping();
  for (const auto& [name, value] : given) t.add(name, value);
  return t;
}

// A flag option: --name sets it (default false), --no-name clears it (default true).
// --name and --no-name: a default may be another than the schema's (render's are the
// folder's own), so both ways are given.
void add_flag_option(CLI::App* cmd, const ParamInfo& p, Given& given) {
  const std::string name = p.name, flag = "--" + dashed(p.cli.empty() ? p.name : p.cli);
  cmd->add_flag_callback(
      flag, [&given, name] { given[name] = Tree::flag(true); }, p.doc);
  cmd->add_flag_callback(
      "--no-" + dashed(p.cli.empty() ? p.name : p.cli), [&given, name] { given[name] = Tree::flag(false); },
      "skip: " + p.doc);
}

// --name VALUE, checked by the schema's own parser; a list of names is repeatable.
void add_value_option(CLI::App* cmd, const ParamInfo& p, Given& given) {
  const std::string name = p.name, flag = "--" + dashed(p.cli.empty() ? p.name : p.cli);
  const std::string unit = p.unit.empty() || p.unit == "1" ? "" : ", " + p.unit;
  const CLI::Validator check([p](std::string& s) { return poltrack::check_value(p, s); }, "");
  const char* type = p.kind == ParamInfo::Kind::number    ? "NUMBER"
                     : p.kind == ParamInfo::Kind::integer ? "INT"
                     : p.kind == ParamInfo::Kind::text    ? "TEXT"
                                                          : "NAME";
  const std::string help = p.doc + " (default " + p.default_value + unit + ")";
  if (p.kind != ParamInfo::Kind::choices) {
    cmd->add_option_function<std::string>(
           flag, [&given, name](const std::string& v) { given[name] = Tree::text(v); }, help)
        ->check(check)
        ->type_name(type);
    return;
  }
  cmd->add_option_function<std::vector<std::string>>(
         flag,
         [&given, name](const std::vector<std::string>& v) {
           Tree list = Tree::sequence();
           for (const auto& x : v) list.push_back(Tree::text(x));
           given[name] = list;
         },
         help + " (repeatable)")
      ->check(check)
      ->type_name(type);
}

// One option per option of a schema (SOPs and other spellings of an option excepted).
void add_schema_flags(CLI::App* cmd, const std::vector<ParamInfo>& params, Given& given) {
  for (const ParamInfo& p : params) {
    if (p.alias || p.kind == ParamInfo::Kind::sop || p.kind == ParamInfo::Kind::sops) continue;
    if (p.kind == ParamInfo::Kind::flag)
      add_flag_option(cmd, p, given);
    else
      add_value_option(cmd, p, given);
  }
}

// The long names of a command's options ("--threads"), for a did-you-mean.
std::vector<std::string> long_flags(const CLI::App* cmd) {
  std::vector<std::string> out;
  for (const CLI::Option* o : cmd->get_options())
    for (const std::string& n : o->get_lnames()) out.push_back("--" + n);
  return out;
}

// A parse error in the user's words: an unknown command or flag gets the closest
// known name; everything else CLI11's own message. One "poltrack:" prefix.
std::string parse_failure(const CLI::App& app, const CLI::Error& e, int argc, char** argv) {
  const std::vector<CLI::App*> given = app.get_subcommands();
  const auto hint = [](const std::string& word, const std::vector<std::string>& known) {
    const std::string near = poltrack::closest_name(word, known);
    return near.empty() ? std::string() : "; did you mean '" + near + "'?";
  };
  if (given.empty() && argc > 1 && argv[1][0] != '-') {
    std::vector<std::string> commands;
    for (const CLI::App* c : app.get_subcommands({})) commands.push_back(c->get_name());
    return fmt::format("poltrack: unknown command '{}'{} (commands: {}; see poltrack --help)\n", argv[1],
                       hint(argv[1], commands), poltrack::join_names(commands));
  }
  const CLI::App* cmd = given.empty() ? &app : given.back();
  const std::string where = given.empty() ? "poltrack" : "poltrack " + cmd->get_name();
  for (const std::string& extra : cmd->remaining())
    if (extra.size() > 2 && extra.rfind("--", 0) == 0) {
      const std::string flag = extra.substr(0, extra.find('='));
      return fmt::format("poltrack: {}unknown option '{}'{} (see {} --help)\n",
                         given.empty() ? "" : cmd->get_name() + ": ", flag, hint(flag, long_flags(cmd)), where);
    }
  return fmt::format("poltrack: {} (see {} --help)\n", e.what(), where);
}

}  // namespace

namespace {

// The program's commands, each one's options bound to its members; then the one given, run.
class CommandLine {
 public:
  CommandLine(int argc, char** argv) : argc_(argc), argv_(argv) {
    app_.require_subcommand(1);
    app_.set_version_flag(
        "--version", [] { return poltrack::version_text(); },
        "version, git revision, compiler and the optional parts built");
    app_.failure_message(
        [argc, argv](const CLI::App* a, const CLI::Error& e) { return parse_failure(*a, e, argc, argv); });
    define_run();
    define_list();
    define_render();
    define_merge();
    define_init();
    define_repair();
  }

  // The exit status of a command line that does not parse (or asks for help), else nullopt.
  std::optional<int> parse() {
    try {
      app_.parse(argc_, argv_);
    } catch (const CLI::ParseError& e) {
      const int code = app_.exit(e);
      return code == 0 ? 0 : 2;
    }
    return std::nullopt;
  }

  int dispatch() {
    try {
      // SIGINT, SIGTERM and SIGHUP end a command with its message (core/stop_signal.hpp).
      const poltrack::StopSignals stop_signals;
      if (*repair_cmd_) return finish(poltrack::repair_command(repair_dir_, std::cout, std::cerr));
      poltrack::Registry registry = poltrack::make_registry();
      poltrack::PluginLoader plugins(registry);
      if (*init_cmd_) return finish(poltrack::init_command(init_file_, init_force_, registry, std::cout));
      if (*list_cmd_) {
        for (const auto& p : list_plugins_) plugins.load(poltrack::command_line_plugin(p));
        return finish(poltrack::list_command(registry, std::cout));
      }
      if (*render_cmd_) return finish(render(registry));
      for (int i = 0; i < argc_; ++i) run_.command_line += (i ? " " : "") + std::string(argv_[i]);
      if (*merge_cmd_) {
        for (const auto& p : merge_plugins_) plugins.load(poltrack::command_line_plugin(p));
        merge_.load_plugins = [&](const poltrack::ConfigDocument& doc) { plugins.load(poltrack::config_plugins(doc)); };
        merge_.command_line = run_.command_line;
        return finish(poltrack::merge_command(merge_, registry, std::cout, std::cerr));
      }
      return run(registry, plugins);
    } catch (const std::exception& e) {
      return finish(poltrack::report_error(e, "", std::cerr));
    }
  }

 private:
  void define_run() {
    run_cmd_ = app_.add_subcommand("run", "run an experiment configuration");
    run_cmd_->add_option("CONFIG", run_.config, "experiment YAML file")->required();
    add_schema_flags(run_cmd_, poltrack::override_params(), run_given_);
    run_cmd_->add_option("--out", run_.out, "results folder (default results/<experiment>/)");
    run_cmd_->add_option("--threads", run_.threads, "worker threads (default: all cores)")->check(CLI::Range(1, 1024));
    run_cmd_->add_flag("--quiet", run_.quiet, "no progress bar");
    run_cmd_->add_flag("--force", run_.force, "replace results of another configuration in the folder");
    run_cmd_->add_flag("--strict", run_.strict,
                       "refuse a configuration with warnings (values outside their plausible range)");
    shard_opt_ =
        run_cmd_
            ->add_option(
                "--shard", shard_text_,
                "run only shard I of N of the work list: the trials whose index is I - 1 modulo N (a job array's task)")
            ->type_name("I/N");
    add_plugin_option(run_cmd_, run_plugins_, "load strategies and plants from this plugin library (repeatable)");
  }

  void define_list() {
    list_cmd_ = app_.add_subcommand("list", "list strategies and plants with their parameters");
    add_plugin_option(list_cmd_, list_plugins_, "also list this plugin library's strategies and plants (repeatable)");
  }

  void define_render() {
    render_cmd_ = app_.add_subcommand("render", "draw figures from a results folder (never re-runs a simulation)");
    render_cmd_->add_option("RESULTS_DIR", render_.results, "results folder of a run")->required();
    render_trial_opt_ =
        render_cmd_->add_option("--trial", render_trial_, "only this traced trial")->check(CLI::NonNegativeNumber);
    render_cmd_->add_option("--out", render_.out, "figures folder (default RESULTS_DIR/figures)");
    add_schema_flags(render_cmd_, poltrack::figure_schema().describe(), render_given_);
  }

  void define_merge() {
    merge_cmd_ = app_.add_subcommand(
        "merge",
        "combine the results folders of a job array's shards (run --shard I/N) into one run's store and exports");
    merge_cmd_->add_option("SHARD_DIR", merge_.shards, "the shards' results folders, all N of them")->required();
    merge_cmd_->add_option("--out", merge_.out, "the merged results folder")->required();
    merge_cmd_->add_option("--threads", merge_.threads, "threads for the exports (default: all cores)")
        ->check(CLI::Range(1, 1024));
    merge_cmd_->add_flag("--force", merge_.force, "replace a results store already in the --out folder");
    add_plugin_option(merge_cmd_, merge_plugins_, "load strategies and plants from this plugin library (repeatable)");
  }

  void define_init() {
    init_cmd_ = app_.add_subcommand("init", "write a commented starter experiment that `run` accepts as it is");
    init_cmd_->add_option("FILE", init_file_, "the experiment file to write")->required();
    init_cmd_->add_flag("--force", init_force_, "replace the file if it exists");
  }

  void define_repair() {
    repair_cmd_ = app_.add_subcommand(
        "repair", "check a results store and drop the trials that fail its checks (the next run recomputes them)");
    repair_cmd_->add_option("RESULTS_DIR", repair_dir_, "results folder of a run")->required();
  }

  static void add_plugin_option(CLI::App* cmd, std::vector<std::string>& paths, const std::string& doc) {
    cmd->add_option("--plugin", paths, doc)->type_name("PATH")->allow_extra_args(false);
  }

  int render(const poltrack::Registry& registry) {
    if (*render_trial_opt_) render_.trial = render_trial_;
    render_.units = poltrack::option_units(registry);
    try {
      render_.figures = poltrack::folder_figure_options(render_.results);
    } catch (const std::exception& e) {
      return poltrack::report_error(e, "", std::cerr);
    }
    const Tree given = as_mapping(render_given_);
    const poltrack::Where cli{"command line", ""};
    poltrack::figure_schema().apply(poltrack::entries_of(given, cli), cli, poltrack::Mark{}, render_.figures,
                                    "the command line", {}, true);
    return poltrack::render_command(render_, std::cout, std::cerr);
  }

  // The command line's overrides and plugins, then the configuration can name their
  // strategies and plants.
  void prepare_run(poltrack::PluginLoader& plugins) {
    for (const auto& [name, value] : run_given_) {
      const poltrack::Where cli{"command line", "--" + name};
      poltrack::Range range;  // the option's own, as the configuration file has it
      for (const poltrack::ParamInfo& p : poltrack::override_params())
        if (p.name == name) range = p.range;
      if (name == "trials") run_.trials = poltrack::parse_integer(value, cli, range);
      if (name == "seed") run_.seed = static_cast<std::uint64_t>(poltrack::parse_integer(value, cli, range));
    }
    if (*shard_opt_) run_.shard = shard_text_;  // given, even empty: parse_shard judges it
    for (const auto& p : run_plugins_) plugins.load(poltrack::command_line_plugin(p));
    run_.document = poltrack::read_config_document(run_.config);  // read once, for its plugins and then whole
    plugins.load(poltrack::config_plugins(*run_.document));
  }

  int run(poltrack::Registry& registry, poltrack::PluginLoader& plugins) {
#if POLTRACK_HAVE_MPI
    // Under mpirun or srun: rank 0 runs the command, every other rank works for it.
    std::optional<poltrack::MpiSession> mpi;
    if (poltrack::mpi_launched()) mpi.emplace(argc_, argv_);
    // A worker keeps the handlers too: one that died of mpirun's SIGTERM at once would
    // make mpirun kill rank 0 before it could commit, report and unlock.
    if (mpi && mpi->rank() != 0) {
      return mpi->work(
          [&] {
            prepare_run(plugins);
            return poltrack::load_run(run_, registry);
          },
          run_.threads);
    }
    if (mpi)
      run_.executor = [&](const poltrack::ExperimentConfig& cfg) {
        return std::make_unique<poltrack::MpiExecutor>(*mpi, cfg, run_.threads);
      };
#endif
    prepare_run(plugins);
    return finish(poltrack::run_command(run_, registry, std::cout, std::cerr));
  }

  // Output that cannot be written (a full disk, a closed pipe) is an error, not a success.
  static int finish(int status) {
    std::cout.flush();
    if (std::cout) return status;
    std::cerr << "poltrack: cannot write to standard output (disk full or pipe closed?)\n";
    return status == 0 ? 1 : status;
  }

  int argc_;
  char** argv_;
  CLI::App app_{"poltrack: Monte Carlo benchmark of polarization tracking strategies"};

  poltrack::RunCommand run_;
  Given run_given_;
  CLI::App* run_cmd_ = nullptr;
  std::string shard_text_;
  CLI::Option* shard_opt_ = nullptr;
  std::vector<std::string> run_plugins_;

  CLI::App* list_cmd_ = nullptr;
  std::vector<std::string> list_plugins_;

  poltrack::RenderCommand render_;
  Given render_given_;
  std::int64_t render_trial_ = 0;
  CLI::App* render_cmd_ = nullptr;
  CLI::Option* render_trial_opt_ = nullptr;

  poltrack::MergeCommand merge_;
  CLI::App* merge_cmd_ = nullptr;
  std::vector<std::string> merge_plugins_;

  std::string init_file_;
  bool init_force_ = false;
  CLI::App* init_cmd_ = nullptr;

  std::string repair_dir_;
  CLI::App* repair_cmd_ = nullptr;
};

}  // namespace

int main(int argc, char** argv) {
  CommandLine command_line(argc, argv);
  if (const std::optional<int> status = command_line.parse()) return *status;
  return command_line.dispatch();
}
